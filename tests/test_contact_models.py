"""The two contact models of the step (``rear_toe``): the rear foot rolling over its toe tip in
double support (the default, what the gait data show) and the paper's flat rear toe link.

Path-level checks (contacts that stay put, derivatives, continuity, mirror periodicity,
momentum balances) run in ``test_path.py`` and ``test_phase_dynamics.py`` for both models;
here the solves and what separates the two models.
"""

import numpy as np
import pytest

import topp_human as th

#: Coarse, to keep CI fast (60 stages miss the patched feet's re-check); docs/grid-convergence.md
#: has the default grid.
N_GRID = 100


@pytest.fixture(scope="module")
def steps():
    """Default subject at the pattern's own step length, both contact models."""
    return {rt: th.solve(rear_toe=rt, n_grid=N_GRID) for rt in ("rolling", "flat")}


def test_both_models_give_a_verified_step_at_the_patterns_step_length(steps):
    for rear_toe, result in steps.items():
        report = result.verify()
        assert report["torque_grid"] < 1e-6 and report["contact_grid"] < 1e-6
        assert report["eom_grid"] < 1e-6 and report["periodicity_grid"] < 1e-6
        assert result.settings["rear_toe"] == rear_toe


def test_rear_contact_is_the_tip_when_rolling_and_the_toe_link_when_flat(steps):
    r = steps["rolling"]
    dsp = r.s < r.phases[0][2]
    np.testing.assert_array_equal(r.contact_forces["toe_l"][dsp], 0.0)
    assert np.all(r.contact_forces["tip_l"][dsp, 1] >= -1e-6)
    assert r.contact_forces["tip_l"][dsp, 1].max() > 100.0  # it carries load [N]
    f = steps["flat"]
    dsp = f.s < f.phases[0][2]
    # the rear toe joint is a contact of the flat toe link: it carries the link's tangential
    # force (the default step: up to 120 N; its normal load is at the tip, the ball's patch
    # edge hind_l unloaded, one optimum of the redundant normal components)
    assert np.abs(f.contact_forces["toe_l"][dsp, 0]).max() > 100.0
    toe_link = sum(f.contact_forces[p][dsp, 1] for p in ("toe_l", "hind_l", "tip_l"))
    assert toe_link.max() > 100.0
    # with the paper's point contacts (and the previous calibration) the rear toe joint carries
    # normal load
    point = th.Subject(foot=th.subject.FootGeometry(heel_depth=0, ball_depth=0),
                       strength_calibration="winter1991")  # fmt: skip
    p = th.solve(point, rear_toe="flat", n_grid=N_GRID)
    dsp = p.s < p.phases[0][2]
    assert p.contact_forces["toe_l"][dsp, 1].max() > 100.0


def test_the_flat_model_cannot_follow_the_pattern():
    """The paper's flat rear toe cannot follow the data's rear foot, which rolls over its toe
    tip in double support: its best fit misses the fidelity target (12 deg max) that the
    rolling model meets (docs/step-path.md)."""
    rolling = th.step_path(rear_toe="rolling").fidelity()
    flat = th.step_path(rear_toe="flat").fidelity()
    assert rolling.worst()[1] < np.radians(12.0) < flat.worst()[1]


def test_both_engines_agree_with_the_flat_model(steps):
    b = th.solve(rear_toe="flat", n_grid=N_GRID, engine="socp")
    assert b.step_time == pytest.approx(steps["flat"].step_time, rel=1e-5)
