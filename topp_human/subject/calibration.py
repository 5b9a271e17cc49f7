"""Strength consistent with normal walking: the gait calibration of Anderson's limits.

A person who walks normally produces, at every instant of the gait cycle, the joint moments of
normal walking at its joint angles and velocities; the maximal voluntary torques of Anderson et
al. (2007) (:mod:`topp_human.subject.strength`) should therefore admit them. Winter's normative
walking data (Winter 1991, normal cadence ensemble, shipped as
``topp_human/data/winter1991_normal_cadence_Winter_normal.csv``) give the moments per kg of
body mass with the angles over the cycle. Compared with Anderson's mean limits at those angles
and velocities, every hip and knee direction, and the ankle dorsiflexors, keep a wide margin
(their largest demand is 10-65 % of the capacity, every group), but the ankle plantarflexors at
push-off (46-56 % of the cycle, the ankle plantarflexing at 0.4-3.6 rad/s) need 1.6 to 2.1 times
Anderson's capacity: 1.628 for the default subject at 51 % of the cycle, where the data have
1.46 N·m/kg (1.44 of it active) at 5.7 deg and -2.0 rad/s and Anderson's young male has
0.88 N·m/kg (``docs/reproduction.md``, checked by ``tests/test_docs_reproduction.py``; the model's
force-velocity factor, measured on a dynamometer, does not see the series elasticity that lets
the plantarflexors push off near-isometrically in walking).

:func:`gait_calibration` returns, per Anderson row, the smallest factor >= 1 on its active
torque with which the normal-walking moments are admissible.

Which walking. Two records of young adults' normal walking are compared with the capacities
(``Subject(strength_calibration="gait")``, the default, takes the larger factor of the two):

* Winter's (1991) normal-cadence ensemble (above): moments, angles and velocities of the same
  ensemble;
* the Appendix A trial the default pattern comes from (:func:`trial_kinetics`): its inverse
  dynamics through the model, the dynamically consistent path played at the trial's own timing,
  in single support (where the motion fixes the moments). The trial walks faster than the
  ensemble (1.43 m/s, a 0.987 s cycle) and its ankle plantarflexes faster at push-off, where the
  force-velocity factor is smallest, so it needs more: plantarflexion factor 2.65 for the default
  subject where Winter 1991 needs 1.63. It is the only record that gives the toe joint's moment:
  the trial's push-off puts its centre of pressure 0.18 foot lengths ahead of the model's toe
  joint at the opposite heel strike, and the toe flexors then carry 0.73 N·m/kg, so the toe's
  active capacities (:class:`~topp_human.subject.strength.ToeLimits`) are calibrated as well
  (factor 2.88 on the 0.20 N·m/kg cap, beside the passive spring).
  With this calibration the recorded walk is within the subject's torque limits by
  construction: a young adult who walked it had the strength for it. What is not by
  construction, and is checked (``docs/dynamic-consistency.md``): the ground-contact rows along
  the recorded walk, double support, and the solver's fastest step against the recorded one.

``strength_calibration="winter1991"`` uses Winter 1991 alone (the previous default; the toe
then stays as given).

Whom to calibrate. Winter's normative data were recorded on young adults, so the calibration is
computed where the data's population is: :func:`reference_calibration` takes the factors of the
young adults (18-25) of the subject's sex, at the subject's own mass and height, and applies the
same factors to the subject's own group. A factor multiplies Anderson's C1, so every group keeps
Anderson's ratios to the young adults of its sex, row by row (peak torques, and the whole angle
and velocity curves). This is ``Subject(strength_calibration="gait")``, the default.
Calibrating each group against young adults' walking instead (``"group"``, the previous
default) gives the older groups factors up to 2.1 (female >65, plantarflexion) and so
overrides Anderson's between-group differences for the plantarflexors (``docs/groups.md``
shows both). ``"none"`` keeps Anderson's published means (the reference paper's model).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, replace
from functools import cache
from importlib import resources

import numpy as np

from ..errors import ConfigError
from ..pattern.fourier import FourierSeries
from ..pattern.io import winter1991_table
from .strength import (
    ACTION_KEYS,
    EXTENSION_ACTION,
    FLEXION_ACTION,
    TOE_ACTION_KEYS,
    TOE_JOINT,
    Strength,
)

__all__ = [
    "GaitKinetics",
    "normal_gait_kinetics",
    "trial_kinetics",
    "SOURCES",
    "TRIAL_KINETICS_FILE",
    "gait_calibration",
    "reference_calibration",
    "calibrated",
    "CALIBRATIONS",
    "REFERENCE_AGE_GROUP",
]

#: Strength calibrations (``Subject(strength_calibration=...)``): the young adults' factors on
#: every group (``"gait"``: Winter 1991 and the Appendix A trial; ``"winter1991"``: Winter 1991
#: alone, the previous default), each group's own factors (``"group"``), none.
CALIBRATIONS = ("gait", "winter1991", "group", "none")

#: The records of normal walking a calibration compares with (:func:`gait_calibration`).
SOURCES = ("winter1991", "trial")

#: Package data file of the trial's inverse dynamics (``tools/write_trial_kinetics.py``).
TRIAL_KINETICS_FILE = "winter2009_trial_inverse_dynamics.csv"

#: The age group of Winter's normative walking data, where the calibration is computed.
REFERENCE_AGE_GROUP = "18-25"

#: Order of the Fourier fits of the normative angles and moments (the pattern's order).
FIT_ORDER = 8

#: Points over the cycle at which the demand is compared with the capacity.
CHECK_POINTS = 1000


@dataclass(frozen=True)
class GaitKinetics:
    """Normative walking kinematics and kinetics over one gait cycle (right leg).

    Attributes
    ----------
    phi : ndarray, shape (N,)
        Gait-cycle fractions [-].
    angle, velocity, moment : dict of str to ndarray, shape (N,)
        Per joint (``"hip", "knee", "ankle"``, and ``"toe"`` where the record has it):
        anatomical angle [rad] (flexion / dorsiflexion +), its time derivative [rad/s] and the
        net joint moment per kg of body mass [N·m/kg] in the same sign convention (flexor /
        dorsiflexor +); ``nan`` where the record has no value.
    cycle_duration : float
        [s].
    source : str
    """

    phi: np.ndarray
    angle: dict
    velocity: dict
    moment: dict
    cycle_duration: float
    source: str


@cache
def normal_gait_kinetics() -> GaitKinetics:
    """The Winter (1991) normal-cadence ensemble, fitted by order-8 Fourier series.

    The file's moments are extensor / plantarflexor positive; they are turned to the
    anatomical convention (flexor / dorsiflexor positive). Velocities are the fits' derivatives
    over the file's cycle duration (1.1396 s).
    """
    meta, column = winter1991_table()
    percent = column("%gait cycle")
    keep = percent < 100.0  # the 100 % row repeats the 0 % one
    phi_data = percent[keep] / 100.0
    duration = float(meta["gait cycle duration"])
    phi = np.linspace(0.0, 1.0, CHECK_POINTS, endpoint=False)
    angle, velocity, moment = {}, {}, {}
    for joint in ("hip", "knee", "ankle"):
        a = FourierSeries.fit(phi_data, np.radians(column(f"{joint} angle"))[keep], FIT_ORDER)
        m = FourierSeries.fit(phi_data, -column(f"{joint} moment")[keep], FIT_ORDER)
        angle[joint] = a(phi)
        velocity[joint] = a(phi, 1) / duration
        moment[joint] = m(phi)
    return GaitKinetics(
        phi, angle, velocity, moment, duration,
        "Winter DA (1991) The Biomechanics and Motor Control of Human Gait, normal cadence "
        "ensemble (file Winter_normal.csv of github.com/mechmotum/gait-closed-loop-id, MIT)",
    )  # fmt: skip


@cache
def trial_kinetics() -> GaitKinetics:
    """The Appendix A trial's inverse dynamics through the model, single support.

    Read from the package data file :data:`TRIAL_KINETICS_FILE` (written by
    ``python tools/write_trial_kinetics.py``; provenance in ``PROVENANCE_gait.md``): the
    default subject's dynamically consistent path played at the trial's timing, the stance leg
    at phase phi and the swing leg at phi + 0.5 (the right leg's cycle), double support left
    out; the toe only where it is actuated (the stance toe in SSP_FR).
    """
    text = (resources.files("topp_human") / "data" / TRIAL_KINETICS_FILE).read_text("utf-8")
    lines = [ln for ln in text.splitlines() if ln and not ln.startswith("#")]
    head = lines[0].split(",")
    table = np.array(
        [[float(v) if v else np.nan for v in ln.split(",")] for ln in lines[1:]], dtype=float
    )
    col = {name: table[:, k] for k, name in enumerate(head)}
    angle, velocity, moment = {}, {}, {}
    for joint in ("hip", "knee", "ankle", "toe"):
        angle[joint] = np.radians(col[f"{joint}_deg"])
        velocity[joint] = np.radians(col[f"{joint}_deg_s"])
        moment[joint] = col[f"{joint}_Nm_kg"]
    return GaitKinetics(
        col["phi"], angle, velocity, moment, 0.987,
        "Winter DA (2009) Biomechanics and Motor Control of Human Movement, Appendix A trial: "
        "its inverse dynamics through this package's model (tools/write_trial_kinetics.py)",
    )  # fmt: skip


def _kinetics(source: str) -> GaitKinetics:
    return normal_gait_kinetics() if source == "winter1991" else trial_kinetics()


def gait_calibration(strength, sources=SOURCES) -> dict:
    """Smallest factor >= 1 per Anderson row (and toe capacity) with which normal walking's
    moments fit.

    For each joint and direction, over each record of normal walking (``sources``): where the
    moment (times the subject's mass) needs that direction's active torque beyond the passive
    torque, the factor is ``(needed active torque) / (Anderson's active torque at that angle
    and velocity)``, maximised over the records' samples, and at least 1. The toe's factors
    are those of its active capacities (:class:`~topp_human.subject.strength.ToeLimits`, beyond
    its passive spring), from the records that have the toe's moment; a direction with no
    active capacity (a passive toe) keeps the factor 1. A sample of the trial
    where the row's active torque is 0 (an angle outside the row's range) is left out; in
    Winter 1991 it is an error.

    Parameters
    ----------
    strength : Strength
        The subject's strength; its own scale factors and calibration are ignored: the factor
        is relative to its Anderson parameters (Table 3's means for ``Strength.for_group``,
        or the parameters drawn for one person by :mod:`topp_human.studies.monte_carlo`) and its toe
        limits.
    sources : tuple of str, default ("winter1991", "trial")
        Records of normal walking (:data:`SOURCES`).

    Returns
    -------
    dict of (str, str) to float
        ``{(joint, action): factor}`` for every key of
        :data:`~topp_human.subject.strength.ACTION_KEYS` and
        :data:`~topp_human.subject.strength.TOE_ACTION_KEYS`.
    """
    if not isinstance(strength, Strength):
        raise ConfigError(f"gait_calibration needs a Strength, got {strength!r}.")
    bad = [src for src in sources if src not in SOURCES]
    if bad or not sources:
        raise ConfigError(f"gait_calibration sources = {sources!r}: give some of {SOURCES}.")
    base = replace(strength, scale=None, calibration=None)  # its own Anderson rows, unscaled
    out = dict.fromkeys(ACTION_KEYS + TOE_ACTION_KEYS, 1.0)
    for source in sources:
        data = _kinetics(source)
        for joint in ("hip", "knee", "ankle"):
            ok = np.isfinite(data.moment[joint])
            theta, omega = data.angle[joint][ok], data.velocity[joint][ok]
            torque = data.moment[joint][ok] * strength.mass
            passive = base.passive_torque(joint, theta)
            for action, sign in ((FLEXION_ACTION[joint], 1.0), (EXTENSION_ACTION[joint], -1.0)):
                needed = sign * (torque - passive)  # active torque of this direction needed
                capacity = base.active_torque(joint, action, theta, sign * omega)
                demand = needed > 0.0
                if source == "trial":
                    # the model's path reaches a few angles outside some groups' rows (the
                    # knee at -2 deg in late swing): no factor fits there, so those samples
                    # are left out and the solver meets the limits as they are
                    demand &= capacity > 0.0
                if np.any(demand & (capacity <= 0.0)):
                    i = int(np.argmax(demand & (capacity <= 0.0)))
                    raise ConfigError(
                        f"gait calibration ({source}): normal walking needs {joint} {action} "
                        f"torque at {100 * data.phi[ok][i]:.0f} % of the cycle where Anderson's "
                        f"active torque is 0 (angle {math.degrees(theta[i]):.1f} deg); no factor "
                        "can make it fit."
                    )
                ratio = np.where(demand, needed / np.where(capacity > 0.0, capacity, 1.0), 0.0)
                key = (joint, action)
                out[key] = max(out[key], float(np.max(ratio, initial=0.0)))
        toe = data.moment.get("toe")
        if toe is None or not np.any(np.isfinite(toe)):
            continue
        ok = np.isfinite(toe)
        torque = toe[ok] * strength.mass
        passive = base.toe.passive(data.angle["toe"][ok])
        lo, hi = base.toe.bounds(base)  # the active capacities [N·m], uncalibrated
        for action, sign, cap in (("flexion", -1.0, -lo), ("extension", 1.0, hi)):
            needed = sign * (torque - passive)
            # a direction the toe limits give no active capacity (ToeLimits(0, 0): a passive
            # hinge, the caller's choice) has nothing to scale: its factor stays 1 and the
            # solver meets the limits as they are
            if cap > 0.0:
                key = (TOE_JOINT, action)
                out[key] = max(out[key], float(np.max(needed, initial=0.0)) / cap)
    return out


def reference_calibration(strength, sources=SOURCES) -> dict:
    """The gait calibration of the young adults of ``strength``'s sex, for its group.

    :func:`gait_calibration` of ``Strength.for_group(sex, "18-25", mass, height)`` (Anderson's
    means, the same eccentric model, the default toe limits), to be applied to ``strength``'s
    own rows and toe limits: each group keeps Anderson's ratios to the young adults of its sex,
    and a toe model its ratio to the default one.

    Parameters
    ----------
    strength : Strength
        The subject's strength (its sex, mass, height and eccentric model are used; its own
        parameters and toe limits are not).
    sources : tuple of str, default ("winter1991", "trial")
        Records of normal walking (:data:`SOURCES`).

    Returns
    -------
    dict of (str, str) to float
        ``{(joint, action): factor}``, every factor >= 1.
    """
    if not isinstance(strength, Strength):
        raise ConfigError(f"reference_calibration needs a Strength, got {strength!r}.")
    return gait_calibration(_young(strength), sources)


def _young(strength):
    """The young adults of ``strength``'s sex at its size, with its eccentric model and the
    default toe limits (the reference toe: its factors then apply to the subject's own toe
    limits as Anderson rows' do to its rows, so a changed ``ToeLimits`` keeps its ratio to the
    calibrated default)."""
    return Strength.for_group(
        strength.sex, REFERENCE_AGE_GROUP, strength.mass, strength.height,
        eccentric=strength.eccentric,
    )  # fmt: skip


def calibrated(strength, calibration: str):
    """``strength`` with a named calibration's factors (its own scale factors kept).

    Parameters
    ----------
    strength : Strength
    calibration : {"gait", "winter1991", "group", "none"}
        ``"gait"``: :func:`reference_calibration` (the young adults of the sex, against Winter
        1991 and the Appendix A trial; the default of :class:`~topp_human.Subject`);
        ``"winter1991"``: the same against Winter 1991 alone (the previous default);
        ``"group"``: :func:`gait_calibration` of this strength's own parameters (both
        records); ``"none"``: no factors (Anderson's means).

    Returns
    -------
    Strength

    Raises
    ------
    ConfigError
        On an unknown calibration.
    """
    if not isinstance(calibration, str) or calibration not in CALIBRATIONS:
        raise ConfigError(
            f"strength calibration = {calibration!r} is not one of {CALIBRATIONS}: 'gait' "
            "raises Anderson's limits (and the toe's) by the factors with which the young "
            "adults of the subject's sex admit normal walking's moments (Winter 1991 and the "
            "Appendix A trial), 'winter1991' against Winter 1991 alone, 'group' by the "
            "subject's own group's factors, 'none' keeps Anderson's means."
        )
    if calibration == "none":
        return replace(strength, calibration=None)
    if calibration == "group":
        factors = gait_calibration(strength)
    else:
        sources = SOURCES if calibration == "gait" else ("winter1991",)
        factors = reference_calibration(strength, sources)
    return replace(strength, calibration=factors)
