"""A second, independent engine: the whole step as one second-order cone program.

After Verscheure et al. (2009), "Time-optimal path tracking for robots: a convex optimization
approach". Variables, stacked in this order (N stages, N + 1 grid points, e_i extra
variables per stage: the free force components of both ends and the s̈ half-difference d)::

    v = [u_0 .. u_{N-1},  b_0 .. b_N,  c_0 .. c_N,  t_0 .. t_{N-1},  z_0 .. z_{N-1}]

with u_i the mean s̈ on stage i, b_i = ṡ² at point i, c_i <= sqrt(b_i), t_i the time spent on stage i
and z_i = [z_start, z_end, d] the stage's extra variables. The problem:

* minimise sum_i t_i;
* the stage rows of :mod:`topp_human.solver.assembly` (the same constraints as the TOPP-RA
  engine): ``G_i [u_i, b_i, z_i] <= h_i``;
* b_{i+1} = b_i + 2 Δ_i u_i, and b_0 = b_N for a periodic step;
* c_i² <= b_i, i.e. ``||(2 c_i, b_i - 1)|| <= b_i + 1`` (a second-order cone);
* t_i (c_i + c_{i+1}) >= 2 Δ_i, i.e. ``||(2 sqrt(2 Δ_i), t_i - c_i - c_{i+1})|| <=
  t_i + c_i + c_{i+1}``; at the optimum c_i = sqrt(b_i), so t_i = 2 Δ_i / (ṡ_i + ṡ_{i+1}),
  the stage's time at its mean acceleration (exact for d = 0, second-order accurate otherwise;
  the TOPP-RA engine's result uses the same).

Assembly (:func:`assemble_socp`): the index arrays, the fixed entries and the cones depend only
on the structure (the stages' G shapes and ``periodic``) and are built once per structure; each
solve stacks the G of every run of stages with one shape, scales and gathers the values in CSC
order and drops their zeros (the same matrix, bit for bit, as an entry-by-entry COO assembly).

Solved with clarabel's own Python API (interior point). The engine shares only the stage rows
with the TOPP-RA passes; the optimum is global (convex problem), which is what makes it an
oracle for the TOPP-RA engine's periodic search.
"""

from __future__ import annotations

import functools
import itertools
from dataclasses import dataclass

import clarabel
import numpy as np
from scipy import sparse

from ..errors import Certificate, InfeasibleError, SolverError, Verdict
from .passes import Profile

__all__ = ["SocpProblem", "assemble_socp", "solve_socp"]

#: Layouts kept (one per structure: the stages' row and column counts and ``periodic``); a
#: population study meets two (its grid and the grid check's), a solve with its grid-error
#: check two. A layout holds about 20 bytes per entry of the full pattern (1.0 MB at 203
#: stages, 7.5 MB at 1600).
LAYOUT_CACHE_SIZE = 8


@dataclass(frozen=True)
class _Run:
    """Consecutive stages with the same G shape: stages ``first .. first + count - 1``, each
    with ``m`` rows over ``w`` = 2 + ``ne`` variables [u_i, b_i, z_i]."""

    first: int
    count: int
    m: int
    w: int
    slot: int  # position of the run's first G entry in the COO value array
    row: int  # the run's first row, counted from the first stage row


@dataclass(frozen=True)
class _Layout:
    """Everything of the step SOCP that depends only on its structure (the stages' G shapes
    and ``periodic``), built once per structure by :func:`_layout`.

    The constraint matrix is laid out as a dense COO pattern (every G entry, zero or not) in
    the order of the constraint blocks (equalities, stage rows, c >= 0, the two cone
    families); ``perm`` puts it in CSC order (columns, then rows ascending), ``indptr`` is
    that full pattern's column pointer. Each solve fills the values, gathers them by
    ``perm`` and drops the zeros.
    """

    n: int
    nvar: int
    nrows: int
    first_row: int  # first stage row (after the equalities)
    runs: tuple
    vals: np.ndarray  # COO values with the fixed entries filled, shape (nnz,)
    rhs: np.ndarray  # right-hand sides with the fixed entries filled, shape (nrows,)
    eq_u: slice  # COO slots of the -2 Δ_i entries
    t_rhs: np.ndarray  # rows of the 2 sqrt(2 Δ_i) right-hand sides, shape (n,)
    perm: np.ndarray  # COO -> CSC order, shape (nnz,)
    indices: np.ndarray  # CSC row indices of the full pattern, int32, shape (nnz,)
    indptr: np.ndarray  # CSC column pointer of the full pattern, shape (nvar + 1,)
    it: np.ndarray  # columns of t_i, shape (n,)
    zoff: np.ndarray  # first column of z_i, shape (n + 1,)
    cones: tuple


