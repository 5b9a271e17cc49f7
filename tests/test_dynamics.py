"""Tests of topp_human.dynamics: pinocchio cross-checks, finite differences, energy, conventions.

Oracles are independent of the implementation: pinocchio's recursive algorithms on a planar
chain built here, finite differences of the model's own lower-order quantities (positions,
energies), conservation of energy of a passive simulation and hand-built postures.
"""

from __future__ import annotations

import math
from types import SimpleNamespace

import numpy as np
import pytest
from scipy.integrate import solve_ivp

from topp_human.dynamics import (
    COORDINATES,
    JOINT_ANGLE_JACOBIAN,
    JOINTS,
    LANDMARKS,
    LINKS,
    PARENT,
    PATCH_LANDMARKS,
    PlanarHumanModel,
    configuration_from_joint_angles,
    joint_angle_jacobian,
    joint_angles,
    joint_torque_to_generalized,
)
from topp_human.errors import ConfigError

G = 9.81
# Pinocchio and this model compute the same closed-form quantities by different double-precision
# algorithms; round-off is ~1e-14 relative. 1e-9 leaves margin for cancellation in h at large
# random velocities while still catching any modelling error (which would be >= 1e-3).
RTOL_PIN = 1e-9


# --------------------------------------------------------------------------- fixtures
def _segment(mass, length, com_local, rgyr=None, inertia=None):
    if inertia is None:
        inertia = mass * rgyr**2
    return SimpleNamespace(
        mass=mass,
        length=length,
        com=math.hypot(*com_local),
        com_local=tuple(com_local),
        inertia=inertia,
    )


def make_subject(mass=70.0, height=1.7, asymmetric=False):
    """Subject-like record with Table-1-style numbers (independent of topp_human.subject).

    With ``asymmetric`` the left and right legs differ and CoMs get normal offsets, so that every
    term of the dynamics (including the cross-product constants) is exercised.
    """
    rng = np.random.default_rng(7)

    def off(length):
        return float(rng.uniform(-0.05, 0.05) * length) if asymmetric else 0.0

    segs = {}
    lt = 0.47 * height
    segs["trunk"] = _segment(0.678 * mass, lt, (0.626 * lt, off(lt)), rgyr=0.496 * lt)
    foot = SimpleNamespace(
        ankle_height=0.039 * height,
        heel_back=0.043 * height,
        toe_forward=0.058 * height,
        toe_length=0.049 * height,
    )
    lf = foot.heel_back + foot.toe_forward + foot.toe_length
    for side in ("r", "l"):
        scale = 1.0 + (0.03 if (asymmetric and side == "l") else 0.0)
        lth = 0.245 * height * scale
        lsh = 0.246 * height * scale
        segs[f"thigh_{side}"] = _segment(
            0.1 * mass * scale, lth, (0.433 * lth, off(lth)), rgyr=0.323 * lth
        )
        segs[f"shank_{side}"] = _segment(
            0.0465 * mass * scale, lsh, (0.433 * lsh, off(lsh)), rgyr=0.302 * lsh
        )
        m_foot = 0.9 * 0.0145 * mass * scale
        segs[f"foot_{side}"] = _segment(
            m_foot,
            math.hypot(foot.toe_forward, foot.ankle_height),
            (0.2 * foot.toe_forward + off(lf), -0.5 * foot.ankle_height),
            rgyr=0.4 * lf,
        )
        m_toe = 0.1 * 0.0145 * mass * scale
        segs[f"toe_{side}"] = _segment(
            m_toe,
            foot.toe_length,
            (0.5 * foot.toe_length, off(foot.toe_length)),
            inertia=m_toe * foot.toe_length**2 / 12.0,
        )
    return SimpleNamespace(segments=segs, foot=foot)


@pytest.fixture(scope="module")
def subject():
    return make_subject()


@pytest.fixture(scope="module")
def model(subject):
    return PlanarHumanModel.from_subject(subject)


@pytest.fixture(scope="module", params=["symmetric", "asymmetric"])
def subject_and_model(request):
    subj = make_subject(asymmetric=request.param == "asymmetric")
    return subj, PlanarHumanModel.from_subject(subj)


