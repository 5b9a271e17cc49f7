"""Solving stage LPs by back-end name, and projecting a stage onto (u, x).

:func:`solve_stage` takes a :class:`~topp_human.solver.stage.StageProblem` and the name of a
back end, chosen from a registry (:func:`available_backends`, :func:`get_backend`,
:func:`register_backend`):

``"exact"``
    :func:`~topp_human.solver.stage.solve_lp2d`, for k = 0 only: exact vertex, exact
    infeasibility and unboundedness, no dependency.
``"daqp_direct"``
    DAQP (dual active set, C) called directly on the unpacked ``qpsolvers.Problem``: the
    qpsolvers wrapper costs about as much as DAQP itself on these tiny LPs.
``"scipy"``
    ``scipy.optimize.linprog(method="highs")``; always installed.
any name in ``qpsolvers.available_solvers``
    through ``qpsolvers.solve_problem`` ("daqp", "highs", "clarabel", "osqp", "proxqp", ...),
    imported lazily; dense or ``csc_matrix`` input as each solver wants.

Accuracy by back end (largest normalised row violation of the returned point, measured on
random stage LPs, k = 2 and 4; see ``tests/test_stage.py`` and ``benchmarks/stage_solvers.py``):

==============  ======================  ==================================================
back end        raw point               notes
==============  ======================  ==================================================
exact           ≤ 1e-15 (vertex)        k = 0 only
daqp(_direct)   ≤ 1e-9, mostly 1e-16    P = 0 selects DAQP's LP mode (run with eta_prox =
                                        1e-12, see _DAQP_OPTIONS); a tiny P = εI instead
                                        made DAQP miss the optimum by 3e-4
highs, scipy    ≤ 1e-15 (vertex)        simplex; highspy prints a banner once per process
clarabel        ~1e-10, interior        interior point: the centre of the optimal face, not
                                        a vertex; polished by default
osqp            ~1e-5 (1e-4 default)    ADMM; run with eps_abs = eps_rel = 1e-5 and OSQP's
                                        own polishing, then ours. On stages with a large
                                        box it often stops at max_iter: FAILED. Not
                                        recommended for stage LPs
others          untested here           dense input, P = 0
==============  ======================  ==================================================

*Polish* (``polish=True``, or automatically when the back end is not vertex-exact or the point
violates a row by more than :data:`~topp_human.solver.stage.LP2D_TOL`): the rows whose
normalised slack is below a threshold τ are taken as the active set and the point is moved by
the least-norm correction that makes them hold with equality (for a vertex: the solution of the
square system). τ = 1e-7 (relative to the row's scale) is tried first and kept when it loses no
objective; otherwise each τ in 1e-9 … 1e-4 gives a candidate; among those
that satisfy every row within LP2D_TOL and lose no objective beyond the back end's accuracy,
the largest τ whose objective is not below the best one (within LP2D_TOL) wins: a τ too small
misses an active row, one too large adds an inactive row and fails the checks. If none
qualifies, the raw point is kept (``polished=False``). An interior-point answer in the middle
of an optimal edge stays in the middle of that edge, now exactly on it.

*Status.* Every back end LP carries the box of
:meth:`~topp_human.solver.stage.StageProblem.box`, so it is never unbounded; an optimum on the
artificial ux box with a non-zero multiplier is reported UNBOUNDED. When a back end finds no
solution, a phase-1 LP (minimise t with every normalised row relaxed by t ≥ 0) with the same
back end decides between INFEASIBLE (t* > threshold; ``infeasibility`` = t*, ``active`` = the
rows violated most at that point) and FAILED.
"""

from __future__ import annotations

import functools
import logging
import math
import time
import warnings
from collections import OrderedDict
from collections.abc import Callable
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from ..errors import ConfigError, ConvergenceError, SolverError
from .stage import (
    DEFAULT_Z_BOUND,
    LP2D_TOL,
    StageProblem,
    StageResult,
    StageStatus,
    UInterval,
    _lp2d_result,
    u_interval,
)

__all__ = [
    "Backend",
    "DEFAULT_BACKEND",
    "PROJECTION_UX_BOUND",
    "LPOutcome",
    "available_backends",
    "get_backend",
    "project_stage",
    "project_to_ux",
    "register_backend",
    "solve_stage",
    "solve_u_interval",
]

logger = logging.getLogger(__name__)

DEFAULT_BACKEND = "daqp_direct"
"""Back end used by ``solver="auto"`` when k > 0 (k = 0 uses "exact"), if DAQP is installed;
otherwise "auto" falls back to "scipy" (60× slower per call, see the benchmark)."""

EXACT = "exact"

DUAL_TOL = 1e-6
"""A box multiplier above DUAL_TOL·max(1, ‖c‖∞) marks an artificial bound as binding."""

PROJECTION_UX_BOUND = 1.0e5
"""Artificial box |u|, |x| ≤ B [1/s²] of the projection, used only when the projection is
unbounded (its recession cone is not {0}). Support points on the box are accurate to about
1e-12·B only, so B is much smaller than ARTIFICIAL_UX_BOUND; a vertex of the projection
beyond it would be lost (real stages stay below 1e4)."""

POLISH_THRESHOLDS = (1e-9, 1e-8, 1e-7, 1e-6, 1e-5, 1e-4)
"""Active-set thresholds τ tried by the polish, on slacks relative to each row's scale."""

POLISH_FIRST = 1e-7
"""Threshold tried first; its candidate is taken at once when it loses no objective."""


# ------------------------------------------------------------------------------------------
# Registry
# ------------------------------------------------------------------------------------------


