"""Subject: the paper's Table 1 proportions, foot split, validation."""

import math

import pytest

import topp_human as th
from topp_human.subject import LINKS, FootGeometry

# The paper's Table 1 (M = 70 kg, H = 1.7 m), typed from the paper: mass fraction, length / H,
# radius of gyration / length. CoM: thigh and shank d = 0.567 l from the DISTAL joint (Winter's
# 0.433 from the proximal), trunk 0.626 l from the hip.
TABLE1 = {
    "trunk": (0.678, 0.47, 0.496),
    "thigh": (0.1, 0.245, 0.323),
    "shank": (0.0465, 0.246, 0.302),
}


def test_default_is_the_papers_subject():
    s = th.Subject.default()
    assert (s.mass, s.height, s.sex, s.age_group) == (70.0, 1.70, "male", "18-25")
    assert tuple(s.segments) == LINKS


@pytest.mark.parametrize("name", ["trunk", "thigh", "shank"])
def test_table1_segments(name):
    """The paper's body (``body="paper"``) is Table 1; the default differs only in the trunk
    (next test)."""
    s = th.Subject(body="paper")
    m_frac, l_frac, r_frac = TABLE1[name]
    for link in [name] if name == "trunk" else [f"{name}_r", f"{name}_l"]:
        seg = s.segments[link]
        assert seg.mass == pytest.approx(m_frac * 70.0)
        assert seg.length == pytest.approx(l_frac * 1.7)
        assert seg.inertia == pytest.approx(seg.mass * (r_frac * seg.length) ** 2)
        d_from_distal = 0.626 if name == "trunk" else 0.567
        expected_com = 0.626 * seg.length if name == "trunk" else (1 - d_from_distal) * seg.length
        assert seg.com == pytest.approx(expected_com)


def test_default_trunk_is_winters_hat_on_its_own_segment():
    """Winter (2009) Table 4.1, HAT: mass 0.678 M, CoM 0.626 and radius of gyration 0.496 of the
    greater trochanter - glenohumeral segment, 0.818 H - 0.530 H (Fig. 4.1); legs as Table 1."""
    s = th.Subject.default()
    trunk = s.segments["trunk"]
    length = (0.818 - 0.530) * 1.7
    assert trunk.mass == pytest.approx(0.678 * 70.0)
    assert trunk.length == pytest.approx(length)
    assert trunk.com == pytest.approx(0.626 * length)
    assert trunk.inertia == pytest.approx(trunk.mass * (0.496 * length) ** 2)
    paper = th.Subject(body="paper")
    for link in s.segments:
        if link != "trunk":
            assert s.segments[link] == paper.segments[link]


def test_foot_split_preserves_the_whole_foot():
    s = th.Subject.default()
    foot, toe = s.segments["foot_r"], s.segments["toe_r"]
    m = 0.0145 * 70.0
    assert foot.mass + toe.mass == pytest.approx(m)
    assert toe.mass == pytest.approx(0.1 * m)
    lf = 0.158 * 1.7
    dims = s.foot
    # whole-foot CoM at half the foot length from the heel (Table 1: d_foot = 0.5 l_f)
    toe_com_x = dims.toe_forward + toe.com_local[0]
    com_x = (foot.mass * foot.com_local[0] + toe.mass * toe_com_x) / m
    assert com_x + dims.heel_back == pytest.approx(0.5 * lf)
    assert dims.heel_back + dims.toe_forward + dims.toe_length == pytest.approx(lf, rel=2e-3)
    assert s.total_mass == pytest.approx(70.0)


@pytest.mark.parametrize(
    ("kwargs", "match"),
    [
        ({"mass": 700.0}, "mass"),
        ({"height": 170.0}, "centimetres"),
        ({"height": math.nan}, "height"),
        ({"sex": "m"}, "sex"),
        ({"age_group": "30"}, "age_group"),
        ({"strength_scale": {"ankle_x": 1.0}}, "valid keys"),
        ({"foot": "big"}, "FootGeometry"),
    ],
)
def test_bad_inputs_are_explained(kwargs, match):
    with pytest.raises(th.ConfigError, match=match):
        th.Subject(**kwargs)


def test_foot_geometry_is_validated_and_overridable():
    with pytest.raises(th.ConfigError, match="toe_mass_fraction"):
        FootGeometry(toe_mass_fraction=0.7)
    s = th.Subject(foot=FootGeometry(toe_mass_fraction=0.15))
    assert s.segments["toe_r"].mass == pytest.approx(0.15 * 0.0145 * 70.0)


def test_strength_scale_reaches_the_strength_model():
    s = th.Subject(strength_scale={("ankle", "plantarflexion"): 1.2})
    assert s.strength.scale[("ankle", "plantarflexion")] == 1.2
    assert s.strength.scale[("knee", "extension")] == 1.0
    assert s.replace(mass=80.0).strength.scale[("ankle", "plantarflexion")] == 1.2
