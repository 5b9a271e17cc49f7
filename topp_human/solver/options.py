"""The options of a solve, as one frozen record: :class:`SolveOptions`.

:func:`~topp_human.solve` takes its options as keyword arguments and builds a
:class:`SolveOptions` from them; everything below it (the problem's construction, the fixed
points, the explanation of an infeasible step, the studies) passes the record, and a variant of
a solve is ``options.replace(friction=0.5)``.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Mapping
from dataclasses import dataclass, fields, replace
from types import MappingProxyType

import numpy as np

from ..constraints import PathConstraint
from ..constraints.contact import FRICTION_RANGE
from ..constraints.torque import TOE_MODELS, TORQUE_MODELS
from ..errors import ConfigError
from ..path.step_path import PATH_FITS, PHASES, REAR_TOE_MODELS
from ..pattern.io import BUILTIN_PATTERNS
from ..schema import Field, number
from .engines import ENGINE_NAMES

__all__ = [
    "SolveOptions",
    "ENGINES",
    "FIXED_POINTS",
    "GRID_TOLERANCE_RANGE",
    "MAX_N_GRID",
    "N_GRID_RANGE",
    "OPTIONS",
]

#: Names of the engines: the registry's (:data:`topp_human.solver.engines.ENGINE_NAMES`, a
#: live sequence of str: ``"toppra"``, ``"socp"`` and any added by
#: :func:`~topp_human.solver.engines.register_engine`).
ENGINES = ENGINE_NAMES
#: Names of the velocity fixed points.
FIXED_POINTS = ("restriction", "tangent")

#: Valid range of ``grid_tolerance`` [-] (relative error of the speed): below 1e-5 the
#: estimate is at the fixed point's own precision (speeds on different grids reproduce to a
#: few 1e-6 with ``tol = 1e-6``); above 0.1 it would accept a 10 % error.
GRID_TOLERANCE_RANGE = (1e-5, 0.1)
#: Default cap on the stages of any solve of the grid refinement (the check grid included).
MAX_N_GRID = 1600
#: Valid range of ``n_grid`` [-], the stages over the step (4 to 20000 per phase).
N_GRID_RANGE = (12, 20000)
#: Valid range of the stages of one phase in a per-phase ``n_grid`` [-].
PHASE_GRID_RANGE = (4, 20000)


def _int(doc, lo, hi, default, **more) -> Field:
    return Field("int", "-", doc, lo, hi, default=default, **more)


def _choice(doc, choices, default, **more) -> Field:
    return Field("str", "-", doc, choices=tuple(choices), default=default, **more)


def _bool(doc, default, **more) -> Field:
    return Field("bool", "-", doc, default=default, **more)


#: The option schema of a solve: every option of :func:`~topp_human.solve` but the subject and
#: the preset, declared once with its type, unit, valid range, default and help. The TOML
#: ``[run]`` table (:data:`topp_human.config.SCHEMA`) and the command-line flags are generated
#: from it; :class:`SolveOptions`, ``solve``'s signature, ``velocity_envelope``'s and the keys of
#: ``Result.settings`` are checked against it (``tests/test_options.py``).
OPTIONS = MappingProxyType({
    "pattern": Field(
        "path", "-", f"built-in ({', '.join(BUILTIN_PATTERNS)}) or CSV file", default=None,
        recorded=True, flag=True, metavar="NAME|CSV",
        help="normal pattern of motion: winter2009 (default), winter1991 or a CSV file",
    ),
    "step_length": number(
        "m", "step length D_s", 0.0, 2.0, lo_open=True, default=None, recorded=True, flag=True,
        metavar="M",
        help="step length D_s (default: the pattern's own, 0.706 m for the default subject)",
    ),
    "friction": number(
        "-", "Coulomb friction coefficient", *FRICTION_RANGE, lo_open=True, default=0.67,
        recorded=True, flag=True, metavar="MU", help="Coulomb friction coefficient",
    ),
    "torque_limits": _choice(
        "torque-limit model", TORQUE_MODELS, "anderson2007", recorded=True, flag=True,
        metavar="MODEL",
        help="anderson2007 (angle- and velocity-dependent, default), isometric (constant peak "
        "isometric torques) or constant (constant limits that contain Anderson's: a "
        "relaxation)",
    ),
    "n_grid": _int(
        "stages over the step", *N_GRID_RANGE, None, recorded=True, flag=True, metavar="N",
        help="number of stages over the step (default 100, refined automatically while the "
        "self-check fails)",
    ),
    "engine": Field(  # its choices are the registry's names, read at each use
        "str", "-", "solver engine", choices=ENGINES, default="toppra", recorded=True,
        flag=True, metavar="ENGINE",
    ),
    "solver": Field(
        "str", "-", "stage LP back end", default=None, recorded=True, flag=True, metavar="NAME",
        help="stage LP back end: auto (default), daqp, highs, clarabel, osqp, scipy, ...",
    ),
    "periodic": _bool("impose a repeating step", True, recorded=True),
    "tol": number("-", "fixed-point tolerance", 0.0, 1.0, True, True, default=1e-6,
                  recorded=True),  # fmt: skip
    "max_iterations": _int("fixed-point iteration budget", 1, 1000, 50),
    "zmp": _bool("keep the per-point normal-force (ZMP) rows", True, recorded=True),
    "velocity_dependent": _bool("Anderson limits at the joint velocity", True, recorded=True),
    "toe": _choice(
        "toe torque model", TOE_MODELS, "limited", recorded=True, flag=True, metavar="MODEL",
        help="toe-joint torque: limited (the subject's toe box, default), locked (unbounded, a "
        "rigid foot) or free (zero, a passive hinge)",
    ),
    "rear_toe": _choice(
        "rear-foot contact in DSP", REAR_TOE_MODELS, "rolling", recorded=True, flag=True,
        metavar="MODEL",
        help="rear-foot contact in double support: rolling (default: the rear toe link rolls "
        "about its tip, as in the gait data) or flat (the paper's: toe link flat on the ground)",
    ),
    "path_fit": _choice(
        "how the path is fitted to the pattern", PATH_FITS, "dynamic", recorded=True,
        flag=True, metavar="FIT",
        help="how the step path is fitted: dynamic (default: to the trial's force plate as well "
        "as its angles), kinematic (the angles only, the previous path) or continued (the "
        "dynamic fit continued along step length: no dips in speed over step length, several "
        "fits per step length)",
    ),
    "stride": Field("bool", "-", "solve two steps (the step and its mirror)", default=None),
    "grid_tolerance": number(
        "-", "largest estimated relative grid error of the speed (false: off)",
        *GRID_TOLERANCE_RANGE, false_is_none=True, default=1e-3, recorded=True, flag=True,
        metavar="REL",
        help="largest estimated relative grid error of the speed (default 1e-3: the default "
        "grid is refined, about doubling, until the estimate is below it), or off (one solve, "
        "no estimate)",
    ),
    "max_n_grid": _int(
        "stage cap of the grid refinement", 24, 20000, MAX_N_GRID, recorded=True, flag=True,
        metavar="N", help="stage cap of the grid refinement, check grid included",
    ),
    "explain": _bool("search the strength or friction that allows a step", True, toml=False),
    "fixed_point": _choice(
        "the velocity fixed point", FIXED_POINTS, "restriction", toml=False, recorded=True
    ),
    "callback": Field("object", "-", "called with each verified iterate", default=None,
                      toml=False),  # fmt: skip
    "constraints": Field(
        "object", "-", "the constraint families (TOML: [run.constraints.NAME] tables)",
        default=None, toml=False, recorded=True,
    ),
})  # fmt: skip

_INT_HINTS = {
    "n_grid": "the number of stages over the step; None picks the default grid",
    "max_iterations": "the iteration budget of the velocity fixed point",
    "max_n_grid": "the cap on the stages of the grid refinement, check grid included",
}


def check_int(name, value, lo, hi):
    """``value`` as an int in [lo, hi], else a ConfigError naming ``name``."""
    hint = f" ({_INT_HINTS[name]})" if name in _INT_HINTS else ""
    if isinstance(value, bool) or not isinstance(value, (int, np.integer)):
        raise ConfigError(f"{name} = {value!r} must be an integer in [{lo}, {hi}]{hint}.")
    if not lo <= int(value) <= hi:
        raise ConfigError(
            f"{name} = {value} is outside the valid range [{lo}, {hi}]; give an integer in "
            f"that range{hint}."
        )
    return int(value)


def check_grid(n_grid):
    """Validate ``n_grid``: a total number of stages, or stages per phase (a dict)."""

    if not isinstance(n_grid, Mapping):
        return check_int("n_grid", n_grid, *N_GRID_RANGE)
    if set(n_grid) != set(PHASES):
        raise ConfigError(
            f"n_grid = {dict(n_grid)!r}: a per-phase grid needs exactly the keys {PHASES} "
            "(stages per phase), or give one integer for the whole step."
        )
    return {p: check_int(f"n_grid[{p!r}]", n_grid[p], *PHASE_GRID_RANGE) for p in PHASES}


@dataclass(frozen=True)
class SolveOptions:
    """Every option of :func:`~topp_human.solve` but the subject (same names, same defaults,
    same meaning: see there).

    Validated on construction (a :class:`~topp_human.errors.ConfigError` names the bad value
    and the valid range or options); the friction coefficient, the torque model and the toe
    model are checked by the families they build. ``n_grid`` is normalised (an int or a dict
    of ints per phase), ``constraints`` to a tuple.

    Attributes
    ----------
    constraints : tuple or None
        The constraint families: None for :func:`~topp_human.solver.problem.default_constraints`
        (torque limits, contact conditions and the subject's prosthetic ankles); else each item
        a :class:`~topp_human.constraints.PathConstraint`, or a callable ``f(subject, options)``
        that returns one or a list of them (such as ``default_constraints`` itself).
    stride : bool or None
        Solve a stride of two steps (the step and its mirror, :mod:`topp_human.solver.stride`)
        instead of one step; None: a stride exactly when the subject has a prosthesis.
    grid_tolerance : float or None
        Largest accepted estimate of the speed's relative grid error [-], in
        :data:`GRID_TOLERANCE_RANGE` (default 1e-3); None: no estimate (one solve).
    max_n_grid : int
        Cap on the stages of any solve of the grid refinement [-], check grid included, in
        [24, 20000] (default :data:`MAX_N_GRID`).
    """

    pattern: object = None
    step_length: float | None = None
    friction: float | None = 0.67
    torque_limits: str = "anderson2007"
    n_grid: object = None
    solver: str | None = None
    periodic: bool = True
    tol: float = 1e-6
    max_iterations: int = 50
    engine: str = "toppra"
    zmp: bool = True
    velocity_dependent: bool = True
    toe: str = "limited"
    rear_toe: str = "rolling"
    path_fit: str = "dynamic"
    explain: bool = True
    fixed_point: str = "restriction"
    callback: Callable | None = None
    constraints: tuple | None = None
    stride: bool | None = None
    grid_tolerance: float | None = 1e-3
    max_n_grid: int = MAX_N_GRID

    def __post_init__(self):
        for name in ("periodic", "explain", "zmp", "velocity_dependent"):
            value = getattr(self, name)
            if not isinstance(value, (bool, np.bool_)):
                raise ConfigError(f"{name} = {value!r} must be True or False.")
        if self.stride is not None and not isinstance(self.stride, (bool, np.bool_)):
            raise ConfigError(
                f"stride = {self.stride!r} must be True (two steps: the step and its mirror), "
                "False (one step) or None (a stride exactly when the subject has a prosthesis)."
            )

        if not isinstance(self.path_fit, str) or self.path_fit not in PATH_FITS:
            raise ConfigError(
                f"path_fit = {self.path_fit!r} is not one of {PATH_FITS}: 'dynamic' (the path "
                "fitted to the trial's force plate as well as its angles, the default), "
                "'kinematic' (the angles only, the previous path) or 'continued' (the dynamic fit "
                "continued along step length: no dips in speed, several fits per step length)."
            )
        if not isinstance(self.engine, str) or self.engine not in ENGINES:
            raise ConfigError(
                f"engine = {self.engine!r} is not one of the registered engines {ENGINES}: "
                "'toppra' (TOPP-RA passes, the default), 'socp' (the whole step as one "
                "second-order cone program) or one added by "
                "topp_human.solver.engines.register_engine."
            )
        if not isinstance(self.fixed_point, str) or self.fixed_point not in FIXED_POINTS:
            raise ConfigError(
                f"fixed_point = {self.fixed_point!r} is not one of {FIXED_POINTS}: "
                "'restriction' (the default: every iterate a verified step) or 'tangent' (the "
                "earlier tangent iteration, unverified iterates)."
            )
        if self.callback is not None and not callable(self.callback):
            raise ConfigError(f"callback = {self.callback!r} must be None or a callable.")
        if self.solver is not None and not isinstance(self.solver, str):
            raise ConfigError(
                f"solver = {self.solver!r} must be None or the name of a stage LP back end (a "
                "string, e.g. 'auto', 'clarabel', 'highs'); see topp_human.solver.backends."
            )
        tol = self.tol
        if (
            isinstance(tol, bool)
            or not isinstance(tol, (int, float, np.floating))
            or not (math.isfinite(tol) and OPTIONS["tol"].contains(tol))
        ):
            raise ConfigError(
                f"tol = {tol!r} is outside the valid range {OPTIONS['tol'].interval()}; it is the "
                "relative "
                "convergence tolerance of the velocity fixed point, max |Δṡ| / ṡ (default 1e-6)."
            )
        check_int("max_iterations", self.max_iterations, *OPTIONS["max_iterations"].range)
        check_int("max_n_grid", self.max_n_grid, *OPTIONS["max_n_grid"].range)
        gt = self.grid_tolerance
        lo, hi = GRID_TOLERANCE_RANGE
        if gt is not None and (
            isinstance(gt, bool)
            or not isinstance(gt, (int, float, np.floating))
            or not (math.isfinite(gt) and lo <= gt <= hi)
        ):
            raise ConfigError(
                f"grid_tolerance = {gt!r} is outside the valid range [{lo:g}, {hi:g}]; it is the "
                "largest accepted relative error of the speed against the grid-converged one "
                "(default 1e-3, 0.1 %), or None to skip the grid-error estimate."
            )
        if self.n_grid is not None:
            object.__setattr__(self, "n_grid", check_grid(self.n_grid))
        if self.constraints is not None:
            object.__setattr__(self, "constraints", _check_constraints(self.constraints))

    def replace(self, **changes) -> SolveOptions:
        """A copy with some options changed (validated again)."""
        unknown = set(changes) - {f.name for f in fields(self)}
        if unknown:
            raise ConfigError(
                f"SolveOptions.replace got unknown option(s) {sorted(unknown)}; valid: "
                f"{[f.name for f in fields(self)]}."
            )
        return replace(self, **changes)

    def as_kwargs(self) -> dict:
        """The options as keyword arguments of :func:`~topp_human.solve`."""
        return {f.name: getattr(self, f.name) for f in fields(self)}

    def steps(self, subject) -> int:
        """1 (one step) or 2 (a stride) for this subject (see :attr:`stride`)."""
        if self.stride is None:
            return 2 if getattr(subject, "prosthesis", ()) else 1
        return 2 if self.stride else 1


def _check_constraints(items) -> tuple:
    if isinstance(items, PathConstraint) or callable(items) and not isinstance(items, type):
        items = (items,)
    try:
        items = tuple(items)
    except TypeError:
        raise ConfigError(
            f"constraints = {items!r} must be a list of PathConstraint families or of callables "
            "f(subject, options) returning them (e.g. [default_constraints, MyFamily()])."
        ) from None
    for item in items:
        if isinstance(item, type) or not (isinstance(item, PathConstraint) or callable(item)):
            raise ConfigError(
                f"constraints: {item!r} is neither a PathConstraint instance nor a callable "
                "f(subject, options) returning one (or a list); pass an instance, e.g. "
                "PassiveAnkle('r', 300.0), or topp_human.solver.problem.default_constraints."
            )
    return items
