"""The torque rows' fast paths against the computation they replace, bit for bit.

Oracles: ``Strength.limits`` joint by joint and the stacked factors of
:class:`~topp_human.subject.anderson.StackedParameters` (what the inner lines evaluated before
:class:`~topp_human.constraints.torque._AlongSpeed`), the largest excess and the inner lines
as they were computed before (one candidate at a time, chords at every point; written out
below as they stood on main at a949374), and the rows of a fresh :class:`TorqueLimits` (no
phase kept). The solver's results may not move, so every comparison is exact.
"""

from __future__ import annotations

import pickle

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

import topp_human as th
from topp_human.constraints import TorqueLimits
from topp_human.constraints.base import SpeedWindow
from topp_human.constraints.torque import (
    INNER_SAMPLES,
    NEGLIGIBLE_SIDE,
    _AlongSpeed,
    _extreme_secant,
    _inner_lines,
    _inner_lines_by_blocks,
    _largest_excess,
    _sample,
)
from topp_human.dynamics import PlanarHumanModel
from topp_human.dynamics.phases import phase_dynamics
from topp_human.subject.strength import (
    AGE_GROUPS,
    ECCENTRIC_MODELS,
    EXTENSION_ACTION,
    FLEXION_ACTION,
    SEXES,
    Strength,
)

BASES = ("hip", "knee", "ankle")


# ---- the computation before the fast paths (main at a949374), the oracle --------------------


def _old_largest_excess(limits_at, which, sign, s_lo, s_hi, xa, value, slope, m, candidates=3):
    sd0 = _sample(s_lo, s_hi, m, True, True)
    rows = np.arange(sd0.shape[0])

    def excess_at(sd):
        line = value[:, None] + slope[:, None] * (sd**2 - xa[:, None])
        return line - sign * limits_at(sd, None, which)[which]

    ex0 = excess_at(sd0)
    best = ex0.max(axis=1)
    order = np.argsort(-ex0, axis=1)[:, :candidates]
    for c in range(order.shape[1]):
        centre = sd0[rows, order[:, c]]
        width = (s_hi - s_lo) / (m - 1)
        for _ in range(2):
            sd = _sample(
                np.maximum(centre - width, s_lo), np.minimum(centre + width, s_hi), m, True, True
            )
            ex = excess_at(sd)
            k = np.argmax(ex, axis=1)
            best = np.maximum(best, ex[rows, k])
            centre = sd[rows, k]
            width = 2.0 * width / (m - 1)
    return best


def _old_excess_only(limits_at, which, sign, s_lo, s_hi, xa, value, slope, m, only):
    sel = np.flatnonzero(only)
    out = np.zeros(s_lo.shape)
    if sel.size:

        def limits_sel(sd, rows, which_=None):
            return limits_at(sd, sel if rows is None else sel[rows], which_)

        out[sel] = _old_largest_excess(limits_sel, which, sign, s_lo[sel], s_hi[sel], xa[sel],
                                       value[sel], slope[sel], m)  # fmt: skip
    return out


