"""Tests of topp_human.subject.strength (Anderson et al. 2007 joint torque limits).

Oracles: Table 2 of the reference paper (typed in here from the paper text, independent of the
CSV package data), the anchor points of Eq. (14) (f(0) = 1, f(C4) = 0.75, f(C5) = 0.5), Eq. (14)
written out by hand, the sanity values of the shared notes (peak torques for 75 kg / 1.75 m),
finite differences, and structural properties (passive antisymmetry, tau_min <= tau_max).
"""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from topp_human.errors import ConfigError
from topp_human.subject.strength import (
    ACTION_KEYS,
    ACTIONS,
    AGE_GROUPS,
    ECCENTRIC_MODELS,
    EXTENSION_ACTION,
    FLEXION_ACTION,
    GRAVITY_ANDERSON,
    JOINTS,
    SEXES,
    AndersonParameters,
    Strength,
    ToeLimits,
    anderson_group,
    anderson_table,
    isometric_constant_limits,
)

GROUPS = [(sex, age) for sex in SEXES for age in AGE_GROUPS]
NAMES = ("C1", "C2", "C3", "C4", "C5", "C6", "B1", "k1", "B2", "k2")

# Table 2 of the reference paper ("Mean parameter value of active and passive torques for young
# male subject"), column by column, typed in from the paper text.
TABLE2 = {
    ("hip", "extension"): (0.161, 0.958, 0.932, 1.578, 3.190, 0.242, -1.210, -6.351, 0.476, 5.910),
    ("hip", "flexion"): (0.113, 0.738, -0.214, 2.095, 4.267, 0.218, 1.210, -6.351, -0.476, 5.910),
    ("knee", "extension"): (0.163, 1.258, 1.133, 1.517, 3.952, 0.095, 0.0, 0.0, -6.250, -4.521),
    ("knee", "flexion"): (0.087, 0.869, 0.522, 2.008, 5.233, 0.304, 0.0, 0.0, 6.250, -4.521),
    ("ankle", "plantarflexion"): (
        0.095, 1.391, 0.408, 0.987, 3.558, 0.295, -5.781e-4, -5.819, 0.967, 6.090,
    ),
    ("ankle", "dorsiflexion"): (
        0.033, 1.510, -0.187, 0.699, 1.940, 0.828, 5.781e-4, -5.819, -0.967, 6.090,
    ),
}  # fmt: skip


def young_male(mass=75.0, height=1.75, **kw):
    return Strength.for_group("male", "18-25", mass, height, **kw)


def eq14_by_hand(c1, c2, c3, c4, c5, c6, theta, w):
    """Eq. (14) of the paper, written out literally for one scalar (theta, omega), unclamped."""
    angle = math.cos(c2 * (theta - c3))
    if w >= 0:
        vel = (2 * c4 * c5 + w * (c5 - 3 * c4)) / (2 * c4 * c5 + w * (2 * c5 - 4 * c4))
    else:
        vel = (2 * c4 * c5 - w * (c5 - 3 * c4)) / (2 * c4 * c5 - w * (2 * c5 - 4 * c4))
        vel *= 1 - c6 * w
    return c1 * angle * vel


# ------------------------------------------------------------------------------------------
# Data
# ------------------------------------------------------------------------------------------


def test_young_male_rows_equal_paper_table2():
    rows = anderson_group("male", "18-25")
    assert set(rows) == set(TABLE2)
    for key, expected in TABLE2.items():
        got = tuple(getattr(rows[key], n) for n in NAMES)
        np.testing.assert_allclose(got, expected, rtol=0, atol=1e-12, err_msg=str(key))


def test_table_complete_and_std_same_keys():
    mean, std = anderson_table("mean"), anderson_table("std")
    assert len(mean) == len(std) == 36
    keys = [(r.joint, r.action, r.sex, r.age_group) for r in mean]
    assert len(set(keys)) == 36
    assert {(r.joint, r.action, r.sex, r.age_group) for r in std} == set(keys)
    for joint, action in ACTION_KEYS:
        assert sum(1 for r in mean if (r.joint, r.action) == (joint, action)) == 6
    assert all(isinstance(r, AndersonParameters) for r in mean)
    # Standard deviations are non-negative.
    assert all(getattr(r, n) >= 0 for r in std for n in NAMES)
    assert anderson_table() is anderson_table("mean")  # cached


def test_passive_antisymmetry_every_group():
    theta = np.linspace(-1.0, 2.0, 301)
    for sex, age in GROUPS:
        rows = anderson_group(sex, age)
        for joint in JOINTS:
            flex, ext = rows[(joint, FLEXION_ACTION[joint])], rows[(joint, EXTENSION_ACTION[joint])]
            np.testing.assert_allclose(flex.passive(theta), -ext.passive(theta), rtol=1e-12)
            assert (flex.k1, flex.k2) == (ext.k1, ext.k2)


