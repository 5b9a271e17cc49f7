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
def page_text(name: str) -> str:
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
def _population_table(sex, age):
    """The tutorial's population run (seed 0, 10 people, 0.6 m), one group: a person is the
    same whatever the other groups (its own random stream)."""
    from topp_human import studies

    return studies.population(sex, age, n=10, step_length=0.6, n_workers=1, progress=False)


def _population_row(sex, age):
    """The group's summary row of :func:`_population_table`."""
    return _population_table(sex, age).group_summary().records[0]


@functools.cache
def _own_calibration_failures():
    """(people, largest factor) of 40 drawn people per group whose own gait calibration
    (population's ``calibration="own"``) cannot be built (a factor above Strength's range)."""
    import re as _re

    from topp_human.errors import ConfigError
    from topp_human.studies import monte_carlo as P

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
    assert fig.text in page_text(fig.page), f"{fig.page} no longer says {fig.text!r}"
    value = float(fig.compute())
    quoted = float(fig.number)
    assert abs(value - quoted) <= fig.tolerance(), (
        f"{fig.page} says {fig.text!r}; a fresh run gives {value!r}"
    )


@pytest.mark.parametrize("case", [_param(c) for c in NO_STEPS])
def test_quoted_no_step_is_the_tools(case):
    assert " ".join(case.quoted.split()) in page_text(case.page)
    cfg = dict(case.config)
    res = _solve(**cfg)
    assert isinstance(res, th.InfeasibleError), f"{case.page}: a step exists for {cfg}"
    assert res.proven
    if case.phase is not None:
        assert res.phase == case.phase
        assert abs(res.s - case.s) <= 0.0005 + 1e-9


# ------------------------------------------------------------------------------------------------
# docs/grid-convergence.md and docs/tutorials/which-muscle.md (branch docs2)
#
# benchmarks/grid_convergence.py writes the grid page and its CSV in one run (several minutes).
# Here the page's tables are compared with the CSV (the same run), and the rows of 50, 100 and
# 200 stages of every case, the one-phase table and the cheap rows of the bottleneck section
# (benchmarks/grid_bottleneck.py, on the model where its cases were found) are re-solved fresh:
# about 40 s on this shared 2-core machine. The solve times of the page are not checked.
# ------------------------------------------------------------------------------------------------

import csv  # noqa: E402
import importlib.util  # noqa: E402
import math  # noqa: E402

GRID_PAGE = ROOT / "docs" / "grid-convergence.md"
GRID_CSV = ROOT / "docs" / "grid-convergence.csv"
#: Uniform grids re-solved fresh (the 25-stage rows fail like the 50-stage ones, and the finer
#: grids cost up to 10 s a solve).
FRESH_N = (50, 100, 200)


def _benchmark(name):
    spec = importlib.util.spec_from_file_location(
        f"_bench_{name}", ROOT / "benchmarks" / f"{name}.py"
    )
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


@functools.cache
def _grid_bench():
    return _benchmark("grid_convergence")


@functools.cache
def _bottleneck_bench():
    return _benchmark("grid_bottleneck")


def _table_rows(block: str) -> list[list[str]]:
    """The body rows of the first Markdown table in ``block``, cells stripped."""
    rows = [ln for ln in block.splitlines() if ln.startswith("|")]
    return [[c.strip() for c in ln.strip().strip("|").split("|")] for ln in rows[2:]]


def _grid_section(title: str) -> str:
    text = GRID_PAGE.read_text(encoding="utf-8")
    start = text.index(title)
    end = text.find("\n#", start + len(title))
    return text[start : end if end > 0 else None]


@functools.cache
def _grid_case_rows(case: str) -> dict[int, list[str]]:
    """The page's "Whole grid doubled" table of one case: N -> its row."""
    return {int(r[0]): r for r in _table_rows(_grid_section(f"### {case}\n"))}


@functools.cache
def _grid_solve(case: str, n_grid):
    """One row's solve as the benchmark makes it: the speed [km/h] or the error's class name."""
    kwargs = _grid_bench().CASES[case] if isinstance(case, str) else dict(case)
    grid = dict(n_grid) if isinstance(n_grid, tuple) else n_grid
    try:
        return 3.6 * th.solve(n_grid=grid, explain=False, **kwargs).average_speed
    except th.ToppHumanError as exc:
        return type(exc).__name__


