"""The data of a prosthetic ankle that the subject reads: its side and its segment masses.

A subject with a prosthesis (:class:`~topp_human.Subject` ``prosthesis=...``) needs from each
device only which leg it is on and the masses that replace the intact shank and foot; the
device's rows on the ankle torque are a constraint family, one floor up
(:class:`~topp_human.constraints.ProstheticAnkle`, which subclasses :class:`Prosthesis`).
Keeping these here lets the subject check its prostheses without importing the constraint
families.
"""

from __future__ import annotations

__all__ = ["MASS_RANGES", "PROSTHESIS_SIDES", "Prosthesis"]

#: The sides a prosthesis can be on: right or left (the step's stance leg is the right one).
PROSTHESIS_SIDES = ("r", "l")

#: Accepted ranges of the prosthetic segment masses [kg]: (shank, foot). An intact 70 kg body
#: has a 3.3 kg shank and a 1.0 kg foot (Table 1); transtibial prostheses weigh 1-2.5 kg.
MASS_RANGES = {"shank_mass": (0.05, 20.0), "foot_mass": (0.05, 10.0)}


class Prosthesis:
    """What a subject knows of a prosthetic ankle (a base, no fields of its own).

    A subclass has the attributes ``side`` (one of :data:`PROSTHESIS_SIDES`) and
    ``shank_mass``, ``foot_mass`` (the prosthetic segments' masses [kg] in
    :data:`MASS_RANGES`, or None to keep the intact segment's);
    :class:`~topp_human.constraints.ProstheticAnkle` is the one that writes the device's rows.
    """

    __slots__ = ()
