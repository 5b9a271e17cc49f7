"""The numbers of six pages against a fresh run: groups, validation, theory, step-path,
model-sensitivity and grid-convergence (issue 21, item 5).

Each page's numbers are either here, in :data:`CLAIMS` (page, exact text whose numbers a test of
this module re-computes) and in the :class:`Figure` lists (the text with the number in braces,
as in ``tests/test_docs_numbers.py``), or in the page's inventory of numbers the code does not
produce (``tests/data/docs_inventory/<page>.toml``: literature, inputs, timings, history,
identifiers, illustrations). ``tests/test_docs_numbers.py`` already checks some of these pages'
figures; they are not repeated here.

Oracles: the benchmarks that print the pages' tables (``benchmarks/groups_table.py``,
``sensitivity_model.py``, ``grid_convergence.py``, ``grid_bottleneck.py``,
``validation.py``'s table function) run fresh here, row by row, and the page must show what they
print; the prose figures are re-computed from fresh solves, from Anderson's Table 3, from the
path's fidelity, or, for ``docs/validation.md``, from the stored predictions
(``docs/validation-predicted.json``) whose speeds :func:`test_stored_prediction_is_fresh` re-solves
for every group. Tolerances: half a unit of the page's last digit (the rounding of the page),
and 1 % for the smallest strength factor ``k`` (``minimum_strength_scale`` bisects to 1 %).

Run time on this shared 2-core machine (2026-12-24, load 5-16 from other jobs): the whole module
33 min (277 tests; the model-sensitivity benchmark 6 min, 2 min on an idle machine; the
bottleneck benchmark with its 3200-stage solves 5 min; the groups' strength factors k 20-75 s
a row; the short steps of validation.md 1.5 min), ``-m "not slow"`` 4.5 min (170 tests).
"""

from __future__ import annotations

import contextlib
import functools
import importlib.util
import io
import json
import math
import re
from pathlib import Path

import numpy as np
import pytest
from test_docs_numbers import (
    AT_055,
    GRID_CSV,
    Figure,
    _bottleneck_bench,
    _climb_055,
    _grid_bench,
    _grid_case_rows,
    _grid_section,
    _grid_solve,
    _table_rows,
    default,
    kmh,
    page_text,
)

import topp_human as th

ROOT = Path(__file__).resolve().parents[1]
GROUPS = "docs/groups.md"
VALIDATION = "docs/validation.md"
THEORY = "docs/theory.md"
STEP_PATH = "docs/step-path.md"
SENSITIVITY = "docs/model-sensitivity.md"
GRID = "docs/grid-convergence.md"


def _load(name: str):
    spec = importlib.util.spec_from_file_location(
        f"_pages_b_{name}", ROOT / "benchmarks" / f"{name}.py"
    )
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


@functools.cache
def _bench(name: str):
    return _load(name)


def _raw(page: str) -> str:
    return (ROOT / page).read_text(encoding="utf-8")


def _cells(line: str) -> list[str]:
    return [c.strip() for c in line.strip().strip("|").split("|")]


def _check(figures):
    return [pytest.param(f, id=f"{f.page}:{f.text[:40]}",
                         marks=[pytest.mark.slow] if f.slow else []) for f in figures]  # fmt: skip


def _assert_figure(fig):
    assert fig.text in page_text(fig.page), f"{fig.page} no longer says {fig.text!r}"
    value = float(fig.compute())
    assert abs(value - float(fig.number)) <= fig.tolerance(), (
        f"{fig.page} says {fig.text!r}; a fresh run gives {value!r}"
    )


# ================================================================================================
# docs/groups.md: the generated tables (benchmarks/groups_table.py, row by row) and the prose

N_GROUPS = 100  # the page's grid (benchmarks/groups_table.py --n-grid)


def _groups_section(v: int) -> dict[tuple[str, str], str]:
    """The page's table under variant ``v``'s heading: (sex, age) -> its line."""
    title = _bench("groups_table").VARIANTS[v][0]
    text = _raw(GROUPS)
    start = text.index(f"## {title}\n")
    end = text.find("\n## ", start + 1)
    block = text[start : end if end > 0 else None]
    rows = [ln for ln in block.splitlines() if ln.startswith("| ") and not ln.startswith("| group")]
    return {tuple(_cells(ln)[0].split(" ", 1)): ln for ln in rows}


@functools.cache
def _fresh_group_row(v: int, sex: str, age: str) -> tuple[str, str | None]:
    """The generator's own line for one row (and its note), solved now."""
    with contextlib.redirect_stdout(io.StringIO()):
        return _bench("groups_table").row((v, sex, age), N_GROUPS)


def _group_subject(v, sex, age):
    bench = _bench("groups_table")
    return bench.subject_of(sex, age, **bench.VARIANTS[v][1])


@functools.cache
def _gcell(v: int, sex: str, age: str, model: str = "anderson2007") -> str:
    """One speed cell of variant ``v`` as the generator makes it (no strength factor)."""
    bench = _bench("groups_table")
    run_kw = bench.VARIANTS[v][2]
    return bench.cell(_group_subject(v, sex, age), N_GROUPS, **run_kw, **dict(bench.MODELS)[model])


@functools.cache
def _gk(v: int, sex: str, age: str) -> float:
    bench = _bench("groups_table")
    return float(bench.factor_cell(_group_subject(v, sex, age), N_GROUPS, **bench.VARIANTS[v][2]))


def _gspeed(v, sex, age, model="anderson2007") -> float:
    return float(_gcell(v, sex, age, model))


GROUP_JOBS = [(v, sex, age) for v in range(8) for sex, age in _bench("groups_table").GROUPS]
#: Relative tolerance of the smallest strength factor k: its bisection's 1 %.
K_RTOL = 0.01


@pytest.mark.parametrize(
    ("v", "sex", "age"),
    [pytest.param(*job, marks=[pytest.mark.slow] if _bench("groups_table").VARIANTS[job[0]][4]
                  else []) for job in GROUP_JOBS],
)  # fmt: skip
def test_groups_table_row_is_the_generators(v, sex, age):
    """Every row of every generated table is what ``benchmarks/groups_table.py``'s ``row``
    prints now: every cell equal, except ``k`` within its bisection's 1 %."""
    page = _groups_section(v)[(sex, age)]
    fresh, _ = _fresh_group_row(v, sex, age)
    p, f = _cells(page), _cells(fresh)
    assert len(p) == len(f), (page, fresh)
    with_k = _bench("groups_table").VARIANTS[v][4]
    for a, b in zip(p[:-1] if with_k else p, f[:-1] if with_k else f, strict=True):
        assert a == b, f"{GROUPS}: the page has {page!r}, a fresh run {fresh!r}"
    if with_k:
        try:
            assert abs(float(p[-1]) / float(f[-1]) - 1) <= K_RTOL, (page, fresh)
        except ValueError:
            assert p[-1] == f[-1], (page, fresh)


def test_groups_notes_are_the_generators():
    """The notes under the tables are the subjects that cannot be built (no solve)."""
    bench = _bench("groups_table")
    notes = []
    for title, sub_kw, *_ in bench.VARIANTS:
        for sex, age in bench.GROUPS:
            try:
                bench.subject_of(sex, age, **sub_kw)
            except th.ToppHumanError as err:
                notes.append(f"* {sex} {age}, {title.split(' (')[0]}: {type(err).__name__}: {err}")
    page = [ln for ln in _raw(GROUPS).split(bench.MARKER)[1].splitlines() if ln.startswith("* ")]
    assert page == notes


#: The prose's summary table: its columns are variants 0, 2, 3, 4's Anderson cells.
SUMMARY_VARIANTS = (0, 2, 3, 4)


def _summary_rows() -> dict[tuple[str, str], str]:
    text = _raw(GROUPS).split("## Every group")[0]
    rows = [ln for ln in text.splitlines() if ln.startswith("| male") or ln.startswith("| female")]
    return {tuple(_cells(ln)[0].split(" ", 1)): ln for ln in rows}


@pytest.mark.parametrize(("sex", "age"), _bench("groups_table").GROUPS)
def test_groups_summary_row_is_the_generators_cells(sex, age):
    row = _cells(_summary_rows()[(sex, age)])
    fresh = [_gcell(v, sex, age) for v in SUMMARY_VARIANTS]
    assert row[1:] == fresh, (sex, age, row, fresh)


def _young(sex):
    return sex, "18-25"


def _calib(v, sex, age, row=("ankle", "plantarflexion")):
    return _group_subject(v, sex, age).strength.calibration.get(row, 1.0)


