"""The glossary names every constraint key a solve produces, and says what is physically so."""

from __future__ import annotations

import numpy as np
import pytest

import topp_human as th
from topp_human import glossary
from topp_human.constraints import PassiveAnkle, PoweredAnkle

FAST = dict(step_length=0.6, n_grid=120, explain=False)


@pytest.fixture(scope="module")
def solves():
    return {
        "default": th.solve(n_grid=100),
        "flat toe": th.solve(rear_toe="flat", n_grid=100),
        "powered ankle": th.solve(
            th.Subject(prosthesis=PoweredAnkle("r", 150.0, 60.0, power=150.0)),
            stride=False,
            **FAST,
        ),  # fmt: skip
        "passive ankle, relaxed contacts": th.solve(
            th.Subject(prosthesis=PassiveAnkle("r", 140.0)),
            **dict(FAST, zmp=False, friction=None, toe="locked", periodic=False, stride=False),
        ),
        "intact stride": th.solve(stride=True, **FAST),
        # the paper's point contacts (and the previous calibration): two points per body
        "point contacts": th.solve(
            th.Subject(
                foot=th.subject.FootGeometry(heel_depth=0, ball_depth=0),
                strength_calibration="winter1991",
            ),
            n_grid=100,
        ),  # fmt: skip
    }


def test_every_key_a_solve_produces_has_an_entry(solves):
    """Every row of every stage (binding or not) and every key of result.active is in KEYS and
    has a phrase that is not the key itself."""
    for case, result in solves.items():
        stages = result._ctx["stages"]
        rows = {n for names in stages.names for n in names}
        active = {k for a in result.active for k in a}
        assert active <= rows, case
        for key in rows:
            assert key in glossary.KEYS, (case, key)
            assert glossary.is_known(key), (case, key)
            assert glossary.describe(key) != key
            assert glossary.label(key).endswith(f"({key})")
    families = {k.split(":")[0] for r in solves.values() for a in r.active for k in a}
    assert {"torque", "zmp", "friction", "prosthesis", "normal"} <= families


def test_an_unknown_key_is_returned_as_it_is():
    assert glossary.describe("torque:elbow_r:max") == "torque:elbow_r:max"
    assert not glossary.is_known("zmp:nose_r")


def test_torque_phrases_follow_the_sign_convention(solves):
    """'max' is the flexion (dorsiflexion) capacity and 'min' the extension (plantarflexion):
    the ankle's Anderson minimum is negative and larger in magnitude (plantarflexors: C1 0.095
    against 0.033), the knee's minimum is the extensors' (negative)."""
    assert glossary.describe("torque:ankle_r:min") == "stance ankle, plantarflexion"
    assert glossary.label("torque:ankle_r:min") == (
        "stance ankle, plantarflexion (torque:ankle_r:min)"
    )
    assert glossary.describe("torque:hip_l:max") == "rear/swing hip, flexion"
    assert glossary.describe("torque:knee_r:min", stride=True) == "right knee, extension"
    lim = solves["default"].torque_limits["ankle_r"]
    assert np.all(lim[:, 0] < 0.0) and np.all(lim[:, 1] > 0.0)
    assert np.median(-lim[:, 0] / lim[:, 1]) > 2.0


@pytest.mark.parametrize("case", ["point contacts", "default"])
def test_the_zmp_phrase_says_where_the_zmp_is(solves, case):
    """zmp:<point> binding means that point's normal force is zero, so the ZMP is at the
    support's other edge: with point contacts at the stance toe joint when the toe tip is
    unloaded in SSP_FR. The default stance ball carries a sole patch (hind_r to toe_r) as well:
    there the ZMP is on what is left of the support, between the patch's back edge and the toe
    joint (at the toe joint's edge of it or behind)."""
    result = solves[case]
    assert "other edge" in glossary.describe("zmp:tip_r")
    start = next(a for n, a, _ in result.phases if n == "SSP_FR")
    # the points' own forces: not next to a switch, where s̈ (so the forces) may jump and a
    # row binds with the stage before's forces (plots.saturated_mask)
    jumps = np.array([b for _, _, b in result.phases] + list(result.switch_points))
    ds = float(np.max(np.diff(result.s)))
    idx = [
        i for i, a in enumerate(result.active)
        if "zmp:tip_r" in a and result.s[i] > start
        and np.min(np.abs(jumps - result.s[i])) > 1.5 * ds
    ]  # fmt: skip
    assert len(idx) > 5
    idx = np.array(idx)
    np.testing.assert_allclose(result.contact_forces["tip_r"][idx, 1], 0.0, atol=1e-6 * 700)
    toe = result.landmarks["toe_r"][idx, 0]
    if case == "point contacts":
        np.testing.assert_allclose(result.zmp[idx], toe, atol=1e-6)
    else:
        hind = result.landmarks["hind_r"][idx, 0]
        assert np.all(hind < toe)
        assert np.all((result.zmp[idx] >= hind - 1e-6) & (result.zmp[idx] <= toe + 1e-6))