@dataclass(frozen=True)
class LPOutcome:
    """What a back end returns for one ``qpsolvers.Problem`` (minimisation form).

    Parameters
    ----------
    found : bool
        True when the back end reports an optimal solution.
    y : ndarray, shape (n,), or None
        Primal solution when found.
    z_box : ndarray, shape (n,), or None
        Box multipliers in the qpsolvers convention (> 0: upper bound active, < 0: lower),
        when the back end provides them.
    message : str
        The back end's own status text.
    """

    found: bool
    y: np.ndarray | None
    z_box: np.ndarray | None = None
    message: str = ""


@dataclass(frozen=True)
class Backend:
    """A named LP back end.

    Parameters
    ----------
    name : str
        Registry name.
    run : callable
        ``run(problem: qpsolvers.Problem, options: dict) -> LPOutcome``; solves the LP
        (P = 0) and may raise; exceptions are re-raised as :class:`SolverError`.
    sparse : bool
        Wants ``csc_matrix`` P and G.
    vertex_exact : bool
        Returns vertices exact to rounding (no polish needed).
    accuracy : float
        Typical largest normalised row violation of its points, relative to 1 + ‖y‖∞; used as
        the tolerance of its polish, phase-1 and projection tests.
    description : str
        One line for listings.
    options : dict
        Default keyword options passed to ``run``.
    """

    name: str
    run: Callable[[Any, dict], LPOutcome]
    sparse: bool = False
    vertex_exact: bool = False
    accuracy: float = 1e-9
    description: str = ""
    options: dict = field(default_factory=dict)


_REGISTRY: dict[str, Backend] = {}

_DAQP_INF = 1e30  # DAQP's "no bound" value

_DAQP_OPTIONS = {"eta_prox": 1e-12}
"""DAQP solves an LP (P = 0) by proximal-point iterations that stop when the iterates move
less than ``eta_prox`` (default 1e-6); with the default, random stage LPs were seen to end
1e-6 (relative) below the optimum, on a face instead of a vertex. 1e-12 gives vertices, and is
no slower."""

_HIGHS_OPTIONS = {"primal_feasibility_tolerance": 1e-10, "dual_feasibility_tolerance": 1e-10}
"""Tolerances of the "scipy" back end. HiGHS's defaults (1e-7) are absolute: near the artificial
box (~1e8) a support LP of the projection was seen to return a point 5 units short of the
optimum. With these, HiGHS sometimes reports numerical trouble (or "unbounded" for a boxed
LP); the call is then repeated with the defaults."""

# qpsolvers solver name -> (pip package, tuned options, vertex_exact, accuracy, description)
_QPSOLVERS_SPECS: dict[str, tuple[str, dict, bool, float, str]] = {
    "daqp": ("daqp", dict(_DAQP_OPTIONS), True, 1e-9, "dual active set (C), dense, LP mode"),
    "highs": ("highspy", {}, True, 1e-12, "HiGHS simplex, sparse; default tolerances"),
    "clarabel": ("clarabel", {}, False, 1e-8, "interior point (Rust), sparse"),
    "osqp": (
        "osqp",
        {"eps_abs": 1e-5, "eps_rel": 1e-5, "polish": True, "max_iter": 20000, "raise_error": False},
        False,
        1e-5,
        "ADMM, sparse; eps 1e-5 and OSQP's own polishing; often hits max_iter (FAILED)",
    ),
    "proxqp": ("proxsuite", {}, False, 1e-6, "proximal augmented Lagrangian (untested here)"),
    "piqp": ("piqp", {}, False, 1e-8, "proximal interior point (untested here)"),
    "qpalm": ("qpalm", {}, False, 1e-6, "proximal augmented Lagrangian (untested here)"),
    "scs": ("scs", {}, False, 1e-5, "conic splitting (untested here)"),
    "ecos": ("ecos", {}, False, 1e-8, "conic interior point (untested here)"),
    "cvxopt": ("cvxopt", {}, False, 1e-7, "interior point (untested here)"),
    "gurobi": ("gurobipy", {}, True, 1e-9, "commercial (untested here)"),
    "mosek": ("mosek", {}, False, 1e-8, "commercial (untested here)"),
}


def register_backend(backend: Backend, *, replace: bool = False) -> None:
    """Add a back end to the registry.

    Parameters
    ----------
    backend : Backend
        The back end; its ``name`` becomes selectable in :func:`solve_stage`.
    replace : bool
        Allow replacing an existing entry of the same name.

    Raises
    ------
    ConfigError
        When the name is taken (and ``replace`` is False) or is "exact" / "auto".
    """
    if backend.name in (EXACT, "auto"):
        raise ConfigError(f"back-end name {backend.name!r} is reserved")
    if backend.name in _REGISTRY and not replace:
        raise ConfigError(
            f"a back end named {backend.name!r} is already registered; pass replace=True"
        )
    _REGISTRY[backend.name] = backend


def available_backends() -> tuple[str, ...]:
    """Names accepted by :func:`solve_stage` on this installation.

    Returns
    -------
    tuple of str
        "exact", the registered back ends ("scipy", and "daqp_direct" when DAQP is
        installed), then ``qpsolvers.available_solvers``.
    """
    import qpsolvers

    names = [EXACT]
    names += [n for n in _REGISTRY if n != "daqp_direct" or "daqp" in qpsolvers.available_solvers]
    names += [n for n in qpsolvers.available_solvers if n not in names]
    return tuple(names)


def _not_found(name: str) -> SolverError:
    pip = _QPSOLVERS_SPECS[name][0] if name in _QPSOLVERS_SPECS else None
    hint = (
        f"install it with `pip install {pip}` (or `pip install qpsolvers[{name}]`)"
        if pip
        else f"if {name!r} is a qpsolvers solver, `pip install qpsolvers[{name}]` adds it"
    )
    return SolverError(
        f"stage solver {name!r} is not available; available here: "
        f"{', '.join(available_backends())}; {hint}"
    )


