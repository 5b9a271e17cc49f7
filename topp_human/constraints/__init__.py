"""Path constraints: joint torque limits and contact conditions, as rows on the unknowns."""

from .base import PathConstraint, Rows, stack_rows
from .contact import ContactConditions, support_groups
from .torque import TOE_MODELS, TORQUE_MODELS, TorqueLimits

__all__ = [
    "TOE_MODELS",
    "TORQUE_MODELS",
    "ContactConditions",
    "PathConstraint",
    "Rows",
    "TorqueLimits",
    "stack_rows",
    "support_groups",
]
