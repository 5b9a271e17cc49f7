"""Fixed conventions of the nine-link planar human: coordinate, link, joint and landmark names.

World frame: ``x`` forward (walking direction), ``z`` up; gravity along ``-z``.

The generalized coordinates ``q`` (shape ``(11,)``, order :data:`COORDINATES`) are the hip-joint
position ``(x_hip, z_hip)`` [m] followed by the nine ABSOLUTE link angles [rad], measured
counter-clockwise in the x-z plane from ``+x`` toward ``+z`` (the math angle ``atan2(z, x)``).

The anatomical joint angles (Anderson et al. 2007 sign convention: hip and knee flexion
positive, ankle and toe dorsiflexion positive) are an affine function of ``q``::

    hip_k   = theta_thigh_k - theta_trunk + pi
    knee_k  = theta_thigh_k - theta_shank_k
    ankle_k = theta_foot_k  - theta_shank_k - pi / 2
    toe_k   = theta_toe_k   - theta_foot_k

so ``joint_angles(q) = q @ G.T + offset`` with the constant matrix ``G``
(:data:`JOINT_ANGLE_JACOBIAN`, shape ``(8, 11)``). A joint torque ``tau_j`` is positive in the
flexion/dorsiflexion direction, acts on the distal segment with the reaction on the proximal one,
and its generalized force is ``G.T @ tau`` (virtual work ``tau . d(joint angles)``).
"""

from __future__ import annotations

import math

import numpy as np

from ..errors import ConfigError

__all__ = [
    "COORDINATES",
    "LINKS",
    "JOINTS",
    "LANDMARKS",
    "PATCH_LANDMARKS",
    "PARENT",
    "N_Q",
    "N_JOINTS",
    "JOINT_ANGLE_JACOBIAN",
    "JOINT_ANGLE_OFFSET",
    "coordinate_index",
    "link_angle_index",
    "joint_index",
    "joint_angle_jacobian",
    "joint_angles",
    "joint_torque_to_generalized",
    "configuration_from_joint_angles",
]

#: Names of the generalized coordinates, in order.
COORDINATES = (
    "x_hip",
    "z_hip",
    "trunk",
    "thigh_r",
    "shank_r",
    "foot_r",
    "toe_r",
    "thigh_l",
    "shank_l",
    "foot_l",
    "toe_l",
)

#: Link names; link ``LINKS[i]`` has its absolute angle at ``q[2 + i]``.
LINKS = COORDINATES[2:]

#: Parent link of every link (``None``: the link's proximal joint is the hip point).
PARENT = {
    "trunk": None,
    "thigh_r": None,
    "shank_r": "thigh_r",
    "foot_r": "shank_r",
    "toe_r": "foot_r",
    "thigh_l": None,
    "shank_l": "thigh_l",
    "foot_l": "shank_l",
    "toe_l": "foot_l",
}

#: Anatomical joint names, in the order of :func:`joint_angles` and of the torque vector.
JOINTS = ("hip_r", "knee_r", "ankle_r", "toe_r", "hip_l", "knee_l", "ankle_l", "toe_l")

#: Landmark names (``toe_k`` is the toe JOINT, ``tip_k`` the toe tip).
LANDMARKS = (
    "hip",
    "shoulder",
    "knee_r",
    "ankle_r",
    "heel_r",
    "toe_r",
    "tip_r",
    "knee_l",
    "ankle_l",
    "heel_l",
    "toe_l",
    "tip_l",
)

#: Edges of the loaded part of a pivoting foot's sole (:class:`~topp_human.subject.FootGeometry`
#: ``heel_depth``, ``ball_depth``): ``fore_k`` is the front edge while the foot turns toes up
#: about its heel, ``hind_k`` the back edge while the heel rises about the toe joint, and
#: ``toepad_k`` the back edge along the toe link while the toe link turns about its tip. They are
#: not fixed in the foot: the patch reaches along the sole as far as the sole lies within the
#: contact depth of the ground, so their body coordinates depend on the foot's (toe link's) angle
#: (the model computes them from q; :meth:`~topp_human.dynamics.PlanarHumanModel.point_jacobian`
#: gives the Jacobian of the material point there, the one a force at the edge does work through).
PATCH_LANDMARKS = ("fore_r", "hind_r", "toepad_r", "fore_l", "hind_l", "toepad_l")

