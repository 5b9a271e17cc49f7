"""Infeasibility explained: the InfeasibleError carries where, what binds, and what would help.

The oracle of a reported factor is two more solves on the explanation's grid
(:data:`~topp_human.required.EXPLAIN_N_GRID` stages): just above the factor a step exists
(and passes its re-check), just below it does not.
"""

import pytest

import topp_human as th
from topp_human.required import (
    EXPLAIN_MAX_SCALE,
    EXPLAIN_N_GRID,
    EXPLAIN_RTOL,
)
from topp_human.solver.search import scaled_subject as _scaled_subject
from topp_human.subject.strength import ACTION_KEYS

ABOVE, BELOW = 1.0 + 1.5 * EXPLAIN_RTOL, 1.0 / (1.0 + 1.5 * EXPLAIN_RTOL)


def _explained(**kw):
    with pytest.raises(th.InfeasibleError) as info:
        th.solve(**kw)
    err = info.value
    assert err.phase in ("DSP", "SSP_FF", "SSP_FR") and 0.0 <= err.s <= 1.0
    assert err.binding and all(":" in b for b in err.binding)
    return err


def _oracle(**kw):
    """Whether a step exists on the explanation's grid (a found one must verify)."""
    try:
        result = th.solve(n_grid=EXPLAIN_N_GRID, explain=False, **kw)
    except th.InfeasibleError:
        return False
    report = result.verify()
    assert report["torque_grid"] < 1e-6 and report["contact_grid"] < 1e-6
    return True


@pytest.mark.parametrize(
    "scale",
    [
        pytest.param(dict.fromkeys(ACTION_KEYS, 0.3), id="every-joint-0.3"),
        pytest.param({"knee_extension": 0.1}, id="knee-extension-0.1"),
    ],
)
def test_weak_subject_gets_the_strength_factor(scale):
    """The factor is checked by the oracle (a step just above it, none just below), not
    against a stored value. The knee extensors alone at 0.1: on the default model (sole patches,
    the trial's calibration) 0.2 still has a step at 0.55 m (1.32 m/s), 0.1 has none (the knee
    extensors bind in SSP_FF), measured with ``th.solve(..., explain=False)``."""
    weak = th.Subject(strength_scale=scale)
    err = _explained(subject=weak, step_length=0.55)
    assert any(b.startswith("torque:") for b in err.binding)
    k = err.strength_scale
    assert 1.0 < k < EXPLAIN_MAX_SCALE
    assert err.strength_scale_reason is None
    assert err.friction_required is None and "not searched" in err.friction_reason
    assert f"multiplied by {k:.3g}" in str(err)
    assert _oracle(subject=_scaled_subject(weak, k * ABOVE), step_length=0.55)
    assert not _oracle(subject=_scaled_subject(weak, k * BELOW), step_length=0.55)


def test_slippery_floor_gets_the_friction_coefficient():
    err = _explained(step_length=0.55, friction=0.05)
    assert any(b.startswith("friction:") for b in err.binding)
    mu = err.friction_required
    assert 0.05 < mu < 0.67  # the oracle below checks the value itself
    assert f"friction >= {mu:.3g}" in str(err)
    # a torque row binds too, so strength was searched: it does not help on this floor
    assert err.strength_scale is None
    assert f"multiplied by {EXPLAIN_MAX_SCALE:g}" in err.strength_scale_reason
    assert _oracle(step_length=0.55, friction=mu * ABOVE)
    assert not _oracle(step_length=0.55, friction=mu * BELOW)


#: The previous default model: point contacts and Winter's 1991 calibration (the toe flexors
#: not calibrated), on which the toe's flexors and friction conflict (see below).
POINT_WINTER = th.Subject(
    foot=th.subject.FootGeometry(heel_depth=0, ball_depth=0), strength_calibration="winter1991"
)


def test_no_factor_up_to_the_bound_is_said_so():
    """Friction 0.1 at the default step length, 60 stages, on the previous default model
    (point contacts, ``strength_calibration="winter1991"``): at the end of single support the
    stance toe's flexors and the toe link's friction conflict (both families bind, so both
    factors are searched): no strength factor up to 8 gives a step, more grip does (the
    factor found has a step: the oracle). On the default model the toe flexors are calibrated
    (factor 2.881) and only friction and the ZMP bind, so strength would not be searched."""
    err = _explained(subject=POINT_WINTER, friction=0.1, n_grid=60)
    assert {b.split(":")[0] for b in err.binding} >= {"friction", "torque"}
    assert err.strength_scale is None
    assert "no step even with every strength scale factor multiplied by 8" in str(err)
    assert "strength alone does not make this step possible" in err.strength_scale_reason
    assert 0.1 < err.friction_required < 1.0
    assert _oracle(subject=POINT_WINTER, friction=err.friction_required * ABOVE)
    assert not _oracle(subject=POINT_WINTER, friction=err.friction_required * BELOW)
    assert err.binding[0] in str(err)


def test_explain_false_raises_at_once_without_factors():
    weak = th.Subject(strength_scale=dict.fromkeys(ACTION_KEYS, 0.3))
    with pytest.raises(th.InfeasibleError) as info:
        th.solve(weak, step_length=0.55, n_grid=60, explain=False)
    err = info.value
    assert err.binding and err.phase
    assert err.strength_scale is None and err.friction_required is None
    assert "becomes possible" not in str(err)


def test_strength_factor_of_the_papers_strength_model():
    """Anderson's published means (strength_calibration="none") at the default step length:
    a uniform strength factor between 1 and 8 makes a step, and that factor has one (oracle);
    the caller's (coarser) grid is used for the search."""
    weak = th.Subject(strength_calibration="none")
    err = _explained(subject=weak, n_grid=60)
    k = err.strength_scale
    assert 1.0 < k < EXPLAIN_MAX_SCALE
    assert "grid of 60 stages" in str(err)
    # the oracle on the caller's grid: a step just above the factor, none just below
    oracle = dict(n_grid=60, explain=False)
    report = th.solve(_scaled_subject(weak, k * ABOVE), **oracle).verify()
    assert report["torque_grid"] < 1e-6 and report["contact_grid"] < 1e-6
    with pytest.raises(th.InfeasibleError):
        th.solve(_scaled_subject(weak, k * BELOW), **oracle)


def test_bisection_treats_an_unconverged_fixed_point_as_no_answer():
    """A ConvergenceError is neither "step" nor "no step": at the upper bound the search comes
    down until a solve answers, inside the bracket it counts as no step found, so the value
    returned always has a step. Oracle: a predicate with a known threshold (1.6) that gives no
    answer above 3, as the fixed point does for very strong subjects."""
    from topp_human.solver.search import NotFound as _NotFound
    from topp_human.solver.search import bisect as _bisect

    def feasible(k):
        if k > 3.0:
            return None
        return k >= 1.6

    value, lower, _ = _bisect(feasible, 0.25, 4.0, 1e-3)
    assert lower < 1.6 <= value <= 1.6 * (1 + 1e-3)
    with pytest.raises(_NotFound) as info:
        _bisect(lambda k: None if k > 3.0 else False, 0.25, 4.0, 1e-3)
    assert info.value.unconverged and info.value.bound <= 3.0
    with pytest.raises(_NotFound) as info:
        _bisect(lambda k: False, 0.25, 4.0, 1e-3)
    assert not info.value.unconverged and info.value.bound == 4.0
