"""The command line: exit codes a shell user can act on, options with units, output files."""

import argparse
import json
import subprocess
import sys

import pytest

import topp_human
from topp_human import cli
from topp_human.__main__ import main
from topp_human.config import RunConfig
from topp_human.errors import Bottleneck, Explanation, Verdict

# A run that has a step (0.55 m, small grid) and one that cannot have one (5 % strength).
#: 120 stages: on 80 the sole patches' step at 0.55 m fails the dense re-check (exit 4)
FEASIBLE = ["--step-length", "0.55", "--n-grid", "120"]
WEAK = ["--step-length", "0.55", "--n-grid", "80", "--strength-scale", "0.05"]


def _subparser(name):
    parser = cli.build_parser()
    sub = next(a for a in parser._actions if isinstance(a, argparse._SubParsersAction))
    return sub.choices[name]


def _csv_header(path):
    """The column names of a CSV table (after its ``#`` lines of units and conventions)."""
    return next(ln for ln in path.read_text().splitlines() if not ln.startswith("#"))


def test_help_documents_exit_codes_and_units(capsys):
    assert main(["--help"]) == 0
    out = capsys.readouterr().out
    for code in ("0  success", "2  bad input", "3  no step exists", "4  the solver"):
        assert code in out
    for name in ("solve", "path", "study"):
        for action in _subparser(name)._actions:
            if action.type in (float, int):  # every numeric option states its unit
                assert "[" in action.help, action.option_strings


def test_python_m_help_subprocess():
    proc = subprocess.run(
        [sys.executable, "-m", "topp_human", "solve", "--help"],
        capture_output=True,
        text=True,
        timeout=60,
    )
    assert proc.returncode == 0, proc.stderr
    assert "--step-length M" in proc.stdout and "exit codes" in proc.stdout


def test_no_arguments_prints_the_step_beside_the_paper(capsys):
    """The main job: the default subject's verified step at the pattern's own step length,
    then the paper's experiment side by side (Anderson's published means solved too: no step,
    proven; the constant limits), then the path's fidelity."""
    assert main([]) == 0
    out = capsys.readouterr().out
    assert "average speed" in out and "step length D_s = 0.70" in out
    assert "the paper's experiment, side by side" in out
    assert "with Anderson's published means" in out and "no step (proven" in out
    assert "speed, isometric limits" in out and "5.47 km/h" in out and "2.22 km/h" in out
    assert "follows the pattern within" in out


def test_no_step_exit_codes(capsys):
    assert main(["solve", *WEAK]) == 3
    err = capsys.readouterr().err
    assert "no step exists" in err and "proven" in err
    assert "bottleneck: phase" in err and "binding constraints:" in err
    # without a subcommand the same run reports and succeeds; the old --solve flag does not
    assert main(WEAK) == 0
    out = capsys.readouterr().out
    assert "note: no step exists" in out and "joint ranges" in out
    assert main(["--solve", *WEAK]) == 3


def test_strength_calibration_option(capsys):
    """--strength-calibration none is the paper's strength model (Anderson's means): at the
    pattern's own step length it has no step, proven, with the stance ankle's plantarflexors
    binding at the end of SSP_FR (docs/reproduction.md); a bad value is exit 2 naming it."""
    assert main(["solve", "--strength-calibration", "none", "--n-grid", "60"]) == 3
    err = capsys.readouterr().err
    assert "(proven on this grid)" in err and "phase SSP_FR" in err
    assert "torque:ankle_r:min" in err
    assert main(["solve", "--strength-calibration", "gym"]) == 2
    err = capsys.readouterr().err
    assert "--strength-calibration" in err and "'gym'" in err
    assert "'gait', 'winter1991', 'group', 'none'" in err


def test_proven_and_unproven_are_told_apart(monkeypatch, capsys):
    """The first line says whether the absence of a step is proven; a proof names what has
    no step, an unproven failure gives the lower and upper bounds [m/s shown in km/h]."""

    def failing(proven):
        def no_step(self, **kwargs):
            lower, upper = (None, 0.5) if not proven else (None, None)
            verdict = Verdict(
                "no step", bottleneck=Bottleneck("DSP", 0.2, ("torque:knee_l:min",)),
                proven=proven, relaxation="velocity envelope", lower_bound=lower,
                upper_bound=upper,
            )  # fmt: skip
            raise topp_human.InfeasibleError(verdict)

        return no_step

    monkeypatch.setattr(RunConfig, "solve", failing(True))
    assert main(["solve"]) == 3
    err = capsys.readouterr().err
    assert "no step exists for this subject and run (proven on this grid)" in err
    assert "proven by: velocity envelope has no step" in err
    monkeypatch.setattr(RunConfig, "solve", failing(False))
    assert main(["solve"]) == 3
    err = capsys.readouterr().err
    assert "a step may exist (not proven)" in err
    assert "best lower bound none" in err and "upper bound 1.800 km/h" in err


