"""Every subject drawn within the model's tested ranges either walks or gets a proof that names
a phase, a position on the path and the binding rows (issue 18)."""

from __future__ import annotations

import math

from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

import topp_human as th
from topp_human.subject.strength import AGE_GROUPS, SEXES
from topp_human.subject.subject import TESTED_BMI_RANGE, TESTED_HEIGHT_RANGE, TESTED_MASS_RANGE

PHASES = ("DSP", "SSP_FF", "SSP_FR")


@st.composite
def subjects(draw):
    height = draw(st.floats(*TESTED_HEIGHT_RANGE))
    lo = max(TESTED_MASS_RANGE[0], TESTED_BMI_RANGE[0] * height**2)
    hi = min(TESTED_MASS_RANGE[1], TESTED_BMI_RANGE[1] * height**2)
    mass = draw(st.floats(lo, hi))
    return th.Subject(
        mass=mass, height=height, sex=draw(st.sampled_from(SEXES)),
        age_group=draw(st.sampled_from(AGE_GROUPS)),
    )  # fmt: skip


@given(subject=subjects(), friction=st.floats(0.35, 1.1))
@settings(max_examples=4, deadline=None, suppress_health_check=[HealthCheck.too_slow])
def test_walks_or_gets_a_located_proof(subject, friction):
    try:
        result = th.solve(subject, friction=friction, n_grid=100, grid_tolerance=None)
    except th.InfeasibleError as err:
        assert err.phase in PHASES, str(err)
        assert err.s is not None and 0.0 <= err.s <= 1.0, str(err)
        assert len(err.binding) >= 1 and all(isinstance(b, str) for b in err.binding)
        assert isinstance(err.proven, bool)
        # the message carries the same facts for the reader
        assert err.phase in str(err) or f"{err.s:.4f}" in str(err)
        return
    assert math.isfinite(result.average_speed) and result.average_speed > 0.0
    # the solver's own acceptance: 1e-6 on the grid, 5 % between grid points (engine.py)
    report = result.verify()
    on_grid = {k: v for k, v in report.items() if k.endswith("_grid")}
    between = {k: v for k, v in report.items() if not k.endswith("_grid")}
    assert max(on_grid.values()) <= 1e-6, report
    assert max(between.values()) <= 0.05, report


def _eight_subjects():
    """Issue 18's eight random subjects, seeded: every Anderson group once, then two more;
    mass 45-110 kg, height 1.50-1.95 m, friction 0.35-1.1 (the issue's ranges)."""
    import numpy as np

    rng = np.random.default_rng(2026)
    groups = [(s, a) for s in SEXES for a in AGE_GROUPS]
    out = []
    for i in range(8):
        sex, age = groups[i] if i < 6 else groups[int(rng.integers(6))]
        mass, height = float(rng.uniform(45, 110)), float(rng.uniform(1.50, 1.95))
        friction = float(rng.uniform(0.35, 1.1))
        out.append((th.Subject(sex=sex, age_group=age, mass=mass, height=height), friction))
    return out


def test_eight_random_subjects_walk():
    """Every one of the eight has a step at its own pattern step length (on the landed version
    before the sole patch and the trial's calibration only the young men had one), and it is
    slower than 12 km/h (a walk, not a run: the path is a walking pattern)."""
    for subject, friction in _eight_subjects():
        result = th.solve(subject, friction=friction, n_grid=100, grid_tolerance=None)
        assert 0.5 < 3.6 * result.average_speed < 12.0, (subject, friction)


def test_every_group_walks_at_its_height_scaled_step_length():
    """The six Anderson groups (men 70 kg, 1.70 m; women 60 kg, 1.65 m, as docs/groups.md) at
    the pattern's step length on their own bodies; and the speed falls with age in each sex."""
    for sex, mass, height in (("male", 70.0, 1.70), ("female", 60.0, 1.65)):
        speeds = []
        for age in AGE_GROUPS:
            subject = th.Subject(sex=sex, age_group=age, mass=mass, height=height)
            speeds.append(th.solve(subject, n_grid=100, grid_tolerance=None).average_speed)
        assert speeds[0] > speeds[1] > speeds[2], (sex, speeds)
