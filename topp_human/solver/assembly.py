"""Stage problems of the whole step: constraint rows in (s̈, ṡ², extra variables).

Discretisation (trapezoidal): stage i spans [s_i, s_{i+1}] inside one phase; s̈ varies linearly
over it, from u_i - d_i at s_i to u_i + d_i at s_{i+1}, so that ṡ² = x is quadratic in s and
x_{i+1} = x_i + 2 Δ_i u_i exactly (u_i is the stage's mean s̈, as in TOPP-RA). The stage's rows
are the phase's constraints at BOTH ends: at s_i with (u_i - d_i, x_i) and at s_{i+1} with
(u_i + d_i, x_i + 2 Δ_i u_i), each end with its own free contact-force components (in DSP: two
per end). So every grid point satisfies the constraints of the stages on both sides of it,
phase boundaries included, and s̈ may jump at a grid point (a switch) but not inside a stage.
The stages' variables are

    y = [u, x, z_start (k), z_end (k), d],     k = 2 in DSP, 0 in SSP.

Why not constant s̈ per stage (d = 0, TOPP-RA's own "interpolation" scheme): along an arc where
an acceleration bound binds and moves with s, a constant s̈ must meet the tighter of its two
ends, which loses O(Δ) in s̈ all along the arc; the step time then converges to first order
(2 % at 200 stages for the default subject). With the end accelerations free the scheme is the
trapezoidal rule for ṡ²' = 2 s̈ and converges to second order (0.01 % at 100 stages;
``docs/grid-convergence.md``).

The unknowns of the equations of motion ``A w = a u + b x + c`` are eliminated: in SSP, A is
square and ``w = A^{-1}(a u + b x + c)``; in DSP (11 equations, 13 unknowns),
``w = A^+(a u + b x + c) + N z`` with N an orthonormal basis of A's null space.
"""

from __future__ import annotations

from collections import OrderedDict
from dataclasses import dataclass, fields

import numpy as np

from ..constraints import stack_rows
from ..dynamics.phases import phase_dynamics
from ..errors import InfeasibleError
from .stride import step_sources

__all__ = [
    "end_accelerations",
    "Elimination",
    "PhaseGrid",
    "Stages",
    "build_stages",
    "eliminate",
    "freeze_arrays",
    "make_grid",
    "prepare_phases",
    "PREPARED_CACHE_SIZE",
    "step_clock",
]


@dataclass(frozen=True)
class Elimination:
    """``w = Wu u + Wx x + Wc + Nz z`` at N points.

    Attributes
    ----------
    Wu, Wx, Wc : ndarray, shape (N, n_w)
    Nz : ndarray, shape (N, n_w, k)
    """

    Wu: np.ndarray
    Wx: np.ndarray
    Wc: np.ndarray
    Nz: np.ndarray

    def w(self, u, x, z=None) -> np.ndarray:
        """Unknowns at the points for given u, x (N,) and z (N, k)."""
        out = self.Wu * np.reshape(u, (-1, 1)) + self.Wx * np.reshape(x, (-1, 1)) + self.Wc
        if self.Nz.shape[2] and z is not None:
            out = out + np.einsum("njk,nk->nj", self.Nz, z)
        return out


def eliminate(dyn) -> Elimination:
    """Solve the equations of motion for the unknowns, in (u, x) and the free components."""
    A = dyn.A
    n, rows, n_w = A.shape
    rhs = np.stack([dyn.a, dyn.b, dyn.c], axis=2)  # (N, 11, 3)
    if n_w == rows:
        W = np.linalg.solve(A, rhs)
        return Elimination(W[..., 0], W[..., 1], W[..., 2], np.zeros((n, n_w, 0)))
    U, S, Vt = np.linalg.svd(A)  # A = U diag(S) Vt[:rows]
    V = np.transpose(Vt, (0, 2, 1))
    coef = np.einsum("nji,njc->nic", U, rhs) / S[:, :, None]  # (N, rows, 3)
    W = np.einsum("nwr,nrc->nwc", V[:, :, :rows], coef)
    return Elimination(W[..., 0], W[..., 1], W[..., 2], V[:, :, rows:])


