"""The numbers of docs-c's pages that no other test checked, against a fresh run.

The pages: README.md, docs/quickstart.md, docs/replay.md, docs/cli.md, docs/glossary.md,
docs/index.md, docs/architecture.md, docs/benchmarks.md and the tutorials which-muscle.md,
ablation.md and own-pattern.md. Their other code-produced numbers are checked by
``tests/test_docs_numbers.py`` and ``tests/test_docs_reproduction.py``, or printed by code blocks
that run when the site is built; the numbers the code does not produce (literature, inputs,
timings, history, identifiers, illustrations) are listed in ``tests/data/docs_inventory/``.

Two kinds of entries, both checked here:

* :data:`FIGURES`: a quoted number recomputed, as in ``tests/test_docs_numbers.py`` (the same
  :class:`Figure`: the page must hold the text, the number must agree to half a unit of its
  last digit unless a tolerance is given);
* :data:`CLAIMS`: ``(page, exact text)`` whose numbers a test below checks (a shape, a default,
  a tolerance of the code, a no-step proof), plus every Figure's text.

The solves go through ``test_docs_numbers.kmh``/``default`` (cached, one per configuration,
shared with that module when both run). Measured alone on this shared 2-core machine
(2026-12-24, load average 14): the whole module 37 s, ``-m "not slow"`` 22 s; the slow entries
are the finite differences of which-muscle.md (two solves each) and the ablation's no-step
proof.
"""

from __future__ import annotations

import csv
import functools
import inspect
import json
import math
from pathlib import Path

import numpy as np
import pytest
import test_docs_numbers as numbers
from test_docs_numbers import Figure, default, kmh, page_text

import topp_human as th
from topp_human.result import VERIFY_DENSE_TOL, VERIFY_GRID_TOL

ROOT = Path(__file__).resolve().parents[1]

README, QS, RP, CLI = "README.md", "docs/quickstart.md", "docs/replay.md", "docs/cli.md"
WM, AB, OP = ("docs/tutorials/which-muscle.md", "docs/tutorials/ablation.md",
              "docs/tutorials/own-pattern.md")  # fmt: skip
BM = "docs/benchmarks.md"

#: The ablation tutorial's options (its code block): ``n_grid=100, explain=False``, in the
#: order ``test_docs_numbers`` passes them (its solves are cached by their keywords).
ABL = {"n_grid": 100, "explain": False}


def _param(entry):
    marks = [pytest.mark.slow] if entry.slow else []
    return pytest.param(entry, id=f"{entry.page}:{entry.text[:40]}", marks=marks)


# ------------------------------------------------------------------------------------------------
# helpers


def _torque_scale() -> float:
    """The typical magnitude the torque rows are taken relative to, over m g h (g = 9.81 m/s²,
    Anderson's): the rows of the default problem's single support."""
    from topp_human.solver.options import SolveOptions
    from topp_human.solver.problem import build_problem

    problem = build_problem(None, SolveOptions(), 100)
    rows = problem.strength_family.rows(problem.prepared[1].dyn)
    sub = th.Subject()
    ratio = rows.scale / (sub.mass * 9.81 * sub.height)
    assert np.ptp(ratio) <= 1e-12, ratio  # one scale for every torque row
    return float(ratio[0])


@functools.cache
def _default_replay():
    return th.replay(default().path, subject=default().subject)


def _moment_rms():
    metrics = _default_replay().metrics()
    return max(metrics[f"moment_rms_{j}"] for j in ("hip", "knee", "ankle"))


@functools.cache
def _sens():
    return th.sensitivity(default())


@functools.cache
def _fd(name, h):
    """(central difference, v(1 - h), v(1 + h)) on the default subject [m/s]."""
    from topp_human.sensitivities import finite_difference

    return finite_difference(default().subject, name, h)


def _hip_curvature() -> float:
    """The largest relative gap [%] between the hip flexors' one-sided differences at
    h = 1e-2 (against the default solve) and their multiplier derivative."""
    _, v_minus, v_plus = _fd("hip_flexion", 1e-2)
    v0 = default().average_speed
    left = (v0 - v_minus) / -math.log1p(-1e-2)
    right = (v_plus - v0) / math.log1p(1e-2)
    exact = _sens().speed["hip_flexion"]
    return 100 * max(abs(left / exact - 1), abs(right / exact - 1))


