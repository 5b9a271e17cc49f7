"""Prosthetic ankles (issue 14): the laws hold, the physics holds, the oracles agree.

Most solves here use a coarse grid (120 stages: at 60 the sole patches' push-off fails the
re-check between grid points) and D_s = 0.6 m. A passive ankle has no step on
the default contact model (``docs/tutorials/prosthesis.md`` says why); the cases that need one
relax the contacts (``RELAXED``: no ZMP rows, no friction limit, the toes locked, free ends),
which leaves the passive law and every torque limit in place.
"""

from __future__ import annotations

import numpy as np
import pytest

import topp_human as th
from topp_human.constraints import PassiveAnkle, PoweredAnkle
from topp_human.dynamics import PlanarHumanModel
from topp_human.dynamics.conventions import JOINTS
from topp_human.subject import LINKS

FAST = dict(step_length=0.6, n_grid=120, explain=False)
#: Contacts relaxed so that a passive ankle has a step (see the module docstring).
RELAXED = dict(FAST, zmp=False, friction=None, toe="locked", periodic=False, stride=False)
#: The same with constant (isometric) limits: a convex problem, solved globally, on a grid fine
#: enough for the re-check between grid points (60 stages leave 5.02 % there, the bound is 5 %).
CONVEX = dict(RELAXED, torque_limits="isometric", n_grid=120)
G = 9.81  # gravity of the model [m/s²]
#: The previous default model: point contacts and Winter's 1991 calibration.
POINT_WINTER = th.Subject(
    foot=th.subject.FootGeometry(heel_depth=0, ball_depth=0), strength_calibration="winter1991"
)


def _law_error(result, device):
    """Largest |tau - law| at the grid points, relative to the largest |law| [-]."""
    joint = device.joint
    tau = result.torques[joint]
    law = device.law(result.joint_angles[joint], result.joint_velocities[joint])
    return float(np.max(np.abs(tau - law)) / np.max(np.abs(law)))


@pytest.fixture(scope="module")
def passive():
    subject = th.Subject(prosthesis=PassiveAnkle("r", 140.0))
    return subject, th.solve(subject, **RELAXED)


@pytest.fixture(scope="module")
def damped():
    subject = th.Subject(prosthesis=PassiveAnkle("r", 140.0, neutral=0.02, damping=2.0))
    return subject, th.solve(subject, **RELAXED)


@pytest.fixture(scope="module")
def powered():
    """A powered ankle with a power limit and lighter prosthetic segments, default contacts."""
    device = PoweredAnkle("r", 150.0, 60.0, power=150.0, shank_mass=2.0, foot_mass=0.8)
    subject = th.Subject(prosthesis=device)
    return subject, th.solve(subject, stride=False, **FAST)


# ---- the laws ------------------------------------------------------------------------------
@pytest.mark.parametrize("case", ["passive", "damped"])
def test_passive_torque_equals_its_law_at_every_grid_point(case, request):
    """tau = -k (theta - theta_0) - c theta_dot to 1e-6 of the largest law torque at every grid
    point (the rows hold it to LAW_BAND = 1e-8 of 0.1 m g h, ~1.2e-6 N·m, plus the LP's
    relaxation; with damping the law is met at the fixed point, where its tangent is exact)."""
    subject, result = request.getfixturevalue(case)
    (device,) = subject.prosthesis
    assert _law_error(result, device) < 1e-6
    lo, hi = result.torque_limits[device.joint].T
    np.testing.assert_array_equal(lo, hi)  # the law is the limit: min = max
    report = result.verify()
    assert report["prosthesis_grid"] < 1e-6 and report["torque_grid"] < 1e-6


def test_damping_changes_the_torque_by_its_law(passive, damped):
    """The damper's share c theta_dot is in the damped solution's torque (not a no-op)."""
    (device,) = damped[0].prosthesis
    joint = device.joint
    r = damped[1]
    spring = -device.stiffness * (r.joint_angles[joint] - device.neutral)
    np.testing.assert_allclose(
        r.torques[joint] - spring, -2.0 * r.joint_velocities[joint], atol=1e-4
    )
    assert r.settings["fixed_point"] == "restriction"


