"""The solve options of the ablations, and topp_human.studies.

Oracles:

* Dropping a family of rows (friction, the per-point normal-force rows, the toe-torque box) can
  only enlarge the feasible set of every stage LP, so the optimal periodic step can only be as
  fast or faster. This is a theorem for the convex (isometric, constant-limit) problem; with the
  Anderson limits the solve is a fixed point over linearised limits, and it is checked on the
  default subject at D_s = 0.55 m.
* Scaling one joint's strength up widens that joint's torque box (the active torque of both
  directions grows; the passive torque does not change), so the step cannot get slower.
* ``velocity_dependent=False`` is *not* a relaxation: Anderson's concentric factor is below 1
  (less torque when the muscle shortens) but the eccentric one is above 1 for most rows at
  moderate lengthening speeds (more torque). At D_s = 0.55 m the velocity-dependent optimum
  uses 10 N·m more stance-ankle dorsiflexor torque than the static box allows (eccentric,
  early DSP), so no inclusion holds. What is exact: the static limits equal the isometric
  Anderson curves at the solution's joint angles, and no fixed point is needed (1 iteration).
  The speed ordering static >= velocity-dependent is a regression check of this case (push-off
  is concentric), not a theorem.
"""

import csv
import sys

import numpy as np
import pytest

import topp_human as th
from topp_human import studies

SMALL = {"n_grid": 60}  # the default subject at the pattern's own step length
REL = 1e-6
#: Stages of the solves at D_s = 0.55 m: at 100 the static, isometric and constant limits'
#: solutions fail the re-check between grid points on the default model (the sole patches'
#: push-off: contact 6.0 % > 5 %), at 120 they pass.
N_GRID = 120
#: The previous default model: point contacts and Winter's 1991 calibration.
POINT_WINTER = th.Subject(
    foot=th.subject.FootGeometry(heel_depth=0, ball_depth=0), strength_calibration="winter1991"
)


@pytest.fixture(scope="module")
def baseline():
    return th.solve(step_length=0.55, n_grid=N_GRID)


@pytest.fixture(scope="module")
def isometric_120():
    return th.solve(step_length=0.55, n_grid=120, torque_limits="isometric")


@pytest.fixture(scope="module")
def ablation_table():
    # explain=False: no strength/friction search for the infeasible variants (time)
    return studies.ablation(
        step_length=0.55, n_grid=N_GRID, explain=False, n_jobs=2, progress=False
    )


@pytest.fixture(scope="module")
def strength_serial():
    return studies.strength(**SMALL, n_jobs=1, progress=False)


# ---------------------------------------------------------------------------------------------
# solve options
# ---------------------------------------------------------------------------------------------


def test_no_friction_allows_more_friction_and_is_not_slower(baseline, ablation_table):
    from topp_human.plots import friction_ratio

    res = th.solve(step_length=0.55, n_grid=N_GRID, friction=None)
    assert res.settings["friction"] is None
    assert res.average_speed >= baseline.average_speed * (1 - REL)
    # the default solution is held at mu = 0.67 by its friction rows; without them the rear foot
    # pushes with more tangential than normal force
    assert np.nanmax(friction_ratio(baseline)["l"]) <= 0.67 * (1 + 1e-6)
    assert np.nanmax(friction_ratio(res)["l"]) > 0.67
    names = {n for rows in res.active for n in rows}
    assert not any(n.startswith("friction:") for n in names)
    # the re-check checks what was imposed: no friction violation reported
    assert res.verify()["contact_grid"] < 1e-6
    row = ablation_table.records[1]
    assert row["variant"] == "no friction"
    assert row["speed [m/s]"] == pytest.approx(res.average_speed, rel=1e-9)


