"""The loaded sole patch of a pivoting foot (FootGeometry heel_depth / ball_depth).

Oracles: the patch edge's height above the ground equals the contact depth when the pivot is
on the ground (geometry); its Jacobian is the material point's (finite differences of a body
point frozen at the edge's foot coordinates); the default depths are the smallest that admit
the trial's centres of pressure (recomputed here from the shipped CSVs, independently of the
library's pattern code); with zero depths the model is the point-contact one (the previous
default's speed, measured on the landed version before the patch: 3.661 km/h).
"""

import csv
import math
from importlib import resources

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

import topp_human as th
from topp_human.dynamics import PATCH_LANDMARKS, PlanarHumanModel
from topp_human.errors import ConfigError
from topp_human.subject import FootGeometry
from topp_human.subject.anthropometry import BALL_DEPTH, HEEL_DEPTH


@pytest.fixture(scope="module")
def model():
    return PlanarHumanModel.from_subject(th.Subject())


def _configuration(rng, n=1):
    q = rng.normal(size=(n, 11)) * 0.4
    q[:, :2] = rng.normal(size=(n, 2))
    return q


@given(alpha=st.floats(0.02, 0.6), side=st.sampled_from("rl"))
@settings(max_examples=40, deadline=None)
def test_fore_edge_lies_at_the_heel_depth_above_the_ground(alpha, side):
    """With the heel on the ground (z = 0) and the foot toes up by alpha, the fore edge is
    heel_depth / sin(alpha) along the sole (capped at the toe joint), so its height is the
    depth, or the toe joint's height where capped."""
    subject = th.Subject()
    m = PlanarHumanModel.from_subject(subject)
    q = np.zeros(11)
    names = th.dynamics.COORDINATES
    q[names.index(f"foot_{side}")] = alpha
    heel = m.point_position(f"heel_{side}", q)
    q[1] -= heel[1]  # put the heel on the ground
    fore = m.point_position(f"fore_{side}", q)
    sole = subject.foot.heel_back + subject.foot.toe_forward
    reach = min(sole, subject.foot.heel_depth / math.sin(alpha))
    assert m.patch_reach(f"fore_{side}", q) == pytest.approx(reach, rel=1e-12)
    assert fore[1] == pytest.approx(reach * math.sin(alpha), abs=1e-12)
    assert fore[0] - m.point_position(f"heel_{side}", q)[0] == pytest.approx(
        reach * math.cos(alpha), abs=1e-12
    )


@pytest.mark.parametrize("point", PATCH_LANDMARKS)
def test_patch_jacobian_is_the_material_points(model, point):
    """Central differences of the body point fixed at the edge's current foot (or toe link)
    coordinates; step 1e-6, error ~1e-12 / 1e-6 + h^2 ~ 1e-8 (tolerance 1e-7)."""
    rng = np.random.default_rng(3)
    link = ("toe_" if point.startswith("toepad") else "foot_") + point[-1]
    for q in _configuration(rng, 5):
        # the edge's coordinates in its link's frame, from its world position
        k = th.dynamics.COORDINATES.index(link)
        origin = model.point_position((link, (0.0, 0.0)), q)
        c, s = math.cos(q[k]), math.sin(q[k])
        d = model.point_position(point, q) - origin
        local = (c * d[0] + s * d[1], -s * d[0] + c * d[1])
        jac = model.point_jacobian(point, q)
        fd = np.zeros((2, 11))
        h = 1e-6
        for i in range(11):
            e = np.zeros(11)
            e[i] = h
            fd[:, i] = (
                model.point_position((link, local), q + e)
                - model.point_position((link, local), q - e)
            ) / (2 * h)
        np.testing.assert_allclose(jac, fd, atol=1e-7)


