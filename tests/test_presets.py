"""``preset="paper"``: the reference paper's choices in one switch (topp_human.presets)."""

from __future__ import annotations

import pytest

import topp_human as th
from topp_human.config import config_from_dict
from topp_human.errors import ConfigError
from topp_human.presets import PRESETS, SOLVE_DEFAULTS, SUBJECT_DEFAULTS, apply_preset
from topp_human.subject import FootGeometry

FAST = {"n_grid": 100, "grid_tolerance": None, "explain": False}
# The paper's setup written out by hand, option by option (the oracle for the preset).
PAPER_SUBJECT = {"strength_calibration": "none", "eccentric": "anderson", "body": "paper"}
# ... and its point contacts: fields of the subject's foot (FootGeometry), not of the Subject
PAPER_FOOT = {"heel_depth": 0.0, "ball_depth": 0.0}
PAPER_SOLVE = {"rear_toe": "flat", "path_fit": "kinematic", "step_length": 0.70}


def test_paper_preset_lists_the_papers_choices():
    assert dict(PRESETS["paper"]["subject"]) == {**PAPER_SUBJECT, **PAPER_FOOT}
    assert dict(PRESETS["paper"]["solve"]) == PAPER_SOLVE
    # the defaults it replaces are the library's own
    subject = th.Subject()
    fields = {k: getattr(subject.foot_geometry if k in PAPER_FOOT else subject, k)
              for k in SUBJECT_DEFAULTS}  # fmt: skip
    assert fields == dict(SUBJECT_DEFAULTS)
    import inspect

    sig = inspect.signature(th.solve).parameters
    assert {k: sig[k].default for k in SOLVE_DEFAULTS} == dict(SOLVE_DEFAULTS)


def test_paper_preset_equals_the_options_one_by_one():
    by_hand = th.solve(
        th.Subject(**PAPER_SUBJECT, foot=FootGeometry(**PAPER_FOOT)),
        torque_limits="isometric", **PAPER_SOLVE, **FAST,
    )  # fmt: skip
    preset = th.solve(preset="paper", torque_limits="isometric", **FAST)
    assert preset.average_speed == by_hand.average_speed
    assert preset.step_time == by_hand.step_time
    assert preset.path.step_length == pytest.approx(0.70, abs=1e-12)
    # and it differs from the default model (so the preset did something)
    default = th.solve(torque_limits="isometric", **FAST)
    assert abs(default.average_speed - preset.average_speed) > 0.01 * default.average_speed


def test_paper_preset_with_anderson_limits_has_the_papers_verdict():
    """The paper's model (Anderson's means, flat toe) has no step on the default subject; the
    preset gives the same verdict as the options written out."""
    with pytest.raises(th.InfeasibleError) as by_hand:
        paper = th.Subject(**PAPER_SUBJECT, foot=FootGeometry(**PAPER_FOOT))
        th.solve(paper, **PAPER_SOLVE, **FAST)
    with pytest.raises(th.InfeasibleError) as preset:
        th.solve(preset="paper", **FAST)
    assert preset.value.phase == by_hand.value.phase
    assert preset.value.s == pytest.approx(by_hand.value.s)


def test_non_default_choices_win_over_the_preset():
    subject, options = apply_preset(
        "paper", th.Subject(strength_calibration="group"), {"step_length": 0.6}
    )
    assert subject.strength_calibration == "group"  # given, not the default: kept
    assert subject.body == "paper" and subject.eccentric == "anderson"
    assert options == {"step_length": 0.6, "rear_toe": "flat", "path_fit": "kinematic"}
    same, opts = apply_preset(None, subject, {"step_length": 0.6})
    assert same is subject and opts == {"step_length": 0.6}


def test_config_preset_and_file_keys_win():
    cfg = config_from_dict({"run": {"preset": "paper", "rear_toe": "rolling"}})
    assert {k: getattr(cfg.subject, k) for k in PAPER_SUBJECT} == PAPER_SUBJECT
    assert cfg.solve_options["rear_toe"] == "rolling"  # written in the file: wins
    assert cfg.solve_options["path_fit"] == "kinematic"
    assert cfg.solve_options["step_length"] == 0.70
    assert "preset" not in cfg.solve_options
    assert cfg.as_dict()["run"]["preset"] == "paper"


def test_unknown_preset_rejected():
    with pytest.raises(ConfigError, match="preset = 'papers'.*'paper'"):
        th.solve(preset="papers")
    with pytest.raises(ConfigError, match="run.preset"):
        config_from_dict({"run": {"preset": "nope"}})