def test_no_zmp_keeps_feet_pressed_and_is_not_slower(baseline):
    res = th.solve(step_length=0.55, n_grid=N_GRID, zmp=False)
    assert res.settings["zmp"] is False
    assert res.average_speed >= baseline.average_speed * (1 - REL)
    f = res.contact_forces
    weight = th.Subject.default().mass * 9.81
    for side in ("r", "l"):  # every contact point of the foot (the sole patches' edges too)
        total = sum(v[:, 1] for p, v in f.items() if p.endswith(f"_{side}"))
        assert total.min() >= -1e-6 * weight  # never pulled up
    # ... while single contact points do pull (the centre of pressure leaves the support)
    assert min(v[:, 1].min() for v in f.values()) < -0.01 * weight
    names = {n for rows in res.active for n in rows}
    assert not any(n.startswith("zmp:") for n in names)


def test_static_limits_are_the_isometric_curves(baseline):
    res = th.solve(step_length=0.55, n_grid=N_GRID, velocity_dependent=False)
    assert res.iterations == 1
    assert res.settings["velocity_dependent"] is False
    strength = th.Subject.default().strength
    for joint in ("hip_r", "knee_l", "ankle_r", "ankle_l"):
        lo, hi = strength.isometric_limits(joint.split("_")[0], res.joint_angles[joint])
        np.testing.assert_allclose(res.torque_limits[joint], np.stack([lo, hi], 1), rtol=1e-12)
    # regression (not a theorem, see the module docstring)
    assert res.average_speed >= baseline.average_speed


def test_toe_locked_and_free(baseline, ablation_table):
    locked = th.solve(step_length=0.55, n_grid=N_GRID, toe="locked")
    assert locked.average_speed >= baseline.average_speed * (1 - REL)
    assert np.all(np.isinf(locked.torque_limits["toe_r"]))
    assert not any(n.startswith("torque:toe") for rows in locked.active for n in rows)
    free = next(r for r in ablation_table.records if r["variant"] == "toe free")
    if free["status"] == "infeasible":  # a passive toe pins the centre of pressure to the MTP
        assert free["phase"] in ("DSP", "SSP_FR")
        assert "toe" in free["binding"]
    else:  # at D_s = 0.55 m a step exists with a passive toe
        res = th.solve(step_length=0.55, n_grid=N_GRID, toe="free")
        for joint in ("toe_r", "toe_l"):
            assert np.nanmax(np.abs(res.torques[joint])) < 1e-6


@pytest.mark.parametrize(
    "change", [{"friction": None}, {"zmp": False}, {"toe": "locked"}, {"friction": 3.0}]
)
def test_relaxing_the_convex_problem_is_monotone(change, isometric_120):
    # n_grid = 120: at 60 (80 on the default model) the relaxed solutions fail their re-check
    relaxed = th.solve(step_length=0.55, n_grid=120, torque_limits="isometric", **change)
    base = isometric_120
    assert relaxed.average_speed >= base.average_speed * (1 - REL)


@pytest.mark.parametrize(
    ("option", "value", "words"),
    [
        ("zmp", "no", ["zmp", "'no'", "True"]),
        ("velocity_dependent", 1, ["velocity_dependent", "1", "False"]),
        ("toe", "rigid", ["toe", "'rigid'", "locked", "free"]),
        ("friction", -1.0, ["friction", "-1.0", "None"]),
    ],
)
def test_bad_options_name_argument_value_and_choices(option, value, words):
    with pytest.raises(th.ConfigError) as info:
        th.solve(**SMALL, **{option: value})
    for w in words:
        assert w in str(info.value)


# ---------------------------------------------------------------------------------------------
# studies
# ---------------------------------------------------------------------------------------------


def test_strength_parallel_equals_serial(strength_serial):
    parallel = studies.strength(**SMALL, joints=("knee", "ankle"), n_jobs=2, progress=False)
    serial = strength_serial.records
    assert parallel.records == [serial[0], serial[2], serial[3]]
    assert parallel.columns == strength_serial.columns


def test_stronger_joints_are_never_slower(strength_serial):
    recs = strength_serial.records
    assert [r["joint"] for r in recs] == ["-", "hip", "knee", "ankle", "toe"]
    assert all(r["status"] == "ok" for r in recs)
    base = recs[0]["speed [m/s]"]
    for r in recs[1:]:
        assert r["speed [m/s]"] >= base * (1 - REL), r
        assert r["change [%]"] == pytest.approx(100 * (r["speed [m/s]"] / base - 1))
    # on the default model (sole patches, the trial's calibration) the hip buys the most speed
    # (measured, x1.2: hip +5.3 %, ankle +0.18 %, toe +0.04 %, knee 0): the swing hip flexors
    # hold ṡ on the maximum velocity curve early in SSP_FF (tests/test_sensitivity.py). The
    # paper's conclusion, the ankle, held with point contacts and "winter1991": see below
    assert max(recs[1:], key=lambda r: r["speed [m/s]"])["joint"] == "hip"


