"""Studies: many solves that differ in one thing, as one table.

The study layer is three modules on two floors:

* :mod:`topp_human.studies.runner`, the public floor: the :class:`StudyTable` and its
  :data:`RESULT_COLUMNS`, one variant solved into its record
  (:func:`~topp_human.studies.runner.solve_record`), the variants run in parallel processes with
  a progress bar (:func:`~topp_human.studies.runner.run`), and the shared checks;
* on it, side by side and independent of each other, :mod:`topp_human.studies.variants` (the
  studies of one change against a reference, :data:`STUDIES`) and
  :mod:`topp_human.studies.monte_carlo` (the population study: people drawn from Anderson's
  Table 3, solved on Dask).

This package re-exports their public names: ``from topp_human.studies import strength`` and
``studies.population(...)`` are the studies.

Every study of :data:`STUDIES` has the signature
``f(subject=None, *, n_jobs=None, progress=None, **solve_options)`` (plus its own keyword
arguments, such as ``factor`` or ``values``) and returns a :class:`StudyTable`.
``solve_options`` are passed to :func:`topp_human.solve` for every variant, so the defaults of a
study are the defaults of ``solve``; a variant only changes what the study is about.

* :func:`ablation` -- each constraint family off, velocity dependence off, isometric limits, toe
  joint locked or free;
* :func:`strength` -- one joint's strength (both directions) scaled by ``factor``;
* :func:`friction` -- the friction coefficient;
* :func:`step_length` -- the step length;
* :func:`groups` -- the six Anderson et al. (2007) groups (sex x age group) at the subject's size;
* :func:`population` -- people with strength parameters drawn from Table 3's means and SDs, on
  Dask (its own signature; not in :data:`STUDIES`).
* :func:`prosthesis` -- a transtibial prosthesis: the passive ankle's stiffness, the powered
  ankle's torque and power, on the stance side, the swing side and over a stride.

A variant without a step is a row like any other: speed ``None``, ``status`` ``"infeasible"``
(proven: :attr:`~topp_human.InfeasibleError.proven`) or ``"no step found"`` (not proven), and
the bottleneck's ``phase``, ``s`` and ``binding`` constraints from the
:class:`~topp_human.InfeasibleError` (other failures of the solve, such as a step path that
cannot be built, give ``status`` = the error's class name). Nothing is dropped.

Variants run (:func:`topp_human.studies.runner.run`) in parallel processes
(:class:`concurrent.futures.ProcessPoolExecutor`; ``n_jobs`` processes, ``None`` =
``os.cpu_count()``, ``1`` = in this process), with a tqdm progress bar when ``progress`` is
true, or when it is ``None`` and stderr is a terminal (no bar, and no error, when tqdm is not
installed). The registry :data:`STUDIES` maps each study's name to its function.

Examples
--------
>>> from topp_human import studies
>>> table = studies.strength(step_length=0.55, n_grid=60, n_jobs=1)  # doctest: +SKIP
>>> print(table.to_text())                                           # doctest: +SKIP
"""

from __future__ import annotations

from .monte_carlo import PopulationTable, population
from .runner import RESULT_COLUMNS, StudyTable

# The runner's functions, importable from here as from the former single module (documented in
# topp_human.studies.runner, not rendered twice): explicit re-exports.
from .runner import as_subject as as_subject
from .runner import bottleneck as bottleneck
from .runner import check_options as check_options
from .runner import progress_bar as progress_bar
from .runner import relative as relative
from .runner import resolve_jobs as resolve_jobs
from .runner import run as run
from .runner import run_variant as run_variant
from .runner import solve_parameters as solve_parameters
from .runner import solve_record as solve_record
from .runner import subject_spec as subject_spec
from .runner import table as table
from .variants import (
    ABLATIONS,
    BOX_FRACTIONS,
    FRICTION_VALUES,
    PLACEMENTS,
    POWER_VALUES,
    PROSTHESIS_MEASURES,
    STEP_LENGTH_FACTORS,
    STIFFNESS_VALUES,
    STRENGTH_JOINTS,
    STUDIES,
    SUBJECT_ABLATIONS,
    ablation,
    friction,
    groups,
    prosthesis,
    step_length,
    strength,
)

# What the API page renders (in this order) and ``import *`` gives: the studies, their table
# and registry, and the variants' documented constants.
__all__ = [
    "RESULT_COLUMNS",
    "STUDIES",
    "StudyTable",
    "PopulationTable",
    "ablation",
    "ABLATIONS",
    "SUBJECT_ABLATIONS",
    "strength",
    "STRENGTH_JOINTS",
    "friction",
    "FRICTION_VALUES",
    "step_length",
    "STEP_LENGTH_FACTORS",
    "groups",
    "population",
    "prosthesis",
    "PLACEMENTS",
    "STIFFNESS_VALUES",
    "POWER_VALUES",
    "BOX_FRACTIONS",
    "PROSTHESIS_MEASURES",
]