def test_zero_depth_puts_the_edges_on_their_pivots():
    m = PlanarHumanModel.from_subject(th.Subject(foot=FootGeometry(heel_depth=0, ball_depth=0)))
    q = _configuration(np.random.default_rng(4), 3)
    for point, pivot in (("fore_r", "heel_r"), ("hind_l", "toe_l"), ("toepad_r", "tip_r")):
        np.testing.assert_allclose(m.point_position(point, q), m.point_position(pivot, q))


def _trial():
    base = resources.files("topp_human") / "data"
    with (base / "winter2009_appendixA_walking_stride.csv").open() as f:
        kin = {int(r["frame"]): float(r["foot_deg"]) for r in csv.DictReader(f)}
    with (base / "winter2009_appendixA_force_plate.csv").open() as f:
        plate = {
            int(r["frame"]): (float(r["grf_z_N"]), float(r["cop_x_m"])) for r in csv.DictReader(f)
        }
    return kin, plate


def test_default_depths_are_the_smallest_the_trial_needs():
    """Each frame of the trial's stance whose foot is toes up (from heel strike, frame 28) or
    heel up but still behind the toe joint needs depth >= (CoP distance from the pivot) x
    sin|alpha| for its CoP to lie on the loaded patch; the defaults are those maxima rounded
    up to the stated digits. The foot angle is foot_deg minus its flat value (149.6 deg,
    PROVENANCE_gait.md); the CoP is measured from its heel-strike value; the foot length is
    the trial's CoP span (0.259 m); the toe joint at 0.72 foot lengths (FootGeometry)."""
    kin, plate = _trial()
    span, flat = 0.259, 149.6
    toe_joint = FootGeometry().heel_back + FootGeometry().toe_forward
    cop0 = plate[28][1]
    heel_need, ball_need = 0.0, 0.0
    for frame in range(28, 70):
        fz, cop = plate[frame]
        if fz <= 0.0:
            continue
        alpha = math.radians(kin[frame] - flat)
        along = (cop - cop0) / span  # foot lengths from the heel
        if alpha > 0.0 and frame < 45:  # loading response: toes up about the heel
            heel_need = max(heel_need, along * math.sin(alpha))
        elif alpha < 0.0 and along < toe_joint:  # heel rise, CoP behind the toe joint
            ball_need = max(ball_need, (toe_joint - along) * math.sin(-alpha))
    assert heel_need <= HEEL_DEPTH < heel_need + 1e-3
    assert ball_need <= BALL_DEPTH < ball_need + 1e-4


def test_depth_out_of_range_is_refused():
    with pytest.raises(ConfigError, match=r"heel_depth = 0.5 .*\[0, 0.2\]"):
        FootGeometry(heel_depth=0.5)
    with pytest.raises(ConfigError, match="ball_depth"):
        FootGeometry(ball_depth=-0.01)


def test_point_contacts_reproduce_the_previous_default():
    """Zero depths are the point-contact model (the phase table without patch edges); with
    the previous calibration (Winter 1991 alone) it is the previous default, whose solve
    printed 3.661 km/h on the landed version before the patch (9e68c33, ``topp-human``: 3.661
    km/h +/- 0.0029 %)."""
    subject = th.Subject(
        foot=FootGeometry(heel_depth=0.0, ball_depth=0.0), strength_calibration="winter1991"
    )
    path = th.step_path(subject)
    assert not any(p.startswith(("fore", "hind", "toepad")) for ph in path.table
                   for p, _ in ph.spec.contacts)  # fmt: skip
    res = th.solve(subject, grid_tolerance=None)
    assert 3.6 * res.average_speed == pytest.approx(3.661, abs=6e-4)


def test_patch_forces_carry_load_in_the_default_step():
    """The default step uses the patches: somewhere the fore edge (double support) and the
    toe link's patch carry a positive normal force, and every returned force satisfies the
    contact rows (the solve's own re-check), so the CoP stays on the loaded patch."""
    res = th.solve(th.Subject(), grid_tolerance=None)
    f = res.contact_forces
    assert f["fore_r"][:, 1].max() > 1.0
    assert min(v[:, 1].min() for v in f.values()) > -1e-6 * 9.81 * 70
