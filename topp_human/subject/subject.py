"""The subject: body size, sex and age group, segment properties and joint strength."""

from __future__ import annotations

import logging
import math
from collections.abc import Mapping
from dataclasses import dataclass, field, replace
from types import MappingProxyType

import numpy as np

from ..errors import ConfigError
from .anthropometry import (
    BODIES,
    FootDimensions,
    FootGeometry,
    Segment,
    build_segments,
    standing_com_height,
)
from .calibration import CALIBRATIONS, calibrated
from .prosthesis import PROSTHESIS_SIDES, Prosthesis
from .strength import AGE_GROUPS, SEXES, Strength, ToeLimits

__all__ = ["Subject"]

logger = logging.getLogger(__name__)

#: Accepted ranges of the body size (a ConfigError outside). Anderson et al. (2007) tested
#: adults; Table 1's segment fractions (Winter, after Dempster) are adult proportions, and the
#: strength model scales linearly with m g H. Outside these ranges the model is not meant to be
#: used at all.
MASS_RANGE = (30.0, 200.0)  # [kg]
HEIGHT_RANGE = (1.20, 2.30)  # [m]
#: Tested ranges (the property-based tests cover them; a warning is logged outside): linear
#: scaling of segment masses and of strength with body mass is plausible for non-obese adults.
TESTED_MASS_RANGE = (40.0, 120.0)  # [kg]
TESTED_HEIGHT_RANGE = (1.45, 2.00)  # [m]
#: Body-mass index outside which a warning is logged [kg/m²]: strength scales with total mass in
#: Anderson's model, which overestimates the strength of subjects with much fat mass and
#: underestimates it for very lean ones.
TESTED_BMI_RANGE = (15.0, 40.0)


def _check_number(name: str, value, valid: tuple[float, float], unit: str) -> float:
    if isinstance(value, bool) or not isinstance(value, (int, float, np.integer, np.floating)):
        raise ConfigError(
            f"Subject {name} = {value!r} is not a number; give the {name} as a number in {unit}, "
            f"within [{valid[0]}, {valid[1]}] {unit}."
        )
    value = float(value)
    lo, hi = valid
    if not math.isfinite(value) or not lo <= value <= hi:
        hint = ""
        if name == "height" and math.isfinite(value) and value > hi:
            hint = f" (not centimetres: {value:g} cm would be {value / 100:g} m)"
        elif name == "mass" and math.isfinite(value) and value > hi:
            hint = f" (not pounds: {value:g} lb would be {value * 0.45359237:.1f} kg)"
        raise ConfigError(
            f"Subject {name} = {value} {unit} is outside the valid range [{lo}, {hi}] {unit}. "
            f"Give the {name} in {unit}{hint}."
        )
    return value


def _suggest(value, options: tuple[str, ...], aliases: Mapping[str, str]) -> str:
    """' Did you mean ...?' for a near miss (case, common aliases), else ''."""
    if isinstance(value, str):
        key = value.strip().lower()
        match = key if key in options else aliases.get(key)
        if match is not None:
            return f" Did you mean {match!r}?"
    return ""


_SEX_ALIASES = {"m": "male", "man": "male", "f": "female", "w": "female", "woman": "female"}
_AGE_ALIASES = {
    "young": "18-25",
    "middle": "55-65",
    "middle-aged": "55-65",
    "old": ">65",
    "older": ">65",
    "elderly": ">65",
    "65+": ">65",
    ">=65": ">65",
}


def _warn_untested(mass: float, height: float) -> None:
    """Log a warning when the body size is accepted but outside the tested ranges."""
    bmi = mass / height**2
    notes = []
    if not TESTED_MASS_RANGE[0] <= mass <= TESTED_MASS_RANGE[1]:
        notes.append(f"mass {mass:g} kg outside {TESTED_MASS_RANGE} kg")
    if not TESTED_HEIGHT_RANGE[0] <= height <= TESTED_HEIGHT_RANGE[1]:
        notes.append(f"height {height:g} m outside {TESTED_HEIGHT_RANGE} m")
    if not TESTED_BMI_RANGE[0] <= bmi <= TESTED_BMI_RANGE[1]:
        notes.append(f"BMI {bmi:.1f} kg/m² outside {TESTED_BMI_RANGE} kg/m²")
    if notes:
        logger.warning(
            "Subject: %s; the anthropometric and strength scaling is untested there "
            "(results are extrapolated, check them).",
            "; ".join(notes),
        )