def _old_inner_lines(limits_at, s_lo, s_a, s_hi, values, tangents, kinks=None, check=False):
    m = INNER_SAMPLES
    xa = s_a**2
    sides = {True: (s_lo, s_a), False: (s_a, s_hi)}
    coarse = {}
    for left, (a, b) in sides.items():
        sd = _sample(a, b, m, include_lo=left, include_hi=not left)
        if kinks is not None:
            inside = (kinks >= a[:, None]) & (kinks <= b[:, None])
            sd = np.sort(np.concatenate([sd, np.where(inside, kinks, sd[:, :1])], axis=1), axis=1)
        coarse[left] = (sd, limits_at(sd, None))
    out = []
    for which, sign in ((1, 1.0), (0, -1.0)):
        lower, upper = (
            _extreme_secant(
                limits_at, which, s_a, values[which], sign, sides[left], coarse[left], left
            )
            for left in (True, False)
        )
        slope = np.clip(sign * tangents[which], lower, np.maximum(lower, upper))
        value = sign * values[which]
        bad = lower > upper
        if np.any(bad):
            left = _sample(s_lo, s_a, m, True, False)
            right = _sample(s_a, s_hi, m, False, True)
            x_l, x_r = left**2, right**2
            xl = np.where(x_l < xa[:, None], x_l, np.nan)[:, :, None]
            xr = np.where(x_r > xa[:, None], x_r, np.nan)[:, None, :]
            yl = (sign * limits_at(left, None, which)[which])[:, :, None]
            yr = (sign * limits_at(right, None, which)[which])[:, None, :]
            with np.errstate(invalid="ignore", divide="ignore"):
                chord_slope = (yr - yl) / (xr - xl)
                at_a = yl + chord_slope * (xa[:, None, None] - xl)
            flat = np.where(np.isnan(at_a), np.inf, at_a).reshape(at_a.shape[0], -1)
            best = np.argmin(flat, axis=1)
            rows = np.arange(flat.shape[0])
            c_val = flat[rows, best]
            c_slope = chord_slope.reshape(at_a.shape[0], -1)[rows, best]
            excess = _old_excess_only(
                limits_at, which, sign, s_lo, s_hi, xa, c_val, c_slope, 8 * m, bad
            )
            c_val = c_val - np.maximum(np.where(np.isfinite(excess), excess, 0.0), 0.0)
            use = bad & np.isfinite(c_val)
            value = np.where(use, c_val, value)
            slope = np.where(use, c_slope, slope)
        inside = (s_a - s_lo) > NEGLIGIBLE_SIDE * s_a
        if check and np.any(inside):
            excess = _old_excess_only(
                limits_at, which, sign, s_lo, s_hi, xa, value, slope, 8 * m, inside
            )
            value = value - np.where(inside & np.isfinite(excess), np.maximum(excess, 0.0), 0.0)
        out.append((sign * value, sign * slope))
    return out[0], out[1]


def _old_limits_at(strength, bases, theta, dtheta):
    """The inner lines' limits along ṡ before _AlongSpeed: StackedParameters' factors."""
    n, n_j = theta.shape
    flex, ext, k_flex, k_ext = strength.stacked(bases)

    def stack(v):
        return np.swapaxes(v, 0, 1).reshape(n_j * n, *v.shape[2:])

    passive = stack(flex.passive(theta))
    kf = stack(k_flex * flex.angle_factor(theta))
    ke = stack(k_ext * ext.angle_factor(theta))
    dth = stack(dtheta)
    owner = np.repeat(np.arange(n_j), n)

    def limits_at(sd, rows, which=None):
        sel = slice(None) if rows is None else rows
        fl = flex.take(owner if rows is None else owner[rows])
        ex = ext.take(owner if rows is None else owner[rows])
        w = dth[sel, None] * sd
        p = passive[sel, None]
        lo = None if which == 1 else p - ke[sel, None] * ex.velocity_factor(-w)
        hi = None if which == 0 else p + kf[sel, None] * fl.velocity_factor(w)
        return lo, hi

    return limits_at, (flex, ext, passive, kf, ke, dth, owner)


# ---- strategies ------------------------------------------------------------------------------

groups = st.sampled_from([(s, a) for s in SEXES for a in AGE_GROUPS])
models = st.sampled_from(ECCENTRIC_MODELS)
# joint rates along the path [rad per unit s], zero and negative zero among them
rates = st.one_of(st.sampled_from([0.0, -0.0, 1e-300, -1e-300]), st.floats(-30.0, 30.0))
angles = st.floats(-2.5, 3.0, allow_nan=False)
speeds = st.one_of(st.just(0.0), st.floats(0.0, 60.0, allow_nan=False))