def _gain_range():
    """Default model against point contacts (same calibration), groups with both steps."""
    gains = []
    for sex, age in _bench("groups_table").GROUPS:
        a, b = _gcell(0, sex, age), _gcell(3, sex, age)
        if "proven" not in (a, b) and "none found" not in (a, b):
            gains.append(float(a) - float(b))
    return min(gains), max(gains)


def _default_speeds(v=0):
    return [
        _gspeed(v, s, a) for s, a in _bench("groups_table").GROUPS if _gcell(v, s, a)[0].isdigit()
    ]


def _anderson_row(joint, action, sex, age):
    """One row of Anderson's Table 3 (topp_human.subject.anderson)."""
    from topp_human.subject.anderson import anderson_table

    return next(r for r in anderson_table() if (r.joint, r.action, r.sex, r.age_group)
                == (joint, action, sex, age))  # fmt: skip


TOE = ("toe", "flexion")
GROUPS_FIGURES = [
    Figure(GROUPS, "plantarflexion x{2.652} and toe flexion x2.881 for men",
           lambda: _calib(0, "male", ">65")),
    Figure(GROUPS, "plantarflexion x2.652 and toe flexion x{2.881} for men",
           lambda: _calib(0, "male", ">65", TOE)),
    Figure(GROUPS, "x{2.673} and x2.752 for women (60 kg, 1.65 m)",
           lambda: _calib(0, "female", ">65")),
    Figure(GROUPS, "x2.673 and x{2.752} for women (60 kg, 1.65 m)",
           lambda: _calib(0, "female", ">65", TOE)),
    Figure(GROUPS, "gave plantarflexion x{1.628} for men", lambda: _calib(2, "male", ">65")),
    Figure(GROUPS, "x{1.635} for women and left the toe as given",
           lambda: _calib(2, "female", ">65")),
    Figure(GROUPS, "factors (men x{3.059} aged 55-65", lambda: _calib(5, "male", "55-65")),
    Figure(GROUPS, "and x{3.382} over 65, women", lambda: _calib(5, "male", ">65")),
    Figure(GROUPS, "women x{2.930} aged 55-65", lambda: _calib(5, "female", "55-65")),
    Figure(GROUPS, "and x{3.299} over 65)", lambda: _calib(5, "female", ">65")),
    Figure(GROUPS, "a step, {0.69}-2.36 km/h faster than with point contacts",
           lambda: _gain_range()[0], slow=True),
    Figure(GROUPS, "a step, 0.69-{2.36} km/h faster than with point contacts",
           lambda: _gain_range()[1], slow=True),
    Figure(GROUPS, "than the young men ({6.779} against 6.609 km/h)",
           lambda: _gspeed(0, "female", "18-25")),
    Figure(GROUPS, "than the young men (6.779 against {6.609} km/h)",
           lambda: _gspeed(0, "male", "18-25")),
    Figure(GROUPS, "from {5.848} km/h (women over 65) to 6.779 km/h (young women)",
           lambda: min(_default_speeds()), slow=True),
    Figure(GROUPS, "from 5.848 km/h (women over 65) to {6.779} km/h (young women)",
           lambda: max(_default_speeds()), slow=True),
    Figure(GROUPS, "strength factor with a step: {0.535} for the young men",
           lambda: _gk(0, "male", "18-25"), tol=0.01 * 0.535, slow=True),
    Figure(GROUPS, "to {0.937} for the women over 65)", lambda: _gk(0, "female", ">65"),
           tol=0.01 * 0.937, slow=True),
    Figure(GROUPS, "(proven; they need k = {1.900})", lambda: _gk(1, "female", ">65"),
           tol=0.01 * 1.900, slow=True),
    Figure(GROUPS, "other groups walk at {5.845}-6.386 km/h", lambda: min(_default_speeds(1)),
           slow=True),
    Figure(GROUPS, "other groups walk at 5.845-{6.386} km/h", lambda: max(_default_speeds(1)),
           slow=True),
    Figure(GROUPS, "(proven), with the plateau they walk at {5.848} km/h",
           lambda: _gspeed(0, "female", ">65")),
    Figure(GROUPS, "beyond the concentric `omega_max` ({8.6} rad/s for the dorsiflexors",
           lambda: _anderson_row("ankle", "dorsiflexion", "female", ">65").omega_max),
]  # fmt: skip


@pytest.mark.parametrize("fig", _check(GROUPS_FIGURES))
def test_groups_figure_is_the_tools(fig):
    _assert_figure(fig)


def test_groups_only_two_factors_are_not_1():
    """ "it sets both factors that are not 1: the ankle plantarflexors and the toe flexors";
    "every other row x1" (every group, default calibration)."""
    text = page_text(GROUPS)
    assert "it sets both factors that are not 1: the ankle plantarflexors and the toe" in text
    assert "every other row x1." in text
    for sex, age in _bench("groups_table").GROUPS:
        cal = _group_subject(0, sex, age).strength.calibration
        others = {k: v for k, v in cal.items() if k not in (("ankle", "plantarflexion"), TOE)}
        assert others and all(v == 1.0 for v in others.values()), (sex, age, cal)
        assert cal[("ankle", "plantarflexion")] > 1 and cal[TOE] > 1


def test_groups_eccentric_form_decides_only_the_women_over_65():
    """ "with `eccentric="anderson"` the women over 65 have no step at the pattern's own step
    length (proven) ...; the other five groups' speeds are the same with either form"."""
    assert _gcell(6, "female", ">65") == "proven"
    assert _gcell(0, "female", ">65")[0].isdigit()
    for sex, age in _bench("groups_table").GROUPS:
        if (sex, age) != ("female", ">65"):
            assert _gcell(6, sex, age) == _gcell(0, sex, age), (sex, age)


def test_groups_only_young_men_walk_on_the_previous_default():
    """ "On the previous default only the young men had a step. The new calibration alone gives
    every group but the women over 65 one; the sole patch alone gives none but the young
    men's (4.790 km/h)"."""
    for sex, age in _bench("groups_table").GROUPS:
        young_men = (sex, age) == ("male", "18-25")
        assert (_gcell(4, sex, age) != "proven") == young_men
        assert (_gcell(2, sex, age) != "proven") == young_men
        assert (_gcell(3, sex, age) != "proven") == ((sex, age) != ("female", ">65"))
    assert _gcell(2, "male", "18-25") == "4.790"


def _groups_claims():
    claims = []
    for v in range(8):
        claims += [(GROUPS, line) for line in _groups_section(v).values()]
    claims += [(GROUPS, line) for line in _summary_rows().values()]
    claims.append((GROUPS, "(column `k`, the smallest uniform strength factor with a step: "))
    claims.append((GROUPS, "the sole patch alone gives none but the young men's (4.790 km/h)"))
    claims.append(
        (GROUPS, "it sets both factors that are not 1: the ankle plantarflexors and the toe")
    )
    claims.append((GROUPS, "every other row x1."))
    return claims


# ================================================================================================
# docs/model-sensitivity.md: the whole table is benchmarks/sensitivity_model.py's fresh output


@pytest.mark.slow
def test_sensitivity_table_is_the_generators(tmp_path):
    """The benchmark run now (2 min here), writing to a scratch file: every table line equal."""
    bench = _load("sensitivity_model")
    bench.DOCS = tmp_path / "model-sensitivity.md"
    with contextlib.redirect_stdout(io.StringIO()):
        assert bench.main(["--n-grid", "100"]) == 0
    fresh = [ln for ln in bench.DOCS.read_text(encoding="utf-8").splitlines() if ln.startswith("|")]
    page = [ln for ln in _raw(SENSITIVITY).splitlines() if ln.startswith("|")]
    assert page == fresh


SENSITIVITY_CLAIMS = [
    (SENSITIVITY, ln) for ln in _raw(SENSITIVITY).splitlines() if ln.startswith("| ")
]


# ================================================================================================
# docs/grid-convergence.md: the rows test_docs_numbers does not re-solve, and the bottleneck
# section (benchmarks/grid_bottleneck.py run fresh)


