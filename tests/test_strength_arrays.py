"""The strength functions on arrays (all joints at once) against the row-by-row evaluation.

Oracles: the row methods of :class:`AndersonParameters` and the joint-by-joint
:meth:`Strength.limits` / :meth:`Strength.limit_derivatives` (the evaluation the solver used
before the stacked one; they must agree bit for bit, since the stacked functions do the same
floating-point operations, and the solver's results may not move), Eq. (14) written out here
with the ``math`` module (an independent formulation, to 1e-12 relative: a few roundings of
the same quotients), and the torque rows built joint by joint by ``TorqueLimits._tangent``.
Inputs are drawn by hypothesis with the limits' edges mixed in: zero velocity (both one-sided
derivatives), exactly ``omega_max`` and the plateau's hold speed (both signs), the ends of the
cosine lobe, zero capacity (scale 0), calibration factors and the uniform strength factor.
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

import topp_human as th
from topp_human.constraints import TorqueLimits
from topp_human.constraints.base import Secant, SpeedWindow
from topp_human.constraints.torque import _largest_excess
from topp_human.dynamics import PlanarHumanModel
from topp_human.dynamics.conventions import JOINT_ANGLE_JACOBIAN, JOINTS, joint_angles
from topp_human.dynamics.phases import phase_dynamics
from topp_human.subject.strength import (
    ACTION_KEYS,
    AGE_GROUPS,
    ECCENTRIC_MODELS,
    SEXES,
    StackedParameters,
    Strength,
)

BASES = ("hip", "knee", "ankle")


def _strength(sex, age, eccentric, scale=None, calibration=None, factor=1.0):
    s = Strength.for_group(sex, age, mass=70.0, height=1.7, eccentric=eccentric)
    s = Strength(s.mass, s.height, s.sex, s.age_group, s.parameters, s.std, scale=scale,
                 toe=s.toe, calibration=calibration, eccentric=eccentric)  # fmt: skip
    return s if factor == 1.0 else s.scaled(factor)


def _edges(row):
    """Velocities [rad/s] at which the factor changes branch, both signs, and nearby."""
    out = [0.0, row.C4, row.C5]
    for v in (row.omega_max, row.eccentric_hold):
        if math.isfinite(v):
            out += [v, np.nextafter(v, 0.0), np.nextafter(v, np.inf)]
    return np.array(out + [-v for v in out])


def _lobe_edges(row):
    """Angles [rad] at the ends of the cosine's central lobe, and just inside / outside."""
    e = [row.C3 + sign * 0.5 * math.pi / row.C2 for sign in (-1.0, 1.0)]
    return np.array([x for v in e for x in (v, np.nextafter(v, 0.0), np.nextafter(v, 9.0))])


def _eq14(row, omega):
    """Clamped velocity factor of Eq. (14), written out per scalar (plateau included)."""
    a, b, c = 2 * row.C4 * row.C5, row.C5 - 3 * row.C4, 2 * row.C5 - 4 * row.C4

    def f(u):
        return (a + b * u) / (a + c * u) if a + b * u > 0 else 0.0

    if omega >= 0:
        return f(omega)
    u = min(-omega, row.eccentric_hold)
    return f(u) * (1 + row.C6 * u)


groups = st.sampled_from([(s, a) for s in SEXES for a in AGE_GROUPS])
models = st.sampled_from(ECCENTRIC_MODELS)
speeds = st.floats(-40.0, 40.0, allow_nan=False)
angles = st.floats(-2.5, 3.0, allow_nan=False)