def test_limits_use_flexor_row_passive():
    # With the active torque scaled to zero, both limits collapse onto the passive torque, which
    # must be the flexor row's Eq. (13).
    theta = np.linspace(-1.0, 2.0, 51)
    for sex, age in GROUPS:
        s = Strength.for_group(sex, age, 70.0, 1.70).scaled(0.0)
        rows = anderson_group(sex, age)
        for joint in JOINTS:
            lo, hi = s.limits(joint, theta, 1.3)
            f = rows[(joint, FLEXION_ACTION[joint])]
            expected = f.B1 * np.exp(f.k1 * theta) + f.B2 * np.exp(f.k2 * theta)
            np.testing.assert_allclose(lo, expected, rtol=1e-12, atol=1e-12)
            np.testing.assert_allclose(hi, expected, rtol=1e-12, atol=1e-12)


# ------------------------------------------------------------------------------------------
# Velocity factor
# ------------------------------------------------------------------------------------------


def test_velocity_factor_anchor_points_every_row():
    for r in anderson_table():
        f = r.velocity_factor(np.array([0.0, r.C4, r.C5]))
        np.testing.assert_allclose(f, [1.0, 0.75, 0.5], rtol=1e-12, err_msg=str(r.key))


def test_velocity_factor_continuous_at_zero():
    for r in anderson_table():
        eps = 1e-9
        left, right = r.velocity_factor(np.array([-eps, eps]))
        assert abs(left - 1.0) < 1e-8 and abs(right - 1.0) < 1e-8


def test_eccentric_branch_by_hand():
    # Ankle plantarflexion, young male, omega = -2 rad/s:
    # f = (2*0.987*3.558 + 2*(3.558 - 3*0.987)) / (2*0.987*3.558 + 2*(2*3.558 - 4*0.987))
    #     * (1 + 0.295*2)
    a = 2 * 0.987 * 3.558
    expected = (a + 2 * (3.558 - 3 * 0.987)) / (a + 2 * (2 * 3.558 - 4 * 0.987)) * (1 + 0.295 * 2)
    r = anderson_group("male", "18-25")[("ankle", "plantarflexion")]
    assert r.velocity_factor(-2.0) == pytest.approx(expected, rel=1e-12)
    # Every row, a few eccentric speeds below omega_max, against the literal Eq. (14).
    for r in anderson_table():
        for w in (-0.3, -1.0, -2.5):
            if -w >= r.omega_max:
                continue
            by_hand = eq14_by_hand(1.0, 0.0, 0.0, r.C4, r.C5, r.C6, 0.0, w)
            assert r.velocity_factor(w) == pytest.approx(by_hand, rel=1e-12)


def test_concentric_branch_and_omega_max_clamp():
    for r in anderson_table():
        for w in (0.5, 2.0, 4.0):
            if w < r.omega_max:
                by_hand = eq14_by_hand(1.0, 0.0, 0.0, r.C4, r.C5, r.C6, 0.0, w)
                assert r.velocity_factor(w) == pytest.approx(by_hand, rel=1e-12)
        if math.isfinite(r.omega_max):
            # At omega_max itself the numerator is zero up to round-off; beyond it, exactly 0.
            assert abs(r.velocity_factor(r.omega_max)) < 1e-12
            beyond = r.omega_max * np.array([1.001, 1.5, 3.0, 10.0])
            assert np.all(r.velocity_factor(beyond) == 0.0)
            assert np.all(r.velocity_factor(-beyond) == 0.0)  # mirrored eccentric form
            assert r.velocity_factor(0.99 * r.omega_max) > 0.0
        else:
            # Plantarflexors: no zero crossing; tends to (C5 - 3 C4) / (2 C5 - 4 C4) > 0.
            assert r.joint == "ankle" and r.action == "plantarflexion"
            limit = (r.C5 - 3 * r.C4) / (2 * r.C5 - 4 * r.C4)
            assert r.velocity_factor(1e6) == pytest.approx(limit, rel=1e-4)
            assert limit > 0


def test_denominator_safe():
    # 0 < C4 < C5 for every row, and wherever the numerator is positive the denominator is
    # positive (and >= numerator) over a wide velocity range.
    w = np.linspace(0.0, 100.0, 100001)
    for r in anderson_table():
        assert 0.0 < r.C4 < r.C5
        num = 2 * r.C4 * r.C5 + w * (r.C5 - 3 * r.C4)
        den = 2 * r.C4 * r.C5 + w * (2 * r.C5 - 4 * r.C4)
        assert np.all(den[num > 0] >= num[num > 0])
        assert np.all(den[num > 0] > 0)
        f = r.velocity_factor(np.concatenate([w, -w]))
        assert np.all(np.isfinite(f)) and np.all(f >= 0.0)


