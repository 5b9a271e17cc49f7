"""Path constraints: joint torque limits, contact conditions and prosthetic ankles, as rows on
the unknowns. Every family is one class on :class:`PathConstraint` (see :mod:`.base`); a family
that the configuration and the command line name registers itself (:func:`register_family`)."""

from .base import (
    FAMILY_KINDS,
    FamilyKind,
    PathConstraint,
    Rows,
    Secant,
    SpeedWindow,
    StrengthFamily,
    bound_rows,
    check_number,
    family_kinds,
    register_family,
    remedies_of,
    stack_rows,
)
from .contact import ContactConditions, support_groups
from .passive_ankle import PassiveAnkle
from .powered_ankle import PoweredAnkle
from .prosthesis import ProstheticAnkle
from .torque import TOE_MODELS, TORQUE_MODELS, TorqueLimits

__all__ = [
    "FAMILY_KINDS",
    "FamilyKind",
    "bound_rows",
    "check_number",
    "family_kinds",
    "register_family",
    "remedies_of",
    "TOE_MODELS",
    "TORQUE_MODELS",
    "ContactConditions",
    "PassiveAnkle",
    "PathConstraint",
    "PoweredAnkle",
    "ProstheticAnkle",
    "Rows",
    "Secant",
    "SpeedWindow",
    "StrengthFamily",
    "TorqueLimits",
    "stack_rows",
    "support_groups",
]
