"""Stage LP back ends: one problem, one convention, chosen by name.

Every stage LP of the TOPP-RA passes is

    minimise c·y   subject to   G·y ≤ h,   |y_j| ≤ LP_BOX for every j,

with y a stacked vector of one stage, for example y = [u, x, z_start, z_end, d] (s̈ [1/s²],
ṡ² [1/s²], free contact-force components [N], s̈ half-difference [1/s²], see
:mod:`topp_human.solver.assembly`), or a sub-vector of it at a fixed x. "Largest x" is
c = [0, −1, 0, ...]. The box :data:`LP_BOX` keeps every LP bounded, so the answer is an
optimal y or "infeasible"; the stage rows bound every physical variable far inside the box,
and an optimum on it means that the LP without it is unbounded. c, G and h must be finite
(not checked: the stage rows are).

A back end (:class:`Backend`) answers ``solve(c, G, h) -> LPResult``. They are registered by
name (:func:`register_backend`, :func:`get_backend`, :func:`available_backends`):

``"exact"``
    :func:`~topp_human.solver.lp2d.solve_lp2d`: two variables only; exact vertex and exact
    infeasibility, no dependency.
``"daqp_direct"``
    DAQP (dual active set, C) called in its own array layout, without building a
    ``qpsolvers.Problem``: the qpsolvers wrapper costs about as much as DAQP itself here.
``"scipy"``
    ``scipy.optimize.linprog(method="highs")``; always installed.
any name in ``qpsolvers.available_solvers``
    through ``qpsolvers.solve_problem`` with P = 0 ("daqp", "highs", "clarabel", "osqp",
    "proxqp", ...), imported lazily; ``csc_matrix`` input for the sparse solvers.

:class:`LPSolver` solves by name; ``"auto"`` chooses by the LP's size: two variables (the
forward steps of single support, in (s̈, d)) by "exact", larger ones by "daqp_direct", or by
"scipy" when DAQP is not installed. A back end's answer other than OPTIMAL is confirmed by
"scipy" (HiGHS) unless the back end is :attr:`Backend.trusted`, so a failing back end cannot
make a feasible stage look infeasible; so is an OPTIMAL point that violates its own rows by
more than ten times the back end's accuracy (:func:`row_excess`, relative to each row's size):
DAQP was seen to return the optimal objective on a degenerate vertex (five rows active among
four variables) with its free force components off, violating a torque row by 2e-5 N·m
(9e-5 relatively), which the fixed point's exact re-check then rejected at every redo.
Before HiGHS, DAQP tries once more with a stronger proximal term
(:meth:`DAQPBackend.solve_retry`), whose point is kept only if it meets its rows and is
certified optimal (:func:`kkt_certified`); an "infeasible" verdict is always HiGHS's.

Accuracy of the returned point by back end (the larger of its objective gap and its largest
normalised row violation, relative to 1 + ‖y‖∞, on random stage LPs; measured by
``benchmarks/stage_solvers.py``, checked by ``tests/test_stage.py``):

==============  ==============  ======================================================
back end        accuracy        notes
==============  ==============  ======================================================
exact           ≤ 1e-15         vertex; two variables only
daqp(_direct)   ≤ 1e-9          P = 0 selects DAQP's LP mode, run with eta_prox = 1e-12
                                (the default 1e-6 was seen to stop 1e-6 short of the
                                optimum, on a face)
scipy, highs    ≤ 1e-15         simplex vertex
clarabel        ~1e-9           interior point: strictly feasible, short of the optimum
osqp            ~1e-5           ADMM, eps 1e-5; often stops at max_iter with the box
                                (FAILED, then HiGHS answers). Not recommended
others          untested        dense input (csc for sparse solvers), P = 0
==============  ==============  ======================================================
"""

from __future__ import annotations

import enum
import importlib.util
import logging
import warnings
from dataclasses import dataclass

import daqp
import numpy as np
from scipy.optimize import linprog
from scipy.sparse import csc_matrix

from ..errors import ConfigError, SolverError, ToppHumanError
from .lp2d import solve_lp2d

__all__ = [
    "DEFAULT_BACKEND",
    "FEASIBILITY_FACTOR",
    "LP_BOX",
    "Backend",
    "DAQPBackend",
    "ExactBackend",
    "HiGHSBackend",
    "LPResult",
    "LPSolver",
    "LPStatus",
    "QPSolversBackend",
    "available_backends",
    "get_backend",
    "kkt_certified",
    "meets_rows",
    "register_backend",
    "row_excess",
]