def get_backend(name: str) -> Backend:
    """Look a back end up by name (qpsolvers solvers are wrapped on first use).

    Parameters
    ----------
    name : str
        A name from :func:`available_backends` (not "exact", which is no LP back end).

    Returns
    -------
    Backend
        The back end.

    Raises
    ------
    SolverError
        When the name is unknown or the solver is not installed; the message lists the
        available names and the pip command that adds the missing one.
    """
    backend = _REGISTRY.get(name)
    if backend is not None:
        if name == "daqp_direct":
            import qpsolvers

            if "daqp" not in qpsolvers.available_solvers:
                raise _not_found("daqp")
        return backend
    import qpsolvers

    if name not in qpsolvers.available_solvers:
        raise _not_found(name)
    sparse = name in qpsolvers.sparse_solvers and name not in qpsolvers.dense_solvers
    if name in _QPSOLVERS_SPECS:
        _, options, exact, accuracy, description = _QPSOLVERS_SPECS[name]
    else:
        options, exact, accuracy, description = {}, False, 1e-6, "qpsolvers solver (untested)"
    options = dict(options)
    if name == "osqp" and options.pop("polish", False):
        options[_osqp_polish_option()] = True
    backend = Backend(
        name=name,
        run=_make_qpsolvers_runner(name),
        sparse=sparse,
        vertex_exact=exact,
        accuracy=accuracy,
        description=description + " (through qpsolvers.solve_problem)",
        options=options,
    )
    _REGISTRY[name] = backend
    return backend


def _osqp_polish_option() -> str:
    """OSQP renamed its "polish" setting to "polishing" in version 1.0."""
    import osqp

    try:
        major = int(str(getattr(osqp, "__version__", "1")).split(".")[0])
    except ValueError:
        major = 1
    return "polishing" if major >= 1 else "polish"


# warnings that repeat a status the LPOutcome already carries
_STATUS_WARNINGS = r"(Clarabel\.rs terminated with status|OSQP exited with status)"


def _make_qpsolvers_runner(name: str) -> Callable[[Any, dict], LPOutcome]:
    def run(problem, options: dict) -> LPOutcome:
        import qpsolvers

        with warnings.catch_warnings():
            warnings.filterwarnings("ignore", message=_STATUS_WARNINGS)
            sol = qpsolvers.solve_problem(problem, solver=name, **options)
        extras = getattr(sol, "extras", None) or {}
        if "status" in extras:
            message = str(extras["status"])
        elif "info" in extras and hasattr(extras["info"], "status"):
            message = str(extras["info"].status)
        else:
            message = "found" if sol.found else "not found"
        found = bool(sol.found) and sol.x is not None and bool(np.isfinite(sol.x).all())
        z_box = None
        if found and sol.z_box is not None and np.size(sol.z_box) == np.size(sol.x):
            z_box = np.asarray(sol.z_box, dtype=float)
        return LPOutcome(found, np.asarray(sol.x, dtype=float) if found else None, z_box, message)

    return run


_DAQP_LAYOUT_CACHE: OrderedDict = OrderedDict()
_DAQP_LAYOUT_CACHE_SIZE = 64


def daqp_arrays(G, h, lb, ub):
    """``min c·x, G x <= h, lb <= x <= ub`` in DAQP's layout: (A, bupper, blower, sense).

    DAQP takes the simple bounds first: ``blower <= [x; A x] <= bupper`` with ``A = G``;
    infinite bounds become +-1e30 (its "no bound"). Fresh, writable arrays, as DAQP requires.
    """
    from ctypes import c_int

    n = lb.size
    mi = 0 if G is None else G.shape[0]
    bupper = np.concatenate([ub, h]) if mi else np.array(ub, dtype=float)
    blower = np.concatenate([lb, np.full(mi, -_DAQP_INF)]) if mi else np.array(lb, dtype=float)
    np.clip(bupper, -_DAQP_INF, _DAQP_INF, out=bupper)
    np.clip(blower, -_DAQP_INF, _DAQP_INF, out=blower)
    A = np.array(G, dtype=float) if mi else np.zeros((0, n))
    return A, bupper, blower, np.zeros(n + mi, dtype=c_int)


def _daqp_layout(problem):
    """Return (A, bupper, blower, sense) in DAQP's layout (box first).

    Reused while the problem's arrays are the same objects: ``solve_stage`` builds every call's
    problem from arrays cached on the StageProblem, so repeated calls on one stage skip this.
    """
    G, h, lb, ub = problem.G, problem.h, problem.lb, problem.ub
    key = (id(G), id(h), id(lb), id(ub))
    hit = _DAQP_LAYOUT_CACHE.get(key)
    if (
        hit is not None
        and hit[0][0] is G
        and hit[0][1] is h
        and hit[0][2] is lb
        and hit[0][3] is ub
    ):
        _DAQP_LAYOUT_CACHE.move_to_end(key)
        return hit[1]
    layout = daqp_arrays(G, h, lb, ub)
    _DAQP_LAYOUT_CACHE[key] = ((G, h, lb, ub), layout)  # the refs keep the ids valid
    if len(_DAQP_LAYOUT_CACHE) > _DAQP_LAYOUT_CACHE_SIZE:
        _DAQP_LAYOUT_CACHE.popitem(last=False)
    return layout


def _run_daqp_direct(problem, options: dict) -> LPOutcome:
    """DAQP on the unpacked problem: box rows first, then G (DAQP's simple-bound layout)."""
    import daqp

    A, bupper, blower, sense = _daqp_layout(problem)
    P = problem.P if problem.P.flags.writeable else np.array(problem.P)
    n = problem.q.size
    x, _, exitflag, info = daqp.solve(P, problem.q, A, bupper, blower, sense, **options)
    if exitflag <= 0:
        return LPOutcome(False, None, None, f"exitflag {exitflag}")
    return LPOutcome(True, x, info["lam"][:n], f"exitflag {exitflag}")


