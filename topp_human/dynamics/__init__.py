"""Kinematics and rigid-body dynamics of the nine-link planar human.

See :mod:`topp_human.dynamics.conventions` for the coordinate, angle and joint conventions and
:class:`PlanarHumanModel` for the (vectorised) model.
"""

from .conventions import (
    COORDINATES,
    JOINT_ANGLE_JACOBIAN,
    JOINT_ANGLE_OFFSET,
    JOINTS,
    LANDMARKS,
    LINKS,
    N_JOINTS,
    N_Q,
    PARENT,
    PATCH_LANDMARKS,
    configuration_from_joint_angles,
    coordinate_index,
    joint_angle_jacobian,
    joint_angles,
    joint_index,
    joint_torque_to_generalized,
    link_angle_index,
)
from .model import STANDARD_GRAVITY, FootPoints, LinkParams, PlanarHumanModel
from .phases import PhaseDynamics, PhaseSpec, phase_dynamics

__all__ = [
    "COORDINATES",
    "JOINT_ANGLE_JACOBIAN",
    "JOINT_ANGLE_OFFSET",
    "JOINTS",
    "LANDMARKS",
    "LINKS",
    "N_JOINTS",
    "N_Q",
    "PARENT",
    "PATCH_LANDMARKS",
    "PhaseDynamics",
    "PhaseSpec",
    "phase_dynamics",
    "STANDARD_GRAVITY",
    "FootPoints",
    "LinkParams",
    "PlanarHumanModel",
    "configuration_from_joint_angles",
    "coordinate_index",
    "joint_angle_jacobian",
    "joint_angles",
    "joint_index",
    "joint_torque_to_generalized",
    "link_angle_index",
]