def test_row_with_pole_rejected():
    rows = dict(anderson_group("male", "18-25"))
    bad = rows[("hip", "extension")]
    rows[("hip", "extension")] = AndersonParameters(
        **{**bad.__dict__, "C4": 3.0, "C5": 2.0}  # C5 < C4: denominator could vanish
    )
    with pytest.raises(ConfigError, match="C4 < C5"):
        Strength(75.0, 1.75, "male", "18-25", rows, anderson_group("male", "18-25", "std"))


# ------------------------------------------------------------------------------------------
# Sanity values
# ------------------------------------------------------------------------------------------


def test_sanity_peak_isometric_75kg_175m():
    # Values of the shared notes (read off RBDL's figure), given to about 1 N·m. Exact values
    # C1 * 75 * 9.81 * 1.75: 207.3, 145.49, 209.9, 112.0, 122.3, 42.49 N·m; the notes' "146" for
    # the hip flexors is 145.49 rounded up, hence the tolerance of 0.51 N·m on integers.
    s = young_male()
    expected = {
        ("hip", "extension"): (207, 0.51),
        ("hip", "flexion"): (146, 0.51),
        ("knee", "extension"): (210, 0.51),
        ("knee", "flexion"): (112, 0.51),
        ("ankle", "plantarflexion"): (122, 0.51),
        ("ankle", "dorsiflexion"): (42.5, 0.051),
    }
    for key, (value, tol) in expected.items():
        assert s.peak_isometric(*key) == pytest.approx(value, abs=tol), key
    assert s.peak_isometric("hip", "flexion") == pytest.approx(0.113 * 75 * 9.81 * 1.75)
    assert GRAVITY_ANDERSON == 9.81
    assert s.torque_unit == pytest.approx(75.0 * 9.81 * 1.75)


def test_sanity_omega_max_young_male():
    rows = anderson_group("male", "18-25")
    expected = {
        ("hip", "extension"): 6.5,
        ("hip", "flexion"): 8.9,
        ("knee", "extension"): 20.0,
        ("knee", "flexion"): 26.6,
        ("ankle", "dorsiflexion"): 17.3,
    }
    for key, value in expected.items():
        assert round(rows[key].omega_max, 1) == value
    assert rows[("ankle", "plantarflexion")].omega_max == math.inf


def test_peak_isometric_is_max_of_active_isometric_curve():
    s = young_male()
    theta = np.linspace(-3.0, 4.0, 70001)
    for joint, action in ACTION_KEYS:
        curve = s.active_torque(joint, action, theta, 0.0)
        assert curve.max() == pytest.approx(s.peak_isometric(joint, action), rel=1e-6)
        row = s.parameters[(joint, action)]
        assert s.active_torque(joint, action, row.C3, 0.0) == pytest.approx(
            s.peak_isometric(joint, action), rel=1e-12
        )


# ------------------------------------------------------------------------------------------
# Limits
# ------------------------------------------------------------------------------------------


def test_limits_match_eq14_by_hand():
    s = young_male(eccentric="anderson")  # the literal Eq. (14); the plateau is tested below
    mgh = 75.0 * 9.81 * 1.75
    for joint in JOINTS:
        flex = s.parameters[(joint, FLEXION_ACTION[joint])]
        ext = s.parameters[(joint, EXTENSION_ACTION[joint])]
        for theta in (0.0, 0.3, 0.6):
            for thd in (-1.5, -0.4, 0.4, 1.5):
                lo, hi = s.limits(joint, theta, thd)
                p = flex.B1 * math.exp(flex.k1 * theta) + flex.B2 * math.exp(flex.k2 * theta)
                cf = [getattr(flex, n) for n in NAMES[:6]]
                ce = [getattr(ext, n) for n in NAMES[:6]]
                a_flex = max(0.0, eq14_by_hand(*cf, theta, thd)) * mgh
                a_ext = max(0.0, eq14_by_hand(*ce, theta, -thd)) * mgh
                assert hi == pytest.approx(p + a_flex, rel=1e-12, abs=1e-9)
                assert lo == pytest.approx(p - a_ext, rel=1e-12, abs=1e-9)


