"""The path fit over step lengths: one branch of minima, and a speed without dips.

Oracles:

* Optimality against other starts: the fit at a step length must reach a cost no higher than a
  fit of the same problem started from the fitted path of a neighbouring step length (a local
  minimum reached from one start cannot be beaten by a nearby start by more than the fit's
  stopping accuracy). The neighbour's fit is run with :func:`topp_human.path.fit.fit_path`
  directly from the neighbour's parameters, not by the continuation under test.
* The speed's smoothness in the step length: over a few millimetres the fastest step's speed
  changes smoothly (its slope there is below 0.1 % per mm, ``docs/validation.md``), so no point
  of a coarse sweep may lie below both its neighbours by more than :data:`DIP_TOL`. Before the
  fix, the point 0.6829 m lay 1.8 % below its neighbours 0.679 and 0.6893 m (``6.528`` against
  ``6.647`` and ``6.643`` km/h, 60 stages), because the fit had stopped on a stalled step.
"""

import numpy as np
import pytest

import topp_human as th
from topp_human.path.fit import POLISH_GAIN, FitOptions, fit_path
from topp_human.path.step_path import CONTINUATION_STEP, continuation_lengths, lattice_beyond

SUBJECT = th.Subject.default()
#: The documented dip (docs/validation.md before the fix): 0.6829 m between 0.679 and 0.6893 m.
LENGTHS = (0.679, 0.6829, 0.6893)
OPTIONS = {"n_grid": 60, "grid_tolerance": None, "path_fit": "continued"}
#: The continued fit (opt-in: ``path_fit="continued"``), as ``solve`` builds it.
CONTINUED = FitOptions(continuation=True)
#: Largest dip of the speed below both neighbours [-]: 0.3 %, six times below the dips the
#: fit's stalls made (1.3-1.8 %), and above the scatter of 60-stage speeds of converged fits
#: around the optimum (below 0.2 % between points 5 mm apart at 0.66-0.70 m, 2026-12-24).
DIP_TOL = 0.003
#: The neighbour-started fit may be lower by at most this (relative): the stopping accuracy
#: of a converged fit on the flat floor of its valley (costs from different starts in one basin
#: differ by up to 1.5e-4, 2026-12-24), ten times :data:`POLISH_GAIN`.
COST_TOL = 10 * POLISH_GAIN


def test_continuation_lattice_runs_from_the_patterns_own_step_length():
    own = 0.7
    down = continuation_lengths(own, 0.6)
    assert np.allclose(down, [own * (1 - k * CONTINUATION_STEP) for k in range(1, 6)])
    assert all(0.6 < d < own for d in down)  # strictly between
    assert continuation_lengths(own, own * (1 + 0.5 * CONTINUATION_STEP)) == ()
    # a lattice point starts from the one before it, not from itself
    assert continuation_lengths(own, down[1]) == down[:1]
    assert continuation_lengths(own, own * (1 + CONTINUATION_STEP)) == ()
    up = continuation_lengths(own, 0.75)
    assert all(own < d < 0.75 for d in up) and len(up) == 2
    # between lattice points the fit also starts from the point beyond; a lattice point not
    assert lattice_beyond(own, 0.75) == pytest.approx(own * (1 + 3 * CONTINUATION_STEP))
    assert lattice_beyond(own, 0.6) == pytest.approx(own * (1 - 6 * CONTINUATION_STEP))
    assert lattice_beyond(own, down[2]) is None and lattice_beyond(own, own) is None


@pytest.fixture(scope="module")
def paths():
    return {d: th.step_path(SUBJECT, step_length=d, fit_options=CONTINUED) for d in LENGTHS}


@pytest.fixture(scope="module")
def speeds(paths):
    return [th.solve(SUBJECT, step_length=d, **OPTIONS).average_speed for d in LENGTHS]


def test_the_speed_has_no_dip_over_step_lengths(speeds):
    for left, mid, right in zip(speeds, speeds[1:], speeds[2:], strict=False):
        assert mid >= min(left, right) * (1.0 - DIP_TOL), (left, mid, right)


@pytest.mark.parametrize("neighbour", [LENGTHS[0], LENGTHS[2]])
def test_the_fit_is_no_worse_than_a_fit_from_its_neighbour(paths, neighbour):
    from topp_human.dynamics.model import PlanarHumanModel

    d = LENGTHS[1]
    path, near = paths[d], paths[neighbour]
    start = np.array(near.parameters, dtype=float)
    start[path.model.layout.start] *= d / neighbour
    other = fit_path(path.model, path.fit_options, start=start,
                     body=PlanarHumanModel.from_subject(SUBJECT))  # fmt: skip
    assert path.fit.cost <= other.cost * (1.0 + COST_TOL), (path.fit.cost, other.cost)
