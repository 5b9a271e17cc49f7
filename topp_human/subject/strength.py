"""Joint strength of one subject: :class:`Strength`, the torque limits of Anderson et al. (2007).

A :class:`Strength` is a subject's body size, strength group and scale factors, Anderson's
parameters for that group (:mod:`topp_human.subject.anderson`: Table 3, the angle and velocity
factors, their clamping and derivatives, the sign conventions), the toe's limits
(:class:`~topp_human.subject.toe.ToeLimits`, :mod:`topp_human.subject.toe`) and a calibration.
:meth:`Strength.limits` returns ``tau_min`` and ``tau_max`` of a joint at its angle and velocity;
:func:`isometric_constant_limits` the constant comparison box.

The names of :mod:`~topp_human.subject.anderson` and :mod:`~topp_human.subject.toe` stay
importable from here (``from topp_human.subject.strength import ToeLimits``).
"""

from __future__ import annotations

import math
from collections.abc import Iterable, Mapping
from dataclasses import dataclass, field, replace
from functools import cached_property
from types import MappingProxyType

import numpy as np

from ..errors import ConfigError
from .anderson import (
    ACTION_KEYS,
    ACTIONS,
    AGE_GROUPS,
    ECCENTRIC_MODELS,
    EXTENSION_ACTION,
    FLEXION_ACTION,
    GRAVITY_ANDERSON,
    JOINTS,
    SEXES,
    STATISTICS,
    AndersonParameters,
    StackedParameters,
    anderson_group,
    anderson_table,
    check_group,
    check_usable,
)
from .toe import DEFAULT_TOE_CAPACITY, DEFAULT_TOE_STIFFNESS, TOE_ACTION_KEYS, TOE_JOINT, ToeLimits

__all__ = [
    "ACTIONS",
    "ACTION_KEYS",
    "AGE_GROUPS",
    "DEFAULT_TOE_CAPACITY",
    "DEFAULT_TOE_STIFFNESS",
    "ECCENTRIC_MODELS",
    "EXTENSION_ACTION",
    "FLEXION_ACTION",
    "GRAVITY_ANDERSON",
    "JOINTS",
    "LIMIT_JOINTS",
    "SEXES",
    "STATISTICS",
    "TOE_JOINT",
    "TOE_ACTION_KEYS",
    "AndersonParameters",
    "StackedParameters",
    "Strength",
    "ToeLimits",
    "anderson_group",
    "anderson_table",
    "isometric_constant_limits",
]

#: Joints accepted by :meth:`Strength.limits`.
LIMIT_JOINTS = (*JOINTS, TOE_JOINT)


# --------------------------------------------------------------------------------------------
# Strength of one subject
# --------------------------------------------------------------------------------------------


def _parse_scale_key(key) -> tuple[str, str]:
    valid = ", ".join(f"({j!r}, {a!r}) or '{j}_{a}'" for j, a in ACTION_KEYS)
    joint = candidate = None
    if isinstance(key, str):
        joint, sep, action = key.partition("_")
        candidate = (joint, action) if sep else None
    elif isinstance(key, tuple) and key:
        joint = key[0]
        candidate = key if len(key) == 2 else None
    if candidate not in ACTION_KEYS:
        toe = (
            f" The toe ({TOE_JOINT!r}, MTP) joint has no Anderson data and no scale: give its "
            "limits with Subject(toe_limits=ToeLimits(flexion, extension, per_kg=True)) "
            "[N·m/kg] (from topp_human.subject.toe import ToeLimits)."
            if joint in (TOE_JOINT, "mtp")
            else ""
        )
        raise ConfigError(f"Strength scale key {key!r} is unknown; valid keys: {valid}.{toe}")
    return candidate


#: Largest accepted strength scale factor [-]: no one is 50 times as strong as Anderson's mean;
#: a larger value is almost surely a percentage (100 meaning 1.0).
MAX_SCALE = 50.0