logger = logging.getLogger(__name__)

LP_BOX = 1.0e7
"""Box |y_j| ≤ LP_BOX on every stage-LP variable [SI units of y_j]: ṡ² ≤ 1e7 /s² is ṡ ≈ 3e3 /s,
a step of 0.3 ms; real values of s̈ and ṡ² are below 1e4 and contact forces below 1e5 N."""

DEFAULT_BACKEND = "daqp_direct"
"""Back end of ``"auto"`` for LPs of more than two variables, if DAQP is installed (otherwise
"scipy", about 60 times slower per call)."""

DAQP_NO_BOUND = 1e30
"""DAQP's value for "no bound"."""


class LPStatus(str, enum.Enum):
    """Outcome of a stage LP."""

    OPTIMAL = "optimal"
    """An optimal point was found (:attr:`LPResult.y`)."""
    INFEASIBLE = "infeasible"
    """No point satisfies the rows (the box makes every stage LP bounded)."""
    FAILED = "failed"
    """The back end gave no verdict (iteration limit, numerical trouble)."""


@dataclass(frozen=True, eq=False)
class LPResult:
    """Result of one stage LP (immutable; ``y`` is read-only).

    Parameters
    ----------
    status : LPStatus
        Outcome.
    y : ndarray, shape (n,), or None
        The optimal point (same layout and units as the LP's y) when OPTIMAL, else None.
    solver : str
        Name of the back end that produced the result.
    message : str
        What the back end reported, when it is not a plain optimum.
    """

    status: LPStatus
    y: np.ndarray | None
    solver: str
    message: str = ""

    def __post_init__(self):
        if self.y is not None:
            self.y.setflags(write=False)

    @property
    def found(self) -> bool:
        """True when an optimal point was found."""
        return self.status is LPStatus.OPTIMAL


class Backend:
    """A named stage-LP back end: subclass it, set the attributes, override :meth:`solve`.

    Attributes
    ----------
    name : str
        Registry name.
    description : str
        One line for listings.
    requires : str or None
        Module that must be importable for the back end to be available (None: always).
    trusted : bool
        Its INFEASIBLE verdict is final and its points are used as they are; otherwise
        :class:`LPSolver` asks "scipy" to confirm every answer other than OPTIMAL, and every
        OPTIMAL point outside its rows (:data:`FEASIBILITY_FACTOR`).
    accuracy : float
        Typical largest normalised row violation of its points, relative to 1 + ‖y‖∞.
    """

    name: str = ""
    description: str = ""
    requires: str | None = None
    trusted: bool = False
    accuracy: float = 1e-9

    def solve(self, c: np.ndarray, G: np.ndarray, h: np.ndarray) -> LPResult:
        """Minimise c·y subject to G·y ≤ h and |y_j| ≤ :data:`LP_BOX`.

        Parameters
        ----------
        c : ndarray, shape (n,)
            Objective (float, finite).
        G : ndarray, shape (m, n)
            Rows (float, finite).
        h : ndarray, shape (m,)
            Right-hand sides (float, finite).

        Returns
        -------
        LPResult
            ``solver`` is :attr:`name`.
        """
        raise NotImplementedError


class ExactBackend(Backend):
    """The exact two-variable solver (:func:`~topp_human.solver.lp2d.solve_lp2d`)."""

    name = "exact"
    description = "exact two-variable solver (cutting plane, vertex enumeration)"
    trusted = True
    accuracy = 1e-15

    def solve(self, c, G, h):  # noqa: D102 (see Backend.solve)
        if G.shape[1] != 2:
            others = ", ".join(repr(n) for n in available_backends() if n != self.name)
            raise SolverError(
                f"stage solver 'exact' solves LPs of two variables; this one has {G.shape[1]}. "
                f"Choose 'auto' or one of {others}."
            )
        y = solve_lp2d(c, G, h, LP_BOX)
        if y is None:
            return LPResult(LPStatus.INFEASIBLE, None, self.name, "no point satisfies the rows")
        return LPResult(LPStatus.OPTIMAL, y, self.name)


