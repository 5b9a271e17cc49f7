"""The tables and figures of ``docs/reproduction.md`` (and a few other pages) against a fresh run.

The page is the claim, the benchmark that prints its tables the oracle: ``benchmarks/
reproduction.py`` and ``benchmarks/presets.py`` are run once each (module-scoped fixtures), their
Markdown output is parsed, and every number of the page's table is compared with the fresh one
at the page's printed precision (equal when both print the same digits, else within half a unit
of each one's last digit). Nothing here types in a number of the page: the tables are parsed
from it, and the prose figures are quoted with the number in braces, as in
``tests/test_docs_numbers.py``, and recomputed.

``default_run`` runs ``benchmarks/reproduction.py`` with only the default step's (and its
isometric variant's) speed cells solved: the per-phase tables (Figs. 8-14) need the default step
alone. ``full_run`` runs the whole benchmark (24 solves) for the speed table; ``presets_run``
runs ``benchmarks/presets.py``; the prosthesis, previous-default and group figures solve their
own configurations. Measured on this shared 2-core machine (2026-12-24, load 1-2.5): the whole
module 43 s (``-m "not slow"``: 7 s); the full run's fixture 14 s, the presets' 9 s.
"""

from __future__ import annotations

import contextlib
import functools
import importlib.util
import io
import json
import re
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import pytest
from test_docs_numbers import Figure as Quote
from test_docs_numbers import page_text

import topp_human as th
from topp_human.paper import PAPER

ROOT = Path(__file__).resolve().parents[1]
REPRO = "docs/reproduction.md"
NUMBER = re.compile(r"[-+]?\d+(?:\.\d+)?(?:e[-+]?\d+)?")


# ------------------------------------------------------------------------------------------------
# helpers: pages, Markdown tables, numbers at their printed precision


@functools.cache
def _raw(name: str) -> str:
    return (ROOT / name).read_text(encoding="utf-8")


def _tables(text: str) -> list[list[list[str]]]:
    """Every Markdown table of ``text``: rows of stripped cells, header first, rule left out."""
    tables, rows = [], []
    for line in [*text.splitlines(), ""]:
        line = line.strip()
        if line.startswith("|") and line.endswith("|"):
            cells = [c.strip().replace("**", "") for c in line[1:-1].split("|")]
            if not all(set(c) <= set("-: ") for c in cells):
                rows.append(cells)
        elif rows:
            tables.append(rows)
            rows = []
    return tables


def _table(text: str, *head: str) -> list[list[str]]:
    """The one table of ``text`` whose header begins with the cells ``head``."""
    found = [t for t in _tables(text) if tuple(t[0][: len(head)]) == head]
    assert len(found) == 1, f"{len(found)} tables with the header {head}"
    return found[0]


def _decimals(number: str) -> int:
    mantissa = number.lower().partition("e")[0]
    return len(mantissa.partition(".")[2])


def _agree(page: str, fresh: str) -> bool:
    """Two printed numbers agree at the page's precision."""
    dp, df = _decimals(page), _decimals(fresh)
    if dp == df and "e" not in (page + fresh).lower():
        return float(page) == float(fresh)
    return abs(float(page) - float(fresh)) <= 0.5 * 10.0**-dp + 0.5 * 10.0**-df + 1e-12


def _numbers(cell: str) -> list[str]:
    return NUMBER.findall(cell)


def _compare_cells(where: str, page: str, fresh: str) -> int:
    """Compare the numbers of two cells (and a dash with a dash); return how many."""
    if page == "-" or fresh == "-":
        assert page == fresh, f"{where}: the page has {page!r}, a fresh run {fresh!r}"
        return 0
    p, f = _numbers(page), _numbers(fresh)
    assert len(p) == len(f), f"{where}: the page has {page!r}, a fresh run {fresh!r}"
    for a, b in zip(p, f, strict=True):
        assert _agree(a, b), f"{where}: the page has {page!r}, a fresh run {fresh!r}"
    return len(p)


def _load(name: str):
    spec = importlib.util.spec_from_file_location(
        f"bench_{name}", ROOT / "benchmarks" / f"{name}.py"
    )
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def _stdout(main, argv=()) -> str:
    buf = io.StringIO()
    with contextlib.redirect_stdout(buf):
        assert main(list(argv)) == 0
    return buf.getvalue()


def _section(out: str, title: str) -> str:
    """The benchmark output under its ``## title`` heading (up to the next heading)."""
    part = out.split(f"## {title}", 1)[1]
    return part.split("\n## ", 1)[0]


# ------------------------------------------------------------------------------------------------
# fixtures: the benchmarks, run once

ISO = {"torque_limits": "isometric"}


@dataclass(frozen=True)
class Run:
    out: str  # the benchmark's stdout
    bench: object  # the benchmark module (its helpers)
    default: object  # the default step's Result
    isometric: object  # the default subject with isometric limits


@pytest.fixture(scope="module")
def default_run() -> Run:
    """``benchmarks/reproduction.py`` with only the default subject's own speed cells solved
    (the rolling rear toe, gait calibration; Anderson's and the isometric limits): the tables of
    Figs. 8-14 are the default step's."""
    bench = _load("reproduction")
    solved = {}
    real = bench.speed_cell
    gait = th.Subject()

    def speed_cell(subject, n, **kw):
        if subject == gait and kw in ({}, ISO):
            text, res = real(subject, n, **kw)
            solved["isometric" if kw else "default"] = res
            return text, res
        return "not solved here", None

    bench.speed_cell = speed_cell
    out = _stdout(bench.main)
    return Run(out, bench, solved["default"], solved["isometric"])


@pytest.fixture(scope="module")
def full_run() -> str:
    return _stdout(_load("reproduction").main)


@pytest.fixture(scope="module")
def presets_run() -> str:
    return _stdout(_load("presets").main)


# ------------------------------------------------------------------------------------------------
# docs/reproduction.md: the tables of Figs. 8-14 (the default step)


def _rows_by_first_word(table):
    return {row[0].split()[0]: row for row in table[1:]}


def test_joint_table_is_the_benchmarks(default_run):
    """Figs. 8-11: share of each part of the step at >= 90 % of the limit, and the largest
    share with where it is, for every joint."""
    page = _table(_raw(REPRO), "joint", "DSP first half")
    fresh = _table(_section(default_run.out, "Joints"), "joint", "DSP first half")
    assert page[0][1:] == fresh[0][1:]
    p, f = _rows_by_first_word(page), _rows_by_first_word(fresh)
    assert list(p) == list(f)
    for joint, row in p.items():
        for k, (a, b) in enumerate(zip(row[1:], f[joint][1:], strict=True)):
            _compare_cells(f"{REPRO}, {joint}, {page[0][k + 1]}", a, b)