def _parse_scale_value(key, value) -> float:
    if isinstance(value, bool) or not isinstance(value, (int, float, np.integer, np.floating)):
        raise ConfigError(
            f"Strength scale[{key!r}] = {value!r} is not a number; give a factor in "
            f"[0, {MAX_SCALE:g}] (1 = the subject's limits: Anderson's means as calibrated)."
        )
    value = float(value)
    if not math.isfinite(value) or not 0.0 <= value <= MAX_SCALE:
        hint = (
            f" (a factor, not a percentage: {value:g} % would be {value / 100:g})"
            if math.isfinite(value) and value > MAX_SCALE
            else ""
        )
        raise ConfigError(
            f"Strength scale[{key!r}] = {value} must be finite and >= 0 and <= {MAX_SCALE:g} "
            f"(valid range [0, {MAX_SCALE:g}]){hint}; it multiplies the active torque of that "
            "joint and direction (1 = Anderson's means as calibrated, 0 = no active torque)."
        )
    return value


def _parse_calibration(calibration) -> dict[tuple[str, str], float]:
    """A calibration mapping: the Anderson rows' factors (as :func:`_parse_scale`) and the
    toe's (:data:`TOE_ACTION_KEYS`, default 1.0)."""
    if calibration is None:
        return _parse_scale(None) | dict.fromkeys(TOE_ACTION_KEYS, 1.0)
    if not isinstance(calibration, Mapping):
        raise ConfigError(
            f"Strength calibration = {calibration!r} must be a mapping of (joint, action) to a "
            "factor."
        )
    toe = dict.fromkeys(TOE_ACTION_KEYS, 1.0)
    rows = {}
    for k, v in calibration.items():
        key = tuple(k.split("_", 1)) if isinstance(k, str) else k
        if key in TOE_ACTION_KEYS:
            toe[key] = _parse_scale_value(k, v)
        else:
            rows[k] = v
    return _parse_scale(rows) | toe


def _parse_scale(scale) -> dict[tuple[str, str], float]:
    """Normalise a user scale mapping (keys (joint, action) or 'joint_action') to all six keys."""
    out = dict.fromkeys(ACTION_KEYS, 1.0)
    if scale is None:
        return out
    items = scale.items() if isinstance(scale, Mapping) else scale
    try:
        items = list(items)
        pairs = [(k, v) for k, v in items]
    except (TypeError, ValueError):
        raise ConfigError(
            f"Strength scale = {scale!r} must be a mapping of (joint, action) to a factor."
        ) from None
    seen: dict[tuple[str, str], object] = {}
    for k, v in pairs:
        parsed = _parse_scale_key(k)
        if parsed in seen:
            raise ConfigError(f"Strength scale gives {parsed} twice ({seen[parsed]!r} and {k!r}).")
        seen[parsed] = k
        out[parsed] = _parse_scale_value(k, v)
    return out


def _check_body(name: str, value, unit: str, upper: float) -> float:
    if isinstance(value, bool) or not isinstance(value, (int, float, np.integer, np.floating)):
        raise ConfigError(f"Strength {name} = {value!r} is not a number; give it in {unit}.")
    value = float(value)
    if not math.isfinite(value) or value <= 0.0:
        raise ConfigError(f"Strength {name} = {value} must be finite and > 0 {unit}.")
    if value > upper:
        raise ConfigError(
            f"Strength {name} = {value} {unit} is implausible (> {upper} {unit}); "
            f"give it in {unit}."
        )
    return value


def _check_joint(joint, allowed: Iterable[str]) -> str:
    allowed = tuple(allowed)
    if joint not in allowed:
        raise ConfigError(f"joint = {joint!r} is not one of {allowed}.")
    return joint


def _as_float_array(name: str, value) -> np.ndarray:
    try:
        arr = np.asarray(value, dtype=float)
    except (TypeError, ValueError):
        raise ConfigError(f"{name} = {value!r} is not numeric.") from None
    if not np.all(np.isfinite(arr)):
        raise ConfigError(f"{name} contains non-finite values (NaN or inf).")
    return arr


def _derivative_arguments(theta, thetadot, side):
    """The checked arrays of a one-sided derivative's arguments and their broadcast shape."""
    th = _as_float_array("theta", theta)
    thd = _as_float_array("thetadot", thetadot)
    sd = _as_float_array("side", side)
    if np.any(sd == 0.0):
        raise ConfigError("side must be +1 or -1 (the sign of the one-sided derivative), not 0.")
    return th, thd, sd, np.broadcast_shapes(th.shape, thd.shape, sd.shape)


