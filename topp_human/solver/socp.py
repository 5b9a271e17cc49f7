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

Solved with clarabel's own Python API (interior point). The engine shares only the stage rows
with the TOPP-RA passes; the optimum is global (convex problem), which is what makes it an
oracle for the TOPP-RA engine's periodic search.
"""

from __future__ import annotations

import clarabel
import numpy as np
from scipy import sparse

from ..errors import Certificate, InfeasibleError, SolverError, Verdict
from .passes import Profile

__all__ = ["solve_socp"]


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
    n = len(stages.G)
    iu = np.arange(n)
    ib = n + np.arange(n + 1)
    ic = 2 * n + 1 + np.arange(n + 1)
    it = 3 * n + 2 + np.arange(n)
    ne = np.array([G.shape[1] - 2 for G in stages.G])  # extra variables per stage
    zoff = 4 * n + 2 + np.concatenate([[0], np.cumsum(ne)])
    nvar = int(zoff[-1])

    rows, cols, vals, rhs = [], [], [], []
    cones = []
    r = 0

    def block(row_idx, col_idx, values, b):
        """Append entries (rows relative to the block) and the block's right-hand sides."""
        nonlocal r
        values = np.asarray(values, dtype=float)
        keep = values != 0.0
        rows.append(r + np.asarray(row_idx)[keep])
        cols.append(np.asarray(col_idx)[keep])
        vals.append(values[keep])
        rhs.append(np.asarray(b, dtype=float))
        r += len(b)

    # equalities (zero cone): b_{i+1} - b_i - 2 Δ u_i = 0, and b_0 - b_N = 0
    k = np.arange(n)
    block(
        np.concatenate([k, k, k]),
        np.concatenate([ib[1:], ib[:-1], iu]),
        np.concatenate([np.ones(n), -np.ones(n), -2.0 * stages.delta]),
        np.zeros(n),
    )
    n_eq = n
    if periodic:
        block([0, 0], [ib[0], ib[n]], [1.0, -1.0], [0.0])
        n_eq += 1
    cones.append(clarabel.ZeroConeT(n_eq))
    # inequalities (nonnegative cone): G y <= h, i.e. h - G y >= 0 (rows scaled to O(1))
    first_row = r
    stage_rows, scales = [], []
    for i in range(n):
        G, h = stages.G[i], stages.h[i]
        scale = 1.0 + np.abs(G).sum(axis=1)  # rows in N and N·m: scale to O(1)
        m = G.shape[0]
        var = np.concatenate([[iu[i], ib[i]], zoff[i] + np.arange(ne[i])])
        stage_rows.append(r - first_row + np.arange(m))
        scales.append(scale)
        block(
            np.repeat(np.arange(m), var.size),
            np.tile(var, m),
            (G / scale[:, None]).ravel(),
            h / scale,
        )
    block(np.arange(n + 1), ic, -np.ones(n + 1), np.zeros(n + 1))  # c_i >= 0
    n_ineq = r - first_row
    cones.append(clarabel.NonnegativeConeT(n_ineq))
    # c_i^2 <= b_i: (b_i + 1, b_i - 1, 2 c_i) in SOC(3); s = rhs - A v
    j = np.arange(n + 1)
    block(
        np.concatenate([3 * j, 3 * j + 1, 3 * j + 2]),
        np.concatenate([ib, ib, ic]),
        np.concatenate([-np.ones(n + 1), -np.ones(n + 1), -2.0 * np.ones(n + 1)]),
        np.tile([1.0, -1.0, 0.0], n + 1),
    )
    cones.extend(clarabel.SecondOrderConeT(3) for _ in range(n + 1))
    # t_i (c_i + c_{i+1}) >= 2 Δ_i: (t + w, 2 sqrt(2Δ), t - w) in SOC(3), w = c_i + c_{i+1}
    one = np.ones(n)
    block(
        np.concatenate([3 * k, 3 * k, 3 * k, 3 * k + 2, 3 * k + 2, 3 * k + 2]),
        np.concatenate([it, ic[:-1], ic[1:], it, ic[:-1], ic[1:]]),
        np.concatenate([-one, -one, -one, -one, one, one]),
        np.stack([np.zeros(n), 2.0 * np.sqrt(2.0 * stages.delta), np.zeros(n)], axis=1).ravel(),
    )
    cones.extend(clarabel.SecondOrderConeT(3) for _ in range(n))
    rows, cols, vals = np.concatenate(rows), np.concatenate(cols), np.concatenate(vals)
    rhs = np.concatenate(rhs)

    A = sparse.csc_matrix((vals, (rows, cols)), shape=(r, nvar))
    b = np.asarray(rhs)
    q = np.zeros(nvar)
    q[it] = 1.0
    P = sparse.csc_matrix((nvar, nvar))
    opts = clarabel.DefaultSettings()
    opts.verbose = False
    opts.tol_gap_abs = opts.tol_gap_rel = 1e-10
    opts.tol_feas = 1e-10
    for key, value in (settings or {}).items():
        setattr(opts, key, value)
    try:
        solver = clarabel.DefaultSolver(P, q, A, b, cones, opts)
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
    x = np.maximum(v[ib], 0.0)
    u = v[iu]
    ys = [np.concatenate([[u[i], x[i]], v[zoff[i] : zoff[i] + ne[i]]]) for i in range(n)]
    if not duals:
        return Profile(x, u, ys)
    z = np.asarray(sol.z)[first_row:]
    lam = [np.maximum(z[idx], 0.0) / sc for idx, sc in zip(stage_rows, scales, strict=True)]
    return Profile(x, u, ys), lam
