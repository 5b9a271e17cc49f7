"""The toe (metatarsophalangeal) joint's limits: :class:`ToeLimits`.

Anderson et al. (2007) have no toe data; the toe joint gets constant active capacities each way
(absolute [N·m], per kg of body mass, or fractions of the ankle plantarflexion peak isometric
torque) and an optional passive MTP spring. :class:`~topp_human.subject.strength.Strength`
holds one for its subject (``Strength.toe``). Anatomical convention as in
:mod:`topp_human.subject.anderson`: positive angle and torque = MTP dorsiflexion (toe
extension).

References
----------
Goldmann J-P, Brüggemann G-P (2012). The potential of human toe flexor muscles to produce force.
J Anat 221(2):187-194.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ..errors import ConfigError

__all__ = [
    "DEFAULT_TOE_CAPACITY",
    "DEFAULT_TOE_STIFFNESS",
    "TOE_ACTION_KEYS",
    "TOE_JOINT",
    "ToeLimits",
]

#: Name of the toe (metatarsophalangeal) joint, which has no Anderson data.
TOE_JOINT = "toe"
#: Calibration keys of the toe's active capacities (:class:`ToeLimits`), besides the Anderson
#: rows' :data:`ACTION_KEYS` (``Strength(calibration=...)``).
TOE_ACTION_KEYS = ((TOE_JOINT, "flexion"), (TOE_JOINT, "extension"))

# --------------------------------------------------------------------------------------------
# Toe joint
# --------------------------------------------------------------------------------------------


@dataclass(frozen=True)
class ToeLimits:
    """Torque limits of the toe (metatarsophalangeal, MTP) joint.

    Anderson et al. (2007) have no toe data, and the reference paper does not give its toe
    limits. The limits are an active capacity in each direction plus an optional passive MTP
    spring, which shifts both limits as Anderson's passive torques do::

        tau_min(theta) = -flexion * unit - stiffness * theta
        tau_max(theta) = +extension * unit - stiffness * theta

    with theta the MTP angle (dorsiflexion +) and ``unit`` 1 N·m, the body mass (``per_kg``)
    or the ankle plantarflexion peak (``relative_to_ankle``).

    The default, ``ToeLimits()``: an active cap of 0.20 N·m/kg each way and a passive spring of
    25 N·m/rad about neutral. The cap is the isometric MTP plantarflexion moment of untrained
    young men (0.21-0.24 N·m/kg; Goldmann, Sanno, Willwacher, Heinrich & Brüggemann 2013, J
    Sports Sci 31(4):424), rounded down; the spring is the passive MTP stiffness of published
    walking simulations (Falisse, Afschrift & De Groote 2022, PLoS ONE 17:e0256311), the
    reversed windlass of the plantar aponeurosis. With the toe dorsiflexed the spring adds
    flexor capacity: 14 + 12 = 26 N·m at 28 deg for 70 kg. The toe extensors are given the
    same cap (in stance the flexor limit is the one that matters). Provenance and the
    alternatives in ``topp_human/data/PROVENANCE_foot.md``.

    Other choices: ``ToeLimits(14.2, 14.2)``, the previous default, a box of the active toe
    flexors alone (maximal voluntary isometric moment, Goldmann & Brüggemann 2012, J Anat
    221:187); ``ToeLimits.per_body_mass(0.30)``, a net box per body mass (measured net MTP moments:
    0.13 N·m/kg in walking, 0.69-0.75 in jumping); ``ToeLimits.fraction_of_ankle(0.12)``.

    Parameters
    ----------
    flexion : float, optional
        Active capacity of the toe flexors (MTP plantarflexion torque, anatomically negative),
        in N·m, N·m/kg (``per_kg``) or a fraction of the ankle plantarflexion peak
        (``relative_to_ankle``); finite and >= 0. Omitted (with ``extension``): the default
        above. Only one given: the other is the same.
    extension : float, optional
        Active capacity of the toe extensors (MTP dorsiflexion torque), same unit.
    relative_to_ankle : bool, default False
        ``flexion`` and ``extension`` are fractions of :meth:`Strength.peak_isometric`
        ``("ankle", "plantarflexion")`` (which includes the ankle plantarflexion scale factor).
    per_kg : bool, default False
        ``flexion`` and ``extension`` are in N·m per kg of body mass.
    stiffness : float, optional
        Passive MTP stiffness [N·m/rad], finite and >= 0; 0 for an explicit box unless given.

    Examples
    --------
    >>> ToeLimits()                       # 0.20 N·m/kg each way + a 25 N·m/rad spring
    ToeLimits(flexion=0.2, extension=0.2, relative_to_ankle=False, per_kg=True, stiffness=25.0)
    >>> ToeLimits(14.2, 14.2)             # the previous default: +/- 14.2 N·m, no spring
    ToeLimits(flexion=14.2, extension=14.2, relative_to_ankle=False, per_kg=False, stiffness=0.0)
    >>> ToeLimits.per_body_mass(0.30)     # a net box of +/- 0.30 N·m/kg
    ToeLimits(flexion=0.3, extension=0.3, relative_to_ankle=False, per_kg=True, stiffness=0.0)
    """

    flexion: float | None = None
    extension: float | None = None
    relative_to_ankle: bool = False
    per_kg: bool = False
    stiffness: float | None = None

    def __post_init__(self) -> None:
        set_ = object.__setattr__
        for name in ("relative_to_ankle", "per_kg"):
            if not isinstance(getattr(self, name), (bool, np.bool_)):
                raise ConfigError(
                    f"ToeLimits {name} = {getattr(self, name)!r} must be True or False."
                )
            set_(self, name, bool(getattr(self, name)))
        if self.relative_to_ankle and self.per_kg:
            raise ConfigError(
                "ToeLimits: relative_to_ankle and per_kg are both True; the capacities are in one "
                "unit: N·m (both False), N·m/kg (per_kg) or ankle fractions (relative_to_ankle)."
            )
        default = self.flexion is None and self.extension is None
        if default and not (self.relative_to_ankle or self.per_kg):
            set_(self, "flexion", DEFAULT_TOE_CAPACITY)
            set_(self, "extension", DEFAULT_TOE_CAPACITY)
            set_(self, "per_kg", True)
            if self.stiffness is None:
                set_(self, "stiffness", DEFAULT_TOE_STIFFNESS)
        elif default:
            raise ConfigError(
                "ToeLimits: give flexion (and optionally extension) with relative_to_ankle or "
                "per_kg, e.g. ToeLimits.per_body_mass(0.30)."
            )
        if self.flexion is None:
            set_(self, "flexion", self.extension)
        if self.extension is None:
            set_(self, "extension", self.flexion)
        if self.stiffness is None:
            set_(self, "stiffness", 0.0)
        unit = (
            "fraction of the ankle plantarflexion peak"
            if self.relative_to_ankle
            else ("N·m/kg" if self.per_kg else "N·m")
        )
        for name, what in (("flexion", unit), ("extension", unit), ("stiffness", "N·m/rad")):
            value = getattr(self, name)
            if isinstance(value, bool) or not isinstance(value, (int, float, np.floating)):
                raise ConfigError(f"ToeLimits {name} = {value!r} is not a number ({what}).")
            if not math.isfinite(value) or value < 0.0:
                raise ConfigError(
                    f"ToeLimits {name} = {value!r} must be finite and >= 0 (a capacity in {what})."
                )
            set_(self, name, float(value))

    @classmethod
    def fraction_of_ankle(cls, flexion: float, extension: float | None = None) -> ToeLimits:
        """Toe limits as fractions of the ankle plantarflexion peak isometric torque.

        Parameters
        ----------
        flexion : float
            Toe-flexor capacity as a fraction of ``scale * C1 m g h`` of the plantarflexors [-].
        extension : float, optional
            Toe-extensor fraction [-]; defaults to ``flexion``.
        """
        return cls(flexion, flexion if extension is None else extension, relative_to_ankle=True)

    @classmethod
    def per_body_mass(cls, flexion: float, extension: float | None = None, stiffness: float = 0.0):
        """A box in N·m per kg of body mass (a net MTP capacity), with an optional spring.

        Parameters
        ----------
        flexion : float
            Toe-flexor capacity [N·m/kg].
        extension : float, optional
            Toe-extensor capacity [N·m/kg]; defaults to ``flexion``.
        stiffness : float, default 0
            Passive MTP stiffness [N·m/rad].
        """
        return cls(flexion, extension, per_kg=True, stiffness=stiffness)

    def bounds(self, strength) -> tuple[float, float]:
        """The active capacities as ``(tau_min, tau_max)`` of the toe joint [N·m], anatomical
        convention, without the spring (:meth:`passive`).

        Parameters
        ----------
        strength : Strength
            For the body mass (``per_kg``) or the ankle peak (``relative_to_ankle``).

        Returns
        -------
        tuple of float
            ``(-flexion capacity, +extension capacity)`` in N·m.
        """
        if self.relative_to_ankle:
            unit = strength.peak_isometric("ankle", "plantarflexion")
        elif self.per_kg:
            unit = strength.mass
        else:
            unit = 1.0
        cal = strength.calibration
        flexion = self.flexion * cal.get((TOE_JOINT, "flexion"), 1.0)
        extension = self.extension * cal.get((TOE_JOINT, "extension"), 1.0)
        return (-flexion * unit, extension * unit)

    def passive(self, theta):
        """The passive MTP torque ``-stiffness * theta`` [N·m] at MTP angles theta [rad]."""
        return -self.stiffness * np.asarray(theta, dtype=float)


#: Active toe capacity of the default ToeLimits, each way [N·m/kg] (Goldmann et al. 2013).
DEFAULT_TOE_CAPACITY = 0.20
#: Passive MTP stiffness of the default ToeLimits [N·m/rad] (Falisse et al. 2022).
DEFAULT_TOE_STIFFNESS = 25.0