class DAQPBackend(Backend):
    """DAQP in its own layout: ``blower <= [y; G y] <= bupper``, the box first.

    Fresh writable arrays on each call, as DAQP's interface requires; the box is
    ±:data:`LP_BOX` and the rows have no lower bound (:data:`DAQP_NO_BOUND`).
    """

    name = "daqp_direct"
    description = "DAQP dual active set, called in its own array layout"
    requires = "daqp"
    accuracy = 1e-9
    _fixed: dict = {}  # (m, n) -> (box, blower) of solve_raw (DAQP does not write them)
    options = {"eta_prox": 1e-12}
    """DAQP solves an LP (P = 0) by proximal-point iterations that stop when the iterates move
    less than ``eta_prox`` (default 1e-6); with the default, random stage LPs were seen to end
    1e-6 (relative) short of the optimum, on a face; 1e-12 gives vertices and is no slower."""

    def solve_raw(self, c, G, h):
        """DAQP's exit flag and point on float64 arrays c (n,), G (m, n), h (m,), without an
        :class:`LPResult` (the passes' fast path, :meth:`LPSolver.solve_point`): the same
        call as :meth:`solve`, with the arrays that do not change between calls (the zero
        Hessian, the box's bounds, the rows' missing lower bounds) built once per shape."""
        m, n = G.shape
        fixed = self._fixed.get((m, n))
        if fixed is None:
            blower = np.full(n + m, -DAQP_NO_BOUND)
            blower[:n] = -LP_BOX
            fixed = self._fixed[(m, n)] = (np.full(n, LP_BOX), blower)
        box, blower = fixed
        y, _, exitflag, _ = daqp.solve(
            np.zeros((n, n)),
            c,
            G,
            np.concatenate((box, h)),
            blower,
            np.zeros(n + m, dtype=np.intc),
            **self.options,
        )
        return exitflag, y

    retry_options = {"eta_prox": 1e-12, "eps_prox": 1e-3}
    """The second try's settings (:meth:`solve_retry`): a stronger proximal term (``eps_prox``,
    the weight of ``|y - y_k|²`` in each proximal iteration; DAQP chooses its own for an LP
    otherwise)."""

    def solve_retry(self, c, G, h):
        """A second DAQP solve with a stronger proximal term (:attr:`retry_options`): the
        optimal y (shape (n,)), or None when DAQP finds none or its point is not certified.

        DAQP with :attr:`options` reports "infeasible" on LPs whose admissible set is a point
        to rounding: a forward step of double support from a state on the top of its
        controllable set, where the backward pass's optimum put it (15 of the default verified
        solve's 1,648 stage LPs, each then solved by HiGHS at about 2.4 ms). The stronger
        proximal term solves 13 of them, their objective equal to HiGHS's to 1e-16 relative.

        The point is returned only when it meets its rows (the check of :meth:`LPSolver.solve`:
        the absolute residual, or each row relative to its size, within
        :data:`FEASIBILITY_FACTOR` times :attr:`accuracy`) and DAQP's multipliers λ certify it
        (:func:`kkt_certified`). Otherwise the caller asks HiGHS, as before.
        """
        y, exitflag, info = self._daqp(c, G, h, self.retry_options)
        if exitflag <= 0:
            return None
        if not meets_rows(G, h, y, FEASIBILITY_FACTOR * self.accuracy):
            return None
        return y if kkt_certified(c, G, h, y, info["lam"]) else None

    @staticmethod
    def _daqp(c, G, h, options):
        """DAQP on ``minimise c·y s.t. G y <= h`` with every variable in the LP box (the
        bounds first, then the rows, as DAQP takes them): ``(y, exitflag, info)``."""
        m, n = G.shape
        bupper = np.empty(n + m)
        bupper[:n] = LP_BOX
        bupper[n:] = h
        blower = np.full(n + m, -DAQP_NO_BOUND)
        blower[:n] = -LP_BOX
        y, _, exitflag, info = daqp.solve(
            np.zeros((n, n)),
            np.array(c, dtype=float),
            np.array(G, dtype=float),
            bupper,
            blower,
            np.zeros(n + m, dtype=np.intc),
            **options,
        )
        return y, exitflag, info

    def solve(self, c, G, h):  # noqa: D102 (see Backend.solve)
        y, exitflag, _ = self._daqp(c, G, h, self.options)
        if exitflag > 0:
            return LPResult(LPStatus.OPTIMAL, y, self.name)
        status = LPStatus.INFEASIBLE if exitflag == -1 else LPStatus.FAILED
        return LPResult(status, None, self.name, f"DAQP exit flag {exitflag}")