def _young_men_fraction_of_maximum() -> float:
    """The stored fastest step of the young men (docs/validation-predicted.json, the run
    docs/validation.md prints) over their measured maximum (docs/validation-measured.csv)."""
    stored = json.loads((ROOT / "docs/validation-predicted.json").read_text(encoding="utf-8"))
    pred = next(p for p in stored["predictions"] if (p["sex"], p["age group"]) == ("male", "18-25"))
    with (ROOT / "docs/validation-measured.csv").open(newline="", encoding="utf-8") as fh:
        rec = next(r for r in csv.DictReader(fh) if (r["sex"], r["age group"]) == ("male", "18-25"))
    return pred["speed [m/s]"] / float(rec["maximum [m/s]"])


def _paper_preset_step_length() -> float:
    from topp_human.presets import PRESETS

    return PRESETS["paper"]["solve"]["step_length"]


# ------------------------------------------------------------------------------------------------
# quoted numbers, recomputed

FIGURES = [
    # README
    Figure(README, "(Anderson limits, default grid of {100} stages, grid error",
           lambda: default().grid_speeds[0][0]),
    Figure(README, '(`Subject(body="winter")`: whole-body CoM at {0.584} H)',
           lambda: th.Subject().com_height),
    Figure(README, '`body="paper"` ({0.661} H; with the kinematic path',
           lambda: th.Subject(body="paper").com_height),
    Figure(README, "Table 1's body, the kinematic path, {0.70} m", _paper_preset_step_length),
    Figure(README, "the young men's is {0.73} of their measured maximum",
           _young_men_fraction_of_maximum),
    # quickstart
    Figure(QS, "the default is {100} (doubled while the re-check",
           lambda: default().grid_speeds[0][0]),
    Figure(QS, "the grid-error check's solve on {203} stages changes this speed",
           lambda: default().grid_speeds[1][0]),
    Figure(QS, "(torques to {0.1} m g h, forces to body weight)", _torque_scale, tol=1e-12),
    Figure(QS, "whose violations exceed {1e-6} at the grid points",
           lambda: VERIFY_GRID_TOL, tol=1e-15),
    Figure(QS, "at the grid points or {5} % between them",
           lambda: 100 * VERIFY_DENSE_TOL, tol=1e-12),
    # replay.md
    Figure(RP, "uniform in time over the step (`n`, {201} by default)",
           lambda: _default_replay().s.size, tol=0),
    Figure(RP, "{0.1} m g h for torques, body weight for contact", _torque_scale, tol=1e-12),
    Figure(RP, "and ankle moments are within {0.26} N·m/kg RMS of Winter's", _moment_rms),
    # which-muscle.md
    Figure(WM, "differ from the multiplier by {0.2} %: the curvature", _hip_curvature,
           tol=0.05, slow=True),
    # ablation.md: the friction study's None row against its mu = 0.67 row
    Figure(AB, "costs 0.04 % (6.606 km/h), no limit gains {0.02} %",
           lambda: 100 * (kmh(**ABL, friction=None) / kmh(**ABL, friction=0.67) - 1)),
    Figure(AB, "the check grid of {203} stages changes the baseline's speed",
           lambda: default().grid_speeds[1][0]),
    # benchmarks.md: the model its third step's run was on
    Figure(BM, "(the loaded sole patch, {6.609} km/h)", lambda: kmh()),
]  # fmt: skip


@pytest.mark.parametrize("fig", [_param(f) for f in FIGURES])
def test_quoted_number_is_the_tools(fig):
    numbers.test_quoted_number_is_the_tools(fig)


# ------------------------------------------------------------------------------------------------
# claims checked by a test of their own