@functools.lru_cache(maxsize=LAYOUT_CACHE_SIZE)
def _layout(shapes: tuple, periodic: bool) -> _Layout:
    """The :class:`_Layout` of stages whose G shapes are ``shapes`` (run-length encoded:
    ``((count, m, w), ...)`` in stage order)."""
    n = sum(c for c, _, _ in shapes)
    iu = np.arange(n)
    ib = n + np.arange(n + 1)
    ic = 2 * n + 1 + np.arange(n + 1)
    it = 3 * n + 2 + np.arange(n)
    ne = np.concatenate([np.full(c, w - 2) for c, _, w in shapes])  # extra variables per stage
    zoff = 4 * n + 2 + np.concatenate([[0], np.cumsum(ne)])
    nvar = int(zoff[-1])
    rows, cols, vals = [], [], []
    r = 0  # rows so far
    slot = 0  # entries so far

    def block(row_idx, col_idx, values, nrow):
        nonlocal r, slot
        rows.append(r + np.asarray(row_idx))
        cols.append(np.asarray(col_idx))
        vals.append(np.broadcast_to(np.asarray(values, dtype=float), len(rows[-1])))
        r += nrow
        slot += len(rows[-1])

    k = np.arange(n)
    # equalities: b_{i+1} - b_i - 2 Δ u_i = 0 (the -2 Δ filled per solve), b_0 - b_N = 0
    block(
        np.concatenate([k, k, k]),
        np.concatenate([ib[1:], ib[:-1], iu]),
        np.concatenate([np.ones(n), -np.ones(n), np.full(n, np.nan)]),
        n,
    )
    eq_u = slice(2 * n, 3 * n)
    n_eq = n + 1 if periodic else n
    if periodic:
        block([0, 0], [ib[0], ib[n]], [1.0, -1.0], 1)
    first_row = r
    runs = []
    a = 0
    for count, m, w in shapes:
        runs.append(_Run(a, count, m, w, slot, r - first_row))
        st = a + np.arange(count)
        var = np.concatenate(
            [iu[st, None], ib[st, None], zoff[st, None] + np.arange(w - 2)], axis=1
        )  # (count, w)
        row = (np.arange(count)[:, None] * m + np.arange(m)[None, :])[:, :, None]
        block(
            np.broadcast_to(row, (count, m, w)).ravel(),
            np.broadcast_to(var[:, None, :], (count, m, w)).ravel(),
            np.nan,
            count * m,
        )
        a += count
    block(np.arange(n + 1), ic, -1.0, n + 1)  # c_i >= 0
    n_ineq = r - first_row
    # c_i^2 <= b_i: (b_i + 1, b_i - 1, 2 c_i) in SOC(3)
    j = np.arange(n + 1)
    soc_row = r
    block(
        np.concatenate([3 * j, 3 * j + 1, 3 * j + 2]),
        np.concatenate([ib, ib, ic]),
        np.concatenate([-np.ones(n + 1), -np.ones(n + 1), -2.0 * np.ones(n + 1)]),
        3 * (n + 1),
    )
    # t_i (c_i + c_{i+1}) >= 2 Δ_i: (t + w, 2 sqrt(2Δ), t - w) in SOC(3), w = c_i + c_{i+1}
    t_row = r
    one = np.ones(n)
    block(
        np.concatenate([3 * k, 3 * k, 3 * k, 3 * k + 2, 3 * k + 2, 3 * k + 2]),
        np.concatenate([it, ic[:-1], ic[1:], it, ic[:-1], ic[1:]]),
        np.concatenate([-one, -one, -one, -one, one, one]),
        3 * n,
    )
    rows, cols = np.concatenate(rows), np.concatenate(cols)
    perm = np.lexsort((rows, cols))
    rhs = np.zeros(r)
    rhs[soc_row : soc_row + 3 * (n + 1)] = np.tile([1.0, -1.0, 0.0], n + 1)
    cones = (
        [clarabel.ZeroConeT(n_eq), clarabel.NonnegativeConeT(n_ineq)]
        + [clarabel.SecondOrderConeT(3) for _ in range(n + 1)]
        + [clarabel.SecondOrderConeT(3) for _ in range(n)]
    )
    indptr = np.zeros(nvar + 1, dtype=np.int64)
    indptr[1:] = np.cumsum(np.bincount(cols, minlength=nvar))
    out = _Layout(
        n=n, nvar=nvar, nrows=r, first_row=first_row, runs=tuple(runs),
        vals=np.concatenate(vals), rhs=rhs, eq_u=eq_u, t_rhs=t_row + 3 * k + 1, perm=perm,
        indices=rows[perm].astype(np.int32), indptr=indptr, it=it, zoff=zoff,
        cones=tuple(cones),
    )  # fmt: skip
    for arr in (out.vals, out.rhs, out.t_rhs, out.perm, out.indices, out.indptr, out.it, out.zoff):
        arr.setflags(write=False)
    return out


