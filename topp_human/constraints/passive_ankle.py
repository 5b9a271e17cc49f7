"""A passive prosthetic ankle (spring and damper): ``tau = -k (theta - theta_0) - c theta_dot``.

The ankle torque is fixed by the state: at a path point with ankle angle ``theta(s)`` and
``theta_dot = theta'(s) ṡ``, ``tau = A - B sqrt(x)`` with ``A = -k (theta - theta_0)``,
``B = c theta'(s)`` and x = ṡ². That is an equality, written as two rows a band of
:data:`~topp_human.constraints.prosthesis.LAW_BAND` apart.

* Without damping (c = 0) the rows are linear in the unknowns and exact: no velocity
  dependence, no fixed point.
* With damping, ``sqrt(x)`` makes the law convex in x where ``B > 0`` and concave where
  ``B < 0``. An equality on a curve has no linear restriction (every line leaves the curve
  except where it touches it), so the law goes through the velocity linearisation of the
  solver as Anderson's limits do, without their inner guarantee: a tangent at the reference (an
  array ``x_ref``, or the anchor of an inner :class:`~topp_human.constraints.base.SpeedWindow`),
  a chord through the static law for a :class:`~topp_human.constraints.base.Secant`. The
  velocity fixed point's climb converges to a step whose own tangents it is, where the rows
  are exact, and the law is re-checked there (:attr:`inner_is_restriction` is False). An
  outer window gives the convex hull of the curve over the window (the chord on one side, the
  curve's extreme value on the other), a relaxation, so that a proof of infeasibility stays a
  proof.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..errors import ConfigError
from ..schema import number
from .base import Secant, SpeedWindow, bound_rows, check_number, register_family
from .prosthesis import COMMON_SCHEMA, LAW_BAND, ProstheticAnkle

__all__ = ["PassiveAnkle", "DEFAULT_STIFFNESS_PER_KG", "PASSIVE_SCHEMA", "STIFFNESS_RANGE"]

#: Default stiffness per body mass [N·m/rad/kg]: the intact ankle's quasi-stiffness in
#: controlled dorsiflexion (derived from three gait data sets, range 3.5-6.5); provenance in
#: ``topp_human/data/PROVENANCE_prosthesis.md``.
DEFAULT_STIFFNESS_PER_KG = 4.5
#: Accepted stiffness [N·m/rad] (0: no spring).
STIFFNESS_RANGE = (0.0, 1.0e5)
#: Accepted neutral angle [rad] (±57°).
NEUTRAL_RANGE = (-1.0, 1.0)
#: Accepted damping [N·m·s/rad].
DAMPING_RANGE = (0.0, 1.0e3)

#: The parameters of a ``[[subject.prosthesis]]`` table with ``type = "passive"``.
PASSIVE_SCHEMA = {
    **COMMON_SCHEMA,
    "stiffness": number("N*m/rad", "spring stiffness", *STIFFNESS_RANGE),
    "stiffness_per_kg": number("N*m/rad/kg", "spring stiffness per body mass", 0.0, 1e3),
    "neutral": number("rad", "angle of zero spring torque", *NEUTRAL_RANGE),
    "damping": number("N*m*s/rad", "damping", *DAMPING_RANGE),
}


def _from_table(args: dict, mass: float):
    """A PassiveAnkle from its table's parameters; ``stiffness_per_kg`` times ``mass`` [kg]."""
    if "stiffness_per_kg" in args:
        if "stiffness" in args:
            raise ConfigError(
                f"stiffness_per_kg = {args['stiffness_per_kg']!r} is given together with "
                f"stiffness = {args['stiffness']!r}; give the stiffness either in N*m/rad or per "
                "kg of body mass (one of them)."
            )
        args["stiffness"] = args.pop("stiffness_per_kg") * mass
    return PassiveAnkle(**args)


@register_family("passive", PASSIVE_SCHEMA, section="prosthesis", required=("side",),
                 build=_from_table, doc="a spring and damper")  # fmt: skip