def test_angle_clamp():
    s = young_male()
    for joint, action in ACTION_KEYS:
        row = s.parameters[(joint, action)]
        half = 0.5 * math.pi / row.C2
        off = np.array([row.C3 - 1.2 * half, row.C3 + 1.2 * half, row.C3 + 3.5 * half])
        # Raw cosine: negative at 1.2*half, positive again at 3.5*half (second hump).
        raw = np.cos(row.C2 * (off - row.C3))
        assert raw[0] < 0 and raw[1] < 0 and raw[2] > 0
        for thd in (-2.0, 0.0, 2.0):
            assert np.all(s.active_torque(joint, action, off, thd) == 0.0)
        assert s.active_torque(joint, action, row.C3 + 0.9 * half, 0.0) > 0.0


def test_isometric_limits_equal_zero_velocity():
    s = Strength.for_group("female", "55-65", 62.0, 1.63)
    theta = np.linspace(-0.8, 1.8, 27)
    for joint in (*JOINTS, "toe"):
        lo0, hi0 = s.isometric_limits(joint, theta)
        lo, hi = s.limits(joint, theta, 0.0)
        np.testing.assert_array_equal(lo0, lo)
        np.testing.assert_array_equal(hi0, hi)


def test_broadcasting_and_shapes():
    s = young_male()
    lo, hi = s.limits("knee", np.zeros((3, 1)), np.linspace(-1, 1, 4))
    assert lo.shape == hi.shape == (3, 4)
    lo, hi = s.limits("hip", 0.2, 0.0)
    assert np.shape(lo) == () and float(hi) > float(lo)
    d_lo, d_hi = s.limit_derivatives("ankle", np.zeros(5), 0.0)
    assert d_lo.shape == d_hi.shape == (5,)
    lo, hi = s.limits("toe", np.zeros((2, 3)), 1.0)
    assert lo.shape == (2, 3)


@settings(max_examples=300, deadline=None)
@given(
    group=st.sampled_from(GROUPS),
    joint=st.sampled_from(JOINTS),
    mass=st.floats(30.0, 200.0),
    height=st.floats(1.2, 2.3),
    theta=st.floats(-1.0, 2.0),
    thetadot=st.floats(-10.0, 10.0),
)
def test_tau_min_le_tau_max_property(group, joint, mass, height, theta, thetadot):
    s = Strength.for_group(*group, mass, height)
    lo, hi = s.limits(joint, theta, thetadot)
    assert np.isfinite(lo) and np.isfinite(hi)
    assert lo <= hi


def test_tau_min_le_tau_max_grid_all_groups():
    theta, thetadot = np.meshgrid(np.linspace(-1, 2, 121), np.linspace(-10, 10, 81))
    for sex, age in GROUPS:
        s = Strength.for_group(sex, age, 70.0, 1.70)
        for joint in (*JOINTS, "toe"):
            lo, hi = s.limits(joint, theta, thetadot)
            assert np.all(lo <= hi)


def test_documented_same_sign_regions():
    # Module docstring: where passive torque beats the opposing active capacity (70 kg, 1.70 m).
    s = Strength.for_group("male", "18-25", 70.0, 1.70)
    assert s.isometric_limits("knee", -0.085)[0] > 0 > s.isometric_limits("knee", -0.07)[0]
    assert s.isometric_limits("hip", -0.53)[0] > 0 > s.isometric_limits("hip", -0.51)[0]
    assert s.isometric_limits("ankle", 0.51)[1] < 0 < s.isometric_limits("ankle", 0.48)[1]
    assert s.isometric_limits("hip", 0.90)[1] < 0 < s.isometric_limits("hip", 0.87)[1]
    old = Strength.for_group("female", ">65", 70.0, 1.70)
    assert old.isometric_limits("knee", 0.0)[0] > 0


# ------------------------------------------------------------------------------------------
# Derivatives
# ------------------------------------------------------------------------------------------


def _fd(s, joint, theta, thd, h=1e-6):
    lo_p, hi_p = s.limits(joint, theta, thd + h)
    lo_m, hi_m = s.limits(joint, theta, thd - h)
    return (lo_p - lo_m) / (2 * h), (hi_p - hi_m) / (2 * h)


def _near_kink(s, joint, thd, margin=1e-3):
    for action in ACTIONS[joint]:
        wmax = s.parameters[(joint, action)].omega_max
        if abs(abs(thd) - wmax) < margin:
            return True
    return abs(thd) < margin