@dataclass(frozen=True)
class SocpProblem:
    """The step SOCP in clarabel's form: minimise ``q · v`` subject to ``b - A v`` in
    ``cones`` (see the module docstring for v and the rows).

    Attributes
    ----------
    P : scipy.sparse.csc_matrix, shape (V, V)
        The quadratic cost (zero).
    q : ndarray, shape (V,)
        The cost: 1 on every t_i [s], 0 elsewhere.
    A : scipy.sparse.csc_matrix, shape (R, V)
        The constraint rows (canonical CSC: rows sorted within each column, no explicit
        zero); the stage rows are scaled to O(1) by ``1 + sum_j |G_ij|``.
    b : ndarray, shape (R,)
        The right-hand sides.
    cones : list of clarabel cones
        The zero cone (equalities), the nonnegative cone (the stage rows and c_i >= 0), then
        N + 1 and N second-order cones of dimension 3.
    scales : list of ndarray, shape (n_r, m_r)
        The stage rows' scales [their own units], one array per run of stages with the same
        G shape (in stage order).
    first_row : int
        The first stage row of A.
    layout : _Layout
        The structure the problem was filled into (shared by every problem of that
        structure: read only).
    """

    P: sparse.csc_matrix
    q: np.ndarray
    A: sparse.csc_matrix
    b: np.ndarray
    cones: list
    scales: list
    first_row: int
    layout: _Layout


def _runs(G) -> tuple:
    """The G shapes of the stages, run-length encoded: ``((count, m, w), ...)``."""
    return tuple((len(list(run)), *shape) for shape, run in itertools.groupby(g.shape for g in G))


def assemble_socp(stages, periodic: bool = True) -> SocpProblem:
    """The step SOCP of the stages (see the module docstring), ready for clarabel.

    The structure (index arrays, fixed values, cones) is built once per structure and kept
    (:data:`LAYOUT_CACHE_SIZE` of them); each call fills in the values of G, h and Δ.

    Parameters
    ----------
    stages : Stages
        The stage problems (rows in y = [u, x, z_start, z_end, d]).
    periodic : bool
        Impose b_0 = b_N.

    Returns
    -------
    SocpProblem
    """
    lay = _layout(_runs(stages.G), bool(periodic))
    delta = np.asarray(stages.delta, dtype=float)
    vals = lay.vals.copy()
    rhs = lay.rhs.copy()
    vals[lay.eq_u] = -2.0 * delta
    rhs[lay.t_rhs] = 2.0 * np.sqrt(2.0 * delta)
    scales = []
    for run in lay.runs:
        stop = run.first + run.count
        G = np.stack(stages.G[run.first : stop])  # (count, m, w)
        h = np.stack(stages.h[run.first : stop])  # (count, m)
        scale = 1.0 + np.abs(G).sum(axis=2)  # rows in N and N·m: scale to O(1)
        scales.append(scale)
        vals[run.slot : run.slot + G.size] = (G / scale[:, :, None]).ravel()
        row = lay.first_row + run.row
        rhs[row : row + h.size] = (h / scale).ravel()
    data = vals[lay.perm]
    keep = data != 0.0
    kept = np.zeros(data.size + 1, dtype=np.int64)
    np.cumsum(keep, out=kept[1:])
    indptr = kept[lay.indptr].astype(np.int32)
    A = sparse.csc_matrix((data[keep], lay.indices[keep], indptr), shape=(lay.nrows, lay.nvar))
    q = np.zeros(lay.nvar)
    q[lay.it] = 1.0
    P = sparse.csc_matrix((lay.nvar, lay.nvar))
    return SocpProblem(P, q, A, rhs, list(lay.cones), scales, lay.first_row, lay)


