"""A stage LP on which DAQP and HiGHS give no verdict: clarabel's third opinion.

``tests/data/stage_lp_no_verdict.npz`` is the LP that stopped
``th.solve(Subject(mass=74.41997062166394, height=1.9444576468987878, sex="male",
age_group="18-25"), friction=1.1, n_grid=100, grid_tolerance=None)`` with a SolverError (found
by ``tests/test_every_subject.py``'s hypothesis search, 2026-12-24): a forward step of double
support, 47 rows on 8 variables, captured from ``LPSolver.solve``. DAQP reported it infeasible
(also on its second try) and HiGHS's three methods stopped with an unknown status.

Oracle: HiGHS on the same LP with each row divided by ``1 + |G_i|_1`` (the same feasible set
and optimum; HiGHS solves that one). Tolerance of the objectives: 1e-7 relative, clarabel's
stated accuracy (``backends.QPSOLVERS_TUNING``, 1e-8) with a margin of 10; measured 1.0e-11.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
from scipy.optimize import linprog

import topp_human as th
from topp_human.solver import backends
from topp_human.solver.backends import LP_BOX, LPSolver, LPStatus, row_excess

DATA = Path(__file__).parent / "data" / "stage_lp_no_verdict.npz"


@pytest.fixture(scope="module")
def lp():
    with np.load(DATA) as f:
        return f["c"], f["G"], f["h"]


def _scaled_highs(c, G, h):
    scale = 1.0 + np.abs(G).sum(axis=1)
    res = linprog(c, A_ub=G / scale[:, None], b_ub=h / scale, bounds=(-LP_BOX, LP_BOX),
                  method="highs")  # fmt: skip
    assert res.status == 0, res.message
    return res


def test_the_stage_lp_gets_the_optimum_of_its_scaled_rows(lp):
    c, G, h = lp
    res = LPSolver("auto").solve(c, G, h)
    assert res.status is LPStatus.OPTIMAL, res.message
    assert res.solver == backends.THIRD_OPINION
    assert row_excess(G, h, res.y) <= backends.FEASIBILITY_FACTOR * 1e-8
    ref = _scaled_highs(c, G, h)
    assert float(c @ res.y) == pytest.approx(ref.fun, rel=1e-7, abs=1e-7)


def test_the_passes_fast_path_falls_back_to_it(lp):
    """``solve_point`` (the passes' call) reaches the same answer through ``solve``."""
    c, G, h = lp
    y = LPSolver("auto").solve_point(c.copy(), G.copy(), h.copy())
    assert y is not None
    assert float(c @ y) == pytest.approx(_scaled_highs(c, G, h).fun, rel=1e-7, abs=1e-7)


def test_without_the_third_opinion_the_verdict_is_still_missing(lp, monkeypatch):
    """Where clarabel gives no optimum either, the SolverError stays (nothing is guessed)."""
    c, G, h = lp
    monkeypatch.setattr(backends, "THIRD_OPINION", "not-a-solver")
    res = LPSolver("auto").solve(c, G, h)
    if res.status is LPStatus.OPTIMAL:  # a newer DAQP or HiGHS decides it on its own
        pytest.skip(f"{res.solver} now solves this LP without the third opinion")
    assert res.status is LPStatus.FAILED


def test_the_subject_walks():
    subject = th.Subject(mass=74.41997062166394, height=1.9444576468987878, sex="male",
                         age_group="18-25")  # fmt: skip
    res = th.solve(subject, friction=1.1, n_grid=100, grid_tolerance=None)
    report = res.verify()
    assert max(v for k, v in report.items() if k.endswith("_grid")) <= 1e-6
    assert res.average_speed > 0.0
