"""The phases of a step, as one table per contact model.

A step runs from right heel strike (s = 0) to left heel strike (s = 1); the right leg is the
stance leg. Each phase is one :class:`Phase` entry: its name (the paper's DSP, SSP_FF, SSP_FR),
the gait event that ends it, and the :mod:`~topp_human.path.legs` mode of each leg. Everything
else is derived from the entry: the contacts and free variables of the path
(:mod:`topp_human.path.construction`), the boundary conditions between phases, and the
:class:`~topp_human.dynamics.phases.PhaseSpec` of the equations of motion (actuated and locked
joints, contact force components; a class of :mod:`topp_human.dynamics.phases`, re-exported
here) that the dynamics evaluate. Adding a phase or a contact model is one more entry or one
more table in :data:`CONTACT_MODELS`.

Contact models (``step_path(..., rear_toe=...)``):

``"rolling"`` (default)
    What the gait data show. In double support the rear foot rolls over its toe tip (the toe
    link turns about the fixed tip and the toe joint rises); in single support the stance
    foot is flat, then turns about its toe joint with the toe link flat until the opposite
    heel strike. In Winter's trial (Appendix A) the rear foot's 5th-metatarsal point is within
    4 mm of its flat-foot height at the opposite heel strike and 5 cm above it one frame before
    toe-off (``docs/step-path.md``).
``"flat"``
    The paper's model (its Eq. 1): the rear toe link lies flat with its toe joint fixed
    through double support.

Each table has a point-contact form (:data:`CONTACT_MODELS`, the paper's contacts) and a
patched form (:func:`contact_table` with ``patch=True``, the default for a foot with a contact
depth, :class:`~topp_human.subject.FootGeometry`): a foot that pivots on its heel or on its toe
joint then also carries load along the part of its sole within the contact depth of the ground,
up to a patch edge (``fore``, ``hind``) whose normal force is one more contact component. The
kinematics, hence the path, are the same in both forms; only the forces differ.
"""

from __future__ import annotations

from dataclasses import dataclass
from types import MappingProxyType

from ..dynamics.phases import PhaseSpec  # the dynamics' vocabulary, re-exported
from .legs import FootFlat, HeelPivot, LegMode, Swing, TipPivot, ToePivot

__all__ = [
    "PhaseSpec",
    "Phase",
    "CONTACT_MODELS",
    "PHASES",
    "PHASE_SPECS",
    "EVENTS",
    "contact_table",
]

#: Names of the phases of a step, in order (the paper's).
PHASES = ("DSP", "SSP_FF", "SSP_FR")

#: Gait events that end the phases: their gait-cycle fractions come from the pattern
#: (:class:`~topp_human.pattern.GaitPattern`): left toe-off, right heel-off, and left heel strike
#: (0.5, the end of the step).
EVENTS = ("left_toe_off", "right_heel_off", "left_heel_strike")


@dataclass(frozen=True)
class Phase:
    """One phase of the step: a table entry.

    Attributes
    ----------
    name : str
        Phase name in results (``"DSP"``, ``"SSP_FF"``, ``"SSP_FR"``).
    end_event : str
        The gait event (:data:`EVENTS`) that ends the phase.
    right, left : LegMode
        How each leg is held (:mod:`topp_human.path.legs`).
    """

    name: str
    end_event: str
    right: LegMode
    left: LegMode

    def leg(self, side: str) -> LegMode:
        """The mode of the ``"r"`` or ``"l"`` leg."""
        return self.right if side == "r" else self.left

    @property
    def support(self) -> str:
        """The side of the support leg (``"r"`` or ``"l"``)."""
        sides = [s for s in "rl" if self.leg(s).role == "support"]
        if len(sides) != 1:
            raise ValueError(f"phase {self.name} needs exactly one support leg, has {sides}")
        return sides[0]

    @property
    def spec(self) -> PhaseSpec:
        """The equations of motion's unknowns: hips, knees and ankles are always actuated; a
        toe joint is actuated when its toe link presses on the ground, else locked (its motion
        is prescribed); the contact force components follow from the contacts."""
        legs = ("hip", "knee", "ankle")
        actuated = [f"{j}_{s}" for s in "rl" for j in legs]
        actuated += [f"toe_{s}" for s in "rl" if self.leg(s).toe_actuated]
        locked = tuple(f"toe_{s}" for s in "rl" if not self.leg(s).toe_actuated)
        contacts = tuple((f"{p}_{s}", axis) for s in "rl" for p, axis in self.leg(s).forces)
        return PhaseSpec(tuple(actuated), locked, contacts)


def _model(rear_toe: str, heel: bool = False, ball: bool = False) -> tuple[Phase, ...]:
    rear = {
        "rolling": TipPivot("closed", anchor="previous_step", patch=ball),
        "flat": ToePivot("closed", anchor="previous_step", patch=ball),
    }[rear_toe]
    return (
        Phase("DSP", "left_toe_off", HeelPivot("support", patch=heel), rear),
        Phase("SSP_FF", "right_heel_off", FootFlat("support"), Swing()),
        Phase("SSP_FR", "left_heel_strike", ToePivot("support", patch=ball), Swing()),
    )


#: The phase tables of the contact models with point contacts, by name (see the module
#: docstring).
CONTACT_MODELS = MappingProxyType({name: _model(name) for name in ("rolling", "flat")})

#: Every table by (contact model, heel patch, ball patch), built once, with its name.
_TABLES = {
    (name, heel, ball): _model(name, heel, ball)
    for name in CONTACT_MODELS
    for heel in (False, True)
    for ball in (False, True)
}
_NAMES = {
    table: name + ("+heel" if heel else "") + ("+ball" if ball else "")
    for (name, heel, ball), table in _TABLES.items()
}


def contact_table(rear_toe: str, heel: bool = False, ball: bool = False) -> tuple[Phase, ...]:
    """The phase table of a contact model.

    Parameters
    ----------
    rear_toe : {"rolling", "flat"}
        The rear foot's contact in double support (a key of :data:`CONTACT_MODELS`).
    heel, ball : bool, default False
        Whether a foot that pivots on its heel (toes up), or on its toe joint (heel up), carries
        load along its sole's patch (a foot with a contact depth there) or at the pivot only.

    Returns
    -------
    tuple of Phase
    """
    if not (heel or ball):
        return CONTACT_MODELS[rear_toe]
    return _TABLES[(rear_toe, bool(heel), bool(ball))]


#: The phases' actuators, locks and contacts in the default contact model (``"rolling"``, with
#: the sole patches of a foot with a contact depth); each path gives its own with
#: :meth:`~topp_human.path.StepPath.phase_spec` (the phase table is their one definition).
PHASE_SPECS = {p.name: p.spec for p in contact_table("rolling", heel=True, ball=True)}


def table_name(table) -> str:
    """The name of a phase table: its contact model with ``+heel`` / ``+ball`` for the sole
    patches it has, or ``"custom"``."""
    return _NAMES.get(tuple(table), "custom")
