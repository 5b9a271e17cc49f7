"""Constraint families as plug-ins: a new family is one class, and the solver, the
verification, the saturation shares, the explanation of an infeasible step, the TOML
configuration and the command line take it as it is.

The family below, ``KneeCap``, is the whole of such a plug-in (the kind of file a new family
is): a symmetric cap on one knee's torque, registered under ``knee_cap`` with the schema of its
parameters, which makes it the TOML table ``[run.constraints.knee_cap]`` and the flag
``--constraint knee_cap:cap=...`` (docs/architecture.md, "A constraint family").
"""

from __future__ import annotations

import json

import numpy as np
import pytest

import topp_human as th
from topp_human.cli import EXIT_INPUT, EXIT_OK, main
from topp_human.config import config_from_dict
from topp_human.constraints import PathConstraint, bound_rows, register_family, remedies_of
from topp_human.schema import Field, number
from topp_human.solver.engine import SolveOptions, default_constraints

FAST = dict(step_length=0.6, n_grid=120, explain=False, torque_limits="isometric")


@register_family(
    "knee_cap",
    {
        "cap": number("N*m", "largest knee torque", 0.0, 1e4, lo_open=True),
        "joint": Field("str", "-", "the knee capped", choices=("knee_r", "knee_l")),
    },
    required=("cap",),
    doc="a cap on one knee's torque",
)
class KneeCap(PathConstraint):
    """``|tau_knee| <= cap`` [N·m] on one knee: a third family, written from the base alone."""

    family = "knee_cap"

    def __init__(self, cap: float, joint: str = "knee_r"):
        self.cap = float(cap)
        self.joint = joint

    def rows(self, dyn, x_ref=None):
        n = dyn.s.size
        flat, on = np.zeros(n), np.ones(n, dtype=bool)
        return bound_rows(dyn, self.joint, [
            (f"knee_cap:{self.joint}:max", 1, np.full(n, self.cap), flat, flat, on),
            (f"knee_cap:{self.joint}:min", -1, np.full(n, -self.cap), flat, flat, on),
        ], scale=100.0)  # fmt: skip

    def joint_limits(self, joint, theta, thetadot):
        if joint != self.joint:
            return None
        return np.full(np.shape(theta), -self.cap), np.full(np.shape(theta), self.cap)


@pytest.fixture(scope="module")
def baseline():
    return th.solve(**FAST)


def test_a_third_family_is_solved_verified_and_reported(baseline):
    """Added to the default families: the torque respects it, verify() reports it under its
    name (the issue's KeyError), its rows appear in the saturation shares, torque_limits
    intersect it, and a tighter feasible set is never faster (convex case: exact)."""
    peak = float(np.nanmax(np.abs(baseline.torques["knee_r"])))
    cap = 0.8 * peak
    r = th.solve(constraints=[default_constraints, KneeCap(cap)], **FAST)
    assert np.nanmax(np.abs(r.torques["knee_r"])) <= cap * (1.0 + 1e-8)
    report = r.verify()
    assert report["knee_cap_grid"] < 1e-6 and "knee_cap" in report
    assert any(k.startswith("knee_cap:") for sh in r.saturation.values() for k in sh)
    assert np.all(r.torque_limits["knee_r"][:, 1] <= cap)
    assert r.average_speed <= baseline.average_speed * (1.0 + 1e-9)
    assert r.settings["constraints"] == ("torque", "contact", "knee_cap")


def test_a_third_family_is_named_when_it_makes_the_step_infeasible():
    with pytest.raises(th.InfeasibleError) as info:
        th.solve(constraints=[default_constraints, KneeCap(1.0)], **FAST)
    assert any(b.startswith("knee_cap:knee_r") for b in info.value.binding)


def test_a_factory_sees_the_subject_and_the_options():
    """A callable item is called with the solve's subject and options (so that a strength
    search of the explanation rebuilds it for each scaled subject)."""
    seen = []

    def factory(subject, options):
        seen.append((subject.mass, options.friction))
        return KneeCap(1e4)

    th.solve(th.Subject(mass=75.0), constraints=[default_constraints, factory], **FAST)
    assert seen and set(seen) == {(75.0, 0.67)}  # once per solve, the grid check's included
    seen.clear()
    th.solve(
        th.Subject(mass=75.0), constraints=[default_constraints, factory], grid_tolerance=None,
        **FAST,
    )  # fmt: skip
    assert seen == [(75.0, 0.67)]