@settings(max_examples=60, deadline=None)
@given(groups, models, st.lists(st.tuples(angles, speeds), min_size=1, max_size=12))
def test_stacked_rows_equal_the_row_methods(group, eccentric, points):
    """All six rows of a group stacked: every factor equals its row method's, bit for bit, at
    random points and at every branch edge of every row; and Eq. (14) by hand to 1e-12."""
    s = Strength.for_group(*group, mass=70.0, height=1.7, eccentric=eccentric)
    rows = [s.parameters[k] for k in ACTION_KEYS]
    stack = StackedParameters.of(rows)
    edges = [np.concatenate([_edges(r), _lobe_edges(r)]) for r in rows]
    m = max(e.size for e in edges)
    rand = np.array(points, dtype=float)  # (P, 2)
    theta = np.empty((rand.shape[0] + m, len(rows)))
    omega = np.empty_like(theta)
    theta[: rand.shape[0]] = rand[:, :1]
    omega[: rand.shape[0]] = rand[:, 1:]
    for j, (r, e) in enumerate(zip(rows, edges, strict=True)):  # each row's own edges in its column
        theta[rand.shape[0] :, j] = np.resize(_lobe_edges(r), m)
        omega[rand.shape[0] :, j] = np.resize(e, m)
    for side in (1.0, -1.0):
        got = stack.velocity_factor_derivative(omega, side=side)
        want = np.stack(
            [r.velocity_factor_derivative(omega[:, j], side=side) for j, r in enumerate(rows)], 1
        )
        assert np.array_equal(got, want)
    for name in ("passive", "angle_factor", "velocity_factor"):
        arg = omega if name == "velocity_factor" else theta
        got = getattr(stack, name)(arg)
        want = np.stack([getattr(r, name)(arg[:, j]) for j, r in enumerate(rows)], axis=1)
        assert np.array_equal(got, want), name
    f = stack.velocity_factor(omega)
    hand = np.array([[_eq14(r, w) for r, w in zip(rows, line, strict=True)] for line in omega])
    np.testing.assert_allclose(f, hand, rtol=1e-12, atol=1e-15)
    assert np.all(f >= 0.0)


factors = st.one_of(st.just(0.0), st.just(1.0), st.floats(0.0, 3.0, allow_nan=False))


@settings(max_examples=60, deadline=None)
@given(
    groups,
    models,
    st.lists(factors, min_size=6, max_size=6),
    st.lists(st.floats(1.0, 2.5), min_size=6, max_size=6),
    st.floats(0.2, 2.0),
    st.lists(st.tuples(angles, speeds, st.sampled_from([1.0, -1.0])), min_size=1, max_size=10),
)
def test_limits_of_equal_limits_joint_by_joint(group, eccentric, sc, cal, factor, points):
    """Strength.limits_of / limit_derivatives_of of (hip, knee, ankle, hip, knee, ankle) equal
    limits / limit_derivatives joint by joint, bit for bit, with random scale factors (0: no
    active capacity), calibration factors and a uniform strength factor."""
    s = _strength(*group, eccentric, scale=dict(zip(ACTION_KEYS, sc, strict=True)),
                  calibration=dict(zip(ACTION_KEYS, cal, strict=True)), factor=factor)  # fmt: skip
    joints = BASES + BASES
    p = np.array(points)
    theta = p[:, 0:1] + np.linspace(-0.3, 0.3, 6)  # (P, 6), a different angle per column
    thetadot = p[:, 1:2] * np.linspace(1.0, -1.0, 6)
    thetadot[:, 2] = 0.0  # the kink, with the side drawn per point
    side = np.repeat(p[:, 2:3], 6, axis=1)
    lo, hi = s.limits_of(joints, theta, thetadot)
    dlo, dhi = s.limit_derivatives_of(joints, theta, thetadot, side=side)
    for j, joint in enumerate(joints):
        want_lo, want_hi = s.limits(joint, theta[:, j], thetadot[:, j])
        assert np.array_equal(lo[:, j], want_lo) and np.array_equal(hi[:, j], want_hi)
        want_dlo, want_dhi = s.limit_derivatives(joint, theta[:, j], thetadot[:, j], side[:, j])
        assert np.array_equal(dlo[:, j], want_dlo) and np.array_equal(dhi[:, j], want_dhi)
    assert np.all(lo <= hi)
    zero = [j for j, joint in enumerate(joints) if s.peak_isometric(joint, "flexion"
            if joint != "ankle" else "dorsiflexion") == 0.0]  # fmt: skip
    passive = np.stack([s.passive_torque(joint, theta[:, j]) for j, joint in enumerate(joints)], 1)
    for j in zero:  # no flexor capacity: tau_max is the passive torque alone
        assert np.array_equal(hi[:, j], passive[:, j])


