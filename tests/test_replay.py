"""Replay of a step path at a time law: oracles from physics and from the solver's own optimum.

* The solver's optimum, replayed at its own law on its own grid, violates no row beyond the
  stage LPs' precision (the result is verified to that precision when it is built).
* The ground reactions the replay reports (the sum of its per-foot forces) obey whole-body
  momentum balance computed here without the dynamics model's equations: the total mass times
  the CoM acceleration (finite differences of the CoM along the path, chained with ṡ and s̈)
  minus gravity; and their moment about the hip obeys the whole-body angular balance of the
  links (Newton-Euler from link CoM positions and angles, by finite differences).
* The references read from the data: the trial's whole-body vertical reaction averages body
  weight over a step, its horizontal one about zero; Winter's ankle moment is plantarflexor
  (negative here) in late stance.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

import topp_human
from topp_human import ConfigError, Subject
from topp_human.dynamics import PlanarHumanModel
from topp_human.replay import FEASIBLE_TOL, trial_ground_reaction, winter1991_moments
from topp_human.subject import LINKS

G = 9.81  # [m/s²]
#: Finite-difference step in s [-]: truncation O(h²) ~ 1e-8 and rounding ~ 1e-16 / h² ~ 1e-8
#: of the CoM's s-derivatives [m], far below the tolerances below.
H = 1e-4


@pytest.fixture(scope="module")
def result():
    # 60 stages: at 40 the sole patches' push-off fails the re-check between grid points
    return topp_human.solve(Subject.default(), n_grid=60)


@pytest.fixture(scope="module")
def solution(result):
    return topp_human.replay(result, "solution")


@pytest.fixture(scope="module")
def recorded(result):
    return topp_human.replay(result.path, n=41)


def test_solution_replay_has_zero_violation(result, solution):
    """Tolerance FEASIBLE_TOL = 1e-6 relative: build_result refuses a result whose own grid
    rows are violated by more (VERIFY_GRID_TOL); the replay evaluates the same rows at the same
    (s, ṡ, s̈), with a double-support distribution at least as good as the solver's."""
    assert solution.feasible
    assert float(np.max(solution.worst)) <= FEASIBLE_TOL
    assert float(np.max(solution.margins["eom"])) < 1e-9
    for name in ("torque", "contact"):
        assert float(np.max(solution.margins[name])) <= FEASIBLE_TOL
    # in single support the motion fixes the torques and forces: the solve's own
    ss = solution.single_support
    for joint in ("hip_r", "knee_r", "ankle_r", "hip_l", "knee_l", "ankle_l"):
        np.testing.assert_allclose(
            solution.torques[joint][ss], result.torques[joint][ss], atol=1e-6 * 70 * G
        )
    np.testing.assert_allclose(solution.t, result.t)
    assert solution.step_time == pytest.approx(result.step_time)


def test_recorded_law_is_the_trial_timing(recorded, result):
    """Gait phase uniform in time over the pattern's cycle; ṡ = ds/dt by finite differences."""
    T = result.path.pattern.cycle_duration
    np.testing.assert_allclose(recorded.phi, recorded.t / T, atol=1e-15)
    assert recorded.step_time == pytest.approx(T / 2)
    np.testing.assert_allclose(recorded.phi, result.path.gait_phase(recorded.s), atol=1e-9)
    fd = np.gradient(recorded.s, recorded.t, edge_order=2)
    np.testing.assert_allclose(recorded.sdot[1:-1], fd[1:-1], rtol=2e-2)
    slow = topp_human.replay(result.path, n=41, time_scale=2.0)
    np.testing.assert_allclose(slow.sdot, recorded.sdot / 2)
    np.testing.assert_allclose(slow.sddot, recorded.sddot / 4)
    assert slow.step_time == pytest.approx(2 * recorded.step_time)


