"""What every prosthetic ankle shares: its side, its masses and its rows on one ankle torque.

A prosthetic ankle replaces the Anderson et al. (2007) limits of one ankle
(:class:`~topp_human.Subject` ``prosthesis=...``): the ankle's torque is no longer bounded by
muscles but by the device, which is one constraint family on its own
(:class:`~topp_human.constraints.PassiveAnkle`, :class:`~topp_human.constraints.PoweredAnkle`).
On the prosthetic side the toe (metatarsophalangeal) joint has no muscles either: it is locked
(its motion is the path's, its torque whatever the motion needs), in every phase.

The rows of a device bound the ankle torque ``tau`` (anatomical convention: dorsiflexion
positive, on the foot) by functions of x = ṡ² at each point,

    tau - s_hi x <= v_hi - s_hi x_a,        -tau + s_lo x <= -v_lo + s_lo x_a,

i.e. ``v_lo + s_lo (x - x_a) <= tau <= v_hi + s_hi (x - x_a)`` (each side switched off where
the device does not bound it), exactly as the torque family writes Anderson's limits
(:class:`~topp_human.constraints.TorqueLimits`).

Masses: ``shank_mass`` and ``foot_mass`` replace the intact segments' masses on that side
(Table 1 of the reference paper, from the body mass); the centres of mass and the radii of
gyration are kept, so the moments of inertia scale with the mass, and the foot's mass is shared
between the foot and toe links as the intact foot's. ``None`` keeps the intact masses. The path
does not change.
"""

from __future__ import annotations

from dataclasses import dataclass, field, replace
from types import MappingProxyType

import numpy as np

from ..dynamics.conventions import JOINT_ANGLE_JACOBIAN, JOINTS, joint_angles
from ..errors import ConfigError
from ..schema import Field, number
from ..subject.prosthesis import MASS_RANGES, PROSTHESIS_SIDES, Prosthesis
from .base import PathConstraint, bound_rows, check_number

__all__ = [
    "COMMON_SCHEMA",
    "LAW_BAND",
    "MASS_RANGES",  # at home in ..subject.prosthesis, with PROSTHESIS_SIDES
    "PROSTHESIS_SIDES",
    "ProstheticAnkle",
    "bound_rows",  # at home in .base; kept here for earlier imports
    "check_number",
]

#: The parameters every prosthetic device's table has (its ``type`` aside): the side and the
#: segment masses [kg] (:data:`MASS_RANGES`). Each kind's schema
#: (:func:`~topp_human.constraints.register_family`, ``section="prosthesis"``) adds its law's.
COMMON_SCHEMA = MappingProxyType({
    "side": Field("str", "-", "leg (r: the step's stance leg)", choices=PROSTHESIS_SIDES),
    "shank_mass": number("kg", "prosthetic shank mass", *MASS_RANGES["shank_mass"]),
    "foot_mass": number("kg", "prosthetic foot mass", *MASS_RANGES["foot_mass"]),
})  # fmt: skip

#: Half-width of the band by which an equality row (a passive law) is written as two
#: inequalities, relative to the family's torque scale [-]: with 0.1 m g h = 117 N·m for the
#: default subject the law holds to 1.2e-6 N·m. The stage LPs see a band instead of a plane, so
#: that an interior-point back end (the whole-step SOCP) keeps an interior; 1e-8 is far below
#: every tolerance the results are held to (1e-6 on the grid).
LAW_BAND = 1e-8

#: Torque scale [N·m] of a device that was not given a subject (``for_subject``), used only
#: to express its violations relatively.
DEFAULT_TORQUE_SCALE = 100.0


def _check_mass(owner: str, name: str, value):
    if value is None:
        return None
    what = "the prosthetic segment's mass (None keeps the intact segment's)"
    return check_number(owner, name, value, *MASS_RANGES[name], "kg", what)


@dataclass(frozen=True)
class ProstheticAnkle(PathConstraint, Prosthesis):
    """Base of the prosthetic ankles: the side, the segment masses, the torque scale.

    Subclasses add their law and implement :meth:`rows` and :meth:`joint_limits`.

    Attributes
    ----------
    side : {"r", "l"}
        The leg: ``"r"`` is the step's stance leg (heel strike at s = 0), ``"l"`` its swing
        leg (the rear foot in double support).
    shank_mass, foot_mass : float or None
        Masses of the prosthetic side's shank (residual limb, socket and pylon) and foot (foot
        and toe links) [kg], in :data:`MASS_RANGES`; None keeps the intact segment's.
    torque_scale : float or None
        Typical torque [N·m] that violations of the rows are expressed relative to;
        :meth:`for_subject` sets it to the torque family's, 0.1 m g h (None:
        :data:`DEFAULT_TORQUE_SCALE`).
    """

    family = "prosthesis"
    #: Muscle strength and friction do not relax a device's rows: another device does.
    remedies = MappingProxyType({"prosthesis": "device"})

    side: str
    shank_mass: float | None = field(default=None, kw_only=True)
    foot_mass: float | None = field(default=None, kw_only=True)
    torque_scale: float | None = field(default=None, kw_only=True, repr=False, compare=False)

    def _check_common(self) -> None:
        owner = type(self).__name__
        if not isinstance(self.side, str) or self.side not in PROSTHESIS_SIDES:
            raise ConfigError(
                f"{owner} side = {self.side!r} is not one of {PROSTHESIS_SIDES}: 'r' (the right "
                "leg, the step's stance leg) or 'l' (the left leg, the step's swing leg)."
            )
        for name in MASS_RANGES:
            object.__setattr__(self, name, _check_mass(owner, name, getattr(self, name)))

    @property
    def joint(self) -> str:
        """The ankle the device replaces (``"ankle_r"`` or ``"ankle_l"``)."""
        return f"ankle_{self.side}"

    @property
    def toe(self) -> str:
        """The toe joint locked on the prosthetic side (``"toe_r"`` or ``"toe_l"``)."""
        return f"toe_{self.side}"

    @property
    def scale(self) -> float:
        """The torque scale of the rows [N·m] (see :attr:`torque_scale`)."""
        return DEFAULT_TORQUE_SCALE if self.torque_scale is None else float(self.torque_scale)

    def _state(self, dyn):
        """Angle [rad] and its s-derivative [rad] of the ankle at the phase's points."""
        j = JOINTS.index(self.joint)
        theta = joint_angles(dyn.q)[:, j]
        dtheta = (dyn.dq @ np.asarray(JOINT_ANGLE_JACOBIAN).T)[:, j]
        return theta, dtheta

    def _subject_defaults(self, subject) -> dict:
        """Fields to fill from the subject (the torque scale), for :meth:`for_subject`."""
        return {"torque_scale": 0.1 * float(subject.strength.torque_unit)}

    def for_subject(self, subject):
        """This device with the fields that depend on ``subject`` filled in."""
        return replace(self, **self._subject_defaults(subject))
