"""The speed-up of issue 20 does not move the results.

Oracle: ``tests/data/perf_reference.json``, the speeds, step times, phase boundaries and ṡ
profiles of the issue's reference cases computed by the solver *before* the speed-up (main at
98e9039, by ``tests/data/make_perf_reference.py``, whose cases these are). Every case must give
the same values to 1e-6 relative (the issue's bound), and a proven infeasibility must stay
proven. Rounding differs between the old and the new LP paths (the same LPs, solved by other
routes), so exact equality is not asked: the fixed point itself stops at tol = 1e-6 in ṡ, and
the measured differences are below 1e-8.
"""

from __future__ import annotations

import json
import sys
from pathlib import Path

import numpy as np
import pytest

import topp_human as th
from topp_human.path.fit import POLISH_TOLERANCE

DATA = Path(__file__).with_name("data")
sys.path.insert(0, str(DATA))
from make_perf_reference import cases  # noqa: E402

REFERENCE = json.loads((DATA / "perf_reference.json").read_text())["cases"]
#: The issue's bound on the change of speeds, step times and profiles (relative) [-].
RTOL = 1e-6
#: The grid points s [-] follow the phase boundaries, parameters of the path fit, which
#: least squares stops at the relative tolerance POLISH_TOLERANCE (1e-10); other rounding
#: stops it at other iterates within that: on an AVX-512 machine with numpy's own kernels (not
#: the suite's, tests/conftest.py) the grid points of five cases moved by up to 6.0e-11 from
#: the stored ones (asked to 1e-12 until 2026-12-24). Ten times the fit's tolerance, far below
#: any effect on a speed.
S_ATOL = 10 * POLISH_TOLERANCE
CASES = cases()


@pytest.mark.parametrize("name", list(REFERENCE))
def test_results_equal_the_stored_reference(name):
    ref = REFERENCE[name]
    subject, kw = CASES[name]
    assert ref["options"] == json.loads(json.dumps(kw))  # the stored case is the same case
    if ref["status"] == "infeasible":
        with pytest.raises(th.InfeasibleError) as info:
            th.solve(subject, explain=False, **kw)
        assert info.value.proven is ref["proven"]
        assert info.value.phase == ref["phase"]
        return
    r = th.solve(subject, explain=False, **kw)
    np.testing.assert_allclose(r.average_speed, ref["average_speed"], rtol=RTOL)
    np.testing.assert_allclose(r.step_time, ref["step_time"], rtol=RTOL)
    assert r.settings["n_grid"] == ref["n_grid"]
    assert [n for n, _, _ in r.phases] == [n for n, _, _ in ref["phases"]]
    np.testing.assert_allclose(
        [[a, b] for _, a, b in r.phases],
        [[a, b] for _, a, b in ref["phases"]],
        rtol=RTOL,
        atol=1e-12,
    )
    assert [n for n, _ in r.grid_speeds] == [n for n, _ in ref["grid_speeds"]]
    np.testing.assert_allclose(
        [v for _, v in r.grid_speeds], [v for _, v in ref["grid_speeds"]], rtol=RTOL
    )
    np.testing.assert_allclose(r.s, ref["s"], rtol=0, atol=S_ATOL)
    np.testing.assert_allclose(r.sdot, ref["sdot"], rtol=RTOL)