def _run_scipy(problem, options: dict) -> LPOutcome:
    """scipy.optimize.linprog(method="highs") on the unpacked problem."""
    from scipy.optimize import linprog

    bounds = np.column_stack([problem.lb, problem.ub])
    res = linprog(problem.q, A_ub=problem.G, b_ub=problem.h, bounds=bounds, **options)
    if res.status in (1, 3, 4) and "options" in options:  # tight tolerances: numerical trouble
        plain = {k: v for k, v in options.items() if k != "options"}
        res = linprog(problem.q, A_ub=problem.G, b_ub=problem.h, bounds=bounds, **plain)
    found = res.status == 0
    z_box = None
    if found and getattr(res, "lower", None) is not None:
        z_box = -(np.asarray(res.lower.marginals) + np.asarray(res.upper.marginals))
    return LPOutcome(found, np.asarray(res.x, dtype=float) if found else None, z_box, res.message)


register_backend(
    Backend(
        "daqp_direct",
        _run_daqp_direct,
        sparse=False,
        vertex_exact=True,
        accuracy=1e-9,
        description="DAQP dual active set called directly (no qpsolvers.solve_problem)",
        options=dict(_DAQP_OPTIONS),
    )
)
register_backend(
    Backend(
        "scipy",
        _run_scipy,
        sparse=False,
        vertex_exact=True,
        accuracy=1e-12,
        description="scipy.optimize.linprog, HiGHS dual simplex",
        options={
            "method": "highs",
            "options": dict(_HIGHS_OPTIONS),
        },
    )
)


def _call(backend: Backend, problem, options: dict | None) -> LPOutcome:
    opts = backend.options if not options else {**backend.options, **options}
    try:
        return backend.run(problem, opts)
    except Exception as exc:  # any failure inside a third-party solver
        raise SolverError(
            f"stage solver {backend.name!r} raised {type(exc).__name__}: {exc}"
        ) from exc


# ------------------------------------------------------------------------------------------
# Solving a stage
# ------------------------------------------------------------------------------------------


def _resolve(solver: str, k: int) -> str:
    if solver == "auto":
        return EXACT if k == 0 else _auto_backend()
    return solver


@functools.lru_cache(maxsize=1)
def _auto_backend() -> str:
    """DEFAULT_BACKEND when DAQP is installed, else "scipy" (always installed)."""
    import importlib.util

    if importlib.util.find_spec("daqp") is not None:
        return DEFAULT_BACKEND
    logger.info("DAQP is not installed (`pip install daqp`); stage LPs use scipy's HiGHS")
    return "scipy"


def solve_stage(
    problem: StageProblem,
    c,
    solver: str = "auto",
    *,
    polish: bool | None = None,
    options: dict | None = None,
) -> StageResult:
    """Maximise c·y over the stage LP with the named back end.

    Parameters
    ----------
    problem : StageProblem
        The stage (variables [u, x, z...], see :mod:`topp_human.solver.stage`).
    c : array_like, shape (n,)
        Objective to maximise on [u, x, z...]: [0, 1, 0...] for the largest x,
        [2Δ, 1, 0...] for the largest next-stage x.
    solver : str
        "auto" ("exact" for k = 0; :data:`DEFAULT_BACKEND`, or "scipy" without DAQP,
        otherwise), or a name from :func:`available_backends`.
    polish : bool or None
        Move the point exactly onto its active rows (see the module notes); None: when the
        back end is not vertex-exact or the point violates a row by more than LP2D_TOL.
    options : dict, optional
        Extra keyword options for the back end (merged over its defaults).

    Returns
    -------
    StageResult
        ``active`` and ``max_violation`` refer to :attr:`StageProblem.row_labels`.

    Raises
    ------
    SolverError
        Unknown or uninstalled back end (the message lists the available ones and the pip
        command), or an exception inside the back end (chained).
    ConfigError
        Bad objective shape, or "exact" with k > 0.
    """
    t0 = time.perf_counter()
    c = problem._check_objective(c)
    name = _resolve(solver, problem.k)
    conflict = problem.bounds_conflict()
    if conflict:
        labels = problem.row_labels
        return StageResult(
            status=StageStatus.INFEASIBLE,
            y=None,
            objective=None,
            max_violation=None,
            active=np.array([labels.index(s) for s in conflict], dtype=np.intp),
            solver=name,
            solve_time=time.perf_counter() - t0,
            message=f"contradictory bounds: {conflict[0]} and {conflict[1]}",
        )
    if name == EXACT:
        if problem.k != 0:
            raise ConfigError(
                f"solver 'exact' handles k = 0 only (this stage has k = {problem.k}); "
                "project the stage first with project_stage(), or choose one of "
                f"{', '.join(available_backends()[1:])}"
            )
        A, b = problem.constraint_rows
        return _lp2d_result(c, A, b, LP2D_TOL, t0, rows=problem._unit_rows_2d)
    import qpsolvers

    backend = get_backend(name)
    P, Gq, hq, lb, ub = problem._qp_data(backend.sparse)
    out = _call(backend, qpsolvers.Problem(P, -c, Gq, hq, lb=lb, ub=ub), options)
    if out.found:
        return _finish(problem, c, out, backend, polish, t0)
    return _diagnose(problem, backend, options, out, t0)


