"""The gait calibration (topp_human.subject.calibration): where it is computed, what it keeps."""

from __future__ import annotations

import csv
import math
from importlib import resources

import numpy as np
import pytest

import topp_human as th
from topp_human.subject.calibration import (
    CALIBRATIONS,
    calibrated,
    gait_calibration,
    normal_gait_kinetics,
    reference_calibration,
    trial_kinetics,
)
from topp_human.subject.strength import ACTION_KEYS, AGE_GROUPS, SEXES, Strength

G = 9.81


def _winter_raw():
    """The Winter (1991) normal-cadence file read here with the csv module (not through the
    library): percent of the cycle, ankle angle [rad] and ankle moment [N·m/kg, plantarflexor
    +], with the cycle duration [s]."""
    text = (
        resources.files("topp_human")
        .joinpath("data", "winter1991_normal_cadence_Winter_normal.csv")
        .read_text(encoding="utf-8-sig")
    )
    rows = list(csv.reader(text.splitlines()))
    duration = float(rows[1][2])
    head = next(i for i, r in enumerate(rows) if r and r[0].strip() == "sample")
    names = [c.strip() for c in rows[head]]
    data = np.array([[float(r[names.index(k)]) for k in ("%gait cycle", "ankle angle",
                                                         "ankle moment")]
                     for r in rows[head + 2:] if r and r[0].strip()])  # fmt: skip
    return data[:, 0], np.radians(data[:, 1]), data[:, 2], duration


def _plantarflexion_factor_by_hand(sex, age_group, mass, height):
    """The plantarflexion calibration factor from the raw samples and Eq. (14) written out:
    max over the cycle of (moment - passive) / (active capacity), velocities by central
    differences of the samples (periodic), Anderson's row read from the package CSV."""
    percent, theta, moment_pf, duration = _winter_raw()
    keep = percent < 100.0
    percent, theta, moment_pf = percent[keep], theta[keep], moment_pf[keep]
    dt = duration * (percent[1] - percent[0]) / 100.0
    thetadot = (np.roll(theta, -1) - np.roll(theta, 1)) / (2 * dt)
    text = resources.files("topp_human").joinpath("data", "anderson2007_table3_mean.csv")
    rows = list(csv.DictReader(text.read_text(encoding="utf-8").splitlines()))

    def row(action):
        (r,) = [r for r in rows if (r["joint"], r["action"], r["sex"], r["age_group"])
                == ("ankle", action, sex, age_group)]  # fmt: skip
        return {k: float(v) for k, v in r.items() if k[0] in "CBk"}

    pf, df = row("plantarflexion"), row("dorsiflexion")
    passive_df = df["B1"] * np.exp(df["k1"] * theta) + df["B2"] * np.exp(df["k2"] * theta)
    needed = moment_pf * mass + passive_df  # plantarflexor torque beyond the passive one
    omega = -thetadot  # plantarflexors shorten when the ankle plantarflexes
    a = 2 * pf["C4"] * pf["C5"]
    u = np.abs(omega)
    f = (a + (pf["C5"] - 3 * pf["C4"]) * u) / (a + (2 * pf["C5"] - 4 * pf["C4"]) * u)
    f = np.where(omega < 0, f * (1 + pf["C6"] * u), f)
    cosine = np.cos(pf["C2"] * (theta - pf["C3"]))
    capacity = pf["C1"] * mass * G * height * cosine * f
    return max(1.0, float(np.max(np.where(needed > 0, needed / capacity, 0.0))))


@pytest.mark.parametrize("sex", SEXES)
def test_young_plantarflexion_factor_against_a_hand_computation(sex):
    """Tolerance 3 %: the library maximises over an order-8 Fourier fit of the samples at 1000
    points with exact derivatives, the hand computation over the 50 raw samples with central
    differences; the two maxima differ by the interpolation between samples."""
    factors = gait_calibration(Strength.for_group(sex, "18-25", 70.0, 1.70), ("winter1991",))
    by_hand = _plantarflexion_factor_by_hand(sex, "18-25", 70.0, 1.70)
    assert factors[("ankle", "plantarflexion")] == pytest.approx(by_hand, rel=0.03)
    assert factors[("ankle", "plantarflexion")] > 1.3  # it does raise the plantarflexors


@pytest.mark.parametrize("sex", SEXES)
@pytest.mark.parametrize("age_group", AGE_GROUPS)
def test_gait_calibration_keeps_andersons_group_ratios(sex, age_group):
    """Default calibration: the young adults' factors on every group, so every peak torque of
    a group stands to the young adults' of its sex in Anderson's C1 ratio (to rounding)."""
    subject = th.Subject(mass=64.0, height=1.66, sex=sex, age_group=age_group)
    young = th.Subject(mass=64.0, height=1.66, sex=sex, age_group="18-25")
    assert subject.strength_calibration == "gait"
    assert dict(subject.strength.calibration) == dict(young.strength.calibration)
    for key in ACTION_KEYS:
        ratio = subject.strength.peak_isometric(*key) / young.strength.peak_isometric(*key)
        c1 = subject.strength.parameters[key].C1 / young.strength.parameters[key].C1
        assert ratio == pytest.approx(c1, rel=1e-12)
    # the group's own calibration ("group") is the previous behaviour: its own factors
    own = th.Subject(mass=64.0, height=1.66, sex=sex, age_group=age_group,
                     strength_calibration="group")  # fmt: skip
    assert dict(own.strength.calibration) == gait_calibration(
        Strength.for_group(sex, age_group, 64.0, 1.66)
    )


