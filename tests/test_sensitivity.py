"""Sensitivities of the speed from one solve's multipliers, against finite differences.

Oracle: central finite differences of full solves, ``Subject(strength_scale={name: 1 ± h})``
(toe capacities and friction likewise), not derived from the multipliers.

How h was chosen: h = 1e-3. Smaller steps drown in the fixed point's tolerance (tol = 1e-6 in
ṡ moves the speed by about 1e-6 of itself, 7e-7 m/s, i.e. 4e-4 m/s in a difference over
2h = 2e-3; measured, the differences agree with the multipliers to 1e-5 relatively). Larger
ones cross active-set switches: for the default subject a switch 0.3-1 % below the default
hip-flexor and dorsiflexor strength bends the left difference at h = 1e-2 by 2-4 %
(right 0.1309, left 0.1339 m/s for the hip flexors), which is a property of the speed, not an
error of either side.

Tolerance (issue 13): 5 % relative or 2e-3 m/s absolute.
"""

from __future__ import annotations

import numpy as np
import pytest

import topp_human
from topp_human import Subject
from topp_human.sensitivities import CAPACITIES, finite_difference

H = 1e-3
RTOL, ATOL = 0.05, 2e-3

#: (subject, solve options, capacities checked, kinks checked): the default subject at its own
#: step length, two other groups at step lengths where they walk, and the previous calibration
#: ("winter1991", the toe as given); the capacities with the largest sensitivities of each (those
#: that bind), and friction. Measured on the default model (sole patches, the trial's
#: calibration): the capacities under "kinks" have one-sided derivatives that differ (by
#: 0.7-4 %), there the central difference must lie between them. The calibrated toe flexors
#: (x2.88 from the trial) are checked only on "winter1991": under "gait" the calibration raises
#: the toe's capacity to what the trial needs whatever ``ToeLimits`` give, so the finite
#: difference through ``ToeLimits`` (the oracle's only handle on the toe) measures 0 there
#: (female 55-65: 0 against the multipliers' +0.0165 / -0.0166 m/s).
CASES = {
    "default": ({}, {}, ("hip_flexion", "ankle_dorsiflexion", "friction"),
                ("toe_extension", "ankle_plantarflexion")),
    "male >65": ({"sex": "male", "age_group": ">65"}, {"step_length": 0.6},
                 ("ankle_dorsiflexion", "hip_flexion", "toe_flexion"), ()),
    "female 55-65": ({"sex": "female", "age_group": "55-65"}, {"step_length": 0.5},
                     ("knee_flexion", "hip_flexion", "knee_extension"),
                     ("ankle_plantarflexion",)),
    "winter1991": ({"strength_calibration": "winter1991"}, {}, ("ankle_plantarflexion",),
                   ("toe_flexion", "hip_flexion", "toe_extension")),
}  # fmt: skip


@pytest.fixture(scope="module")
def solved():
    out = {}
    for label, (kw, opts, _, _) in CASES.items():
        result = topp_human.solve(Subject(**kw), **opts)
        out[label] = (result, topp_human.sensitivity(result))
    return out


@pytest.mark.parametrize("label", list(CASES))
def test_sensitivities_agree_with_central_differences(solved, label):
    kw, opts, names, kinks = CASES[label]
    result, sens = solved[label]
    assert sens.step_time_gap < 1e-5  # the result is the optimum of its own tangents
    for name in names:
        fd, _, _ = finite_difference(Subject(**kw), name, H, **opts)
        assert sens.differentiable[name], sens.notes[name]
        value = sens.speed[name]
        assert abs(value - fd) <= max(RTOL * abs(fd), ATOL), (label, name, value, fd)
    for name in kinks:  # the central difference lies between the one-sided derivatives
        fd, _, _ = finite_difference(Subject(**kw), name, H, **opts)
        assert not sens.differentiable[name]
        lo, hi = sens.increase[name], sens.decrease[name]
        tol = max(RTOL * abs(fd), ATOL)
        assert lo - tol <= fd <= hi + tol, (label, name, lo, hi, fd)


