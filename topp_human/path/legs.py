"""How a leg is held in each phase: its contact with the ground and its free variables.

A phase of the step (:mod:`topp_human.path.phases`) gives each leg a :class:`LegMode`. The mode
says which point of the foot touches the ground (none for a swinging leg), which quantities of
the leg are *free variables* of the path (prescribed functions of the gait phase, fitted to the
pattern by :mod:`topp_human.path.fit`), which are *pinned* (held at a constant), and how the
rest follows from the contact (the *closure*). The modes are:

``HeelPivot``
    The heel is fixed on the ground and the foot rotates about it, toes up (the front foot from
    heel strike to foot flat). Free: the foot's angle to the ground ``alpha >= 0``. The toe is
    locked to the foot. With ``patch=True`` the load also spreads forward along the sole as far
    as the sole lies within the foot's contact depth of the ground (the patch's front edge
    ``fore``, :data:`~topp_human.dynamics.PATCH_LANDMARKS`).
``FootFlat``
    Heel and toe joint on the ground: ``alpha = 0``, toe locked.
``ToePivot``
    The toe link lies flat with the toe joint fixed, the foot rotates about it, heel up (the
    stance foot after heel-off; the paper's rear foot in double support). Free: ``alpha <= 0``.
``TipPivot``
    Only the toe tip is fixed; the toe link rolls about it (the rear foot in double support, as
    the data show). Free: ``alpha`` and the toe link's angle below the ground line
    ``gamma >= 0``. With ``patch=True`` the load also spreads back along the toe link from the
    tip (the patch's back edge ``toepad``).
``Swing``
    No contact. Free: the hip, knee, ankle and toe joint angles.

A contact leg has a *role*: ``"support"`` (its knee angle is free and the hip height follows
from it, with the foot on its contact) or ``"closed"`` (the hip is where the support leg puts
it; the knee follows by inverse kinematics, flexed). Each phase has exactly one support leg.

Everything is written with :class:`~topp_human.path.jet.Jet` arithmetic, so the same formulas
give values and exact derivatives with respect to whatever the jets differentiate by (the gait
phase while fitting, the path parameter s on the finished path). Arrays broadcast: a leading
batch axis carries several parameter vectors at once (the fit's finite differences).

Quantities of a leg (keys of :func:`leg_quantities`): ``alpha`` (foot sole angle to the
ground, + toes up) [rad], ``gamma`` (toe link angle below the horizontal, + tip below the toe
joint) [rad], and the anatomical joint angles ``hip``, ``knee``, ``ankle``, ``toe`` [rad]
(hip and knee flexion, ankle and toe dorsiflexion positive;
:mod:`topp_human.dynamics.conventions`).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from . import jet as J
from .jet import Jet

__all__ = [
    "LegMode",
    "HeelPivot",
    "FootFlat",
    "ToePivot",
    "TipPivot",
    "Swing",
    "LegGeometry",
    "QUANTITIES",
    "leg_quantities",
    "rotate",
]

#: Quantities that describe a leg's configuration relative to the hip and trunk.
QUANTITIES = ("alpha", "gamma", "hip", "knee", "ankle", "toe")

#: Smallest knee flexion a closed leg (inverse kinematics) is allowed [rad]: at full
#: extension the leg is singular (the knee's derivative with respect to the hip position
#: diverges), so the fit keeps the closed knee above this and the validation rejects paths
#: that do not.
MIN_CLOSED_KNEE = math.radians(5.0)


@dataclass(frozen=True)
class LegGeometry:
    """Lengths of one leg [m] (both legs are equal).

    Attributes
    ----------
    thigh, shank : float
        Hip to knee and knee to ankle [m].
    heel_back, toe_forward, ankle_height, toe_length : float
        Foot points relative to the ankle, along and normal to the sole [m]
        (:class:`~topp_human.subject.FootGeometry` times the foot length).
    heel_depth, ball_depth : float
        Depth of the sole's loaded part under the heel and the ball of the foot [m] (0: point
        contacts).
    """

    thigh: float
    shank: float
    heel_back: float
    toe_forward: float
    ankle_height: float
    toe_length: float
    heel_depth: float = 0.0
    ball_depth: float = 0.0

    @classmethod
    def of(cls, subject) -> LegGeometry:
        """The leg geometry of a :class:`~topp_human.Subject`."""
        seg, foot = subject.segments, subject.foot
        return cls(
            float(seg["thigh_r"].length),
            float(seg["shank_r"].length),
            float(foot.heel_back),
            float(foot.toe_forward),
            float(foot.ankle_height),
            float(foot.toe_length),
            float(getattr(foot, "heel_depth", 0.0)),
            float(getattr(foot, "ball_depth", 0.0)),
        )


def rotate(theta: Jet, a: float, b: float) -> tuple[Jet, Jet]:
    """The constant body vector (a, b) rotated by theta: its world (x, z) jets."""
    c, s = J.cos(theta), J.sin(theta)
    return a * c - b * s, a * s + b * c


@dataclass(frozen=True)
class Contact:
    """Where a contact leg's ankle is, given its free variables.

    Attributes
    ----------
    ankle_x, ankle_z : Jet
        Ankle joint position [m].
    foot, toe : Jet
        Absolute angles of the foot and toe links [rad] (counter-clockwise from +x).
    """

    ankle_x: Jet
    ankle_z: Jet
    foot: Jet
    toe: Jet


class LegMode:
    """Base class of the leg modes (see the module docstring).

    Attributes
    ----------
    kind : str
        Name of the mode, e.g. ``"heel_pivot"``.
    role : str
        ``"support"``, ``"closed"`` or ``"swing"``.
    contact : str or None
        Foot point on the ground: ``"heel"``, ``"toe"`` (toe joint), ``"tip"`` or None.
    anchor : {"this_step", "previous_step"}
        Where the contact point is, see :meth:`contact_x`.
    """

    kind = "mode"
    contact: str | None = None
    #: Free variables of the contact (without the support leg's knee).
    contact_variables: tuple[str, ...] = ()
    #: Quantities held constant (value 0) by the contact.
    pins: tuple[str, ...] = ()
    #: Contact force components (point, axis) on the ground, for the dynamics.
    forces: tuple[tuple[str, str], ...] = ()
    #: Whether the toe joint carries a torque against the ground (then it is actuated).
    toe_actuated = False
    #: The normal force component of the loaded sole patch's edge (modes that pivot on a
    #: foot point), added to :attr:`forces` when the mode has ``patch=True``.
    patch_force: tuple[str, str] | None = None

    def __init__(self, role: str = "support", anchor: str = "this_step", patch: bool = False):
        if role not in ("support", "closed"):
            raise ValueError(f"role {role!r} is not 'support' or 'closed'")
        if anchor not in ("this_step", "previous_step"):
            raise ValueError(f"anchor {anchor!r} is not 'this_step' or 'previous_step'")
        if patch and self.patch_force is None:
            raise ValueError(f"{type(self).__name__} has no sole patch")
        self.role = role
        self.anchor = anchor
        self.patch = bool(patch)
        if self.patch:
            self.forces = type(self).forces + (self.patch_force,)

    def __eq__(self, other) -> bool:
        return type(self) is type(other) and vars(self) == vars(other)

    def __hash__(self) -> int:
        return hash((type(self), self.role, self.anchor, self.patch))

    @property
    def variables(self) -> tuple[str, ...]:
        """Free variables of the leg in this mode."""
        return self.contact_variables + (("knee",) if self.role == "support" else ())

    def contact_x(self, geometry: LegGeometry, step_length: float) -> float:
        """Horizontal position of the contact point [m].

        The origin is the front (right) heel at heel strike, and the foot that strikes there
        is set down flat with its heel at the origin: its contact point is where that flat
        foot has it (``anchor="this_step"``), or one step length further back for the foot
        set down one step earlier (``"previous_step"``: the rear foot of double support, last
        step's stance foot).
        """
        g = geometry
        local = {"heel": 0.0, "toe": g.heel_back + g.toe_forward}
        local["tip"] = local["toe"] + g.toe_length
        return local[self.contact] - (step_length if self.anchor == "previous_step" else 0.0)

    def place(self, values: dict, g: LegGeometry, cx: float, zero: Jet) -> Contact:
        """The ankle position and the foot and toe angles from the free variables.

        ``values`` maps the free variables to jets, ``cx`` is the contact's position [m] and
        ``zero`` a jet of zeros of the right shape.
        """
        raise NotImplementedError

    def inequalities(self, values: dict) -> list[tuple[str, Jet]]:
        """(meaning, quantity) pairs whose quantity must be >= 0 for the contact to make sense
        [rad]."""
        return []

    def __repr__(self) -> str:
        patch = ", patch=True" if self.patch else ""
        return f"{type(self).__name__}(role={self.role!r}, anchor={self.anchor!r}{patch})"


class HeelPivot(LegMode):
    """Heel fixed on the ground, foot rotating about it toes up (``alpha >= 0``)."""

    kind = "heel_pivot"
    contact = "heel"
    contact_variables = ("alpha",)
    pins = ("toe",)
    forces = (("heel", "x"), ("heel", "z"))
    patch_force = ("fore", "z")

    def place(self, values, g, cx, zero):
        alpha = values["alpha"]
        ax, az = rotate(alpha, g.heel_back, g.ankle_height)  # ankle = heel + R(alpha)(hb, ha)
        return Contact(ax + cx, az, alpha, alpha + zero)

    def inequalities(self, values):
        return [("the foot turns toes up about the heel", values["alpha"])]


class FootFlat(LegMode):
    """Heel and toe joint on the ground (``alpha = 0``), toe locked."""

    kind = "foot_flat"
    contact = "heel"
    pins = ("alpha", "gamma", "toe")
    forces = (("heel", "x"), ("heel", "z"), ("toe", "z"))

    def place(self, values, g, cx, zero):
        return Contact(zero + (cx + g.heel_back), zero + g.ankle_height, zero, zero)


class ToePivot(LegMode):
    """Toe link flat with the toe joint fixed, foot rotating about it heel up (``alpha <= 0``)."""

    kind = "toe_pivot"
    contact = "toe"
    contact_variables = ("alpha",)
    pins = ("gamma",)
    forces = (("toe", "x"), ("toe", "z"), ("tip", "z"))
    patch_force = ("hind", "z")
    toe_actuated = True

    def place(self, values, g, cx, zero):
        alpha = values["alpha"]
        px, pz = rotate(alpha, g.toe_forward, -g.ankle_height)  # toe joint - ankle
        return Contact(cx - px, -pz, alpha, zero)

    def inequalities(self, values):
        return [("the foot turns heel up about the toe joint", -values["alpha"])]


class TipPivot(LegMode):
    """Toe tip fixed, the toe link rolling about it (``gamma >= 0``), foot angle free."""

    kind = "tip_pivot"
    contact = "tip"
    contact_variables = ("alpha", "gamma")
    forces = (("tip", "x"), ("tip", "z"))
    patch_force = ("toepad", "z")
    toe_actuated = True

    def place(self, values, g, cx, zero):
        alpha, gamma = values["alpha"], values["gamma"]
        jx = cx - g.toe_length * J.cos(gamma)  # toe joint, gamma below the ground line
        jz = g.toe_length * J.sin(gamma)
        px, pz = rotate(alpha, g.toe_forward, -g.ankle_height)
        return Contact(jx - px, jz - pz, alpha, -gamma)

    def inequalities(self, values):
        return [
            ("the toe joint stays above the ground", values["gamma"]),
            ("the toe joint is not plantarflexed", -values["gamma"] - values["alpha"]),
        ]


class Swing(LegMode):
    """No contact: the hip, knee, ankle and toe joint angles are free."""

    kind = "swing"
    contact_variables = ("hip", "knee", "ankle", "toe")

    def __init__(self):
        self.role = "swing"
        self.anchor = "none"
        self.patch = False

    @property
    def variables(self):
        return self.contact_variables

    def __repr__(self) -> str:
        return "Swing()"


# ------------------------------------------------------------------------------- closures
def support_closure(g: LegGeometry, x_hip: Jet, ax: Jet, az: Jet, knee: Jet):
    """Hip height and thigh and shank angles of the support leg.

    The hip is at horizontal position ``x_hip``, above the ankle ``(ax, az)``, at the distance
    that the knee angle gives the leg. Returns ``(z_hip, thigh, shank, reach)``, where
    ``reach`` [m²] is the squared vertical hip-ankle distance (must be > 0: the leg reaches).
    """
    l1, l2 = g.thigh, g.shank
    r2 = l1 * l1 + l2 * l2 + 2.0 * l1 * l2 * J.cos(knee)
    dx = x_hip - ax
    h2 = r2 - dx * dx
    dz = J.sqrt(Jet(np.maximum(h2.v, 1e-12), h2.d1, h2.d2))
    z_hip = az + dz
    direction = J.arctan2(az - z_hip, ax - x_hip)  # hip -> ankle
    mu = J.arctan2(l2 * J.sin(knee), l1 + l2 * J.cos(knee))
    thigh = direction + mu
    return z_hip, thigh, thigh - knee, h2


def closed_closure(g: LegGeometry, x_hip: Jet, z_hip: Jet, ax: Jet, az: Jet):
    """Thigh and shank angles of a closed leg from the hip to its ankle, knee flexed.

    Returns ``(thigh, shank, knee, excess)``: ``excess`` [-] is how far ``cos(knee)`` lies
    above ``cos(MIN_CLOSED_KNEE)`` (positive: the leg is too short for the distance with the
    knee flexed at least that much; the knee is then clipped there and the path is invalid).
    """
    l1, l2 = g.thigh, g.shank
    vx, vz = ax - x_hip, az - z_hip
    cosk = (vx * vx + vz * vz - (l1 * l1 + l2 * l2)) * (1.0 / (2.0 * l1 * l2))
    limit = math.cos(MIN_CLOSED_KNEE)
    excess = np.maximum(cosk.v - limit, 0.0)
    knee = J.arccos(Jet(np.clip(cosk.v, -1.0, limit), cosk.d1, cosk.d2))
    mu = J.arctan2(l2 * J.sin(knee), l1 + l2 * J.cos(knee))
    thigh = J.arctan2(vz, vx) + mu
    return thigh, thigh - knee, knee, excess


def swing_segments(trunk: Jet, hip: Jet, knee: Jet, ankle: Jet, toe: Jet):
    """Absolute thigh, shank, foot and toe angles from the joint angles of a swinging leg."""
    thigh = trunk + hip - math.pi
    shank = thigh - knee
    foot = ankle + shank + 0.5 * math.pi
    return thigh, shank, foot, foot + toe


def leg_quantities(trunk: Jet, thigh: Jet, shank: Jet, foot: Jet, toe: Jet) -> dict:
    """The quantities of :data:`QUANTITIES` from the absolute segment angles."""
    return {
        "alpha": foot,
        "gamma": -toe,
        "hip": thigh - trunk + math.pi,
        "knee": thigh - shank,
        "ankle": foot - shank - 0.5 * math.pi,
        "toe": toe - foot,
    }