def test_zmp_table_is_the_benchmarks(default_run):
    """Fig. 12: the ZMP's margin in its support, per phase."""
    page = _table(_raw(REPRO), "phase", "min margin [cm]")
    fresh = _table(_section(default_run.out, "ZMP margin"), "phase", "min margin [cm]")
    assert [r[0] for r in page] == [r[0] for r in fresh]
    for a, b in zip(page[1:], fresh[1:], strict=True):
        for k in range(1, len(a)):
            _compare_cells(f"{REPRO}, ZMP, {a[0]}, {page[0][k]}", a[k], b[k])


def test_friction_table_is_the_benchmarks(default_run):
    """Fig. 13: the friction in use, per foot (the page's right and left are r and l)."""
    page = _table(_raw(REPRO), "foot", "DSP first half")
    fresh = _table(_section(default_run.out, "Friction in use"), "foot", "DSP first half")
    assert page[0][1:] == fresh[0][1:]
    assert [r[0].split()[0] for r in page[1:]] == ["right", "left"]
    assert [r[0] for r in fresh[1:]] == ["r", "l"]
    for a, b in zip(page[1:], fresh[1:], strict=True):
        for k in range(1, len(a)):
            _compare_cells(f"{REPRO}, friction, {a[0]}, {page[0][k]}", a[k], b[k])


#: The page's phrases of docs/reproduction.md's saturation table and their keys (glossary.md).
PHRASES = {
    "front heel ZMP": "zmp:heel_r",
    "rear toe pad ZMP": "zmp:toepad_l",
    "rear-toe friction (+)": "friction:toe_l:+",
    "rear toe extension": "torque:toe_l:max",
    "rear toe-tip ZMP": "zmp:tip_l",
    "front heel patch's fore-edge ZMP": "zmp:fore_r",
    "stance ankle dorsiflexion": "torque:ankle_r:max",
    "stance toe-joint ZMP": "zmp:toe_r",
    "rear hip flexion": "torque:hip_l:max",
    "heel ZMP": "zmp:heel_r",
    "stance toe-tip ZMP": "zmp:tip_r",
}


def _named_shares(cell: str) -> list[tuple[str, str]]:
    return [
        (m.group(1).strip(), m.group(2)) for m in re.finditer(r"([^,]+?) (\d+(?:\.\d+)?) ?%", cell)
    ]


def test_saturation_table_is_the_benchmarks(default_run):
    """Fig. 14: per phase, the six longest-binding rows and their shares, in order."""
    page = _table(_raw(REPRO), "phase", "constraints binding (share of the phase's duration)")
    fresh = _table(_section(default_run.out, "Saturation per phase"), "phase")
    assert [r[0] for r in page][1:] == [r[0] for r in fresh][1:]
    for a, b in zip(page[1:], fresh[1:], strict=True):
        named, keyed = _named_shares(a[1]), _named_shares(b[1])
        assert [PHRASES[n] for n, _ in named] == [k for k, _ in keyed], (a, b)
        for (_, x), (_, y) in zip(named, keyed, strict=True):
            assert _agree(x, y), f"{REPRO}, saturation, {a[0]}: {a[1]!r} against {b[1]!r}"


def test_saturation_over_the_step_is_the_benchmarks(default_run):
    """The line under Fig. 14's table: the eight longest-binding rows over the step."""
    text = page_text(REPRO)
    line = text.split("Over the step: ", 1)[1].split(". Holds in part", 1)[0]
    fresh = _section(default_run.out, "Saturation per phase").split("over the step: ", 1)[1]
    fresh = fresh.splitlines()[0]
    page_items = re.findall(r"(\d+\.\d) %", line)
    fresh_items = _named_shares(fresh)
    assert len(page_items) == len(fresh_items) == 8
    for x, (_, y) in zip(page_items, fresh_items, strict=True):
        assert _agree(x, y), f"{REPRO}: over the step {line!r} against {fresh!r}"
    # the two keys the line names are the first two rows
    assert re.findall(r"`([^`]+)`", line) == [k for k, _ in fresh_items[:2]]


# ------------------------------------------------------------------------------------------------
# docs/reproduction.md: the side-by-side table and the prose (the default step)


def _fresh_cell(run, section, row, column):
    """A cell of one of the benchmark's tables, by its row's first word and column number."""
    return _rows_by_first_word(_tables(_section(run.out, section))[0])[row][column]


def _share(run, key):
    return 100 * run.default.step_saturation()[key]


def _phase_share(run, phase, key):
    return 100 * run.default.saturation[phase][key]


def _slowest(run):
    r = run.default
    i = int(np.argmin(r.sdot))
    return float(r.sdot[i]), float(r.s[i])


def _touches(run):
    r = run.default
    return r.s[np.abs(r.sdot_max - r.sdot) <= 1e-6 * np.maximum(r.sdot_max, 1)]


def _largest_use(run, joint):
    return 100 * float(np.nanmax(run.bench.use(run.default, joint)))


def _grid_change(run):
    (_, v1), (_, v2) = run.default.grid_speeds[:2]
    return 100 * (v2 / v1 - 1)


def _calibration(row=("ankle", "plantarflexion"), calibration="gait"):
    return th.Subject(strength_calibration=calibration).strength.calibration[row]


def _kmh(res):
    return 3.6 * res.average_speed


def _check(quote: Quote, run) -> None:
    assert quote.text in page_text(quote.page), f"{quote.page} no longer says {quote.text!r}"
    value = quote.compute(run)
    if isinstance(value, str):
        fresh = _numbers(value)
        assert len(fresh) == 1, value
        fresh = fresh[0]
    else:
        digits = _decimals(quote.number)
        fresh = f"{float(value):.{digits}f}" if "e" not in quote.number else f"{value:.0e}"
    assert _agree(quote.number, fresh), (
        f"{quote.page} says {quote.text!r}; a fresh run gives {value!r}"
    )