def test_the_table_is_complete_and_consistent(solved):
    result, sens = solved["default"]
    assert set(sens.speed) == set(CAPACITIES)
    # the breakdowns add up to the central value, which is the derivative where one exists
    for name in CAPACITIES:
        assert sum(sens.by_side[name].values()) == pytest.approx(sens.central[name], abs=1e-9)
        assert sum(sens.by_phase[name].values()) == pytest.approx(sens.central[name], abs=1e-9)
        assert np.sum(sens.by_point[name]) == pytest.approx(sens.central[name], abs=1e-9)
        assert sens.increase[name] <= sens.decrease[name] + 1e-12
        if sens.differentiable[name]:
            assert sens.central[name] == pytest.approx(sens.speed[name], abs=1e-5)
    # the default subject (sole patches, the trial's calibration) is limited by its swing
    # (left) leg's hip flexors, where ṡ touches the maximum velocity curve early in SSP_FF
    # (measured: 0.511 m/s, s = 0.242, 96 % of the gains; with point contacts and "winter1991"
    # it was the stance ankle's dorsiflexors); left leg only, none of it in SSP_FR
    lead = "hip_flexion"
    assert sens.ranked()[0] == lead
    by_phase = sens.by_phase[lead]
    assert by_phase["DSP"] + by_phase["SSP_FF"] == pytest.approx(sens.speed[lead], rel=1e-6)
    assert by_phase["SSP_FR"] == pytest.approx(0.0, abs=1e-9)
    assert sens.by_side[lead]["right"] == pytest.approx(0.0, abs=1e-9)
    per = sens.per_torque[lead]
    assert per == pytest.approx(sens.speed[lead] / sens.capacity[lead])
    text = sens.to_text()
    assert text.splitlines()[3].startswith(lead)


def test_velocity_dependence_enters_as_the_active_torque_at_the_steps_own_velocity(solved):
    """Each tangent row's derivative in ln k, dh - dG y*, is the active torque k A(theta*,
    theta_dot*) at the solution (its slope terms cancel at y*), evaluated here independently by
    Strength.active_torque at the result's joint angles and velocities; and it differs from
    the isometric value, so the velocity dependence matters."""
    from topp_human.multipliers import _context, _stages, _zeroed
    from topp_human.solver.socp import solve_socp

    result, _ = solved["default"]
    model, path, prepared, torque, contact = _context(result)
    x = np.asarray(result.sdot) ** 2
    base = _stages(model, path, prepared, [torque, contact], x)
    tq, ct, _ = _zeroed("ankle_plantarflexion", torque, contact)
    zero = _stages(model, path, prepared, [tq, ct], x)
    prof = solve_socp(base, True)
    strength = result.subject.strength
    theta = result.joint_angles["ankle_r"]
    omega = -result.joint_velocities["ankle_r"]  # plantarflexor shortening velocity
    expected = strength.active_torque("ankle", "plantarflexion", theta, omega)
    isometric = strength.active_torque("ankle", "plantarflexion", theta, 0.0)
    names = base.names
    checked = 0
    for i in range(len(base.G)):
        m = len(names[base.phase_index[i]])
        j = names[base.phase_index[i]].index("torque:ankle_r:min")
        d = (base.h[i] - zero.h[i]) - (base.G[i] - zero.G[i]) @ np.asarray(prof.y[i])
        assert d[j] == pytest.approx(expected[i], rel=1e-4, abs=1e-6)  # start of stage i
        assert d[m + j] == pytest.approx(expected[i + 1], rel=1e-4, abs=1e-6)  # its end
        checked += 1
    assert checked == len(base.G)
    moving = np.abs(omega) > 0.5
    assert np.max(np.abs(expected - isometric)[moving] / isometric[moving]) > 0.05


