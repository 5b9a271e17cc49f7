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
from topp_human.solver.options import SolveOptions
from topp_human.solver.problem import default_constraints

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


class StrongKneeCap(KneeCap):
    """A knee cap made of a strength: ``|tau_knee| <= cap * s`` with ``s`` the strength's knee
    extension factor, with the
    :class:`~topp_human.constraints.StrengthFamily` capability and no relation to TorqueLimits.
    Its constant box widens the cap by 1 N·m per rad/s of the largest knee speed it is given,
    and records what the solver asked."""

    def __init__(self, strength, cap, joint="knee_r", *, velocity=False, calls=None):
        self.strength, self.unit, self.velocity = strength, float(cap), velocity
        self.calls = [] if calls is None else calls
        super().__init__(cap * strength.scale[("knee", "extension")], joint)

    @property
    def depends_on_velocity(self):
        return self.velocity  # the rows ignore x_ref: a velocity-dependent family in name

    def with_strength(self, strength):
        return StrongKneeCap(strength, self.unit, self.joint, velocity=self.velocity,
                             calls=self.calls)  # fmt: skip

    def constant_box(self, angles, speed):
        self.calls.append(("constant_box", dict(speed), {j: a.copy() for j, a in angles.items()}))
        wide = self.cap + 1.0 * speed[self.joint]
        return {self.joint: (-wide, wide)}

    def with_box(self, box):
        self.calls.append(("with_box", dict(box)))
        return KneeCap(box[self.joint][1], self.joint)


def test_any_family_may_carry_the_strength():
    """The solver finds the strength family by its members, not by its class: a toy family
    (no TorqueLimits in the problem) is the one a constant-box solve asks for its box and
    swaps for the box, and the one a StrengthBatch swaps per strength. Oracles: the speed the
    solver gives the box bounds the knee speed of the step it then finds (no step is faster
    than the speed bounds; at the grid points exactly), the angles it gives span the step's,
    and the step meets the box but not the toy's own cap (the box replaced it); a family
    without the members is no strength family."""
    from topp_human.constraints import ContactConditions, StrengthFamily, TorqueLimits
    from topp_human.solver.batch import StrengthBatch
    from topp_human.solver.problem import build_problem

    strength = th.Subject().strength
    toy = StrongKneeCap(strength, 40.0)  # binding: the step wants about 70 N·m at the knee
    assert isinstance(toy, StrengthFamily) and not isinstance(toy, TorqueLimits)
    assert not isinstance(KneeCap(1.0), StrengthFamily)
    opts = dict(FAST, torque_limits="constant", grid_tolerance=None)
    r = th.solve(constraints=[ContactConditions(0.67), toy], **opts)
    (_, speed, angles), (_, box) = toy.calls  # one box asked for, then one swap
    assert dict(r.settings["constant_box"]) == box
    knee_speed = np.abs(np.asarray(r.joint_velocities["knee_r"], dtype=float))
    assert np.nanmax(knee_speed) <= speed["knee_r"] * (1.0 + 1e-9)
    step = np.asarray(r.joint_angles["knee_r"], dtype=float)
    assert angles["knee_r"].min() <= np.nanmin(step) + 1e-9
    assert angles["knee_r"].max() >= np.nanmax(step) - 1e-9
    peak = float(np.nanmax(np.abs(r.torques["knee_r"])))
    assert toy.cap < peak <= box["knee_r"][1] * (1.0 + 1e-8)  # solved with the box, not the cap

    moving = StrongKneeCap(strength, 150.0, velocity=True)
    problem = build_problem(
        None, SolveOptions(constraints=[ContactConditions(0.67), moving], n_grid=40)
    )
    assert problem.strength_family is problem.constraints[1]
    weaker = th.Subject(strength_scale={("knee", "extension"): 0.5}).strength
    person = StrengthBatch(problem).variant(weaker)
    assert person.strength_family.strength is weaker
    assert person.strength_family.cap == pytest.approx(0.5 * problem.strength_family.cap)
    assert person.constraints[0] is problem.constraints[0]  # the other families are shared
    assert problem.strength_family.strength is strength  # the shared problem is unchanged
    plain = build_problem(None, SolveOptions(constraints=[KneeCap(150.0)], n_grid=40))
    assert plain.strength_family is None
    with pytest.raises(th.ConfigError, match="strength family"):
        StrengthBatch(plain)