R = REPRO
PAPER_ANDERSON = PAPER["speed, Anderson limits [km/h]"]
PAPER_ISO = PAPER["speed, isometric limits [km/h]"]
CAL_TOE = ("toe", "flexion")
DEFAULT_QUOTES = [
    # the side-by-side table
    Quote(R, "| step length | {0.706} m | 0.70 m |", lambda r: r.default.path.step_length),
    Quote(R, "| speed, Anderson limits | {6.609} km/h (4 fixed-point", lambda r: _kmh(r.default)),
    Quote(R, "6.609 km/h ({4} fixed-point iterations) | 2.22 km/h |",
          lambda r: r.default.iterations),
    Quote(R, '(`torque_limits="isometric"`) | {8.170} km/h | 5.47 km/h |',
          lambda r: _kmh(r.isometric)),
    Quote(R, "| s_c1 / s_c2 | {0.242} / 0.504 | 0.21 / 0.58 |", lambda r: r.default.phases[0][2]),
    Quote(R, "| s_c1 / s_c2 | 0.242 / {0.504} | 0.21 / 0.58 |", lambda r: r.default.phases[1][2]),
    Quote(R, "| phase durations | DSP {0.085} s, SSP_FF",
          lambda r: r.default.phase_durations["DSP"]),
    Quote(R, "| phase durations | DSP 0.085 s, SSP_FF {0.113} s",
          lambda r: r.default.phase_durations["SSP_FF"]),
    Quote(R, "SSP_FF 0.113 s, SSP_FR {0.186} s (step 0.385 s)",
          lambda r: r.default.phase_durations["SSP_FR"]),
    Quote(R, "SSP_FR 0.186 s (step {0.385} s) | - |", lambda r: r.default.step_time),
    Quote(R, "(`ankle_r`, {22} % of the step at its dorsiflexion limit)",
          lambda r: _share(r, "torque:ankle_r:max")),
    Quote(R, "| stance toe-joint ZMP {55} %, stance toe-tip ZMP 48 %, stance ankle 22 % |",
          lambda r: _share(r, "zmp:toe_r")),
    Quote(R, "| stance toe-joint ZMP 55 %, stance toe-tip ZMP {48} %, stance ankle 22 % |",
          lambda r: _share(r, "zmp:tip_r")),
    Quote(R, "| stance toe-joint ZMP 55 %, stance toe-tip ZMP 48 %, stance ankle {22} % |",
          lambda r: _share(r, "torque:ankle_r:max")),
    Quote(R, "| SSP_FF (slowest ṡ = {2.255} /s at s = 0.373) | SSP_FR |", lambda r: _slowest(r)[0]),
    Quote(R, "| SSP_FF (slowest ṡ = 2.255 /s at s = {0.373}) | SSP_FR |", lambda r: _slowest(r)[1]),
    Quote(R, "| DSP (ṡ(0) = {2.846} /s; the profile", lambda r: r.default.sdot[0]),
    Quote(R, "touches the maximum velocity curve at s = {0.242}, the end of DSP) | DSP |",
          lambda r: _touches(r)[0]),
    # the findings under the head table
    Quote(R, "not SSP_FR as in the paper; s_c1 / s_c2 = {0.242} / 0.504",
          lambda r: r.default.phases[0][2]),
    Quote(R, "not SSP_FR as in the paper; s_c1 / s_c2 = 0.242 / {0.504}",
          lambda r: r.default.phases[1][2]),
    Quote(R, "(the paper 0.21 / 0.58); the step takes {0.385} s", lambda r: r.default.step_time),
    Quote(R, "dorsiflexion limit for 22 % of the step ({73} % of SSP_FF)",
          lambda r: _phase_share(r, "SSP_FF", "torque:ankle_r:max")),
    Quote(R, "no longer bind (at most {1} % of their limit)", lambda r: _largest_use(r, "toe_r")),
    # Fig. 7
    Quote(R, "The time-optimal ṡ(s) starts at ṡ(0) = {2.846} /s", lambda r: r.default.sdot[0]),
    Quote(R, "touches the maximum velocity curve at s = {0.242} (end of DSP), switches",
          lambda r: _touches(r)[0]),
    Quote(R, "switches at s = {0.070} and 0.242, and is slowest",
          lambda r: r.default.switch_points[0]),
    Quote(R, "switches at s = 0.070 and {0.242}, and is slowest",
          lambda r: r.default.switch_points[1]),
    Quote(R, "slowest in SSP_FF ({2.255} /s at s = 0.373)", lambda r: _slowest(r)[0]),
    Quote(R, "slowest in SSP_FF (2.255 /s at s = {0.373})", lambda r: _slowest(r)[1]),
    Quote(R, "s_c1 = {0.242} against the paper's 0.21", lambda r: r.default.phases[0][2]),
    Quote(R, "s_c2 = {0.504} against 0.58", lambda r: r.default.phases[1][2]),
    # Figs. 8-11, the bullets (the joint table's cells)
    Quote(R, "dorsiflexion limit for {80} % of SSP_FF (paper",
          lambda r: _fresh_cell(r, "Joints", "ankle_r", 3)),
    Quote(R, "and for {2} % of SSP_FR, where the ZMP conditions bind instead",
          lambda r: _fresh_cell(r, "Joints", "ankle_r", 4)),
    Quote(R, "ours is at its limit for {46} % of DSP's first half",
          lambda r: _fresh_cell(r, "Joints", "ankle_l", 1)),
    Quote(R, "(the stance knee for {9} % of DSP's second half)",
          lambda r: _fresh_cell(r, "Joints", "knee_r", 2)),
    Quote(R, "reaches its limit at the end of DSP (s = {0.242}) and for 7 % of SSP_FF",
          lambda r: _fresh_cell(r, "Joints", "hip_l", 5).split("(")[1]),
    Quote(R, "at the end of DSP (s = 0.242) and for {7} % of SSP_FF",
          lambda r: _fresh_cell(r, "Joints", "hip_l", 3)),
    Quote(R, "extension limit for {70} % of DSP (`torque:toe_l:max`, Fig. 14)",
          lambda r: _phase_share(r, "DSP", "torque:toe_l:max")),
    Quote(R, "no longer binds in SSP_FR (at most {1} % of its limit)",
          lambda r: _largest_use(r, "toe_r")),
    # Figs. 12 and 13, the prose
    Quote(R, "(`zmp:toe_r` and `zmp:tip_r` bind for {100} % of SSP_FR",
          lambda r: min(_phase_share(r, "SSP_FR", k) for k in ("zmp:toe_r", "zmp:tip_r"))),
    Quote(R, "and the front foot for {34} % of its first half",
          lambda r: _fresh_cell(r, "Friction in use", "r", 1)),
    Quote(R, "calibrated on the trial's push-off (x{2.881})", lambda r: _calibration(CAL_TOE)),
    # how far the numbers can be trusted
    Quote(R, "The default step's grid error is estimated at {0.038} %",
          lambda r: 100 * r.default.grid_error),
    Quote(R, "the check grid of {203} stages gives a speed 0.029 % higher",
          lambda r: r.default.grid_speeds[1][0]),
    Quote(R, "the check grid of 203 stages gives a speed {0.029} % higher", _grid_change),
    # the calibration's factors
    Quote(R, "need a factor of {2.652} on the plantarflexors", lambda r: _calibration()),
    Quote(R, "and {2.881} on the toe flexors (the trial's", lambda r: _calibration(CAL_TOE)),
    Quote(R, "uses Winter 1991 alone (x{1.628} on the plantarflexors",
          lambda r: _calibration(calibration="winter1991")),
    Quote(R, "a factor of {1.63} for the default subject",
          lambda r: _calibration(calibration="winter1991")),
    # the recorded walk
    Quote(R, "The recorded walk ({5.15} km/h) is now feasible",
          lambda r: _kmh(th.replay(r.default.path, subject=r.default.subject, n=101))),
    # constant against variable limits
    Quote(R, "as in the paper: {8.17} against 6.61 km/h", lambda r: _kmh(r.isometric)),
    Quote(R, "as in the paper: 8.17 against {6.61} km/h", lambda r: _kmh(r.default)),
    Quote(R, "(paper 5.47 against 2.22), a ratio of {1.24}",
          lambda r: r.isometric.average_speed / r.default.average_speed),
    Quote(R, "a ratio of 1.24 (paper {2.46}; the previous",
          lambda r: PAPER_ISO / PAPER_ANDERSON),
    Quote(R, "The other limit models rise too: isometric {8.170} km/h",
          lambda r: _kmh(r.isometric)),
    Quote(R, "and larger on this one ({8.170} km/h)", lambda r: _kmh(r.isometric)),
    Quote(R, "trial gives {6.609} km/h, 2.98 times", lambda r: _kmh(r.default)),
    Quote(R, "trial gives 6.609 km/h, {2.98} times the paper's 2.22 km/h",
          lambda r: _kmh(r.default) / PAPER_ANDERSON),
    Quote(R, "6.609 km/h with both, the new default, 1.81 times the previous default and {2.98}",
          lambda r: _kmh(r.default) / PAPER_ANDERSON),
]  # fmt: skip


