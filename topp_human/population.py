"""Deprecated home of the population study: use :mod:`topp_human.studies.monte_carlo`.

``topp_human.population`` was the population study's module until the study layer became the
package :mod:`topp_human.studies`. Its names still resolve here, to the very objects of
:mod:`topp_human.studies.monte_carlo` (a pickle that names this module still loads), and each
access emits a :class:`DeprecationWarning` that names the new path. Nothing of the package
imports this module.
"""

from __future__ import annotations

import warnings

from .studies import monte_carlo

#: The public names of the former module, each now in :mod:`topp_human.studies.monte_carlo`.
MOVED = (
    "ACTIVE_PARAMETERS", "CALIBRATIONS", "EXTRA_COLUMNS", "OWN_COLUMNS", "PASSIVE_PARAMETERS",
    "PopulationTable", "REDRAWS", "RESULT_COLUMNS", "StudyTable", "TRUNCATION", "as_subject",
    "bottleneck", "check_options", "dask_client", "draw", "parameter_columns", "person_strength",
    "progress_bar", "run", "run_key", "solve_person", "subject_spec", "with_strength",
)  # fmt: skip

__all__ = list(MOVED)


def __getattr__(name: str):
    if name in MOVED:
        warnings.warn(
            f"topp_human.population is deprecated: import {name} from "
            f"topp_human.studies.monte_carlo instead.",
            DeprecationWarning,
            stacklevel=2,
        )
        return getattr(monte_carlo, name)
    raise AttributeError(
        f"module 'topp_human.population' has no attribute {name!r} (the population study is "
        "topp_human.studies.monte_carlo now)"
    )


def __dir__() -> list[str]:
    return sorted([*globals(), *MOVED])