def _finish(problem, c, out: LPOutcome, backend: Backend, polish, t0) -> StageResult:
    """Polish, classify (optimal / unbounded) and package a found solution."""
    A, b = problem.constraint_rows
    norms = problem._safe_norms
    y = out.y
    res = A.dot(y)
    res -= b
    res /= norms
    scale = 1.0 + max(map(abs, y.tolist()))
    rmax = float(res.max())
    polished = False
    if polish or (polish is None and (not backend.vertex_exact or rmax > LP2D_TOL * scale)):
        art_rows, art_rhs = _artificial_rows(problem)
        y2 = _polish(y, np.vstack([A, art_rows]), np.concatenate([b, art_rhs]), c, backend.accuracy)
        if y2 is not None:
            y, polished = y2, True
            res = (A @ y - b) / norms
            scale = 1.0 + max(map(abs, y.tolist()))
            rmax = float(res.max())
    status, message = StageStatus.OPTIMAL, ""
    half = 0.5 * problem.ux_bound
    if abs(y[0]) > half or y[1] > half:
        bound = _binding_artificial_bound(problem, y, out.z_box, c)
        if bound:
            status = StageStatus.UNBOUNDED
            message = (
                f"the optimum lies on the artificial bound {bound} "
                f"(ux_bound = {problem.ux_bound:g}): the stage LP is unbounded, or its optimum "
                "lies beyond ux_bound"
            )
    act_tol = (LP2D_TOL if polished else max(LP2D_TOL, backend.accuracy)) * scale
    return StageResult(
        status=status,
        y=y,
        objective=float(c.dot(y)),
        max_violation=max(0.0, rmax),
        active=np.flatnonzero(res >= -act_tol),
        solver=backend.name,
        solve_time=time.perf_counter() - t0,
        polished=polished,
        message=message,
    )


def _artificial_rows(problem: StageProblem) -> tuple[np.ndarray, np.ndarray]:
    """Return the artificial ux box as rows (u ≤ B, −u ≤ B, and x ≤ B when x_hi is absent)."""
    lower, upper = problem.artificial_bounds()
    lb, ub = problem.box()
    rows, rhs = [], []
    for j in range(problem.n):
        if upper[j]:
            e = np.zeros(problem.n)
            e[j] = 1.0
            rows.append(e)
            rhs.append(ub[j])
        if lower[j]:
            e = np.zeros(problem.n)
            e[j] = -1.0
            rows.append(e)
            rhs.append(-lb[j])
    return np.array(rows).reshape(-1, problem.n), np.array(rhs, dtype=float)


def _polish(y, R, r, c, accuracy):
    """Least-norm move of y onto its (guessed) active rows; None when no guess works.

    Slacks and violations of row i are measured relative to 1 + Σ_j |R_ij·y_j| / ‖R_i‖ (the size
    of the row's own terms), so that a point with one huge coordinate (on the artificial box)
    keeps tight tolerances on the rows that do not involve that coordinate.
    """
    norms = np.sqrt(np.einsum("ij,ij->i", R, R))
    norms = np.where(norms > 0.0, norms, 1.0)
    Rn = R / norms[:, None]
    rn = r / norms
    absRn = np.abs(Rn)
    row_scale = 1.0 + absRn @ np.abs(y)
    slack = (rn - Rn @ y) / row_scale
    obj0 = float(c @ y)
    obj_scale = 1.0 + float(np.abs(c) @ np.abs(y))
    obj_slack = 10.0 * max(accuracy, LP2D_TOL) * obj_scale
    tie = LP2D_TOL * obj_scale

    def candidate(tau):
        act = slack <= tau
        if not act.any():
            return None, act
        RA = Rn[act]
        y2 = y + np.linalg.lstsq(RA, rn[act] - RA @ y, rcond=None)[0]
        if ((Rn @ y2 - rn) / (1.0 + absRn @ np.abs(y2))).max() > LP2D_TOL:
            return None, act
        return y2, act

    # usual case first: the active rows have slack ≪ 1e-7, the others ≫ 1e-7
    y2, _ = candidate(POLISH_FIRST)
    if y2 is not None and float(c @ y2) >= obj0 - tie:
        return y2
    best, best_obj = None, -math.inf
    last = None
    for tau in POLISH_THRESHOLDS:
        y2, act = candidate(tau)
        if last is not None and np.array_equal(act, last):
            continue
        last = act
        if y2 is None:
            continue
        obj = float(c @ y2)
        if obj >= obj0 - obj_slack and obj >= best_obj - tie:  # ties: the larger active set
            best, best_obj = y2, max(obj, best_obj)
    return best


def _binding_artificial_bound(problem, y, z_box, c) -> str:
    """Name of an artificial bound active at y with a non-zero multiplier, or ""."""
    lower, upper = problem.artificial_bounds()
    lb, ub = problem.box()
    near = 1e-3 * problem.ux_bound
    names = ("u", "x")
    thr = DUAL_TOL * max(1.0, float(np.abs(c).max()))
    for j in range(2):
        for is_upper, flag, bnd in ((True, upper[j], ub[j]), (False, lower[j], lb[j])):
            if not flag or abs(y[j] - bnd) > near:
                continue
            if z_box is None or abs(z_box[j]) > thr:
                return f"{names[j]} {'<=' if is_upper else '>='} {bnd:g}"
    return ""


def _failed(name: str, t0: float, message: str, infeasibility=None) -> StageResult:
    """A FAILED result (no verdict from the back end)."""
    return StageResult(
        status=StageStatus.FAILED,
        y=None,
        objective=None,
        max_violation=None,
        active=np.zeros(0, dtype=np.intp),
        solver=name,
        solve_time=time.perf_counter() - t0,
        infeasibility=infeasibility,
        message=message,
    )


