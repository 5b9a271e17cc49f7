"""A stride: the step and its mirror, chained, for subjects whose legs differ.

The solver's periodic unit is one step: right heel strike (s = 0) to left heel strike (s = 1),
the right leg in stance, with ṡ(0) = ṡ(1). That assumes the next step, left leg in stance, is
the same motion with the legs exchanged, which holds when the legs are alike. A prosthesis on
one leg breaks that symmetry: the step with the prosthesis in stance and the step with it in
swing are different problems, and the periodic unit becomes a stride of two steps.

How the stride is built (``solve(..., stride=True)``; the default for a subject with a
prosthesis):

* **Step 1**, s in [0, 1]: the step path q(s) as it is (right leg in stance).
* **Step 2**, s in [1, 2]: the same path with the legs exchanged (:func:`mirror`) and moved
  forward by one step length D_s, ``q_2(s) = mirror(q(s - 1)) + D_s e_x``, so the left leg is in
  stance. The path is built to be mirror-periodic (the left heel strike at s = 1 is the right
  heel strike at s = 0, mirrored and moved by D_s), so the two steps join as consecutive steps
  of the one-step solve do.
* Every joint keeps its **physical** name in both steps (``ankle_r`` is the right ankle all
  along), so a prosthesis on the right leg is on the stance leg in step 1 and on the swing leg
  in step 2, and the results of step 2 (torques, forces, landmarks) need no relabelling.
* The phases of step 2 are called ``DSP_2``, ``SSP_FF_2``, ``SSP_FR_2``; each step has its own
  grid, the grid of the one-step solve (so a stride has twice as many stages).
* The stages of both steps form one chain: ṡ is continuous at s = 1, where the point meets
  the end rows of step 1 and the start rows of step 2 (as any phase boundary), and the stride
  is periodic, ṡ(0) = ṡ(2). Its speed is 2 D_s over the stride's duration.

Oracle: for an intact subject both steps are the same problem with the legs' names exchanged,
so the stride's fastest motion is the one-step solution twice: for the convex (SOCP) form,
averaging a stride solution with its shift by one step gives a one-step-periodic solution that
is no slower, so the optima agree exactly (``tests/test_prosthesis.py``).
"""

from __future__ import annotations

import numpy as np

from ..dynamics.phases import PhaseSpec
from ..path.step_path import mirror

__all__ = ["MirroredStep", "mirror_spec", "step_sources", "STRIDE_SUFFIX"]

#: Appended to the phase names of a stride's second step.
STRIDE_SUFFIX = "_2"


def _swap(name: str) -> str:
    """``"heel_r"`` -> ``"heel_l"`` and back (names ending in ``_r`` or ``_l``)."""
    base, _, side = name.rpartition("_")
    return f"{base}_{'l' if side == 'r' else 'r'}" if side in ("r", "l") else name


def mirror_spec(spec: PhaseSpec) -> PhaseSpec:
    """The phase's spec with the legs exchanged (``hip_r`` <-> ``hip_l``, ``heel_r`` <->
    ``heel_l``, ...)."""
    return PhaseSpec(
        tuple(_swap(j) for j in spec.actuated),
        tuple(_swap(j) for j in spec.locked),
        tuple((_swap(p), axis) for p, axis in spec.contacts),
    )


class MirroredStep:
    """The step after ``path``: its motion with the legs exchanged, one step length ahead.

    Implements what the dynamics need of a step path (:meth:`evaluate`, :meth:`phase_spec`,
    :attr:`phases`, :attr:`step_length`) on the local s in [0, 1].

    Parameters
    ----------
    path : StepPath
    """

    def __init__(self, path):
        self.base = path
        self.phases = path.phases
        self.step_length = path.step_length
        self.knots = path.knots

    def evaluate(self, s, phase: str | None = None):
        """``q_2(s) = mirror(q(s)) + D_s e_x`` and its s-derivatives, shape (N, 11) each."""
        q, dq, ddq = self.base.evaluate(s, phase)
        q = mirror(q)
        q[:, 0] += self.step_length
        return q, mirror(dq), mirror(ddq)

    def phase_spec(self, name: str) -> PhaseSpec:
        """The phase's spec with the legs exchanged."""
        return mirror_spec(self.base.phase_spec(name))

    def q(self, s, phase: str | None = None) -> np.ndarray:
        """q_2(s), shape (N, 11) [m, rad]."""
        return self.evaluate(s, phase)[0]


def step_sources(path, steps: int) -> list:
    """``(path, s offset, phase-name suffix)`` of each step of the periodic unit.

    Parameters
    ----------
    path : StepPath
    steps : {1, 2}
        One step, or a stride (the step and its mirror).
    """
    if steps == 1:
        return [(path, 0.0, "")]
    return [(path, 0.0, ""), (MirroredStep(path), 1.0, STRIDE_SUFFIX)]