@pytest.fixture(scope="module")
def phase():
    subject = th.Subject.default()
    path = th.step_path(subject, step_length=0.55, rear_toe="flat")
    model = PlanarHumanModel.from_subject(subject)
    a, b = next((p[1], p[2]) for p in path.phases if p[0] == "SSP_FR")
    return subject, phase_dynamics(model, path, "SSP_FR", np.linspace(a, b, 23))


@pytest.mark.parametrize("eccentric", ECCENTRIC_MODELS)
@pytest.mark.parametrize("reference", ["none", "tangent", "secant", "Secant", "zeros"])
def test_torque_rows_equal_the_joint_by_joint_rows(phase, eccentric, reference):
    """TorqueLimits.rows (the Anderson joints' tangents or secants in one evaluation) equals
    the rows assembled from ``_tangent`` joint by joint, bit for bit, for every reference kind,
    with x_ref zero at some points (the static limits there)."""
    subject, dyn = phase
    strength = subject.strength
    strength = Strength(strength.mass, strength.height, strength.sex, strength.age_group,
                        strength.parameters, strength.std, scale=strength.scale,
                        toe=strength.toe, calibration=strength.calibration,
                        eccentric=eccentric).scaled(1.3)  # fmt: skip
    torque = TorqueLimits(strength)
    n = dyn.s.size
    x = np.linspace(0.0, 9.0, n) ** 1.5
    x[::5] = 0.0
    x_ref = {"none": None, "tangent": x, "secant": x, "Secant": Secant(x), "zeros": 0 * x}
    x_ref = x_ref[reference]
    if reference == "secant":
        torque.linearisation = "secant"
    rows = torque.rows(dyn, x_ref)
    ang = joint_angles(dyn.q)
    dang = dyn.dq @ np.asarray(JOINT_ANGLE_JACOBIAN).T
    for r, joint in enumerate(dyn.spec.actuated):
        j = JOINTS.index(joint)
        lo, hi, slo, shi, xr, _ = torque._tangent(joint, ang[:, j], dang[:, j], x_ref)
        assert np.array_equal(rows.Cx[:, 2 * r], -shi)
        assert np.array_equal(rows.d[:, 2 * r], hi - shi * xr)
        assert np.array_equal(rows.Cx[:, 2 * r + 1], slo)
        assert np.array_equal(rows.d[:, 2 * r + 1], -lo + slo * xr)
    assert rows.d.shape[1] == 2 * len(dyn.spec.actuated)