def random_states(n, seed=0):
    rng = np.random.default_rng(seed)
    q = np.empty((n, 11))
    q[:, 0] = rng.uniform(-1.0, 1.0, n)
    q[:, 1] = rng.uniform(0.5, 1.2, n)
    q[:, 2:] = rng.uniform(-np.pi, np.pi, (n, 9))
    qd = rng.normal(0.0, 3.0, (n, 11))
    qdd = rng.normal(0.0, 20.0, (n, 11))
    return q, qd, qdd


def upright(model, hip=(0.0, 0.9)):
    """Standing upright, feet flat: all joint angles zero."""
    q = np.zeros(11)
    q[0:2] = hip
    q[2] = np.pi / 2
    for side in range(2):
        q[3 + 4 * side : 5 + 4 * side] = -np.pi / 2
    return q


def assert_rel(actual, expected, rtol):
    actual, expected = np.asarray(actual), np.asarray(expected)
    assert actual.shape == expected.shape
    scale = max(np.abs(expected).max(), 1e-12)
    err = np.abs(actual - expected).max()
    assert err <= rtol * scale, f"max error {err:.3e} > {rtol:.1e} * {scale:.3e}"


# --------------------------------------------------------------------------- pinocchio oracle
class PinocchioPlanar:
    """The same body as a pinocchio chain: PX, PZ, then revolute-Y joints (relative angles).

    The planar x-z plane of the model is pinocchio's x-z plane. A rotation by ``phi`` about +y
    maps +z toward +x, i.e. it is the math angle ``-phi`` in the x-z plane; a local body vector
    ``(a, b)`` of the model is pinocchio's ``(a, 0, b)``. Hence ``q_pin = T q_abs`` with
    ``q_pin[link] = -(theta_link - theta_parent)`` (parent angle 0 for hip-attached links).
    """

    def __init__(self, subject):
        pin = pytest.importorskip("pinocchio")
        self.pin = pin
        seg, foot = subject.segments, subject.foot
        model = pin.Model()
        model.gravity = pin.Motion(np.array([0.0, 0.0, -G, 0.0, 0.0, 0.0]))
        jx = model.addJoint(0, pin.JointModelPX(), pin.SE3.Identity(), "x_hip")
        jz = model.addJoint(jx, pin.JointModelPZ(), pin.SE3.Identity(), "z_hip")
        offsets = {}
        for side in ("r", "l"):
            offsets[f"shank_{side}"] = (seg[f"thigh_{side}"].length, 0.0)
            offsets[f"foot_{side}"] = (seg[f"shank_{side}"].length, 0.0)
            offsets[f"toe_{side}"] = (foot.toe_forward, -foot.ankle_height)
        joint = {}
        for link in LINKS:  # same order as COORDINATES[2:], parents before children
            parent = PARENT[link]
            a, b = offsets.get(link, (0.0, 0.0))
            placement = pin.SE3(np.eye(3), np.array([a, 0.0, b]))
            parent_id = jz if parent is None else joint[parent]
            jid = model.addJoint(parent_id, pin.JointModelRY(), placement, link)
            s = seg[link]
            ca, cb = s.com_local
            inertia = pin.Inertia(s.mass, np.array([ca, 0.0, cb]), np.eye(3) * s.inertia)
            model.appendBodyToJoint(jid, inertia, pin.SE3.Identity())
            joint[link] = jid
        frames = {
            "shoulder": ("trunk", (seg["trunk"].length, 0.0)),
        }
        for side in ("r", "l"):
            frames[f"knee_{side}"] = (f"shank_{side}", (0.0, 0.0))
            frames[f"ankle_{side}"] = (f"foot_{side}", (0.0, 0.0))
            frames[f"heel_{side}"] = (f"foot_{side}", (-foot.heel_back, -foot.ankle_height))
            frames[f"toe_{side}"] = (f"toe_{side}", (0.0, 0.0))
            frames[f"tip_{side}"] = (f"toe_{side}", (foot.toe_length, 0.0))
        self.frame_id = {}
        for name, (link, (a, b)) in frames.items():
            frame = pin.Frame(
                name,
                joint[link],
                pin.SE3(np.eye(3), np.array([a, 0.0, b])),
                pin.FrameType.OP_FRAME,
            )
            self.frame_id[name] = model.addFrame(frame)
        self.model = model
        self.data = model.createData()
        assert model.nq == 11 and model.nv == 11
        t = np.zeros((11, 11))
        t[0, 0] = t[1, 1] = 1.0
        for i, link in enumerate(LINKS):
            t[2 + i, 2 + i] = -1.0
            if PARENT[link] is not None:
                t[2 + i, 2 + LINKS.index(PARENT[link])] = 1.0
        self.T = t

    def mass_matrix(self, q):
        m = self.pin.crba(self.model, self.data, self.T @ q)
        m = np.triu(m) + np.triu(m, 1).T
        return self.T.T @ m @ self.T

    def inverse_dynamics(self, q, qd, qdd):
        tau = self.pin.rnea(self.model, self.data, self.T @ q, self.T @ qd, self.T @ qdd)
        return self.T.T @ tau

    def gravity(self, q):
        return self.T.T @ self.pin.computeGeneralizedGravity(self.model, self.data, self.T @ q)

    def frame_kinematics(self, name, q, qd, qdd):
        pin, model, data = self.pin, self.model, self.data
        qp, vp, ap = self.T @ q, self.T @ qd, self.T @ qdd
        pin.forwardKinematics(model, data, qp, vp, ap)
        pin.computeJointJacobians(model, data, qp)
        pin.updateFramePlacements(model, data)
        fid = self.frame_id[name]
        rf = pin.ReferenceFrame.LOCAL_WORLD_ALIGNED
        pos = data.oMf[fid].translation[[0, 2]]
        jac = pin.getFrameJacobian(model, data, fid, rf)[[0, 2]] @ self.T
        acc = pin.getFrameClassicalAcceleration(model, data, fid, rf).linear[[0, 2]]
        return pos, jac, acc

    def energies(self, q, qd):
        qp, vp = self.T @ q, self.T @ qd
        ke = self.pin.computeKineticEnergy(self.model, self.data, qp, vp)
        pe = self.pin.computePotentialEnergy(self.model, self.data, qp)
        com = self.pin.centerOfMass(self.model, self.data, qp)[[0, 2]]
        return ke, pe, com