@pytest.mark.parametrize("quote", DEFAULT_QUOTES, ids=lambda q: q.text[:50])
def test_default_step_figure_is_the_tools(quote, default_run):
    _check(quote, default_run)


def test_paper_column_is_the_papers():
    """The speed table's paper column is ``topp_human.paper.PAPER`` (the paper's own numbers)."""
    page = _table(_raw(REPRO), "limits", "rolling rear toe (default), gait calibration (default)")
    paper = {r[0]: r[-1] for r in page[1:]}
    assert (
        paper["Anderson (angle and velocity)"] == f"{PAPER['speed, Anderson limits [km/h]']} km/h"
    )
    iso = "isometric (constant peak active isometric torques)"
    assert paper[iso] == f"{PAPER['speed, isometric limits [km/h]']} km/h"


# ------------------------------------------------------------------------------------------------
# docs/reproduction.md: the speed table of every model and the presets table (slow)


@pytest.mark.slow
def test_speed_table_is_the_benchmarks(full_run):
    """Every cell of the head table (speed, fixed-point iterations, refined grids, the proofs of
    no step with their phase and s) and the line under it."""
    head = ("limits", "rolling rear toe (default), gait calibration (default)")
    page, fresh = _table(_raw(REPRO), *head), _table(full_run, *head)
    assert page[0] == fresh[0]
    assert [r[0] for r in page] == [r[0] for r in fresh]
    n = 0
    for a, b in zip(page[1:], fresh[1:], strict=True):
        for k in range(1, len(a)):
            where = f"{REPRO}, {a[0]}, {page[0][k]}"
            # the words too: "no step, proven: SSP_FR", "it.", "stages"
            assert NUMBER.sub("#", a[k]) == NUMBER.sub("#", b[k]), (where, a[k], b[k])
            n += _compare_cells(where, a[k], b[k])
    assert n >= 50
    line = next(x for x in full_run.splitlines() if x.startswith("step length"))
    quoted = next(x for x in _raw(REPRO).splitlines() if x.startswith("step length"))
    assert NUMBER.sub("#", quoted) == NUMBER.sub("#", line)
    for a, b in zip(_numbers(quoted), _numbers(line), strict=True):
        assert _agree(a, b), (quoted, line)


def _speed_cells(full_run) -> dict:
    head = ("limits", "rolling rear toe (default), gait calibration (default)")
    table = _table(full_run, *head)
    return {(row[0].split()[0], col): float(_numbers(row[k])[0]) if _numbers(row[k]) else None
            for row in table[1:] for k, col in enumerate(table[0]) if k}  # fmt: skip


PREVIOUS = "point contacts, winter1991 calibration (the previous default)"
DEFAULT_COL = "rolling rear toe (default), gait calibration (default)"
FLAT_COL = "flat rear toe (paper), gait calibration"


def _no_step_s(cells_out):
    """The s of the proven no-step with Anderson's means (rolling rear toe)."""
    row = _rows_by_first_word(_table(cells_out, "limits", DEFAULT_COL))["Anderson"]
    cell = row[2]
    assert cell.startswith("no step, proven: SSP_FR"), cell
    return cell.rpartition("s = ")[2]


FULL_QUOTES = [
    Quote(R, "The last column is the previous default exactly ({3.661} km/h",
          lambda c: c[("Anderson", PREVIOUS)]),
    Quote(R, "the new default, {1.81} times the previous default",
          lambda c: c[("Anderson", DEFAULT_COL)] / c[("Anderson", PREVIOUS)]),
    Quote(R, "(paper 2.46; the previous default {1.44})",
          lambda c: c[("isometric", PREVIOUS)] / c[("Anderson", PREVIOUS)]),
    Quote(R, "(`rear_toe=\"flat\"`) has a step ({4.150} km/h with Anderson's limits)",
          lambda c: c[("Anderson", FLAT_COL)]),
    Quote(R, "the constant envelope (a relaxation) {8.672} km/h",
          lambda c: c[("constant", DEFAULT_COL)]),
    Quote(R, "the previous default: {3.661} km/h)", lambda c: c[("Anderson", PREVIOUS)]),
    Quote(R, "on the previous default ({5.286} against 5.47 km/h)",
          lambda c: c[("isometric", PREVIOUS)]),
]  # fmt: skip