@settings(max_examples=80, deadline=None)
@given(
    groups,
    models,
    st.lists(st.tuples(angles, angles, angles, rates, rates, rates), min_size=1, max_size=8),
    st.lists(speeds, min_size=1, max_size=9),
    st.floats(0.0, 2.5),
    st.data(),
)
def test_limits_along_speed_equal_the_stacked_factors(group, eccentric, points, sd, f, data):
    """_AlongSpeed equals the stacked factors' limits (the inner lines' limits before it) bit
    for bit, for every side, on all points and on subsets; and ``Strength.limits`` joint by
    joint at the same velocities (an independent path through the row methods), with zero
    rates of both signs, ṡ = 0 and speeds past every clamp and plateau."""
    s = Strength.for_group(*group, mass=70.0, height=1.7, eccentric=eccentric).scaled(f)
    pts = np.array(points, dtype=float)
    theta, dtheta = pts[:, :3], pts[:, 3:]
    n = theta.shape[0]
    old, (flex, ext, passive, kf, ke, dth, owner) = _old_limits_at(s, BASES, theta, dtheta)
    new = _AlongSpeed(flex.take(owner), ext.take(owner), passive, kf, ke, dth)
    R = 3 * n
    sd = np.broadcast_to(np.array(sd, dtype=float), (R, len(sd)))
    rows = data.draw(st.lists(st.integers(0, R - 1), min_size=1, max_size=R))
    rows = np.array(rows)
    for which in (None, 0, 1):
        for r, sub in ((None, sd), (rows, sd[rows])):
            got, want = new(sub, r, which), old(sub, r, which)
            for side in (0, 1):
                if which is not None and side != which:
                    assert got[side] is None and want[side] is None
                    continue
                assert np.array_equal(got[side], want[side]), (which, side)
    lo, hi = new(sd, None)
    for j, base in enumerate(BASES):
        part = slice(j * n, (j + 1) * n)
        want = s.limits(base, np.repeat(theta[:, j : j + 1], sd.shape[1], 1),
                        dtheta[:, j : j + 1] * sd[part])  # fmt: skip
        assert np.array_equal(lo[part], want[0]) and np.array_equal(hi[part], want[1])


def _bumpy(n, rng):
    """Limits of ṡ with several bumps per window (the refinement around candidates
    matters), ``limits_at`` as _inner_lines asks for it."""
    freq = rng.uniform(0.5, 6.0, n)
    amp = rng.uniform(0.1, 3.0, n)

    def limits_at(sd, rows, which=None):
        sel = slice(None) if rows is None else rows
        tau = amp[sel, None] * np.sin(freq[sel, None] * sd) + sd**2
        return -tau - 1.0, tau + 1.0

    return limits_at


@settings(max_examples=60, deadline=None)
@given(st.integers(1, 12), st.integers(0, 2**31 - 1), st.sampled_from([1.0, -1.0, 0.5]),
       st.integers(2, 40), st.integers(1, 4))  # fmt: skip
def test_largest_excess_equals_one_candidate_at_a_time(n, seed, sign, m, candidates):
    """The candidates refined side by side give the excess of one candidate at a time, bit
    for bit (either sign of the limit, and a sign that is not ±1)."""
    rng = np.random.default_rng(seed)
    limits_at = _bumpy(n, rng)
    s_lo = rng.uniform(0.0, 2.0, n)
    s_hi = s_lo + rng.uniform(0.0, 3.0, n)
    s_hi = np.where(rng.random(n) < 0.2, s_lo, s_hi)  # some windows of no width
    xa = s_lo**2
    value, slope = rng.normal(size=n), rng.normal(size=n)
    for which in (0, 1):
        args = (limits_at, which, sign, s_lo, s_hi, xa, value, slope, m, candidates)
        assert np.array_equal(_largest_excess(*args), _old_largest_excess(*args))


@pytest.mark.parametrize("block", [None, 1, 300, 1000])
def test_largest_excess_by_blocks_equals_the_whole_arrays(monkeypatch, block):
    """The excess of many points (more than twice EXCESS_BLOCK samples: computed by blocks
    of rows) equals the whole-array computation of one candidate at a time, bit for bit;
    with the default block and with blocks of one row, of a few rows and of uneven ends."""
    from topp_human.constraints import torque as module

    if block is not None:
        monkeypatch.setattr(module, "EXCESS_BLOCK", block)
    rng = np.random.default_rng(5)
    n, m = 701, 128  # 701 × 3 × 128 refinement samples: several default blocks
    limits_at = _bumpy(n, rng)
    s_lo = rng.uniform(0.0, 2.0, n)
    s_hi = s_lo + rng.uniform(0.0, 3.0, n)
    xa = s_lo**2
    value, slope = rng.normal(size=n), rng.normal(size=n)
    for which, sign in ((1, 1.0), (0, -1.0), (1, 0.5)):
        args = (limits_at, which, sign, s_lo, s_hi, xa, value, slope, m)
        assert np.array_equal(_largest_excess(*args), _old_largest_excess(*args))