#: The points where contact forces act, whose forces a Result and a replay report: the heel,
#: toe joint and toe tip of each foot and the patch edges (zero with point contacts).
CONTACT_POINTS = (
    "heel_r", "fore_r", "hind_r", "toe_r", "toepad_r", "tip_r",
    "heel_l", "fore_l", "hind_l", "toe_l", "toepad_l", "tip_l",
)  # fmt: skip

N_Q = len(COORDINATES)
N_JOINTS = len(JOINTS)


def _build_joint_map() -> tuple[np.ndarray, np.ndarray]:
    g = np.zeros((N_JOINTS, N_Q))
    off = np.zeros(N_JOINTS)
    idx = {name: i for i, name in enumerate(COORDINATES)}
    for side_i, side in enumerate(("r", "l")):
        row = 4 * side_i
        thigh, shank, foot, toe = (idx[f"{s}_{side}"] for s in ("thigh", "shank", "foot", "toe"))
        # hip = thigh - trunk + pi
        g[row, thigh], g[row, idx["trunk"]], off[row] = 1.0, -1.0, math.pi
        # knee = thigh - shank
        g[row + 1, thigh], g[row + 1, shank] = 1.0, -1.0
        # ankle = foot - shank - pi/2
        g[row + 2, foot], g[row + 2, shank], off[row + 2] = 1.0, -1.0, -0.5 * math.pi
        # toe = toe - foot
        g[row + 3, toe], g[row + 3, foot] = 1.0, -1.0
    g.setflags(write=False)
    off.setflags(write=False)
    return g, off


#: Constant Jacobian ``G = d(joint angles)/dq``, shape ``(8, 11)``, read-only.
#: Also the map of joint torques to generalized forces: ``Q = G.T @ tau``.
#: Joint angles are ``q @ G.T + JOINT_ANGLE_OFFSET``.
JOINT_ANGLE_JACOBIAN, JOINT_ANGLE_OFFSET = _build_joint_map()


def _index(kind: str, name: str, names: tuple[str, ...]) -> int:
    try:
        return names.index(name)
    except ValueError:
        raise ConfigError(
            f"Unknown {kind} name {name!r}; valid names are: {', '.join(names)}."
        ) from None


def coordinate_index(name: str) -> int:
    """Index of a generalized coordinate in ``q``.

    Parameters
    ----------
    name : str
        One of :data:`COORDINATES`.

    Returns
    -------
    int
        Position in ``q`` (0 to 10).

    Raises
    ------
    ConfigError
        If ``name`` is not a coordinate name.
    """
    return _index("coordinate", name, COORDINATES)


def link_angle_index(link: str) -> int:
    """Index in ``q`` of the absolute angle of a link.

    Parameters
    ----------
    link : str
        One of :data:`LINKS`.

    Returns
    -------
    int
        Position in ``q`` (2 to 10).

    Raises
    ------
    ConfigError
        If ``link`` is not a link name.
    """
    return 2 + _index("link", link, LINKS)


def joint_index(joint: str) -> int:
    """Index of an anatomical joint in the joint-angle and torque vectors.

    Parameters
    ----------
    joint : str
        One of :data:`JOINTS`.

    Returns
    -------
    int
        Position (0 to 7).

    Raises
    ------
    ConfigError
        If ``joint`` is not a joint name.
    """
    return _index("joint", joint, JOINTS)