def test_derivatives_vs_central_differences():
    rng = np.random.default_rng(0)
    for sex, age in GROUPS:
        s = Strength.for_group(sex, age, 70.0, 1.70).with_scale(knee_flexion=1.3)
        for joint in JOINTS:
            theta = rng.uniform(-1.0, 2.0, 40)
            thd = rng.uniform(-30.0, 30.0, 40)
            keep = np.array([not _near_kink(s, joint, w) for w in thd])
            theta, thd = theta[keep], thd[keep]
            d_lo, d_hi = s.limit_derivatives(joint, theta, thd)
            fd_lo, fd_hi = _fd(s, joint, theta, thd)
            np.testing.assert_allclose(d_lo, fd_lo, rtol=1e-5, atol=1e-5)
            np.testing.assert_allclose(d_hi, fd_hi, rtol=1e-5, atol=1e-5)


def test_derivative_one_sided_at_zero():
    s = young_male()
    h = 1e-7
    theta = np.array([0.0, 0.4, 0.9])
    for joint in JOINTS:
        lo0, hi0 = s.limits(joint, theta, 0.0)
        lo_p, hi_p = s.limits(joint, theta, h)
        lo_m, hi_m = s.limits(joint, theta, -h)
        d_lo_r, d_hi_r = s.limit_derivatives(joint, theta, 0.0)  # default side=+1
        d_lo_l, d_hi_l = s.limit_derivatives(joint, theta, 0.0, side=-1)
        np.testing.assert_allclose(d_hi_r, (hi_p - hi0) / h, rtol=1e-5, atol=1e-4)
        np.testing.assert_allclose(d_lo_r, (lo_p - lo0) / h, rtol=1e-5, atol=1e-4)
        np.testing.assert_allclose(d_hi_l, (hi0 - hi_m) / h, rtol=1e-5, atol=1e-4)
        np.testing.assert_allclose(d_lo_l, (lo0 - lo_m) / h, rtol=1e-5, atol=1e-4)
        # Element-wise side selection.
        d_lo_mix, _ = s.limit_derivatives(joint, theta, 0.0, side=np.array([1, -1, 1]))
        np.testing.assert_allclose(d_lo_mix, [d_lo_r[0], d_lo_l[1], d_lo_r[2]])
    # Closed form of the right derivative of the flexor factor: (C4 - C5) / (2 C4 C5).
    r = s.parameters[("hip", "flexion")]
    assert r.velocity_factor_derivative(0.0) == pytest.approx((r.C4 - r.C5) / (2 * r.C4 * r.C5))
    assert r.velocity_factor_derivative(0.0, side=-1) == pytest.approx(
        (r.C5 - r.C4) / (2 * r.C4 * r.C5) - r.C6
    )


def test_derivatives_at_clamp_boundaries():
    s = young_male()
    # Beyond omega_max (hip extensors concentric: thetadot < -6.52) the extensor part is clamped.
    wmax = s.parameters[("hip", "extension")].omega_max
    d_lo, _ = s.limit_derivatives("hip", 0.5, np.array([-wmax, -1.2 * wmax, -2 * wmax]))
    np.testing.assert_array_equal(d_lo, 0.0)
    # Just inside omega_max the one-sided derivative is non-zero and matches the FD.
    thd = -0.99 * wmax
    d_lo, _ = s.limit_derivatives("hip", 0.5, thd)
    fd_lo, _ = _fd(s, "hip", 0.5, thd, h=1e-7)
    assert d_lo != 0.0 and d_lo == pytest.approx(fd_lo, rel=1e-4)
    # Off the cosine lobe the active part is zero, so the derivative is zero.
    row = s.parameters[("knee", "extension")]
    off = row.C3 - 1.1 * 0.5 * math.pi / row.C2
    d_lo, _ = s.limit_derivatives("knee", off, np.array([-3.0, 0.0, 3.0]))
    np.testing.assert_array_equal(d_lo, 0.0)
    # Toe: constant limits.
    np.testing.assert_array_equal(s.limit_derivatives("toe", 0.1, 2.0), (0.0, 0.0))


# ------------------------------------------------------------------------------------------
# Scale factors
# ------------------------------------------------------------------------------------------


def test_scale_ankle_plantarflexion_only_active_part():
    base = young_male()
    strong = base.with_scale(ankle_plantarflexion=1.2)
    theta = np.linspace(-0.6, 0.5, 23)[:, None]
    thd = np.linspace(-4.0, 4.0, 9)[None, :]
    lo0, hi0 = base.limits("ankle", theta, thd)
    lo1, hi1 = strong.limits("ankle", theta, thd)
    p = base.passive_torque("ankle", theta)
    np.testing.assert_allclose(lo1 - p, 1.2 * (lo0 - p), rtol=1e-12, atol=1e-12)
    np.testing.assert_array_equal(hi1, hi0)
    for joint in ("hip", "knee"):
        np.testing.assert_array_equal(
            strong.limits(joint, theta, thd)[0], base.limits(joint, theta, thd)[0]
        )
        np.testing.assert_array_equal(
            strong.limits(joint, theta, thd)[1], base.limits(joint, theta, thd)[1]
        )
    assert strong.peak_isometric("ankle", "plantarflexion") == pytest.approx(
        1.2 * base.peak_isometric("ankle", "plantarflexion")
    )
    assert strong.scale[("ankle", "plantarflexion")] == 1.2
    assert base.scale[("ankle", "plantarflexion")] == 1.0  # copy, original untouched