@pytest.mark.slow
@pytest.mark.parametrize("quote", FULL_QUOTES, ids=lambda q: q.text[:50])
def test_speed_table_figure_is_the_tools(quote, full_run):
    _check(quote, _speed_cells(full_run))


@pytest.mark.slow
def test_no_step_prose_is_the_speed_tables(full_run):
    """ "the velocity-envelope relaxation ... already has no admissible motion at s = 0.990, the
    end of SSP_FR" (Anderson's means, the default contact)."""
    quote = Quote(R, "no admissible motion at s = {0.990}, the end of SSP_FR", _no_step_s)
    _check(quote, full_run)


@pytest.mark.slow
def test_presets_table_is_the_benchmarks(presets_run):
    """The default model beside ``preset="paper"``: speeds, grid errors, the smallest strength
    factor of the proven no-step (and the paper's column)."""
    head = ("limits", "default model")
    page, fresh = _table(_raw(REPRO), *head), _table(presets_run, *head)
    assert page[0] == fresh[0]
    assert [r[0] for r in page] == [r[0] for r in fresh]
    for a, b in zip(page[1:], fresh[1:], strict=True):
        for k in range(1, len(a)):
            assert NUMBER.sub("#", a[k]) == NUMBER.sub("#", b[k]), (a[k], b[k])
            _compare_cells(f"{REPRO}, presets, {a[0]}, {page[0][k]}", a[k], b[k])


@pytest.mark.slow
def test_preset_prose_is_the_presets_table(presets_run):
    """The prose under the presets table: "a strength 1.18 times theirs gives one" and "its
    isometric speed is 3.45 km/h"."""
    rows = {r[0].split()[0]: r for r in _table(presets_run, "limits", "default model")[1:]}
    k = _numbers(rows["Anderson"][2])[0]
    iso = _numbers(rows["isometric"][2])[0]
    text = page_text(REPRO)
    m = re.search(r"\(a strength (\d\.\d\d) times theirs gives one\)", text)
    assert m and _agree(m.group(1), k), (m and m.group(1), k)
    m = re.search(r"its isometric speed is (\d\.\d\d) km/h, not 5.47", text)
    assert m and _agree(m.group(1), iso), (m and m.group(1), iso)


def test_eccentric_plateau_changes_nothing_here(default_run):
    """The page: the two eccentric forms give the same speed to 1e-4 km/h (6.609 km/h)."""
    assert "the two give the same speed to 1e-4 km/h (6.609 km/h, `th.solve`)" in page_text(REPRO)
    anderson = th.solve(th.Subject(eccentric="anderson"), explain=False)
    assert abs(_kmh(anderson) - _kmh(default_run.default)) <= 1e-4
    assert _agree("6.609", f"{_kmh(anderson):.3f}")


# ------------------------------------------------------------------------------------------------
# docs/replay.md and the README: numbers of data and of a stored (generated) prediction


def test_replay_force_plate_mean():
    """docs/replay.md: "Over a step its vertical mean is 9.40 N/kg, 4 % below g"."""
    from topp_human.pattern.reference import force_plate

    quoted = "Over a step its vertical mean is {} N/kg, {} % below g"
    m = re.search(quoted.format(r"(\d+\.\d\d)", r"(\d+)"), page_text("docs/replay.md"))
    assert m, "docs/replay.md no longer quotes the force plate's vertical mean"
    plate = force_plate()
    # the stride's frames (28-96, phi < 1): the whole body's mean over the stride (= over a
    # step, by the symmetry) is twice the right foot's
    mean = 2 * float(plate.force[plate.phi < 1, 1].mean())
    assert _agree(m.group(1), f"{mean:.2f}"), mean
    assert _agree(m.group(2), f"{100 * (1 - mean / 9.81):.0f}")


def test_readme_fastest_range_is_the_stored_predictions():
    """README: "every group has one, 5.97-6.89 km/h", from docs/validation-predicted.json (the
    stored run of benchmarks/validation.py that docs/validation.md prints)."""
    stored = json.loads((ROOT / "docs/validation-predicted.json").read_text(encoding="utf-8"))
    speeds = [3.6 * p["speed [m/s]"] for p in stored["predictions"]]
    assert len(speeds) == 6 and all(p["own status"] == "ok" for p in stored["predictions"])
    m = re.search(r"every group has one, (\d\.\d\d)-(\d\.\d\d) km/h", page_text("README.md"))
    assert m, "README.md no longer quotes the range of the fastest steps"
    assert _agree(m.group(1), f"{min(speeds):.2f}") and _agree(m.group(2), f"{max(speeds):.2f}")


# ------------------------------------------------------------------------------------------------
# docs/tutorials/prosthesis.md: the device's torques and powers, the 0.6 box, the swing side's
# power limits, and the passive spring's band. The page's devices: PoweredAnkle(side, 294.1,
# 38.5, power=...) [N·m, W], the intact ankle's peak isometric torques (checked below).

PR = "docs/tutorials/prosthesis.md"


def _intact_box():
    from topp_human.subject.strength import isometric_constant_limits

    lo, hi = isometric_constant_limits(th.Subject().strength)["ankle"]
    return -float(lo), float(hi)


@functools.cache
def _device(side="r", power=None, stride=None, box=1.0):
    from topp_human.constraints import PoweredAnkle

    device = PoweredAnkle(side, box * 294.1, box * 38.5, power=power)
    return th.solve(th.Subject(prosthesis=device), stride=stride, explain=False)


def _device_measure(side, stride, what):
    """The study's columns (``studies.prosthesis``): the ankle's torque min, power max."""
    res = _device(side=side, stride=stride)
    tau = np.asarray(res.torques[f"ankle_{side}"])
    power = tau * np.asarray(res.joint_velocities[f"ankle_{side}"])
    return {"torque min": float(np.nanmin(tau)), "power max": float(np.nanmax(power))}[what]


def _stride_ankle():
    res = _device()
    return np.asarray(res.s), np.asarray(res.torques["ankle_r"]), res