@pytest.mark.parametrize("sex", SEXES)
def test_calibrated_young_adults_admit_normal_walking(sex):
    """With the factors, each record's moments lie inside the limits at every sample (and
    without them the plantarflexors do not): Winter 1991 under both calibrations, the trial
    (with its toe) under the default one."""
    mass, height = 70.0, 1.70
    base = Strength.for_group(sex, "18-25", mass, height)
    for name, data in (("winter1991", normal_gait_kinetics()), ("trial", trial_kinetics())):
        for calibration in ("gait", name if name == "winter1991" else "gait"):
            cal = calibrated(Strength.for_group(sex, "18-25", mass, height), calibration)
            worst = {}
            for strength, key in ((base, "base"), (cal, "cal")):
                excess = -math.inf
                for joint in ("hip", "knee", "ankle", "toe"):
                    if joint not in data.moment or not np.any(np.isfinite(data.moment[joint])):
                        continue
                    ok = np.isfinite(data.moment[joint])
                    lo, hi = strength.limits(joint, data.angle[joint][ok], data.velocity[joint][ok])
                    tau = data.moment[joint][ok] * mass
                    excess = max(excess, float(np.max(lo - tau)), float(np.max(tau - hi)))
                worst[key] = excess
            assert worst["base"] > 1.0  # N·m: the published means miss push-off
            assert worst["cal"] <= 1e-9 * base.torque_unit  # and the calibrated limits admit it


def test_reference_calibration_is_the_young_adults_of_the_sex():
    s = Strength.for_group("female", ">65", 58.0, 1.58)
    young = Strength.for_group("female", "18-25", 58.0, 1.58)
    assert reference_calibration(s) == gait_calibration(young)
    assert CALIBRATIONS == ("gait", "winter1991", "group", "none")
    with pytest.raises(th.ConfigError, match="strength_calibration = 'own'"):
        th.Subject(strength_calibration="own")


def _trial_raw():
    """The shipped trial inverse dynamics read here with the csv module: phi, and per joint
    angle [rad], rate [rad/s], moment [N·m/kg] (nan where empty)."""
    text = (
        resources.files("topp_human")
        .joinpath("data", "winter2009_trial_inverse_dynamics.csv")
        .read_text(encoding="utf-8")
    )
    lines = [ln for ln in text.splitlines() if ln and not ln.startswith("#")]
    rows = list(csv.DictReader(lines))
    col = {k: np.array([float(r[k]) if r[k] else np.nan for r in rows]) for k in rows[0]}
    return col


def test_toe_factor_against_a_hand_computation():
    """The toe flexors' factor: max over the trial's samples of the flexor torque beyond the
    passive spring (-moment m - k theta... written out: -(tau + k theta)) over the active cap
    (0.20 N·m/kg x m), from the raw file and ToeLimits' documented law; exact up to the file's
    6 significant digits (tolerance 1e-5)."""
    col = _trial_raw()
    mass, k, cap = 70.0, 25.0, 0.20 * 70.0
    ok = np.isfinite(col["toe_Nm_kg"])
    tau = col["toe_Nm_kg"][ok] * mass
    theta = np.radians(col["toe_deg"][ok])
    by_hand = max(1.0, float(np.max(-(tau + k * theta))) / cap)
    factors = gait_calibration(Strength.for_group("male", "18-25", mass, 1.70))
    assert factors[("toe", "flexion")] == pytest.approx(by_hand, rel=1e-5)
    assert by_hand > 1.5  # the trial's push-off needs more than the measured isometric cap
    assert (
        gait_calibration(Strength.for_group("male", "18-25", mass, 1.70), ("winter1991",))[
            ("toe", "flexion")
        ]
        == 1.0
    )  # Winter 1991 has no toe moment


def test_calibrated_toe_capacity_is_the_bound():
    s = th.Subject()
    lo, hi = s.toe_limits.bounds(s.strength)
    assert -lo == pytest.approx(0.20 * 70.0 * s.strength.calibration[("toe", "flexion")])
    none = th.Subject(strength_calibration="none")
    assert none.toe_limits.bounds(none.strength) == (-14.0, 14.0)


def test_shipped_trial_kinetics_are_current():
    """The shipped table equals a fresh replay of the default path (tools/write_trial_kinetics),
    to the file's 6 significant digits; regenerate with ``python tools/write_trial_kinetics.py``
    after changing the body, the contacts or the path fit."""
    import importlib.util
    from pathlib import Path

    tool = Path(__file__).resolve().parents[1] / "tools" / "write_trial_kinetics.py"
    spec = importlib.util.spec_from_file_location("write_trial_kinetics", tool)
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    fresh = np.array(mod.trial_table(), dtype=float)
    col = _trial_raw()
    shipped = np.stack(list(col.values()), axis=1)
    assert fresh.shape == shipped.shape
    np.testing.assert_allclose(fresh, shipped, rtol=2e-5, atol=1e-4, equal_nan=True)