def test_grid_page_is_the_csv_of_its_run():
    """Every row of the page's tables is the CSV's row (one run wrote both)."""
    cases = list(_grid_bench().CASES)
    with GRID_CSV.open(newline="") as fh:
        data = list(csv.DictReader(fh))
    assert {r["case"] for r in data} == set(cases)
    for rec in data:
        row = _grid_case_rows(rec["case"])[int(rec["N"])]
        counts = f"{rec['DSP stages']} / {rec['SSP_FF stages']} / {rec['SSP_FR stages']}"
        assert row[1] == counts, (rec["case"], rec["N"])
        if rec["speed [km/h]"]:
            assert row[2] == f"{float(rec['speed [km/h]']):.5f}", (rec["case"], rec["N"])
        else:
            assert row[2].startswith("(") and row[2].endswith("Error)"), (rec["case"], row)
    assert sum(len(_grid_case_rows(c)) for c in cases) == len(data)


@pytest.mark.parametrize("case", list(_benchmark("grid_convergence").CASES))
def test_grid_page_stage_counts_are_the_grid_builders(case):
    """The DSP / SSP_FF / SSP_FR column of every row (no solve: make_grid on the case's path)."""
    from topp_human.solver.assembly import make_grid

    kwargs = _grid_bench().CASES[case]
    path = th.step_path(kwargs.get("subject"), step_length=kwargs.get("step_length"),
                        rear_toe=kwargs.get("rear_toe", "rolling"))  # fmt: skip
    for n, row in _grid_case_rows(case).items():
        assert row[1] == " / ".join(str(g.size - 1) for g in make_grid(path, n)), (case, n)