@pytest.fixture(scope="module")
def pin_pair(subject_and_model):
    subj, mdl = subject_and_model
    return PinocchioPlanar(subj), mdl


def test_mass_matrix_matches_pinocchio(pin_pair):
    ref, mdl = pin_pair
    q, _, _ = random_states(20, seed=1)
    m = mdl.mass_matrix(q)
    for i in range(len(q)):
        assert_rel(m[i], ref.mass_matrix(q[i]), RTOL_PIN)


def test_inverse_dynamics_and_gravity_match_pinocchio(pin_pair):
    ref, mdl = pin_pair
    q, qd, qdd = random_states(20, seed=2)
    tau = mdl.inverse_dynamics(q, qd, qdd)
    grav = mdl.gravity(q)
    h = mdl.bias(q, qd)
    for i in range(len(q)):
        assert_rel(tau[i], ref.inverse_dynamics(q[i], qd[i], qdd[i]), RTOL_PIN)
        assert_rel(grav[i], ref.gravity(q[i]), RTOL_PIN)
        assert_rel(h[i], ref.inverse_dynamics(q[i], qd[i], np.zeros(11)), RTOL_PIN)


@pytest.mark.parametrize("name", [n for n in LANDMARKS if n != "hip"])
def test_point_kinematics_match_pinocchio(pin_pair, name):
    ref, mdl = pin_pair
    q, qd, qdd = random_states(20, seed=3)
    pos = mdl.point_position(name, q)
    jac = mdl.point_jacobian(name, q)
    acc = mdl.point_acceleration(name, q, qd, qdd)
    for i in range(len(q)):
        p_ref, j_ref, a_ref = ref.frame_kinematics(name, q[i], qd[i], qdd[i])
        assert_rel(pos[i], p_ref, RTOL_PIN)
        assert_rel(jac[i], j_ref, RTOL_PIN)
        assert_rel(acc[i], a_ref, RTOL_PIN)


def test_energies_and_com_match_pinocchio(pin_pair):
    ref, mdl = pin_pair
    q, qd, _ = random_states(20, seed=4)
    ke, pe, com = mdl.kinetic_energy(q, qd), mdl.potential_energy(q), mdl.center_of_mass(q)
    for i in range(len(q)):
        ke_ref, pe_ref, com_ref = ref.energies(q[i], qd[i])
        assert_rel(ke[i], ke_ref, RTOL_PIN)
        assert_rel(pe[i], pe_ref, RTOL_PIN)
        assert_rel(com[i], com_ref, RTOL_PIN)