def _check_last_dim(name: str, arr: np.ndarray, size: int) -> None:
    if arr.ndim == 0 or arr.shape[-1] != size:
        raise ConfigError(
            f"{name} has shape {arr.shape}; expected ({size},) or (N, {size}) "
            "(any leading batch dimensions are allowed)."
        )


def joint_angle_jacobian() -> np.ndarray:
    """Constant Jacobian of the anatomical joint angles with respect to ``q``.

    Returns
    -------
    numpy.ndarray, shape (8, 11)
        ``G = d(joint angles)/dq`` [rad/rad, rad/m] (read-only; the hip-position columns are
        zero). Rows follow :data:`JOINTS`, columns :data:`COORDINATES`. The generalized force
        of joint torques ``tau`` [N m] is ``G.T @ tau``.
    """
    return JOINT_ANGLE_JACOBIAN


def joint_angles(q) -> np.ndarray:
    """Anatomical joint angles of configurations.

    Parameters
    ----------
    q : array_like, shape (..., 11)
        Generalized coordinates [m, rad].

    Returns
    -------
    numpy.ndarray, shape (..., 8)
        Joint angles [rad] in the order of :data:`JOINTS` (flexion / dorsiflexion positive).
        Not wrapped: they are exactly affine in ``q``.
    """
    q = np.asarray(q, dtype=float)
    _check_last_dim("q", q, N_Q)
    return q @ JOINT_ANGLE_JACOBIAN.T + JOINT_ANGLE_OFFSET


def joint_torque_to_generalized(tau) -> np.ndarray:
    """Generalized force of joint torques, ``G.T @ tau``.

    Parameters
    ----------
    tau : array_like, shape (..., 8)
        Joint torques [N m], order :data:`JOINTS`, flexion / dorsiflexion positive.

    Returns
    -------
    numpy.ndarray, shape (..., 11)
        Generalized force [N, N m] (zero on ``x_hip`` and ``z_hip``).
    """
    tau = np.asarray(tau, dtype=float)
    _check_last_dim("tau", tau, N_JOINTS)
    return tau @ JOINT_ANGLE_JACOBIAN


def configuration_from_joint_angles(hip, trunk, angles) -> np.ndarray:
    """Generalized coordinates from the hip position, trunk angle and anatomical joint angles.

    Inverse of :func:`joint_angles` given the hip point and the trunk angle.

    Parameters
    ----------
    hip : array_like, shape (..., 2)
        Hip-joint position ``(x, z)`` [m].
    trunk : array_like, shape (...)
        Absolute trunk angle [rad] (``pi/2`` is upright).
    angles : array_like, shape (..., 8)
        Joint angles [rad], order :data:`JOINTS`.

    Returns
    -------
    numpy.ndarray, shape (..., 11)
        Generalized coordinates [m, rad]. The batch shapes of the inputs are broadcast.
    """
    hip = np.asarray(hip, dtype=float)
    trunk = np.asarray(trunk, dtype=float)
    angles = np.asarray(angles, dtype=float)
    _check_last_dim("hip", hip, 2)
    _check_last_dim("angles", angles, N_JOINTS)
    try:
        batch = np.broadcast_shapes(hip.shape[:-1], trunk.shape, angles.shape[:-1])
    except ValueError:
        raise ConfigError(
            f"Batch shapes of hip {hip.shape}, trunk {trunk.shape} and angles {angles.shape} "
            "do not broadcast."
        ) from None
    q = np.empty(batch + (N_Q,))
    q[..., 0:2] = hip
    q[..., 2] = trunk
    for side_i in range(2):
        a = angles[..., 4 * side_i : 4 * side_i + 4]
        base = 3 + 4 * side_i
        thigh = a[..., 0] + trunk - math.pi
        shank = thigh - a[..., 1]
        foot = a[..., 2] + shank + 0.5 * math.pi
        toe = a[..., 3] + foot
        q[..., base] = thigh
        q[..., base + 1] = shank
        q[..., base + 2] = foot
        q[..., base + 3] = toe
    return q