@dataclass(frozen=True)
class PhaseGrid:
    """One phase's grid points, dynamics and elimination.

    Attributes
    ----------
    name : str
        The phase (``"DSP"``, ``"SSP_FF"``, ``"SSP_FR"``): which formulas of the path.
    s : ndarray, shape (n,)
        Grid points in the periodic unit's s [-]: in [0, 1] for a step, [1, 2] for the second
        step of a stride.
    dyn : PhaseDynamics
        At the local path positions ``s - offset``.
    elim : Elimination
    source : StepPath or MirroredStep, optional
        The path the dynamics were evaluated on (None: the problem's step path).
    offset : float
        ``s - dyn.s`` (0, or 1 for a stride's second step).
    label : str
        The phase's name in results (``"DSP"``, ..., ``"DSP_2"`` in a stride's second step).
    locked : tuple of str
        Toe joints locked in this phase besides the phase table's (a prosthetic side).
    """

    name: str
    s: np.ndarray
    dyn: object
    elim: Elimination
    source: object = None
    offset: float = 0.0
    label: str = ""
    locked: tuple = ()

    def __post_init__(self):
        if not self.label:
            object.__setattr__(self, "label", self.name)

    def __getstate__(self):
        """Pickled without what is kept on it for later use (the re-check's dense dynamics,
        :func:`topp_human.result._dense_dynamics`; rebuilt on use)."""
        state = self.__dict__.copy()
        state.pop("_dense_dynamics", None)
        return state

    def dynamics(self, model, path, s):
        """The phase's dynamics at other points ``s`` of the periodic unit (shape (M,))."""
        src = path if self.source is None else self.source
        return phase_dynamics(model, src, self.name, np.asarray(s) - self.offset, self.locked)


def make_grid(path, n_grid: int | dict) -> list[np.ndarray]:
    """Per-phase grids: nearly uniform in s, the phase boundaries shared by neighbouring phases
    and a grid point on each of the path's :attr:`~topp_human.path.StepPath.knots`.

    A phase is cut at its knots into pieces; its stages are shared among the pieces in
    proportion to their length (largest remainders), each piece uniform. Every piece gets at
    least one stage, so a phase asked for fewer stages than it has pieces gets one per piece.

    Parameters
    ----------
    path : StepPath
    n_grid : int or dict
        Total number of stages over the step (split over the phases in proportion to their
        length, at least 4 each), or a dict phase name -> number of stages.
    """
    knots = np.asarray(path.knots, dtype=float)
    grids = []
    for name, a, b in path.phases:
        if isinstance(n_grid, dict):
            m = int(n_grid[name])
        else:
            m = max(4, int(round(n_grid * (b - a))))
        cuts = np.concatenate([[a], knots[(knots > a) & (knots < b)], [b]])
        lengths = np.diff(cuts)
        share = lengths / (b - a) * max(m, lengths.size)
        counts = np.maximum(np.floor(share).astype(int), 1)
        order = np.argsort(-(share - np.floor(share)))
        for j in order[: max(m - counts.sum(), 0)]:
            counts[j] += 1
        pieces = [
            np.linspace(lo, hi, c + 1)[:-1]
            for lo, hi, c in zip(cuts[:-1], cuts[1:], counts, strict=True)
        ]
        grids.append(np.concatenate(pieces + [[b]]))
    return grids


@dataclass(frozen=True)
class Stages:
    """The stage problems of the whole step, in path order.

    Attributes
    ----------
    s : ndarray, shape (N + 1,)
        Grid points of the step [-] (phase boundaries once).
    delta : ndarray, shape (N,)
        Stage widths [-].
    phase_index : ndarray of int, shape (N,)
        Phase of each stage (0 DSP, 1 SSP_FF, 2 SSP_FR).
    G : list of ndarray, shape (m_i, 3 + 2 k_i)
        Rows of stage i in y = [u, x, z_start, z_end, d], ``G y <= h`` (s̈ = u - d at the
        stage's start, u + d at its end).
    h : list of ndarray, shape (m_i,)
    k : ndarray of int, shape (N,)
        Number of free force components per end of each stage.
    phases : list of PhaseGrid
    names : list of tuple of str
        Row labels per phase (the same at every point of a phase).
    """

    s: np.ndarray
    delta: np.ndarray
    phase_index: np.ndarray
    G: list
    h: list
    k: np.ndarray
    phases: list
    names: list