def _diagnose(problem, backend: Backend, options, out: LPOutcome, t0) -> StageResult:
    """Phase-1 LP to tell an infeasible stage from a failed back end."""
    import qpsolvers

    A, b = problem.constraint_rows
    norms = np.where(problem.row_norms > 0.0, problem.row_norms, 1.0)
    An, bn = A / norms[:, None], b / norms
    p, n = A.shape
    B = problem.ux_bound
    Gp = np.hstack([An, -np.ones((p, 1))])
    lb = np.concatenate([[-B, -B], np.full(n - 2, -2.0 * problem.z_bound), [0.0]])
    ub = np.concatenate([[B, B], np.full(n - 2, 2.0 * problem.z_bound), [B]])
    q = np.zeros(n + 1)
    q[-1] = 1.0  # minimise t
    if backend.sparse:
        import scipy.sparse as spa

        P, Gp = spa.csc_matrix((n + 1, n + 1)), spa.csc_matrix(Gp)
    else:
        P = np.zeros((n + 1, n + 1))
    ph1 = _call(backend, qpsolvers.Problem(P, q, Gp, bn, lb=lb, ub=ub), options)
    name = backend.name
    if not ph1.found:
        return _failed(
            name,
            t0,
            f"back end {name!r} found no solution ({out.message}) and its phase-1 LP "
            f"failed too ({ph1.message}); try another back end",
        )
    yt = ph1.y
    t_star = float(yt[-1])
    res = An @ yt[:-1] - bn
    thr = 10.0 * max(LP2D_TOL, backend.accuracy) * (1.0 + float(np.abs(yt[:-1]).max()))
    if t_star <= thr:
        return _failed(
            name,
            t0,
            f"back end {name!r} found no solution ({out.message}) although the "
            f"stage is feasible (phase-1 violation {t_star:.2g}); try another back end",
            infeasibility=max(t_star, 0.0),
        )
    active = np.flatnonzero(res >= t_star - thr)
    labels = ", ".join(problem.row_labels[i] for i in active)
    return StageResult(
        status=StageStatus.INFEASIBLE,
        y=None,
        objective=None,
        max_violation=None,
        active=active,
        solver=name,
        solve_time=time.perf_counter() - t0,
        infeasibility=t_star,
        message=f"stage LP infeasible: the least-violating point misses by {t_star:.3g} "
        f"(units of y); binding there: {labels}",
    )


def solve_u_interval(problem: StageProblem, x: float, solver: str = "auto") -> UInterval:
    """Feasible path accelerations u at a fixed x = ṡ² (the forward-pass query).

    For k = 0 the interval comes from the rows directly
    (:func:`~topp_human.solver.stage.u_interval` on :attr:`StageProblem.constraint_rows`,
    exact); for k > 0 from two LPs (min u and max u with x fixed) with the named back end.

    Parameters
    ----------
    problem : StageProblem
        The stage; its x bounds are checked at x, its next-x bounds bound u.
    x : float
        Squared path velocity ṡ² [1/s²].
    solver : str
        Back end for k > 0 ("auto": :data:`DEFAULT_BACKEND`); ignored for k = 0.

    Returns
    -------
    UInterval
        (lo, hi, feasible) in [1/s²]; for k > 0 an infeasible stage gives
        (+inf, −inf, False).
    """
    x = float(x)
    if problem.k == 0:
        A, b = problem.constraint_rows
        return u_interval(A, b, x)
    fixed = StageProblem(
        problem.G,
        problem.h,
        problem.delta,
        x_lo=x,
        x_hi=x,
        xn_lo=problem.xn_lo,
        xn_hi=problem.xn_hi,
        z_bound=problem.z_bound,
        ux_bound=problem.ux_bound,
    )
    name = _resolve(solver, problem.k)
    e = np.zeros(problem.n)
    e[0] = 1.0
    hi = solve_stage(fixed, e, name)
    if hi.status is StageStatus.INFEASIBLE:
        return UInterval(math.inf, -math.inf, False)
    lo = solve_stage(fixed, -e, name)
    for res, what in ((hi, "max"), (lo, "min")):
        if res.status is StageStatus.FAILED:
            res.raise_for_status(f"{what} u at x = {x:g}")
    u_hi = math.inf if hi.status is StageStatus.UNBOUNDED else hi.u
    u_lo = -math.inf if lo.status is StageStatus.UNBOUNDED else lo.u
    return UInterval(u_lo, u_hi, True)


# ------------------------------------------------------------------------------------------
# Projection onto (u, x)
# ------------------------------------------------------------------------------------------