#: The HiGHS methods tried in turn until one gives a verdict (optimal or infeasible).
HIGHS_ATTEMPTS = (
    ("highs", {}),
    ("highs-ipm", {}),
    ("highs-ds", {"presolve": False}),
)


class HiGHSBackend(Backend):
    """``scipy.optimize.linprog(method="highs")``, HiGHS with its default tolerances."""

    name = "scipy"
    description = "scipy.optimize.linprog, HiGHS simplex"
    trusted = True
    accuracy = 1e-12

    def solve(self, c, G, h):  # noqa: D102 (see Backend.solve)

        messages = []
        # HiGHS' default (dual simplex after presolve) first; on a numerical failure (no
        # verdict, e.g. "model status Unknown" on a nearly degenerate stage) its interior point
        # method, then the dual simplex without presolve
        for method, options in HIGHS_ATTEMPTS:
            res = linprog(
                c, A_ub=G, b_ub=h, bounds=(-LP_BOX, LP_BOX), method=method, options=options
            )
            if res.status == 0:
                return LPResult(LPStatus.OPTIMAL, np.asarray(res.x, dtype=float), self.name)
            if res.status == 2:
                return LPResult(LPStatus.INFEASIBLE, None, self.name, str(res.message))
            messages.append(f"{method}: {res.message}")
        return LPResult(LPStatus.FAILED, None, self.name, "; ".join(messages))


#: qpsolvers name -> pip package that provides it.
QPSOLVERS_PIP = {
    "clarabel": "clarabel",
    "cvxopt": "cvxopt",
    "daqp": "daqp",
    "ecos": "ecos",
    "gurobi": "gurobipy",
    "highs": "highspy",
    "mosek": "mosek",
    "osqp": "osqp",
    "piqp": "piqp",
    "proxqp": "proxsuite",
    "qpalm": "qpalm",
    "scs": "scs",
}

#: qpsolvers name -> (keyword options, accuracy); other solvers run with their defaults.
QPSOLVERS_TUNING = {
    "daqp": (DAQPBackend.options, 1e-9),
    "highs": ({}, 1e-12),
    "clarabel": ({}, 1e-8),
    "osqp": ({"eps_abs": 1e-5, "eps_rel": 1e-5, "max_iter": 20000, "raise_error": False}, 1e-5),
}

# warnings that repeat a status the LPResult already carries
_STATUS_WARNINGS = r"(Clarabel\.rs terminated with status|OSQP exited with status)"


class QPSolversBackend(Backend):
    """A solver of ``qpsolvers.solve_problem``, on the LP with P = 0.

    Parameters
    ----------
    name : str
        A name in ``qpsolvers.available_solvers``.
    """

    def __init__(self, name: str):
        import qpsolvers

        self.name = name
        self.requires = "qpsolvers"
        self.sparse = name in qpsolvers.sparse_solvers and name not in qpsolvers.dense_solvers
        self.options, self.accuracy = QPSOLVERS_TUNING.get(name, ({}, 1e-6))
        self.options = dict(self.options)
        if name == "osqp":
            self.options[_osqp_polish_option()] = True
        self.description = f"{name} through qpsolvers.solve_problem"

    def solve(self, c, G, h):  # noqa: D102 (see Backend.solve)
        import qpsolvers

        n = c.size
        P, Gm = np.zeros((n, n)), np.array(G, dtype=float)
        if self.sparse:
            P, Gm = csc_matrix(P), csc_matrix(Gm)
        problem = qpsolvers.Problem(
            P, np.array(c, dtype=float), Gm, np.array(h, dtype=float),
            lb=np.full(n, -LP_BOX), ub=np.full(n, LP_BOX),
        )  # fmt: skip
        with warnings.catch_warnings():
            warnings.filterwarnings("ignore", message=_STATUS_WARNINGS)
            sol = qpsolvers.solve_problem(problem, solver=self.name, **self.options)
        if sol.found and sol.x is not None and np.isfinite(sol.x).all():
            return LPResult(LPStatus.OPTIMAL, np.array(sol.x, dtype=float), self.name)
        extras = getattr(sol, "extras", None) or {}
        return LPResult(LPStatus.FAILED, None, self.name, str(extras.get("status", "not found")))