#: (page, exact text): the numbers in the text are checked by the test named in the comment.
CLAIMS: list[tuple[str, str]] = [
    # test_default_subject
    (README, "young male, 70 kg, 1.70 m, Winter 2009 pattern"),
    # test_path_arrays_have_the_quoted_shape
    (README, 'print(path.phases) # (("DSP", 0.0, s_c1), ("SSP_FF", ...), ...)'),
    (README, "q, dq, ddq = path.evaluate(s) # (201, 11) each"),
    (README, "points = path.landmarks(s) # heel_r, toe_r, tip_r, ... (201, 2) [m]"),
    # test_engines_agree_as_quoted
    (README, "print(abs(check.step_time - result.step_time) / result.step_time) # below 1e-8"),
    # test_default_foot_geometry
    (README, "(`FootGeometry(heel_depth=0.048, ball_depth=0.0062)` foot lengths"),
    # test_strength_study_default_factor
    (README, "table = studies.strength(n_grid=60, n_jobs=1) # +20 % per joint"),
    (README, "topp-human study strength --jobs 2 # the +20 % study, by re-solving"),
    (CLI, "topp-human study strength --jobs 2 # the same by re-solving (+20 % per joint)"),
    # test_replay_feasible_tolerance
    (RP, "no row is violated by more than `FEASIBLE_TOL` = 10⁻⁶ (relative)"),
    # test_pattern_closure_tolerances
    (OP, "(angles within 5 deg, hip height within 1 cm, forward speed within 0.1 m/s)"),
    # test_finite_differences_agree_as_quoted
    (WM, "On the default subject at h = 1e-3 it agrees with the multipliers to 1e-6 relatively "
         "for the strength capacities where the speed is differentiable"),
    (WM, "and to 3e-4 for friction"),
    # test_ablation_means_have_no_step
    (AB, "Anderson's means have no step (proven; the conflict is in SSP_FR at s = 0.990"),
    # test_pattern_fit_order
    (README, "(order-8 Fourier fits)"),
    (OP, "fitted with an order-8 Fourier series"),
    # test_pattern_forward_speed_range
    (OP, "speed of the body [m/s], in (0, 5)"),
    # test_exit_codes (the runs: tests/test_cli.py::test_no_step_exit_codes)
    (README, "and still exits 0; `topp-human solve` exits 3 then"),
    (README, "topp-human # the default step beside the paper (exit 0)"),
    (README, "Exit codes: 0 success, 2 bad input or configuration, 3 no step exists"),
    (README, "4 solver/convergence failure, 1 unexpected error"),
    (CLI, "is an error (exit code 2)"),
    (CLI, "`solve` exits with 3"),
    # checked in tests/test_docs_reproduction.py (test_readme_fastest_range_is_the_stored_
    # predictions and test_replay_force_plate_mean): a stored prediction, the data
    (README, "every group has one, 5.97-6.89 km/h"),
    (RP, "Over a step its vertical mean is 9.40 N/kg, 4 % below g"),
]  # fmt: skip


def _claimed(page, text):
    assert (page, text) in CLAIMS, (page, text)
    assert " ".join(text.split()) in page_text(page), f"{page} no longer says {text!r}"


def test_default_subject():
    _claimed(README, "young male, 70 kg, 1.70 m, Winter 2009 pattern")
    sub = th.Subject()
    assert (sub.sex, sub.age_group, sub.mass, sub.height) == ("male", "18-25", 70.0, 1.70)
    assert th.load_pattern().name == th.load_pattern("winter2009").name


def test_path_arrays_have_the_quoted_shape():
    """The README's path example: the phases, the arrays on its 201 points."""
    _claimed(README, 'print(path.phases) # (("DSP", 0.0, s_c1), ("SSP_FF", ...), ...)')
    _claimed(README, "q, dq, ddq = path.evaluate(s) # (201, 11) each")
    _claimed(README, "points = path.landmarks(s) # heel_r, toe_r, tip_r, ... (201, 2) [m]")
    path = default().path
    (first, start, s_c1), (second, s_start, _), _ = path.phases
    assert (first, start, second, s_start) == ("DSP", 0.0, "SSP_FF", s_c1)
    s = np.linspace(0.0, 1.0, 201)
    q, dq, ddq = path.evaluate(s)
    assert q.shape == dq.shape == ddq.shape == (201, 11)
    points = path.landmarks(s)
    assert {"heel_r", "toe_r", "tip_r"} <= set(points)
    assert all(v.shape == (201, 2) for v in points.values())


def test_engines_agree_as_quoted():
    """The README's SOCP check of the default solve: the two engines' step times (measured
    2026-12-24: 1.7e-9 apart, relatively)."""
    _claimed(README, "print(abs(check.step_time - result.step_time) / result.step_time) "
                     "# below 1e-8")  # fmt: skip
    check = th.solve(engine="socp")
    assert abs(check.step_time - default().step_time) / default().step_time < 1e-8


def test_default_foot_geometry():
    _claimed(README, "(`FootGeometry(heel_depth=0.048, ball_depth=0.0062)` foot lengths")
    foot = th.FootGeometry()
    assert (foot.heel_depth, foot.ball_depth) == (0.048, 0.0062)
    assert th.Subject().foot_geometry == foot


def test_strength_study_default_factor():
    """ "+20 %": the strength study's default factor, which the README's call and the CLI use."""
    for page, text in CLAIMS:
        if "+20 %" in text:
            _claimed(page, text)
    from topp_human import studies

    assert inspect.signature(studies.strength).parameters["factor"].default == 1.2