@dataclass(frozen=True)
class PassiveAnkle(ProstheticAnkle):
    """A passive prosthetic ankle on one side: ``tau = -k (theta - neutral) - c theta_dot``.

    Anatomical signs (:mod:`topp_human.subject.strength`): ``theta`` is the dorsiflexion angle
    of the foot, ``tau`` the dorsiflexing torque on it, so a dorsiflexed spring pushes back with
    a plantarflexing (negative) torque.

    Parameters
    ----------
    side : {"r", "l"}
        The leg (``"r"``: the step's stance leg; ``"l"``: its swing leg).
    stiffness : float, optional
        k [N·m/rad], in [0, 1e5]. Default: :data:`DEFAULT_STIFFNESS_PER_KG` (4.5 N·m/rad/kg, the
        intact ankle's walking quasi-stiffness) times the body mass, set by
        :meth:`for_subject` (315 N·m/rad at 70 kg).
    neutral : float, default 0.0
        theta_0 [rad], the angle of zero spring torque, in [-1, 1].
    damping : float, default 0.0
        c [N·m·s/rad], in [0, 1e3].
    shank_mass, foot_mass : float, optional
        Prosthetic segment masses [kg] (keyword only; see
        :class:`~topp_human.constraints.prosthesis.ProstheticAnkle`).

    Raises
    ------
    ConfigError
        A bad side, a negative or non-finite stiffness or damping, a neutral angle out of range,
        a mass out of range.

    Examples
    --------
    >>> from topp_human.constraints import PassiveAnkle
    >>> PassiveAnkle("r", 315.0, damping=2.0).law(0.1, 0.5)  # theta [rad], theta_dot [rad/s]
    -32.5
    """

    stiffness: float | None = None
    neutral: float = 0.0
    damping: float = 0.0

    def __post_init__(self):
        self._check_common()
        owner = f"PassiveAnkle({self.side!r})"
        if self.stiffness is not None:
            object.__setattr__(self, "stiffness", check_number(
                owner, "stiffness", self.stiffness, *STIFFNESS_RANGE, "N·m/rad",
                "the spring's stiffness (default 4.5 N·m/rad per kg of body mass)",
            ))  # fmt: skip
        object.__setattr__(self, "neutral", check_number(
            owner, "neutral", self.neutral, *NEUTRAL_RANGE, "rad", "the angle of zero torque",
        ))  # fmt: skip
        object.__setattr__(self, "damping", check_number(
            owner, "damping", self.damping, *DAMPING_RANGE, "N·m·s/rad", "the damping",
        ))  # fmt: skip

    @classmethod
    def per_body_mass(cls, side: str, stiffness: float, mass: float, **kw) -> PassiveAnkle:
        """A passive ankle whose stiffness is given per kg of body mass.

        Parameters
        ----------
        side : {"r", "l"}
        stiffness : float
            [N·m/rad/kg], e.g. :data:`DEFAULT_STIFFNESS_PER_KG`.
        mass : float
            Body mass [kg].
        **kw
            Other arguments of :class:`PassiveAnkle`.
        """
        return cls(side, float(stiffness) * float(mass), **kw)

    # ---- the plug-in interface --------------------------------------------------------------
    @property
    def depends_on_velocity(self) -> bool:
        """True with damping (the law depends on theta_dot)."""
        return self.damping > 0.0

    @property
    def inner_is_restriction(self) -> bool:
        """False with damping: a curved equality has no linear restriction (module docstring)."""
        return self.damping == 0.0

    def _subject_defaults(self, subject) -> dict:
        """The default stiffness (per kg of body mass) and the torque scale of ``subject``."""
        changes = super()._subject_defaults(subject)
        if self.stiffness is None:
            changes["stiffness"] = DEFAULT_STIFFNESS_PER_KG * float(subject.mass)
        return changes

    @property
    def k(self) -> float:
        """The stiffness [N·m/rad] (the default for a 70 kg body if not yet resolved)."""
        return DEFAULT_STIFFNESS_PER_KG * 70.0 if self.stiffness is None else self.stiffness

    def law(self, theta, thetadot):
        """The device's torque [N·m] at ankle angle ``theta`` [rad] and rate ``thetadot``
        [rad/s] (arrays broadcast)."""
        theta = np.asarray(theta, dtype=float)
        return -self.k * (theta - self.neutral) - self.damping * np.asarray(thetadot, dtype=float)

    def joint_limits(self, joint, theta, thetadot):
        """``(law, law)`` for the device's ankle, None for every other joint."""
        if joint != self.joint:
            return None
        tau = np.broadcast_to(self.law(theta, thetadot), np.shape(theta)).astype(float)
        return tau, tau.copy()

    def rows(self, dyn, x_ref=None):
        """The law as two rows ``law(x) - band <= tau <= law(x) + band`` (module docstring)."""
        theta, dtheta = self._state(dyn)
        n = theta.size
        A = -self.k * (theta - self.neutral)  # the static law [N·m]
        B = self.damping * dtheta  # coefficient of sqrt(x) [N·m·s]
        band = LAW_BAND * self.scale
        flat, on = np.zeros(n), np.ones(n, dtype=bool)
        lo_v = hi_v = A  # value at the anchor, slope in x, anchor
        lo_s = hi_s = anchor = flat
        lo_on = hi_on = on
        if self.damping > 0.0 and x_ref is not None:
            if isinstance(x_ref, SpeedWindow) and x_ref.kind == "outer":
                lo_v, lo_s, hi_v, hi_s, anchor, lo_on, hi_on = self._hull(A, B, x_ref)
            else:
                val, slope, anchor = self._line(A, B, x_ref)
                lo_v = hi_v = val
                lo_s = hi_s = slope
        j = self.joint
        return bound_rows(dyn, j, [
            (f"prosthesis:{j}:max", 1, hi_v + band, hi_s, anchor, hi_on),
            (f"prosthesis:{j}:min", -1, lo_v - band, lo_s, anchor, lo_on),
        ], self.scale)  # fmt: skip

    def _line(self, A, B, x_ref):
        """A line through the law: ``(value at the anchor, slope in x, anchor)``."""
        if isinstance(x_ref, Secant):  # the chord through the static law (x = 0)
            a = x_ref.x
            inv = np.where(a > 0.0, 1.0 / np.where(a > 0.0, a, 1.0), 0.0)
            return A - B * np.sqrt(a), -B * np.sqrt(a) * inv, a
        if isinstance(x_ref, SpeedWindow):  # inner: the tangent at the anchor
            a = x_ref.anchor
            hi = np.where(np.isfinite(x_ref.hi), x_ref.hi, 0.0)
            at_zero = (a <= 0.0) & (hi > 0.0)  # tangent vertical: the chord over [0, hi]
            tan_val, tan_slope, _ = self._tangent(A, B, a)
            chord = -B * np.sqrt(hi) / np.where(hi > 0.0, hi, 1.0)
            return tan_val, np.where(at_zero, chord, tan_slope), a
        return self._tangent(A, B, np.maximum(np.asarray(x_ref, dtype=float), 0.0))

    @staticmethod
    def _tangent(A, B, a):
        root = np.sqrt(a)
        slope = np.where(a > 0.0, -B / (2.0 * np.where(a > 0.0, root, 1.0)), 0.0)
        return A - B * root, slope, a

    @staticmethod
    def _hull(A, B, window):
        """Outer rows: the convex hull of ``tau = A - B sqrt(x)`` over [lo, hi].

        Where B > 0 the law is convex and decreasing in x: above it the chord (or, for an
        infinite window, its value at lo), below it its value at hi (none if hi is infinite).
        Where B < 0, mirrored. Returns ``(lo value, lo slope, hi value, hi slope, anchor, lo
        active, hi active)``.
        """
        lo, hi = window.lo, window.hi
        finite = np.isfinite(hi)
        h = np.where(finite, hi, lo)
        g_lo, g_hi = A - B * np.sqrt(lo), A - B * np.sqrt(h)
        width = h - lo
        chord = np.where(width > 0.0, (g_hi - g_lo) / np.where(width > 0.0, width, 1.0), 0.0)
        chord = np.where(finite, chord, 0.0)  # infinite window: the constant at lo
        dec, inc = B > 0.0, B < 0.0
        hi_v = np.where(inc, g_hi, g_lo)  # B > 0: chord from lo; B < 0: max at hi; B = 0: A
        hi_s = np.where(dec, chord, 0.0)
        lo_v = np.where(dec, g_hi, g_lo)
        lo_s = np.where(inc, chord, 0.0)
        hi_on = ~inc | finite
        lo_on = ~dec | finite
        return lo_v, lo_s, hi_v, hi_s, lo, lo_on, hi_on