def _osqp_polish_option() -> str:
    """OSQP renamed its "polish" setting to "polishing" in version 1.0."""
    import osqp

    try:
        major = int(str(getattr(osqp, "__version__", "1")).split(".")[0])
    except ValueError:
        major = 1
    return "polishing" if major >= 1 else "polish"


# ------------------------------------------------------------------------------------------
# Registry
# ------------------------------------------------------------------------------------------

_REGISTRY: dict[str, Backend] = {}


def register_backend(backend: Backend, *, replace: bool = False) -> None:
    """Add a back end to the registry.

    Parameters
    ----------
    backend : Backend
        The back end; its ``name`` becomes a valid ``solver=`` name.
    replace : bool
        Allow replacing an existing entry of the same name.

    Raises
    ------
    ConfigError
        When the name is "auto" (reserved), or taken and ``replace`` is False.
    """
    if backend.name == "auto":
        raise ConfigError("back-end name 'auto' is reserved")
    if backend.name in _REGISTRY and not replace:
        raise ConfigError(
            f"a back end named {backend.name!r} is already registered; pass replace=True"
        )
    _REGISTRY[backend.name] = backend


def _installed(module: str | None) -> bool:
    return module is None or importlib.util.find_spec(module) is not None


def available_backends() -> tuple[str, ...]:
    """Back-end names usable on this installation (besides ``"auto"``).

    Returns
    -------
    tuple of str
        The registered back ends whose package is installed ("exact", "daqp_direct" when
        DAQP is installed, "scipy", ...), then ``qpsolvers.available_solvers``.
    """
    import qpsolvers

    names = [n for n, b in _REGISTRY.items() if _installed(b.requires)]
    names += [n for n in qpsolvers.available_solvers if n not in names]
    return tuple(names)


def get_backend(name: str) -> Backend:
    """Look a back end up by name (qpsolvers solvers are wrapped on first use).

    Parameters
    ----------
    name : str
        A name from :func:`available_backends`.

    Returns
    -------
    Backend
        The back end.

    Raises
    ------
    SolverError
        When the name is unknown or its package is not installed; the message lists the
        available names and the pip command that adds the missing one.
    """
    backend = _REGISTRY.get(name)
    if backend is not None:
        if not _installed(backend.requires):
            raise _not_found(name, backend.requires)
        return backend
    import qpsolvers

    if name not in qpsolvers.available_solvers:
        raise _not_found(name, QPSOLVERS_PIP.get(name))
    backend = QPSolversBackend(name)
    _REGISTRY[name] = backend
    return backend


def _not_found(name: str, pip: str | None) -> SolverError:
    hint = (
        f"install it with `pip install {pip}`"
        + (f" (or `pip install qpsolvers[{name}]`)" if name in QPSOLVERS_PIP else "")
        if pip
        else f"if {name!r} is a qpsolvers solver, `pip install qpsolvers[{name}]` adds it"
    )
    valid = ", ".join(repr(n) for n in ("auto", *available_backends()))
    return SolverError(
        f"solver = {name!r} is not an available stage LP back end; valid here: {valid}; {hint}."
    )


register_backend(ExactBackend())
register_backend(DAQPBackend())
register_backend(HiGHSBackend())


# ------------------------------------------------------------------------------------------
# Solving by name
# ------------------------------------------------------------------------------------------