@pytest.mark.parametrize("n", FRESH_N)
@pytest.mark.parametrize("case", list(_benchmark("grid_convergence").CASES))
def test_grid_page_row_is_a_fresh_solve(case, n):
    row = _grid_case_rows(case)[n]
    fresh = _grid_solve(case, n)
    if row[2].startswith("("):
        assert fresh == row[2].strip("()"), f"{case}, N = {n}: the page says {row[2]}, now {fresh}"
        return
    assert not isinstance(fresh, str), f"{case}, N = {n}: {fresh}, the page says {row[2]}"
    assert abs(fresh - float(row[2])) <= 0.5e-5 + 1e-9, (case, n, fresh, row[2])
    if row[3]:  # the change against N/2, when that solve gave a step
        prev = _grid_solve(case, n // 2)
        change = 100 * (fresh - prev) / prev
        assert abs(change - float(row[3].rstrip(" %"))) <= 0.0005 + 1e-6, (case, n, change)


def test_grid_page_summary_is_its_tables():
    """The summary table restates the case tables (smallest N with a step, first N whose
    doubling changes the speed by less than 0.1 %, the largest change from it on)."""
    summary = {r[0]: r[1:] for r in _table_rows(_grid_section("| case | step from N |"))}
    for case in _grid_bench().CASES:
        rows = _grid_case_rows(case)
        speeds = {n: float(r[2]) for n, r in rows.items() if not r[2].startswith("(")}
        first_step = min(speeds)
        ns = sorted(rows)
        pairs = [(a, b) for a, b in zip(ns, ns[1:], strict=False) if a in speeds and b in speeds]
        ok = next(a for a, b in pairs if abs(speeds[b] / speeds[a] - 1) < 1e-3)
        later = [abs(float(rows[n][3].rstrip(" %"))) for n in ns if n >= 2 * ok]
        assert summary[case][0] == str(first_step)
        assert summary[case][1] == str(ok)
        assert abs(float(summary[case][2].rstrip(" %")) - max(later)) <= 0.0015, case


def test_grid_page_default_doubling_and_coarse_failure():
    text = page_text("docs/grid-convergence.md")
    v1, v2 = (
        _grid_solve("default solve (Anderson)", 100),
        _grid_solve("default solve (Anderson)", 200),
    )
    change = 100 * (v2 - v1) / v1
    match = re.search(r"doubling it changes the speed by ([+-]\d\.\d{3}) %", text)
    assert match and abs(change - float(match.group(1))) <= 0.0005 + 1e-9, (change, match)
    # the 50-stage default solve fails its re-check on the `contact` family at the quoted share
    match = re.search(r"the default subject on 50 stages: the re-check's `contact` family at "
                      r"(\d+\.\d) %", text)  # fmt: skip
    assert match
    with pytest.raises(th.VerificationError) as info:
        th.solve(n_grid=50, explain=False)
    found = re.search(r"'contact': ([0-9.e-]+)", str(info.value))
    assert found, str(info.value)
    assert abs(100 * float(found.group(1)) - float(match.group(1))) <= 0.05 + 1e-9


def test_grid_page_one_phase_table_is_fresh():
    """Each phase's grid doubled from the default grid, the others fixed."""
    from topp_human.solver.assembly import make_grid
    from topp_human.solver.problem import DEFAULT_N_GRID

    path = th.step_path()
    grids = make_grid(path, DEFAULT_N_GRID)
    base = {name: g.size - 1 for (name, _, _), g in zip(path.phases, grids, strict=True)}
    rows = _table_rows(_grid_section("| doubled phase |"))
    assert rows[0][0] == "none (default grid)" and int(rows[0][1]) == sum(base.values())
    v0 = _grid_solve("default solve (Anderson)", tuple(base.items()))
    assert abs(v0 - float(rows[0][2])) <= 0.5e-5 + 1e-9
    for row in rows[1:]:
        phase = row[0].split()[0]
        grid = {**base, phase: 2 * base[phase]}
        assert row[0] == f"{phase} ({base[phase]} -> {grid[phase]})"
        v = _grid_solve("default solve (Anderson)", tuple(grid.items()))
        assert abs(v - float(row[2])) <= 0.5e-5 + 1e-9, (phase, v, row[2])
        assert abs(100 * (v - v0) / v0 - float(row[3].rstrip(" %"))) <= 0.0005 + 1e-6


@functools.cache
def _bottleneck(case: str, n_grid, **kw):
    kwargs = _bottleneck_bench().CASES[case]
    options = {"grid_tolerance": None, **kw}
    if n_grid is not None:  # None: solve's default grid and its refinement
        options["n_grid"] = n_grid
    return th.solve(**kwargs, explain=False, **options)


MALE = "male 55-65, 0.6 m (kinematic path)"
DRAWN = "drawn >65, 80.3 kg, 1.62 m (paper body, kinematic path)"


@pytest.mark.parametrize(("case", "label", "n"), [
    (MALE, "The male 55–65", 100), (MALE, "The male 55–65", 200),
    (DRAWN, "The drawn man", 100), (DRAWN, "The drawn man", 200),
])  # fmt: skip
def test_grid_page_bottleneck_rows_are_fresh(case, label, n):
    """The bottleneck section's 100- and 200-stage rows, on the model its benchmark keeps."""
    section = _grid_section(f"**{label}")
    row = next(r for r in _table_rows(section[section.index("| N |") :]) if r[0] == str(n))
    res = _bottleneck(case, n)
    assert abs(3.6 * res.average_speed - float(row[2])) <= 0.5e-6 + 1e-9, (case, n, row)


def test_grid_page_bottleneck_estimates_are_fresh():
    """The section's "What the estimate does now": the male's refinement, both grid errors."""
    text = page_text("docs/grid-convergence.md")
    assert "100 → 203 (49 / 53 / 101) → 409 (99 / 107 / 203)" in text
    assert "the result on 203 stages has the estimate 1.06e-4" in text
    assert "The drawn man's result stays on 100 stages, with the estimate 1.49e-4" in text
    male = _bottleneck(MALE, None, grid_tolerance=1e-3)
    assert [n for n, _ in male.grid_speeds] == [100, 203, 409] and male.s.size - 1 == 203
    assert abs(male.grid_error - 1.06e-4) <= 0.005e-4
    drawn = _bottleneck(DRAWN, None, grid_tolerance=1e-3)
    assert drawn.s.size - 1 == 100
    assert abs(drawn.grid_error - 1.49e-4) <= 0.005e-4


# docs/tutorials/which-muscle.md: the sensitivity table is printed when the site is built; the
# figures of the text are re-computed here (the finite differences: two solves each).


@functools.cache
def _sens():
    return th.sensitivity(default())


@functools.cache
def _fd(name, h, subject=None, **kw):
    from topp_human.sensitivities import finite_difference

    sub = default().subject if subject is None else subject
    return finite_difference(sub, name, h, **kw)


def _one_sided(name, h, side):
    _, v_minus, v_plus = _fd(name, h)
    v0 = default().average_speed
    return (v_plus - v0) / math.log1p(h) if side > 0 else (v0 - v_minus) / -math.log1p(-h)


@functools.cache
def _old65():
    sub = th.Subject(age_group=">65")
    return sub, th.sensitivity(th.solve(sub, step_length=0.6))


def _old65_one_sided(side):
    sub, _ = _old65()
    _, v_minus, v_plus = _fd("toe_extension", 1e-3, sub, step_length=0.6)
    v0 = th.solve(sub, step_length=0.6, grid_tolerance=None).average_speed
    return (v_plus - v0) / math.log1p(1e-3) if side > 0 else (v0 - v_minus) / -math.log1p(-1e-3)


WM = "docs/tutorials/which-muscle.md"
WHICH_MUSCLE = [
    Figure(WM, "+10 % of their strength is worth +{0.18} km/h",
           lambda: 3.6 * 0.1 * _sens().speed["hip_flexion"]),
    Figure(WM, "the end of double support (s = {0.242}), where ṡ touches",
           lambda: _sens().touch_points[0]),
    Figure(WM, "which bind for {22} % of the step",
           lambda: 100 * _sens().binding_share["ankle_dorsiflexion"]),
    Figure(WM, "are worth +{0.007} km/h per +10 %",
           lambda: 3.6 * 0.1 * _sens().speed["ankle_dorsiflexion"]),
    Figure(WM, "hip flexors {0.511481} against", lambda: _fd("hip_flexion", 1e-3)[0]),
    Figure(WM, "hip flexors 0.511481 against {0.511482} m/s",
           lambda: _sens().speed["hip_flexion"]),
    Figure(WM, "ankle dorsiflexors {0.0182181} against",
           lambda: _fd("ankle_dorsiflexion", 1e-3)[0], slow=True),
    Figure(WM, "ankle dorsiflexors 0.0182181 against {0.0182181})",
           lambda: _sens().speed["ankle_dorsiflexion"]),
    Figure(WM, "for friction ({0.0001425} against", lambda: _fd("friction", 1e-3)[0], slow=True),
    Figure(WM, "for friction (0.0001425 against {0.0001424})", lambda: _sens().speed["friction"]),
    Figure(WM, "ankle plantarflexors {0.0007617} to the left",
           lambda: _one_sided("ankle_plantarflexion", 1e-3, -1), slow=True),
    Figure(WM, "and {0.0007624} to the right, in",
           lambda: _one_sided("ankle_plantarflexion", 1e-3, +1), slow=True),
    Figure(WM, "to the right, in {0.0007476} to 0.0007765",
           lambda: _sens().increase["ankle_plantarflexion"]),
    Figure(WM, "to the right, in 0.0007476 to {0.0007765}",
           lambda: _sens().decrease["ankle_plantarflexion"]),
    Figure(WM, "one-sided differences, {0.51056} to the left",
           lambda: _one_sided("hip_flexion", 1e-2, -1), slow=True),
    Figure(WM, "and {0.51239} to the right, differ",
           lambda: _one_sided("hip_flexion", 1e-2, +1), slow=True),
    Figure(WM, "{0.003628} m/s to the left", lambda: _old65_one_sided(-1), slow=True),
    Figure(WM, "{0.003631} to the right, lie", lambda: _old65_one_sided(+1), slow=True),
    Figure(WM, "inside the reported {0.003609} to 0.003650",
           lambda: _old65()[1].increase["toe_extension"], slow=True),
    Figure(WM, "inside the reported 0.003609 to {0.003650}",
           lambda: _old65()[1].decrease["toe_extension"], slow=True),
]  # fmt: skip


@pytest.mark.parametrize("fig", [_param(f) for f in WHICH_MUSCLE])
def test_which_muscle_number_is_the_tools(fig):
    test_quoted_number_is_the_tools(fig)


@pytest.mark.slow
def test_which_muscle_kinks_bracket_their_differences():
    """The page's claim: where a kink is reported, the one-sided finite differences lie between
    the reported one-sided derivatives (the extremes over the dual face)."""
    sens = _sens()
    lo, hi = sorted((sens.increase["ankle_plantarflexion"], sens.decrease["ankle_plantarflexion"]))
    for side in (-1, +1):
        assert lo <= _one_sided("ankle_plantarflexion", 1e-3, side) <= hi


def _grid_csv_speed(case, n):
    with GRID_CSV.open(newline="") as fh:
        rec = next(r for r in csv.DictReader(fh) if r["case"] == case and int(r["N"]) == n)
    return float(rec["speed [km/h]"])


def test_reproduction_and_status_quote_the_grid_page():
    """docs/reproduction.md and docs/status.md quote the grid study: the 100- and 200-stage
    figures against fresh solves, the 400 and 1600 against the study's CSV (generated)."""
    text = page_text("docs/reproduction.md")
    quoted = "the default step on 100, 200, 400 and 1600 stages walks at {} km/h"
    speeds = (6.60882, 6.61070, 6.61138, 6.61146)
    numbers = ", ".join(f"{v:.5f}" for v in speeds[:3]) + f" and {speeds[3]:.5f}"
    assert quoted.format(numbers) in text
    case = "default solve (Anderson)"
    for n, v in zip((100, 200, 400, 1600), speeds, strict=True):
        assert abs(_grid_csv_speed(case, n) - v) <= 0.5e-5 + 1e-9, n
        if n <= 200:
            assert abs(_grid_solve(case, n) - v) <= 0.5e-5 + 1e-9, n
    iso = "default, isometric"
    change = 100 * (_grid_solve(iso, 200) / _grid_solve(iso, 100) - 1)
    assert "the isometric limits change by +0.030 % from 100 to 200 stages" in text
    assert abs(change - 0.030) <= 0.0005 + 1e-9
    default_change = 100 * (_grid_solve(case, 200) / _grid_solve(case, 100) - 1)
    assert "(doubling them changes the default step's speed by +0.028 %)" in page_text(
        "docs/status.md"
    )
    assert abs(default_change - 0.028) <= 0.0005 + 1e-9
    # "coarser grids (25 and 50 stages) fail their re-check": the grid page's rows (the 50-stage
    # ones are re-solved by test_grid_page_row_is_a_fresh_solve)
    for c in _grid_bench().CASES:
        for n in (25, 50):
            assert _grid_case_rows(c)[n][2] == "(VerificationError)", (c, n)


# docs/tutorials/ablation.md: the prose under the studies' tables (the tables themselves are
# printed when the site is built). The page's options: n_grid=100, explain=False.


def _abl(**kw):
    return kmh(n_grid=100, explain=False, **kw)


def _abl_change(**kw):
    return 100 * (_abl(**kw) / _abl() - 1)


@functools.cache
def _strength_study():
    from topp_human import studies

    table = studies.strength(factor=1.2, n_jobs=1, progress=False, n_grid=100, explain=False)
    return {r["joint"]: r for r in table.records}


@functools.cache
def _groups_study():
    from topp_human import studies

    table = studies.groups(n_jobs=1, progress=False, n_grid=100, explain=False)
    return {(r["sex"], r["age group"]): r for r in table.records}


AB = "docs/tutorials/ablation.md"
ABLATION = [
    Figure(AB, "the baseline is {6.609} km/h", lambda: _abl()),
    Figure(AB, "raise it most: {8.216} km/h", lambda: _abl(**STATIC)),
    Figure(AB, "(+{24.3} %) with `velocity_dependent=False`", lambda: _abl_change(**STATIC)),
    Figure(AB, "{8.170} km/h (+23.6 %) isometric", lambda: _abl(**ISO)),
    Figure(AB, "8.170 km/h (+{23.6} %) isometric", lambda: _abl_change(**ISO)),
    Figure(AB, "{8.672} km/h (+31.2 %) constant", lambda: _abl(**CONST)),
    Figure(AB, "8.672 km/h (+{31.2} %) constant", lambda: _abl_change(**CONST)),
    Figure(AB, "Dropping the ZMP rows gives {6.983} km/h", lambda: _abl(zmp=False)),
    Figure(AB, "6.983 km/h (+{5.7} %)", lambda: _abl_change(zmp=False)),
    Figure(AB, "({6.610} km/h without it", lambda: _abl(friction=None)),
    Figure(AB, "km/h without it, +{0.02} %)", lambda: _abl_change(friction=None)),
    Figure(AB, "(locked +{0.04} %, free", lambda: _abl_change(toe="locked")),
    Figure(AB, "free −{0.03} %)", lambda: -_abl_change(toe="free")),
    Figure(AB, "until toe-off the step is {4.150} km/h", lambda: _abl(**FLAT)),
    Figure(AB, "4.150 km/h (−{37.2} %)", lambda: -_abl_change(**FLAT)),
    Figure(AB, "the hips +{5.2} % (6.955 km/h)",
           lambda: _strength_study()["hip"]["change [%]"], slow=True),
    Figure(AB, "the hips +5.2 % ({6.955} km/h)",
           lambda: _strength_study()["hip"]["speed [km/h]"], slow=True),
    Figure(AB, "the ankles +{0.18} %", lambda: _strength_study()["ankle"]["change [%]"], slow=True),
    Figure(AB, "the toes +{0.03} %", lambda: _strength_study()["toe"]["change [%]"], slow=True),
    Figure(AB, "μ = 0.3 costs {0.04} % (6.606 km/h)", lambda: -_abl_change(friction=0.3)),
    Figure(AB, "μ = 0.3 costs 0.04 % ({6.606} km/h)", lambda: _abl(friction=0.3)),
    Figure(AB, "{5.818} km/h at 0.55 m", lambda: _abl(step_length=0.55), slow=True),
    Figure(AB, "{6.587} km/h at 0.65 m", lambda: _abl(step_length=0.65), slow=True),
    Figure(AB, "{6.619} km/h at 0.70 m", lambda: _abl(step_length=0.70), slow=True),
    Figure(AB, "from {6.859} km/h (+3.8 %, women 18-25",
           lambda: _groups_study()[("female", "18-25")]["speed [km/h]"], slow=True),
    Figure(AB, "from 6.859 km/h (+{3.8} %, women 18-25",
           lambda: _groups_study()[("female", "18-25")]["change [%]"], slow=True),
    Figure(AB, "{5.918} km/h (−10.4 %, women over 65)",
           lambda: _groups_study()[("female", ">65")]["speed [km/h]"], slow=True),
    Figure(AB, "5.918 km/h (−{10.4} %, women over 65)",
           lambda: -_groups_study()[("female", ">65")]["change [%]"], slow=True),
]  # fmt: skip


@pytest.mark.parametrize("fig", [_param(f) for f in ABLATION])
def test_ablation_number_is_the_tools(fig):
    test_quoted_number_is_the_tools(fig)


# docs/theory.md: the default subject at D_s = 0.55 m, 100 stages (the examples of the method).
TH = "docs/theory.md"
AT_055 = {"step_length": 0.55, "n_grid": 100, "grid_tolerance": None, "explain": False}


@functools.cache
def _climb_055():
    """The climb's solve and its iterates (iterate 0 is the start)."""
    iterates = []
    res = th.solve(callback=iterates.append, **AT_055)
    return res, tuple(iterates)


def _start_speed_055():
    res, iterates = _climb_055()
    return 3.6 * res.path.step_length / iterates[0].step_time


@functools.cache
def _envelope_speed_055():
    from topp_human.solver.fixed_point import step_time
    from topp_human.solver.options import SolveOptions
    from topp_human.solver.problem import build_problem
    from topp_human.solver.relaxation import solve_envelope

    options = {k: v for k, v in AT_055.items() if k != "n_grid"}
    problem = build_problem(None, SolveOptions(**options), AT_055["n_grid"])
    stages, profile, *_ = solve_envelope(problem)
    return 3.6 * problem.path.step_length / step_time(stages, profile.x)


def _tangent_gap_055():
    tangent = th.solve(fixed_point="tangent", **AT_055)
    return abs(tangent.average_speed / _climb_055()[0].average_speed - 1)


THEORY = [
    Figure(TH, "doubling the default grid (100 to 200 stages) changes the speed by {0.008} %",
           lambda: 100 * (kmh(**{**AT_055, "n_grid": 200}) / kmh(**AT_055) - 1)),
    Figure(TH, "(100 stages) it walks at {5.811} km/h, 0.13 % below", _start_speed_055),
    Figure(TH, "5.811 km/h, {0.13} % below the fixed point",
           lambda: 100 * (1 - _start_speed_055() / kmh(**AT_055))),
    Figure(TH, "below the fixed point ({5.818} km/h).", lambda: kmh(**AT_055)),
    Figure(TH, "100 stages: {5.81845} km/h both", lambda: 3.6 * _climb_055()[0].average_speed),
    Figure(TH, "(100 stages) it walks at {5.818509} km/h, against", _envelope_speed_055),
    Figure(TH, "against {5.818447} km/h for the", lambda: kmh(**AT_055)),
]  # fmt: skip


@pytest.mark.parametrize("fig", [_param(f) for f in THEORY])
def test_theory_number_is_the_tools(fig):
    test_quoted_number_is_the_tools(fig)


def test_theory_climb_and_tangent_agree():
    """The climb and the tangent iteration converge to the same step (measured: 1e-14 apart)."""
    assert "5.81845 km/h both, equal to 1e-9 relatively" in page_text(TH)
    assert _tangent_gap_055() <= 1e-9
    # the envelope is a relaxation: its fastest step is not slower than the fixed point
    assert _envelope_speed_055() >= kmh(**AT_055)


# docs/dynamic-consistency.md, docs/step-path.md and docs/replay.md: the prose around their
# generated tables (cheap: the cached default solve, the calibration factors, one replay).


def _toe_need():
    """The active toe flexor capacity the gait calibration gives [N·m/kg]: the cap times its
    factor."""
    cap = th.Subject(strength_calibration="none").strength.toe.flexion
    return cap * _calibration("male", "18-25", ("toe", "flexion"))


DC, SP, RP = "docs/dynamic-consistency.md", "docs/step-path.md", "docs/replay.md"
PROSE = [
    Figure(DC, "the plantarflexors' factor to {1.63} (`torque:ankle_r:min`",
           lambda: _calibration("male", "18-25", calibration="winter1991")),
    Figure(DC, "raises the plantarflexors' factor to {2.65} and the toe",
           lambda: _calibration("male", "18-25")),
    Figure(DC, "and the toe flexors' to {2.88} (0.58",
           lambda: _calibration("male", "18-25", ("toe", "flexion"))),
    Figure(DC, "to 2.88 ({0.58} N·m/kg of active capacity", _toe_need),
    Figure(DC, "The cost of this calibration is plausibility at the toe: {0.58} N·m/kg", _toe_need),
    Figure(DC, "whose fastest step ({6.609} km/h) is not slower", lambda: kmh()),
    Figure(DC, "not slower than the recorded walk ({5.149} km/h)", _replay_speed),
    Figure(DC, "keeps the measured toe cap and gives {4.790} km/h (row 2)",
           lambda: kmh(calibration="winter1991")),
    Figure(SP, "x{2.881} on the toe flexors for the default subject",
           lambda: _calibration("male", "18-25", ("toe", "flexion"))),
    Figure(SP, "through the model, needs {0.58} N·m/kg of active toe flexor", _toe_need),
    Figure(SP, "beyond the passive spring (x{2.881} of the 0.20 N·m/kg cap",
           lambda: _calibration("male", "18-25", ("toe", "flexion"))),
    Figure(SP, "(x2.881 of the {0.20} N·m/kg cap",
           lambda: th.Subject(strength_calibration="none").strength.toe.flexion),
    Figure(RP, "solver's fastest step, {6.609} km/h, is faster", lambda: kmh()),
    Figure(RP, "is faster than the recorded walk ({5.15} km/h)", _replay_speed),
    Figure("README.md", "grid error estimated at {0.038} %), the paper",
           lambda: 100 * default().grid_error),
    Figure("README.md", "the recorded walk the pattern comes from {5.15} km/h", _replay_speed),
    Figure("README.md", "the paper's constant comparison, {8.17} km/h", lambda: kmh(**ISO)),
    Figure(AB, "the check grid of 203 stages changes the baseline's speed by {0.029} %",
           _doubling_change, tol=0.0005),
]  # fmt: skip


@pytest.mark.parametrize("fig", [_param(f) for f in PROSE])
def test_prose_number_is_the_tools(fig):
    test_quoted_number_is_the_tools(fig)


# docs/tutorials/prosthesis.md: the speeds of its prose (the study's table is printed when the site
# is built). The page's calls: PoweredAnkle("r" or "l", 294.1, 38.5, power=...) [N·m, W].


@functools.cache
def _powered(side="r", power=None, stride=None):
    from topp_human.constraints import PoweredAnkle

    subject = th.Subject(prosthesis=PoweredAnkle(side, 294.1, 38.5, power=power))
    try:
        return th.solve(subject, stride=stride, explain=False)
    except th.InfeasibleError as err:
        return err


def _powered_kmh(**kw):
    res = _powered(**kw)
    assert not isinstance(res, Exception), f"no step for {kw}: {res}"
    return 3.6 * res.average_speed


PR = "docs/tutorials/prosthesis.md"
PROSTHESIS = [
    Figure(PR, "the same time ({0.3817} s with the prosthesis in stance",
           lambda: _powered().step_times[0]),
    Figure(PR, "0.3817 s with the prosthesis in stance, {0.3842} s with the intact leg",
           lambda: _powered().step_times[1]),
    Figure(PR, "the stride walks at {6.637} km/h, barely faster", lambda: _powered_kmh()),
    Figure(PR, "barely faster than the intact subject ({6.609} km/h)", lambda: kmh()),
    Figure(PR, "without a power limit ({6.662} against 6.609 km/h)",
           lambda: _powered_kmh(stride=False)),
    Figure(PR, "A power limit costs much: {5.03} km/h with 4 W/kg (280 W)",
           lambda: _powered_kmh(stride=False, power=280.0)),
    Figure(PR, "{4.00} km/h with 3 W/kg (210 W)",
           lambda: _powered_kmh(stride=False, power=210.0), slow=True),
    Figure(PR, "the speed hardly depends on its power or its box ({6.612} km/h without",
           lambda: _powered_kmh(side="l", stride=False), slow=True),
    Figure(PR, "6.599, 6.594 and {6.569} km/h with 4, 3 and 2 W/kg",
           lambda: _powered_kmh(side="l", stride=False, power=140.0), slow=True),
    Figure(PR, "between the two ({6.637} km/h, 114.5 N·m", lambda: _powered_kmh()),
    Figure(PR, "{5.44} and 4.47 km/h with 4 and 3 W/kg", lambda: _powered_kmh(power=280.0),
           slow=True),
    Figure(PR, "5.44 and {4.47} km/h with 4 and 3 W/kg", lambda: _powered_kmh(power=210.0),
           slow=True),
    Figure(PR, "8 W/kg (560 W: {6.636} km/h)", lambda: _powered_kmh(power=560.0), slow=True),
    Figure(PR, "6 W/kg (420 W: {6.564} km/h)", lambda: _powered_kmh(power=420.0), slow=True),
]  # fmt: skip


@pytest.mark.parametrize("fig", [_param(f) for f in PROSTHESIS])
def test_prosthesis_number_is_the_tools(fig):
    test_quoted_number_is_the_tools(fig)


@pytest.mark.slow
def test_prosthesis_no_step_at_2_w_per_kg():
    """The page: "with 2 W/kg (140 W) no step (proven; the device's power row binds at s = 0.990 in
    SSP_FR", in stance; and the stride "no step with 2 W/kg, proven as in stance"."""
    text = page_text(PR)
    assert "no step (proven; the device's power row binds at s = 0.990 in SSP_FR" in text
    for stride in (False, None):
        err = _powered(power=140.0, stride=stride)
        assert isinstance(err, th.InfeasibleError) and err.proven, (stride, err)
    err = _powered(power=140.0, stride=False)
    assert err.phase == "SSP_FR" and abs(err.s - 0.990) <= 0.0005 + 1e-9, (err.phase, err.s)


# ------------------------------------------------------------------------------------------------
# what the tests above that are not Figure entries verify, for tests/test_docs_inventory.py:
# (page, exact substring), every number of the substring checked against a fresh run


def _matched(name: str, pattern: str) -> list[tuple[str, str]]:
    """The page's text a test above finds by ``pattern`` (none if the page lost it: the test
    fails then)."""
    m = re.search(pattern, page_text(name))
    return [(name, m.group(0))] if m else []


CLAIMS = [
    # test_reproduction_and_status_quote_the_grid_page
    ("docs/reproduction.md", "walks at 6.60882, 6.61070, 6.61138 and 6.61146 km/h"),
    ("docs/reproduction.md", "the isometric limits change by +0.030 %"),
    ("docs/reproduction.md", "coarser grids (25 and 50 stages) fail their re-check"),
    ("docs/status.md", "(doubling them changes the default step's speed by +0.028 %)"),
    ("docs/status.md", "at 25 and 50 stages the sole patch's contact rows fail the re-check"),
    # test_prosthesis_no_step_at_2_w_per_kg
    (PR, "the device's power row binds at s = 0.990 in SSP_FR"),
    # test_theory_climb_and_tangent_agree
    (TH, "5.81845 km/h both, equal to 1e-9 relatively"),
    # test_grid_page_default_doubling_and_coarse_failure, test_grid_page_bottleneck_estimates_...
    *_matched("docs/grid-convergence.md", r"doubling it changes the speed by [+-]\d\.\d{3} %"),
    *_matched("docs/grid-convergence.md", r"the default subject on 50 stages: the re-check's "
              r"`contact` family at \d+\.\d %"),
    ("docs/grid-convergence.md", "100 → 203 (49 / 53 / 101) → 409 (99 / 107 / 203)"),
    ("docs/grid-convergence.md", "the result on 203 stages has the estimate 1.06e-4"),
    ("docs/grid-convergence.md", "The drawn man's result stays on 100 stages, with the estimate "
                                 "1.49e-4"),
]  # fmt: skip
