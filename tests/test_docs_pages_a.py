"""The numbers of docs/status.md, docs/dynamic-consistency.md, docs/tutorials/population.md,
docs/tutorials/prosthesis.md and docs/reproduction.md that no other check covers, against a fresh
run (issue 21, part 5; ``tests/test_docs_inventory.py`` requires every number of these pages to
be claimed by a check or inventoried).

* ``docs/dynamic-consistency.md``'s side-by-side table is written by ``benchmarks/
  consistency.py``; here each of its rows is recomputed by the benchmark's own ``row`` and
  compared with the page at the page's precision (numbers below 1e-12, the recorded walk's
  rounding-level violations, only as such). The prose and the targets' table restate its cells:
  they are compared with the fresh cells.
* ``Figure`` entries (``tests/test_docs_numbers.py``'s format and tolerance: half a unit of the
  quoted number's last digit) for the prose numbers of the five pages, mostly from the cached
  solves of ``tests/test_docs_numbers.py``.
* ``CLAIMS``: the substrings the row and table checks here verify.

Measured on this shared 2-core machine (2026-12-24, load average 8-13 from other jobs):
``-m "not slow"`` about 4 min (the consistency rows, the cached solves of
``tests/test_docs_numbers.py``, one SOCP); the slow ones about 35 min more, most of it the
population table (six groups of 10 people, 3-4 min a group) and the benchmark's 16 people
(about 6 min); the heel-off row's path fit, the paper preset's strength bisection and the
groups' bisections take the rest.
"""

from __future__ import annotations

import functools
import importlib.util
import math
import re
from pathlib import Path

import numpy as np
import pytest
from test_docs_numbers import (
    FLAT,
    ISO,
    SIZES,
    Figure,
    _calibration,
    _param,
    _population_row,
    _population_table,
    _replay_metric,
    _replay_speed,
    _replay_violation,
    default,
    group_kmh,
    kmh,
    page_text,
)
from test_docs_numbers import test_quoted_number_is_the_tools as _check_figure

import topp_human as th
from topp_human.paper import PAPER

ROOT = Path(__file__).resolve().parents[1]
NUMBER = re.compile(r"[-+]?\d+(?:\.\d+)?(?:e[-+]?\d+)?")
DC = "docs/dynamic-consistency.md"
ST = "docs/status.md"
PO = "docs/tutorials/population.md"
PR = "docs/tutorials/prosthesis.md"
RE = "docs/reproduction.md"


def _raw(name: str) -> str:
    return (ROOT / name).read_text(encoding="utf-8")


@functools.cache
def _bench(name):
    spec = importlib.util.spec_from_file_location(f"_a_{name}", ROOT / "benchmarks" / f"{name}.py")
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def _decimals(number: str) -> int:
    return len(number.lower().partition("e")[0].partition(".")[2])


def _agree(page: str, fresh: str) -> bool:
    """Two printed numbers agree at the page's precision (both below 1e-12: both rounding)."""
    a, b = float(page), float(fresh)
    if abs(a) < 1e-12 and abs(b) < 1e-12:
        return True
    dp, df = _decimals(page), _decimals(fresh)
    if dp == df and "e" not in (page + fresh).lower():
        return a == b
    return abs(a - b) <= 0.5 * 10.0**-dp + 0.5 * 10.0**-df + 1e-12


# ------------------------------------------------------------------------------------------------
# docs/dynamic-consistency.md: the side-by-side table, row by row (benchmarks/consistency.py)

N_GRID = 100  # the table's grid ("100 stages" in its head line)


def _labels():
    return [m[0] for m in _bench("consistency").MODELS]


def _page_row(label: str) -> str:
    rows = [ln for ln in _raw(DC).splitlines() if ln.startswith(f"| {label} |")]
    assert len(rows) == 1, f"{DC}: {len(rows)} rows for {label!r}"
    return rows[0]


@functools.cache
def _fresh_row(label: str) -> str:
    bench = _bench("consistency")
    model = next(m for m in bench.MODELS if m[0] == label)
    return bench.row(*model, N_GRID)


def _cells(row: str) -> list[str]:
    return [c.strip() for c in row.strip().strip("|").split("|")]


def _cell_number(model: int, column: int, k: int) -> float:
    """The k-th number of a cell of the fresh table (model and column from 0, the label 0)."""
    return float(NUMBER.findall(_cells(_fresh_row(_labels()[model]))[column])[k])


@pytest.mark.parametrize(
    "label",
    [pytest.param(label, marks=[pytest.mark.slow] if "heel-off" in label else [])
     for label in _labels()],
)  # fmt: skip
def test_consistency_row_is_a_fresh_run(label):
    page, fresh = _cells(_page_row(label)), _cells(_fresh_row(label))
    assert len(page) == len(fresh)
    for p, f in zip(page, fresh, strict=True):
        assert NUMBER.sub("#", p) == NUMBER.sub("#", f), (label, p, f)
        for a, b in zip(NUMBER.findall(p), NUMBER.findall(f), strict=True):
            assert _agree(a, b), f"{DC}, {label}: the page has {p!r}, a fresh run {f!r}"


def test_consistency_head_line_states_the_run():
    """The head line's grid and body: the grid the rows are recomputed on, the default
    subject's size."""
    text = page_text(DC)
    assert f", {N_GRID} stages), default subject (70 kg, 1.70 m, young male)" in text
    subject = th.Subject()
    assert (subject.mass, subject.height, subject.sex, subject.age_group) == (
        70.0, 1.70, "male", "18-25")  # fmt: skip