# --------------------------------------------------------------------------- finite differences
def _central(f, x, h):
    """Central-difference derivative of f (array valued) w.r.t. each component of x."""
    cols = []
    for k in range(x.size):
        dx = np.zeros_like(x)
        dx[k] = h
        cols.append((f(x + dx) - f(x - dx)) / (2 * h))
    return np.stack(cols, axis=-1)


@pytest.mark.parametrize("point", ["heel_r", "tip_l", "shoulder", ("shank_r", (0.1, -0.02))])
def test_point_jacobian_and_bias_acceleration_vs_fd(model, point):
    q, qd, _ = random_states(5, seed=5)
    h = 1e-6
    for i in range(len(q)):
        fd = _central(lambda x: model.point_position(point, x), q[i], h)
        assert_rel(model.point_jacobian(point, q[i]), fd, 1e-8)
        # d/dt (J(q) qd) at fixed qd, along q(t) = q + t qd
        jd_qd = (
            model.point_jacobian(point, q[i] + h * qd[i]) @ qd[i]
            - model.point_jacobian(point, q[i] - h * qd[i]) @ qd[i]
        ) / (2 * h)
        assert_rel(model.point_bias_acceleration(point, q[i], qd[i]), jd_qd, 1e-7)
        assert_rel(
            model.point_velocity(point, q[i], qd[i]),
            model.point_jacobian(point, q[i]) @ qd[i],
            1e-14,
        )


@pytest.mark.parametrize("link", ["trunk", "foot_l", "toe_r"])
def test_link_com_jacobian_vs_fd(model, link):
    q, _, _ = random_states(3, seed=6)
    for i in range(len(q)):
        fd = _central(lambda x: model.link_com(link, x), q[i], 1e-6)
        assert_rel(model.link_com_jacobian(link, q[i]), fd, 1e-8)
    fd = _central(model.center_of_mass, q[0], 1e-6)
    assert_rel(model.center_of_mass_jacobian(q[0]), fd, 1e-8)


def test_mass_matrix_symmetric_positive_definite(model):
    q, _, _ = random_states(50, seed=7)
    m = model.mass_matrix(q)
    np.testing.assert_array_equal(m, np.swapaxes(m, 1, 2))
    assert np.linalg.eigvalsh(m).min() > 0.0
    assert np.all(m[:, 0, 0] == model.total_mass)


def test_velocity_terms_from_lagrangian_fd(model):
    """h_vel = dM/dt qd - d/dq (qd.T M qd / 2) and gravity = dV/dq, by finite differences."""
    q, qd, _ = random_states(4, seed=8)
    h = 1e-6
    for i in range(len(q)):
        mdot = (model.mass_matrix(q[i] + h * qd[i]) - model.mass_matrix(q[i] - h * qd[i])) / (2 * h)
        dke = _central(lambda x, v=qd[i]: model.kinetic_energy(x, v), q[i], h)
        assert_rel(model.velocity_terms(q[i], qd[i]), mdot @ qd[i] - dke, 1e-7)
        assert_rel(model.gravity(q[i]), _central(model.potential_energy, q[i], h), 1e-8)
    # quadratic in qd
    assert_rel(model.velocity_terms(q, 2.5 * qd), 6.25 * model.velocity_terms(q, qd), 1e-13)
    assert np.all(model.velocity_terms(q, np.zeros(11)) == 0.0)


def test_energy_conservation_passive_flight(model):
    """Free-floating, torque-free motion under gravity conserves kinetic + potential energy."""
    rng = np.random.default_rng(9)
    q0 = upright(model) + np.concatenate([[0.0, 0.0], rng.uniform(-0.5, 0.5, 9)])
    qd0 = np.concatenate([[0.8, 1.5], rng.uniform(-4.0, 4.0, 9)])

    def rhs(_t, y):
        return np.concatenate([y[11:], model.forward_dynamics(y[:11], y[11:])])

    sol = solve_ivp(
        rhs,
        (0.0, 0.5),
        np.concatenate([q0, qd0]),
        method="DOP853",
        rtol=1e-10,
        atol=1e-10,
        t_eval=np.linspace(0.0, 0.5, 51),
    )
    assert sol.success
    q, qd = sol.y[:11].T, sol.y[11:].T
    energy = model.total_energy(q, qd)
    scale = np.abs(model.kinetic_energy(q, qd)).max()
    drift = np.abs(energy - energy[0]).max()
    assert drift <= 1e-7 * scale, f"energy drift {drift:.3e} J vs kinetic scale {scale:.1f} J"
    # sanity: the motion did something (the body fell, limbs swung)
    assert np.ptp(q[:, 1]) > 0.1 and np.ptp(q[:, 2:], axis=0).min() > 0.05