def prepare_phases(model, path, grids, *, steps: int = 1, locked=()) -> list:
    """Dynamics and elimination of every phase on its grid (independent of the limits).

    The fixed point of the velocity-dependent limits reuses them: only the constraint rows
    change between its iterations. They are also kept for later problems of the same body,
    path and grid (:data:`PREPARED_CACHE_SIZE` problems, keyed by :func:`_prepared_key`; a
    path not made by :func:`~topp_human.path.step_path` is not kept), their arrays
    read-only: the same PhaseGrid objects are returned, and every number computed from them
    is the one a fresh evaluation gives (``tests/test_kept_phases.py``).

    Parameters
    ----------
    model : PlanarHumanModel
    path : StepPath
    grids : list of ndarray
        Per-phase grid points of one step (from :func:`make_grid`).
    steps : {1, 2}
        One step, or a stride: the step and its mirror (:mod:`topp_human.solver.stride`), the
        second on s in [1, 2] with the same grid.
    locked : iterable of str
        Toe joints locked in every phase (:func:`~topp_human.dynamics.phases.lock_joints`).

    Returns
    -------
    list of PhaseGrid
        In path order (3 per step).
    """

    locked = tuple(locked)
    key = _prepared_key(model, path, grids, steps, locked)
    kept = _PREPARED.get(key) if key is not None else None
    if kept is not None:
        _PREPARED.move_to_end(key)
        return list(kept)
    out = []
    for src, offset, suffix in step_sources(path, steps):
        for (name, _, _), s in zip(path.phases, grids, strict=True):
            dyn = phase_dynamics(model, src, name, s, locked)
            out.append(PhaseGrid(name, s + offset, dyn, eliminate(dyn), src, offset,
                                 name + suffix, locked))  # fmt: skip
    if key is not None:
        for ph in out:  # shared by later problems: no one may write into them
            freeze_arrays(ph, ph.dyn, ph.elim)
        _PREPARED[key] = tuple(out)
        if len(_PREPARED) > PREPARED_CACHE_SIZE:
            _PREPARED.popitem(last=False)
    return out


#: How many problems' phases :func:`prepare_phases` keeps (oldest dropped first) [-]: the
#: dynamics and elimination depend on the body, the path and the grid only, so the solves of
#: one body (a population's people differ in strength alone; an ablation changes the
#: constraints) share them. A problem on 100 stages keeps about 1 MB.
PREPARED_CACHE_SIZE = 8

_PREPARED: OrderedDict = OrderedDict()


def _prepared_key(model, path, grids, steps, locked):
    """What :func:`prepare_phases`' result depends on, hashable, or None where it is not known
    (a path not made by :func:`~topp_human.path.step_path`, whose key it records): the
    path's key and its subject's segments (its fit depends on them), the model's parameters,
    the grids, ``steps`` and ``locked``."""
    path_key = getattr(path, "cache_key", None)
    subject = getattr(path, "subject", None)
    if path_key is None or subject is None:
        return None
    segments = tuple(sorted(subject.segments.items()))  # frozen Segments: hashable
    grid_bytes = tuple(np.asarray(g, dtype=float).tobytes() for g in grids)
    return (path_key, segments, model.parameters_key(), grid_bytes, int(steps), locked)


def freeze_arrays(*parts) -> None:
    """Make the ndarray fields of the dataclasses ``parts`` read-only (in place): objects
    kept for later solves, which no one may write into."""
    for part in parts:
        for f in fields(part):
            value = getattr(part, f.name)
            if isinstance(value, np.ndarray):
                value.setflags(write=False)


