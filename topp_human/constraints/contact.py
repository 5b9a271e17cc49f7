"""Contact conditions D·F >= 0: unilateral normal forces (ZMP) and Coulomb friction (Eqs. 8-11)."""

from __future__ import annotations

import math
from types import MappingProxyType

import numpy as np

from ..errors import ConfigError
from .base import PathConstraint, Rows

__all__ = ["FRICTION_RANGE", "ContactConditions", "support_groups"]

#: Valid range of the Coulomb friction coefficient [-], open at 0: (0, 5] (the paper: 0.67).
FRICTION_RANGE = (0.0, 5.0)


def support_groups(spec) -> list[tuple[str, list[int], int | None]]:
    """Group a phase's contact components by supporting body.

    Returns a list of (label, indices of normal components, index of the tangential component)
    with indices into the phase's contact list: DSP has the front heel and the rear toe link
    (toe joint + tip, one shared tangential force); SSP_FF the stance foot (heel + toe joint);
    SSP_FR the stance toe link (toe joint + tip). A sole patch's edge joins its pivot's group:
    ``fore`` the heel's, ``hind`` the toe joint's (the load it carries is part of the same
    contact, so it shares the friction cone).
    """
    groups: dict[str, tuple[list[int], int | None]] = {}
    for k, (point, axis) in enumerate(spec.contacts):
        side = point.rsplit("_", 1)[1]
        toe_group = point.startswith(("tip", "toe", "hind"))
        body = "toe" if toe_group and _toe_supports(spec, side) else "foot"
        label = f"{body}_{side}"
        normals, tangent = groups.get(label, ([], None))
        if axis == "z":
            normals.append(k)
        else:
            tangent = k
        groups[label] = (normals, tangent)
    return [(label, n, t) for label, (n, t) in groups.items()]


def _toe_supports(spec, side: str) -> bool:
    return any(p == f"tip_{side}" for p, _ in spec.contacts)


class ContactConditions(PathConstraint):
    """Unilateral normal forces and friction cones at the phase's contacts.

    For every supporting body (front heel; rear toe link; stance foot; stance toe link) each
    normal force component is non-negative, which keeps the centre of pressure, hence the ZMP,
    inside the support (Eqs. 9-11), and the tangential force satisfies
    ``|F_x| <= mu * (sum of the body's normal forces)``.

    Parameters
    ----------
    friction : float or None
        Coulomb friction coefficient mu [-] (the paper: 0.67), in (0, 5]. ``None``: no friction
        rows at all (the feet never slip, whatever the tangential force); the normal-force rows
        are kept.
    zmp : bool, default True
        ``True``: every normal force component is non-negative (rows ``zmp:<point>``), i.e. the
        centre of pressure of each supporting body stays between its contact points. ``False``
        drops those rows and keeps one row per supporting body, ``sum of its normal forces >= 0``
        (rows ``normal:<body>``): the body still presses on the ground as a whole (it is never
        pulled up), but its centre of pressure, hence the ZMP, may leave the support, as if the
        foot were glued to the ground against tipping.
    """

    family = "contact"
    #: The knob that relaxes its friction rows: the friction coefficient.
    remedies = MappingProxyType({"friction": "friction"})

    def __init__(self, friction: float | None = 0.67, zmp: bool = True):
        if friction is not None:
            if isinstance(friction, bool) or not isinstance(friction, (int, float)):
                raise ConfigError(
                    f"friction = {friction!r} is not a number (a coefficient, e.g. 0.67) "
                    "or None (no friction limit)."
                )
            friction = float(friction)
            lo, hi = FRICTION_RANGE
            if not math.isfinite(friction) or not lo < friction <= hi:
                raise ConfigError(
                    f"friction = {friction} is outside the valid range ({lo:g}, {hi:g}] (or None "
                    "for no "
                    "friction limit); the paper uses 0.67."
                )
        if not isinstance(zmp, bool):
            raise ConfigError(f"zmp = {zmp!r} must be True (ZMP rows) or False (dropped).")
        self.friction = friction
        self.zmp = zmp

    def rows(self, dyn, x_ref=None) -> Rows:
        n = dyn.s.size
        n_w = dyn.A.shape[2]
        offset = dyn.B.shape[1] + dyn.L.shape[1]
        rows, names = [], []
        weight = float(np.sum(np.abs(dyn.c[:, 1]))) / max(n, 1)  # ~ body weight [N]
        for label, normals, tangent in support_groups(dyn.spec):
            if self.zmp:
                for k in normals:
                    r = np.zeros(n_w)
                    r[offset + k] = -1.0  # -Fz <= 0
                    rows.append(r)
                    names.append(f"zmp:{dyn.spec.contacts[k][0]}")
            else:
                r = np.zeros(n_w)
                r[[offset + k for k in normals]] = -1.0  # -(sum of the body's Fz) <= 0
                rows.append(r)
                names.append(f"normal:{label}")
            if tangent is not None and self.friction is not None:
                for sign in (1.0, -1.0):
                    r = np.zeros(n_w)
                    r[offset + tangent] = sign
                    for k in normals:
                        r[offset + k] = -self.friction
                    rows.append(r)
                    names.append(f"friction:{label}:{'+' if sign > 0 else '-'}")
        C = np.array(rows)
        m = C.shape[0]
        return Rows(
            np.broadcast_to(C, (n, m, n_w)).copy(),
            np.zeros((n, m)),
            np.zeros((n, m)),
            tuple(names),
            np.full(m, max(weight, 1.0)),
        )