def test_replay_feasible_tolerance():
    from topp_human.replay import FEASIBLE_TOL

    _claimed(RP, "no row is violated by more than `FEASIBLE_TOL` = 10⁻⁶ (relative)")
    assert FEASIBLE_TOL == 1e-6


def test_pattern_closure_tolerances():
    from topp_human.pattern import pattern

    _claimed(OP, "(angles within 5 deg, hip height within 1 cm, forward speed within 0.1 m/s)")
    assert abs(pattern.CLOSURE_TOL_ANGLE - math.radians(5.0)) <= 1e-15
    assert pattern.CLOSURE_TOL_HEIGHT == 0.01
    assert pattern.CLOSURE_TOL_SPEED == 0.1


def test_pattern_fit_order():
    _claimed(README, "(order-8 Fourier fits)")
    _claimed(OP, "fitted with an order-8 Fourier series")
    assert inspect.signature(th.load_pattern).parameters["order"].default == 8
    assert {getattr(th.load_pattern(), c).order for c in ("hip", "knee", "ankle", "trunk")} == {8}


def test_pattern_forward_speed_range():
    from topp_human.pattern import pattern

    _claimed(OP, "speed of the body [m/s], in (0, 5)")
    assert pattern.FORWARD_SPEED_RANGE == (0.0, 5.0)


def test_exit_codes():
    """The exit codes the README and docs/cli.md give: the command line's constants and the
    error classes they map (the runs that exit 0 and 3: tests/test_cli.py)."""
    from topp_human import cli
    from topp_human.errors import ConfigError, ConvergenceError, PatternError

    for page, text in CLAIMS:
        if "exit" in text.lower() and page in (README, CLI):
            _claimed(page, text)
    assert (cli.EXIT_OK, cli.EXIT_UNEXPECTED, cli.EXIT_INPUT, cli.EXIT_INFEASIBLE,
            cli.EXIT_SOLVER) == (0, 1, 2, 3, 4)  # fmt: skip
    assert cli.exit_code(ConfigError("bad")) == cli.exit_code(PatternError("bad")) == 2
    assert cli.exit_code(ConvergenceError("no")) == 4
    assert cli.exit_code(RuntimeError("bug")) == 1
    assert cli.exit_code(th.InfeasibleError.__new__(th.InfeasibleError)) == 3  # by class


#: The strength capacities of which-muscle.md's oracle paragraph (the hip flexors and the ankle
#: dorsiflexors, the differentiable ones that bind); friction separately.
FD_STRENGTH = ("hip_flexion", "ankle_dorsiflexion")


@pytest.mark.slow
def test_finite_differences_agree_as_quoted():
    """which-muscle.md: at h = 1e-3 the central differences agree with the multipliers to 1e-6
    relatively for the differentiable strength capacities (measured 3.4e-7) and to 3e-4 for
    friction (measured 2.6e-4)."""
    _claimed(
        WM,
        "On the default subject at h = 1e-3 it agrees with the multipliers to 1e-6 "
        "relatively for the strength capacities where the speed is differentiable",
    )
    _claimed(WM, "and to 3e-4 for friction")  # fmt: skip
    sens = _sens()
    for name in FD_STRENGTH:
        assert sens.differentiable[name], name
        assert abs(_fd(name, 1e-3)[0] / sens.speed[name] - 1) <= 1e-6, name
    assert sens.differentiable["friction"]
    assert abs(_fd("friction", 1e-3)[0] / sens.speed["friction"] - 1) <= 3e-4


@pytest.mark.slow
def test_ablation_means_have_no_step():
    """ablation.md: Anderson's means (the page's options) have no step, proven, in SSP_FR at
    s = 0.990, between `torque:ankle_r:min` and the ZMP rows at the stance toe."""
    _claimed(AB, "Anderson's means have no step (proven; the conflict is in SSP_FR at s = 0.990")
    assert ("between the stance ankle's plantarflexion limit `torque:ankle_r:min` and the ZMP "
            "rows at the stance toe") in page_text(AB)  # fmt: skip
    with pytest.raises(th.InfeasibleError) as info:
        th.solve(th.Subject(strength_calibration="none"), **ABL)
    err = info.value
    assert err.proven and err.phase == "SSP_FR", (err.proven, err.phase)
    assert abs(err.s - 0.990) <= 0.0005 + 1e-9, err.s
    assert "torque:ankle_r:min" in err.binding, err.binding
    assert any(k.startswith("zmp:") and k.endswith("_r") for k in err.binding), err.binding


# Every Figure counts as a claim of its text (tests/test_docs_inventory.py reads CLAIMS).
CLAIMS += [(f.page, f.text) for f in FIGURES]
