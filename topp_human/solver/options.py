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

import numpy as np

from ..constraints import PathConstraint
from ..errors import ConfigError
from ..path.step_path import PATH_FITS, PHASES

__all__ = ["SolveOptions", "ENGINES", "FIXED_POINTS", "GRID_TOLERANCE_RANGE", "MAX_N_GRID"]

#: Names of the engines.
ENGINES = ("toppra", "socp")
#: Names of the velocity fixed points.
FIXED_POINTS = ("restriction", "tangent")

#: Valid range of ``grid_tolerance`` [-] (relative error of the speed): below 1e-5 the
#: estimate is at the fixed point's own precision (speeds on different grids reproduce to a
#: few 1e-6 with ``tol = 1e-6``); above 0.1 it would accept a 10 % error.
GRID_TOLERANCE_RANGE = (1e-5, 0.1)
#: Default cap on the stages of any solve of the grid refinement (the check grid included).
MAX_N_GRID = 1600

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
        return check_int("n_grid", n_grid, 12, 20000)
    if set(n_grid) != set(PHASES):
        raise ConfigError(
            f"n_grid = {dict(n_grid)!r}: a per-phase grid needs exactly the keys {PHASES} "
            "(stages per phase), or give one integer for the whole step."
        )
    return {p: check_int(f"n_grid[{p!r}]", n_grid[p], 4, 20000) for p in PHASES}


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
        The constraint families: None for :func:`~topp_human.solver.engine.default_constraints`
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
                "fitted to the trial's force plate as well as its angles, the default) or "
                "'kinematic' (the angles only, the previous path)."
            )
        if not isinstance(self.engine, str) or self.engine not in ENGINES:
            raise ConfigError(
                f"engine = {self.engine!r} is not one of {ENGINES}: 'toppra' (TOPP-RA passes) or "
                "'socp' (the whole step as one second-order cone program)."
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
            or not (math.isfinite(tol) and 0.0 < tol < 1.0)
        ):
            raise ConfigError(
                f"tol = {tol!r} is outside the valid range (0, 1); it is the relative "
                "convergence tolerance of the velocity fixed point, max |Δṡ| / ṡ (default 1e-6)."
            )
        check_int("max_iterations", self.max_iterations, 1, 1000)
        check_int("max_n_grid", self.max_n_grid, 24, 20000)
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
                "PassiveAnkle('r', 300.0), or topp_human.solver.engine.default_constraints."
            )
    return items