def test_powered_torques_stay_in_the_box_and_under_the_power_limit(powered):
    """-150 <= tau <= 60 N·m and |tau theta_dot| <= 150 W at every grid point, to 1e-6 of the
    torque scale (the power rows are tangents of a convex bound: a restriction)."""
    subject, r = powered
    tau, rate = r.torques["ankle_r"], r.joint_velocities["ankle_r"]
    tol = 1e-6 * 0.1 * subject.strength.torque_unit
    assert np.all(tau >= -150.0 - tol) and np.all(tau <= 60.0 + tol)
    assert np.max(np.abs(tau * rate)) <= 150.0 * (1.0 + 1e-6)
    assert np.max(np.abs(tau * rate)) >= 0.99 * 150.0  # the limit binds somewhere


def test_the_prosthetic_toe_is_locked(powered):
    """No toe muscles on the prosthetic side: its toe is never actuated (NaN torque), and no
    family bounds it (limits -inf, inf); the intact toe keeps its box."""
    _, r = powered
    assert np.all(np.isnan(r.torques["toe_r"]))
    assert np.all(np.isneginf(r.torque_limits["toe_r"][:, 0]))
    assert np.all(np.isposinf(r.torque_limits["toe_r"][:, 1]))
    assert np.any(~np.isnan(r.torques["toe_l"]))
    assert np.all(np.isfinite(r.torque_limits["toe_l"]))


def test_intact_joints_still_meet_andersons_limits(powered):
    """Every intact joint's torque lies within Anderson's limits evaluated here, from the
    subject's strength at the result's joint angles and velocities (to 1e-6 of 0.1 m g h)."""
    subject, r = powered
    tol = 1e-6 * 0.1 * subject.strength.torque_unit
    checked = 0
    for joint in JOINTS:
        if joint in subject.prosthetic_joints:
            continue
        tau = r.torques[joint]
        ok = ~np.isnan(tau)
        base = joint.rsplit("_", 1)[0]
        lo, hi = subject.strength.limits(
            base, r.joint_angles[joint][ok], r.joint_velocities[joint][ok]
        )
        assert np.all(tau[ok] <= hi + tol) and np.all(tau[ok] >= lo - tol), joint
        checked += 1
    assert checked == 6  # hips, knees, the intact ankle and toe


# ---- physics -----------------------------------------------------------------------------
def test_whole_body_momentum_balance_with_prosthetic_masses(powered):
    """Newton-Euler for the whole body: the contact forces equal the rate of change of linear
    momentum plus the weight, and their moment about the origin equals the rate of change of
    angular momentum plus the weight's moment, with the prosthetic segments' masses and
    inertias. Accelerations from the path (q', q'' exact) and the link centres of mass
    differentiated in s by central differences (h = 1e-4: truncation ~1e-8, rounding ~1e-8
    m per unit s²); checked at every grid point inside a phase, to 1e-6 of body weight (and of
    body weight times 1 m)."""
    subject, r = powered
    model = PlanarHumanModel.from_subject(subject)
    assert model.total_mass == pytest.approx(70.0 - (3.255 - 2.0) - (1.015 - 0.8), abs=1e-9)
    weight = model.total_mass * G
    h = 1e-4
    checked = 0
    for name, a, b in r.phases:
        inside = np.flatnonzero((r.s > a + 2 * h) & (r.s < b - 2 * h))
        for i in inside:
            s, sd, sdd = r.s[i], r.sdot[i], r.sddot[i]
            q = r.path.q(np.array([s - h, s, s + h]), phase=name)
            _, dq, ddq = r.path.evaluate(np.array([s]), phase=name)
            force, moment, lin, ang = np.zeros(2), 0.0, np.zeros(2), 0.0
            for point, f in r.contact_forces.items():
                x, z = r.landmarks[point][i]
                force += f[i]
                moment += x * f[i, 1] - z * f[i, 0]
            for k, link in enumerate(LINKS):
                seg = subject.segments[link]
                c = model.link_com(link, q)
                d1, d2 = (c[2] - c[0]) / (2 * h), (c[2] - 2 * c[1] + c[0]) / h**2
                acc = d2 * sd**2 + d1 * sdd + np.array([0.0, G])
                alpha = ddq[0, 2 + k] * sd**2 + dq[0, 2 + k] * sdd
                lin += seg.mass * acc
                ang += seg.mass * (c[1, 0] * acc[1] - c[1, 1] * acc[0]) + seg.inertia * alpha
            assert np.all(np.abs(force - lin) < 1e-6 * weight), (name, s)
            assert abs(moment - ang) < 1e-6 * weight, (name, s)
            checked += 1
    assert checked > 40


