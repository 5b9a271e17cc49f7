"""Whole-body Newton-Euler: the ground's total action on the body from the motion alone.

Whatever the contact model, the sum of the external forces on the body and their moment
follow from the motion (the first two rows of ``M q̈ + h`` and the sum of its angle rows):

* the total ground reaction ``F = Σ m_i (a_i - g)`` is rows 0 and 1 of ``M q̈ + h``
  (joint torques are internal: they have no component on the hip translation);
* the moment of the ground reaction about the hip point is the sum of rows 2..10 (a rotation
  of every link by the same angle about the hip is a rigid rotation of the body, on which the
  joint torques do no work);
* on flat ground (z = 0) the centre of pressure is the point of the ground about which that
  action has no moment: ``x_p = x_hip + (M_hip - z_hip F_x) / F_z``.

In single support these are the stance foot's own forces; in double support they are the sum
over both feet, whatever its split.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

__all__ = ["GroundAction", "ground_action", "action_from_lhs"]


@dataclass(frozen=True)
class GroundAction:
    """The ground's total action on the body at N points.

    Attributes
    ----------
    force : ndarray, shape (N, 2)
        Total ground reaction (x forward, z up) [N].
    moment_hip : ndarray, shape (N,)
        Its moment about the hip point, counter-clockwise in the x-z plane [N·m].
    cop : ndarray, shape (N,)
        Centre of pressure on the ground (z = 0), world x [m]; ``nan`` where the vertical force
        is not positive.
    """

    force: np.ndarray
    moment_hip: np.ndarray
    cop: np.ndarray


def ground_action(model, q, qd, qdd) -> GroundAction:
    """The ground reaction that a motion needs, from whole-body Newton-Euler.

    Parameters
    ----------
    model : PlanarHumanModel
    q, qd, qdd : array_like, shape (N, 11)
        Coordinates [m, rad], velocities [m/s, rad/s] and accelerations [m/s², rad/s²].

    Returns
    -------
    GroundAction
    """
    q = np.atleast_2d(np.asarray(q, dtype=float))
    return action_from_lhs(q, np.atleast_2d(model.inverse_dynamics(q, qd, qdd)))


def action_from_lhs(q, lhs) -> GroundAction:
    """:func:`ground_action` from an already computed ``lhs = M q̈ + h`` (shape (N, 11)) at the
    configurations q (shape (N, 11))."""
    force = lhs[:, :2].copy()
    moment = lhs[:, 2:].sum(axis=1)
    fz = force[:, 1]
    with np.errstate(divide="ignore", invalid="ignore"):
        cop = np.where(fz > 0.0, q[:, 0] + (moment - q[:, 1] * force[:, 0]) / fz, np.nan)
    return GroundAction(force, moment, cop)
