"""Constraint families as plug-ins: a new family is one class, and the solver, the
verification, the saturation shares and the explanation of an infeasible step take it as it is.

The family below, ``KneeCap``, is the whole of such a plug-in (the kind of file a new family
is): a symmetric cap on one knee's torque.
"""

from __future__ import annotations

import numpy as np
import pytest

import topp_human as th
from topp_human.constraints import PathConstraint
from topp_human.constraints.prosthesis import bound_rows
from topp_human.solver.engine import SolveOptions, default_constraints

FAST = dict(step_length=0.6, n_grid=120, explain=False, torque_limits="isometric")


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