def test_prosthetic_masses_change_the_model_not_the_path():
    intact = th.Subject()
    light = th.Subject(prosthesis=PoweredAnkle("r", 100, 30, shank_mass=2.0, foot_mass=0.5))
    seg, ref = light.segments, intact.segments
    assert seg["shank_r"].mass == 2.0 and seg["shank_l"] == ref["shank_l"]
    assert seg["foot_r"].mass + seg["toe_r"].mass == pytest.approx(0.5)
    # same shares, centres of mass and radii of gyration as the intact foot
    share = ref["toe_r"].mass / (ref["foot_r"].mass + ref["toe_r"].mass)
    assert seg["toe_r"].mass / 0.5 == pytest.approx(share)
    for link in ("shank_r", "foot_r", "toe_r"):
        assert seg[link].com_local == ref[link].com_local
        assert seg[link].inertia / seg[link].mass == pytest.approx(
            ref[link].inertia / ref[link].mass
        )
    assert light.total_mass == pytest.approx(70.0 - (ref["shank_r"].mass - 2.0) - 0.515)
    s = np.linspace(0.0, 1.0, 11)
    np.testing.assert_array_equal(
        th.step_path(light.intact(), step_length=0.6).q(s),
        th.step_path(intact, step_length=0.6).q(s),
    )


# ---- oracles -----------------------------------------------------------------------------
def test_intact_stride_is_the_one_step_solution_twice():
    """Both steps of an intact stride are one problem with the legs' names exchanged, so the
    stride's fastest motion is the step's, twice (exact for the convex SOCP form: averaging
    a stride solution with its shift by one step is a step solution no slower). TOPP-RA's
    periodic search and the fixed point reproduce it to their tolerances (2e-10 seen; 1e-8
    asserted)."""
    step = th.solve(**FAST)
    stride = th.solve(stride=True, **FAST)
    assert stride.steps == 2 and step.steps == 1
    assert stride.average_speed == pytest.approx(step.average_speed, rel=1e-8)
    assert stride.step_times[0] == pytest.approx(stride.step_times[1], rel=1e-8)
    n = step.s.size
    np.testing.assert_allclose(stride.sdot[:n], step.sdot, rtol=1e-6)
    np.testing.assert_allclose(stride.sdot[n - 1 :], step.sdot, rtol=1e-6)
    # joints keep their physical names: step 2's right ankle does what step 1's left did
    np.testing.assert_allclose(
        stride.joint_angles["ankle_r"][n - 1 :], step.joint_angles["ankle_l"], atol=1e-12
    )
    assert [p[0] for p in stride.phases][3:] == ["DSP_2", "SSP_FF_2", "SSP_FR_2"]
    assert stride.verify()["torque_grid"] < 1e-6


def test_intact_stride_agrees_for_the_socp_engine():
    """On the previous default model (point contacts, "winter1991"), where the SOCP's optimum
    is accurate to its gap (stride and step agree to 6e-13). On the default model (sole
    patches) the SOCP is less accurate: measured, its stride is 3.5e-7 faster than its step,
    and TOPP-RA's step (identical to its stride) 1.5e-6 faster than both (reported: the free
    force components of the sole patches, see tests/test_studies.py)."""
    opts = dict(FAST, torque_limits="isometric", engine="socp")
    step, stride = th.solve(POINT_WINTER, **opts), th.solve(POINT_WINTER, stride=True, **opts)
    assert stride.average_speed == pytest.approx(step.average_speed, rel=1e-7)


def test_a_powered_box_around_the_passive_torques_is_no_slower():
    """The passive solution's motion is admissible for a powered ankle whose box contains its
    torques, so the powered optimum is at least as fast. With constant (isometric) limits the
    problem is convex and the solve global: no slower to the LP's rounding (1e-9 relative)."""
    opts = CONVEX
    passive = th.solve(th.Subject(prosthesis=PassiveAnkle("r", 140.0)), **opts)
    tau = passive.torques["ankle_r"]
    box = PoweredAnkle("r", max(-tau.min(), 0.0) + 1e-3, max(tau.max(), 0.0) + 1e-3)
    powered = th.solve(th.Subject(prosthesis=box), **opts)
    assert powered.average_speed >= passive.average_speed * (1.0 - 1e-9)
    assert powered.average_speed > passive.average_speed * 1.01  # and here strictly faster