def project_to_ux(
    G,
    h,
    *,
    z_bound: float = DEFAULT_Z_BOUND,
    ux_bound: float = PROJECTION_UX_BOUND,
    solver: str = "auto",
    tol: float = LP2D_TOL,
    max_lps: int | None = None,
) -> tuple[np.ndarray, np.ndarray]:
    """Project {y : G·y ≤ h, |z_j| ≤ z_bound} onto (u, x) as a polygon G2·(u, x) ≤ h2.

    Method (support-function iteration, after Bretl & Lall's polygon projection): three
    support LPs (directions 120° apart) give a triangle inside the projection; for each edge of
    the inner polygon not yet confirmed, one LP in the edge's outward normal either confirms it
    as a facet (the support value equals the edge offset, within ``tol``) or returns a new
    extreme point, inserted between the edge's ends. This ends after about 2·(number of facets)
    + 1 LPs and is exact up to the LP back end (use a vertex-exact one). Every later TOPP-RA
    query on the stage is then a k = 0 problem for the exact solver.

    Since z is boxed, the projection is unbounded exactly when {d : G[:, :2]·d ≤ 0} ≠ {0},
    which is checked first. A bounded projection (the usual stage, and always after adding
    x ≥ 0 and bounds on x and u) needs no artificial box and is exact. An unbounded one is
    computed with the box |u|, |x| ≤ ux_bound, whose facets are then dropped, so it is
    returned as unbounded provided all its vertices lie well inside the box; this case is less
    robust (points on the box are accurate to ~1e-12·ux_bound only). x ≥ 0 is *not* added
    (:func:`project_stage` adds it).

    Parameters
    ----------
    G : array_like, shape (m, 2 + k)
        Rows on [u, x, z_1..z_k].
    h : array_like, shape (m,)
        Right-hand sides.
    z_bound : float
        Bound on each |z_j| (units of z), a genuine constraint here.
    ux_bound : float
        Artificial box on u and x [1/s²] for unbounded projections
        (:data:`PROJECTION_UX_BOUND`).
    solver : str
        LP back end for k > 0 ("auto": :data:`DEFAULT_BACKEND`); k = 0 uses the exact solver.
        A support LP that fails is repeated with "scipy".
    tol : float
        Relative tolerance of the facet test (raised to 10× the back end's accuracy).
    max_lps : int, optional
        Cap on the number of support LPs (default 4·(m + 4) + 8).

    Returns
    -------
    G2 : ndarray, shape (p, 2)
        Unit outward normals of the facets on (u, x), counter-clockwise; p = 0 when the
        projection is the whole plane.
    h2 : ndarray, shape (p,)
        Offsets [1/s²]. An empty projection is returned as the single row 0·(u, x) ≤ −1.

    Raises
    ------
    SolverError
        The back end failed on a support LP.
    ConvergenceError
        More than ``max_lps`` support LPs were needed (an inexact back end).
    """
    G = np.asarray(G, dtype=float)
    h = np.asarray(h, dtype=float)
    if G.ndim != 2 or G.shape[1] < 2 or h.shape != (G.shape[0],):
        raise ConfigError(f"project_to_ux needs G (m, 2 + k) and h (m,); got {G.shape}, {h.shape}")
    m, n = G.shape
    # z is boxed, so the recession cone of the projection is {d : G[:, :2]·d ≤ 0}; when it is
    # {0} the projection is bounded and the support LPs need no artificial box (whose size
    # would otherwise set the absolute accuracy of every support point near it)
    bounded = _recession_cone_is_zero(G[:, :2])
    B = math.inf if bounded else float(ux_bound)
    support = _Support(G, h, z_bound, B, solver)
    accuracy = support.accuracy
    ftol = max(tol, 10.0 * accuracy)
    cap = max_lps if max_lps is not None else 4 * (m + 4) + 8
    lps = 0

    pts: list[np.ndarray] = []
    for ang in (0.0, 2.0 * math.pi / 3.0, 4.0 * math.pi / 3.0):
        d = np.array([math.cos(ang), math.sin(ang)])
        p = support(d)
        lps += 1
        if p is None:
            if support.name not in (EXACT, "scipy") and (
                _Support(G, h, z_bound, B, "scipy")(d) is not None
            ):
                raise SolverError(f"support LP failed with back end {support.name!r}")
            return np.zeros((1, 2)), np.array([-1.0])
        pts.append(p)

    def scale(*ps):  # tolerances are local: a far point must not blur the rest
        return 1.0 + max(float(np.abs(p).max()) for p in ps)

    def same(a, b):
        return float(np.abs(a - b).max()) <= ftol * scale(a, b)

    pts = _dedupe(pts, same)
    if len(pts) == 1:
        p = pts[0]
        return np.array([[1.0, 0.0], [-1.0, 0.0], [0.0, 1.0], [0.0, -1.0]]), np.array(
            [p[0], -p[0], p[1], -p[1]]
        )
    confirmed = [False] * len(pts)
    normals: list[np.ndarray | None] = [None] * len(pts)
    while not all(confirmed):
        i = confirmed.index(False)
        a, b = pts[i], pts[(i + 1) % len(pts)]
        e = b - a
        nrm = np.array([e[1], -e[0]]) / math.hypot(e[0], e[1])
        off = float(nrm @ a)
        if lps >= cap:
            raise ConvergenceError(
                f"projection onto (u, x) needed more than {cap} support LPs with back end "
                f"{support.name!r}; use a vertex-exact back end (daqp_direct, highs, scipy)"
            )
        q = support(nrm)
        lps += 1
        if q is None:
            raise SolverError(f"support LP failed with back end {support.name!r}")
        if float(nrm @ q) <= off + ftol * scale(a, b, q) or any(same(q, p) for p in pts):
            confirmed[i] = True
            normals[i] = nrm
        else:
            pts.insert(i + 1, q)
            confirmed.insert(i + 1, False)
            normals.insert(i + 1, None)
    # merge collinear consecutive edges into (normal, start, end)
    merged: list[tuple[np.ndarray, np.ndarray, np.ndarray]] = []
    for i, nrm in enumerate(normals):
        a, b = pts[i], pts[(i + 1) % len(pts)]
        if merged and float(merged[-1][0] @ nrm) >= 1.0 - 1e-12:
            merged[-1] = (merged[-1][0], merged[-1][1], b)
        else:
            merged.append((nrm, a, b))
    if len(merged) > 2 and float(merged[0][0] @ merged[-1][0]) >= 1.0 - 1e-12:
        _, a, _ = merged.pop()
        merged[0] = (merged[0][0], a, merged[0][2])
    facets = [(nrm, float(nrm @ a)) for nrm, a, b in merged if not _on_box(nrm, a, b, B)]
    if len(merged) == 2:
        # a segment from a to b: add the two end caps
        _, a, b = merged[0]
        e = (b - a) / math.hypot(*(b - a))
        facets += [(e, float(e @ b)), (-e, float(-e @ a))]
    if not facets:
        return np.zeros((0, 2)), np.zeros(0)
    G2 = np.array([f[0] for f in facets])
    h2 = np.array([f[1] for f in facets])
    logger.debug("projected %d rows (k = %d) onto %d facets with %d LPs", m, n - 2, len(h2), lps)
    return G2, h2


def _dedupe(pts, same):
    out = []
    for p in pts:
        if not out or not same(p, out[-1]):
            out.append(p)
    if len(out) > 1 and same(out[0], out[-1]):
        out.pop()
    return out


def _on_box(nrm, a, b, B):
    """Tell whether the edge a→b (outward normal nrm) is an artefact of the artificial box.

    That is an edge along a side of the box (both ends on the side within 1e-6·B, the normal
    that of the side within 1e-6: an edge a few units long at coordinates ~B has a normal
    accurate to ~1e-9 only), or a short edge (≤ 1e-3·B) with both ends near the box boundary,
    which cuts a box corner within the facet tolerance. Real facets of a projection whose
    vertices lie well inside the box are neither.
    """
    if not math.isfinite(B):
        return False
    near = 1e-6 * B

    def on_boundary(p):
        return B - max(abs(p[0]), abs(p[1])) <= near

    if on_boundary(a) and on_boundary(b) and math.hypot(*(b - a)) <= 1e-3 * B:
        return True
    for j in range(2):
        for sgn in (1.0, -1.0):
            on_side = abs(sgn * a[j] - B) <= near and abs(sgn * b[j] - B) <= near
            if on_side and sgn * nrm[j] >= 1.0 - 1e-6:
                return True
    return False