D = 0  # the default model's row
W, P, K, KP, DP = 1, 2, 3, 4, 5  # Winter 1991 alone, point contacts, kinematic, its paper body,

DC_FIGURES = [
    Figure(DC, "gait phase uniform in time; {5.15} km/h", _replay_speed),
    # the targets' table restates the default row
    Figure(DC, "| {0.016} / 0.047 BW | yes |", lambda: _cell_number(D, 1, 0)),
    Figure(DC, "| 0.016 / {0.047} BW | yes |", lambda: _cell_number(D, 1, 1)),
    Figure(DC, "| {0.058} / 0.132 BW | yes |", lambda: _cell_number(D, 2, 0)),
    Figure(DC, "| 0.058 / {0.132} BW | yes |", lambda: _cell_number(D, 2, 1)),
    Figure(DC, "| {0} % outside | yes |", lambda: _cell_number(D, 3, 0)),
    *[Figure(DC, "| single support " + " / ".join(f"{{{v}}}" if i == k else v
                                                 for i, v in enumerate(("0.22", "0.15", "0.20")))
             + "; whole step", lambda k=k: _cell_number(D, 4, k)) for k in range(3)],
    *[Figure(DC, "(`replay(path, split=\"trial\")`), " + " / ".join(
        f"{{{v}}}" if i == k else v for i, v in enumerate(("0.25", "0.15", "0.19"))) + " | yes |",
        lambda k=k: _cell_number(D, 5, k)) for k in range(3)],
    Figure(DC, "knees and ankles {1.7}-4.2 deg RMS", lambda: min(
        _cell_number(D, 6, k) for k in (4, 6, 8, 10))),
    Figure(DC, "knees and ankles 1.7-{4.2} deg RMS", lambda: max(
        _cell_number(D, 6, k) for k in (4, 6, 8, 10))),
    Figure(DC, "deg RMS, {10.3} at most; the stance", lambda: max(
        _cell_number(D, 6, k) for k in (5, 7, 9, 11))),
    Figure(DC, "anatomical hip {6.7} deg RMS, 10.9 at most |", lambda: _cell_number(D, 6, 0)),
    Figure(DC, "anatomical hip 6.7 deg RMS, {10.9} at most |", lambda: _cell_number(D, 6, 1)),
    Figure(DC, "(worst relative violation {2e-15})", _replay_violation, tol=1e-12),
    Figure(DC, "fastest step {6.609} km/h | yes |", lambda: _cell_number(D, 9, 0)),
    Figure(DC, "so the fastest step is at least {5.15} km/h", _replay_speed),
    # the prose
    Figure(DC, "(GRF x {0.016} / 0.047 BW instead", lambda: _cell_number(D, 1, 0)),
    Figure(DC, "(GRF x 0.016 / {0.047} BW instead", lambda: _cell_number(D, 1, 1)),
    Figure(DC, "BW instead of {0.026} / 0.125)", lambda: _cell_number(P, 1, 0)),
    Figure(DC, "BW instead of 0.026 / {0.125})", lambda: _cell_number(P, 1, 1)),
    Figure(DC, "(`torque:ankle_r:min` {46} % over)", lambda: 100 * _cell_number(W, 8, 2)),
    Figure(DC, "({6.7} deg RMS, 10.9 deg at most, within", lambda: _cell_number(D, 6, 0)),
    Figure(DC, "(6.7 deg RMS, {10.9} deg at most, within", lambda: _cell_number(D, 6, 1)),
]  # fmt: skip


@pytest.mark.parametrize("fig", [_param(f) for f in DC_FIGURES])
def test_dynamic_consistency_number_is_the_tools(fig):
    _check_figure(fig)


# the stance hip and the trunk: "What is left, and why"


def _anatomical_hip(path, side="r"):
    """(RMS, max) [deg] of a path's anatomical hip (thigh relative to trunk, from the landmarks)
    against the pattern's hip channel, on 2001 points of s (independent of StepPath.fidelity:
    segment directions of the landmarks, the pattern's channel read directly)."""
    s = np.linspace(0.0, 1.0, 2001)
    lm = path.landmarks(s)

    def angle(a, b):
        d = lm[b] - lm[a]
        return np.arctan2(d[:, 1], d[:, 0])

    hip = np.unwrap(angle("hip", f"knee_{side}") - angle("hip", "shoulder")) + np.pi
    phi = path.gait_phase(s) + (0.0 if side == "r" else 0.5)
    dev = np.degrees(hip - path.pattern.channels["hip"](phi))
    dev = (dev + 180.0) % 360.0 - 180.0
    return float(np.sqrt(np.mean(dev**2))), float(np.abs(dev).max())


@functools.cache
def _thigh_path():
    return th.step_path(hip_reference="thigh")


def _trunk_swing():
    """(RMS, max) [deg] of the recorded trunk angle about its half-cycle-periodic part."""
    trunk = default().path.pattern.channels["trunk"]
    phi = np.linspace(0.0, 1.0, 2000, endpoint=False)
    dev = np.degrees(trunk(phi) - trunk.even()(phi))
    return float(np.sqrt(np.mean(dev**2))), float(np.abs(dev).max())


def _recorded_walk_end(joint):
    """The recorded walk's torque per kg at the last point of single support [N·m/kg]."""
    rep = th.replay(default().path)
    return float(rep.torques_per_kg[joint][rep.single_support][-1])