def _newton_euler(rep):
    """Ground force [N] and its moment about the hip [N·m] from the links' motion alone:
    ``F = sum m_i (a_i - g)``, ``M_hip = sum (r_i - r_hip) x m_i (a_i - g) + I_i alpha_i``,
    with a_i and alpha_i from central differences in s chained with ṡ and s̈."""
    subject, path = rep.subject, rep.path
    model = PlanarHumanModel.from_subject(subject)
    force = np.full((rep.s.size, 2), np.nan)
    moment = np.full(rep.s.size, np.nan)
    for i in range(1, rep.s.size - 1):  # the end points' differences would leave [0, 1]
        s, phase = rep.s[i], rep.phase[i]
        force[i], moment[i] = 0.0, 0.0
        q = path.q(np.array([s - H, s, s + H]), phase=phase)
        hip = q[1, :2]
        for k, link in enumerate(LINKS):
            seg = subject.segments[link]
            c = model.link_com(link, q)  # (3, 2)
            d1, d2 = (c[2] - c[0]) / (2 * H), (c[2] - 2 * c[1] + c[0]) / H**2
            acc = d1 * rep.sddot[i] + d2 * rep.sdot[i] ** 2
            th = q[:, 2 + k]
            alpha = (th[2] - th[0]) / (2 * H) * rep.sddot[i] + (
                th[2] - 2 * th[1] + th[0]
            ) / H**2 * rep.sdot[i] ** 2
            f = seg.mass * (acc - np.array([0.0, -G]))
            r = c[1] - hip
            force[i] += f
            moment[i] += r[0] * f[1] - r[1] * f[0] + seg.inertia * alpha
    return force, moment


def _contact_sums(rep):
    """Sum of the per-foot forces [N] and their moment about the hip [N·m]."""
    model = PlanarHumanModel.from_subject(rep.subject)
    total = sum(rep.contact_forces.values())
    moment = np.zeros(rep.s.size)
    for i, (s, phase) in enumerate(zip(rep.s, rep.phase, strict=True)):
        q = rep.path.q(np.array([s]), phase=phase)
        lm = model.landmarks(q)
        for point, f in rep.contact_forces.items():
            r = lm[point][0] - q[0, :2]
            moment[i] += r[0] * f[i, 1] - r[1] * f[i, 0]
    return total, moment


@pytest.mark.parametrize("which", ["solution", "recorded"])
def test_ground_reactions_obey_momentum_balance(which, solution, recorded):
    """Sum of the per-foot forces = M (a_com - g), and the Newton-Euler ground reaction
    (``Replay.grf``) is the same, to 1e-6 body weights (finite differences: ~1e-8 BW). The
    end points are left out (the central differences would leave [0, 1])."""
    rep = solution if which == "solution" else recorded
    inner = slice(1, -1)
    weight = rep.mass * G
    force, _ = _newton_euler(rep)
    total, _ = _contact_sums(rep)
    np.testing.assert_allclose(total[inner] / weight, force[inner] / weight, atol=1e-6)
    np.testing.assert_allclose(rep.grf / weight, total / weight, atol=1e-9)
    np.testing.assert_allclose(rep.grf_bw, rep.grf / weight)


@pytest.mark.parametrize("which", ["solution", "recorded"])
def test_moment_about_the_hip_obeys_angular_balance(which, solution, recorded):
    """The per-foot forces' moment about the hip equals the links' rate of angular momentum
    about it, to 1e-6 m g (body weight times a metre)."""
    rep = solution if which == "solution" else recorded
    inner = slice(1, -1)
    scale = rep.mass * G * 1.0
    _, expected = _newton_euler(rep)
    _, moment = _contact_sums(rep)
    np.testing.assert_allclose(moment[inner] / scale, expected[inner] / scale, atol=1e-6)
    # in single support (the right foot) the whole body's CoP is the stance foot's
    ss = rep.single_support
    np.testing.assert_allclose(rep.cop[ss], rep.cop_foot["r"][ss], atol=1e-9)


def test_support_interval_and_per_phase_report(recorded):
    """The support is the span of the phase's contact points; each phase has a worst row. In
    SSP_FR the loaded sole patch of the rolling foot reaches back from the ball to ``hind_r``
    (FootGeometry.ball_depth; a point contact at the ball, ``toe_r``, when it is 0)."""
    path = recorded.path
    for name, lo_pt, hi_pt in (("SSP_FF", "heel_r", "toe_r"), ("SSP_FR", "hind_r", "tip_r")):
        sel = np.array([p == name for p in recorded.phase])
        lm = path.landmarks(recorded.s[sel], phase=name)
        np.testing.assert_allclose(recorded.support[sel, 0], lm[lo_pt][:, 0], atol=1e-12)
        np.testing.assert_allclose(recorded.support[sel, 1], lm[hi_pt][:, 0], atol=1e-12)
    assert set(recorded.per_phase) == {n for n, _, _ in path.phases}
    for w in recorded.per_phase.values():
        assert w.violation >= 0.0 and w.row
        start, end = next((a, b) for n, a, b in path.phases if n == w.phase)
        assert start <= w.s <= end
    m = recorded.metrics()
    for key in ("grf_x_rms", "grf_z_rms", "moment_rms_hip", "moment_rms_knee", "moment_rms_ankle"):
        assert math.isfinite(m[key]) and m[key] >= 0.0
    assert 0.0 <= m["cop_outside_share"] <= 1.0
    assert m["worst_violation"] == pytest.approx(float(np.max(recorded.worst)))
    text = recorded.summary()
    assert "recorded law" in text and "SSP_FR" in text and "Winter 1991" in text
    assert not recorded.t.flags.writeable and not recorded.margins["torque"].flags.writeable