class LPSolver:
    """Stage LPs by back-end name, with the HiGHS confirmation of every "not found" (and of
    every "optimal" point that violates its rows).

    Parameters
    ----------
    solver : str, default "auto"
        ``"auto"``: "exact" for LPs of two variables, :data:`DEFAULT_BACKEND` (or "scipy"
        without DAQP) for larger ones; or a name of :func:`available_backends`, used for every
        LP.

    Raises
    ------
    SolverError
        When the name is not available (see :func:`get_backend`).
    """

    def __init__(self, solver: str = "auto"):
        self.name = solver
        if solver == "auto":
            self._pair = get_backend("exact")
            large = DEFAULT_BACKEND
            if not _installed(_REGISTRY[large].requires):
                logger.info("DAQP is not installed (`pip install daqp`); stage LPs use scipy")
                large = "scipy"
            self._large = get_backend(large)
        else:
            self._pair = self._large = get_backend(solver)
        self._confirm = get_backend("scipy")

    def backend_for(self, n: int) -> Backend:
        """The back end used for LPs of ``n`` variables."""
        return self._pair if n == 2 else self._large

    def solve_point(self, c, G, h):
        """The optimal y of :meth:`solve` (read-only), or None when it is INFEASIBLE.

        The passes' fast path, for float64 arrays c (n,), G (m, n) (writable: DAQP reads
        them in place) and h (m,): the answer of :meth:`solve`, without building an
        :class:`LPResult` where the back end is DAQP or the exact solver and its answer is
        an optimum within its rows; everything else (a verdict to confirm, a point outside
        its rows, another back end) goes through :meth:`solve`.

        Raises
        ------
        SolverError
            When no back end gives a verdict (FAILED).
        """
        n = G.shape[1]
        backend = self._pair if n == 2 else self._large
        if type(backend) is DAQPBackend:
            flag, y = backend.solve_raw(c, G, h)
            tol = FEASIBILITY_FACTOR * backend.accuracy
            # :meth:`solve`'s check of an optimum on this point, without solving the LP again
            if flag > 0 and meets_rows(G, h, y, tol):
                y.setflags(write=False)
                return y
        elif type(backend) is ExactBackend:
            y = solve_lp2d(c, G, h, LP_BOX)
            if y is not None:
                y.setflags(write=False)
            return y
        res = self.solve(c, G, h)
        if res.status is LPStatus.OPTIMAL:
            return res.y
        if res.status is LPStatus.INFEASIBLE:
            return None
        raise SolverError(f"stage LP: {res.solver} gave no verdict ({res.message})")

    def unconfirmed(self, c, G, h):
        """The back end's own optimal y (shape (n,), read-only), or None: no check of the
        point against its rows, no second try, no HiGHS confirmation.

        For callers that check the point themselves and take it only where it certifies what
        they need (:func:`topp_human.result._best_distribution`: a force distribution that
        meets every row); anywhere else, :meth:`solve_point` or :meth:`solve`. Arrays as for
        :meth:`solve_point` (float64, G writable). None where the back end reports anything
        but an optimum, or raises.
        """
        backend = self.backend_for(G.shape[1])
        if type(backend) is DAQPBackend:
            flag, y = backend.solve_raw(c, G, h)
            if flag <= 0:
                return None
        else:
            res = _optimal_or_none(backend, c, G, h)
            if res is None:
                return None
            y = np.array(res.y, dtype=float)
        y.setflags(write=False)
        return y

    def solve(self, c, G, h) -> LPResult:
        """Minimise c·y subject to G·y ≤ h and |y_j| ≤ :data:`LP_BOX`.

        Parameters
        ----------
        c : array_like, shape (n,)
            Objective (finite).
        G : array_like, shape (m, n)
            Rows (finite).
        h : array_like, shape (m,)
            Right-hand sides (finite).

        Returns
        -------
        LPResult
            The chosen back end's result when it is trusted, or OPTIMAL at a point that meets
            the rows to :data:`FEASIBILITY_FACTOR` times its accuracy (:func:`row_excess`);
            otherwise the result of "scipy", which confirms or corrects it (the back end's own
            point is kept if HiGHS gives no verdict either).

        Raises
        ------
        ConfigError
            On inconsistent shapes.
        SolverError
            When a back end raises (chained).
        """
        c = np.asarray(c, dtype=float)
        G = np.asarray(G, dtype=float)
        h = np.asarray(h, dtype=float)
        if G.ndim != 2 or c.shape != (G.shape[1],) or h.shape != (G.shape[0],):
            raise ConfigError(
                f"a stage LP needs c (n,), G (m, n), h (m,); got {c.shape}, {G.shape}, {h.shape}"
            )
        backend = self.backend_for(G.shape[1])
        res = _run(backend, c, G, h)
        if backend.trusted:
            return res
        if res.status is LPStatus.OPTIMAL:
            if meets_rows(G, h, res.y, FEASIBILITY_FACTOR * backend.accuracy):
                return res
            excess = row_excess(G, h, res.y)
            second = _second_try(backend, c, G, h)
            if second is not None:
                return second
            # an "optimal" point outside its own rows (DAQP on a degenerate vertex was seen to
            # return the right objective with free components off by 1e-6 relatively): HiGHS
            check = _run(self._confirm, c, G, h)
            logger.debug(
                "%s: optimum violates its rows by %.3g (relative); HiGHS: %s",
                backend.name,
                excess,
                check.status.value,
            )
            if check.status is LPStatus.FAILED:  # no better answer: keep the back end's
                return res
            return LPResult(
                check.status,
                check.y,
                check.solver,
                f"{backend.name}'s optimum violated its rows by {excess:.3g} (relative); "
                f"HiGHS: {check.status.value} {check.message}".rstrip(),
            )
        second = _second_try(backend, c, G, h)
        if second is not None:
            return second
        check = _run(self._confirm, c, G, h)
        logger.debug("%s: %s; HiGHS: %s", backend.name, res.message, check.status.value)
        if check.status is LPStatus.FAILED:
            third = _third_opinion(c, G, h)
            if third is not None:
                return LPResult(
                    LPStatus.OPTIMAL,
                    third.y,
                    third.solver,
                    f"{backend.name} reported {res.status.value} ({res.message}); HiGHS: "
                    f"{check.status.value} {check.message}; {third.solver}'s optimum meets "
                    "the rows",
                )
        return LPResult(
            check.status,
            check.y,
            check.solver,
            f"{backend.name} reported {res.status.value} ({res.message}); HiGHS: "
            f"{check.status.value} {check.message}".rstrip(),
        )


