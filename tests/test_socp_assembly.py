"""The step SOCP's vectorised assembly (issue 20) builds the same problem as the loop it replaced.

Oracle: ``reference_problem`` below, the stage-by-stage COO assembly of
:func:`topp_human.solver.socp.solve_socp` before the speed-up (main at e23821d), kept here
verbatim in its arithmetic, and ``reference_solve``, that version's clarabel call and read-out.
The new assembly fills cached index arrays and builds the CSC matrix directly; it performs the
same floating-point operations on every entry (the same row sums over the same contiguous
rows, the same divisions), and the canonical CSC form of a matrix is unique, so the matrices
must be equal bit for bit (data, indices, indptr, their dtypes), as must b, q and the cones;
then clarabel sees the same input and its answer (profile, multipliers) must be equal bit for
bit too. No tolerance is needed, so none is used.

Stage sets: the default problem's (the ``"socp"`` engine's, every call of one solve), a
population person's tangent-row stages (every iterate of the batch's tangent iteration), each
periodic and not, with and without duals; and one set with entries set to +0.0 and -0.0 (an
explicit zero must be dropped, as before).
"""

from __future__ import annotations

import clarabel
import numpy as np
import pytest
from scipy import sparse

import topp_human
from topp_human.errors import InfeasibleError
from topp_human.solver import batch as batch_module
from topp_human.solver import engines
from topp_human.solver.assembly import Stages
from topp_human.solver.batch import StrengthBatch
from topp_human.solver.options import SolveOptions
from topp_human.solver.problem import build_problem
from topp_human.solver.socp import assemble_socp, solve_socp
from topp_human.studies import monte_carlo as P


def reference_problem(stages, periodic):
    """(P, q, A, b, cones, first_row, stage_rows, scales) as solve_socp built them before."""
    n = len(stages.G)
    iu = np.arange(n)
    ib = n + np.arange(n + 1)
    ic = 2 * n + 1 + np.arange(n + 1)
    it = 3 * n + 2 + np.arange(n)
    ne = np.array([G.shape[1] - 2 for G in stages.G])
    zoff = 4 * n + 2 + np.concatenate([[0], np.cumsum(ne)])
    nvar = int(zoff[-1])
    rows, cols, vals, rhs = [], [], [], []
    cones = []
    r = 0

    def block(row_idx, col_idx, values, b):
        nonlocal r
        values = np.asarray(values, dtype=float)
        keep = values != 0.0
        rows.append(r + np.asarray(row_idx)[keep])
        cols.append(np.asarray(col_idx)[keep])
        vals.append(values[keep])
        rhs.append(np.asarray(b, dtype=float))
        r += len(b)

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
    first_row = r
    stage_rows, scales = [], []
    for i in range(n):
        G, h = stages.G[i], stages.h[i]
        scale = 1.0 + np.abs(G).sum(axis=1)
        m = G.shape[0]
        var = np.concatenate([[iu[i], ib[i]], zoff[i] + np.arange(ne[i])])
        stage_rows.append(r - first_row + np.arange(m))
        scales.append(scale)
        block(np.repeat(np.arange(m), var.size), np.tile(var, m), (G / scale[:, None]).ravel(),
              h / scale)  # fmt: skip
    block(np.arange(n + 1), ic, -np.ones(n + 1), np.zeros(n + 1))
    cones.append(clarabel.NonnegativeConeT(r - first_row))
    j = np.arange(n + 1)
    block(
        np.concatenate([3 * j, 3 * j + 1, 3 * j + 2]),
        np.concatenate([ib, ib, ic]),
        np.concatenate([-np.ones(n + 1), -np.ones(n + 1), -2.0 * np.ones(n + 1)]),
        np.tile([1.0, -1.0, 0.0], n + 1),
    )
    cones.extend(clarabel.SecondOrderConeT(3) for _ in range(n + 1))
    one = np.ones(n)
    block(
        np.concatenate([3 * k, 3 * k, 3 * k, 3 * k + 2, 3 * k + 2, 3 * k + 2]),
        np.concatenate([it, ic[:-1], ic[1:], it, ic[:-1], ic[1:]]),
        np.concatenate([-one, -one, -one, -one, one, one]),
        np.stack([np.zeros(n), 2.0 * np.sqrt(2.0 * stages.delta), np.zeros(n)], axis=1).ravel(),
    )
    cones.extend(clarabel.SecondOrderConeT(3) for _ in range(n))
    rows, cols, vals = np.concatenate(rows), np.concatenate(cols), np.concatenate(vals)
    A = sparse.csc_matrix((vals, (rows, cols)), shape=(r, nvar))
    q = np.zeros(nvar)
    q[it] = 1.0
    P_ = sparse.csc_matrix((nvar, nvar))
    return P_, q, A, np.concatenate(rhs), cones, first_row, stage_rows, scales, zoff, ne


def reference_solve(stages, periodic, settings=None):
    """The profile (x, u, ys) and multipliers as solve_socp returned them before; the status
    string where clarabel gave no solution."""
    P_, q, A, b, cones, first_row, stage_rows, scales, zoff, ne = reference_problem(
        stages, periodic
    )
    opts = clarabel.DefaultSettings()
    opts.verbose = False
    opts.tol_gap_abs = opts.tol_gap_rel = 1e-10
    opts.tol_feas = 1e-10
    for key, value in (settings or {}).items():
        setattr(opts, key, value)
    sol = clarabel.DefaultSolver(P_, q, A, b, cones, opts).solve()
    if sol.status not in (clarabel.SolverStatus.Solved, clarabel.SolverStatus.AlmostSolved):
        return str(sol.status)
    n = len(stages.G)
    v = np.asarray(sol.x)
    x = np.maximum(v[n + np.arange(n + 1)], 0.0)
    u = v[np.arange(n)]
    ys = [np.concatenate([[u[i], x[i]], v[zoff[i] : zoff[i] + ne[i]]]) for i in range(n)]
    z = np.asarray(sol.z)[first_row:]
    lam = [np.maximum(z[idx], 0.0) / sc for idx, sc in zip(stage_rows, scales, strict=True)]
    return x, u, ys, lam