def test_anatomical_hip_measure_is_the_fidelity_tables():
    """The independent measure above gives the default path's fidelity row (to 0.01 deg)."""
    fid = default().path.fidelity()["hip_r"]
    rms, peak = _anatomical_hip(default().path)
    assert abs(rms - math.degrees(fid.rms)) <= 0.01 and abs(peak - math.degrees(fid.max)) <= 0.05


DC_FIGURES_2 = [
    Figure(DC, "swings once per stride by {5.9} deg RMS", lambda: _trunk_swing()[0]),
    Figure(DC, "5.9 deg RMS ({9.1} deg at most) about its", lambda: _trunk_swing()[1]),
    Figure(DC, '(`hip_reference="thigh"`: {2.1} deg RMS)',
           lambda: math.degrees(_thigh_path().fidelity()["hip_r"].rms)),
    Figure(DC, "the anatomical hip is off by {7.8} deg RMS",
           lambda: _anatomical_hip(_thigh_path())[0]),
    Figure(DC, "the recorded walk needs -{2.03} N·m/kg (-142 N·m)",
           lambda: -_recorded_walk_end("ankle_r")),
    Figure(DC, "the recorded walk needs -2.03 N·m/kg (-{142} N·m)",
           lambda: -th.Subject().mass * _recorded_walk_end("ankle_r")),
    Figure(DC, "and -{0.73} N·m/kg at the toe joint", lambda: -_recorded_walk_end("toe_r")),
    Figure(DC, "the whole-body CoM at {0.584} H standing", lambda: th.Subject().com_height),
    Figure(DC, "whole body at {0.661} H |", lambda: th.Subject(body="paper").com_height),
    Figure(DC, "so it is {0.584} H for all", lambda: th.Subject().com_height),
    Figure(DC, "`FootGeometry(heel_depth={0.048}, ball_depth=0.0062)` foot lengths: the heel",
           lambda: th.FootGeometry().heel_depth),
    Figure(DC, "`FootGeometry(heel_depth=0.048, ball_depth={0.0062})` foot lengths: the heel",
           lambda: th.FootGeometry().ball_depth),
    Figure(DC, "a half-cycle-periodic correction of {3} harmonics",
           lambda: __import__("topp_human.path.fit", fromlist=["FitOptions"]).FitOptions()
           .trunk_order),
]  # fmt: skip


@pytest.mark.parametrize("fig", [_param(f) for f in DC_FIGURES_2])
def test_dynamic_consistency_prose_is_the_tools(fig):
    _check_figure(fig)


# ------------------------------------------------------------------------------------------------
# docs/tutorials/prosthesis.md (the device's figures of tests/test_docs_reproduction.py reused)


def _default_stiffness():
    from topp_human.constraints.passive_ankle import DEFAULT_STIFFNESS_PER_KG

    return DEFAULT_STIFFNESS_PER_KG


def _dorsiflexion_span(end):
    """Step 1 of the powered stride: the first or last s where the prosthetic ankle is at its
    dorsiflexion box (the page's device: 38.5 N·m; to 1e-6 relative)."""
    from test_docs_reproduction import _stride_ankle

    s, tau, _ = _stride_ankle()
    at = (tau >= 38.5 * (1 - 1e-6)) & (s < 1.0)
    return float(s[at].min() if end == "first" else s[at].max())


def _unloaded_from():
    """Step 2's push-off: the first s after the torque's peak where |τ| is below 1 % of it."""
    from test_docs_reproduction import _stride_ankle

    s, tau, _ = _stride_ankle()
    i = int(np.argmin(tau))
    return float(s[i:][np.abs(tau[i:]) <= 0.01 * abs(tau[i])][0])


def _fr_angle(what):
    from test_docs_reproduction import _fr_angle as fr

    return fr(what)


def _box(k):
    from test_docs_reproduction import _intact_box

    return _intact_box()[k]


MASS = 70.0  # the default subject's mass [kg] (test_consistency_head_line_states_the_run)

PR_FIGURES = [
    Figure(PR, "walking quasi-stiffness, {4.5} N·m/rad per kg", _default_stiffness),
    Figure(PR, "per kg of body mass ({315} N·m/rad at 70 kg", lambda: _default_stiffness()
           * th.Subject().mass),
    Figure(PR, "and the pattern's own step length ({0.706} m). A powered",
           lambda: default().path.step_length),
    Figure(PR, "powered:r:plantarflexion={294.1},dorsiflexion=38.5", lambda: _box(0)),
    Figure(PR, "powered:r:plantarflexion=294.1,dorsiflexion={38.5}", lambda: _box(1)),
    Figure(PR, "single support (s from {0.26} to 0.37)", lambda: _dorsiflexion_span("first")),
    Figure(PR, "single support (s from 0.26 to {0.37})", lambda: _dorsiflexion_span("last")),
    Figure(PR, "(its box allows {294.1} N·m)", lambda: _box(0)),
    Figure(PR, "then nearly unloaded from s = {1.06})", _unloaded_from),
    Figure(PR, "the stance ankle goes from {5.8}° to 13.8° of dorsiflexion",
           lambda: _fr_angle("start")),
    Figure(PR, "the stance ankle goes from 5.8° to {13.8}° of dorsiflexion",
           lambda: _fr_angle("max")),
    Figure(PR, "and back to {8.1}° in SSP_FR alone", lambda: _fr_angle("end")),
    Figure(PR, "about its toe (SSP_FR, s > {0.5})", lambda: default().phases[1][2], tol=0.005),
    Figure(PR, "the default spring ({4.5} N·m/rad/kg, neutral 0) is inside",
           _default_stiffness),
    Figure(PR, "without a power limit (6.662 against {6.609} km/h)", kmh),
    Figure(PR, "105.7 of the box's {294.1} N·m", lambda: _box(0)),
    Figure(PR, "5.03 km/h with 4 W/kg ({280} W)", lambda: 4 * th.Subject().mass),
    Figure(PR, "4.00 km/h with 3 W/kg ({210} W)", lambda: 3 * th.Subject().mass),
    Figure(PR, "and with 2 W/kg ({140} W) no step", lambda: 2 * th.Subject().mass),
    Figure(PR, "between 8 W/kg ({560} W: 6.636 km/h)", lambda: 8 * th.Subject().mass),
    Figure(PR, "and 6 W/kg ({420} W: 6.564 km/h)", lambda: 6 * th.Subject().mass),
]  # fmt: skip


