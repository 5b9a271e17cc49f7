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

import math

import numpy as np

from ..errors import InfeasibleError, SolverError
from .passes import Profile

__all__ = ["solve_socp"]


def solve_socp(stages, periodic: bool = True, settings: dict | None = None) -> Profile:
    """Minimum-time profile of the stages by one SOCP (see the module docstring).

    Parameters
    ----------
    stages : Stages
        The stage problems (rows in y = [u, x, z_start, z_end, d]).
    periodic : bool
        Impose b_0 = b_N.
    settings : dict, optional
        Extra clarabel settings (attribute name -> value).

    Returns
    -------
    Profile
        x = b (N + 1,), u (N,), y per stage ([u, b_i, z_start, z_end, d]).
    """
    import clarabel
    from scipy import sparse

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

    def add(entries, value):
        nonlocal r
        for col, val in entries:
            rows.append(r)
            cols.append(int(col))
            vals.append(float(val))
        rhs.append(float(value))
        r += 1

    # equalities (zero cone): b_{i+1} - b_i - 2 Δ u_i = 0, and b_0 - b_N = 0
    for i in range(n):
        add([(ib[i + 1], 1.0), (ib[i], -1.0), (iu[i], -2.0 * stages.delta[i])], 0.0)
    n_eq = n
    if periodic:
        add([(ib[0], 1.0), (ib[n], -1.0)], 0.0)
        n_eq += 1
    cones.append(clarabel.ZeroConeT(n_eq))
    # inequalities (nonnegative cone): G y <= h, i.e. h - G y >= 0
    n_ineq = 0
    for i in range(n):
        G, h = stages.G[i], stages.h[i]
        scale = 1.0 + np.abs(G).sum(axis=1)  # rows in N and N·m: scale to O(1)
        zcols = zoff[i] + np.arange(ne[i])
        for j in range(G.shape[0]):
            entries = [(iu[i], G[j, 0] / scale[j]), (ib[i], G[j, 1] / scale[j])]
            entries += [(zcols[q], G[j, 2 + q] / scale[j]) for q in range(ne[i])]
            add([e for e in entries if e[1] != 0.0], h[j] / scale[j])
            n_ineq += 1
    for i in range(n + 1):  # c_i >= 0
        add([(ic[i], -1.0)], 0.0)
        n_ineq += 1
    cones.append(clarabel.NonnegativeConeT(n_ineq))
    # c_i^2 <= b_i: (b_i + 1, b_i - 1, 2 c_i) in SOC(3); s = rhs - A v
    for i in range(n + 1):
        add([(ib[i], -1.0)], 1.0)
        add([(ib[i], -1.0)], -1.0)
        add([(ic[i], -2.0)], 0.0)
        cones.append(clarabel.SecondOrderConeT(3))
    # t_i (c_i + c_{i+1}) >= 2 Δ_i: (t + w, 2 sqrt(2Δ), t - w) in SOC(3), w = c_i + c_{i+1}
    for i in range(n):
        w = [(ic[i], -1.0), (ic[i + 1], -1.0)]
        add([(it[i], -1.0)] + w, 0.0)
        add([], 2.0 * math.sqrt(2.0 * stages.delta[i]))
        add([(it[i], -1.0)] + [(c, -v) for c, v in w], 0.0)
        cones.append(clarabel.SecondOrderConeT(3))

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
    if "Infeasible" in status:
        raise InfeasibleError(f"the step SOCP is infeasible (clarabel: {status})")
    if "Solved" not in status:
        raise SolverError(f"clarabel did not solve the step SOCP: {status}")
    v = np.asarray(sol.x)
    x = np.maximum(v[ib], 0.0)
    u = v[iu]
    ys = [np.concatenate([[u[i], x[i]], v[zoff[i] : zoff[i] + ne[i]]]) for i in range(n)]
    return Profile(x, u, ys)