@pytest.mark.parametrize("stiffness", [0.0, 140.0, 1000.0])
def test_no_passive_ankle_is_faster_than_an_unbounded_one(stiffness):
    """With the ankle angle prescribed by the path, a stiff spring does not become a locked
    (rigid) ankle: its torque -k (theta - theta_0) grows with k. What an unbounded ankle (a
    powered box far beyond any torque the step needs) is, is a relaxation of every passive
    ankle: never slower (convex isometric case: exact to rounding)."""
    opts = CONVEX
    free = th.solve(th.Subject(prosthesis=PoweredAnkle("r", 1000.0, 1000.0)), **opts)
    try:
        spring = th.solve(th.Subject(prosthesis=PassiveAnkle("r", stiffness)), **opts)
    except th.InfeasibleError as exc:
        assert exc.proven and any(b.startswith("prosthesis:") for b in exc.binding)
        return
    assert spring.average_speed <= free.average_speed * (1.0 + 1e-9)


def test_a_very_stiff_passive_ankle_has_no_step_and_says_why():
    opts = CONVEX
    with pytest.raises(th.InfeasibleError) as info:
        th.solve(th.Subject(prosthesis=PassiveAnkle("r", 1.0e5)), **opts)
    err = info.value
    assert err.proven
    assert any(b.startswith("prosthesis:ankle_r") for b in err.binding)


def test_passive_stance_on_the_default_contacts_is_proven_infeasible():
    """The documented finding: the spring cannot give the nearly constant late-stance moment
    over the stance ankle's changing angle; the message names the prosthesis rows and says
    that another device (not more strength) is needed."""
    subject = th.Subject(prosthesis=PassiveAnkle("r"))
    with pytest.raises(th.InfeasibleError) as info:
        th.solve(subject, stride=False, step_length=0.6, n_grid=120)
    err = info.value
    assert err.proven and err.phase == "SSP_FR"
    assert "prosthesis:ankle_r:min" in err.binding
    assert "another prosthesis" in str(err)


# ---- specification errors ----------------------------------------------------------------
@pytest.mark.parametrize(
    ("make", "needles"),
    [
        (lambda: PassiveAnkle("r", -10.0), ["stiffness", "-10", "negative", "N·m/rad"]),
        (lambda: PassiveAnkle("x", 300.0), ["side", "'x'", "'r'", "'l'"]),
        (lambda: PassiveAnkle("r", 300.0, damping=-1.0), ["damping", "negative"]),
        (lambda: PassiveAnkle("r", 300.0, neutral=2.0), ["neutral", "[-1, 1]"]),
        (lambda: PoweredAnkle("r", dorsiflexion=40.0), ["plantarflexion", "N·m"]),
        (lambda: PoweredAnkle("l", 100.0, 40.0, power=-5.0), ["power", "W"]),
        (lambda: PassiveAnkle("r", shank_mass=50.0), ["shank_mass", "kg"]),
        (
            lambda: th.Subject(prosthesis=[PassiveAnkle("r"), PoweredAnkle("r", 100.0, 40.0)]),
            ["ankle_r", "at most one", "duplicate"],
        ),
        (lambda: th.Subject(prosthesis="passive"), ["prosthesis", "PassiveAnkle"]),
    ],
)
def test_bad_prosthesis_specifications_are_explained(make, needles):
    with pytest.raises(th.ConfigError) as info:
        make()
    for needle in needles:
        assert needle in str(info.value), (needle, str(info.value))


def test_default_stiffness_is_per_kg_of_body_mass():
    """4.5 N·m/rad/kg (topp_human/data/PROVENANCE_prosthesis.md) times the body mass, resolved
    again when the subject's mass changes."""
    from importlib import resources

    from topp_human.constraints.passive_ankle import DEFAULT_STIFFNESS_PER_KG

    subject = th.Subject(mass=80.0, prosthesis=PassiveAnkle("l"))
    assert subject.prosthesis[0].stiffness == pytest.approx(DEFAULT_STIFFNESS_PER_KG * 80.0)
    assert subject.replace(mass=60.0).prosthesis[0].stiffness == pytest.approx(
        DEFAULT_STIFFNESS_PER_KG * 60.0
    )
    text = resources.files("topp_human").joinpath("data", "PROVENANCE_prosthesis.md").read_text()
    assert f"{DEFAULT_STIFFNESS_PER_KG}" in text


# ---- from TOML and the command line ----------------------------------------------------------
def test_the_example_configuration_solves_a_stride():
    from pathlib import Path

    from topp_human.config import load_config

    cfg = load_config(Path(__file__).resolve().parents[1] / "examples" / "prosthesis.toml")
    (device,) = cfg.subject.prosthesis
    assert isinstance(device, PoweredAnkle) and device.power == 300.0
    r = cfg.solve(explain=False)
    assert r.steps == 2 and r.verify()["prosthesis_grid"] < 1e-6