def _swing_peak():
    """The prosthetic ankle's largest |torque| in step 2's swing (after DSP_2)."""
    s, tau, res = _stride_ankle()
    end = next(b for name, _, b in res.phases if name == "DSP_2")
    return float(np.abs(tau[s > end]).max())


PROSTHESIS_QUOTES = [
    Quote(PR, "PoweredAnkle(\"r\", {294.1}, 38.5", lambda _: _intact_box()[0]),
    Quote(PR, "PoweredAnkle(\"r\", 294.1, {38.5}", lambda _: _intact_box()[1]),
    Quote(PR, "its dorsiflexion limit ({38.5} N·m) in the flat-foot", lambda _: _intact_box()[1]),
    Quote(PR, "A box of 0.6 times the intact ankle's ({176.5} N·m)",
          lambda _: 0.6 * _intact_box()[0]),
    Quote(PR, "to about {108} N·m at the opposite heel strike",
          lambda _: -np.interp(1.0, *_stride_ankle()[:2])),
    Quote(PR, "(up to {114.5} N·m at s = 1.05, then", lambda _: -_stride_ankle()[1].min()),
    Quote(PR, "(up to 114.5 N·m at s = {1.05}, then",
          lambda _: _stride_ankle()[0][np.argmin(_stride_ankle()[1])]),
    Quote(PR, "gives at most {18} N·m in swing", lambda _: _swing_peak()),
    Quote(PR, "the device's box (which does not change with the ankle's angle and velocity) for "
          "{46} %", lambda _: 100 * _device(stride=False).saturation["SSP_FF"][
              "prosthesis:ankle_r:max"]),
    Quote(PR, "limit for {73} % of SSP_FF and the device's box",
          lambda _: 100 * th.solve(explain=False).saturation["SSP_FF"]["torque:ankle_r:max"]),
    Quote(PR, "columns: {105.7} of the box's 294.1 N·m",
          lambda _: -_device_measure("r", False, "torque min")),
    Quote(PR, "of plantarflexion and {467} W generated",
          lambda _: _device_measure("r", False, "power max")),
    Quote(PR, "still walks at {6.62} km/h. Powered, swing",
          lambda _: _kmh(_device(stride=False, box=0.6))),
    Quote(PR, "pushes off in double support ({113.7} N·m, 798 W",
          lambda _: -_device_measure("l", False, "torque min")),
    Quote(PR, "pushes off in double support (113.7 N·m, {798} W",
          lambda _: _device_measure("l", False, "power max")),
    Quote(PR, "({6.612} km/h without a limit or with the 0.6 box, 6.599",
          lambda _: _kmh(_device(side="l", stride=False, box=0.6))),
    Quote(PR, "with the 0.6 box, {6.599}, 6.594 and 6.569 km/h",
          lambda _: _kmh(_device(side="l", stride=False, power=280.0))),
    Quote(PR, "with the 0.6 box, 6.599, {6.594} and 6.569 km/h",
          lambda _: _kmh(_device(side="l", stride=False, power=210.0))),
    Quote(PR, "between the two (6.637 km/h, {114.5} N·m and 778 W needed",
          lambda _: -_device_measure("r", None, "torque min")),
    Quote(PR, "between the two (6.637 km/h, 114.5 N·m and {778} W needed",
          lambda _: _device_measure("r", None, "power max")),
    Quote(PR, "stance; {6.62} km/h with the 0.6 box)", lambda _: _kmh(_device(box=0.6))),
]  # fmt: skip


@pytest.mark.slow
@pytest.mark.parametrize("quote", PROSTHESIS_QUOTES, ids=lambda q: q.text[:50])
def test_prosthesis_figure_is_the_tools(quote):
    _check(quote, None)


@functools.cache
def _band(side="r", stride=False):
    from topp_human.solver.band import ankle_torque_band

    return ankle_torque_band(side=side, stride=stride)


def _default_spring():
    """The default passive ankle (4.5 N·m/rad/kg, neutral 0) against the stance band: its
    torque, the band and how far it leaves it at each grid point [N·m]."""
    band, mass = _band(), th.Subject().mass
    tau = -4.5 * mass * band.theta
    excess = np.maximum(tau - band.hi, band.lo - tau)
    return band, tau, excess


def _fit(side, stride, what):
    fit, mass = _band(side, stride).spring_fit(), th.Subject().mass
    return {"k": fit.stiffness / mass, "neutral": np.degrees(fit.neutral), "gap": fit.gap,
            "s": fit.worst_s, "ratio": fit.stiffness / mass / 4.5}[what]  # fmt: skip


def _from_06(edge):
    """A band edge's plantarflexion torque [N·m] from s = 0.6 on (the page's "from s = 0.6
    on"): (its first value, its largest)."""
    band = _band()
    values = -getattr(band, edge)[band.s >= 0.6]
    return float(values[0]), float(values.max())


def _fr_angle(what):
    """The stance ankle's angle [deg] over SSP_FR: at its start, its largest, at s = 1."""
    band = _band()
    start = next(a for name, a, _ in band.phases if name == "SSP_FR")
    fr = band.s >= start
    theta = np.degrees(band.theta)
    return {"start": float(np.interp(start, band.s, theta)), "max": float(theta[fr].max()),
            "end": float(theta[-1])}[what]  # fmt: skip