def test_references_read_from_the_data():
    """Whole-body reaction of a steady walk: vertical mean = g per kg within 5 % (the plate's
    own frames give 9.40 N/kg with the trial's 56.7 kg, 4.2 % low), horizontal mean about 0
    (within 0.3 N/kg) over a step; the right foot's CoP starts at its heel strike value and
    moves forward; Winter's ankle moment is plantarflexor (negative in this package's
    convention) at 45 % of the cycle, and the hip's extensor (negative) just after heel
    strike."""
    phi = np.linspace(0.0, 0.5, 501)[:-1]
    grf, cop = trial_ground_reaction(phi)
    assert np.mean(grf[:, 1]) == pytest.approx(G, rel=0.05)
    assert abs(np.mean(grf[:, 0])) < 0.3
    assert cop[0] == 0.0 and np.all(np.diff(cop[np.isfinite(cop)]) > -0.02)
    mom = winter1991_moments(np.array([0.02, 0.45]))
    assert mom["ankle_r"][1] < -1.0
    assert mom["hip_r"][0] < 0.0


def test_bad_inputs_raise_config_errors(result):
    path = result.path
    cases = [
        (dict(time_law="fast"), "time_law = 'fast'"),
        (dict(time_law=2.0), "time_law = 2.0"),
        (dict(time_scale=0.0), "time_scale = 0.0"),
        (dict(time_scale=-1), "time_scale = -1"),
        (dict(time_scale=float("nan")), "time_scale = nan"),
        (dict(time_scale=True), "time_scale = True"),
        (dict(time_scale="2"), "time_scale = '2'"),
        (dict(n=2), "n = 2"),
        (dict(n=10.5), "n = 10.5"),
        (dict(time_law="solution"), "needs a Result"),
        (dict(subject="me"), "subject = 'me'"),
        (dict(subject=Subject(mass=70.0, height=1.9)), "segment lengths"),
    ]
    for kwargs, text in cases:
        with pytest.raises(ConfigError, match=text.replace("(", r"\(").replace(".", r"\.")):
            topp_human.replay(path, **kwargs)
    with pytest.raises(ConfigError, match="leave n unset"):
        topp_human.replay(result, "solution", n=11)
    with pytest.raises(ConfigError, match="neither a topp_human.Result nor a StepPath"):
        topp_human.replay(3.0)


def test_cli_replay_runs(tmp_path, capsys):
    from topp_human.cli import main

    assert main(["replay", "--n", "41", "--plots", "--out", str(tmp_path)]) == 0
    out = capsys.readouterr().out
    assert "replay at the recorded law" in out and "Winter 1991" in out
    assert (tmp_path / "figures" / "replay.png").is_file()
    assert (
        main(["replay", "--time-law", "solution", "--n-grid", "60"]) == 0
    )  # 40 fails the re-check
    assert "solution's own law" in capsys.readouterr().out
    assert main(["replay", "--time-scale", "-2"]) == 2


def test_trial_split_takes_the_trials_right_foot_force_in_double_support():
    """split="trial": in double support (rolling toe: front heel x, z and rear tip x, z) the one
    free direction of the split is the horizontal force between the feet, so the right foot's
    horizontal force equals the trial's at the same gait phase (per kg times the subject's
    mass) to the LP's precision (1e-6 N), and the whole-body force is the same as with the
    default split (it does not depend on the split)."""
    from topp_human.pattern.reference import force_plate

    path = topp_human.step_path()
    trial = topp_human.replay(path, split="trial", n=61)
    plain = topp_human.replay(path, n=61)
    dsp = np.array([p == "DSP" for p in trial.phase])
    want = force_plate().right_foot(trial.phi[dsp])[:, 0] * trial.mass
    np.testing.assert_allclose(trial.contact_forces["heel_r"][dsp, 0], want, atol=1e-6)
    np.testing.assert_allclose(trial.grf, plain.grf, atol=1e-9)
    with pytest.raises(topp_human.ConfigError, match="split"):
        topp_human.replay(path, split="even")