@settings(max_examples=60, deadline=None)
def _inner_args(n, rng, with_kinks, check):
    """The arguments of ``_inner_lines`` for n points: bumpy limits (many points with L > R),
    anchors at and inside the window, kinks or not."""
    limits_at = _bumpy(n, rng)
    s_lo = rng.uniform(0.0, 2.0, n) * (rng.random(n) < 0.7)
    s_hi = s_lo + rng.uniform(0.01, 3.0, n)
    s_a = s_lo + rng.uniform(0.0, 1.0, n) * (s_hi - s_lo) * (rng.random(n) < 0.7)
    lo_a, hi_a = limits_at(s_a[:, None], None)
    values = (lo_a[:, 0], hi_a[:, 0])
    tangents = (rng.normal(size=n), rng.normal(size=n))
    kinks = rng.uniform(0.0, 5.0, (n, 2)) if with_kinks else None
    return (limits_at, s_lo, s_a, s_hi, values, tangents, kinks, check)


@given(st.integers(1, 14), st.integers(0, 2**31 - 1), st.booleans(), st.booleans())
def test_inner_lines_equal_the_lines_computed_at_every_point(n, seed, check, with_kinks):
    """_inner_lines (chords and their excess at the points where L > R only) equals the
    computation with chords at every point, bit for bit, on bumpy limits (many points with
    L > R), anchors at and inside the window, with and without kinks and the check."""
    args = _inner_args(n, np.random.default_rng(seed), with_kinks, check)
    with np.errstate(invalid="ignore", divide="ignore"):
        got, want = _inner_lines(*args), _old_inner_lines(*args)
    for g, w in zip(got, want, strict=True):
        assert np.array_equal(g[0], w[0]) and np.array_equal(g[1], w[1])


@pytest.mark.parametrize("block", [None, 1, 3, 7])
@pytest.mark.parametrize("check", [False, True])
def test_inner_lines_by_blocks_equal_one_call(monkeypatch, block, check):
    """The lines of many points by blocks (the default block on 2,600 points; blocks of 1,
    3 and 7 points on 40, uneven ends included) equal the old computation in one call, bit
    for bit, with kinks and the check."""
    from topp_human.constraints import torque as module

    n = 2600 if block is None else 40
    if block is not None:
        monkeypatch.setattr(module, "INNER_BLOCK", block)
    args = _inner_args(n, np.random.default_rng(17 + n), True, check)
    with np.errstate(invalid="ignore", divide="ignore"):
        got, want = _inner_lines_by_blocks(*args), _old_inner_lines(*args)
    for g, w in zip(got, want, strict=True):
        assert np.array_equal(g[0], w[0]) and np.array_equal(g[1], w[1])


@pytest.fixture(scope="module")
def phases():
    subject = th.Subject.default()
    path = th.step_path(subject)
    model = PlanarHumanModel.from_subject(subject)
    return subject, [
        phase_dynamics(model, path, name, np.linspace(a, b, 17)) for name, a, b in path.phases
    ]


def _window(n, rng, anchored):
    lo = rng.uniform(0.0, 6.0, n) * (rng.random(n) < 0.6)
    hi = lo + rng.uniform(0.0, 8.0, n)
    anchor = lo if anchored == "lo" else lo + 0.4 * (hi - lo)
    return SpeedWindow(lo, hi, "inner", anchor=anchor, checked=anchored == "checked")