@dataclass(frozen=True)
class Strength:
    """Joint strength of one subject: Anderson et al. (2007) limits for hip, knee, ankle, and toe.

    Build it with :meth:`for_group`. All torques are in N·m, angles in rad, velocities in rad/s, in
    the anatomical convention of the module docstring (flexion / dorsiflexion positive).

    Parameters
    ----------
    mass : float
        Body mass [kg].
    height : float
        Stature [m].
    sex : {"male", "female"}
    age_group : {"18-25", "55-65", ">65"}
    parameters : mapping of (joint, action) to AndersonParameters
        Mean Table 3 rows, keys :data:`ACTION_KEYS`.
    std : mapping of (joint, action) to AndersonParameters
        Standard-deviation rows, same keys (informative; not used in the limits).
    scale : mapping, optional
        Factor per (joint, action) multiplying the **active** torque of that joint and direction
        (passive torque unchanged); keys ``(joint, action)`` tuples or ``"joint_action"`` strings
        such as ``"ankle_plantarflexion"``. Missing keys default to 1.0. Each factor must be in
        [0, 50] (:data:`MAX_SCALE`).
    toe : ToeLimits, optional
        Limits of the toe joint (default :class:`ToeLimits` ``()``).
    calibration : mapping, optional
        Factor per (joint, action) on the active torque, applied with ``scale`` (their product
        multiplies Anderson's C1): the gait calibration of
        :func:`~topp_human.subject.calibration.gait_calibration`
        (:func:`~topp_human.subject.calibration.calibrated`); the keys
        :data:`TOE_ACTION_KEYS` multiply the toe's active capacities (:meth:`ToeLimits.bounds`).
        Missing keys default to 1.0.
    eccentric : {"plateau", "anderson"}, default "plateau"
        Eccentric branch of the velocity factor (:data:`ECCENTRIC_MODELS`; module docstring,
        "Eccentric plateau"), set on every row of ``parameters``.

    Raises
    ------
    ConfigError
        On an invalid sex, age group, body size, scale key or value, or parameter row.

    Examples
    --------
    >>> s = Strength.for_group("male", "18-25", mass=75.0, height=1.75)
    >>> round(s.peak_isometric("hip", "extension"), 1)
    207.3
    >>> lo, hi = s.limits("knee", 0.5, 2.0)    # tau_min, tau_max [N·m]
    >>> s2 = s.with_scale(ankle_plantarflexion=1.2)
    """

    mass: float
    height: float
    sex: str
    age_group: str
    parameters: Mapping[tuple[str, str], AndersonParameters] = field(repr=False, hash=False)
    std: Mapping[tuple[str, str], AndersonParameters] = field(repr=False, hash=False)
    scale: Mapping[tuple[str, str], float] | None = field(default=None, hash=False)
    toe: ToeLimits = field(default_factory=ToeLimits)
    calibration: Mapping[tuple[str, str], float] | None = field(default=None, hash=False)
    eccentric: str = "plateau"

    def __post_init__(self) -> None:
        set_ = object.__setattr__
        set_(self, "mass", _check_body("mass", self.mass, "kg", 500.0))
        set_(self, "height", _check_body("height", self.height, "m", 3.0))
        check_group(self.sex, self.age_group)
        for name in ("parameters", "std"):
            table = getattr(self, name)
            if not isinstance(table, Mapping) or set(table) != set(ACTION_KEYS):
                raise ConfigError(
                    f"Strength {name} must map exactly the keys {ACTION_KEYS} to "
                    "AndersonParameters."
                )
            for key, row in table.items():
                if not isinstance(row, AndersonParameters) or row.key != key:
                    raise ConfigError(f"Strength {name}[{key!r}] = {row!r} is not the row {key}.")
            set_(self, name, MappingProxyType({k: table[k] for k in ACTION_KEYS}))
        if not isinstance(self.eccentric, str) or self.eccentric not in ECCENTRIC_MODELS:
            raise ConfigError(
                f"Strength eccentric = {self.eccentric!r} is not one of {ECCENTRIC_MODELS}: "
                "'plateau' (the eccentric factor held at its peak beyond it, the default) or "
                "'anderson' (Anderson's mirrored form, which falls to 0 at fast lengthening)."
            )
        set_(
            self,
            "parameters",
            MappingProxyType(
                {
                    k: r if r.eccentric == self.eccentric else replace(r, eccentric=self.eccentric)
                    for k, r in self.parameters.items()
                }
            ),
        )
        for row in self.parameters.values():
            check_usable(row)
        set_(self, "scale", MappingProxyType(_parse_scale(self.scale)))
        set_(self, "calibration", MappingProxyType(_parse_calibration(self.calibration)))
        if not isinstance(self.toe, ToeLimits):
            raise ConfigError(f"Strength toe = {self.toe!r} must be a ToeLimits.")

    # ---- construction -------------------------------------------------------------------

    @classmethod
    def for_group(
        cls,
        sex: str,
        age_group: str,
        mass: float,
        height: float,
        scale: Mapping | None = None,
        toe: ToeLimits | None = None,
        calibration: Mapping | None = None,
        eccentric: str = "plateau",
    ) -> Strength:
        """Strength of a subject of the given group and size, with Table 3 mean parameters.

        Parameters
        ----------
        sex : {"male", "female"}
        age_group : {"18-25", "55-65", ">65"}
        mass : float
            Body mass [kg].
        height : float
            Stature [m].
        scale : mapping, optional
            Active-torque scale factors, see the class docstring. Default 1.0 for all six.
        toe : ToeLimits, optional
            Toe-joint limits; default ``ToeLimits()``.
        calibration : mapping, optional
            Explicit factors per (joint, action) on the active torque (class docstring);
            None: Anderson's published means. The named calibrations (``"gait"``,
            ``"group"``) are :func:`~topp_human.subject.calibration.calibrated`.
        eccentric : {"plateau", "anderson"}, default "plateau"
            Eccentric branch of the velocity factor (class docstring).

        Returns
        -------
        Strength

        Raises
        ------
        ConfigError
            On an invalid group, size, scale or calibration.
        """
        check_group(sex, age_group)
        strength = cls(
            mass=mass,
            height=height,
            sex=sex,
            age_group=age_group,
            parameters=anderson_group(sex, age_group, "mean"),
            std=anderson_group(sex, age_group, "std"),
            scale=scale,
            toe=ToeLimits() if toe is None else toe,
            eccentric=eccentric,
        )
        if calibration is None:
            return strength
        if isinstance(calibration, str):
            raise ConfigError(
                f"Strength.for_group(calibration={calibration!r}) takes explicit factors; for a "
                "named calibration use topp_human.subject.calibration.calibrated(strength, "
                f"{calibration!r}) or Subject(strength_calibration={calibration!r})."
            )
        return replace(strength, calibration=calibration)

    def with_scale(self, scale: Mapping | None = None, /, **factors: float) -> Strength:
        """A copy with some scale factors **set** to new values (others kept).

        Parameters
        ----------
        scale : mapping, optional
            ``{(joint, action) or "joint_action": factor}``.
        **factors : float
            Keyword form, e.g. ``with_scale(ankle_plantarflexion=1.2, hip_flexion=0.8)``.

        Returns
        -------
        Strength
        """
        new = dict(self.scale)
        new.update(_parse_scale_partial(scale))
        new.update(_parse_scale_partial(factors))
        return replace(self, scale=new)

    def scaled(self, factor: float, actions: Iterable | None = None) -> Strength:
        """A copy with the scale factors of ``actions`` (default: all six) **multiplied** by
        ``factor``.

        Parameters
        ----------
        factor : float
            Multiplier, finite and >= 0.
        actions : iterable of (joint, action) or "joint_action", optional
            Which directions to scale; default all of :data:`ACTION_KEYS`.

        Returns
        -------
        Strength
        """
        factor = _parse_scale_value("factor", factor)
        keys = ACTION_KEYS if actions is None else [_parse_scale_key(k) for k in actions]
        new = dict(self.scale)
        for key in keys:
            new[key] = new[key] * factor
        return replace(self, scale=new)

    def with_toe(self, toe: ToeLimits) -> Strength:
        """A copy with other toe-joint limits."""
        return replace(self, toe=toe)

    # ---- scalar properties ----------------------------------------------------------------

    @property
    def torque_unit(self) -> float:
        """Normalisation ``m g h`` of Anderson's C1, with g = :data:`GRAVITY_ANDERSON` [N·m]."""
        return self.mass * GRAVITY_ANDERSON * self.height

    def peak_isometric(self, joint: str, action: str) -> float:
        """Peak active isometric torque ``scale * calibration * C1 * m g h`` [N·m] of one joint
        direction.

        This is the maximum over theta of the active isometric torque (passive excluded).

        Parameters
        ----------
        joint : {"hip", "knee", "ankle"}
        action : str
            One of ``ACTIONS[joint]``.

        Returns
        -------
        float
            Non-negative magnitude [N·m].
        """
        key = self._key(joint, action)
        factor = self.scale[key] * self.calibration[key]
        return factor * self.parameters[key].C1 * self.torque_unit

    # ---- vectorised evaluation ------------------------------------------------------------

    def _key(self, joint, action) -> tuple[str, str]:
        _check_joint(joint, JOINTS)
        if action not in ACTIONS[joint]:
            raise ConfigError(
                f"action = {action!r} is not one of {ACTIONS[joint]} for the {joint}."
            )
        return (joint, action)

    def passive_torque(self, joint: str, theta):
        """Passive joint torque P(theta), flexion / dorsiflexion positive.

        Parameters
        ----------
        joint : {"hip", "knee", "ankle"}
        theta : array_like, shape (...)
            Anatomical joint angle [rad].

        Returns
        -------
        ndarray, shape (...)
            Passive torque [N·m] (the flexor row's Eq. 13).
        """
        _check_joint(joint, JOINTS)
        th = _as_float_array("theta", theta)
        return self.parameters[(joint, FLEXION_ACTION[joint])].passive(th)

    def active_torque(self, joint: str, action: str, theta, omega):
        """Scaled, clamped active torque ``scale * C1 m g h * cos+ * f(omega)`` of one row.

        Parameters
        ----------
        joint : {"hip", "knee", "ankle"}
        action : str
            One of ``ACTIONS[joint]``.
        theta : array_like, shape (...)
            Anatomical joint angle [rad].
        omega : array_like, broadcastable with ``theta``
            Velocity of that muscle group [rad/s], positive = concentric (for the flexor row
            ``+thetadot``, for the extensor row ``-thetadot``).

        Returns
        -------
        ndarray, broadcast shape
            Non-negative torque magnitude [N·m] in the direction of ``action``.
        """
        key = self._key(joint, action)
        th = _as_float_array("theta", theta)
        om = _as_float_array("omega", omega)
        row = self.parameters[key]
        return self.peak_isometric(*key) * row.angle_factor(th) * row.velocity_factor(om)

    def limits(self, joint: str, theta, thetadot):
        """Torque limits ``(tau_min, tau_max)`` at given joint angles and velocities.

        Parameters
        ----------
        joint : {"hip", "knee", "ankle", "toe"}
        theta : array_like, shape (...)
            Anatomical joint angle [rad] (flexion / dorsiflexion +).
        thetadot : array_like, broadcastable with ``theta``
            Anatomical joint angular velocity [rad/s].

        Returns
        -------
        tau_min, tau_max : ndarray, broadcast shape
            Torque limits [N·m], flexion / dorsiflexion positive, ``tau_min <= tau_max``.
            ``tau_max = P + s_flex A_flex(theta, +thetadot)``,
            ``tau_min = P - s_ext A_ext(theta, -thetadot)``; for the toe, the constants of
            :attr:`toe` broadcast to the shape.

        Raises
        ------
        ConfigError
            On an unknown joint or non-finite input.
        """
        _check_joint(joint, LIMIT_JOINTS)
        th = _as_float_array("theta", theta)
        thd = _as_float_array("thetadot", thetadot)
        shape = np.broadcast_shapes(th.shape, thd.shape)
        if joint == TOE_JOINT:
            lo, hi = self.toe.bounds(self)
            passive = np.broadcast_to(self.toe.passive(th), shape)
            return passive + lo, passive + hi
        flex = self.parameters[(joint, FLEXION_ACTION[joint])]
        ext = self.parameters[(joint, EXTENSION_ACTION[joint])]
        passive = flex.passive(th)
        a_flex = (
            self.peak_isometric(joint, flex.action)
            * flex.angle_factor(th)
            * flex.velocity_factor(thd)
        )
        a_ext = (
            self.peak_isometric(joint, ext.action)
            * ext.angle_factor(th)
            * ext.velocity_factor(-thd)
        )
        tau_min = np.broadcast_to(passive - a_ext, shape).copy()
        tau_max = np.broadcast_to(passive + a_flex, shape).copy()
        return tau_min, tau_max

    def limit_derivatives(self, joint: str, theta, thetadot, side=1.0):
        """Analytic derivatives ``(d tau_min / d thetadot, d tau_max / d thetadot)``.

        Parameters
        ----------
        joint : {"hip", "knee", "ankle", "toe"}
        theta : array_like, shape (...)
            Anatomical joint angle [rad].
        thetadot : array_like, broadcastable with ``theta``
            Anatomical joint angular velocity [rad/s].
        side : array_like, broadcastable, default +1
            Which one-sided derivative to return where ``thetadot == 0`` exactly (the limits have a
            kink there): ``+1`` the right derivative (``thetadot -> 0+``: flexors concentric,
            extensors eccentric), ``-1`` the left one. Ignored where ``thetadot != 0``. For a
            path ``thetadot = theta'(s) sqrt(x)`` pass ``side = sign(theta'(s))``.

        Returns
        -------
        dtau_min, dtau_max : ndarray, broadcast shape
            Derivatives [N·m·s/rad]. Zero where the active part is clamped (outside the cosine
            lobe, beyond ``omega_max``, exactly at those boundaries) and for the toe.
        """
        _check_joint(joint, LIMIT_JOINTS)
        th, thd, sd, shape = _derivative_arguments(theta, thetadot, side)
        if joint == TOE_JOINT:
            return np.zeros(shape), np.zeros(shape)
        flex = self.parameters[(joint, FLEXION_ACTION[joint])]
        ext = self.parameters[(joint, EXTENSION_ACTION[joint])]
        # tau_max = P + K_f cos_f(theta) f_f(+thetadot): d/dthetadot = K_f cos_f f_f'(+thetadot).
        d_max = (
            self.peak_isometric(joint, flex.action)
            * flex.angle_factor(th)
            * flex.velocity_factor_derivative(thd, side=sd)
        )
        # tau_min = P - K_e cos_e(theta) f_e(-thetadot): d/dthetadot = +K_e cos_e f_e'(-thetadot);
        # the side of thetadot maps to the opposite side of omega = -thetadot.
        d_min = (
            self.peak_isometric(joint, ext.action)
            * ext.angle_factor(th)
            * ext.velocity_factor_derivative(-thd, side=-sd)
        )
        return np.broadcast_to(d_min, shape).copy(), np.broadcast_to(d_max, shape).copy()

    def stacked(self, joints) -> tuple[StackedParameters, StackedParameters, np.ndarray, ...]:
        """The flexor and extensor rows of several joints stacked, with their peak torques.

        Parameters
        ----------
        joints : sequence of {"hip", "knee", "ankle"}, length J
            Repeats allowed (the right and left hip, ...).

        Returns
        -------
        flex, ext : StackedParameters
            The flexion / dorsiflexion and the extension / plantarflexion rows, in the order
            of ``joints``.
        k_flex, k_ext : ndarray, shape (J,)
            Their :meth:`peak_isometric` torques [N·m] (scale and calibration included).
        """
        joints = tuple(joints)
        cached = self._stacks.get(joints)
        if cached is not None:
            return cached
        joints = tuple(_check_joint(j, JOINTS) for j in joints)
        flex = StackedParameters.of([self.parameters[(j, FLEXION_ACTION[j])] for j in joints])
        ext = StackedParameters.of([self.parameters[(j, EXTENSION_ACTION[j])] for j in joints])
        k_flex = np.array([self.peak_isometric(j, FLEXION_ACTION[j]) for j in joints])
        k_ext = np.array([self.peak_isometric(j, EXTENSION_ACTION[j]) for j in joints])
        for arr in (k_flex, k_ext):
            arr.setflags(write=False)
        self._stacks[joints] = (flex, ext, k_flex, k_ext)
        return flex, ext, k_flex, k_ext

    @cached_property
    def _stacks(self) -> dict:
        """:meth:`stacked`'s results by joints (the instance is frozen: computed once each)."""
        return {}

    def limits_of(self, joints, theta, thetadot):
        """:meth:`limits` of several joints at once (hip, knee, ankle; no toe).

        Parameters
        ----------
        joints : sequence of {"hip", "knee", "ankle"}, length J
        theta : array_like, shape (..., J)
            Anatomical joint angles [rad], column j for ``joints[j]``.
        thetadot : array_like, broadcastable with ``theta``
            Anatomical joint velocities [rad/s].

        Returns
        -------
        tau_min, tau_max : ndarray, broadcast shape
            The values of :meth:`limits` joint by joint, bit for bit [N·m].
        """
        th = _as_float_array("theta", theta)
        thd = _as_float_array("thetadot", thetadot)
        shape = np.broadcast_shapes(th.shape, thd.shape)
        flex, ext, k_flex, k_ext = self.stacked(joints)
        passive = flex.passive(th)
        a_flex = k_flex * flex.angle_factor(th) * flex.velocity_factor(thd)
        a_ext = k_ext * ext.angle_factor(th) * ext.velocity_factor(-thd)
        tau_min = np.broadcast_to(passive - a_ext, shape).copy()
        tau_max = np.broadcast_to(passive + a_flex, shape).copy()
        return tau_min, tau_max

    def limit_derivatives_of(self, joints, theta, thetadot, side=1.0):
        """:meth:`limit_derivatives` of several joints at once (hip, knee, ankle; no toe).

        Parameters
        ----------
        joints : sequence of {"hip", "knee", "ankle"}, length J
        theta : array_like, shape (..., J)
            Anatomical joint angles [rad], column j for ``joints[j]``.
        thetadot, side : array_like, broadcastable with ``theta``
            Joint velocities [rad/s] and the one-sided choice at 0, as in
            :meth:`limit_derivatives`.

        Returns
        -------
        dtau_min, dtau_max : ndarray, broadcast shape
            The values of :meth:`limit_derivatives` joint by joint, bit for bit [N·m·s/rad].
        """
        th, thd, sd, shape = _derivative_arguments(theta, thetadot, side)
        flex, ext, k_flex, k_ext = self.stacked(joints)
        d_max = k_flex * flex.angle_factor(th) * flex.velocity_factor_derivative(thd, side=sd)
        d_min = k_ext * ext.angle_factor(th) * ext.velocity_factor_derivative(-thd, side=-sd)
        return np.broadcast_to(d_min, shape).copy(), np.broadcast_to(d_max, shape).copy()

    def limit_range(self, joint: str, theta, thetadot_lo, thetadot_hi):
        """Exact ranges of both limits over an interval of joint velocity, at each angle.

        The velocity factor's extremes come from
        :meth:`AndersonParameters.velocity_factor_range` (no sampling), so the outer ends bound
        the limits over the whole interval: they define envelopes that contain Anderson's
        admissible set (relaxations), and the inner ends define constant limits that lie inside
        it (restrictions).

        Parameters
        ----------
        joint : {"hip", "knee", "ankle", "toe"}
        theta : array_like, shape (...)
            Anatomical joint angle [rad].
        thetadot_lo, thetadot_hi : array_like, broadcastable with ``theta``
            Ends of the joint-velocity interval [rad/s], ``thetadot_lo <= thetadot_hi``;
            infinite ends allowed.

        Returns
        -------
        tau_min_lo, tau_min_hi, tau_max_lo, tau_max_hi : ndarray, broadcast shape
            ``tau_min`` ranges over ``[tau_min_lo, tau_min_hi]`` and ``tau_max`` over
            ``[tau_max_lo, tau_max_hi]`` [N·m] (``-inf`` / ``+inf`` where the eccentric factor
            is unbounded over the interval). For ``"toe"`` the toe limits at theta (its box
            and its passive spring; no velocity dependence).
        """
        _check_joint(joint, LIMIT_JOINTS)
        th = _as_float_array("theta", theta)
        lo = np.asarray(thetadot_lo, dtype=float)
        hi = np.asarray(thetadot_hi, dtype=float)
        if np.any(np.isnan(lo)) or np.any(np.isnan(hi)) or np.any(lo > hi):
            raise ConfigError("limit_range needs thetadot_lo <= thetadot_hi (not NaN).")
        shape = np.broadcast_shapes(th.shape, lo.shape, hi.shape)
        if joint == TOE_JOINT:  # no velocity dependence: the passive spring and the box
            t_lo, t_hi = self.toe.bounds(self)
            p = np.broadcast_to(self.toe.passive(th), shape)
            return p + t_lo, p + t_lo, p + t_hi, p + t_hi
        flex = self.parameters[(joint, FLEXION_ACTION[joint])]
        ext = self.parameters[(joint, EXTENSION_ACTION[joint])]
        passive = flex.passive(th)
        k_flex = self.peak_isometric(joint, flex.action) * flex.angle_factor(th)
        k_ext = self.peak_isometric(joint, ext.action) * ext.angle_factor(th)
        f_lo, f_hi = flex.velocity_factor_range(lo, hi)  # omega = +thetadot
        e_lo, e_hi = ext.velocity_factor_range(-hi, -lo)  # omega = -thetadot

        def times(k, f):  # k f with 0 * inf = 0 (no active torque outside the cosine lobe)
            return np.where(k > 0.0, k * np.where(k > 0.0, f, 0.0), 0.0)

        out = (
            passive - times(k_ext, e_hi),
            passive - times(k_ext, e_lo),
            passive + times(k_flex, f_lo),
            passive + times(k_flex, f_hi),
        )
        return tuple(np.broadcast_to(v, shape).copy() for v in out)

    def isometric_limits(self, joint: str, theta):
        """Static limits ``limits(joint, theta, 0)``: angle-dependent, velocity-independent.

        Parameters
        ----------
        joint : {"hip", "knee", "ankle", "toe"}
        theta : array_like, shape (...)
            Anatomical joint angle [rad].

        Returns
        -------
        tau_min, tau_max : ndarray, shape (...)
            Torque limits [N·m] (passive included), flexion / dorsiflexion positive.
        """
        return self.limits(joint, theta, 0.0)