@pytest.mark.slow
@pytest.mark.parametrize("n", (400, 800, 1600))
@pytest.mark.parametrize("case", list(_grid_bench().CASES))
def test_grid_page_fine_row_is_a_fresh_solve(case, n):
    """The 400-1600 stage rows (the 50-200 ones: test_docs_numbers), and their change."""
    row = _grid_case_rows(case)[n]
    fresh = _grid_solve(case, n)
    assert not isinstance(fresh, str), (case, n, fresh)
    assert abs(fresh - float(row[2])) <= 0.5e-5 + 1e-9, (case, n, fresh, row[2])
    prev = _grid_solve(case, n // 2)
    change = 100 * (fresh - prev) / prev
    assert abs(change - float(row[3].rstrip(" %"))) <= 0.0005 + 1e-6, (case, n, change)


@functools.cache
def _bottleneck_run() -> dict:
    """``benchmarks/grid_bottleneck.py`` run now (5 min here): per case, its bottleneck's s and
    the rows of its two tables, parsed from its output."""
    bench = _bottleneck_bench()
    names = {id(kw): name for name, kw in bench.CASES.items()}
    solved, real = {}, bench._one

    def one(kwargs, n_grid):  # keep the uniform grids' results (their unrounded speeds)
        result = real(kwargs, n_grid)
        if isinstance(n_grid, int):
            solved[(names[id(kwargs)], n_grid)] = result
        return result

    out = io.StringIO()
    bench._one = one
    try:
        with contextlib.redirect_stdout(out):
            assert bench.main() == 0
    finally:
        bench._one = real
    runs = {}
    for part in out.getvalue().split("\n### ")[1:]:
        name, body = part.split("\n", 1)
        s = float(re.search(r"s = ([0-9.]+)", body).group(1))
        tables = [t for t in body.split("\n\n") if t.startswith("|")]
        uniform = {int(r[0]): r for r in _table_rows(tables[0])}
        other = {(r[0].replace(" m", "m").split(":")[0].split()[0] + ": "
                  + r[0].split(": ")[1].replace(" m", "m").replace("-", "−")): r
                 for r in _table_rows(tables[1])}  # fmt: skip
        speeds = {n: r.average_speed for (c, n), r in solved.items() if c == name.strip()}
        runs[name.strip()] = {"s": s, "uniform": uniform, "other": other, "speeds": speeds}
    return runs


MALE, DRAWN = list(_bottleneck_bench().CASES)
LABELS = {MALE: "The male 55–65", DRAWN: "The drawn man"}


def _bottleneck_page_tables(case):
    section = _grid_section(f"**{LABELS[case]}")
    section = section.split("\n**", 1)[0] if case == MALE else section.split("**What")[0]
    tables = [t for t in section.split("\n\n") if t.startswith("|")]
    return _table_rows(tables[0]), _table_rows(tables[1])


def _num(cell: str) -> float:
    return float(cell.replace("−", "-").split()[0])


def _same(page: str, fresh: str) -> bool:
    """A page number against a fresh one at the page's printed precision."""
    p, f = _num(page), _num(fresh)
    mant = page.replace("−", "-").split()[0].lower().partition("e")
    digits = len(mant[0].partition(".")[2])
    unit = 10.0 ** (int(mant[2]) if mant[2] else 0)
    return abs(p - f) <= 0.5 * 10.0**-digits * unit + 1e-12


@pytest.mark.slow
@pytest.mark.parametrize("case", [MALE, DRAWN])
def test_grid_page_bottleneck_tables_are_the_generators(case):
    """Both tables of each case against the benchmark's fresh output: stage counts, speeds and
    errors at the page's precision, and the nearest grid point of the uniform table."""
    run = _bottleneck_run()[case]
    uniform, other = _bottleneck_page_tables(case)
    assert [int(r[0]) for r in uniform] == list(run["uniform"])
    for r in uniform:
        f = run["uniform"][int(r[0])]
        assert r[1] == f[1] and _same(r[2], f[2]), (r, f)
        if r[3]:
            assert _same(r[3], f[3]), (r, f)
        if len(r) > 4 and r[4] and not r[4].startswith("("):
            assert _same(r[4], f[4]), (r, f)
    assert len(other) == len(run["other"])
    for r, f in zip(other, run["other"].values(), strict=True):
        assert r[1] == f[1] and _same(r[2], f[2]) and _same(r[3], f[3]), (r, f)


def _bottleneck_speeds(case) -> dict[int, float]:
    """The uniform grids' speeds [m/s], unrounded."""
    return _bottleneck_run()[case]["speeds"]


GRID_FIGURES = [
    Figure(GRID, "against a true error of {1.1e-4} (a factor 4.8 low",
           lambda: _bottleneck_error(MALE, 200), tol=0.05e-4, slow=True),
    Figure(GRID, "against a true error of 1.1e-4 (a factor {4.8} low",
           lambda: _bottleneck_error(MALE, 200) / _doubled_estimate(MALE, 200, 400), slow=True),
    Figure(GRID, "3.2e-4 against 1.26e-4 ({2.5} times)", lambda: _doubled_estimate(DRAWN, 100, 200)
           / -_bottleneck_error(DRAWN, 100), slow=True),
    Figure(GRID, "binding (s = {0.9653} on 3200 stages)",
           lambda: _bottleneck_run()[MALE]["s"], slow=True),
    Figure(GRID, "near the end of double support (s = {0.2188} on 3200 stages",
           lambda: _bottleneck_run()[DRAWN]["s"], slow=True),
    Figure(GRID, "their speeds agree to {2e-5} and keep", lambda: (lambda v: (max(v) - min(v))
           / min(v))([_bottleneck_speeds(MALE)[n] for n in (200, 400, 800)]), tol=0.5e-5,
           slow=True),
    Figure(GRID, "and the speed drops by {8e-5}", lambda: 1 - _bottleneck_speeds(MALE)[1600]
           / _bottleneck_speeds(MALE)[800], tol=0.5e-5, slow=True),
    Figure(GRID, "stages from the doubled grid was therefore {2.3e-5} against",
           lambda: _doubled_estimate(MALE, 200, 400), tol=0.05e-5, slow=True),
    Figure(GRID, "on this section's model {3.2e-4} against 1.26e-4",
           lambda: _doubled_estimate(DRAWN, 100, 200), tol=0.05e-4, slow=True),
    Figure(GRID, "on this section's model 3.2e-4 against {1.26e-4}",
           lambda: -_bottleneck_error(DRAWN, 100), tol=0.005e-4, slow=True),
    Figure(THEORY, "200 stages was {2.3e-5} against an error of 1.1e-4",
           lambda: _doubled_estimate(MALE, 200, 400), tol=0.05e-5, slow=True),
    Figure(THEORY, "200 stages was 2.3e-5 against an error of {1.1e-4}",
           lambda: _bottleneck_error(MALE, 200), tol=0.05e-4, slow=True),
    Figure(THEORY, "(his bottleneck sits {2.9e-4} from a grid point",
           lambda: abs(_nearest_offset(MALE, 200)), tol=0.05e-4, slow=True),
    Figure(THEORY, "on 100 stages {3.2e-4} against 1.26e-4.",
           lambda: _doubled_estimate(DRAWN, 100, 200), tol=0.05e-4, slow=True),
    Figure(THEORY, "on 100 stages 3.2e-4 against {1.26e-4}.",
           lambda: -_bottleneck_error(DRAWN, 100), tol=0.005e-4, slow=True),
    Figure(GRID, "with an observed order of {1.9}, as if", lambda: math.log2(
           abs(_bottleneck_speeds(MALE)[200] - _bottleneck_speeds(MALE)[400])
           / abs(_bottleneck_speeds(MALE)[400] - _bottleneck_speeds(MALE)[800])), tol=0.15,
           slow=True),
    Figure(GRID, "estimate 1.06e-4 against {1.13e-4} (8N, 1624 stages)",
           lambda: _true_error(MALE, 203), tol=0.005e-4, slow=True),
    Figure(GRID, "estimate 1.49e-4 against {1.25e-4} (800 stages)",
           lambda: _true_error(DRAWN, 100), tol=0.005e-4, slow=True),
]  # fmt: skip


def _bottleneck_error(case, n):
    """The error of the n-stage speed against the 3200-stage one, from the fresh speeds."""
    v = _bottleneck_speeds(case)
    return v[n] / v[3200] - 1


def _nearest_offset(case, n):
    return float(re.search(r"\(([-+0-9.e]+)\)", _bottleneck_run()[case]["uniform"][n][4]).group(1))


def _errors_near_100(case):
    """The errors against 3200 stages of the grids of about 100 stages (100 and 2 m, 2 m +- 1
    from it; the others are from 200), from the benchmark's fresh output."""
    run = _bottleneck_run()[case]
    other = [_num(r[3]) for r in run["other"].values() if r[0].startswith("100")]
    return [_num(run["uniform"][100][3]), *other]


def _doubled_estimate(case, n, m):
    from topp_human.solver.grid import grid_error

    v = _bottleneck_speeds(case)
    return grid_error(v[n], v[m], ratio=m / n)


@functools.cache
def _true_error(case, n):
    """The result's error against the 8N solve (the page: 1624 and 800 stages)."""
    from test_docs_numbers import _bottleneck

    result = _bottleneck(case, None, grid_tolerance=1e-3)
    assert result.s.size - 1 == n
    reference = _bottleneck(case, 8 * n)
    return abs(result.average_speed / reference.average_speed - 1)


@pytest.mark.parametrize("fig", _check(GRID_FIGURES))
def test_grid_figure_is_the_tools(fig):
    _assert_figure(fig)


SAME_DSP = (
    "the same speed to 3e-6 (47 / 52 / 101 and 47 / 51 / 99; 95 / 104 / 201 and 95 / 105 / 203)"
)


@pytest.mark.slow
def test_grid_page_bottleneck_prose_is_the_tables():
    """The male's nested grids (101, 202 and 404 SSP_FR stages) share the nearest grid point
    0.96502, the 1600 grid (807 stages) does not; the drawn man's grids with the same DSP
    stages have the same speed to 3e-6; his 2 m + 1 check from 100 has the error -1.3e-5."""
    text = page_text(GRID)
    assert "nested in SSP_FR (101, 202 and 404 stages) and share the grid point 0.96502" in text
    assert "The 1600 grid (807 stages, not 808)" in text
    male = _bottleneck_run()[MALE]["uniform"]
    for n, k in ((200, 101), (400, 202), (800, 404)):
        assert male[n][1].split(" / ")[2] == str(k) and male[n][4].startswith("0.96502"), male[n]
    assert male[1600][1].split(" / ")[2] == "807" and not male[1600][4].startswith("0.96502")
    assert (
        "the same speed to 3e-6 (47 / 52 / 101 and 47 / 51 / 99; 95 / 104 / 201 and 95 / 105 / 203)"
        in text
    )
    run = _bottleneck_run()[DRAWN]
    speeds = {r[1]: float(r[2]) for r in [*run["uniform"].values(), *run["other"].values()]}
    for a, b in (("47 / 52 / 101", "47 / 51 / 99"), ("95 / 104 / 201", "95 / 105 / 203")):
        assert abs(speeds[a] / speeds[b] - 1) <= 3e-6, (a, b)
    assert "because the check (−1.3e-5) is one of the good grids" in text
    check = next(r for r in run["other"].values() if r[1] == "49 / 53 / 101")
    assert _same("−1.3e-5", check[3]), check


def _grid_claims():
    """The tables test_docs_numbers re-solves or checks against the CSV (rows without their solve
    time), the summary and one-phase tables, and the bottleneck section's tables."""
    claims = []
    for case in _grid_bench().CASES:
        for r in _grid_case_rows(case).values():
            claims.append((GRID, "| " + " | ".join(r[:4]) + " |"))
    for title in ("| case | step from N |", "| doubled phase |"):
        claims += [(GRID, "| " + " | ".join(r) + " |") for r in _table_rows(_grid_section(title))]
    for case in (MALE, DRAWN):
        for table in _bottleneck_page_tables(case):
            claims += [(GRID, "| " + " | ".join(r) + " |") for r in table]
    return claims


GRID_TEXT_CLAIMS = [
    # test_docs_numbers.test_grid_page_default_doubling_and_coarse_failure
    (GRID, "doubling it changes the speed by +0.028 %"),
    (GRID, "the re-check's `contact` family at 5.2 %"),
    # test_docs_numbers.test_grid_page_bottleneck_estimates_are_fresh
    (GRID, "100 → 203 (49 / 53 / 101) → 409 (99 / 107 / 203)"),
    (GRID, "the result on 203 stages has the estimate 1.06e-4"),
    (GRID, "The drawn man's result stays on 100 stages, with the estimate 1.49e-4"),
    # test_grid_page_bottleneck_prose_is_the_tables
    (GRID, "nested in SSP_FR (101, 202 and 404 stages) and share the grid point 0.96502"),
    (GRID, "The 1600 grid (807 stages, not 808)"),
    (GRID, SAME_DSP),
    (GRID, "because the check (−1.3e-5) is one of the good grids"),
    # test_second_order_ratio below
    (GRID, "the step time's error falls by 3.99 and 4.00 per doubling"),
]


# ================================================================================================
# docs/theory.md


def _trapezoid_ratios():
    """The analytic case of test_engine (s̈ <= 1 + s): error ratios per doubling."""
    from test_engine import _time, _trap_stages

    from topp_human.solver.passes import LPBackend, controllable_sets, forward_pass

    be, errors = LPBackend(), []
    for n in (10, 20, 40):
        st = _trap_stages(n, lambda s: 1.0 + s)
        K, _ = controllable_sets(st, (0.0, 1e4), be)
        errors.append(_time(forward_pass(st, 1.0, K, be).x, st.delta) / math.log(2.0) - 1.0)
    return [a / b for a, b in zip(errors, errors[1:], strict=False)]


@pytest.mark.parametrize("page", [THEORY, GRID])
def test_second_order_ratio(page):
    """The page: "the error falls by 3.99 and 4.00 per doubling" (10, 20 and 40 stages)."""
    assert "error falls by 3.99 and 4.00 per doubling" in page_text(page)
    for ratio, quoted in zip(_trapezoid_ratios(), (3.99, 4.00), strict=True):
        assert abs(ratio - quoted) <= 0.005 + 1e-9, ratio


def _climb_changes():
    """max |Δṡ| / ṡ between the climb's iterates (iterate 0 is the start)."""
    sd = [np.sqrt(it.profile.x) for it in _climb_055()[1]]
    return [float(np.max(np.abs(b - a) / b)) for a, b in zip(sd, sd[1:], strict=False)]


@functools.cache
def _solve_055(**kw):
    return th.solve(**AT_055, **kw)


def _envelope_gap():
    from test_docs_numbers import _envelope_speed_055

    return _envelope_speed_055() / kmh(**AT_055) - 1


def _socp_gap():
    return abs(_solve_055(engine="socp").average_speed / _climb_055()[0].average_speed - 1)


@functools.cache
def _contact_recheck(**kwargs):
    """The largest contact violation between grid points of a solve [%] (Result.verify)."""
    return 100 * th.solve(**kwargs).verify()["contact"]


def _violation_055(n):
    """The largest torque violation between grid points at D_s = 0.55 m on n stages."""
    res = th.solve(**{**AT_055, "n_grid": n})
    return res.verify()["torque"]


def _eccentric_peaks(joint=None, action=None):
    from topp_human.subject.anderson import anderson_table

    return [r.eccentric_peak for r in anderson_table()
            if joint in (None, r.joint) and action in (None, r.action)
            and math.isfinite(r.eccentric_peak)]  # fmt: skip


def _anderson_rows():
    from topp_human.subject.anderson import anderson_table

    return anderson_table()


@functools.cache
def _orders_from_csv():
    """The observed order log2(|v_N - v_2N| / |v_2N - v_4N|) of every case of the grid CSV."""
    import csv

    with GRID_CSV.open(newline="") as fh:
        data = [r for r in csv.DictReader(fh) if r["speed [km/h]"]]
    orders = []
    for case in {r["case"] for r in data}:
        v = {int(r["N"]): float(r["speed [km/h]"]) for r in data if r["case"] == case}
        for n in sorted(v):
            if 4 * n in v and v[2 * n] != v[4 * n]:
                orders.append(math.log2(abs(v[n] - v[2 * n]) / abs(v[2 * n] - v[4 * n])))
    return min(orders), max(orders)


def _unknowns(foot, phase, rear_toe="rolling"):
    """The unknowns w of a phase (columns of A) on the default path."""
    from topp_human.dynamics import PlanarHumanModel
    from topp_human.dynamics.phases import phase_dynamics

    sub = th.Subject(foot=foot) if foot is not None else th.Subject()
    path = th.step_path(sub, rear_toe=rear_toe)
    mid = np.array([0.5 * (a + b) for name, a, b in path.phases if name == phase])
    return phase_dynamics(PlanarHumanModel.from_subject(sub), path, phase, mid).A.shape[2]


POINT = th.FootGeometry(heel_depth=0.0, ball_depth=0.0)
#: Equations of motion per phase (the model's coordinates).
N_EQ = 11


def _lp_size(foot, phase, rear_toe="rolling"):
    """Variables of a backward-pass stage LP: u, x, d and the free force components at both
    ends, k = unknowns - equations."""
    return 3 + 2 * (_unknowns(foot, phase, rear_toe) - N_EQ)


THEORY_FIGURES = [
    Figure(THEORY, "A is square in single support ({11} unknowns, 11 equations)",
           lambda: _unknowns(POINT, "SSP_FF")),
    Figure(THEORY, "In double support there are {12} unknowns with the default rolling rear",
           lambda: _unknowns(POINT, "DSP")),
    Figure(THEORY, "toe and {13} with the paper's flat one",
           lambda: _unknowns(POINT, "DSP", "flat")),
    Figure(THEORY, "{14} unknowns in DSP (three free; 15 with the flat",
           lambda: _unknowns(None, "DSP")),
    Figure(THEORY, "(three free; {15} with the flat rear toe)",
           lambda: _unknowns(None, "DSP", "flat")),
    Figure(THEORY, "for the default subject {3} in SSP_FF, 5 in SSP_FR and 9 in DSP",
           lambda: _lp_size(None, "SSP_FF")),
    Figure(THEORY, "for the default subject 3 in SSP_FF, {5} in SSP_FR and 9 in DSP",
           lambda: _lp_size(None, "SSP_FR")),
    Figure(THEORY, "for the default subject 3 in SSP_FF, 5 in SSP_FR and {9} in DSP",
           lambda: _lp_size(None, "DSP")),
    Figure(THEORY, "flat rear toe {3} in single support and 7 in DSP)",
           lambda: _lp_size(POINT, "SSP_FR", "flat")),
    Figure(THEORY, "flat rear toe 3 in single support and {7} in DSP)",
           lambda: _lp_size(POINT, "DSP", "flat")),
    Figure(THEORY, "and {12} in SSP_FR (one free)", lambda: _unknowns(None, "SSP_FR")),
    Figure(THEORY, "solve's estimate on 100 stages (24 / 26 / 50) is {3.8e-4}",
           lambda: default().grid_error, tol=0.05e-4),
    Figure(THEORY, "varies between −{1.9} and 6.4 on the cases", lambda: -_orders_from_csv()[0]),
    Figure(THEORY, "varies between −1.9 and {6.4} on the cases", lambda: _orders_from_csv()[1]),
    Figure(THEORY, "the result has at most {409}, its check 821",
           lambda: _check_sequence()[1]),
    Figure(THEORY, "the result has at most 409, its check {821}",
           lambda: _check_sequence()[2]),
    Figure(THEORY, "(default subject at D_s = 0.55 m, 100 stages: within {2e-9})",
           _socp_gap, tol=2e-9),
    Figure(THEORY, "agree on the step time to within {2e-9} (default subject, 0.55 m)",
           _socp_gap, tol=2e-9),
    Figure(THEORY, "the velocity envelope bounds the gap: {1.1e-5} for the default subject",
           _envelope_gap, tol=0.05e-5),
    Figure(THEORY, "changes {1.4e-3}, then 2.9e-7", lambda: _climb_changes()[0], tol=0.05e-3),
    Figure(THEORY, "changes 1.4e-3, then {2.9e-7}", lambda: _climb_changes()[1], tol=0.05e-7),
    Figure(THEORY, "(the smallest ratio C5/C4 is {2.0}, hip extensors)",
           lambda: min(r.C5 / r.C4 for r in _anderson_rows() if r.joint == "hip"
                       and r.action == "extension"), tol=0.05),
    Figure(THEORY, "finite for {30} of the 36 rows", lambda: len(_eccentric_peaks())),
    Figure(THEORY, "finite for 30 of the {36} rows", lambda: len(_anderson_rows())),
    Figure(THEORY, "({1.000} to 1.461: hip", lambda: min(_eccentric_peaks())),
    Figure(THEORY, "(1.000 to {1.461}: hip", lambda: max(_eccentric_peaks())),
    Figure(THEORY, "hip {1.000}-1.331", lambda: min(_eccentric_peaks("hip"))),
    Figure(THEORY, "hip 1.000-{1.331}", lambda: max(_eccentric_peaks("hip"))),
    Figure(THEORY, "knee {1.000}-1.428", lambda: min(_eccentric_peaks("knee"))),
    Figure(THEORY, "knee 1.000-{1.428}", lambda: max(_eccentric_peaks("knee"))),
    Figure(THEORY, "dorsiflexors {1.313}-1.461",
           lambda: min(_eccentric_peaks("ankle", "dorsiflexion"))),
    Figure(THEORY, "dorsiflexors 1.313-{1.461}",
           lambda: max(_eccentric_peaks("ankle", "dorsiflexion"))),
    Figure(THEORY, "For the {30} bounded rows", lambda: len(_eccentric_peaks())),
    Figure(THEORY, "(factor up to {1.46}, and without bound", lambda: max(_eccentric_peaks())),
    Figure(THEORY, "M = 2N + 3, r ≈ {2.03})", lambda: _check_sequence()[0] / 100),
    Figure(THEORY, "have errors from −{1.3e-4} to +1.1e-4", lambda: -min(_errors_near_100(DRAWN)),
           tol=0.05e-4, slow=True),
    Figure(THEORY, "have errors from −1.3e-4 to +{1.1e-4}", lambda: max(_errors_near_100(DRAWN)),
           tol=0.05e-4, slow=True),
    Figure(GRID, "the error ranges over −{1.3e-4} to +1.1e-4 with the grid",
           lambda: -min(_errors_near_100(DRAWN)), tol=0.05e-4, slow=True),
    Figure(GRID, "the error ranges over −1.3e-4 to +{1.1e-4} with the grid",
           lambda: max(_errors_near_100(DRAWN)), tol=0.05e-4, slow=True),
    Figure(THEORY, "between grid points is {3.9e-3}, 1.2e-3", lambda: _violation_055(100),
           tol=0.05e-3),
    Figure(THEORY, "3.9e-3, {1.2e-3}, 3.2e-4", lambda: _violation_055(200), tol=0.05e-3),
    Figure(THEORY, "1.2e-3, {3.2e-4} and 8.4e-5", lambda: _violation_055(400), tol=0.05e-4,
           slow=True),
    Figure(THEORY, "3.2e-4 and {8.4e-5} at 100", lambda: _violation_055(800), tol=0.05e-5,
           slow=True),
    # the re-check reads every family from one force distribution per point (2026-12-24)
    Figure(THEORY, "goes from 0.27 % to {0.47} % and on the flat",
           lambda: _contact_recheck(torque_limits="isometric")),
    Figure(THEORY, "rear toe from 1.97 % to {2.78} %, all within",
           lambda: _contact_recheck(rear_toe="flat")),
]  # fmt: skip


def _check_sequence():
    """The default grid's stages, then its first two check grids' (2 m + 1 per phase)."""
    from topp_human.solver.assembly import make_grid
    from topp_human.solver.grid import check_grid

    path = default().path
    grid = {p[0]: g.size - 1 for p, g in zip(path.phases, make_grid(path, 100), strict=True)}
    out = []
    for _ in range(3):
        grid = check_grid(path, grid)
        out.append(sum(grid.values()))
    return out


@pytest.mark.parametrize("fig", _check(THEORY_FIGURES))
def test_theory_figure_is_the_tools(fig):
    _assert_figure(fig)


def test_theory_default_grid_and_solve_counts():
    """The default solve's grid (24 / 26 / 50 stages), and the climb's 4 solves against the
    tangent iteration's 5, at D_s = 0.55 m."""
    from topp_human.solver.assembly import make_grid

    text = page_text(THEORY)
    assert "estimate on 100 stages (24 / 26 / 50)" in text
    path = default().path
    assert [g.size - 1 for g in make_grid(path, 100)] == [24, 26, 50]
    assert "4 solves in all (static, start, two climbs) against 5 for the tangent" in text
    assert _climb_055()[0].iterations == 4 and len(_climb_055()[1]) == 3
    assert _solve_055(fixed_point="tangent").iterations == 5
    # the second change is below tol: the climb stops on it
    assert _climb_changes()[1] < 1e-6 < _climb_changes()[0]


def _grid_error_rows():
    """The page's grid-error table: case -> its row."""
    table = _table_rows(page_text_raw_section(THEORY, "| case | result's grid |"))
    return {r[0]: r for r in table}


def page_text_raw_section(page, head):
    text = _raw(page)
    start = text.index(head)
    end = text.find("\n\n", start)
    return text[start:end]


@functools.cache
def _against_8n(label):
    from test_grid_error import CASES, NON_MONOTONE

    kwargs = {**CASES, "drawn >65, 80.3 kg, 1.62 m": NON_MONOTONE}[GRID_ERROR_CASES[label]]
    result = th.solve(**kwargs)
    n = (len(result.s) - 1) // result.steps
    ref = th.solve(**{**kwargs, "n_grid": 8 * n, "grid_tolerance": None, "explain": False})
    return result, n, abs(result.average_speed / ref.average_speed - 1)


GRID_ERROR_CASES = {
    "default": "default",
    "isometric limits": "isometric",
    "flat rear toe": "flat rear toe",
    "male 55–65, 0.6 m": "male 55-65, 0.6 m",
    "drawn >65, 80.3 kg, 1.62 m": "drawn >65, 80.3 kg, 1.62 m",
}


@pytest.mark.slow
@pytest.mark.parametrize("label", list(GRID_ERROR_CASES))
def test_theory_grid_error_row_is_fresh(label):
    """The table of "Judging it": the result's grid, its estimate, its error against 8N and
    their ratio, for tests/test_grid_error.py's cases, solved now."""
    row = _grid_error_rows()[label]
    result, n, error = _against_8n(label)
    counts = " / ".join(
        str(int(np.sum((result.s >= a - 1e-12) & (result.s <= b + 1e-12))) - 1)
        for _, a, b in result.path.phases
    )
    assert row[1] in (f"{n} ({counts})", f"{counts} ({n})", str(n)), (row[1], n, counts)
    assert _same(row[2], f"{result.grid_error}"), (row, result.grid_error)
    assert _same(row[3], f"{error}"), (row, error)
    assert _same(row[4], f"{result.grid_error / error}"), (row, result.grid_error / error)


THEORY_CLAIMS = [
    (THEORY, "error falls by 3.99 and 4.00 per doubling"),  # test_second_order_ratio
    # test_theory_default_grid_and_solve_counts
    (THEORY, "estimate on 100 stages (24 / 26 / 50)"),
    (THEORY, "4 solves in all (static, start, two climbs) against 5 for the tangent"),
    *[(THEORY, f"| {label} |") for label in GRID_ERROR_CASES],
]


def _theory_table_claims():
    return [(THEORY, "| " + " | ".join(r) + " |") for r in _grid_error_rows().values()]


# ================================================================================================
# docs/step-path.md: the fidelity figures (StepPath.fidelity, degrees and cm)


@functools.cache
def _fidelity(**kw):
    if kw.pop("kinematic", False):
        return th.solve(path_fit="kinematic", n_grid=100, grid_tolerance=None,
                        explain=False).path.fidelity()  # fmt: skip
    return th.step_path(**kw).fidelity()


def _rows(fid, names):
    return [r for r in fid.rows if r.name in names]


def _deg(x):
    return math.degrees(x)


LEGS = ("knee_r", "knee_l", "ankle_r", "ankle_l")
HIPS = ("hip_r", "hip_l")
ANGLES = HIPS + LEGS
RECORDED = ("hip_r (recorded)", "hip_l (recorded)")


def _stat(kw, names, what, agg):
    return agg(_deg(getattr(r, what)) for r in _rows(_fidelity(**kw), names))


def _row(kw, name):
    return next(r for r in _fidelity(**kw).rows if r.name == name)


D, THIGH, KIN = (), (("hip_reference", "thigh"),), (("kinematic", True),)


def _kw(t):
    return dict(t)


STEP_FIGURES = [
    Figure(STEP_PATH, "the knees and ankles are within {1.7}-4.2° RMS",
           lambda: _stat({}, LEGS, "rms", min)),
    Figure(STEP_PATH, "the knees and ankles are within 1.7-{4.2}° RMS",
           lambda: _stat({}, LEGS, "rms", max)),
    Figure(STEP_PATH, "RMS and {10.3}° max of the pattern", lambda: _stat({}, LEGS, "max", max)),
    Figure(STEP_PATH, "the hips {6.7}° RMS (stance)", lambda: _deg(_row({}, "hip_r").rms)),
    Figure(STEP_PATH, "and {4.3}° RMS (the other leg)", lambda: _deg(_row({}, "hip_l").rms)),
    Figure(STEP_PATH, "(the other leg), {10.9}° max", lambda: _stat({}, HIPS, "max", max)),
    Figure(STEP_PATH, "before its heel strike ({10.3}° at s = 0.945)",
           lambda: _deg(_row({}, "ankle_l").max)),
    Figure(STEP_PATH, "before its heel strike (10.3° at s = {0.945})",
           lambda: _row({}, "ankle_l").s_at_max),
    Figure(STEP_PATH, "in late single support ({7.1}° at s = 0.879)",
           lambda: _deg(_row({}, "ankle_r").max)),
    Figure(STEP_PATH, "in late single support (7.1° at s = {0.879})",
           lambda: _row({}, "ankle_r").s_at_max),
    Figure(STEP_PATH, "the hips are then within {2.1}° RMS, 4.0° max",
           lambda: _stat(_kw(THIGH), HIPS, "rms", max)),
    Figure(STEP_PATH, "the hips are then within 2.1° RMS, {4.0}° max",
           lambda: _stat(_kw(THIGH), HIPS, "max", max)),
    Figure(STEP_PATH, "hip channel is missed by {7.8}° RMS, 12.7° max",
           lambda: _stat(_kw(THIGH), RECORDED, "rms", max)),
    Figure(STEP_PATH, "hip channel is missed by 7.8° RMS, {12.7}° max",
           lambda: _stat(_kw(THIGH), RECORDED, "max", max)),
    Figure(STEP_PATH, "and the ankles by {4.1}° RMS, 9.3° max",
           lambda: _stat(_kw(THIGH), ("ankle_r", "ankle_l"), "rms", max)),
    Figure(STEP_PATH, "and the ankles by 4.1° RMS, {9.3}° max",
           lambda: _stat(_kw(THIGH), ("ankle_r", "ankle_l"), "max", max)),
    Figure(STEP_PATH, "ankle angle within {3.2}° RMS and 5.8° max",
           lambda: _stat(_kw(KIN), ANGLES, "rms", max)),
    Figure(STEP_PATH, "ankle angle within 3.2° RMS and {5.8}° max",
           lambda: _stat(_kw(KIN), ANGLES, "max", max)),
    Figure(STEP_PATH, "the recorded hip channel missed by {7.4}° RMS, 10.2° max",
           lambda: _stat(_kw(KIN), RECORDED, "rms", max)),
    Figure(STEP_PATH, "the recorded hip channel missed by 7.4° RMS, {10.2}° max",
           lambda: _stat(_kw(KIN), RECORDED, "max", max)),
    Figure(STEP_PATH, "lies {6.8} cm below the model's hip joint",
           lambda: 100 * _row({}, "hip_height").rms),
    Figure(STEP_PATH, "its shape is followed within {0.49} cm RMS",
           lambda: 100 * _row({}, "hip_height (shape)").rms),
    Figure(STEP_PATH, "fit; {6.9} cm and 0.45 cm on the kinematic fit)",
           lambda: 100 * _row(_kw(KIN), "hip_height").rms),
    Figure(STEP_PATH, "fit; 6.9 cm and {0.45} cm on the kinematic fit)",
           lambda: 100 * _row(_kw(KIN), "hip_height (shape)").rms),
    Figure(STEP_PATH, "the rear knee misses the pattern by {20}° at toe-off",
           lambda: _deg(_row({"rear_toe": "flat"}, "knee_l").max), tol=0.5),
    Figure(STEP_PATH, "and both ankles by {12}° (2026-12-23",
           lambda: _stat({"rear_toe": "flat"}, ("ankle_r", "ankle_l"), "max", max), tol=0.5),
    Figure(STEP_PATH, "the worst joint is {4.5}° RMS (the stance hip",
           lambda: _stat({"step_length": 0.60}, ANGLES, "rms", max), slow=True),
    Figure(STEP_PATH, "/ {8.4}° max (the rear ankle) at 0.60 m",
           lambda: _deg(_row({"step_length": 0.60}, "ankle_l").max), slow=True),
    Figure(STEP_PATH, "at 0.60 m and {4.3}° RMS (the stance ankle)",
           lambda: _deg(_row({"step_length": 0.55}, "ankle_r").rms), slow=True),
    Figure(STEP_PATH, "/ {9.7}° max (the rear ankle) at 0.55 m",
           lambda: _deg(_row({"step_length": 0.55}, "ankle_l").max), slow=True),
    Figure(STEP_PATH, "toe joint | 0.72 ({0.129} m ahead of the ankle)",
           lambda: th.Subject().foot_geometry.toe_forward * th.Subject().foot.length),
    Figure(STEP_PATH, "ankle height | 0.25 ({0.0395} H)",
           lambda: th.Subject().foot_geometry.ankle_height * th.Subject().foot.length / 1.70,
           tol=0.00005 + 1e-9),
    Figure(STEP_PATH, "({0.706} m for the default subject", lambda: default().path.step_length),
    Figure(STEP_PATH, "now has cost {3.1460} (before: 3.1735",
           lambda: _continued(_stored_length("male", 0.6829), "cost"), slow=True),
    Figure(STEP_PATH, "and its step {6.647} km/h, level",
           lambda: _continued(_stored_length("male", 0.6829), "kmh"), slow=True),
    Figure(STEP_PATH, "with its neighbours, {6.647} at 0.679 m",
           lambda: _stored_status("male", 0.679)),
    Figure(STEP_PATH, "and {6.643} at 0.6893 m (before", lambda: _stored_status("male", 0.6893)),
    Figure(STEP_PATH, "(before: {6.528}, a dip of 1.8 %)", lambda: _stored_status("male", 0.6829)),
    Figure(STEP_PATH, "(before: 6.528, a dip of {1.8} %)",
           lambda: 100 * _dip("male", "18-25", 0.6829)),
]  # fmt: skip


@pytest.mark.parametrize("fig", _check(STEP_FIGURES))
def test_step_path_figure_is_the_tools(fig):
    _assert_figure(fig)


def test_step_path_stance_hip_misses_its_target():
    """ "the stance hip misses the 5° RMS target, within the 12° bound"."""
    assert "the stance hip misses the 5° RMS target, within the 12° bound" in page_text(STEP_PATH)
    hip = _deg(_row({}, "hip_r").rms)
    assert 5 < hip and _stat({}, ANGLES, "max", max) < 12


# ================================================================================================
# docs/validation.md: the prose against the stored predictions, which are re-solved here


PREDICTED = json.loads((ROOT / "docs" / "validation-predicted.json").read_text(encoding="utf-8"))


def _pred(sex, age="18-25"):
    return next(p for p in PREDICTED["predictions"] if (p["sex"], p["age group"]) == (sex, age))


def _stored_status(sex, d, age="18-25"):
    """The stored speed [km/h] of the sweep at step length d (to 0.5 mm)."""
    st = next(s for s in _pred(sex, age)["statuses"] if abs(s[0] - d) < 5e-4)
    return 3.6 * st[2]


def _stored_length(sex, d, age="18-25"):
    """The stored sweep's step length [m] nearest to d (the page rounds it)."""
    return next(s[0] for s in _pred(sex, age)["statuses"] if abs(s[0] - d) < 5e-4)


@functools.cache
def _continued(d, what):
    """The continued fit at d (60 stages): its step's speed [km/h] or its fit's cost."""
    res = th.solve(step_length=d, n_grid=60, grid_tolerance=None, path_fit="continued",
                   explain=False)  # fmt: skip
    return 3.6 * res.average_speed if what == "kmh" else res.path.fit.cost


@pytest.mark.slow
@pytest.mark.parametrize("which", ["pattern's own", "fastest"])
@pytest.mark.parametrize(("sex", "age"), _bench("groups_table").GROUPS)
def test_stored_prediction_is_fresh(sex, age, which):
    """Every group's stored speeds (the page's table) at the stored step lengths, re-solved
    with the table's settings: equal to the fixed point's 1e-6 (tests/test_validation_page.py
    does the young men's in the fast selection)."""
    pred = _pred(sex, age)
    subject = th.Subject(mass=pred["mass [kg]"], height=pred["height [m]"], sex=sex,
                         age_group=age)  # fmt: skip
    if which == "fastest":
        d, speed = pred["step length [m]"], pred["speed [m/s]"]
    else:
        d, speed = pred["pattern step length [m]"], pred["speed at pattern step length [m/s]"]
    r = th.solve(subject, step_length=d, n_grid=PREDICTED["n_grid"], grid_tolerance=None)
    assert r.average_speed == pytest.approx(speed, rel=1e-6)


def _fastest(key):
    return [p[key] for p in PREDICTED["predictions"]]


def _own_ratio():
    return [p["step length [m]"] / p["pattern step length [m]"] for p in PREDICTED["predictions"]]


def _within_own():
    return max(abs(p["speed [m/s]"] / p["speed at pattern step length [m/s]"] - 1)
               for p in PREDICTED["predictions"])  # fmt: skip


def _calibration_70(sex, row=("ankle", "plantarflexion")):
    return th.Subject(sex=sex).strength.calibration[row]


@functools.cache
def _valid_range():
    with pytest.raises(th.PathError) as info:
        th.step_path(step_length=2.0)
    lo, hi = re.search(r"about \[([0-9.]+), ([0-9.]+)\] m", str(info.value)).groups()
    return float(lo), float(hi)


@functools.cache
def _recheck(d, n):
    """The contact family's violation between grid points of the default subject at d."""
    try:
        return th.solve(step_length=d, n_grid=n, grid_tolerance=None, explain=False).verify()[
            "contact"
        ], None
    except th.VerificationError as exc:
        found = re.search(r"'contact': ([0-9.e-]+)", str(exc))
        return float(found.group(1)), str(exc)


KMH = 3.6
VALIDATION_FIGURES = [
    Figure(VALIDATION, "D_s of about {0.14} to 0.77 m", lambda: _valid_range()[0]),
    Figure(VALIDATION, "D_s of about 0.14 to {0.77} m", lambda: _valid_range()[1]),
    Figure(VALIDATION, "step length is {0.706} m): above 0.77 m",
           lambda: default().path.step_length),
    Figure(VALIDATION, "and below {0.14} m the estimate of the reach ends",
           lambda: _valid_range()[0]),
    Figure(VALIDATION, "the predictions are {1.32}-1.47 times faster",
           lambda: min(_table_column("ratio to normal"))),
    Figure(VALIDATION, "the predictions are 1.32-{1.47} times faster",
           lambda: max(_table_column("ratio to normal"))),
    Figure(VALIDATION, "Against the normal speeds, {11} of the 15 pairs",
           lambda: _table_pairs()[0]),
    Figure(VALIDATION, "Against the normal speeds, 11 of the {15} pairs",
           lambda: _table_pairs()[1]),
    Figure(VALIDATION, "step length is 0.706 m): above {0.77} m", lambda: _valid_range()[1]),
    Figure(VALIDATION, "the legs' reach caps the step at {0.77} m", lambda: _valid_range()[1]),
    Figure(VALIDATION, "The fastest steps are at {0.666}-0.689 m",
           lambda: min(_fastest("step length [m]"))),
    Figure(VALIDATION, "The fastest steps are at 0.666-{0.689} m",
           lambda: max(_fastest("step length [m]"))),
    Figure(VALIDATION, "({0.94}-0.98 times the pattern's own)", lambda: min(_own_ratio())),
    Figure(VALIDATION, "(0.94-{0.98} times the pattern's own)", lambda: max(_own_ratio())),
    Figure(VALIDATION, "own), {5.97} km/h (women over", lambda: KMH * min(_fastest("speed [m/s]"))),
    Figure(VALIDATION, "65) to {6.89} km/h (young women), within 1 %",
           lambda: KMH * max(_fastest("speed [m/s]"))),
    Figure(VALIDATION, "(young women), within {1} % of the speed", lambda: 100 * _within_own(),
           tol=0.5),
    Figure(VALIDATION, "fastest step, {6.65} km/h, is 0.73",
           lambda: KMH * _pred("male")["speed [m/s]"]),
    Figure(VALIDATION, "6.65 km/h, is {0.73} of their measured maximum (9.12 km/h",
           lambda: KMH * _pred("male")["speed [m/s]"] / 9.12),
    Figure(VALIDATION, "the women over 65's, {5.97} km/h, is 0.95",
           lambda: KMH * _pred("female", ">65")["speed [m/s]"]),
    Figure(VALIDATION, "5.97 km/h, is {0.95} of theirs (6.30 km/h)",
           lambda: KMH * _pred("female", ">65")["speed [m/s]"] / 6.30),
    Figure(VALIDATION, "faster than the young men ({6.89} against 6.65 km/h)",
           lambda: KMH * _pred("female")["speed [m/s]"]),
    Figure(VALIDATION, "faster than the young men (6.89 against {6.65} km/h)",
           lambda: KMH * _pred("male")["speed [m/s]"]),
    Figure(VALIDATION, "plantarflexors x{2.598} for women", lambda: _calibration_70("female")),
    Figure(VALIDATION, "x2.598 for women, x{2.652} for men", lambda: _calibration_70("male")),
    Figure(VALIDATION, "toe flexors x{2.881} for both",
           lambda: _calibration_70("female", ("toe", "flexion"))),
    Figure(VALIDATION, "flexors x{2.881} for both; `Subject",
           lambda: _calibration_70("male", ("toe", "flexion"))),
    Figure(VALIDATION, "At {0.565} and 0.635 m (0.8 and 0.9 times",
           lambda: _failed_lengths()[0]),
    Figure(VALIDATION, "At 0.565 and {0.635} m (0.8 and 0.9 times",
           lambda: _failed_lengths()[1]),
    Figure(VALIDATION, "the contact rows by {9.4} %, against the 5 %",
           lambda: 100 * _recheck(_failed_lengths()[0], 60)[0]),
    Figure(VALIDATION, "either side ({0.494} m and 0.662 m)", lambda: _neighbours_of_failed()[0]),
    Figure(VALIDATION, "either side (0.494 m and {0.662} m)", lambda: _neighbours_of_failed()[1]),
    Figure(VALIDATION, "violated by {9.46} % between the grid points at 60 stages",
           lambda: 100 * _recheck(0.565, 60)[0]),
    Figure(VALIDATION, "and by {2.84} % at 120 (it passes",
           lambda: 100 * _recheck(0.565, 120)[0]),
    Figure(VALIDATION, "divides the error by {3.3}, near the 4",
           lambda: _recheck(0.565, 60)[0] / _recheck(0.565, 120)[0]),
    Figure(VALIDATION, "and at 0.635 m by {5.81} % at 60 stages",
           lambda: 100 * _recheck(0.635, 60)[0]),
    Figure(VALIDATION, "for the young men {6.647} km/h at D_s = 0.6790 m",
           lambda: _stored_status("male", 0.6790)),
    Figure(VALIDATION, "km/h at D_s = 0.6790 m, {6.528} at 0.6829 m",
           lambda: _stored_status("male", 0.6829)),
    Figure(VALIDATION, "at 0.6829 m and {6.643} at 0.6893 m (a dip",
           lambda: _stored_status("male", 0.6893)),
    Figure(VALIDATION, "(a dip of {1.8} %; dips", lambda: 100 * _dip("male", "18-25", 0.6829)),
    Figure(VALIDATION, "dips of {1.3}-1.8 % at 0.6829 m", lambda: 100 * min(_dips())),
    Figure(VALIDATION, "dips of 1.3-{1.8} % at 0.6829 m", lambda: 100 * max(_dips())),
    Figure(VALIDATION, "removes the dip: at the young men's 0.6829 m the step is {6.647} km/h",
           lambda: _continued(_stored_length("male", 0.6829), "kmh"), slow=True),
    Figure(VALIDATION, "level with its neighbours ({6.647} at 0.679 m",
           lambda: _stored_status("male", 0.679)),
    Figure(VALIDATION, "6.647 at 0.679 m, {6.643} at 0.6893 m), and",
           lambda: _stored_status("male", 0.6893)),
    Figure(VALIDATION, "and 0.695 m gives {6.631}, 0.72 m", lambda: _continued(0.695, "kmh"),
           slow=True),
    Figure(VALIDATION, "0.72 m {6.571} (`tests/test_path_continuation.py`",
           lambda: _continued(0.72, "kmh"), slow=True),
    Figure(VALIDATION, "with its dips of up to {1.8} %", lambda: 100 * max(_dips())),
    Figure(VALIDATION, "at the pattern's own step length ({6.60} km/h)",
           lambda: KMH * _pred("male")["speed at pattern step length [m/s]"]),
    Figure(VALIDATION, "at their fastest step length ({6.65} km/h at 0.679 m)",
           lambda: KMH * _pred("male")["speed [m/s]"]),
    Figure(VALIDATION, "({6.65} km/h at 0.679 m) are reproduced",
           lambda: KMH * _pred("male")["speed [m/s]"]),
    Figure(VALIDATION, "(6.65 km/h at {0.679} m) are reproduced",
           lambda: _pred("male")["step length [m]"]),
]  # fmt: skip


def _validation_table() -> str:
    doc = PREDICTED
    return _bench("validation").table(doc["predictions"], doc["n_grid"], doc["female_body"],
                                      doc["xtol"])  # fmt: skip


def _table_column(name):
    lines = [ln for ln in _validation_table().splitlines() if ln.startswith("|")]
    k = _cells(lines[0]).index(name)
    return [float(_cells(ln)[k]) for ln in lines[2:]]


def _table_pairs():
    found = re.search(r"measured normal, 2011: (\d+) of (\d+)", _validation_table())
    return int(found.group(1)), int(found.group(2))


def _failed_lengths():
    return [s[0] for s in _pred("male")["statuses"] if s[1] == "failed"]


def _neighbours_of_failed():
    st = sorted(_pred("male")["statuses"])
    i = [k for k, s in enumerate(st) if s[1] == "failed"]
    return st[i[0] - 1][0], st[i[-1] + 1][0]


def _below_line(a, b, c):
    """How far the stored point b lies below the line through its neighbours a and c [-]."""
    line = a[2] + (c[2] - a[2]) * (b[0] - a[0]) / (c[0] - a[0])
    return 1 - b[2] / line


def _dip(sex, age, d):
    """The dip of the stored speed at d below its neighbours' line [-]."""
    st = sorted(s for s in _pred(sex, age)["statuses"] if s[2] is not None)
    k = next(i for i, s in enumerate(st) if abs(s[0] - d) < 5e-4)
    return _below_line(st[k - 1], st[k], st[k + 1])


def _dips():
    """Every stored point below both its neighbours by more than 1 %."""
    out = []
    for p in PREDICTED["predictions"]:
        st = sorted(s for s in p["statuses"] if s[2] is not None)
        for a, b, c in zip(st, st[1:], st[2:], strict=False):
            if b[2] < min(a[2], c[2]) * (1 - 0.01):
                out.append(_below_line(a, b, c))
    return out


@pytest.mark.parametrize("fig", _check(VALIDATION_FIGURES))
def test_validation_figure_is_the_tools(fig):
    _assert_figure(fig)


def test_validation_dips_are_where_the_page_says():
    """ "dips of 1.3-1.8 % at 0.6829 m for the men aged 55-65 and the young women and at
    0.6917 m for the men over 65" (and the young men's at 0.6829 m)."""
    where = {}
    for p in PREDICTED["predictions"]:
        st = sorted(s for s in p["statuses"] if s[2] is not None)
        for a, b, c in zip(st, st[1:], st[2:], strict=False):
            if b[2] < min(a[2], c[2]) * (1 - 0.01):
                where[(p["sex"], p["age group"])] = round(b[0], 4)
    assert where == {("male", "18-25"): 0.6829, ("male", "55-65"): 0.6829,
                     ("female", "18-25"): 0.6829, ("male", ">65"): 0.6917}  # fmt: skip


def test_validation_failed_step_lengths_are_the_grid():
    """The 60-stage solves of 0.565 and 0.635 m fail their re-check and name 120 stages; 120
    stages pass at 0.565 m."""
    for d in (0.565, 0.635):
        value, message = _recheck(d, 60)
        assert message is not None and "n_grid = 120" in message, message
        assert value > 0.05
    assert _recheck(0.565, 120)[1] is None


@pytest.mark.slow
def test_validation_short_steps_fail_at_60_stages():
    """ "Every step length from 0.55 to 0.64 m in 5 mm steps fails at 60 stages" (the default
    fit), "0.60-0.625 m pass at 120 stages", and 0.645 m passes at 60 ("below about 0.645 m
    ... solve on 120 stages")."""
    for k in range(19):
        d = round(0.55 + 0.005 * k, 3)
        assert _recheck(d, 60)[1] is not None, d
    for d in (0.60, 0.605, 0.61, 0.615, 0.62, 0.625):
        assert _recheck(d, 120)[1] is None, d
    assert _recheck(0.645, 60)[1] is None


def _validation_claims():
    table = _validation_table()
    return [
        # tests/test_validation_page.py: the page's table is the stored predictions' (and
        # test_stored_prediction_is_fresh re-solves them)
        (VALIDATION, " ".join(table.split())),
        (
            VALIDATION,
            "at 0.6829 m for the men aged 55-65 and the young women and at 0.6917 m for "
            "the men over 65",
        ),
        (VALIDATION, "Every step length from 0.55 to 0.64 m in 5 mm steps fails at 60 stages"),
        (VALIDATION, "0.60-0.625 m pass at 120 stages"),
        (VALIDATION, "below about 0.645 m (0.91 x the pattern's own)"),
        (VALIDATION, "`VerificationError`, which suggests 120 stages"),
    ]


# ================================================================================================

CLAIMS: list[tuple[str, str]] = [
    *_groups_claims(),
    *SENSITIVITY_CLAIMS,
    *_grid_claims(),
    *GRID_TEXT_CLAIMS,
    *THEORY_CLAIMS,
    *_theory_table_claims(),
    *_validation_claims(),
    (STEP_PATH, "the stance hip misses the 5° RMS target, within the 12° bound"),
]


def test_claims_are_on_their_pages():
    missing = [
        (p, s) for p, s in CLAIMS if " ".join(s.replace("*", "").split()) not in page_text(p)
    ]
    assert not missing, missing