def test_infeasible_extra_attributes_are_printed(monkeypatch, capsys):
    def no_step(self, **kwargs):
        verdict = Verdict(
            "no step", bottleneck=Bottleneck("SSP_FR", 0.8, ("torque:ankle_r:min",)),
            explanation=Explanation(strength_scale=1.25, friction_required=0.81),
        )  # fmt: skip
        raise topp_human.InfeasibleError(verdict)

    monkeypatch.setattr(RunConfig, "solve", no_step)
    assert main(["solve"]) == 3
    err = capsys.readouterr().err
    assert "phase SSP_FR, s = 0.8000" in err
    assert "torque:ankle_r:min" in err
    assert "1.250" in err and "0.810" in err


@pytest.mark.parametrize(
    ("exc", "code"),
    [
        (topp_human.ConvergenceError("no convergence"), 4),
        (topp_human.SolverError("back end crashed"), 4),
        (topp_human.VerificationError("re-check failed"), 4),
        (topp_human.PathError("leg cannot reach"), 2),
        (topp_human.PatternError("bad pattern"), 2),
        (RuntimeError("a bug"), 1),
    ],
)
def test_error_exit_codes(monkeypatch, capsys, exc, code):
    def fail(self, **kwargs):
        raise exc

    monkeypatch.setattr(RunConfig, "solve", fail)
    assert main(["solve"]) == code
    assert str(exc) in capsys.readouterr().err


@pytest.mark.parametrize(
    ("argv", "needle"),
    [
        (["solve", "--height", "170"], "subject.height (from --height)"),
        (["solve", "--sex", "m"], "subject.sex (from --sex)"),
        (["solve", "--engine", "cvx"], "run.engine (from --engine)"),
        (["solve", "--export", "xls"], "unknown export format"),
        (["solve", "--n-grid", "many"], "--n-grid"),
        (["solve", "no_such_file.toml"], "no_such_file.toml"),
        (["study", "no_such_study"], "no_such_study"),
        (["slove", "--step-length", "0.55"], "'slove' is not a command (did you mean 'solve'?)"),
    ],
)
def test_bad_input_exits_2(capsys, argv, needle):
    assert main(argv) == 2
    assert needle in capsys.readouterr().err


def test_config_file_and_override(tmp_path, monkeypatch, capsys):
    path = tmp_path / "run.toml"
    path.write_text("[subject]\nmass = 80.0\n[run]\nfriction = 0.5\nstep_length = 0.6\n")
    seen = {}

    def record(self, **kwargs):
        seen.update(subject=self.subject, **self.solve_options)
        raise topp_human.ConvergenceError("stop here")

    monkeypatch.setattr(RunConfig, "solve", record)
    assert main(["solve", str(path), "--friction", "0.9", "--free-ends"]) == 4
    assert seen["subject"].mass == 80.0
    assert (seen["friction"], seen["step_length"], seen["periodic"]) == (0.9, 0.6, False)


def test_solve_writes_exports_and_figures(tmp_path, capsys):
    from topp_human import plots

    argv = ["solve", *FEASIBLE, "--export", "csv,json,mot", "--out", str(tmp_path)]
    with_plots = hasattr(plots, "report")
    if with_plots:
        argv.append("--plots")
    assert main(argv) == 0
    out = capsys.readouterr().out
    assert "average speed" in out and "step length D_s = 0.5500 m" in out
    assert (tmp_path / "csv" / "profile.csv").is_file()
    torques = (tmp_path / "csv" / "torques.csv").read_text().splitlines()
    assert [ln for ln in torques if not ln.startswith("#")][0].startswith("s [-],t [s],torque_")
    doc = json.loads((tmp_path / "result.json").read_text())
    assert doc["inputs"]["config"]["run"] == {"step_length": 0.55, "n_grid": 120}
    assert doc["inputs"]["settings"]["n_grid"] == 120
    mot = (tmp_path / "stride.mot").read_text()
    assert "inDegrees=yes" in mot and "endheader" in mot
    if with_plots:
        figures = sorted((tmp_path / "figures").iterdir())
        assert figures
        for f in figures:
            assert str(f) in out
            magic = {".png": b"\x89PNG\r\n\x1a\n", ".gif": b"GIF8"}.get(f.suffix)
            if magic is not None:
                assert f.read_bytes()[: len(magic)] == magic, f.name