def solve_socp(stages, periodic: bool = True, settings: dict | None = None, *, duals: bool = False):
    """Minimum-time profile of the stages by one SOCP (see the module docstring).

    Parameters
    ----------
    stages : Stages
        The stage problems (rows in y = [u, x, z_start, z_end, d]).
    periodic : bool
        Impose b_0 = b_N.
    settings : dict, optional
        Extra clarabel settings (attribute name -> value).

    duals : bool, default False
        Also return the optimal multipliers of the stage rows (see Returns).

    Returns
    -------
    Profile
        x = b (N + 1,), u (N,), y per stage ([u, b_i, z_start, z_end, d]).
    multipliers : list of ndarray, shape (m_i,)
        Only with ``duals``: per stage, the multipliers lambda_i >= 0 of its rows
        ``G_i y_i <= h_i`` [s per unit of the row], in the rows' own (unscaled) units, so that
        at the optimum ``d(step time) = sum_i lambda_i · (dG_i y_i - dh_i)`` for a small change of
        the rows (the envelope theorem; clarabel's duals are those of the scaled rows, divided
        here by the row scales).
    """
    prob = assemble_socp(stages, periodic)
    opts = clarabel.DefaultSettings()
    opts.verbose = False
    opts.tol_gap_abs = opts.tol_gap_rel = 1e-10
    opts.tol_feas = 1e-10
    for key, value in (settings or {}).items():
        setattr(opts, key, value)
    try:
        solver = clarabel.DefaultSolver(prob.P, prob.q, prob.A, prob.b, prob.cones, opts)
        sol = solver.solve()
    except Exception as exc:  # clarabel raises plain exceptions on bad data
        raise SolverError(f"clarabel failed on the step SOCP: {exc}") from exc
    status = str(sol.status)
    kinds = clarabel.SolverStatus
    infeasible = (kinds.PrimalInfeasible, kinds.DualInfeasible, kinds.AlmostPrimalInfeasible,
                  kinds.AlmostDualInfeasible)  # fmt: skip
    if sol.status in infeasible:
        # clarabel's typed status: only PrimalInfeasible is a certificate (not the "Almost"
        # statuses, nor dual infeasibility)
        proof = sol.status == kinds.PrimalInfeasible
        raise InfeasibleError(
            Verdict(
                cause=f"the step SOCP is infeasible (clarabel: {status})",
                certificate=Certificate("clarabel", status=status) if proof else None,
            )
        )
    if sol.status not in (kinds.Solved, kinds.AlmostSolved):
        raise SolverError(f"clarabel did not solve the step SOCP: {status}")
    v = np.asarray(sol.x)
    lay = prob.layout
    n = lay.n
    x = np.maximum(v[n : 2 * n + 1], 0.0)
    u = v[:n].copy()
    ys = []
    for run in lay.runs:
        stop = run.first + run.count
        y = np.empty((run.count, run.w))
        y[:, 0] = u[run.first : stop]
        y[:, 1] = x[run.first : stop]
        y[:, 2:] = v[lay.zoff[run.first] : lay.zoff[stop]].reshape(run.count, run.w - 2)
        ys.extend(y)
    if not duals:
        return Profile(x, u, ys)
    z = np.asarray(sol.z)[prob.first_row :]
    lam = []
    for run, scale in zip(lay.runs, prob.scales, strict=True):
        zr = z[run.row : run.row + run.count * run.m].reshape(run.count, run.m)
        lam.extend(np.maximum(zr, 0.0) / scale)
    return Profile(x, u, ys), lam