def test_the_ankle_buys_the_most_speed_on_the_previous_model():
    """The paper's conclusion on the previous default (point contacts, "winter1991"), where the
    push-off's plantarflexors bind."""
    recs = studies.strength(POINT_WINTER, **SMALL, n_jobs=1, progress=False).records
    assert all(r["status"] == "ok" for r in recs)
    assert max(recs[1:], key=lambda r: r["speed [m/s]"])["joint"] == "ankle"


def test_ablation_rows(ablation_table, baseline):
    recs = ablation_table.records
    assert [r["variant"] for r in recs] == [
        v[0] for v in studies.ABLATIONS + studies.SUBJECT_ABLATIONS
    ]
    speed = {r["variant"]: r["speed [m/s]"] for r in recs}
    assert speed["baseline"] == pytest.approx(baseline.average_speed, rel=1e-9)
    for relaxed in (
        "no friction",
        "no ZMP",
        "no friction, no ZMP",
        "toe locked",
        "constant limits",
    ):
        assert speed[relaxed] >= speed["baseline"] * (1 - REL)
    assert speed["no friction, no ZMP"] >= max(speed["no friction"], speed["no ZMP"]) * (1 - REL)
    # the gait calibration only raises Anderson's limits: their means are a restriction of it
    means = speed["Anderson's means"]
    assert means is None or means <= speed["baseline"] * (1 + REL)
    for r in recs:  # every variant has a speed or a reason
        if r["speed [m/s]"] is None:
            assert r["status"] != "ok" and r["reason"]
            if r["status"] == "infeasible":
                assert r["phase"] in ("DSP", "SSP_FF", "SSP_FR") and 0 <= r["s [-]"] <= 1
                assert r["binding"]
        else:
            assert r["status"] == "ok" and r["step time [s]"] > 0


def test_groups_lists_all_six():
    table = studies.groups(**SMALL, torque_limits="isometric", n_jobs=2, progress=False)
    pairs = [(r["sex"], r["age group"]) for r in table.records]
    assert pairs == [(s, a) for s in ("male", "female") for a in ("18-25", "55-65", ">65")]
    for r in table.records:
        assert r["speed [m/s]"] is not None or (r["status"] != "ok" and r["reason"])
    assert table.records[0]["change [%]"] == 0.0


def test_friction_and_step_length_studies():
    fr = studies.friction(
        values=(0.3, None), **SMALL, torque_limits="isometric", n_jobs=1, progress=False
    )
    assert [r["friction [-]"] for r in fr.records] == [0.3, None]
    a, b = (r["speed [m/s]"] for r in fr.records)
    assert a is None or b >= a * (1 - REL)
    sl = studies.step_length(  # 120 stages: at 60 the re-check fails at 0.55 m (sole patches)
        values=(0.55,), n_grid=120, torque_limits="isometric", n_jobs=1, progress=False
    )
    assert [r["step length [m]"] for r in sl.records] == [0.55]
    assert sl.records[0]["relative [-]"] == pytest.approx(0.55 / 0.703, rel=1e-2)
    assert sl.records[0]["status"] == "ok"
    with pytest.raises(th.ConfigError, match="friction"):
        studies.friction(friction=0.5)
    with pytest.raises(th.ConfigError, match="step_length"):
        studies.step_length(step_length=0.5)


def test_progress_bar(capsys, monkeypatch):
    pytest.importorskip("tqdm")
    opts = dict(SMALL, torque_limits="isometric", values=(None,), n_jobs=1)
    table = studies.friction(**opts, progress=True)
    err = capsys.readouterr().err
    assert "friction" in err and "1/1" in err
    assert len(table.records) == 1
    # no tqdm: no bar and no error
    monkeypatch.setitem(sys.modules, "tqdm.auto", None)
    studies.friction(**opts, progress=True)
    assert "1/1" not in capsys.readouterr().err