def test_plots_checked_before_solving(monkeypatch, capsys):
    from topp_human import plots

    monkeypatch.delattr(plots, "report", raising=False)

    def must_not_solve(self, **kwargs):
        raise AssertionError("solved before checking --plots")

    monkeypatch.setattr(RunConfig, "solve", must_not_solve)
    assert main(["solve", "--plots"]) == 2
    assert "--plots" in capsys.readouterr().err


def test_path_command(tmp_path, capsys):
    argv = ["path", "--step-length", "0.6", "--export", "csv,json", "--out", str(tmp_path)]
    assert main(argv) == 0
    out = capsys.readouterr().out
    assert "step length D_s = 0.6000 m" in out and "phases: DSP" in out
    header = _csv_header(tmp_path / "path.csv").split(",")
    assert "dorsiflexion positive" in (tmp_path / "path.csv").read_text()
    assert header[:3] == ["s [-]", "x_hip [m]", "z_hip [m]"]
    assert "angle_knee_r [rad]" in header
    doc = json.loads((tmp_path / "path.json").read_text())
    assert doc["step_length [m]"] == pytest.approx(0.6)
    assert len(doc["columns"]["s [-]"]) == 201


class _FakeTable:
    name = "fake"
    columns = ("joint", "speed [m/s]")
    records = [{"joint": "ankle", "speed [m/s]": 1.0}]

    def to_text(self):
        return "joint  speed [m/s]\nankle  1.0"

    def to_csv(self, path):
        path.write_text("joint,speed [m/s]\nankle,1.0\n")
        return path


def test_study_wiring(tmp_path, monkeypatch, capsys):
    from topp_human import studies

    calls = {}

    def fake(subject=None, *, n_jobs=None, progress=None, **options):
        calls.update(subject=subject, n_jobs=n_jobs, progress=progress, **options)
        return _FakeTable()

    monkeypatch.setitem(studies.STUDIES, "fake", fake)
    argv = ["study", "fake", "--jobs", "2", "--friction", "0.8", "--mass", "60"]
    argv += ["--param", "factor=1.5", "--param", 'joints=["ankle"]', "--out", str(tmp_path)]
    argv += ["--no-progress"]
    assert main(argv) == 0
    assert "ankle  1.0" in capsys.readouterr().out
    assert (tmp_path / "study_fake.csv").read_text().startswith("joint,speed")
    assert calls["n_jobs"] == 2 and calls["progress"] is False
    assert calls["subject"].mass == 60.0
    assert (calls["friction"], calls["factor"], calls["joints"]) == (0.8, 1.5, ["ankle"])
    # a study option given twice is an input error
    assert main(["study", "fake", "--friction", "0.8", "--param", "friction=0.7"]) == 2


def test_toe_overrides_reach_solve(monkeypatch, capsys):
    """--toe and --rear-toe reach the run's solve options (checked on a stub, no solve)."""
    seen = {}

    def no_step(self, **kwargs):
        seen.update(self.solve_options)
        raise topp_human.InfeasibleError("stub: no step")

    monkeypatch.setattr(RunConfig, "solve", no_step)
    assert main(["solve", "--toe", "locked", "--rear-toe", "rolling"]) == 3
    assert seen.get("toe") == "locked" and seen.get("rear_toe") == "rolling"
    assert main(["solve", "--rear-toe", "bent"]) == 2
    assert "run.rear_toe (from --rear-toe)" in capsys.readouterr().err