def cone_list(cones):
    return [(type(c).__name__, c.dim) for c in cones]


def capture(monkeypatch, module, run):
    """The stage sets (and settings) that ``run()`` passes to ``module.solve_socp``."""
    seen = []

    def spy(stages, periodic=True, settings=None, **kw):
        seen.append((stages, settings))
        return solve_socp(stages, periodic, settings, **kw)

    monkeypatch.setattr(module, "solve_socp", spy)
    run()
    monkeypatch.undo()
    return seen


@pytest.fixture(scope="module")
def stage_sets():
    """name -> list of (stages, settings): the default problem's and a young man's."""
    mp = pytest.MonkeyPatch()
    default = capture(mp, engines, lambda: topp_human.solve(engine="socp", explain=False))
    options = {"n_grid": 60, "grid_tolerance": None, "tol": 1e-8, "explain": False}
    subject = topp_human.Subject(mass=70.0, height=1.7, sex="male", age_group="18-25")
    mean = topp_human.solve(subject, **options)
    batch = StrengthBatch(
        build_problem(subject, SolveOptions(**options), 60), np.asarray(mean.sdot) ** 2
    )
    strength = P.person_strength("male", "18-25", P.draw("male", "18-25", 0), mass=70.0,
                                 height=1.7)  # fmt: skip
    person = capture(mp, batch_module, lambda: batch.solve(strength, options["tol"]))
    return {"default": default, "population": person}


def zeroed(stages):
    """The stages with one row of stage 3 set to +0.0 / -0.0 and one Δ of 0.0 (explicit
    zeros in new places of the pattern)."""
    G = [g.copy() for g in stages.G]
    G[3][0, :] = 0.0
    G[3][1, ::2] = -0.0
    delta = np.array(stages.delta, dtype=float)
    delta[5] = 0.0
    return Stages(stages.s, delta, stages.phase_index, G, list(stages.h), stages.k,
                  stages.phases, stages.names)  # fmt: skip


def assert_same_problem(stages, periodic):
    P_, q, A, b, cones, *_ = reference_problem(stages, periodic)
    new = assemble_socp(stages, periodic)
    assert new.A.shape == A.shape
    for name in ("data", "indices", "indptr"):
        got, want = getattr(new.A, name), getattr(A, name)
        assert got.dtype == want.dtype, name
        np.testing.assert_array_equal(got, want, err_msg=name, strict=True)
    np.testing.assert_array_equal(new.b, b, strict=True)
    np.testing.assert_array_equal(new.q, q, strict=True)
    assert new.P.shape == P_.shape and new.P.nnz == 0
    assert cone_list(new.cones) == cone_list(cones)


def assert_same_solution(stages, periodic, settings):
    want = reference_solve(stages, periodic, settings)
    if isinstance(want, str):
        with pytest.raises(InfeasibleError):
            solve_socp(stages, periodic, settings, duals=True)
        return
    prof, lam = solve_socp(stages, periodic, settings, duals=True)
    x, u, ys, lam_ref = want
    np.testing.assert_array_equal(prof.x, x, strict=True)
    np.testing.assert_array_equal(prof.u, u, strict=True)
    assert len(prof.y) == len(ys) and len(lam) == len(lam_ref)
    for got, ref in zip(prof.y, ys, strict=True):
        np.testing.assert_array_equal(got, ref, strict=True)
    for got, ref in zip(lam, lam_ref, strict=True):
        np.testing.assert_array_equal(got, ref, strict=True)
    plain = solve_socp(stages, periodic, settings)
    np.testing.assert_array_equal(plain.x, x, strict=True)


@pytest.mark.parametrize("periodic", [True, False])
@pytest.mark.parametrize("name", ["default", "population"])
def test_the_problem_is_the_loops_bit_for_bit(stage_sets, name, periodic):
    sets = stage_sets[name]
    assert len(sets) >= 2  # several iterates, one cached structure refilled
    for stages, _ in sets:
        assert_same_problem(stages, periodic)


@pytest.mark.parametrize("name", ["default", "population"])
def test_the_solution_and_duals_are_the_loops_bit_for_bit(stage_sets, name):
    sets = stage_sets[name]
    for stages, settings in (sets[0], sets[-1]):
        for periodic in (True, False):
            assert_same_solution(stages, periodic, settings)


def test_explicit_zeros_are_dropped_as_before(stage_sets):
    stages, settings = stage_sets["default"][-1]
    zero = zeroed(stages)
    assert_same_problem(zero, True)
    assert_same_problem(stages, True)  # the cached structure was not changed by the zeros
    assert assemble_socp(zero, True).A.nnz < assemble_socp(stages, True).A.nnz


def test_a_structure_change_is_a_new_layout(stage_sets):
    """Stages of another shape (the first 40 stages, a different count per phase) build
    their own structure; the first one is still right afterwards."""
    stages, _ = stage_sets["default"][0]
    cut = 40
    part = Stages(stages.s[: cut + 1], stages.delta[:cut], stages.phase_index[:cut],
                  stages.G[:cut], stages.h[:cut], stages.k[:cut], stages.phases,
                  stages.names)  # fmt: skip
    assert_same_problem(part, False)
    assert_same_problem(stages, True)