def test_a_kink_is_reported_with_both_sides():
    """A problem whose optimal multipliers are not unique: two identical torque rows (the same
    limit given twice) make every split of the multiplier optimal; a capacity that enters only
    one copy then has a kink: an increase gains nothing (the other copy still binds) and a
    decrease loses the full amount."""
    from topp_human.multipliers import _Face

    class _Stages:
        pass

    # one stage: u, x; rows u <= 1 twice (a duplicated bound), x <= 4 at both ends, x >= 0
    st = _Stages()
    st.delta = np.array([0.5])
    st.G = [np.array([[1.0, 0.0], [1.0, 0.0], [0.0, -1.0]])]
    st.h = [np.array([1.0, 1.0, 0.0])]

    class _P:
        x = np.array([1.0, 2.0])
        y = [np.array([1.0, 1.0])]

    face = _Face(st, _P, [np.array([0.1, 0.1, 0.0])], periodic=False)
    coef = np.zeros(face.n_lam)
    coef[0] = 1.0  # the derivative picks the first copy's multiplier
    lo, hi = face.extremes(coef)
    assert lo == pytest.approx(0.0, abs=1e-9)
    assert hi > 1e-3


def test_unsupported_model_is_a_config_error():
    result = topp_human.solve(torque_limits="constant", step_length=0.6)
    with pytest.raises(topp_human.ConfigError, match="constant"):
        topp_human.sensitivity(result)


def test_a_result_with_other_constraint_families_is_a_config_error():
    """A prosthesis adds a family whose rows the sensitivity does not differentiate: a clear
    error naming it, not a silently wrong number (it used to fail on mismatched shapes)."""
    from topp_human.constraints import PoweredAnkle

    subject = topp_human.Subject(prosthesis=PoweredAnkle("r", 150.0, 60.0))
    # 100 stages: at 40 and 80 the sole patches' push-off fails the re-check between points
    result = topp_human.solve(subject, stride=False, n_grid=100, step_length=0.6)
    with pytest.raises(topp_human.ConfigError, match="PoweredAnkle"):
        topp_human.sensitivity(result)


def test_the_text_says_why_a_briefly_binding_capacity_can_lead(solved):
    """The claim the table's note makes, checked on the default subject: the gain of each
    capacity with a large share of the gains (10 % or more) comes mostly (over 80 %) from one
    point, a point where ṡ touches the maximum velocity curve (within one grid step); a
    capacity binding along an arc gains little; its binding share agrees with the
    saturation table's (result.saturation weighted by the phases' durations, to one stage);
    and a capacity can carry a large share of the gains while binding briefly. (On the
    default model one capacity leads: the hip flexors, 96 % of the gains, 100 % from
    s = 0.242; the next, the dorsiflexors, 3 %, bind along SSP_FF, 22 % of the step. With point
    contacts and "winter1991" three capacities shared the gains, each from a touch point.)"""
    from topp_human.sensitivities import binding_shares

    result, sens = solved["default"]
    assert sens.touch_points
    ds = float(np.max(np.diff(result.s)))
    gains = {n: max(sens.increase[n], 0.0) for n in CAPACITIES}
    total = sum(gains.values())
    leading = [n for n in sens.ranked() if gains[n] >= 0.1 * total]
    assert leading and leading[0] == sens.ranked()[0]
    for name in leading:
        assert sens.peak_share[name] > 0.8, name
        assert min(abs(sens.peak_s[name] - t) for t in sens.touch_points) <= ds * 1.01, name
    shares = binding_shares(result)
    assert shares == dict(sens.binding_share)
    table = result.step_saturation()
    from_table = sum(v for k, v in table.items() if k.startswith("torque:ankle_") and
                     k.endswith(":max"))  # fmt: skip
    stage = float(np.max(np.diff(result.t)) / result.t[-1])  # one stage's share of the step
    assert shares["ankle_dorsiflexion"] == pytest.approx(from_table, abs=2 * stage)
    hip = gains["hip_flexion"] / total
    assert hip > 2.0 * shares["hip_flexion"]  # 96 % of the gains, bound 1 % of the step
    dorsi = gains["ankle_dorsiflexion"] / total
    assert dorsi < 0.5 * shares["ankle_dorsiflexion"]  # 3 % of the gains, bound 22 %
    text = sens.to_text()
    assert "Binding time is not influence" in text
    assert f"{100 * hip:.0f}%" in text