BAND_QUOTES = [
    Quote(PR, "(least plantarflexion) goes from {21} to 85 N·m", lambda _: _from_06("hi")[0]),
    Quote(PR, "(least plantarflexion) goes from 21 to {85} N·m", lambda _: _from_06("hi")[1]),
    Quote(PR, "and its lower edge from {133} to 175 N·m", lambda _: _from_06("lo")[0]),
    Quote(PR, "and its lower edge from 133 to {175} N·m", lambda _: _from_06("lo")[1]),
    Quote(PR, "while the ankle dorsiflexes from {5.8}° to 13.8°", lambda _: _fr_angle("start")),
    Quote(PR, "while the ankle dorsiflexes from 5.8° to {13.8}°", lambda _: _fr_angle("max")),
    Quote(PR, "while it plantarflexes back to {8.1}°", lambda _: _fr_angle("end")),
    Quote(PR, "but leaves it at {28} of the 101 grid points",
          lambda _: int((_default_spring()[2] > 1e-9).sum())),
    Quote(PR, "but leaves it at 28 of the {101} grid points", lambda _: _band().s.size),
    Quote(PR, "furthest at the opposite heel strike (s = {1.00})",
          lambda _: _band().s[np.argmax(_default_spring()[2])]),
    Quote(PR, "where it gives {44.6} N·m against at least 81.8 N·m needed",
          lambda _: -_default_spring()[1][np.argmax(_default_spring()[2])]),
    Quote(PR, "where it gives 44.6 N·m against at least {81.8} N·m needed",
          lambda _: -_band().hi[np.argmax(_default_spring()[2])]),
    Quote(PR, "needed ({37.2} N·m short)", lambda _: _default_spring()[2].max()),
    Quote(PR, "the closest spring ({7.31} N·m/rad/kg, 1.6 times", lambda _: _fit("r", False, "k")),
    Quote(PR, "N·m/rad/kg, {1.6} times as stiff", lambda _: _fit("r", False, "ratio")),
    Quote(PR, "as stiff, neutral {0.90}°)", lambda _: _fit("r", False, "neutral")),
    Quote(PR, "still leaves the band by {17.4} N·m", lambda _: _fit("r", False, "gap")),
    Quote(PR, "leaves the band by 17.4 N·m, also at s = {1.00}", lambda _: _fit("r", False, "s")),
    Quote(PR, "nearly no spring ({0.17} N·m/rad/kg, neutral 4.19°)",
          lambda _: _fit("l", False, "k")),
    Quote(PR, "(0.17 N·m/rad/kg, neutral {4.19}°)", lambda _: _fit("l", False, "neutral")),
    Quote(PR, "and misses the band by {1.4} N·m (at s = 0.50)", lambda _: _fit("l", False, "gap")),
    Quote(PR, "misses the band by 1.4 N·m (at s = {0.50})", lambda _: _fit("l", False, "s")),
    Quote(PR, "(its closest spring, {0.84} N·m/rad/kg, misses", lambda _: _fit("r", True, "k")),
    Quote(PR, "misses by {39.3} N·m at s = 1.00)", lambda _: _fit("r", True, "gap")),
    Quote(PR, "misses by 39.3 N·m at s = {1.00})", lambda _: _fit("r", True, "s")),
]  # fmt: skip


@pytest.mark.parametrize("quote", BAND_QUOTES, ids=lambda q: q.text[:50])
def test_prosthesis_band_figure_is_the_tools(quote):
    _check(quote, None)


def _push_off():
    """Winter 1991's ankle at the sample where it needs the largest factor on Anderson's mean
    plantarflexor capacity (the gait calibration's maximum), recomputed here from the record
    and the subject's uncalibrated strength: (phi, moment, active part, angle [deg], velocity,
    capacity [N·m/kg], factor)."""
    from topp_human.subject.calibration import normal_gait_kinetics

    strength = th.Subject(strength_calibration="none").strength
    mass, data = strength.mass, normal_gait_kinetics()
    theta, omega = data.angle["ankle"], data.velocity["ankle"]
    moment = -data.moment["ankle"]  # plantarflexor positive [N·m/kg]
    passive = strength.passive_torque("ankle", theta) / mass  # dorsiflexion positive
    needed = moment + passive  # active plantarflexion torque needed [N·m/kg]
    capacity = strength.active_torque("ankle", "plantarflexion", theta, -omega) / mass
    factor = np.where(needed > 0, needed / np.where(capacity > 0, capacity, np.inf), 0.0)
    i = int(np.argmax(factor))
    return (100 * data.phi[i], moment[i], needed[i], np.degrees(theta[i]), omega[i],
            capacity[i], factor[i])  # fmt: skip


CALIBRATION_QUOTES = [
    Quote(R, "the ankle carries {1.46} N·m/kg at 51 % of the gait cycle",
          lambda _: _push_off()[1]),
    Quote(R, "the ankle carries 1.46 N·m/kg at {51} % of the gait cycle",
          lambda _: _push_off()[0]),
    Quote(R, "({1.44} N·m/kg of it active, beyond the passive torque)", lambda _: _push_off()[2]),
    Quote(R, "at that angle ({5.7}°) and velocity", lambda _: _push_off()[3]),
    Quote(R, "and velocity ({-2.0} rad/s), is 0.88 N·m/kg", lambda _: _push_off()[4]),
    Quote(R, "and velocity (-2.0 rad/s), is {0.88} N·m/kg", lambda _: _push_off()[5]),
    Quote(R, "is 0.88 N·m/kg, a factor of {1.63} for the default subject",
          lambda _: _push_off()[6]),
]  # fmt: skip


@pytest.mark.parametrize("quote", CALIBRATION_QUOTES, ids=lambda q: q.text[:50])
def test_calibration_figure_is_the_tools(quote):
    _check(quote, None)


def test_push_off_factor_is_the_calibrations():
    """The factor recomputed above is the Winter 1991 calibration's (to 1e-9)."""
    assert abs(_push_off()[6] - _calibration(calibration="winter1991")) <= 1e-9


# ------------------------------------------------------------------------------------------------
# docs/reproduction.md: the previous default's saturation, the settings the page states as the
# defaults, and the groups it quotes (slow: solves beyond the default step)


@functools.cache
def _previous():
    """The previous default: point contacts, Winter 1991's calibration (the table's last
    column)."""
    point = th.FootGeometry(heel_depth=0.0, ball_depth=0.0)
    return th.solve(th.Subject(strength_calibration="winter1991", foot=point), explain=False)


def _previous_rank(key):
    return list(_previous().step_saturation()).index(key) + 1


def _previous_share(key):
    return 100 * _previous().step_saturation()[key]


PREVIOUS_QUOTES = [
    Quote(R, "the stance toe flexors, ranked {3}rd before, no longer bind",
          lambda _: _previous_rank("torque:toe_r:min")),
    Quote(R, "The stance toe flexors, ranked {3}rd on the previous default",
          lambda _: _previous_rank("torque:toe_r:min")),
    Quote(R, "ranked 3rd on the previous default ({21} % of the step",
          lambda _: _previous_share("torque:toe_r:min")),
    Quote(R, "after the stance ankle's dorsiflexion, {48} %, and",
          lambda _: _previous_share("torque:ankle_r:max")),
    Quote(R, "and the stance toe-tip ZMP, {25} %), no longer",
          lambda _: _previous_share("zmp:tip_r")),
]  # fmt: skip


@pytest.mark.slow
@pytest.mark.parametrize("quote", PREVIOUS_QUOTES, ids=lambda q: q.text[:50])
def test_previous_default_figure_is_the_tools(quote):
    assert [_previous_rank(k) for k in ("torque:ankle_r:max", "zmp:tip_r")] == [1, 2]
    _check(quote, None)