def test_path_fit_reaches_solve_and_is_checked(monkeypatch, capsys):
    """--path-fit reaches the run's solve options (a stub, no solve); a bad value is exit 2
    naming the key."""
    seen = {}

    def no_step(self, **kwargs):
        seen.update(self.solve_options)
        raise topp_human.InfeasibleError("stub: no step")

    monkeypatch.setattr(RunConfig, "solve", no_step)
    assert main(["solve", "--path-fit", "kinematic"]) == 3
    assert seen.get("path_fit") == "kinematic"
    assert main(["solve", "--path-fit", "smooth"]) == 2
    assert "run.path_fit (from --path-fit)" in capsys.readouterr().err


def test_no_step_with_outputs_writes_why(tmp_path, capsys):
    """The README's `topp-human solve --plots --export csv,json,mot` when no step exists: exit 3,
    and the files say why: the explanation as JSON (the same phase, s and binding constraints
    as an independent solve's InfeasibleError), the prescribed path as CSV (as `topp-human
    path` writes it) and a PNG of the path with the bottleneck; no .mot (no motion in time)."""
    pytest.importorskip("matplotlib")
    out = tmp_path / "out"
    code = main(["solve", *WEAK, "--plots", "--export", "csv,json,mot", "--out", str(out)])
    assert code == 3
    printed = capsys.readouterr().out
    assert "stride.mot not written" in printed and "no_step.json" in printed
    assert not (out / "stride.mot").exists()
    doc = json.loads((out / "no_step.json").read_text())
    assert doc["format"] == "topp_human.no_step"
    with pytest.raises(topp_human.InfeasibleError) as info:
        cli._config(cli.build_parser().parse_args(["solve", *WEAK])).solve()
    ref = info.value
    assert doc["phase"] == ref.phase and doc["s"] == pytest.approx(ref.s)
    assert doc["binding"] == list(ref.binding)
    assert doc["proven"] == ref.proven and doc["relaxation"] == ref.relaxation
    assert doc["inputs"]["subject"] is not None and doc["versions"]["topp_human"]
    header = _csv_header(out / "path.csv")
    assert header.startswith("s [-]") and "angle_knee_l [rad]" in header
    png = (out / "figures" / "no_step.png").read_bytes()
    assert png[:8] == b"\x89PNG\r\n\x1a\n"


def test_no_step_figure_marks_the_bottleneck():
    """plots.no_step draws the path's landmarks at the error's s in red (gid 'bottleneck:...'),
    from the path itself: the red leg's points are the path's landmarks at that s."""
    pytest.importorskip("matplotlib")
    import numpy as np

    from topp_human import plots

    path = topp_human.step_path(step_length=0.55)
    err = topp_human.InfeasibleError(
        Verdict("stub", bottleneck=Bottleneck("SSP_FF", 0.3, ("torque:ankle_r:max",)))
    )
    fig = plots.no_step(path, err, n=3, spacing=0.0)
    lines = {ln.get_gid(): ln for ln in fig.axes[0].lines}
    leg = lines["bottleneck:leg_r"]
    lm = path.landmarks([0.3])
    expected = np.array([lm[p][0] for p in plots.CHAINS["leg_r"]])
    np.testing.assert_allclose(np.column_stack(leg.get_data()), expected, atol=1e-12)
    assert "SSP_FF" in fig.axes[0].get_title() and "torque:ankle_r:max" in fig.axes[0].get_title()


def test_top_level_help_lists_every_subcommands_options(capsys):
    """`topp-human --help` lists each subcommand's options (from the parsers themselves)."""
    assert main(["--help"]) == 0
    text = capsys.readouterr().out
    sub = next(a for a in cli.build_parser()._actions if isinstance(a, argparse._SubParsersAction))
    flat = " ".join(text.split())
    for name, parser in sub.choices.items():
        assert f"{name}:" in text
        for action in parser._actions:
            if action.help == argparse.SUPPRESS or not action.option_strings:
                continue
            flag = max(action.option_strings, key=len)
            if isinstance(action, argparse.BooleanOptionalAction):
                flag = action.option_strings[0].replace("--", "--[no-]", 1)
            assert flag in flat, (name, flag)
    assert "topp-human COMMAND --help" in flat


@pytest.mark.parametrize(
    "argv, meant",
    [(["solv"], "solve"), (["replya"], "replay"), (["study", "strenght"], "strength"),
     (["solve", "--torque-limits", "isometirc"], "isometric")],
)  # fmt: skip
def test_mistyped_command_gets_a_suggestion(capsys, argv, meant):
    assert main(argv) == 2
    assert f"(did you mean {meant!r}?)" in capsys.readouterr().err