def test_table_outputs(strength_serial, tmp_path, monkeypatch):
    table = strength_serial
    text = table.to_text()
    assert text.splitlines()[0] == "strength"
    assert "speed [m/s]" in text and "ankle" in text
    path = table.to_csv(tmp_path / "strength.csv")
    with path.open() as fh:
        rows = list(csv.reader(fh))
    assert tuple(rows[0]) == table.columns
    assert float(rows[1][table.columns.index("speed [m/s]")]) == pytest.approx(
        table.records[0]["speed [m/s]"]
    )
    import pandas as pd  # in the dev extra: the test must not vanish without it

    df = table.to_dataframe()
    assert isinstance(df, pd.DataFrame) and list(df.columns) == list(table.columns)
    assert df["speed [m/s]"].tolist() == [r["speed [m/s]"] for r in table.records]
    monkeypatch.setitem(sys.modules, "pandas", None)
    with pytest.raises(th.ConfigError, match="pandas"):
        table.to_dataframe()


def test_registry_and_bad_arguments():
    assert set(studies.STUDIES) == {
        "ablation", "strength", "friction", "step_length", "groups", "prosthesis",
    }  # fmt: skip
    with pytest.raises(th.ConfigError, match="n_gird"):
        studies.ablation(n_gird=60)
    with pytest.raises(th.ConfigError, match="n_jobs"):
        studies.strength(**SMALL, n_jobs=0)
    with pytest.raises(th.ConfigError, match="joints"):
        studies.strength(**SMALL, joints=("elbow",))


@pytest.mark.parametrize(
    "n_grid",
    [
        160,
        pytest.param(
            "default 160",
            marks=pytest.mark.xfail(
                strict=True,
                reason="known, on the default model (sole patches): with friction=None and "
                "zmp=False the redundant force component of SSP_FR is unbounded (TOPP-RA's stage "
                "LPs put it at their 1e7 box) and TOPP-RA's step is 2.1e-3 *faster* than the "
                "SOCP's optimum of the same rows, on 120 to 320 stages alike; its profile, with "
                "s-ddot taken from its ṡ², violates the rows by up to 9e-7 (scaled) where the "
                "SOCP's is strictly feasible (measured; zmp=False alone: 4e-4). A conditioning "
                "problem of the relaxed rows, left to the lead",
            ),
        ),
        pytest.param(
            100,
            marks=pytest.mark.xfail(
                strict=True,
                reason="known: on the dynamically consistent path with these switches TOPP-RA's "
                "step is 4.2e-4 (100 stages) and 6.6e-4 (120) slower than the SOCP's optimum of "
                "the same rows (they agree to 1e-8 from 160 stages): TOPP-RA's periodic search "
                "takes the highest periodic start (s-dot(0) = 3.8037 /s) and the greedy profile "
                "from it, while the SOCP's optimum starts lower (3.8014 /s) and is faster in "
                "SSP_FR (by 0.0067 /s at s = 0.76): on this grid the discrete profiles are not "
                "closed under the pointwise maximum",
            ),
        ),
    ],
)
def test_both_engines_agree_with_every_switch(n_grid):
    """The SOCP engine shares only the stage rows: the switches change the rows, not a pass.
    On the previous default model (point contacts, "winter1991"), where the numbers of the
    100-stage case were measured; "default 160" is the default model on 160 stages."""
    subject = POINT_WINTER
    if n_grid == "default 160":
        subject, n_grid = th.Subject(), 160
    opts = dict(step_length=0.55, n_grid=n_grid, friction=None, zmp=False, toe="locked")
    opts["velocity_dependent"] = False
    opts["grid_tolerance"] = None
    a = th.solve(subject, **opts)
    b = th.solve(subject, **opts, engine="socp")
    assert abs(a.step_time - b.step_time) <= 1e-5 * a.step_time
    assert dict(a.settings) | {"engine": "socp"} == dict(b.settings)