def test_the_friction_phrase_has_the_right_sign(solves):
    """friction:<body>:- binding: the horizontal force on the body is -mu times the body's
    normal force (braking, the foot would slip forward); '+': +mu (pushing forward). Checked
    at every binding point where the body carries load (over 1 % of body weight; with no load
    both rows bind at zero) whose forces are the point's own: not next to a switch or a phase
    boundary, where s̈ (so the forces) may jump and a row binds with the stage before's forces
    (as in the ZMP test above; with the sole patches a '+' row binds at s = 0.060, where s̈
    jumps next to the switch at 0.070, with the stage before's forces only)."""
    assert "braking" in glossary.describe("friction:toe_l:-")
    assert "pushing" in glossary.describe("friction:toe_l:+")
    checked = {"+": 0, "-": 0}
    for result in (solves["default"], solves["flat toe"]):
        mu = result.settings["friction"]
        weight = 9.81 * sum(link["mass"] for link in result.links.values())
        jumps = np.array([b for _, _, b in result.phases] + list(result.switch_points))
        ds = float(np.max(np.diff(result.s)))
        f = result.contact_forces
        for key in {k for a in result.active for k in a if k.startswith("friction:")}:
            _, body, sign = key.split(":")
            side = body[-1]
            # the body's points with its sole patch's edges (contact.support_groups)
            points = ("toe", "hind", "toepad", "tip") if body.startswith("toe") else (
                "heel", "fore", "hind", "toe")  # fmt: skip
            pts = [f"{p}_{side}" for p in points]
            for i, a in enumerate(result.active):
                if key not in a or np.min(np.abs(jumps - result.s[i])) <= 1.5 * ds:
                    continue
                fx = sum(f[p][i, 0] for p in pts)
                fz = sum(f[p][i, 1] for p in pts)
                if fz < 0.01 * weight:
                    continue
                assert fx == pytest.approx((1.0 if sign == "+" else -1.0) * mu * fz,
                                           abs=1e-5 * weight), (key, result.s[i])  # fmt: skip
                checked[sign] += 1
    # with the sole patches both bind under load (the '+' rows in double support: the front
    # heel and the rear toe link push forward; 14 checked points on the default step)
    assert checked["-"] > 5 and checked["+"] > 5, checked
    # and the meaning from the row itself: the coefficient of the body's horizontal force is
    # +1 in '+' (F_x - mu sum F_z <= 0), -1 in '-'
    from topp_human.constraints import ContactConditions

    dyn = solves["default"]._ctx["stages"].phases[0].dyn
    rows = ContactConditions(0.67).rows(dyn)
    offset = dyn.B.shape[1] + dyn.L.shape[1]
    for sign in "+-":
        j = rows.names.index(f"friction:toe_l:{sign}")
        k = [c for c, (p, axis) in enumerate(dyn.spec.contacts) if axis == "x" and p[-1] == "l"]
        assert len(k) == 1
        assert rows.Cw[0, j, offset + k[0]] == (1.0 if sign == "+" else -1.0)


def test_the_docs_page_is_generated_from_the_module():
    table = glossary.markdown_table()
    assert all(f"`{k}`" in table for k in glossary.KEYS)
    assert table.count("\n") == len(glossary.KEYS) + 1
    fam = glossary.families_table()
    assert all(f"| {f} |" in fam for f in glossary.FAMILIES)
    # no pipe inside a cell: every row has its columns' separators only
    assert all(line.count("|") == 3 for line in table.splitlines())
    assert all(line.count("|") == 4 for line in fam.splitlines())