@pytest.mark.parametrize("fig", [_param(f) for f in PR_FIGURES])
def test_prosthesis_prose_is_the_tools(fig):
    _check_figure(fig)


# ------------------------------------------------------------------------------------------------
# docs/reproduction.md and docs/status.md: the paper's values against topp_human.paper.PAPER, the
# engines' agreement, the ranking over the step, the default grid


def _paper(key):
    return lambda: PAPER[key]


PAPER_STEP, PAPER_V = "step_length [m]", "speed, Anderson limits [km/h]"
PAPER_ISO, SC1, SC2 = "speed, isometric limits [km/h]", "s_c1 [-]", "s_c2 [-]"


@functools.cache
def _engines_gap():
    """Relative difference of the default step time, SOCP against TOPP-RA."""
    a, b = th.solve(explain=False), th.solve(engine="socp", explain=False)
    return abs(b.step_time / a.step_time - 1)


def _preset_step_length():
    from topp_human.presets import apply_preset

    return apply_preset("paper", th.Subject(), {})[1]["step_length"]


def _default_n_grid():
    from topp_human.solver.problem import DEFAULT_N_GRID

    return DEFAULT_N_GRID


PAPER_FIGURES = [
    Figure(RE, "D_s = 0.706 m (the paper: {0.70} m), with", _paper(PAPER_STEP)),
    Figure(RE, "2.98 times the paper's {2.22} km/h. The recorded", _paper(PAPER_V)),
    Figure(RE, "isometric 8.170 km/h (the paper {5.47})", _paper(PAPER_ISO)),
    Figure(RE, "(the paper {0.21} / 0.58); the step takes", _paper(SC1)),
    Figure(RE, "(the paper 0.21 / {0.58}); the step takes", _paper(SC2)),
    Figure(RE, "the kinematic-only path fit and D_s = {0.70} m", _preset_step_length),
    Figure(RE, "its isometric speed is 3.45 km/h, not {5.47}:", _paper(PAPER_ISO)),
    Figure(RE, "Side by side with the paper (D_s ≈ {0.70} m)", _paper(PAPER_STEP)),
    Figure(RE, "| step length | 0.706 m | {0.70} m |", _paper(PAPER_STEP)),
    Figure(RE, "(4 fixed-point iterations) | {2.22} km/h |", _paper(PAPER_V)),
    Figure(RE, '(`torque_limits="isometric"`) | 8.170 km/h | {5.47} km/h |', _paper(PAPER_ISO)),
    Figure(RE, "| s_c1 / s_c2 | 0.242 / 0.504 | {0.21} / 0.58 |", _paper(SC1)),
    Figure(RE, "| s_c1 / s_c2 | 0.242 / 0.504 | 0.21 / {0.58} |", _paper(SC2)),
    Figure(RE, "(paper {5.47} against 2.22), a ratio", _paper(PAPER_ISO)),
    Figure(RE, "(paper 5.47 against {2.22}), a ratio", _paper(PAPER_V)),
    Figure(RE, "the paper's s_c1 = {0.21} and s_c2 = 0.58 are dashed", _paper(SC1)),
    Figure(RE, "the paper's s_c1 = 0.21 and s_c2 = {0.58} are dashed", _paper(SC2)),
    Figure(RE, "s_c1 = 0.242 against the paper's {0.21}; s_c2", _paper(SC1)),
    Figure(RE, "s_c2 = 0.504 against {0.58} (our heel-off", _paper(SC2)),
    Figure(RE, "2.98 times the paper's {2.22} km/h (with point", _paper(PAPER_V)),
    Figure(RE, "(5.286 against {5.47} km/h)", _paper(PAPER_ISO)),
    Figure(RE, "(Anderson's limits): {3.661} km/h with point contacts",
           lambda: kmh(calibration="winter1991", foot="point")),
    Figure(RE, "agree on the step time to {2e-9} on the default step", _engines_gap, tol=2e-9),
    Figure(RE, "at the solver's default grid ({100} stages, doubled", _default_n_grid),
    Figure(ST, "| TOPP-RA to {2e-9} on the default step time |", _engines_gap, tol=2e-9),
    Figure(ST, "default grid ({100} stages). ## The paper's", _default_n_grid),
    Figure(ST, "from the default {100} stages on", _default_n_grid),
]  # fmt: skip


@pytest.mark.parametrize("fig", [_param(f) for f in PAPER_FIGURES])
def test_paper_value_and_setting_are_the_tools(fig):
    _check_figure(fig)