def test_scale_key_forms_and_defaults():
    a = young_male(scale={("ankle", "plantarflexion"): 1.2})
    b = young_male(scale={"ankle_plantarflexion": 1.2})
    c = young_male().with_scale({"ankle_plantarflexion": 1.2})
    assert a == b == c and hash(a) == hash(b)
    assert dict(a.scale) == {
        k: (1.2 if k == ("ankle", "plantarflexion") else 1.0) for k in ACTION_KEYS
    }
    d = a.scaled(2.0)
    assert d.scale[("ankle", "plantarflexion")] == pytest.approx(2.4)
    assert d.scale[("hip", "flexion")] == 2.0
    e = a.scaled(0.5, actions=["knee_extension", ("hip", "flexion")])
    assert e.scale[("knee", "extension")] == 0.5 and e.scale[("hip", "flexion")] == 0.5
    assert e.scale[("ankle", "plantarflexion")] == 1.2


# ------------------------------------------------------------------------------------------
# Toe and constant model
# ------------------------------------------------------------------------------------------


def test_toe_limits_default_and_overrides():
    """Default: 0.20 N·m/kg each way (Goldmann et al. 2013) and a 25 N·m/rad passive spring
    (Falisse et al. 2022) about neutral: tau = -25 theta plus the box; no velocity dependence."""
    s = young_male()
    theta = np.linspace(-0.5, 0.8, 4)
    lo, hi = s.limits("toe", theta, np.linspace(-3, 3, 4))
    np.testing.assert_allclose(lo, -0.20 * s.mass - 25.0 * theta, rtol=1e-12)
    np.testing.assert_allclose(hi, 0.20 * s.mass - 25.0 * theta, rtol=1e-12)
    old = s.with_toe(ToeLimits(14.2, 14.2))  # the previous default: a box, no spring
    lo, hi = old.limits("toe", theta, np.zeros(4))
    np.testing.assert_array_equal(lo, -14.2)
    np.testing.assert_array_equal(hi, 14.2)
    net = s.with_toe(ToeLimits.per_body_mass(0.30))
    assert net.toe.bounds(net) == pytest.approx((-0.30 * s.mass, 0.30 * s.mass))
    assert net.toe.stiffness == 0.0
    t = s.with_toe(ToeLimits(flexion=25.0, extension=10.0))
    assert t.toe.bounds(t) == (-25.0, 10.0)
    frac = young_male(toe=ToeLimits.fraction_of_ankle(0.1), scale={"ankle_plantarflexion": 2.0})
    pf = frac.peak_isometric("ankle", "plantarflexion")
    assert frac.toe.bounds(frac) == pytest.approx((-0.1 * pf, 0.1 * pf))


def test_isometric_constant_limits():
    s = young_male(scale={"hip_extension": 0.9})
    box = isometric_constant_limits(s)
    assert set(box) == {"hip", "knee", "ankle", "toe"}
    assert box["hip"] == pytest.approx((-0.9 * 0.161 * s.torque_unit, 0.113 * s.torque_unit))
    assert box["knee"] == pytest.approx((-0.163 * s.torque_unit, 0.087 * s.torque_unit))
    assert box["ankle"] == pytest.approx((-0.095 * s.torque_unit, 0.033 * s.torque_unit))
    assert box["toe"] == pytest.approx((-0.20 * s.mass, 0.20 * s.mass))  # the box, no spring


# ------------------------------------------------------------------------------------------
# Bad inputs
# ------------------------------------------------------------------------------------------


@pytest.mark.parametrize(
    ("kwargs", "match"),
    [
        (dict(sex="man"), "sex = 'man' is not one of"),
        (dict(age_group="30-40"), r"age_group = '30-40' is not one of .*18-25"),
        (dict(height=175.0), "height .* implausible"),
        (dict(mass=-70.0), "mass = -70.0 must be finite and > 0"),
        (dict(mass=float("nan")), "mass"),
        (dict(scale={"ankle_pf": 1.2}), r"unknown; valid keys: .*ankle_plantarflexion"),
        (dict(scale={("toe", "flexion"): 1.2}), r"unknown; valid keys.*toe_limits=ToeLimits"),
        (dict(scale={"mtp": 1.2}), r"unknown; valid keys.*toe_limits=ToeLimits"),
        (dict(scale={"knee_extension": -0.1}), "finite and >= 0"),
        (dict(scale={"knee_extension": math.inf}), "finite and >= 0"),
        (dict(scale={"knee_extension": True}), "not a number"),
        (dict(scale={"knee_extension": 1.0, ("knee", "extension"): 2.0}), "twice"),
        (dict(scale=1.2), "must be a mapping"),
    ],
)
def test_bad_construction_raises_config_error(kwargs, match):
    args = dict(sex="male", age_group="18-25", mass=75.0, height=1.75)
    args.update(kwargs)
    with pytest.raises(ConfigError, match=match):
        Strength.for_group(**args)


