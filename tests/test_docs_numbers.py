"""Numbers the docs quote are the tool's: each is found on its page and recomputed fresh.

Every entry of :data:`FIGURES` is (page, quoted text, the function that recomputes the number,
tolerance). The quoted text holds the number in braces, ``"walks at {3.659} km/h"``: the page
must contain the text (braces removed, whitespace and Markdown emphasis collapsed), and a fresh
computation must agree with the number to within the tolerance, by default half a unit of its
last digit (the rounding of the page) plus 1e-9. Figures quoted as "no step, proven" are
checked by the solve raising a proven InfeasibleError at the quoted s.

Numbers a page prints from code blocks (``exec="on"``, run when the site is built) need no
entry: they cannot go stale. The entries here cover the headline numbers of the README,
``docs/quickstart.md``, ``docs/replay.md``, the head table of ``docs/reproduction.md``,
``docs/groups.md`` and the population tutorial's male 55-65 row. (``docs/validation.md``'s
table is printed from its stored predictions, ``benchmarks/validation.py --load``; a fresh
search takes minutes per group.)
Every solve is cached (one per configuration); the whole module took 6 min on this shared
2-core machine while other jobs ran (2026-12-23); ``-m "not slow"`` leaves out the
infeasibility proofs, the other groups and the population row.
"""

from __future__ import annotations

import functools
import re
from dataclasses import dataclass
from pathlib import Path

import pytest

import topp_human as th

ROOT = Path(__file__).resolve().parents[1]


@functools.cache
def _page(name: str) -> str:
    text = (ROOT / name).read_text(encoding="utf-8")
    text = text.replace("**", "").replace("*", "")
    return " ".join(text.split())


#: ``foot="point"``: the paper's point contacts (no loaded sole patch).
POINT_FOOT = th.FootGeometry(heel_depth=0.0, ball_depth=0.0)


@functools.cache
def _solve(sex="male", age="18-25", calibration="gait", body=None, foot=None, size=None, **kw):
    sub = {"sex": sex, "age_group": age, "strength_calibration": calibration}
    if size is not None:
        sub["mass"], sub["height"] = size
    if body is not None:
        sub["body"] = body
    if foot == "point":
        sub["foot"] = POINT_FOOT
    try:
        return th.solve(th.Subject(**sub), **kw)
    except th.InfeasibleError as err:
        return err


def kmh(**kw) -> float:
    res = _solve(**kw)
    assert not isinstance(res, Exception), f"no step for {kw}: {res}"
    return 3.6 * res.average_speed


def default():
    return _solve()


def group_kmh(sex, age, calibration="gait", **kw):
    """A speed of docs/groups.md: the group at its page's body size, 100 stages, no grid
    refinement (benchmarks/groups_table.py)."""
    return kmh(sex=sex, age=age, calibration=calibration, size=SIZES[sex], n_grid=100,
               explain=False, grid_tolerance=None, **kw)  # fmt: skip


@dataclass(frozen=True)
class Figure:
    page: str
    quoted: str
    compute: object
    tol: float | None = None
    slow: bool = False

    @property
    def text(self) -> str:
        return " ".join(self.quoted.replace("{", "").replace("}", "").split())

    @property
    def number(self) -> str:
        return re.search(r"\{([^}]*)\}", self.quoted).group(1)

    def tolerance(self) -> float:
        if self.tol is not None:
            return self.tol
        digits = self.number.partition(".")[2]
        return 0.5 * 10.0 ** -len(digits) + 1e-9


@dataclass(frozen=True)
class NoStep:
    """A page's "no step, proven: PHASE, s = S" for a configuration."""

    page: str
    quoted: str
    config: dict
    phase: str
    s: float
    slow: bool = True

    @property
    def text(self) -> str:
        return " ".join(self.quoted.split())


def _replay_speed():
    path = default().path
    return 3.6 * th.replay(path, subject=default().subject, n=101).average_speed


def _replay_metric(key):
    res = default()
    return th.replay(res.path, subject=res.subject).metrics()[key]  # `topp-human replay`'s


def _share(name):
    return 100 * default().step_saturation()[name]


def _phase_bound(k):
    return default().phases[k][2]


def _slowest():
    import numpy as np

    res = default()
    i = int(np.argmin(res.sdot))
    return float(res.sdot[i]), float(res.s[i])