def test_ranking_over_the_step():
    """docs/reproduction.md: the stance toe-joint and toe-tip ZMP "rank 1st and 2nd", the stance
    ankle's dorsiflexion 3rd, over the step."""
    ranked = list(default().step_saturation())
    assert ranked[:3] == ["zmp:toe_r", "zmp:tip_r", "torque:ankle_r:max"], ranked[:4]


# ------------------------------------------------------------------------------------------------
# docs/tutorials/population.md: the six groups' table (seed 0, 10 people, 0.6 m; about 3 min a
# group here, slow) and the non-timing records of benchmarks/population.py 16

GROUPS = [(sex, age) for sex in ("male", "female") for age in ("18-25", "55-65", ">65")]
COLUMNS = ("n", "with a step", "proven none", "median [km/h]", "q1 [km/h]", "q3 [km/h]",
           "top bottleneck", "its share [-]")  # fmt: skip


def _population_page_row(sex, age) -> str:
    rows = [ln for ln in _raw(PO).splitlines() if re.match(rf"{sex}\s+{re.escape(age)}\s", ln)]
    assert len(rows) == 1, f"{PO}: {len(rows)} rows of {sex} {age}"
    return rows[0]


def _close(page: str, fresh: float) -> bool:
    return abs(float(page) - fresh) <= 0.5 * 10.0 ** -_decimals(page) + 1e-12


@pytest.mark.slow
@pytest.mark.parametrize(("sex", "age"), GROUPS)
def test_population_row_is_a_fresh_run(sex, age):
    cells = _population_page_row(sex, age).split()
    assert cells[:2] == [sex, age]
    rest = cells[2:]
    if rest[6:8] == ["no", "step"]:  # the bottleneck "no step" is two words
        rest = [*rest[:6], "no step", *rest[8:]]
    fresh = _population_row(sex, age)
    assert len(rest) == len(COLUMNS), rest
    wrong = [(column, page, fresh[column]) for column, page in zip(COLUMNS, rest, strict=True)
             if (page != fresh[column] if column == "top bottleneck"
                 else not _close(page, float(fresh[column])))]  # fmt: skip
    assert not wrong, f"{PO}, {sex} {age}: (column, page, fresh) {wrong}"


def _median(sex, age):
    return lambda: _population_row(sex, age)["median [km/h]"]


def _with_a_step():
    return sum(_population_row(sex, age)["with a step"] for sex, age in GROUPS)


def _binding_longest(name):
    """How many of the six groups' people with a step have ``name`` as the constraint that binds
    longest: the first name of their ``binding`` record ("name 51%, ..."), read here."""
    return sum(
        1
        for sex, age in GROUPS
        for r in _population_table(sex, age).records
        if r["status"] == "ok" and (r["binding"] or "").split(",")[0].split()[:1] == [name]
    )


def _balance():
    return sum(_binding_longest(f"zmp:{edge}_r") for edge in ("toe", "tip", "hind"))


PO_FIGURES = [
    Figure(PO, "bind longest for {38} of the 44", _balance, slow=True),
    Figure(PO, "bind longest for 38 of the {44}", _with_a_step, slow=True),
    Figure(PO, "(`torque:ankle_r:max`) for {5}", lambda: _binding_longest("torque:ankle_r:max"),
           slow=True),
    Figure(PO, "(`torque:toe_r:min`) for {1}.", lambda: _binding_longest("torque:toe_r:min"),
           slow=True),
    Figure(PO, "At 0.6 m {44} of the 60 people have a step", _with_a_step, slow=True),
    Figure(PO, "At 0.6 m 44 of the {60} people have a step",
           lambda: sum(_population_row(*g)["n"] for g in GROUPS), slow=True),
    Figure(PO, "to 55-65 ({5.663}, 5.449, 5.495 km/h)", _median("male", "18-25"), slow=True),
    Figure(PO, "to 55-65 (5.663, {5.449}, 5.495 km/h)", _median("male", "55-65"), slow=True),
    Figure(PO, "to 55-65 (5.663, 5.449, {5.495} km/h)", _median("male", ">65"), slow=True),
    Figure(PO, "among the women ({5.971}, 5.460, 5.073 km/h)", _median("female", "18-25"),
           slow=True),
    Figure(PO, "among the women (5.971, {5.460}, 5.073 km/h)", _median("female", "55-65"),
           slow=True),
    Figure(PO, "among the women (5.971, 5.460, {5.073} km/h)", _median("female", ">65"),
           slow=True),
]  # fmt: skip


@pytest.mark.parametrize("fig", [_param(f) for f in PO_FIGURES])
def test_population_prose_is_the_tools(fig):
    _check_figure(fig)


N_BENCH = 16  # `benchmarks/population.py 16`


@functools.cache
def _population_bench():
    """Part 1 of benchmarks/population.py for 16 young men, without its clocks: per person the
    study's record (``solve_person``, the fast path first) and the full solve of the same person
    (the same strength, calibration "young"): (status, solved by, speed, full status, full
    speed)."""
    from topp_human.studies import monte_carlo as P

    bench = _bench("population")
    body = {"mass": 70.0, "height": 1.7}
    rows = []
    for i in range(N_BENCH):
        params = P.draw("male", "18-25", i)
        task = {
            "sex": "male",
            "age_group": "18-25",
            "index": i,
            "parameters": params,
            "body": body,
            "calibration": bench.CALIBRATION,
            "options": {},
            "fast": True,
        }
        rec = P.solve_person(task)
        strength = P.person_strength("male", "18-25", params, calibration=bench.CALIBRATION, **body)
        subject = P.with_strength(th.Subject(**body, sex="male", age_group="18-25"), strength)
        try:
            full, status = th.solve(subject, explain=False).average_speed, "ok"
        except th.ToppHumanError as exc:
            full, status = None, type(exc).__name__
        rows.append((rec["status"], rec["solved by"], rec["speed [m/s]"], status, full, subject))
    return rows  # fmt: skip