def _point_gait():
    point = th.FootGeometry(heel_depth=0.0, ball_depth=0.0)
    return th.solve(th.Subject(foot=point), explain=False)


SETTINGS_QUOTES = [
    Quote(R, "at the pattern's own step length, D_s = {0.706} m (the paper: 0.70 m)",
          lambda r: r.default.path.step_length),
    Quote(R, "(`FootGeometry(heel_depth={0.048}, ball_depth=0.0062)` foot lengths",
          lambda r: th.FootGeometry().heel_depth),
    Quote(R, "(`FootGeometry(heel_depth=0.048, ball_depth={0.0062})` foot lengths",
          lambda r: th.FootGeometry().ball_depth),
    Quote(R, "friction (μ = {0.67}) and the ZMP conditions",
          lambda r: r.default.settings["friction"]),
    Quote(R, "3.661 km/h with point contacts and Winter 1991's calibration; {5.917} with the new",
          lambda r: _kmh(_point_gait())),
    Quote(R, "{6.609} km/h with both, the new default", lambda r: _kmh(r.default)),
]  # fmt: skip


@pytest.mark.parametrize("quote", SETTINGS_QUOTES, ids=lambda q: q.text[:50])
def test_default_setting_is_the_tools(quote, default_run):
    _check(quote, default_run)


#: docs/groups.md's body sizes (benchmarks/groups_table.py), the groups at 100 stages.
SIZES = {"male": (70.0, 1.70), "female": (60.0, 1.65)}


@functools.cache
def _group_speeds():
    out = {}
    for sex in ("male", "female"):
        mass, height = SIZES[sex]
        for age in ("18-25", "55-65", ">65"):
            subject = th.Subject(sex=sex, age_group=age, mass=mass, height=height)
            res = th.solve(subject, n_grid=100, explain=False, grid_tolerance=None)
            out[(sex, age)] = _kmh(res)
    return out


@pytest.mark.slow
def test_beyond_the_default_groups_range():
    """ "every group now has an Anderson step, from 5.848 km/h (women over 65, 60 kg, 1.65 m) to
    6.779 km/h (young women)": the slowest and fastest of the six groups."""
    text = page_text(R)
    m = re.search(r"every group now has an Anderson step, from (\d\.\d{3}) km/h \(women over 65, "
                  r"60 kg, 1.65 m\) to (\d\.\d{3}) km/h \(young women\)", text)  # fmt: skip
    assert m, f"{R} no longer quotes the groups' range"
    speeds = _group_speeds()
    slow, fast = min(speeds, key=speeds.get), max(speeds, key=speeds.get)
    assert (slow, fast) == (("female", ">65"), ("female", "18-25")), speeds
    assert _agree(m.group(1), f"{speeds[slow]:.3f}") and _agree(m.group(2), f"{speeds[fast]:.3f}")


@functools.cache
def _group_min_scale(sex, age):
    mass, height = SIZES[sex]
    subject = th.Subject(sex=sex, age_group=age, mass=mass, height=height)
    return th.minimum_strength_scale(subject, max_scale=8.0, n_grid=100)


GROUP_QUOTES = [
    Quote(R, "the smallest uniform strength factor with a step is {0.535} (young men) to 0.937",
          lambda _: _group_min_scale("male", "18-25")),
    Quote(R, "with a step is 0.535 (young men) to {0.937} (women over 65)",
          lambda _: _group_min_scale("female", ">65")),
]  # fmt: skip


@pytest.mark.slow
@pytest.mark.parametrize("quote", GROUP_QUOTES, ids=lambda q: q.text[:50])
def test_group_strength_factor_is_the_tools(quote):
    _check(quote, None)


# ------------------------------------------------------------------------------------------------
# what the table and row checks above verify, for tests/test_docs_inventory.py: (page, exact
# substring), every number of the substring compared with a fresh run (or the paper's data)


def _table_lines(name: str, *head: str) -> str:
    """The page's lines of the one table whose header begins with ``head`` (as on the page)."""
    lines = _raw(name).splitlines()
    start = [i for i, ln in enumerate(lines) if ln.startswith("| " + " | ".join(head) + " |")]
    assert len(start) == 1, f"{name}: {len(start)} tables with the header {head}"
    end = start[0]
    while end < len(lines) and lines[end].startswith("|"):
        end += 1
    return "\n".join(lines[start[0] : end])


CLAIMS = [
    # test_speed_table_is_the_benchmarks (its paper column: test_paper_column_is_the_papers)
    (R, _table_lines(R, "limits", "rolling rear toe (default), gait calibration (default)")),
    (R, "step length 0.7060 m; s_c1 = 0.242, s_c2 = 0.504 (paper 0.21, 0.58); phase durations "
        "DSP 0.085 s, SSP_FF 0.113 s, SSP_FR 0.186 s"),
    # test_joint_table_is_the_benchmarks, test_zmp_table_..., test_friction_table_...,
    # test_saturation_table_..., test_saturation_over_the_step_...
    (R, _table_lines(R, "joint", "DSP first half")),
    (R, _table_lines(R, "phase", "min margin [cm]")),
    (R, _table_lines(R, "foot", "DSP first half")),
    (R, _table_lines(R, "phase", "constraints binding (share of the phase's duration)")),
    (R, page_text(R).split("Over the step: ", 1)[1].split(". Holds in part", 1)[0]),
    # test_presets_table_is_the_benchmarks, test_preset_prose_is_the_presets_table
    (R, _table_lines(R, "limits", "default model")),
    (R, "(a strength 1.18 times theirs gives one)"),
    (R, "its isometric speed is 3.45 km/h"),
    # test_no_step_prose_is_the_speed_tables, test_eccentric_plateau_changes_nothing_here
    (R, "no admissible motion at s = 0.990"),
    (R, "the two give the same speed to 1e-4 km/h (6.609 km/h, `th.solve`)"),
    # test_beyond_the_default_groups_range (the body sizes are docs/groups.md's inputs)
    (R, "from 5.848 km/h"),
    (R, "to 6.779 km/h (young women)"),
    # test_replay_force_plate_mean, test_readme_fastest_range_is_the_stored_predictions
    ("docs/replay.md", "Over a step its vertical mean is 9.40 N/kg, 4 % below g"),
    ("README.md", "every group has one, 5.97-6.89 km/h"),
]  # fmt: skip