#: The back end asked where the stage LP's back end and HiGHS give no verdict
#: (:func:`_third_opinion`): an interior-point method, unlike both of them.
THIRD_OPINION = "clarabel"


def _third_opinion(c, G, h):
    """:data:`THIRD_OPINION`'s OPTIMAL result where its point meets the rows (to
    :data:`FEASIBILITY_FACTOR` times its accuracy), else None (not installed, no optimum, or a
    point outside the rows: no verdict, as before).

    Seen once (a 1.94 m, 74 kg young man at friction 1.1, a forward step of double support):
    DAQP reported the LP infeasible and HiGHS's three methods stopped with an unknown status,
    on an LP that HiGHS solves once its rows are scaled to unit size, to the objective
    clarabel finds (to 1e-11 relative; ``tests/test_backend_third_opinion.py``).
    """
    if THIRD_OPINION not in available_backends():
        return None
    backend = get_backend(THIRD_OPINION)
    res = _optimal_or_none(backend, c, G, h)
    if res is None or not meets_rows(G, h, res.y, FEASIBILITY_FACTOR * backend.accuracy):
        return None
    return res


def _optimal_or_none(backend, c, G, h):
    """``backend``'s result where it is OPTIMAL, else None (another status, or the back end
    raised: :class:`SolverError` from :func:`_run`)."""
    try:
        res = _run(backend, c, G, h)
    except SolverError:
        return None
    return res if res.status is LPStatus.OPTIMAL else None


def _second_try(backend, c, G, h):
    """DAQP's certified second try (:meth:`DAQPBackend.solve_retry`) as an OPTIMAL
    :class:`LPResult`, or None (another back end, or no certified point: HiGHS decides)."""
    if not isinstance(backend, DAQPBackend):
        return None
    try:
        y = backend.solve_retry(c, G, h)
    except Exception:  # noqa: BLE001 (any failure inside DAQP: HiGHS decides, as before)
        logger.debug("DAQP's second try raised", exc_info=True)
        return None
    if y is None:
        return None
    logger.debug("%s: certified optimum on the second try (stronger proximal term)", backend.name)
    return LPResult(LPStatus.OPTIMAL, y, backend.name, "second try, stronger proximal term")


#: Tolerances of :func:`kkt_certified`: the dual residual relative to the size of its terms,
#: a multiplier's negative part relative to the largest, and the duality gap relative to
#: ``1 + |c·y|`` [-].
KKT_DUAL_TOL = 1e-10
KKT_SIGN_TOL = 1e-10
KKT_GAP_TOL = 1e-9