def _bench_counts(k, value):
    return sum(1 for r in _population_bench() if r[k] == value)


def _bench_agree():
    return sum(1 for r in _population_bench() if (r[2] is None) == (r[4] is None))


def _bench_diffs():
    return [abs(r[2] - r[4]) / r[4] for r in _population_bench()
            if r[2] is not None and r[4] is not None]  # fmt: skip


def _bench_outliers():
    """The people whose fast and full speeds differ by more than 1e-6 relative (the benchmark's
    report): [(index, fast, full)]."""
    return [
        (i, r[2], r[4])
        for i, r in enumerate(_population_bench())
        if r[2] is not None and r[4] is not None and abs(r[2] - r[4]) > 1e-6 * r[4]
    ]


def _outlier(index):
    found = [o for o in _bench_outliers() if o[0] == index]
    assert len(found) == 1, _bench_outliers()
    return found[0]


@functools.cache
def _tight(index):
    """A person's full solve with tol = 1e-8 [m/s]."""
    subject = _population_bench()[index][5]
    return th.solve(subject, explain=False, tol=1e-8).average_speed


def _rel(a, b):
    return abs(a - b) / b


@pytest.mark.slow
def test_population_benchmark_outliers_are_the_pages():
    """The benchmark reports person 13 (his speeds: the Figures below); person 9, reported
    until the climb's superlinear stop was corrected, agrees to 2.5e-9."""
    assert [o[0] for o in _bench_outliers()] == [13]


@pytest.mark.slow
def test_own_calibration_builds_for_the_young_men():
    """The page: calibration="own" "can be built for every one of 40 young men", "none of the
    40 young men" asks for a factor beyond Strength's range."""
    from topp_human.studies import monte_carlo as P

    for i in range(40):
        P.person_strength("male", "18-25", P.draw("male", "18-25", i), calibration="own")


BENCH_TEXT = (
    "statuses: {'ok': 14, 'infeasible': 2} solved by the fast path: 11 of 16; solved by: "
    "{'fast path': 11, 'full solve': 3, 'fast proof': 2}"
)


@pytest.mark.slow
def test_population_benchmark_records_are_fresh():
    """The non-timing lines of the page's benchmark output (benchmarks/population.py 16)."""
    text = page_text(PO)
    assert BENCH_TEXT in text
    statuses = {s: _bench_counts(0, s) for s in {r[0] for r in _population_bench()}}
    by = {b: _bench_counts(1, b) for b in {r[1] for r in _population_bench()}}
    assert statuses == {"ok": 14, "infeasible": 2}, statuses
    assert by == {"fast path": 11, "full solve": 3, "fast proof": 2}, by
    line = (f"largest relative speed difference fast vs full: {max(_bench_diffs()):.2e}; "
            f"step / no step agree for {_bench_agree()} of {N_BENCH}")  # fmt: skip
    assert line in text, line


BENCH_FIGURES = [
    Figure(PO, "ok by fast path ({1.6926407743583642}) against", lambda: _outlier(13)[1],
           tol=1e-9, slow=True),
    Figure(PO, "against the full solve's ok ({1.6926424777575475})", lambda: _outlier(13)[2],
           tol=1e-9, slow=True),
    Figure(PO, "agree on step or no step for all {16} people", _bench_agree, slow=True),
    Figure(PO, "but for person 13 ({1.0e-6}). Person 13's", lambda: _rel(*_outlier(13)[1:]),
           tol=0.05e-6, slow=True),
    Figure(PO, "It now climbs on to {1.6892379} m/s", lambda: _population_bench()[9][4],
           slow=True),
    Figure(PO, "It now climbs on to {1.6892379} m/s, as with `tol = 1e-8`", lambda: _tight(9),
           slow=True),
    Figure(PO, "and the fast path is {2.5e-9} below that.",
           lambda: 1 - _population_bench()[9][2] / _tight(9), tol=0.05e-9, slow=True),
    Figure(PO, "Person 13's is the fast path's: {1.0e-6} below the full solve",
           lambda: 1 - _outlier(13)[1] / _tight(13), tol=0.05e-6, slow=True),
    Figure(PO, "{3} of 16 go on to the full solve: the grid",
           lambda: _bench_counts(1, "full solve"), slow=True),
    Figure(ST, "agree on step or no step for {16} of 16 and on the speed to 1.0e-6",
           _bench_agree, slow=True),
    Figure(ST, "agree on step or no step for 16 of {16} and on the speed to 1.0e-6",
           lambda: len(_population_bench()), slow=True),
    Figure(ST, "for 16 of 16 and on the speed to {1.0e-6} (re-run", lambda: max(_bench_diffs()),
           tol=0.05e-6, slow=True),
    Figure(ST, "the fast path is {2.5e-9} (person 9) and",
           lambda: 1 - _population_bench()[9][2] / _tight(9), tol=0.05e-9, slow=True),
    Figure(ST, "(person 9) and {1.0e-6} (person 13) below",
           lambda: 1 - _outlier(13)[1] / _tight(13), tol=0.05e-6, slow=True),
    Figure(ST, "{3} of the 16 go on to the full solve", lambda: _bench_counts(1, "full solve"),
           slow=True),
]  # fmt: skip