@dataclass(frozen=True)
class Subject:
    """A person to be simulated.

    Parameters
    ----------
    mass : float, default 70.0
        Body mass [kg], accepted in [30, 200] (:data:`MASS_RANGE`); tested in [40, 120]
        (:data:`TESTED_MASS_RANGE`, a warning is logged outside).
    height : float, default 1.70
        Stature [m], accepted in [1.20, 2.30] (:data:`HEIGHT_RANGE`); tested in [1.45, 2.00]
        (:data:`TESTED_HEIGHT_RANGE`). A warning is also logged for a body-mass index outside
        [15, 40] kg/m² (:data:`TESTED_BMI_RANGE`).
    sex : {"male", "female"}, default "male"
        Selects the Anderson et al. (2007) strength parameters (exact, lower-case spelling).
    age_group : {"18-25", "55-65", ">65"}, default "18-25"
        Selects the Anderson et al. (2007) strength parameters (exact spelling).
    strength_scale : mapping, optional
        Scale factors [-] of the active torque per (joint, action), e.g.
        ``{("ankle", "plantarflexion"): 1.2}`` or ``{"ankle_plantarflexion": 1.2}``; each in
        [0, 50] (0 = no active torque; a factor, not a percentage); see
        :class:`~topp_human.subject.Strength`. Unlisted entries keep 1.0.
    foot : FootGeometry, optional
        Foot proportions (defaults and valid ranges documented in :class:`FootGeometry`).
    toe_limits : ToeLimits, optional
        Toe-joint torque limits (default: see :class:`~topp_human.subject.strength.ToeLimits`).
    strength_calibration : {"gait", "winter1991", "group", "none"}, default "gait"
        ``"gait"``: Anderson's limits (and the toe's capacities) raised, joint direction by
        direction, by the factors with which the young adults (18-25) of the subject's sex, at
        the subject's size, admit the moments of young adults' normal walking at its angles
        and velocities: Winter 1991's normative ensemble and the Appendix A trial the default
        pattern comes from (its inverse dynamics through the model); the plantarflexors at
        push-off (x2.65 for the default subject) and the toe flexors (x2.88) need it. The same
        factors apply to every age group, so each keeps Anderson's ratios to the young adults
        of its sex (:mod:`topp_human.subject.calibration`). ``"winter1991"``: the same against
        Winter 1991 alone (the previous default: plantarflexors x1.63, the toe as given).
        ``"group"``: each group calibrated against normal walking on its own (it overrides
        Anderson's group differences for the plantarflexors). ``"none"``: Anderson's published
        mean parameters, the reference paper's model. The user's ``strength_scale`` applies on
        top of any.
    prosthesis : ProstheticAnkle or sequence of them, optional
        Prosthetic ankles (:class:`~topp_human.constraints.PassiveAnkle`,
        :class:`~topp_human.constraints.PoweredAnkle`), at most one per side. Each replaces its
        ankle's Anderson limits by its own constraint family, locks that side's toe joint in
        every phase (no toe muscles) and, if it gives ``shank_mass`` or ``foot_mass``, replaces
        those segments' masses (:mod:`topp_human.constraints.prosthesis`). A subject with a
        prosthesis is solved as a stride of two steps by default
        (:mod:`topp_human.solver.stride`).
    body : {"winter", "paper"}, default "winter"
        The trunk's mass model (:data:`~topp_human.subject.anthropometry.TRUNKS`): Winter's
        HAT centre of mass and radius of gyration on the segment they are defined for
        (greater trochanter to glenohumeral joint, 0.288 H: the HAT CoM 0.18 H above the hip),
        or the paper's Table 1 (the same fractions on a 0.47 H trunk: 0.29 H above the hip).
    eccentric : {"plateau", "anderson"}, default "plateau"
        The eccentric (lengthening) branch of Anderson's force-velocity factor
        (:data:`~topp_human.subject.strength.ECCENTRIC_MODELS`): ``"plateau"`` holds it at its
        peak beyond the peak, so that a lengthening muscle keeps at least that torque, as
        measured eccentric torques do; ``"anderson"`` is Anderson's mirrored form, which falls
        to zero beyond the concentric ``omega_max`` (the reference paper's model).

    Raises
    ------
    ConfigError
        On any invalid argument; the message names the field, the bad value and the valid
        range or options. Nothing is clipped.

    Attributes
    ----------
    segments : mapping of str to Segment
        Link name (``trunk``, ``thigh_r``, ``shank_r``, ``foot_r``, ``toe_r`` and the ``_l``
        versions) to its mass [kg], length [m], CoM distance from the proximal joint [m] and
        inertia about the CoM [kg·m²].
    foot : FootDimensions
        Foot geometry in metres (the attribute ``foot_geometry`` keeps the proportions).
    strength : Strength
        Joint strength (Anderson et al. 2007 parameters for sex and age group, scale factors).
    prosthesis : tuple of ProstheticAnkle
        The prosthetic ankles, with their subject defaults filled in (the default stiffness
        per kg of body mass, the torque scale); empty for an intact subject.

    Examples
    --------
    >>> from topp_human import Subject
    >>> s = Subject.default()
    >>> round(s.segments["thigh_r"].length, 4)
    0.4165
    """

    mass: float = 70.0
    height: float = 1.70
    sex: str = "male"
    age_group: str = "18-25"
    strength_scale: tuple | None = None
    foot_geometry: FootGeometry = field(default_factory=FootGeometry)
    toe_limits: ToeLimits | None = None
    strength_calibration: str = "gait"
    prosthesis: tuple = ()
    body: str = "winter"
    eccentric: str = "plateau"
    segments: Mapping[str, Segment] = field(init=False, repr=False, compare=False)
    foot: FootDimensions = field(init=False, repr=False, compare=False)
    strength: Strength = field(init=False, repr=False, compare=False)

    def __init__(
        self,
        mass: float = 70.0,
        height: float = 1.70,
        sex: str = "male",
        age_group: str = "18-25",
        strength_scale: Mapping | None = None,
        foot: FootGeometry | None = None,
        toe_limits: ToeLimits | None = None,
        strength_calibration: str = "gait",
        prosthesis=None,
        body: str = "winter",
        eccentric: str = "plateau",
    ) -> None:
        mass = _check_number("mass", mass, MASS_RANGE, "kg")
        height = _check_number("height", height, HEIGHT_RANGE, "m")
        if not isinstance(sex, str) or sex not in SEXES:
            raise ConfigError(
                f"Subject sex = {sex!r} is not one of {SEXES}; give one of them."
                + _suggest(sex, SEXES, _SEX_ALIASES)
            )
        if not isinstance(age_group, str) or age_group not in AGE_GROUPS:
            raise ConfigError(
                f"Subject age_group = {age_group!r} is not one of {AGE_GROUPS} "
                "(the groups of Anderson et al. 2007); give one of them (a string)."
                + _suggest(age_group, AGE_GROUPS, _AGE_ALIASES)
            )
        if foot is None:
            foot = FootGeometry()
        elif not isinstance(foot, FootGeometry):
            raise ConfigError(
                f"Subject foot = {foot!r} must be a FootGeometry (fractions of the foot length), "
                "e.g. foot=FootGeometry(toe_mass_fraction=0.15)."
            )
        if toe_limits is not None and not isinstance(toe_limits, ToeLimits):
            raise ConfigError(
                f"Subject toe_limits = {toe_limits!r} must be a ToeLimits, e.g. "
                "toe_limits=ToeLimits(flexion=14.2, extension=14.2) [N·m]."
            )
        if not isinstance(strength_calibration, str) or strength_calibration not in CALIBRATIONS:
            raise ConfigError(
                f"Subject strength_calibration = {strength_calibration!r} is not one of "
                f"{CALIBRATIONS}: 'gait' (Anderson's limits raised by the young adults' "
                "factors where normal walking needs more, the default), 'winter1991' (Winter "
                "1991's moments alone, the previous default), 'group' (each group's "
                "own factors) or 'none' (Anderson's published means, the paper's model)."
            )
        if not isinstance(body, str) or body not in BODIES:
            raise ConfigError(
                f"Subject body = {body!r} is not one of {BODIES}: 'winter' (Winter's HAT on "
                "its own segment, the default) or 'paper' (the paper's Table 1 trunk)."
            )
        _warn_untested(mass, height)
        strength = calibrated(
            Strength.for_group(
                sex, age_group, mass, height, scale=strength_scale, toe=toe_limits,
                eccentric=eccentric,
            ),
            strength_calibration,
        )  # fmt: skip
        segments, dims = build_segments(mass, height, foot, body)
        prosthesis = _check_prostheses(prosthesis)
        segments = _prosthetic_segments(segments, prosthesis)
        set_ = object.__setattr__
        set_(self, "mass", mass)
        set_(self, "height", height)
        set_(self, "sex", sex)
        set_(self, "age_group", age_group)
        # Stored as sorted (key, value) pairs so that the subject stays hashable.
        scale_items = (
            None
            if strength_scale is None
            else tuple(sorted(dict(strength_scale).items(), key=repr))
        )
        set_(self, "strength_scale", scale_items)
        set_(self, "foot_geometry", foot)
        set_(self, "toe_limits", strength.toe)
        set_(self, "strength_calibration", strength_calibration)
        set_(self, "body", body)
        set_(self, "eccentric", strength.eccentric)
        set_(self, "segments", segments)
        set_(self, "foot", dims)
        set_(self, "strength", strength)
        set_(self, "prosthesis", tuple(p.for_subject(self) for p in prosthesis))
        set_(self, "_given_prosthesis", prosthesis)  # as given: replace() re-resolves defaults

    @classmethod
    def default(cls) -> Subject:
        """The paper's subject: young (18-25) male, 70 kg, 1.70 m."""
        return cls()

    @property
    def total_mass(self) -> float:
        """Sum of the link masses [kg] (equals ``mass``, unless a prosthesis changes a
        segment's mass)."""
        return sum(seg.mass for seg in self.segments.values())

    @property
    def com_height(self) -> float:
        """Whole-body centre of mass standing upright, as a fraction of the stature [-]
        (:func:`~topp_human.subject.anthropometry.standing_com_height`; the anthropometric
        range is :data:`~topp_human.subject.anthropometry.COM_HEIGHT_RANGE`)."""
        return standing_com_height(self.segments, self.foot) / self.height

    @property
    def prosthetic_joints(self) -> tuple[str, ...]:
        """The joints whose muscles a prosthesis replaces: its ankle and toe, per side."""
        return tuple(j for p in self.prosthesis for j in (p.joint, p.toe))

    def intact(self) -> Subject:
        """The same subject without prostheses (intact segments and ankle limits)."""
        return self if not self.prosthesis else self.replace(prosthesis=None)

    def replace(self, **changes) -> Subject:
        """A copy with some constructor arguments changed."""
        kwargs = dict(
            mass=self.mass,
            height=self.height,
            sex=self.sex,
            age_group=self.age_group,
            strength_scale=None if self.strength_scale is None else dict(self.strength_scale),
            foot=self.foot_geometry,
            toe_limits=self.toe_limits,
            strength_calibration=self.strength_calibration,
            prosthesis=self._given_prosthesis or None,
            body=self.body,
            eccentric=self.eccentric,
        )
        unknown = set(changes) - set(kwargs)
        if unknown:
            raise ConfigError(
                f"Subject.replace got unknown field(s) {sorted(unknown)}; valid: {sorted(kwargs)}."
            )
        kwargs.update(changes)
        return Subject(**kwargs)