def kkt_certified(c, G, h, y, lam) -> bool:
    """Whether y is certified optimal for ``min c·y, G y <= h, |y_j| <= LP_BOX`` by the
    bounds that ``lam`` names active.

    ``lam`` (shape (n + m,), DAQP's layout: the n box rows, then the m rows) names the active
    bounds (its nonzero entries; a box entry's sign names the side, > 0 the upper). On them
    the multipliers are solved again (least squares, ``Nᵀ μ = -c`` with N the active rows,
    outward), so that the certificate does not rest on the accuracy of DAQP's own: y is
    certified when μ >= 0 (to :data:`KKT_SIGN_TOL` of the largest), the residual
    ``|Nᵀ μ + c|∞`` is within :data:`KKT_DUAL_TOL` of ``|c|∞ + |N|ᵀ |μ|`` (rounding), and
    the duality gap ``Σ μ_i slack_i`` within :data:`KKT_GAP_TOL` (1 + |c·y|). Then for every
    feasible y', ``c·y' >= c·y - gap`` up to the residual's rounding. An incomplete active
    set (an iterate short of the optimum) leaves a residual and is not certified.

    Parameters
    ----------
    c : ndarray, shape (n,)
    G : ndarray, shape (m, n)
    h : ndarray, shape (m,)
    y : ndarray, shape (n,)
    lam : ndarray, shape (n + m,)

    Returns
    -------
    bool
    """
    lam = np.asarray(lam, dtype=float)
    c = np.asarray(c, dtype=float)
    n = y.size
    if lam.shape != (n + G.shape[0],) or not np.all(np.isfinite(lam)):
        return False
    box = np.flatnonzero(lam[:n])
    rows = np.flatnonzero(lam[n:])
    sign = np.sign(lam[box])
    N = np.vstack([np.eye(n)[box] * sign[:, None], G[rows]])  # active rows, outward normals
    rhs = np.concatenate([np.full(box.size, float(LP_BOX)), h[rows]])
    if N.shape[0] == 0:
        return not np.any(c)
    mu = np.linalg.lstsq(N.T, -c, rcond=None)[0]
    scale = np.abs(c).max() + (np.abs(N).T.dot(np.abs(mu))).max()
    if np.abs(N.T.dot(mu) + c).max() > KKT_DUAL_TOL * scale:
        return False
    if mu.min() < -KKT_SIGN_TOL * np.abs(mu).max():
        return False
    gap = float(np.maximum(mu, 0.0).dot(np.maximum(rhs - N.dot(y), 0.0)))
    return gap <= KKT_GAP_TOL * (1.0 + abs(float(c.dot(y))))


#: An untrusted back end's OPTIMAL point whose :func:`row_excess` exceeds this multiple of
#: its :attr:`Backend.accuracy` is re-solved by "scipy" (HiGHS), as a "not found" is.
FEASIBILITY_FACTOR = 10.0


def row_excess(G, h, y) -> float:
    """Largest violation of ``G y <= h`` by a point, relative to each row's size [-].

    ``max_i max(0, (G y - h)_i) / (1 + |h_i| + sum_j |G_ij y_j|)``: the backward error of the
    row, 0 where every row holds.

    Parameters
    ----------
    G : ndarray, shape (m, n)
    h : ndarray, shape (m,)
    y : ndarray, shape (n,)

    Returns
    -------
    float
    """
    if G.shape[0] == 0:
        return 0.0
    excess = (G @ y - h) / (1.0 + np.abs(h) + np.abs(G) @ np.abs(y))
    return max(float(excess.max()), 0.0)


def meets_rows(G, h, y, tol: float) -> bool:
    """Whether a point meets ``G y <= h`` to ``tol``: ``row_excess(G, h, y) <= tol``, or the
    absolute residual ``max (G y - h) <= tol`` (the scale of each row is at least 1, so most
    points pass on the residual alone).

    The same verdict as the two checks one after the other, cheaper: a row whose residual is
    at most ``tol (1 + |h_i|)`` has a relative excess at most ``tol`` (its size is at least
    ``1 + |h_i|``), so only the other rows are sized.

    Parameters
    ----------
    G : ndarray, shape (m, n)
    h : ndarray, shape (m,)
    y : ndarray, shape (n,)
    tol : float
        Relative tolerance [-].

    Returns
    -------
    bool
    """
    if G.shape[0] == 0:
        return True
    r = G.dot(y)
    r -= h
    if r.max() <= tol:
        return True
    big = r > tol * (1.0 + np.abs(h))
    if not big.any():
        return True
    excess = r[big] / (1.0 + np.abs(h[big]) + np.abs(G[big]) @ np.abs(y))
    return float(excess.max()) <= tol


def _run(backend: Backend, c, G, h) -> LPResult:
    try:
        return backend.solve(c, G, h)
    except ToppHumanError:
        raise
    except Exception as exc:  # any failure inside a third-party solver
        raise SolverError(
            f"stage solver {backend.name!r} raised {type(exc).__name__}: {exc}"
        ) from exc