@pytest.mark.parametrize("fig", [_param(f) for f in BENCH_FIGURES])
def test_population_benchmark_figure_is_the_tools(fig):
    _check_figure(fig)


# ------------------------------------------------------------------------------------------------
# docs/status.md: a summary of the other pages, recomputed (mostly the cached solves)


def _kinematic_replay(key):
    """The consistency table's kinematic row (point contacts, Winter 1991): a replay metric."""
    return _cell_number(K, {"grf_x_rms": 1, "grf_z_rms": 2}[key], 0)


@functools.cache
def _stored_predictions():
    import json

    doc = json.loads((ROOT / "docs" / "validation-predicted.json").read_text(encoding="utf-8"))
    return doc["predictions"]


def _fastest_ratio(which):
    ratios = [p["step length [m]"] / p["pattern step length [m]"] for p in _stored_predictions()]
    return min(ratios) if which == "min" else max(ratios)


def _fastest_kmh(which):
    speeds = [3.6 * p["speed [m/s]"] for p in _stored_predictions()]
    return min(speeds) if which == "min" else max(speeds)


@functools.cache
def _anderson_eccentric():
    return 3.6 * th.solve(th.Subject(eccentric="anderson"), explain=False).average_speed


@functools.cache
def _paper_preset(**kw):
    return 3.6 * th.solve(preset="paper", explain=False, **kw).average_speed


@functools.cache
def _paper_preset_scale():
    from topp_human.presets import apply_preset

    subject, kw = apply_preset("paper", th.Subject(), {})
    return th.minimum_strength_scale(subject, max_scale=8.0, **kw)


@functools.cache
def _flat_knee_l():
    return math.degrees(th.step_path(rear_toe="flat").fidelity()["knee_l"].max)


def _group_min_scale(sex, age, **kw):
    from test_docs_reproduction import _group_min_scale as scale

    return scale(sex, age) if not kw else _group_scale_at(sex, age, **kw)


@functools.cache
def _group_scale_at(sex, age, step_length):
    mass, height = SIZES[sex]
    subject = th.Subject(sex=sex, age_group=age, mass=mass, height=height)
    return th.minimum_strength_scale(subject, max_scale=8.0, n_grid=100, step_length=step_length)


def _own_failures():
    from test_docs_numbers import _own_calibration_failures

    return _own_calibration_failures()[0]