@pytest.mark.parametrize("eccentric", ECCENTRIC_MODELS)
@pytest.mark.parametrize("checked", [False, True])
@pytest.mark.parametrize("anchored", ["lo", "inside", "some zero"])
def test_inner_window_rows_equal_the_joint_by_joint_rows(phase, eccentric, checked, anchored):
    """TorqueLimits.rows over an inner window (the Anderson joints' points stacked into one
    ``_inner_lines`` call) equals the rows assembled from ``_window`` joint by joint, bit for
    bit: anchors at the window's start, inside it, and zero at some points (the exact
    constant bounds there); narrow and infinite windows."""
    subject, dyn = phase
    s = subject.strength
    strength = Strength(s.mass, s.height, s.sex, s.age_group, s.parameters, s.std,
                        scale=s.scale, toe=s.toe, calibration=s.calibration,
                        eccentric=eccentric)  # fmt: skip
    torque = TorqueLimits(strength)
    n = dyn.s.size
    rng = np.random.default_rng(7)
    lo = rng.uniform(0.0, 6.0, n)
    hi = lo + rng.uniform(0.0, 8.0, n)
    hi[::7] = np.inf
    lo[::4] = 0.0
    if anchored == "some zero":
        lo[np.arange(n) % 3 == 0] = 0.0
    anchor = {"lo": lo, "inside": lo + 0.3 * np.where(np.isfinite(hi), hi - lo, 1.0),
              "some zero": lo}[anchored]  # fmt: skip
    window = SpeedWindow(lo, hi, "inner", anchor=anchor, checked=checked)
    rows = torque.rows(dyn, window)
    ang = joint_angles(dyn.q)
    dang = dyn.dq @ np.asarray(JOINT_ANGLE_JACOBIAN).T
    for r, joint in enumerate(dyn.spec.actuated):
        j = JOINTS.index(joint)
        lo_, hi_, slo, shi, xr, _ = torque._window(joint, ang[:, j], dang[:, j], window)
        assert np.array_equal(rows.Cx[:, 2 * r], -shi), joint
        assert np.array_equal(rows.d[:, 2 * r], hi_ - shi * xr), joint
        assert np.array_equal(rows.Cx[:, 2 * r + 1], slo), joint
        assert np.array_equal(rows.d[:, 2 * r + 1], -lo_ + slo * xr), joint


@settings(max_examples=40, deadline=None)
@given(st.lists(st.booleans(), min_size=1, max_size=15), st.integers(0, 2**31 - 1))
def test_largest_excess_on_a_subset_equals_the_full_evaluation(mask, seed):
    """``_largest_excess(..., only=mask)`` gives, at the masked points, the values of the full
    evaluation bit for bit (each point is refined on its own), and 0 elsewhere; on a limit
    with several bumps per window, so the refinement around the candidates matters."""
    rng = np.random.default_rng(seed)
    n = len(mask)
    freq = rng.uniform(0.5, 6.0, n)
    amp = rng.uniform(0.1, 3.0, n)

    def limits_at(sd, rows, which=None):
        sel = slice(None) if rows is None else rows
        tau = amp[sel, None] * np.sin(freq[sel, None] * sd) + sd**2
        return -tau, tau

    s_lo = rng.uniform(0.0, 2.0, n)
    s_hi = s_lo + rng.uniform(0.0, 3.0, n)
    xa = s_lo**2
    value = rng.normal(size=n)
    slope = rng.normal(size=n)
    args = (limits_at, 1, 1.0, s_lo, s_hi, xa, value, slope, 32)
    full = _largest_excess(*args)
    only = np.array(mask)
    part = _largest_excess(*args, only=only)
    assert np.array_equal(part[only], full[only])
    assert np.all(part[~only] == 0.0)


def test_stacked_rows_are_not_shared_between_strengths():
    """The stacked rows are kept per Strength: a copy with other factors (with_scale, scaled)
    evaluates its own peaks; the kept arrays are read-only."""
    s = Strength.for_group("female", ">65", mass=60.0, height=1.6)
    theta = np.array([[0.3, 0.6, 0.1]])
    thetadot = np.array([[1.0, -2.0, 0.5]])
    first = s.limits_of(BASES, theta, thetadot)
    for other in (s.with_scale(knee_flexion=0.5), s.scaled(1.7)):
        got = other.limits_of(BASES, theta, thetadot)
        for j, joint in enumerate(BASES):
            want = other.limits(joint, theta[:, j], thetadot[:, j])
            assert np.array_equal(got[0][:, j], want[0]) and np.array_equal(got[1][:, j], want[1])
        assert not np.array_equal(got[1], first[1])
    flex, _, k_flex, _ = s.stacked(BASES)
    with pytest.raises(ValueError):
        k_flex[0] = 0.0  # read-only: the kept stack cannot be changed by a caller
    with pytest.raises(ValueError):
        flex.C1[0] = 0.0