@functools.cache
def _min_scale(calibration="gait", age="18-25", **kw):
    sub = th.Subject(sex="male", age_group=age, strength_calibration=calibration)
    return th.minimum_strength_scale(sub, **kw)


@functools.cache
def _population_row(sex, age):
    """The tutorial's population run (seed 0, 10 people, 0.6 m), one group: a person is the
    same whatever the other groups (its own random stream)."""
    from topp_human import studies

    table = studies.population(sex, age, n=10, step_length=0.6, n_workers=1, progress=False)
    return table.group_summary().records[0]


@functools.cache
def _own_calibration_failures():
    """(people, largest factor) of 40 drawn people per group whose own gait calibration
    (population's ``calibration="own"``) cannot be built (a factor above Strength's range)."""
    import re as _re

    from topp_human import population as P
    from topp_human.errors import ConfigError

    failed, largest = 0, 0.0
    for sex in ("male", "female"):
        for age in ("18-25", "55-65", ">65"):
            for i in range(40):
                try:
                    P.person_strength(sex, age, P.draw(sex, age, i), calibration="own")
                except ConfigError as exc:
                    failed += 1
                    factor = float(_re.search(r"factor of ([0-9.e+]+)", str(exc)).group(1))
                    largest = max(largest, factor)
    return failed, largest


def _doubling_change():
    """The relative change of the speed [%] from 100 to 200 stages (the grid check's solve)."""
    (n1, v1), (n2, v2) = _solve(n_grid=100).grid_speeds[:2]
    assert n2 >= 2 * n1  # the check grid: 2m + 1 stages per phase of m
    return 100 * abs(v2 - v1) / v1


#: docs/groups.md's body sizes (benchmarks/groups_table.py).
SIZES = {"male": (70.0, 1.70), "female": (60.0, 1.65)}


def _calibration(sex, age, row=("ankle", "plantarflexion"), calibration="gait"):
    mass, height = SIZES[sex]
    sub = th.Subject(mass=mass, height=height, sex=sex, age_group=age,
                     strength_calibration=calibration)  # fmt: skip
    return sub.strength.calibration[row]


def _replay_violation():
    """The recorded walk replayed on the default model: its largest relative violation."""
    res = default()
    return th.replay(res.path, subject=res.subject).metrics()["worst_violation"]


FLAT = {"rear_toe": "flat"}
STATIC = {"velocity_dependent": False}
ISO = {"torque_limits": "isometric"}
CONST = {"torque_limits": "constant"}