def _recession_cone_is_zero(A: np.ndarray) -> bool:
    """Tell whether {d ∈ R² : A·d ≤ 0} = {0}, i.e. the row normals positively span the plane."""
    h0 = np.zeros(A.shape[0])
    for c in ((1.0, 0.0), (-1.0, 0.0), (0.0, 1.0), (0.0, -1.0)):
        r = _lp2d_result(np.array(c), A, h0, LP2D_TOL, 0.0)
        if r.status is not StageStatus.OPTIMAL:
            return False
    return True


class _Support:
    """Support point of the projection in a direction d: argmax d·(u, x).

    B is the artificial box on |u|, |x| (math.inf: none, for a bounded projection).
    """

    def __init__(self, G, h, z_bound, B, solver):
        G, h = np.array(G, dtype=float), np.array(h, dtype=float)  # writable copies
        self.G, self.h, self.B = G, h, B
        m, n = G.shape
        self.n = n
        box_rows = np.vstack([np.eye(2), -np.eye(2)]) if math.isfinite(B) else np.zeros((0, 2))
        box_rhs = np.full(box_rows.shape[0], B)
        if n == 2:
            self.name = EXACT
            self.accuracy = 1e-12
            self.A = np.vstack([G, box_rows])
            self.b = np.concatenate([h, box_rhs])
            self.backend = None
        else:
            self.backend = get_backend(_resolve(solver, n - 2))
            self.name = self.backend.name
            self.accuracy = self.backend.accuracy
            self.lb = np.concatenate([[-B, -B], np.full(n - 2, -float(z_bound))])
            self.ub = np.concatenate([[B, B], np.full(n - 2, float(z_bound))])
            pad = np.zeros((box_rows.shape[0], n - 2))
            self.rows = np.vstack([G, np.eye(n)[2:], -np.eye(n)[2:], np.hstack([box_rows, pad])])
            self.rhs = np.concatenate([h, self.ub[2:], -self.lb[2:], box_rhs])
            if self.backend.sparse:
                import scipy.sparse as spa

                self.P, self.Gq = spa.csc_matrix((n, n)), spa.csc_matrix(G)
            else:
                self.P, self.Gq = np.zeros((n, n)), G

    def __call__(self, d: np.ndarray) -> np.ndarray | None:
        if self.backend is None:
            r = _lp2d_result(d, self.A, self.b, LP2D_TOL, time.perf_counter())
            return r.y.copy() if r.y is not None and r.found else None
        import qpsolvers

        c = np.zeros(self.n)
        c[:2] = d
        qp = qpsolvers.Problem(self.P, -c, self.Gq, self.h, lb=self.lb, ub=self.ub)
        out = _call(self.backend, qp, None)
        backend = self.backend
        if not out.found and backend.name != "scipy":
            # a boxed support LP cannot be unbounded: DAQP's exit flag -3 here is numerical
            logger.debug(
                "support LP failed with %s (%s); retrying with scipy", backend.name, out.message
            )
            backend = get_backend("scipy")
            out = _call(
                backend,
                qpsolvers.Problem(
                    np.zeros((self.n, self.n)), -c, self.G, self.h, lb=self.lb, ub=self.ub
                ),
                None,
            )
        if not out.found:
            return None
        y = out.y
        # snap the point onto its active rows unless the back end is exact to rounding: points
        # of one face that are off by 1e-9 tilt the edge normals, and the iteration can then
        # cycle; near the artificial box every back end is only accurate relative to B
        far = max(abs(y[0]), abs(y[1])) > 1e-3 * self.B
        if not backend.vertex_exact or backend.accuracy > 1e-12 or far:
            y2 = _polish(y, self.rows, self.rhs, c, backend.accuracy)
            y = y if y2 is None else y2
        return np.array(y[:2])


def project_stage(
    problem: StageProblem, solver: str = "auto", *, ux_bound: float = PROJECTION_UX_BOUND
) -> StageProblem:
    """Project a stage onto (u, x): the k = 0 stage with the same bounds.

    The rows x ≥ 0 and x ≤ x_hi (when given), which the stage imposes anyway, are projected
    along with G: they often make the projection bounded, hence exact and robust.

    Parameters
    ----------
    problem : StageProblem
        A stage with extra variables (k > 0; k = 0 is returned with redundant rows removed).
    solver : str
        Back end of the support LPs (see :func:`project_to_ux`).
    ux_bound : float
        Artificial box of an unbounded projection [1/s²], see :func:`project_to_ux`.

    Returns
    -------
    StageProblem
        Same Δ and bounds, rows on (u, x) only, so that ``solve_stage(..., "exact")`` applies.
    """
    n = problem.n
    extra = [np.eye(n)[1] * -1.0]
    rhs = [0.0]
    if not math.isnan(problem.x_hi):
        extra.append(np.eye(n)[1])
        rhs.append(problem.x_hi)
    G = np.vstack([problem.G, extra])
    h = np.concatenate([problem.h, rhs])
    G2, h2 = project_to_ux(G, h, z_bound=problem.z_bound, ux_bound=ux_bound, solver=solver)
    return StageProblem(
        G2,
        h2,
        problem.delta,
        x_lo=problem.x_lo,
        x_hi=problem.x_hi,
        xn_lo=problem.xn_lo,
        xn_hi=problem.xn_hi,
        z_bound=problem.z_bound,
        ux_bound=problem.ux_bound,
    )