def test_forward_dynamics_inverts_inverse_dynamics(model):
    q, qd, qdd = random_states(10, seed=10)
    f = model.inverse_dynamics(q, qd, qdd)
    assert_rel(model.forward_dynamics(q, qd, f), qdd, 1e-9)
    assert_rel(f, np.einsum("nij,nj->ni", model.mass_matrix(q), qdd) + model.bias(q, qd), 1e-13)


def test_com_acceleration_is_net_external_force(model):
    """m (a_com + g e_z) equals the x/z components of M qdd + h (the hip coordinates)."""
    q, qd, qdd = random_states(10, seed=11)
    f = model.inverse_dynamics(q, qd, qdd)
    a = model.center_of_mass_acceleration(q, qd, qdd)
    net = model.total_mass * (a + np.array([0.0, G]))
    assert_rel(net, f[:, :2], 1e-11)


def test_point_force_generalized_force_by_virtual_power(model):
    """J.T F is the generalized force whose power equals F . v_point for every qd."""
    q, qd, _ = random_states(6, seed=16)
    force = np.random.default_rng(17).normal(0.0, 300.0, (6, 2))
    gen = model.point_force_to_generalized("heel_l", q, force)
    power = np.sum(force * model.point_velocity("heel_l", q, qd), axis=1)
    assert_rel(np.sum(gen * qd, axis=1), power, 1e-12)
    assert_rel(gen[:, :2], force, 1e-15)  # a force on the body pushes the hip coordinates 1:1


# --------------------------------------------------------------------------- joint angles
def test_joint_angle_jacobian_matches_fd():
    q, _, _ = random_states(3, seed=12)
    for i in range(len(q)):
        fd = _central(joint_angles, q[i], 1e-3)  # exactly linear
        assert_rel(JOINT_ANGLE_JACOBIAN, fd, 1e-10)
    assert joint_angle_jacobian() is JOINT_ANGLE_JACOBIAN
    assert JOINT_ANGLE_JACOBIAN.shape == (8, 11)
    assert not JOINT_ANGLE_JACOBIAN.flags.writeable


def test_anatomical_angles_on_hand_built_postures(model):
    q0 = upright(model)
    np.testing.assert_allclose(joint_angles(q0), np.zeros(8), atol=1e-15)

    def angle(q, joint):
        return joint_angles(q)[JOINTS.index(joint)]

    q = q0.copy()
    q[COORDINATES.index("thigh_r")] += 0.3  # thigh swung forward (knee toward +x)
    assert model.point_position("knee_r", q)[0] > 0.0
    assert angle(q, "hip_r") == pytest.approx(0.3)
    assert angle(q, "knee_r") == pytest.approx(0.3)  # shank kept vertical: knee is flexed
    q = q0.copy()
    q[COORDINATES.index("shank_l")] -= 0.4  # shank swung back: knee flexion
    assert model.point_position("ankle_l", q)[0] < 0.0
    assert angle(q, "knee_l") == pytest.approx(0.4)
    assert angle(q, "ankle_l") == pytest.approx(0.4)  # foot kept flat: knee ahead of ankle
    q = q0.copy()
    q[COORDINATES.index("foot_r")] += 0.2  # toes up
    assert model.point_position("toe_r", q)[1] > model.point_position("heel_r", q)[1]
    assert angle(q, "ankle_r") == pytest.approx(0.2)
    assert angle(q, "toe_r") == pytest.approx(-0.2)
    q = q0.copy()
    q[COORDINATES.index("toe_l")] += 0.25
    assert angle(q, "toe_l") == pytest.approx(0.25)
    q = q0.copy()
    q[COORDINATES.index("trunk")] -= 0.2  # trunk leans forward: hip flexion
    assert model.point_position("shoulder", q)[0] > 0.0
    assert angle(q, "hip_r") == pytest.approx(0.2) and angle(q, "hip_l") == pytest.approx(0.2)