FIGURES = [
    # README
    Figure("README.md", "the pattern's own step length {0.706} m",
           lambda: default().path.step_length),
    Figure("README.md", "speed ({6.61} km/h ± its grid error)", lambda: kmh()),
    Figure("README.md", "constant isometric limits {8.17} against the paper's 5.47 km/h",
           lambda: kmh(**ISO)),
    Figure("README.md", "the recorded walk itself ({5.15} km/h)", _replay_speed),
    Figure("README.md", "The default subject walks at {6.609} km/h", lambda: kmh()),
    Figure("README.md", "grid error estimated at {0.038} %", lambda: 100 * default().grid_error),
    Figure("README.md", "the previous default) it is {3.661} km/h",
           lambda: kmh(calibration="winter1991", foot="point")),
    Figure("README.md", "its ground reaction is within {0.016} BW (horizontal)",
           lambda: _replay_metric("grf_x_rms")),
    Figure("README.md", "and {0.058} BW (vertical) RMS of the trial's",
           lambda: _replay_metric("grf_z_rms")),
    Figure("README.md", "the joint moments are within {0.26} N·m/kg RMS",
           lambda: max(_replay_metric(f"moment_rms_{j}") for j in ("hip", "knee", "ankle"))),
    Figure("README.md", "(its replay's largest relative violation is {2e-15})",
           _replay_violation, tol=1e-12),
    Figure("README.md", '`path_fit="kinematic"` ({5.75} km/h)',
           lambda: kmh(path_fit="kinematic")),
    Figure("README.md", "with the kinematic path: {5.505} km/h",
           lambda: kmh(body="paper", path_fit="kinematic")),
    Figure("README.md", "paper's point contacts ({5.92} km/h with the gait calibration)",
           lambda: kmh(foot="point")),
    Figure("README.md", '`rear_toe="flat"` ({4.15} km/h', lambda: kmh(**FLAT)),
    Figure("README.md", "a relaxation: {8.67} km/h", lambda: kmh(**CONST)),
    Figure("README.md", "(static limits, {8.22} km/h)", lambda: kmh(**STATIC)),
    Figure("README.md", "at push-off, x{2.65}, and the toe flexors",
           lambda: _calibration("male", "18-25")),
    Figure("README.md", "and the toe flexors, x{2.88})",
           lambda: _calibration("male", "18-25", ("toe", "flexion"))),
    Figure("README.md", "x{1.63} on the plantarflexors, 4.79 km/h",
           lambda: _calibration("male", "18-25", calibration="winter1991")),
    Figure("README.md", "x1.63 on the plantarflexors, {4.79} km/h with the sole patch",
           lambda: kmh(calibration="winter1991")),
    # replay.md
    Figure("docs/replay.md", "the replay's largest relative violation is {2e-15}",
           _replay_violation, tol=1e-12),
    Figure("docs/replay.md", "its ground reaction is within {0.016} BW (horizontal)",
           lambda: _replay_metric("grf_x_rms")),
    Figure("docs/replay.md", "and {0.058} BW (vertical) RMS of the trial's",
           lambda: _replay_metric("grf_z_rms")),
    # quickstart
    Figure("docs/quickstart.md", "203 stages changes this speed by {0.029} %",
           lambda: _doubling_change(), tol=0.0005),
    # reproduction.md, the head table and the lines under it
    Figure("docs/reproduction.md", "A uniform strength factor of {1.20} gives a step",
           lambda: _min_scale("none"), tol=0.015, slow=True),  # bisection to 1 %
    Figure("docs/reproduction.md", "toe (the default), {1.14} with the flat toe link",
           lambda: _min_scale("none", rear_toe="flat"), tol=0.015, slow=True),
    Figure("docs/reproduction.md", "| {6.609} km/h (4 it.) |", lambda: kmh()),
    Figure("docs/reproduction.md", "| {4.150} km/h (4 it.) |", lambda: kmh(**FLAT)),
    Figure("docs/reproduction.md", "| {5.917} km/h (4 it.) |", lambda: kmh(foot="point")),
    Figure("docs/reproduction.md", "| {3.661} km/h (5 it.) |",
           lambda: kmh(calibration="winter1991", foot="point")),
    Figure("docs/reproduction.md", "| {8.216} km/h (1 it.) |", lambda: kmh(**STATIC)),
    Figure("docs/reproduction.md", "| {6.973} km/h (1 it.) |",
           lambda: kmh(calibration="none", **STATIC), slow=True),
    Figure("docs/reproduction.md", "| {4.433} km/h (1 it.) |", lambda: kmh(**FLAT, **STATIC)),
    Figure("docs/reproduction.md", "| {4.048} km/h (1 it.) |",
           lambda: kmh(calibration="none", **FLAT, **STATIC), slow=True),
    Figure("docs/reproduction.md", "| {8.170} km/h (1 it.) |", lambda: kmh(**ISO)),
    Figure("docs/reproduction.md", "| {7.584} km/h (1 it.) |",
           lambda: kmh(calibration="none", **ISO), slow=True),
    Figure("docs/reproduction.md", "| {4.640} km/h (1 it.) |", lambda: kmh(**FLAT, **ISO)),
    Figure("docs/reproduction.md", "| {3.946} km/h (1 it., 203 stages) |",
           lambda: kmh(calibration="none", **FLAT, **ISO), slow=True),
    Figure("docs/reproduction.md", "| {5.286} km/h (1 it.) |",
           lambda: kmh(calibration="winter1991", foot="point", **ISO)),
    Figure("docs/reproduction.md", "| {8.672} km/h (1 it.) |", lambda: kmh(**CONST)),
    Figure("docs/reproduction.md", "| {4.669} km/h (1 it., 200 stages) |",
           lambda: kmh(**FLAT, **CONST)),
    Figure("docs/reproduction.md", "5.917 with the new calibration alone; {4.79} with the",
           lambda: kmh(calibration="winter1991")),
    Figure("docs/reproduction.md", "(`topp_human.replay`, largest relative violation {2e-15})",
           _replay_violation, tol=1e-12),
    Figure("docs/reproduction.md", "step length {0.7060} m; s_c1",
           lambda: default().path.step_length),
    Figure("docs/reproduction.md", "s_c1 = {0.242}, s_c2", lambda: _phase_bound(0)),
    Figure("docs/reproduction.md", "s_c2 = {0.504} (paper 0.21, 0.58)", lambda: _phase_bound(1)),
    Figure("docs/reproduction.md", "phase durations DSP {0.085} s",
           lambda: default().phase_durations["DSP"]),
    Figure("docs/reproduction.md", "SSP_FF {0.113} s, SSP_FR",
           lambda: default().phase_durations["SSP_FF"]),
    Figure("docs/reproduction.md", "SSP_FR {0.186} s The last column",
           lambda: default().phase_durations["SSP_FR"]),
    Figure("docs/reproduction.md", "dorsiflexion limit for {22} % of the step (73 % of SSP_FF)",
           lambda: _share("torque:ankle_r:max")),
    Figure("docs/reproduction.md", "rank 1st and 2nd ({55} % and 48 % of the step)",
           lambda: _share("zmp:toe_r")),
    Figure("docs/reproduction.md", "rank 1st and 2nd (55 % and {48} % of the step)",
           lambda: _share("zmp:tip_r")),
    Figure("docs/reproduction.md", "(ṡ = {2.255} /s at s = 0.373)", lambda: _slowest()[0]),
    Figure("docs/reproduction.md", "(ṡ = 2.255 /s at s = {0.373})", lambda: _slowest()[1]),
    # groups.md: the calibration factors (no solve), the young men's rows, a few others
    *[
        Figure("docs/groups.md", f"| {sex} {age} | {{{k}}} | {toe} |",
               lambda s=sex, a=age: _calibration(s, a))
        for sex, age, k, toe in (("male", "18-25", "2.652", "2.881"),
                                 ("male", "55-65", "2.652", "2.881"),
                                 ("male", ">65", "2.652", "2.881"),
                                 ("female", "18-25", "2.673", "2.752"),
                                 ("female", "55-65", "2.673", "2.752"),
                                 ("female", ">65", "2.673", "2.752"))
    ],
    Figure("docs/groups.md", "| male 18-25 | 2.652 | {2.881} |",
           lambda: _calibration("male", "18-25", ("toe", "flexion"))),
    Figure("docs/groups.md", "| female >65 | 2.673 | {2.752} |",
           lambda: _calibration("female", ">65", ("toe", "flexion"))),
    Figure("docs/groups.md", "| male 18-25 | {1.628} | 1.000 | 3.661 |",
           lambda: _calibration("male", "18-25", calibration="winter1991"), tol=0.0005),
    Figure("docs/groups.md", "| male 18-25 | 2.652 | 2.881 | {6.609} | 8.672 | 8.170 | 8.216 |",
           lambda: group_kmh("male", "18-25")),
    Figure("docs/groups.md", "| male 18-25 | 2.652 | 2.881 | 6.609 | {8.672} | 8.170 | 8.216 |",
           lambda: group_kmh("male", "18-25", **CONST)),
    Figure("docs/groups.md", "| male 18-25 | 2.652 | 2.881 | 6.609 | 8.672 | {8.170} | 8.216 |",
           lambda: group_kmh("male", "18-25", **ISO)),
    Figure("docs/groups.md", "| male 18-25 | 2.652 | 2.881 | 6.609 | 8.672 | 8.170 | {8.216} |",
           lambda: group_kmh("male", "18-25", **STATIC)),
    Figure("docs/groups.md", "| male 18-25 | 2.652 | 2.881 | {6.176} | 7.746 | 7.746 | 7.744 |",
           lambda: group_kmh("male", "18-25", step_length=0.6)),
    Figure("docs/groups.md", "| female >65 | 2.673 | 2.752 | {5.848} | 7.348 | 6.818 | 7.018 |",
           lambda: group_kmh("female", ">65"), slow=True),
    Figure("docs/groups.md", "| male >65 | 2.652 | 2.881 | {6.338} | 8.779 | 7.761 | 7.938 |",
           lambda: group_kmh("male", ">65"), slow=True),
    Figure("docs/groups.md", "| male 18-25 | 1.628 | 1.000 | {3.661} |",
           lambda: group_kmh("male", "18-25", calibration="winter1991", foot="point")),
    Figure("docs/groups.md", "| male 18-25 | 1.628 | 1.000 | {4.790} |",
           lambda: group_kmh("male", "18-25", calibration="winter1991")),
    Figure("docs/groups.md", "| male 18-25 | 2.652 | 2.881 | {5.917} |",
           lambda: group_kmh("male", "18-25", foot="point")),
    Figure("docs/groups.md",
           "| male 18-25 | 2.652 | 2.881 | 6.609 | 8.672 | 8.170 | 8.216 | {0.535} |",
           lambda: _min_scale(max_scale=8.0, n_grid=100), tol=0.01, slow=True),
    Figure("docs/groups.md", "| male 18-25 | 1.000 | 1.000 | proven | {1.196} |",
           lambda: _min_scale("none", max_scale=8.0, n_grid=100), tol=0.015, slow=True),
    # the population tutorial: own calibrations beyond Strength's range
    Figure("docs/tutorials/population.md", "still ask for a factor beyond the range of `Strength` "
           "(50): {9} of 240 drawn people", lambda: _own_calibration_failures()[0], slow=True),
    Figure("docs/tutorials/population.md", "groups do (up to {1221}, ankle dorsiflexion",
           lambda: _own_calibration_failures()[1], slow=True),
    # the population tutorial's table, the male 55-65 row
    *[
        Figure("docs/tutorials/population.md", quoted, fn, slow=True)
        for quoted, fn in (
            ("male 55-65 10 {8} 2 5.449", lambda: _population_row("male", "55-65")["with a step"]),
            ("male 55-65 10 8 {2} 5.449", lambda: _population_row("male", "55-65")["proven none"]),
            ("male 55-65 10 8 2 {5.449} 5.133",
             lambda: _population_row("male", "55-65")["median [km/h]"]),
            ("male 55-65 10 8 2 5.449 {5.133} 5.733",
             lambda: _population_row("male", "55-65")["q1 [km/h]"]),
            ("male 55-65 10 8 2 5.449 5.133 {5.733}",
             lambda: _population_row("male", "55-65")["q3 [km/h]"]),
        )
    ],
]  # fmt: skip