def test_bad_calls_raise_config_error():
    s = young_male()
    with pytest.raises(ConfigError, match="statistic = 'median'"):
        anderson_table("median")
    with pytest.raises(ConfigError, match="joint = 'elbow' is not one of"):
        s.limits("elbow", 0.0, 0.0)
    with pytest.raises(ConfigError, match="action = 'flexion' is not one of"):
        s.peak_isometric("ankle", "flexion")
    with pytest.raises(ConfigError, match="non-finite"):
        s.limits("knee", np.array([0.0, np.nan]), 0.0)
    with pytest.raises(ConfigError, match="not numeric"):
        s.limits("knee", "zero", 0.0)
    with pytest.raises(ConfigError, match="side"):
        s.limit_derivatives("knee", 0.0, 0.0, side=0)
    with pytest.raises(ConfigError, match="unknown; valid keys") as info:
        s.with_scale(ankle_plantar=1.1)
    assert "ToeLimits" not in str(info.value)  # the toe's pointer only for a toe key
    with pytest.raises(ConfigError, match="finite and >= 0"):
        s.scaled(-1.0)
    with pytest.raises(ConfigError, match="ToeLimits flexion"):
        ToeLimits(flexion=-1.0)
    with pytest.raises(ConfigError, match="must be a ToeLimits"):
        young_male(toe=14.2)
    with pytest.raises(ConfigError, match="needs a Strength"):
        isometric_constant_limits("young male")


# ---- exact ranges of the velocity factor (the relaxations rest on them) ---------------------


def test_eccentric_peak_bounded_except_the_plantarflexors():
    """Of the 36 Table-3 rows, the eccentric factor f(u)(1 + C6 u) is bounded for the 30 rows
    with 3 C4 > C5 (f reaches 0 at omega_max) and unbounded for the 6 plantarflexor rows
    (3 C4 < C5: f tends to b / c > 0 and C6 > 0). Where bounded, its peak equals the maximum
    of a dense scan of u in [0, omega_max] (step 1e-4 rad/s; the scan can only fall short of
    the true peak, by at most max|g'| * 5e-5 ~ 1e-4) and is at least 1 (g(0) = 1)."""
    rows = anderson_table()
    unbounded = [r for r in rows if not math.isfinite(r.eccentric_peak)]
    assert {(r.joint, r.action) for r in unbounded} == {("ankle", "plantarflexion")}
    assert len(unbounded) == 6
    for r in rows:
        assert (3.0 * r.C4 < r.C5) == (not math.isfinite(r.eccentric_peak))
        if math.isfinite(r.eccentric_peak):
            u = np.arange(0.0, r.omega_max + 1e-4, 1e-4)
            scan = float(r.velocity_factor(-u).max())
            assert scan <= r.eccentric_peak + 1e-12
            assert r.eccentric_peak - scan < 1e-4
            assert r.eccentric_peak >= 1.0


@given(
    row=st.integers(0, 35),
    a=st.floats(-30.0, 30.0),
    b=st.floats(-30.0, 30.0),
    model=st.sampled_from(ECCENTRIC_MODELS),
)
@settings(max_examples=80, deadline=None)
def test_velocity_factor_range_contains_and_attains(row, a, b, model):
    """Over any interval [lo, hi] the exact range contains every sampled factor (2001 samples)
    and is attained up to the sampling step (it is a min / max over the interval)."""
    r = dataclasses.replace(anderson_table()[row], eccentric=model)
    lo, hi = min(a, b), max(a, b)
    fmin, fmax = r.velocity_factor_range(lo, hi)
    w = np.linspace(lo, hi, 2001)
    f = r.velocity_factor(w)
    assert np.all(f >= fmin - 1e-12) and np.all(f <= fmax + 1e-12)
    # attained: the factor's slope is below 1 s/rad in magnitude for every row (0.74 at most,
    # measured on |omega| <= 30 rad/s), so the samples come within step / 2 of the extremes
    step = (hi - lo) / 2000
    assert f.min() - fmin <= step + 1e-12 and fmax - f.max() <= step + 1e-12