def test_configuration_from_joint_angles_round_trip():
    q, _, _ = random_states(6, seed=13)
    back = configuration_from_joint_angles(q[:, :2], q[:, 2], joint_angles(q))
    assert_rel(back, q, 1e-14)


def test_joint_torque_sign_convention(model):
    """Positive knee torque flexes the knee: it does positive work when the knee flexes."""
    tau = np.zeros(8)
    tau[JOINTS.index("knee_r")] = 10.0
    gen = joint_torque_to_generalized(tau)
    assert gen[COORDINATES.index("shank_r")] == -10.0  # on the distal segment, clockwise
    assert gen[COORDINATES.index("thigh_r")] == 10.0  # reaction on the proximal one
    qd = np.zeros(11)
    qd[COORDINATES.index("shank_r")] = -1.0  # shank rotating back relative to thigh
    assert gen @ qd == pytest.approx(tau @ (JOINT_ANGLE_JACOBIAN @ qd)) == pytest.approx(10.0)
    assert_rel(model.joint_torque_to_generalized(tau), JOINT_ANGLE_JACOBIAN.T @ tau, 1e-15)


def test_upright_landmarks_geometry(model, subject):
    q = upright(model)
    lm = model.landmarks(q)
    assert set(lm) == set(LANDMARKS) | set(PATCH_LANDMARKS)
    seg, foot = subject.segments, subject.foot
    np.testing.assert_allclose(lm["hip"], [0.0, 0.9])
    np.testing.assert_allclose(lm["shoulder"], [0.0, 0.9 + seg["trunk"].length], atol=1e-15)
    for side in ("r", "l"):
        knee_z = 0.9 - seg[f"thigh_{side}"].length
        ankle_z = knee_z - seg[f"shank_{side}"].length
        ground = ankle_z - foot.ankle_height
        np.testing.assert_allclose(lm[f"knee_{side}"], [0.0, knee_z], atol=1e-15)
        np.testing.assert_allclose(lm[f"ankle_{side}"], [0.0, ankle_z], atol=1e-15)
        np.testing.assert_allclose(lm[f"heel_{side}"], [-foot.heel_back, ground], atol=1e-15)
        np.testing.assert_allclose(lm[f"toe_{side}"], [foot.toe_forward, ground], atol=1e-15)
        tip = [foot.toe_forward + foot.toe_length, ground]
        np.testing.assert_allclose(lm[f"tip_{side}"], tip, atol=1e-15)
        np.testing.assert_allclose(model.point_position(f"tip_{side}", q), tip, atol=1e-15)
        link_com = model.link_com(f"toe_{side}", q)
        toe_com = [foot.toe_forward + 0.5 * foot.toe_length, ground]
        np.testing.assert_allclose(link_com, toe_com, atol=1e-15)
    assert model.total_mass == pytest.approx(sum(s.mass for s in seg.values()))


# --------------------------------------------------------------------------- vectorisation
def test_batched_equals_single(model):
    q, qd, qdd = random_states(7, seed=14)
    funcs = {
        "mass_matrix": lambda a, b, c: model.mass_matrix(a),
        "gravity": lambda a, b, c: model.gravity(a),
        "velocity_terms": lambda a, b, c: model.velocity_terms(a, b),
        "bias": lambda a, b, c: model.bias(a, b),
        "inverse_dynamics": model.inverse_dynamics,
        "forward_dynamics": lambda a, b, c: model.forward_dynamics(a, b, c),
        "kinetic_energy": lambda a, b, c: model.kinetic_energy(a, b),
        "potential_energy": lambda a, b, c: model.potential_energy(a),
        "center_of_mass": lambda a, b, c: model.center_of_mass(a),
        "com_jacobian": lambda a, b, c: model.center_of_mass_jacobian(a),
        "com_acc": model.center_of_mass_acceleration,
        "pos": lambda a, b, c: model.point_position("heel_l", a),
        "jac": lambda a, b, c: model.point_jacobian("tip_r", a),
        "vel": lambda a, b, c: model.point_velocity("toe_l", a, b),
        "acc": lambda a, b, c: model.point_acceleration("ankle_r", a, b, c),
        "link_com": lambda a, b, c: model.link_com("shank_l", a),
        "link_com_jac": lambda a, b, c: model.link_com_jacobian("foot_r", a),
        "landmark": lambda a, b, c: model.landmarks(a)["knee_l"],
        "joint_angles": lambda a, b, c: joint_angles(a),
    }
    for name, f in funcs.items():
        batch = f(q, qd, qdd)
        single = np.stack([f(q[i], qd[i], qdd[i]) for i in range(len(q))])
        assert batch.shape == single.shape, name
        np.testing.assert_allclose(batch, single, rtol=1e-13, atol=1e-12, err_msg=name)
    # extra leading dimensions and broadcasting of a single velocity over many configurations
    assert model.mass_matrix(q.reshape(7, 1, 11)).shape == (7, 1, 11, 11)
    assert model.mass_matrix(q[0]).shape == (11, 11)
    np.testing.assert_allclose(
        model.velocity_terms(q, qd[0]), model.velocity_terms(q, np.tile(qd[0], (7, 1)))
    )


