"""Per-phase equations of motion: dimensions, solvability, whole-body momentum balances."""

import numpy as np
import pytest

import topp_human as th
from topp_human.dynamics import PlanarHumanModel
from topp_human.dynamics.phases import phase_dynamics
from topp_human.path.phases import PHASE_SPECS
from topp_human.subject import LINKS

G = 9.81


@pytest.fixture(scope="module", params=["flat", "rolling"])
def setup(request):
    """Default subject; the paper's flat rear toe in DSP, and the rolling one."""
    subject = th.Subject.default()
    path = th.step_path(subject, rear_toe=request.param)
    return subject, PlanarHumanModel.from_subject(subject), path


def _grid(path, phase, n=25):
    _, a, b = next(p for p in path.phases if p[0] == phase)
    return np.linspace(a, b, n)


@pytest.mark.parametrize(
    ("phase", "n_tau", "n_f", "n_free"),
    [("DSP", 7, 7, 4), ("SSP_FF", 6, 3, 0), ("SSP_FR", 7, 4, 1)],
)
def test_dimensions_and_rank(setup, phase, n_tau, n_f, n_free):
    """With the default feet (sole patches) the heel pivot adds its patch edge's normal force
    (``fore``) and the toe pivots theirs (``hind``): one more free component each."""
    _, model, path = setup
    if phase == "DSP" and path.rear_toe == "rolling":
        # front heel (x, z) + its patch edge (z), rear toe tip (x, z) + its patch edge (z)
        n_f, n_free = 6, 3
    d = phase_dynamics(model, path, phase, _grid(path, phase))
    assert d.B.shape == (11, n_tau)
    assert d.J.shape[1:] == (n_f, 11)
    n_w = d.A.shape[2]
    assert n_w == len(d.spec.unknowns)
    for A in d.A:
        sv = np.linalg.svd(A, compute_uv=False)
        assert sv.size == 11 and sv[-1] > 1e-6 * sv[0]  # full row rank: every motion is explained
        assert n_w - 11 == n_free  # free contact-force components (extra LP variables)


@pytest.mark.parametrize("phase", list(PHASE_SPECS))
def test_momentum_balances(setup, phase):
    """Forces solving the equations of motion satisfy Newton and Euler for the whole body.

    Independent of the equations used to get them: the links' CoM accelerations come from the
    kinematics only. Linear: sum F = sum m (a + g z). Angular, about the origin:
    sum r x F = sum [p x m (a + g z) + I alpha]; joint and lock torques are internal and cancel.
    """
    subject, model, path = setup
    s = _grid(path, phase)
    d = phase_dynamics(model, path, phase, s)
    rng = np.random.default_rng(1)
    sdot2 = rng.uniform(0.5, 3.0, s.size)  # [1/s^2]
    sddot = rng.uniform(-3.0, 3.0, s.size)  # [1/s^2]
    rhs = d.a * sddot[:, None] + d.b * sdot2[:, None] + d.c
    w = np.stack([np.linalg.lstsq(A, r, rcond=None)[0] for A, r in zip(d.A, rhs, strict=True)])
    np.testing.assert_allclose(d.residual(sddot, sdot2, w), 0.0, atol=1e-8)

    qd = d.dq * np.sqrt(sdot2)[:, None]
    qdd = d.dq * sddot[:, None] + d.ddq * sdot2[:, None]
    n_tau, n_lock = d.B.shape[1], d.L.shape[1]
    forces = w[:, n_tau + n_lock :]
    fx = np.zeros(s.size)
    fz = np.zeros(s.size)
    moment = np.zeros(s.size)
    for k, (point, axis) in enumerate(d.spec.contacts):
        r = model.point_position(point, d.q)
        if axis == "x":
            fx += forces[:, k]
            moment -= r[:, 1] * forces[:, k]
        else:
            fz += forces[:, k]
            moment += r[:, 0] * forces[:, k]
    lin = np.zeros((s.size, 2))
    ang = np.zeros(s.size)
    for i, link in enumerate(LINKS):
        seg = subject.segments[link]
        body = (link, tuple(seg.com_local))
        p = model.point_position(body, d.q)
        acc = model.point_acceleration(body, d.q, qd, qdd) + np.array([0.0, G])
        lin += seg.mass * acc
        ang += seg.mass * (p[:, 0] * acc[:, 1] - p[:, 1] * acc[:, 0]) + seg.inertia * qdd[:, 2 + i]
    scale = subject.mass * G
    np.testing.assert_allclose(fx, lin[:, 0], atol=1e-9 * scale)
    np.testing.assert_allclose(fz, lin[:, 1], atol=1e-9 * scale)
    np.testing.assert_allclose(moment, ang, atol=1e-9 * scale)


def test_unknown_phase_is_rejected(setup):
    _, model, path = setup
    with pytest.raises(th.ConfigError, match="DSP"):
        phase_dynamics(model, path, "flight", [0.1])