ST_FIGURES = [
    Figure(ST, "Winter 2009 pattern, D_s = {0.706} m), default grid",
           lambda: default().path.step_length),
    Figure(ST, "own step length: {6.609} km/h with Anderson's limits", kmh),
    Figure(ST, "Anderson's limits (the paper: {2.22} km/h;", _paper(PAPER_V)),
    Figure(ST, "Winter 1991's calibration: {3.661} km/h), 8.170",
           lambda: kmh(calibration="winter1991", foot="point")),
    Figure(ST, "3.661 km/h), {8.170} km/h with constant isometric", lambda: kmh(**ISO)),
    Figure(ST, "isometric limits (the paper: {5.47} km/h)", _paper(PAPER_ISO)),
    Figure(ST, "s_c1 / s_c2 = {0.242} / 0.504 (0.21 / 0.58)", lambda: default().phases[0][2]),
    Figure(ST, "s_c1 / s_c2 = 0.242 / {0.504} (0.21 / 0.58)", lambda: default().phases[1][2]),
    Figure(ST, "s_c1 / s_c2 = 0.242 / 0.504 ({0.21} / 0.58)", _paper(SC1)),
    Figure(ST, "s_c1 / s_c2 = 0.242 / 0.504 (0.21 / {0.58})", _paper(SC2)),
    Figure(ST, "It also replays the recorded walk ({5.15} km/h)", _replay_speed),
    Figure(ST, "its ground reaction is within {0.016} / 0.058 BW RMS",
           lambda: _replay_metric("grf_x_rms")),
    Figure(ST, "its ground reaction is within 0.016 / {0.058} BW RMS",
           lambda: _replay_metric("grf_z_rms")),
    Figure(ST, "(the kinematic path: {0.20} / 0.12)", lambda: _kinematic_replay("grf_x_rms")),
    Figure(ST, "(the kinematic path: 0.20 / {0.12})", lambda: _kinematic_replay("grf_z_rms")),
    Figure(ST, "(before: {75} % of single-support points outside", lambda: _cell_number(K, 3, 0)),
    Figure(ST, "outside, by up to {0.59} m)", lambda: _cell_number(K, 3, 1)),
    Figure(ST, "the moments are within {0.26} N·m/kg RMS of Winter's", lambda: max(
        _replay_metric(f"moment_rms_{j}") for j in ("hip", "knee", "ankle"))),
    Figure(ST, "(before: up to {2.2};", lambda: max(_cell_number(K, 4, k) for k in range(3))),
    Figure(ST, "(largest relative violation {2e-15}): the loaded", _replay_violation, tol=1e-12),
    Figure(ST, "(it is {6.7} deg RMS, 10.9 deg at most)", lambda: _cell_number(D, 6, 0)),
    Figure(ST, "(it is 6.7 deg RMS, {10.9} deg at most)", lambda: _cell_number(D, 6, 1)),
    Figure(ST, '(`path_fit="dynamic"`): {6.609} km/h |', kmh),
    Figure(ST, '(`path_fit="kinematic"`): {5.750} km/h |', lambda: kmh(path_fit="kinematic")),
    Figure(ST, '(`Subject(body="winter")`, CoM {0.584} H)', lambda: th.Subject().com_height),
    Figure(ST, '(`body="paper"`, CoM {0.661} H); with', lambda: th.Subject(body="paper")
           .com_height),
    Figure(ST, "with the kinematic path: {5.505} km/h |",
           lambda: kmh(body="paper", path_fit="kinematic")),
    Figure(ST, "(`FootGeometry(heel_depth={0.048}, ball_depth=0.0062)` foot lengths, from",
           lambda: th.FootGeometry().heel_depth),
    Figure(ST, "(`FootGeometry(heel_depth=0.048, ball_depth={0.0062})` foot lengths, from",
           lambda: th.FootGeometry().ball_depth),
    Figure(ST, "the paper's): {5.917} km/h |", lambda: kmh(foot="point")),
    Figure(ST, "kinematic path): {4.150} km/h |", lambda: kmh(**FLAT)),
    Figure(ST, "plantarflexors at push-off x{2.652}, toe flexors", lambda: _calibration(
        "male", "18-25")),
    Figure(ST, "toe flexors x{2.881}) |", lambda: _calibration("male", "18-25", ("toe",
                                                                               "flexion"))),
    Figure(ST, '(`"winter1991"`, x{1.628}, the previous default)', lambda: _calibration(
        "male", "18-25", calibration="winter1991"), tol=0.0005),
    Figure(ST, "the previous default): {4.79} km/h, with point contacts",
           lambda: kmh(calibration="winter1991")),
    Figure(ST, "with point contacts {3.661} km/h; each group",
           lambda: kmh(calibration="winter1991", foot="point")),
    Figure(ST, '(`Subject(eccentric="plateau")`): {6.609} km/h |', kmh),
    Figure(ST, '(`"anderson"`): {6.609} km/h |', _anderson_eccentric),
    Figure(ST, "(proven; k = {1.18}), isometric", _paper_preset_scale, tol=0.015, slow=True),
    Figure(ST, "(proven; k = 1.18), isometric {3.45} km/h",
           lambda: _paper_preset(torque_limits="isometric"), slow=True),
    Figure(ST, "the anatomical hips within 12° max ({6.7}° RMS)", lambda: _cell_number(D, 6, 0)),
    Figure(ST, "and the fastest step ({6.609} km/h) is faster than it", kmh),
    Figure(ST, "is faster than it ({5.15} km/h)", _replay_speed),
    Figure(ST, "([the six groups](groups.md)): {5.848} km/h (women over 65)",
           lambda: group_kmh("female", ">65"), slow=True),
    Figure(ST, "(women over 65) to {6.779} km/h (young women)",
           lambda: group_kmh("female", "18-25"), slow=True),
    Figure(ST, "strength factor {0.535}-0.937)", lambda: _group_min_scale("male", "18-25"),
           tol=0.01, slow=True),
    Figure(ST, "strength factor 0.535-{0.937})", lambda: _group_min_scale("female", ">65"),
           tol=0.01, slow=True),
    Figure(ST, "have none (proven, k = {1.900})",
           lambda: _group_min_scale("female", ">65", step_length=0.6), tol=0.02, slow=True),
    Figure(ST, "step is at {0.94}-0.98 times the pattern's own", lambda: _fastest_ratio("min")),
    Figure(ST, "step is at 0.94-{0.98} times the pattern's own", lambda: _fastest_ratio("max")),
    Figure(ST, "own step length, {5.97}-6.89 km/h", lambda: _fastest_kmh("min")),
    Figure(ST, "own step length, 5.97-{6.89} km/h", lambda: _fastest_kmh("max")),
    Figure(ST, "({44} of 60 people with a step", _with_a_step, slow=True),
    Figure(ST, "(44 of {60} people with a step",
           lambda: sum(_population_row(*g)["n"] for g in GROUPS), slow=True),
    Figure(ST, "are left out); {9} of 240 people", _own_failures, slow=True),
    Figure(ST, "deviates up to {20}° (knee_l) from the pattern", _flat_knee_l),
]  # fmt: skip


@pytest.mark.parametrize("fig", [_param(f) for f in ST_FIGURES])
def test_status_number_is_the_tools(fig):
    _check_figure(fig)


# ------------------------------------------------------------------------------------------------
# what the row and table checks of this module verify (tests/test_docs_inventory.py)

CLAIMS = [
    # test_consistency_row_is_a_fresh_run, test_consistency_head_line_states_the_run
    *[(DC, _page_row(label)) for label in _labels()],
    (DC, f", {N_GRID} stages), default subject (70 kg, 1.70 m, young male)"),
    # test_population_row_is_a_fresh_run, test_population_benchmark_records_are_fresh
    *[(PO, _population_page_row(sex, age)) for sex, age in GROUPS],
    (PO, BENCH_TEXT),
    (
        PO,
        "largest relative speed difference fast vs full: 1.01e-06; step / no step agree for 16 "
        "of 16",
    ),
    # test_population_benchmark_outliers_are_the_pages
    (PO, "person 13: ok by fast path"),
    # test_ranking_over_the_step
    (RE, "toe joint and toe tip rank 1st and 2nd"),
    (RE, "| constraints ranked 1st, 2nd, 3rd over the step |"),
]