NO_STEPS = [
    NoStep("docs/reproduction.md", "| no step, proven: SSP_FR, s = 0.990 |",
           {"calibration": "none"}, "SSP_FR", 0.990),
    NoStep("docs/reproduction.md", "| no step, proven: SSP_FR, s = 0.990 | 5.917 km/h (4 it.) |",
           {"calibration": "none", "rear_toe": "flat"}, "SSP_FR", 0.990),
    NoStep("docs/groups.md", "| male 55-65 | 1.628 | 1.000 | proven |",
           {"sex": "male", "age": "55-65", "calibration": "winter1991", "foot": "point",
            "n_grid": 100, "explain": False, "grid_tolerance": None}, None, None),
    NoStep("docs/groups.md", "| female >65 | 2.673 | 2.752 | proven |",
           {"sex": "female", "age": ">65", "size": (60.0, 1.65), "step_length": 0.6,
            "n_grid": 100, "explain": False, "grid_tolerance": None}, None, None),
]  # fmt: skip


def _param(f):
    marks = [pytest.mark.slow] if f.slow else []
    return pytest.param(f, id=f"{f.page}:{f.text[:40]}", marks=marks)


@pytest.mark.parametrize("fig", [_param(f) for f in FIGURES])
def test_quoted_number_is_the_tools(fig):
    assert fig.text in _page(fig.page), f"{fig.page} no longer says {fig.text!r}"
    value = float(fig.compute())
    quoted = float(fig.number)
    assert abs(value - quoted) <= fig.tolerance(), (
        f"{fig.page} says {fig.text!r}; a fresh run gives {value!r}"
    )


@pytest.mark.parametrize("case", [_param(c) for c in NO_STEPS])
def test_quoted_no_step_is_the_tools(case):
    assert " ".join(case.quoted.split()) in _page(case.page)
    cfg = dict(case.config)
    res = _solve(**cfg)
    assert isinstance(res, th.InfeasibleError), f"{case.page}: a step exists for {cfg}"
    assert res.proven
    if case.phase is not None:
        assert res.phase == case.phase
        assert abs(res.s - case.s) <= 0.0005 + 1e-9