def test_limit_range_bounds_the_limits_over_velocity_intervals():
    """Strength.limit_range against dense sampling for every group and joint: the sampled
    limits lie inside [outer ends] and reach the inner ends (up to the sampling step)."""
    theta = np.linspace(-0.8, 1.4, 9)
    for sex, age in GROUPS:
        s = Strength.for_group(sex, age, 70.0, 1.7)
        for joint in ("hip", "knee", "ankle", "toe"):
            for lo, hi in ((-4.0, -0.5), (0.2, 6.0), (-2.0, 3.0)):
                mn_lo, mn_hi, mx_lo, mx_hi = s.limit_range(joint, theta, lo, hi)
                v = np.linspace(lo, hi, 4001)
                t_lo, t_hi = s.limits(joint, theta[:, None], v[None, :])
                tol = 1e-9 * s.torque_unit
                assert np.all(t_lo.min(axis=1) >= mn_lo - tol)
                assert np.all(t_hi.max(axis=1) <= mx_hi + tol)
                assert np.all(t_lo.max(axis=1) <= mn_hi + tol)
                assert np.all(t_hi.min(axis=1) >= mx_lo - tol)
                # attained up to the sampling step (slopes below 1e3 N·m·s/rad here)
                gap = 1e3 * (hi - lo) / 4000
                assert np.all(t_lo.min(axis=1) - mn_lo <= gap)
                assert np.all(mx_hi - t_hi.max(axis=1) <= gap)
    # an infinite interval: the plantarflexors' eccentric limit is unbounded, the others not
    s = young_male()
    mn_lo, _, _, mx_hi = s.limit_range("ankle", np.array([0.0]), -math.inf, math.inf)
    assert mn_lo[0] == -math.inf and math.isfinite(mx_hi[0])


# ------------------------------------------------------------------------------------------
# Eccentric plateau
# ------------------------------------------------------------------------------------------


def test_eccentric_plateau_is_anderson_up_to_its_peak_then_holds_it():
    """``eccentric="plateau"``: Anderson's curve up to the lengthening speed of its largest
    value (found here by a 1e-4 rad/s scan, independently of the closed-form stationary
    points), that largest value beyond; concentric side and the plantarflexors (no finite
    omega_max) unchanged."""
    for r in anderson_table():
        p = dataclasses.replace(r, eccentric="plateau")
        conc = np.linspace(0.0, 40.0, 401)
        np.testing.assert_array_equal(p.velocity_factor(conc), r.velocity_factor(conc))
        if not math.isfinite(r.omega_max):
            assert p.eccentric_hold == math.inf
            u = np.linspace(0.0, 40.0, 401)
            np.testing.assert_array_equal(p.velocity_factor(-u), r.velocity_factor(-u))
            continue
        u = np.arange(0.0, r.omega_max, 1e-4)
        g = r.velocity_factor(-u)
        u_star, g_star = u[np.argmax(g)], g.max()
        assert p.eccentric_hold == pytest.approx(u_star, abs=2e-4)
        below = u <= p.eccentric_hold
        np.testing.assert_array_equal(p.velocity_factor(-u[below]), g[below])
        beyond = p.eccentric_hold + np.array([1e-3, 1.0, r.omega_max, 10 * r.omega_max])
        np.testing.assert_allclose(p.velocity_factor(-beyond), g_star, rtol=1e-7)
        assert p.eccentric_peak == pytest.approx(r.eccentric_peak, rel=1e-12)
        assert np.all(p.velocity_factor(-beyond) >= 1.0 - 1e-12)  # never below isometric


def test_eccentric_plateau_derivative_vs_central_differences():
    h = 1e-6
    for r in anderson_table():
        p = dataclasses.replace(r, eccentric="plateau")
        hold = p.eccentric_hold
        w = -np.array([0.2, 1.0, 3.0, 7.0, 15.0, 40.0])
        w = w[np.abs(-w - hold) > 1e-3]  # away from the kink at the hold speed
        fd = (p.velocity_factor(w + h) - p.velocity_factor(w - h)) / (2 * h)
        np.testing.assert_allclose(p.velocity_factor_derivative(w), fd, atol=1e-6)


def test_eccentric_model_default_and_rejected():
    assert young_male().eccentric == "plateau"
    assert all(r.eccentric == "plateau" for r in young_male().parameters.values())
    assert all(
        r.eccentric == "anderson" for r in young_male(eccentric="anderson").parameters.values()
    )
    with pytest.raises(ConfigError, match="eccentric = 'hill'.*plateau.*anderson"):
        young_male(eccentric="hill")