@pytest.mark.parametrize(
    ("constraints", "needle"),
    [
        ([KneeCap], "neither a PathConstraint instance"),
        ([42], "neither a PathConstraint instance"),
        ([], "at least one constraint family"),
        ([lambda s, o: "x"], "not a PathConstraint"),
    ],
)
def test_bad_constraint_lists_are_explained(constraints, needle):
    with pytest.raises(th.ConfigError, match=needle):
        th.solve(constraints=constraints, **FAST)


def test_solve_options_validate_and_replace():
    opts = SolveOptions(step_length=0.6, n_grid=120)
    assert opts.replace(friction=0.5).friction == 0.5 and opts.friction == 0.67
    assert opts.steps(th.Subject()) == 1
    with pytest.raises(th.ConfigError, match="tol"):
        SolveOptions(tol=2.0)
    with pytest.raises(th.ConfigError, match="stride"):
        SolveOptions(stride="yes")
    with pytest.raises(th.ConfigError, match="unknown option"):
        opts.replace(frictoin=0.5)


def test_a_registered_family_is_a_toml_table():
    """``[run.constraints.knee_cap]`` adds the family to the default ones, validated against
    its schema (a bad value names the key, the value and the range)."""
    cfg = config_from_dict({"run": {"constraints": {"knee_cap": {"cap": 150.0}}}})
    first, cap = cfg.solve_options["constraints"]
    assert first is default_constraints and isinstance(cap, KneeCap)
    assert (cap.cap, cap.joint) == (150.0, "knee_r")
    assert cfg.as_dict()["run"]["constraints"] == {"knee_cap": {"cap": 150.0}}
    with pytest.raises(
        th.ConfigError, match=r"run\.constraints\.knee_cap\.cap = -1\.0.*\(0, 10000\]"
    ):
        config_from_dict({"run": {"constraints": {"knee_cap": {"cap": -1.0}}}})
    with pytest.raises(th.ConfigError, match=r"knee_cap\.cap = None is missing"):
        config_from_dict({"run": {"constraints": {"knee_cap": {"joint": "knee_l"}}}})
    with pytest.raises(th.ConfigError, match="did you mean 'knee_cap'"):
        config_from_dict({"run": {"constraints": {"knee_cpa": {"cap": 1.0}}}})


def test_a_registered_family_is_a_command_line_flag(baseline, tmp_path, capsys):
    """``--constraint knee_cap:cap=...`` solves with the cap: the exported torques respect it
    and the settings name the family; a bad value exits with 2 naming the range."""
    cap = 0.8 * float(np.nanmax(np.abs(baseline.torques["knee_r"])))
    argv = ["solve", "--step-length", "0.6", "--n-grid", "120", "--torque-limits", "isometric",
            "--constraint", f"knee_cap:cap={cap!r}", "--export", "json",
            "--out", str(tmp_path)]  # fmt: skip
    assert main(argv) == EXIT_OK
    doc = json.loads((tmp_path / "result.json").read_text())
    assert doc["inputs"]["settings"]["constraints"] == ["torque", "contact", "knee_cap"]
    assert doc["inputs"]["config"]["run"]["constraints"] == {"knee_cap": {"cap": cap}}
    knee = np.asarray(doc["arrays"]["torques"]["knee_r"], dtype=float)
    assert np.nanmax(np.abs(knee)) <= cap * (1.0 + 1e-8)
    capsys.readouterr()
    assert main(["solve", "--constraint", "knee_cap:cap=0"]) == EXIT_INPUT
    assert "(0, 10000]" in capsys.readouterr().err


def test_families_declare_what_relaxes_their_rows():
    """The explanation searches the knobs the binding rows' families declare (no family-name
    matching): torque rows the strength, friction rows the friction, a device's rows another
    device; rows of a family without a remedy (this file's knee_cap, the zmp rows) add none."""
    binding = ["torque:ankle_r:max", "friction:foot_r:+", "zmp:heel_r", "knee_cap:knee_r:max"]
    assert remedies_of(binding) == {"strength", "friction"}
    assert remedies_of(["prosthesis:ankle_r:law"]) == {"device"}
    assert remedies_of(["knee_cap:knee_r:min"]) == set()
    with pytest.raises(TypeError, match="one remedy"):

        class Confused(PathConstraint):  # noqa: F841 - defining it is the test
            family = "confused"
            remedies = {"torque": "friction"}