# --------------------------------------------------------------------------- errors
def test_bad_inputs_raise_config_error(model, subject):
    q = upright(model)
    with pytest.raises(ConfigError, match="heel_r"):
        model.point_position("heel", q)
    with pytest.raises(ConfigError, match="shank_r"):
        model.link_com("shin_r", q)
    with pytest.raises(ConfigError, match="shape"):
        model.mass_matrix(np.zeros(10))
    with pytest.raises(ConfigError, match="broadcast"):
        model.bias(np.zeros((3, 11)), np.zeros((2, 11)))
    segs = dict(subject.segments)
    del segs["toe_l"]
    with pytest.raises(ConfigError, match="toe_l"):
        PlanarHumanModel(segs, subject.foot)
    segs = dict(subject.segments)
    segs["trunk"] = SimpleNamespace(mass=-1.0, length=0.8, com_local=(0.4, 0.0), inertia=1.0)
    with pytest.raises(ConfigError, match="mass"):
        PlanarHumanModel(segs, subject.foot)
    assert issubclass(ConfigError, ValueError)


def test_body_point_equals_landmark(model):
    q, _, _ = random_states(4, seed=15)
    link, local = model.landmark_definition("heel_r")
    np.testing.assert_allclose(
        model.point_position((link, local), q), model.point_position("heel_r", q), rtol=1e-15
    )


# --------------------------------------------------------------------------- Subject
def test_from_default_subject():
    """The default Subject builds a model whose whole foot reproduces Table 1 (Winter)."""
    from topp_human.subject import Subject

    subj = Subject.default()
    mdl = PlanarHumanModel.from_subject(subj)
    assert mdl.total_mass == pytest.approx(subj.mass, rel=1e-12)
    lf = 0.158 * subj.height
    hip_z = (
        subj.segments["thigh_r"].length + subj.segments["shank_r"].length + subj.foot.ankle_height
    )
    q = upright(mdl, hip=(0.0, hip_z))
    lm = mdl.landmarks(q)
    for side in ("r", "l"):
        for name in ("heel", "toe", "tip"):
            assert lm[f"{name}_{side}"][1] == pytest.approx(0.0, abs=1e-12)
        assert lm[f"tip_{side}"][0] - lm[f"heel_{side}"][0] == pytest.approx(lf, rel=1e-12)
        # rear foot + toe together: Table 1 mass, CoM halfway heel-to-tip, radius of gyration
        parts = [f"foot_{side}", f"toe_{side}"]
        masses = np.array([mdl.links[p].mass for p in parts])
        coms = np.stack([mdl.link_com(p, q) for p in parts])
        com = masses @ coms / masses.sum()
        inertia = sum(
            mdl.links[p].inertia + m * np.sum((c - com) ** 2)
            for p, m, c in zip(parts, masses, coms, strict=True)
        )
        assert masses.sum() == pytest.approx(0.0145 * subj.mass, rel=1e-12)
        assert com[0] - lm[f"heel_{side}"][0] == pytest.approx(0.5 * lf, rel=1e-12)
        assert inertia == pytest.approx(masses.sum() * (0.475 * lf) ** 2, rel=1e-12)