def test_command_line_prosthesis(capsys, tmp_path):
    """--prosthesis KIND:SIDE[:KEY=VALUE,...]: a powered ankle walks (exit 0, a stride); the
    default passive spring has no step (exit 3, the prosthesis rows named); a bad spec is a
    usage error (exit 2)."""
    from topp_human.cli import main

    base = ["solve", "--step-length", "0.6", "--n-grid", "120"]  # 60 fails the re-check
    assert main([*base, "--prosthesis", "powered:r:plantarflexion=150,dorsiflexion=60"]) == 0
    out = capsys.readouterr().out
    assert "stride of two steps" in out and "SSP_FR_2" in out
    assert main([*base, "--prosthesis", "passive:r:stiffness_per_kg=4.5", "--no-stride"]) == 3
    err = capsys.readouterr().err
    assert "proven" in err and "prosthesis:ankle_r" in err and "--prosthesis" in err
    assert main([*base, "--prosthesis", "passive:x"]) == 2
    assert main([*base, "--prosthesis", "passive:r:stiffness=-1"]) == 2
    assert "stiffness" in capsys.readouterr().err


# ---- the ankle torque band ---------------------------------------------------------------------
def test_the_torque_band_contains_every_ankles_solution(passive, powered):
    """The band is a necessary condition: the torques of solutions with other ankles (the
    intact subject, a powered ankle, a passive one, on the same grid and options) lie in it,
    each side of a point in that side's bounds, a passive law in the intersection; and where a
    spring walks, the closest spring leaves no gap."""
    from topp_human.solver.band import ankle_torque_band

    tol = 1e-6 * 0.1 * th.Subject().strength.torque_unit  # the LPs' relaxation and widening
    for subject, result in ((th.Subject(), th.solve(stride=False, **FAST)), powered):
        band = ankle_torque_band(subject, stride=False, **FAST)  # the prosthesis' masses kept
        tau = result.torques["ankle_r"][:-1]  # the stage after each point (the last: before)
        assert np.all(tau >= band.after[:-1, 0] - tol) and np.all(tau <= band.after[:-1, 1] + tol)
    relaxed = ankle_torque_band(**RELAXED)
    law = passive[1].torques["ankle_r"]
    assert np.all(law >= relaxed.lo - tol) and np.all(law <= relaxed.hi + tol)
    assert relaxed.spring_fit().gap <= tol


def test_no_spring_fits_the_stance_band():
    """The documented proof, on the previous default model (point contacts, "winter1991"):
    the closest spring of any stiffness and neutral angle misses the stance ankle's band (by
    ~28 N·m on the default grid; here 120 stages at 0.6 m, measured 11.4 N·m). On the default
    model (sole patches, the trial's calibration) a spring fits the band (measured: 464 N·m/rad,
    gap 0), which proves nothing: the band is a necessary condition, and the passive ankle is
    still proven infeasible there
    (test_passive_stance_on_the_default_contacts_is_proven_infeasible)."""
    from topp_human.solver.band import ankle_torque_band

    fit = ankle_torque_band(POINT_WINTER, stride=False, **FAST).spring_fit()
    assert fit.gap > 5.0 and fit.stiffness > 0.0


def test_a_strides_constant_box_covers_both_legs_motions():
    """The constant envelope contains Anderson's limits over the angles a joint visits in
    every step of the periodic unit: in an intact stride a joint moves in step 2 as its mirror
    did in step 1, so its box contains the step's boxes of both, between the grid points too
    (sampling step 1 alone missed the right toe's passive torque there by 0.08 N·m). Tolerance
    1e-3 N·m: the two solves' speed bounds, which also enter the box, differ slightly (3e-4 N·m
    seen on the knee)."""
    tol = 1e-3
    step = th.solve(torque_limits="constant", **FAST).settings["constant_box"]
    stride = th.solve(torque_limits="constant", stride=True, **FAST).settings["constant_box"]
    assert set(stride) == set(step)
    for joint, (lo, hi) in stride.items():
        mirror = joint[:-1] + {"r": "l", "l": "r"}[joint[-1]]
        for other in (joint, mirror):
            assert lo <= step[other][0] + tol and hi >= step[other][1] - tol, (joint, other)