def _parse_scale_partial(scale) -> dict[tuple[str, str], float]:
    """Parse only the given entries of a scale mapping (no defaults added)."""
    if scale is None:
        return {}
    if not isinstance(scale, Mapping):
        raise ConfigError(
            f"Strength scale = {scale!r} must be a mapping of (joint, action) to a factor."
        )
    full = _parse_scale(scale)
    given = {_parse_scale_key(k) for k in scale}
    return {k: full[k] for k in given}


# --------------------------------------------------------------------------------------------
# Constant (isometric) comparison model
# --------------------------------------------------------------------------------------------


def isometric_constant_limits(strength: Strength) -> dict[str, tuple[float, float]]:
    """Angle- and velocity-independent limits for the paper's constant-torque comparison case.

    The paper compares with "a constant joint torque limit, from non-angle specific isometric torque
    data" (its ref. [18], not available here). This function defines that case from the same
    Anderson parameters, so that the comparison isolates the angle and velocity dependence:

    * hip, knee, ankle: ``tau_max = +scale_flex * C1_flex m g h`` and
      ``tau_min = -scale_ext * C1_ext m g h``, i.e. the **peak active isometric torque** of each
      direction (the maximum over theta of the active isometric curve, at ``theta = C3``), passive
      torque excluded (it is not a capacity and is not constant);
    * toe: the constants of ``strength.toe``.

    The box is the static peak capacity, not an envelope of the Anderson limits: those add the
    passive torque, and their eccentric factor exceeds 1 for most rows at moderate lengthening
    speeds, so at some angles and velocities they reach beyond the box.

    Parameters
    ----------
    strength : Strength

    Returns
    -------
    dict of str to (float, float)
        ``{"hip": (tau_min, tau_max), "knee": ..., "ankle": ..., "toe": ...}`` [N·m], anatomical
        convention.
    """
    if not isinstance(strength, Strength):
        raise ConfigError(f"isometric_constant_limits needs a Strength, got {strength!r}.")
    out = {
        joint: (
            -strength.peak_isometric(joint, EXTENSION_ACTION[joint]),
            strength.peak_isometric(joint, FLEXION_ACTION[joint]),
        )
        for joint in JOINTS
    }
    out[TOE_JOINT] = strength.toe.bounds(strength)
    return out
