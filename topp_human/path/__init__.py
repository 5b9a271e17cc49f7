"""The prescribed step path: q(s) and its derivatives for DSP, SSP_FF and SSP_FR.

Modules, in the order of the construction: :mod:`~topp_human.path.phases` (the phase table of
each contact model), :mod:`~topp_human.path.legs` (how a leg is held: contacts, free
variables, closures), :mod:`~topp_human.path.timing` (the timing map s(phi)),
:mod:`~topp_human.path.corrections` (smooth corrections with exact boundary conditions),
:mod:`~topp_human.path.construction` (the formulas of a whole step),
:mod:`~topp_human.path.fit` (the fit to the pattern), :mod:`~topp_human.path.validation`,
:mod:`~topp_human.path.fidelity` and :mod:`~topp_human.path.step_path` (the public
:class:`StepPath`); :mod:`~topp_human.path.consistency` holds the path to the trial's
force plate (the dynamically consistent fit).
"""

from .fidelity import Fidelity, JointFidelity
from .fit import FitOptions, FitResult
from .phases import CONTACT_MODELS, PHASES, Phase, PhaseSpec
from .step_path import (
    COORDINATES,
    JOINTS,
    PATH_FITS,
    REAR_TOE_MODELS,
    PhasePath,
    StepPath,
    joint_angles_from_q,
    landmark_positions,
    mirror,
    step_path,
)

__all__ = [
    "COORDINATES",
    "CONTACT_MODELS",
    "Fidelity",
    "FitOptions",
    "FitResult",
    "JOINTS",
    "JointFidelity",
    "PATH_FITS",
    "PHASES",
    "Phase",
    "PhasePath",
    "PhaseSpec",
    "REAR_TOE_MODELS",
    "StepPath",
    "joint_angles_from_q",
    "landmark_positions",
    "mirror",
    "step_path",
]
