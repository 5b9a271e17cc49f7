"""Deprecated home of the study runner: use :mod:`topp_human.studies.runner`.

``topp_human.runner`` was the study runner's module until the study layer became the package
:mod:`topp_human.studies`. Its names still resolve here, to the very objects of
:mod:`topp_human.studies.runner` (a pickled :class:`~topp_human.studies.StudyTable` that names
this module still loads), and each access emits a :class:`DeprecationWarning` that names the
new path. Nothing of the package imports this module.
"""

from __future__ import annotations

import warnings

from .studies import runner

#: The public names of the former module, each now in :mod:`topp_human.studies.runner`.
MOVED = tuple(runner.__all__)

__all__ = list(MOVED)


def __getattr__(name: str):
    if name in MOVED:
        warnings.warn(
            f"topp_human.runner is deprecated: import {name} from topp_human.studies.runner "
            "instead.",
            DeprecationWarning,
            stacklevel=2,
        )
        return getattr(runner, name)
    raise AttributeError(
        f"module 'topp_human.runner' has no attribute {name!r} (the study runner is "
        "topp_human.studies.runner now)"
    )


def __dir__() -> list[str]:
    return sorted([*globals(), *MOVED])