def build_stages(model, path, grids, constraints, x_ref=None, prepared=None) -> Stages:
    """Assemble the stage problems.

    Parameters
    ----------
    model : PlanarHumanModel
    path : StepPath
    grids : list of ndarray
        Per-phase grid points (from :func:`make_grid`).
    constraints : list of PathConstraint
    x_ref : list, optional
        Per-phase references for linearised velocity-dependent limits (each an ndarray of ṡ²
        at the phase's grid points, a Secant or a SpeedWindow; see
        :meth:`~topp_human.constraints.PathConstraint.rows`).
    prepared : list of PhaseGrid, optional
        The phases' dynamics from :func:`prepare_phases` (computed here if not given).
    """
    if prepared is None:
        prepared = prepare_phases(model, path, grids)
    G_all, h_all, k_all, ph_all, d_all, names = [], [], [], [], [], []
    s_all = [prepared[0].s[:1]]
    for p, ph in enumerate(prepared):
        s, dyn, elim = ph.s, ph.dyn, ph.elim
        xr = None if x_ref is None else x_ref[p]
        rows = stack_rows([c.rows(dyn, xr) for c in constraints])
        Gu = np.einsum("nmj,nj->nm", rows.Cw, elim.Wu)
        Gx = np.einsum("nmj,nj->nm", rows.Cw, elim.Wx) + rows.Cx
        Gz = np.einsum("nmj,njk->nmk", rows.Cw, elim.Nz)
        hh = rows.d - np.einsum("nmj,nj->nm", rows.Cw, elim.Wc)
        k = elim.Nz.shape[2]
        m = hh.shape[1]
        delta = np.diff(s)
        n_st = s.size - 1
        G = np.zeros((n_st, 2 * m + 1, 3 + 2 * k))
        G[:, :m, 0] = Gu[:-1]  # start: s̈ = u - d
        G[:, :m, 1] = Gx[:-1]
        G[:, :m, 2 : 2 + k] = Gz[:-1]
        G[:, :m, -1] = -Gu[:-1]
        G[:, m : 2 * m, 0] = Gu[1:] + 2.0 * delta[:, None] * Gx[1:]  # end: s̈ = u + d
        G[:, m : 2 * m, 1] = Gx[1:]
        G[:, m : 2 * m, 2 + k : 2 + 2 * k] = Gz[1:]
        G[:, m : 2 * m, -1] = Gu[1:]
        G[:, 2 * m, 1] = -1.0  # x >= 0
        H = np.concatenate([hh[:-1], hh[1:], np.zeros((n_st, 1))], axis=1)
        G_all.extend(G)
        h_all.extend(H)
        k_all += [k] * n_st
        ph_all += [p] * n_st
        d_all.append(delta)
        s_all.append(s[1:])
        names.append(rows.names)
    return Stages(
        s=np.concatenate(s_all),
        delta=np.concatenate(d_all),
        phase_index=np.asarray(ph_all),
        G=G_all,
        h=h_all,
        k=np.asarray(k_all),
        phases=list(prepared),
        names=names,
    )


def step_clock(delta: float, x) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """The time law at the grid points of a profile: each stage at its mean acceleration.

    Parameters
    ----------
    delta : float
        Stage width Δs [-].
    x : array_like, shape (N + 1,)
        ṡ² at the grid points [1/s²] (negative round-off is taken as 0).

    Returns
    -------
    sdot : ndarray, shape (N + 1,)
        ṡ [1/s].
    dt : ndarray, shape (N,)
        Stage durations 2 Δs / (ṡ_i + ṡ_i+1) [s].
    t : ndarray, shape (N + 1,)
        Time at the grid points [s], from 0.

    Raises
    ------
    InfeasibleError
        Where the profile stops (ṡ = 0): the step would take forever.
    """
    sdot = np.sqrt(np.maximum(x, 0.0))
    if np.any(sdot <= 0.0):
        raise InfeasibleError("the optimal profile stops (ṡ = 0) somewhere on the step")
    dt = 2.0 * delta / (sdot[1:] + sdot[:-1])
    return sdot, dt, np.concatenate([[0.0], np.cumsum(dt)])


def end_accelerations(profile) -> tuple[np.ndarray, np.ndarray]:
    """s̈ at the start and at the end of every stage, shapes (N,) and (N,) [1/s²].

    From the stage solutions ``y = [u, x, ..., d]``: ``u - d`` and ``u + d``; a stage solved
    without d (rows in (u, x) only, as in hand-built test problems) has d = 0."""
    d = np.array([float(y[-1]) if len(y) > 2 else 0.0 for y in profile.y])
    u = np.asarray(profile.u, dtype=float)
    return u - d, u + d