def _check_prostheses(prosthesis) -> tuple:
    """The prostheses as a tuple, each a ProstheticAnkle, at most one per side."""
    if prosthesis is None:
        return ()
    items = (prosthesis,) if isinstance(prosthesis, Prosthesis) else prosthesis
    try:
        items = tuple(items)
    except TypeError:
        items = (items,)
    for item in items:
        if not isinstance(item, Prosthesis):
            raise ConfigError(
                f"Subject prosthesis = {item!r} is not a prosthetic ankle; give a PassiveAnkle or "
                "a PoweredAnkle (topp_human.constraints), e.g. prosthesis=PassiveAnkle('r'), or a "
                "list of them (one per side)."
            )
    sides = [p.side for p in items]
    twice = sorted({s for s in sides if sides.count(s) > 1})
    if twice:
        raise ConfigError(
            f"Subject prosthesis: {len(sides)} prostheses given for the ankle(s) "
            f"{[f'ankle_{s}' for s in twice]}; each ankle ({', '.join(PROSTHESIS_SIDES)}) takes "
            "at most one prosthesis. Remove the duplicate."
        )
    return items


def _prosthetic_segments(segments, prostheses):
    """The segments with each prosthesis' shank and foot masses (inertia scaled with the mass,
    centres of mass kept; the foot mass shared between foot and toe links as the intact
    foot's)."""
    if not prostheses:
        return segments
    out = dict(segments)
    for p in prostheses:
        if p.shank_mass is not None:
            seg = out[f"shank_{p.side}"]
            r = p.shank_mass / seg.mass
            out[f"shank_{p.side}"] = replace(seg, mass=p.shank_mass, inertia=seg.inertia * r)
        if p.foot_mass is not None:
            foot, toe = out[f"foot_{p.side}"], out[f"toe_{p.side}"]
            r = p.foot_mass / (foot.mass + toe.mass)
            for name, seg in ((f"foot_{p.side}", foot), (f"toe_{p.side}", toe)):
                out[name] = replace(seg, mass=seg.mass * r, inertia=seg.inertia * r)
    return MappingProxyType(out)
