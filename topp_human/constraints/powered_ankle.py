"""A powered prosthetic ankle: a constant torque box and an optional peak power limit.

``-plantarflexion <= tau <= dorsiflexion`` (anatomical signs, [N·m]) at every point; with a
peak power P [W], also ``|tau theta_dot| <= P``. With ``theta_dot = theta'(s) sqrt(x)`` the
power limit is the box ``|tau| <= U(x) = P / (|theta'| sqrt(x))`` wherever the ankle moves
along the path (no bound where theta' = 0 or at rest).

Why the power rows are exact restrictions: ``U`` is convex and decreasing in x (``U'' = 3 P /
(4 |theta'| x^(5/2)) > 0``), so its tangent at any anchor a > 0 lies below it for every x > 0,
and ``-U`` is concave, so the tangent of ``-U`` lies above it. The rows

    |tau| <= U(a) + U'(a) (x - a) = U(a) (3 a - x) / (2 a)

therefore admit only torques that meet the true limit at their own x (a restriction, whatever
the window), and are exact at x = a. They are the rows for an array reference (the tangent), a
:class:`~topp_human.constraints.base.Secant` (the static limit is unbounded, so there is no
chord: the tangent is used) and an inner :class:`~topp_human.constraints.base.SpeedWindow`
anchored at a > 0; anchored at 0, where U is unbounded, the constant ``U(hi)`` (the smallest
value over the window). An outer window ``[lo, hi]`` gives the chord of U (above a convex
function) when both ends are finite and positive, ``U(lo)`` when hi is infinite, and no row when
lo = 0 (U unbounded there): a relaxation.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..errors import ConfigError
from ..schema import number
from .base import Secant, SpeedWindow, bound_rows, check_number, register_family
from .prosthesis import COMMON_SCHEMA, ProstheticAnkle

__all__ = ["PoweredAnkle", "POWERED_SCHEMA", "TORQUE_RANGE", "POWER_RANGE"]

#: Accepted torque capacities [N·m] (each direction).
TORQUE_RANGE = (0.0, 1000.0)
#: Accepted peak power [W].
POWER_RANGE = (0.0, 1.0e4)

#: The parameters of a ``[[subject.prosthesis]]`` table with ``type = "powered"``.
POWERED_SCHEMA = {
    **COMMON_SCHEMA,
    "plantarflexion": number("N*m", "plantarflexion torque capacity", *TORQUE_RANGE),
    "dorsiflexion": number("N*m", "dorsiflexion torque capacity", *TORQUE_RANGE),
    "power": number("W", "peak power", *POWER_RANGE, lo_open=True),
}


@register_family("powered", POWERED_SCHEMA, section="prosthesis", required=("side",),
                 doc="a torque box")  # fmt: skip
@dataclass(frozen=True)
class PoweredAnkle(ProstheticAnkle):
    """A powered prosthetic ankle on one side: a torque box and an optional power limit.

    Parameters
    ----------
    side : {"r", "l"}
        The leg (``"r"``: the step's stance leg; ``"l"``: its swing leg).
    plantarflexion : float
        Plantarflexion torque capacity [N·m], in [0, 1000]: ``tau >= -plantarflexion``.
    dorsiflexion : float
        Dorsiflexion torque capacity [N·m], in [0, 1000]: ``tau <= dorsiflexion``.
    power : float, optional
        Peak mechanical power P [W], in (0, 1e4]: ``|tau theta_dot| <= P``, generated or
        absorbed. None: no power limit.
    shank_mass, foot_mass : float, optional
        Prosthetic segment masses [kg] (keyword only; see
        :class:`~topp_human.constraints.prosthesis.ProstheticAnkle`).

    Raises
    ------
    ConfigError
        A bad side, a capacity or power out of range (negative, not finite), a mass out of
        range.
    """

    plantarflexion: float = None  # type: ignore[assignment]  # required, checked below
    dorsiflexion: float = None  # type: ignore[assignment]
    power: float | None = None

    def __post_init__(self):
        self._check_common()
        owner = f"PoweredAnkle({self.side!r})"
        for name in ("plantarflexion", "dorsiflexion"):
            value = getattr(self, name)
            if value is None:
                raise ConfigError(
                    f"{owner} needs {name} = ... [N·m], its {name} torque capacity in "
                    f"[{TORQUE_RANGE[0]:g}, {TORQUE_RANGE[1]:g}] N·m, e.g. "
                    "PoweredAnkle('r', plantarflexion=120.0, dorsiflexion=40.0)."
                )
            object.__setattr__(self, name, check_number(
                owner, name, value, *TORQUE_RANGE, "N·m", f"the {name} torque capacity",
            ))  # fmt: skip
        if self.power is not None:
            object.__setattr__(self, "power", check_number(
                owner, "power", self.power, *POWER_RANGE, "W", "the peak power (None: no limit)",
                lo_open=True,
            ))  # fmt: skip

    # ---- the plug-in interface --------------------------------------------------------------
    @property
    def depends_on_velocity(self) -> bool:
        """True with a power limit (it depends on theta_dot)."""
        return self.power is not None

    def joint_limits(self, joint, theta, thetadot):
        """``(max(-plantarflexion, -P/|theta_dot|), min(dorsiflexion, P/|theta_dot|))``."""
        if joint != self.joint:
            return None
        shape = np.broadcast_shapes(np.shape(theta), np.shape(thetadot))
        lo = np.full(shape, -self.plantarflexion)
        hi = np.full(shape, self.dorsiflexion)
        if self.power is not None:
            speed = np.abs(np.broadcast_to(np.asarray(thetadot, dtype=float), shape))
            with np.errstate(divide="ignore"):
                cap = np.where(speed > 0.0, self.power / np.where(speed > 0.0, speed, 1.0), np.inf)
            lo, hi = np.maximum(lo, -cap), np.minimum(hi, cap)
        return lo, hi

    def rows(self, dyn, x_ref=None):
        """The box (two constant rows) and, with a power limit, ``|tau| <= U(x)`` linearised as
        in the module docstring (two more rows)."""
        _, dtheta = self._state(dyn)
        n = dtheta.size
        flat, on = np.zeros(n), np.ones(n, dtype=bool)
        j = self.joint
        bounds = [
            (f"prosthesis:{j}:max", 1, np.full(n, self.dorsiflexion), flat, flat, on),
            (f"prosthesis:{j}:min", -1, np.full(n, -self.plantarflexion), flat, flat, on),
        ]
        if self.power is not None:
            value, slope, anchor, active = self._power_bound(np.abs(dtheta), x_ref)
            bounds += [
                (f"prosthesis:{j}:power_max", 1, value, slope, anchor, active),
                (f"prosthesis:{j}:power_min", -1, -value, -slope, anchor, active),
            ]
        return bound_rows(dyn, j, bounds, self.scale)

    def _power_bound(self, rate, x_ref):
        """``U(x) ~ value + slope (x - anchor)``, where ``active``; rate = |theta'| [rad]."""
        n = rate.size
        moving = rate > 0.0
        safe = np.where(moving, rate, 1.0)

        def U(x):  # P / (|theta'| sqrt(x)), x > 0
            return self.power / (safe * np.sqrt(x))

        if x_ref is None:  # static: theta_dot = 0, no power limit
            return np.zeros(n), np.zeros(n), np.zeros(n), np.zeros(n, dtype=bool)
        if isinstance(x_ref, SpeedWindow) and x_ref.kind == "outer":
            lo, hi = x_ref.lo, x_ref.hi
            pos = lo > 0.0
            finite = np.isfinite(hi) & (hi > lo)
            a = np.where(pos, lo, 1.0)
            b = np.where(finite & pos, hi, a)
            u_a, u_b = U(a), U(b)
            slope = np.where(finite & pos, (u_b - u_a) / np.where(finite & pos, b - a, 1.0), 0.0)
            return u_a, slope, lo, moving & pos
        if isinstance(x_ref, SpeedWindow):
            a = x_ref.anchor
            hi = x_ref.hi
        else:
            a = x_ref.x if isinstance(x_ref, Secant) else np.asarray(x_ref, dtype=float)
            a = np.maximum(a, 0.0)
            hi = np.full(n, np.inf)
        pos = a > 0.0
        aa = np.where(pos, a, 1.0)
        u_a = U(aa)
        tangent = -u_a / (2.0 * aa)  # U'(a)
        # anchored at 0: the constant U(hi), the smallest over [0, hi] (0 for an infinite hi)
        top = np.where(np.isfinite(hi) & (hi > 0.0), hi, np.inf)
        const = np.where(np.isfinite(top), self.power / (safe * np.sqrt(np.minimum(top, 1e300))),
                         0.0)  # fmt: skip
        value = np.where(pos, u_a, const)
        slope = np.where(pos, tangent, 0.0)
        active = moving & (pos | isinstance(x_ref, SpeedWindow))
        return value, slope, np.where(pos, a, 0.0), active