@pytest.mark.parametrize("anchored", ["lo", "inside", "checked"])
def test_rows_from_kept_phases_equal_fresh_rows(phases, anchored):
    """Rows built on phases kept from earlier builds (several windows, phases interleaved,
    a tangent reference in between) equal those of a fresh TorqueLimits, bit for bit; with
    the old computation (_old_inner_lines on the stacked factors) too, at the phases'
    inner-window rows. A pickled family leaves its kept phases behind."""
    subject, dyns = phases
    torque = TorqueLimits(subject.strength)
    rng = np.random.default_rng(3)
    for _ in range(3):
        for dyn in dyns:
            n = dyn.s.size
            window = _window(n, rng, anchored)
            got = torque.rows(dyn, window)
            want = TorqueLimits(subject.strength).rows(dyn, window)
            for f in ("Cw", "Cx", "d"):
                assert np.array_equal(getattr(got, f), getattr(want, f)), f
            x = rng.uniform(0.0, 9.0, n)
            got, want = torque.rows(dyn, x), TorqueLimits(subject.strength).rows(dyn, x)
            assert np.array_equal(got.d, want.d) and np.array_equal(got.Cx, want.Cx)
    assert torque.__dict__.get("_kept_phases")
    back = pickle.loads(pickle.dumps(torque))
    assert "_kept_phases" not in back.__dict__
    dyn = dyns[1]
    window = _window(dyn.s.size, rng, anchored)
    a, b = back.rows(dyn, window), torque.rows(dyn, window)
    assert np.array_equal(a.d, b.d) and np.array_equal(a.Cx, b.Cx)


@pytest.mark.parametrize("checked", [False, True])
def test_inner_joints_equal_the_old_computation(phases, checked):
    """The inner-window lines of every Anderson joint of each phase (the fast limits, kept
    set-up, chords where needed) equal those of the old computation: the stacked factors'
    limits, Strength.limits_of at the anchors, _old_inner_lines, bit for bit."""
    from topp_human.dynamics.conventions import JOINT_ANGLE_JACOBIAN, JOINTS, joint_angles

    subject, dyns = phases
    torque = TorqueLimits(subject.strength)
    rng = np.random.default_rng(11)
    for dyn in dyns:
        joints = [j for j in dyn.spec.actuated if not j.startswith("toe_")]
        cols = [JOINTS.index(j) for j in joints]
        theta = joint_angles(dyn.q)[:, cols]
        dtheta = (dyn.dq @ np.asarray(JOINT_ANGLE_JACOBIAN).T)[:, cols]
        n, n_j = theta.shape
        window = _window(n, rng, "inside")
        window = SpeedWindow(window.lo, window.hi, "inner", window.anchor, checked)
        got = torque._inner_joints(joints, theta, dtheta, window)
        bases = [j.rsplit("_", 1)[0] for j in joints]
        par = subject.strength.parameters
        limits_at, _ = _old_limits_at(subject.strength, bases, theta, dtheta)
        a, b, a0 = np.sqrt(window.lo), np.sqrt(window.hi), np.sqrt(window.anchor)
        w0 = dtheta * a0[:, None]
        lo0, hi0 = subject.strength.limits_of(bases, theta, w0)
        side = np.where(dtheta >= 0.0, 1.0, -1.0)
        dlo, dhi = subject.strength.limit_derivatives_of(bases, theta, w0, side=side)
        lines = window.anchor > 0.0
        factor = np.where(lines[:, None], dtheta / (2.0 * np.where(lines, a0, 1.0))[:, None], 0.0)
        speed = np.abs(dtheta)
        moving = speed > 0.0
        kinks = np.stack(
            [
                np.where(moving, np.array([par[(j, act[j])].omega_max for j in bases])
                         / np.where(moving, speed, 1.0), np.inf)
                for act in (FLEXION_ACTION, EXTENSION_ACTION)
            ],
            axis=2,
        )  # fmt: skip
        kinks = np.swapaxes(kinks, 0, 1).reshape(n_j * n, 2)

        def stack(v, size=n_j * n):
            return np.swapaxes(v, 0, 1).reshape(size)

        with np.errstate(invalid="ignore", divide="ignore"):
            (v_hi, s_hi), (v_lo, s_lo) = _old_inner_lines(
                limits_at, np.tile(a, n_j), np.tile(a0, n_j), np.tile(np.minimum(b, 1e6), n_j),
                (stack(lo0), stack(hi0)), (stack(dlo * factor), stack(dhi * factor)), kinks,
                checked,
            )  # fmt: skip
        for c in range(n_j):
            part = slice(c * n, (c + 1) * n)
            lo, hi, slo, shi, _, _ = got[c]
            assert np.array_equal(hi[lines], v_hi[part][lines])
            assert np.array_equal(lo[lines], v_lo[part][lines])
            assert np.array_equal(shi[lines], s_hi[part][lines])
            assert np.array_equal(slo[lines], s_lo[part][lines])
