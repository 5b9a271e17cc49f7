"""The prescribed path of one step: q(s), q'(s), q''(s) over the three phases.

Construction (paper Sections 2.2, 3.1 and 3.2, with the choices documented in
:func:`step_path`): the pattern gives, over the gait cycle phi in [0, 1) from right heel strike,
the right leg's hip, knee and ankle angles, the trunk angle and the foot-to-ground angle; the left
leg is the right one half a cycle later. One step is phi in [0, 0.5], from right heel strike to
left heel strike. The right leg is the stance leg all step long:

* DSP (0 <= s <= s_c1): right heel B fixed at x = 0, right foot rotating about it, right toe
  locked to the foot; left toe link flat on the ground with its toe joint C fixed at x = c2.
* SSP_FF (s_c1 <= s <= s_c2): right foot flat (heel and toe joint on the ground); left leg swings.
* SSP_FR (s_c2 <= s <= 1): right toe link flat, toe joint A fixed at x = c4, foot rotating about
  it; left leg swings and lands with its heel at x = D_s at s = 1.

All quantities are built as :class:`~topp_human.path.jet.Jet` objects in s, so the derivatives
are exact (forward-mode differentiation), and the contact constraints hold by construction.
"""

from __future__ import annotations

import logging
import math
from dataclasses import dataclass

import numpy as np

from ..errors import ConfigError, PathError
from . import jet as J
from .jet import Jet

logger = logging.getLogger(__name__)

__all__ = ["StepPath", "PhasePath", "step_path", "PHASES", "COORDINATES", "JOINTS", "mirror"]

#: Names of the three phases of a step, in order.
PHASES = ("DSP", "SSP_FF", "SSP_FR")

#: Generalized coordinates (all phases use the full 11-coordinate vector; see StepPath).
COORDINATES = (
    "x_hip",
    "z_hip",
    "trunk",
    "thigh_r",
    "shank_r",
    "foot_r",
    "toe_r",
    "thigh_l",
    "shank_l",
    "foot_l",
    "toe_l",
)

#: Anatomical joints (Anderson 2007 convention: hip/knee flexion +, ankle/toe dorsiflexion +).
JOINTS = ("hip_r", "knee_r", "ankle_r", "toe_r", "hip_l", "knee_l", "ankle_l", "toe_l")

#: Rear-foot contact models of DSP (``step_path(..., rear_toe=...)``): "flat" is the paper's
#: (rear toe link flat on the ground, toe joint fixed); "rolling" lets the rear toe link roll
#: about its tip (the tip fixed) from flat at heel strike to ROLLING_TOE_ANGLE at toe-off.
REAR_TOE_MODELS = ("flat", "rolling")

#: Toe-link angle above the ground at left toe-off in the "rolling" DSP [rad]. In Winter's
#: trial the rear 5th-metatarsal head rises from 4.0 cm (opposite heel strike) to 9.9 cm
#: (toe-off) above the floor; 60 deg lifts the toe joint by toe_length * sin(60 deg), 7.6 cm for
#: the default subject, the rest is left to the hip-height correction.
ROLLING_TOE_ANGLE = math.radians(60.0)

#: Bisection steps per end of the valid step-length range quoted in a PathError (from
#: [0.05, 1] or [1, 3] times the pattern's step length: 14 steps give about 0.1 mm).
VALID_RANGE_BISECTIONS = 14

#: How many phi(s) evaluations a StepPath keeps (memoised per grid, oldest dropped first).
PHI_CACHE_SIZE = 16

#: Smallest knee flexion the closed-chain (rear leg) inverse kinematics accepts [rad]. At full
#: extension the leg is singular (the knee angle's derivative with respect to the hip position
#: diverges); below this the step is rejected with an explanation.
MIN_IK_KNEE_FLEXION = math.radians(5.0)

#: Smallest knee flexion of the rear leg in DSP [rad]: its toe joint stays on the ground
#: (the paper's contact model) while in the pattern it rises before toe-off, so the rear leg
#: reaches further than in the data; this keeps its inverse kinematics well conditioned.
MIN_REAR_KNEE_FLEXION = math.radians(20.0)

#: Windows (in s) over which the swing leg's start and landing corrections act [-].
SWING_START_WINDOW = 0.3
SWING_END_WINDOW = 0.3

#: Window (in s) over which the higher end of the stance height is lowered to make it periodic.
PERIODIC_WINDOW = 0.25

#: Extra drop of the hip below the height at which the knees would reach their minimum flexion,
#: so that the inverse kinematics stays clear of the singular straight knee [m].
HIP_DROP_MARGIN = 0.002

#: Width (standard deviation, in s) of the smoothing of the hip-height drop [-].
HIP_DROP_WIDTH = 0.06

#: Smallest angle between the stance leg's hip-ankle line and the ground [rad].
MIN_LEG_ELEVATION = math.radians(30.0)


def mirror(q: np.ndarray) -> np.ndarray:
    """Swap the right and left legs' coordinates of configurations.

    Parameters
    ----------
    q : ndarray, shape (..., 11)
        Configurations in the order of :data:`COORDINATES`.

    Returns
    -------
    ndarray, shape (..., 11)
        The same configurations with the legs exchanged.
    """
    q = np.asarray(q, dtype=float)
    out = q.copy()
    out[..., 3:7] = q[..., 7:11]
    out[..., 7:11] = q[..., 3:7]
    return out


# --------------------------------------------------------------------------------------------
# small jet helpers
def _smoothstep(u: Jet) -> Jet:
    """Quintic smoothstep 10u^3 - 15u^4 + 6u^5, flat (C2) at both ends, held outside [0, 1]."""
    inside = (u.v > 0.0) & (u.v < 1.0)
    uc = np.clip(u.v, 0.0, 1.0)
    h = uc**3 * (10.0 - 15.0 * uc + 6.0 * uc**2)
    h1 = 30.0 * uc**2 * (1.0 - uc) ** 2
    h2 = 60.0 * uc * (1.0 - uc) * (1.0 - 2.0 * uc)
    return Jet(h, np.where(inside, h1 * u.d1, 0.0), np.where(inside, h2 * u.d1**2 + h1 * u.d2, 0.0))


def _hermite(s: Jet, a: float, b: float, y0: float, dy0: float, y1: float, dy1: float) -> Jet:
    """Cubic Hermite curve on [a, b] with given end values and slopes, held constant outside."""
    length = b - a
    u = (s - a) * (1.0 / length)
    inside = (u.v >= 0.0) & (u.v <= 1.0)
    uc = Jet(np.clip(u.v, 0.0, 1.0), np.where(inside, u.d1, 0.0), np.where(inside, u.d2, 0.0))
    u2, u3 = uc * uc, uc * uc * uc
    h00 = 2.0 * u3 - 3.0 * u2 + 1.0
    h10 = u3 - 2.0 * u2 + uc
    h01 = -2.0 * u3 + 3.0 * u2
    h11 = u3 - u2
    return y0 * h00 + (dy0 * length) * h10 + y1 * h01 + (dy1 * length) * h11


def _rotate(theta: Jet, a: float, b: float) -> tuple[Jet, Jet]:
    """Rotate the constant body vector (a, b) by theta: returns the (x, z) jets."""
    c, s = J.cos(theta), J.sin(theta)
    return a * c - b * s, a * s + b * c


def _pick(mask: np.ndarray, a: Jet, b: Jet) -> Jet:
    """Element-wise choice between two jets."""
    return Jet(np.where(mask, a.v, b.v), np.where(mask, a.d1, b.d1), np.where(mask, a.d2, b.d2))


class _GaussianSum:
    """Periodic (period 1) sum of Gaussians sum_j w_j G((s - s_j) / width) + offset."""

    def __init__(self, nodes, weights, width, offset=0.0):
        weights = np.asarray(weights, dtype=float)
        keep = weights != 0.0  # zero weights contribute nothing: skip them
        self._nodes = np.asarray(nodes, dtype=float)[keep]
        self._weights = weights[keep]
        self._width = float(width)
        self._offset = float(offset)

    def __call__(self, s, deriv=0):
        s = np.asarray(s, dtype=float)
        d = s.reshape(-1, 1) - self._nodes
        d = (d + 0.5) % 1.0 - 0.5  # nearest periodic image
        u = d / self._width
        g = np.exp(-0.5 * u**2)
        if deriv == 0:
            k = g
        elif deriv == 1:
            k = -u * g / self._width
        elif deriv == 2:
            k = (u**2 - 1.0) * g / self._width**2
        else:
            raise ValueError("deriv must be 0, 1 or 2")
        out = k @ self._weights + (self._offset if deriv == 0 else 0.0)
        return out.reshape(s.shape)


class _Channel:
    """A pattern channel as a function of phi with derivatives, optionally shifted."""

    def __init__(self, series, shift: float = 0.0):
        self._series = series
        self._shift = shift

    def __call__(self, phi, deriv=0):
        return self._series(np.asarray(phi) + self._shift, deriv)

    def derivatives(self, phi):
        """Value, first and second derivative at once (see :func:`~topp_human.path.jet.compose`)."""
        return self._series.derivatives(np.asarray(phi) + self._shift)


@dataclass(frozen=True)
class PhasePath:
    """The geometric path of one phase, q(s) for s in [s_start, s_end].

    Also usable as a toppra geometric path (``path(s, order)`` and ``path_interval``).

    Attributes
    ----------
    name : str
        ``"DSP"``, ``"SSP_FF"`` or ``"SSP_FR"``.
    s_start, s_end : float
        Path-parameter interval of the phase [-].
    """

    name: str
    s_start: float
    s_end: float
    step: StepPath

    @property
    def dof(self) -> int:
        """Number of coordinates (11)."""
        return len(COORDINATES)

    @property
    def path_interval(self) -> np.ndarray:
        """``[s_start, s_end]``, as toppra expects."""
        return np.array([self.s_start, self.s_end])

    def evaluate(self, s):
        """q, q' and q'' at s (see :meth:`StepPath.evaluate`), with this phase's formulas."""
        return self.step.evaluate(s, phase=self.name)

    def __call__(self, s, order: int = 0):
        """toppra's path interface: q (order 0), q' (1) or q'' (2), shape (N, 11)."""
        if order not in (0, 1, 2):
            raise ConfigError(f"path derivative order {order} is not one of 0, 1, 2.")
        scalar = np.ndim(s) == 0
        out = self.evaluate(np.atleast_1d(s))[order]
        return out[0] if scalar else out


class StepPath:
    """The prescribed motion of one step as a function of the path parameter s in [0, 1].

    Build it with :func:`step_path`. All arrays are in SI units (m, rad).

    Attributes
    ----------
    phases : tuple of (str, float, float)
        ``(name, s_start, s_end)`` for DSP, SSP_FF and SSP_FR.
    step_length : float
        D_s, the hip's forward travel over the step [m]; ``s = (x_hip - x_i) / D_s``.
    x_initial : float
        x_i, hip position at s = 0 [m] (the right heel is at x = 0).
    contacts : dict
        Fixed contact positions [m]: ``heel_r`` (B, DSP/SSP_FF), ``toe_l`` (C, DSP), ``toe_r``
        (A, SSP_FR); and ``heel_l_strike``, the left heel at s = 1.
    events : dict
        Gait-cycle fractions of the events: right heel strike 0, left toe-off, right heel-off,
        left heel strike 0.5.
    """

    def __init__(
        self, subject, pattern, step_length=None, *, validate: bool = True, rear_toe="flat"
    ):
        if rear_toe not in REAR_TOE_MODELS:
            raise ConfigError(
                f"rear_toe = {rear_toe!r} is not one of {REAR_TOE_MODELS}: 'flat' (the paper's "
                "DSP: rear toe link flat, toe joint fixed) or 'rolling' (the rear toe link rolls "
                "about its tip)."
            )
        self.rear_toe = rear_toe
        self._phi_cache: dict = {}  # phi(s) jets by grid, see _phi
        self.subject = subject
        self.pattern = pattern
        seg = subject.segments
        self._l1 = float(seg["thigh_r"].length)
        self._l2 = float(seg["shank_r"].length)
        foot = subject.foot
        self._hb = float(foot.heel_back)
        self._tf = float(foot.toe_forward)
        self._ha = float(foot.ankle_height)

        ch = pattern.channels
        # The trunk link follows the half-cycle-periodic part of the pattern's trunk angle (so
        # that every step is the same). The thighs follow the pattern's absolute thigh angle
        # (trunk + hip flexion - pi), with the full trunk channel: in Winter's data the HAT
        # line's once-per-stride swing (about +-10 deg) comes from pelvic rotation seen from the
        # side, and the measured hip angle carries it too; only their sum is the thigh's pitch.
        self._ch_trunk = _Channel(ch["trunk"].even())
        self._ch_trunk_raw = _Channel(ch["trunk"])
        self._ch_hip_r = _Channel(ch["hip"])
        self._ch_knee_r = _Channel(ch["knee"])
        self._ch_foot_r = _Channel(ch["foot"])
        self._ch_trunk_raw_l = _Channel(ch["trunk"], 0.5)
        self._ch_hip_l = _Channel(ch["hip"], 0.5)
        self._ch_knee_l = _Channel(ch["knee"], 0.5)
        self._ch_foot_l = _Channel(ch["foot"], 0.5)
        self._phi_lto = float(pattern.left_toe_off)
        self._phi_ho = float(pattern.right_heel_off)
        self.events = {
            "right_heel_strike": 0.0,
            "left_toe_off": self._phi_lto,
            "right_heel_off": self._phi_ho,
            "left_heel_strike": 0.5,
        }

        # Hip progress over the step from the stance leg's kinematics (right heel at x = 0).
        self._phi_table = np.linspace(0.0, 0.5, 4001)
        xp = self._progress(J.variable(self._phi_table))
        if np.any(xp.d1 <= 0.0):
            bad = self._phi_table[np.argmax(xp.d1 <= 0.0)]
            raise PathError(
                "The pattern's hip does not move forward over the stance foot all step long "
                f"(it stops or moves back at {100 * bad:.1f} % of the gait cycle); the hip "
                "progress defines s (Eq. 22), so it must be monotone. Check the pattern's "
                "angles and signs."
            )
        self._xp0 = float(xp.v[0])
        self.pattern_step_length = float(xp.v[-1] - xp.v[0])
        self._s_table = (xp.v - self._xp0) / self.pattern_step_length

        if step_length is None:
            length = self.pattern_step_length
        else:
            if isinstance(step_length, bool) or not isinstance(step_length, (int, float)):
                raise ConfigError(f"step_length = {step_length!r} is not a number [m].")
            length = float(step_length)
            if not math.isfinite(length) or length <= 0.0:
                raise ConfigError(f"step_length = {length} m must be a positive number [m].")
        self._setup(length)
        problems = self._check() if validate else []
        if problems:
            lo, hi = _valid_range(subject, pattern, rear_toe=rear_toe)
            raise PathError(
                f"No valid step path for step_length = {length:.4f} m: "
                + "; ".join(problems)
                + f". The valid range for this subject and pattern is about [{lo:.3f}, {hi:.3f}] "
                f"m (the pattern's own step length is {self.pattern_step_length:.3f} m)."
            )

    # ----------------------------------------------------------------------------------------
    def _setup(self, length: float) -> None:
        """Place the feet, build the hip-height profile and the swing-leg corrections."""
        self.step_length = length
        self.x_initial = length / self.pattern_step_length * self._xp0
        c4 = self._hb + self._tf
        self.contacts = {
            "heel_r": 0.0,
            "toe_l": c4 - length,
            "toe_r": c4,
            "heel_l_strike": length,
        }
        self._sc1 = self._s_at_event(self._phi_lto, "DSP")
        self._sc2 = self._s_at_event(self._phi_ho, "SSP_FR")
        self.phases = (
            ("DSP", 0.0, self._sc1),
            ("SSP_FF", self._sc1, self._sc2),
            ("SSP_FR", self._sc2, 1.0),
        )
        # 1. hip height: the stance leg's height with the pattern's knee, made periodic ...
        self._corr = None
        self._zdrop = None
        ends = [self._stance_height(np.array([x]), ph) for x, ph in ((0.0, "DSP"), (1.0, "SSP_FR"))]
        gap = float(ends[0].v[0] - ends[1].v[0])  # start minus end height [m]
        dgap = float(ends[0].d1[0] - ends[1].d1[0])
        self._zperiod = (gap, dgap, 1.0) if gap > 0 else (-gap, -dgap, -1.0)
        # ... then lowered where a leg could not reach its contact with the knee flexed at
        # least MIN_IK_KNEE_FLEXION: the required drop, blurred by a periodic Gaussian of width
        # HIP_DROP_WIDTH (smooth, local) and scaled up just enough to cover it everywhere.
        s = np.linspace(0.0, 1.0, 1001)
        need = np.zeros_like(s)
        for name, a, b in self.phases:
            m = (s >= a) & (s <= b)
            if np.any(m):
                z = self._pattern_height(s[m], name).v
                need[m] = np.maximum(need[m], z - self._max_height(s[m], name))
        need = np.maximum(need, 0.0)
        if np.any(need > 0.0):
            nodes = s[:-1]
            weights = need[:-1] / nodes.size
            blur = _GaussianSum(nodes, weights, HIP_DROP_WIDTH)
            b = blur(s)
            scale = float(np.max(need[need > 0] / b[need > 0])) * 1.02
            self._zdrop = _GaussianSum(nodes, weights * scale, HIP_DROP_WIDTH, HIP_DROP_MARGIN)
        self.hip_drop = float(np.max(need))
        # 2. swing leg: start where DSP ended, land as the mirror of the step's start
        s0, s1 = np.array([0.0]), np.array([self._sc1])
        dsp0 = self._raw("DSP", s0)
        dsp1 = self._raw("DSP", s1)
        ssp1 = self._raw("SSP_FF", s1)
        end = self._raw("SSP_FR", np.array([1.0]))
        corr = {}
        for name, mirror_name in (("thigh_l", "thigh_r"), ("knee_l", "knee_r")):
            corr[name] = (
                float(dsp1[name].v[0] - ssp1[name].v[0]),
                float(dsp1[name].d1[0] - ssp1[name].d1[0]),
                float(dsp0[mirror_name].v[0] - end[name].v[0]),
                float(dsp0[mirror_name].d1[0] - end[name].d1[0]),
            )
        # left toe joint: from its toe-off dorsiflexion back to neutral over half the swing
        toe_df = dsp1["toe_l"] - dsp1["foot_l"]
        corr["toe_l"] = (float(toe_df.v[0]), float(toe_df.d1[0]), 0.0, 0.0)
        self._corr = corr

    def _s_at_event(self, phi: float, phase: str) -> float:
        """s of a gait event at phase phi, from the progress map itself (not the table), so
        that phi(s_event) is the event's phi to rounding."""
        xp = self._progress(J.variable(np.array([phi])), phase)
        return float((xp.v[0] - self._xp0) / self.pattern_step_length)

    def _foot_r(self, phi: Jet, phase: str | None = None) -> Jet:
        """Right foot-to-ground angle, made flat between left toe-off and right heel-off.

        DSP: the pattern's angle minus its tangent line at left toe-off blended in with a C2
        smoothstep, so the foot lands flat with zero angular velocity exactly at left toe-off and
        keeps its heel-strike angle and derivatives. SSP_FF: 0. SSP_FR: the pattern's angle minus
        its tangent at heel-off, blended out by s = 1, so the heel rises from flat with zero
        angular velocity and the angle at left heel strike is the pattern's.

        With ``phase`` given, that phase's formula is used for every phi, so that a phase's
        end points take its own side of the (C1, not C2) boundary even where rounding puts
        phi a hair past the event; without it, the formula of the phase phi lies in.
        """
        raw = J.compose(self._ch_foot_r, phi)
        p1, p2 = self._phi_lto, self._phi_ho
        a1, da1 = float(self._ch_foot_r(p1)), float(self._ch_foot_r(p1, 1))
        a2, da2 = float(self._ch_foot_r(p2)), float(self._ch_foot_r(p2, 1))
        dsp = raw - _smoothstep(phi * (1.0 / p1)) * (a1 + da1 * (phi - p1))
        fr = raw - (1.0 - _smoothstep((phi - p2) * (1.0 / (0.5 - p2)))) * (a2 + da2 * (phi - p2))
        zero = J.const(np.zeros_like(phi.v))
        if phase is not None:
            return {"DSP": dsp, "SSP_FF": zero, "SSP_FR": fr}[phase]
        out = _pick(phi.v <= p1, dsp, zero)
        return _pick(phi.v >= p2, fr, out)

    def _progress(self, phi: Jet, phase: str | None = None) -> Jet:
        """Pattern hip position relative to the fixed stance contact (heel at x = 0) [m].

        ``phase``: that phase's formulas for every phi (see :meth:`_foot_r`)."""
        l1, l2 = self._l1, self._l2
        th1 = self._thigh(phi, "r")
        th2 = th1 - J.compose(self._ch_knee_r, phi)
        alpha = self._foot_r(phi, phase)
        ank_x = l1 * J.cos(th1) + l2 * J.cos(th2)
        heel_x, _ = _rotate(alpha, -self._hb, -self._ha)
        toe_x, _ = _rotate(alpha, self._tf, -self._ha)
        from_heel = -(ank_x + heel_x)
        from_toe = (self._hb + self._tf) - (ank_x + toe_x)
        if phase is not None:
            return from_toe if phase == "SSP_FR" else from_heel
        return _pick(phi.v < self._phi_ho, from_heel, from_toe)

    def _thigh(self, phi: Jet, side: str) -> Jet:
        """The pattern's absolute thigh angle (hip to knee) [rad]."""
        if side == "r":
            return J.compose(self._ch_trunk_raw, phi) + J.compose(self._ch_hip_r, phi) - math.pi
        return J.compose(self._ch_trunk_raw_l, phi) + J.compose(self._ch_hip_l, phi) - math.pi

    def _phi(self, s: np.ndarray, phase: str) -> Jet:
        """phi(s) as a jet in s: the inverse of the hip-progress map, by Newton's method, with
        ``phase``'s formulas (the map is C1 but not C2 at the events, so a phase's end point
        needs its own side's second derivative).

        Memoised on the phase and the bytes of ``s`` (the phase formulas ask for the same grid
        several times); jets are never modified in place, so sharing the cached one is safe.
        """
        key = (phase, s.shape, s.tobytes())
        cache = self._phi_cache
        hit = cache.get(key)
        if hit is None:
            hit = self._phi_newton(s, phase)
            if len(cache) >= PHI_CACHE_SIZE:
                cache.pop(next(iter(cache)))
            cache[key] = hit
        return hit

    def _phi_newton(self, s: np.ndarray, phase: str) -> Jet:
        phi = np.interp(s, self._s_table, self._phi_table)
        for _ in range(8):
            xp = self._progress(J.variable(phi), phase)
            resid = (xp.v - self._xp0) / self.pattern_step_length - s
            phi = phi - resid / (xp.d1 / self.pattern_step_length)
            if np.max(np.abs(resid), initial=0.0) < 1e-13:
                break
        xp = self._progress(J.variable(phi), phase)
        ds = xp.d1 / self.pattern_step_length
        dds = xp.d2 / self.pattern_step_length
        return Jet(phi, 1.0 / ds, -dds / ds**3)

    # ----------------------------------------------------------------------------------------
    def _stance_ankle(self, phi: Jet, phase: str):
        """Right foot angle and right ankle position (x, z) with the stance contact fixed."""
        alpha_r = self._foot_r(phi, phase)
        if phase == "SSP_FR":
            cx, rx = self.contacts["toe_r"], self._tf
        else:
            cx, rx = self.contacts["heel_r"], -self._hb
        px, pz = _rotate(alpha_r, rx, -self._ha)
        return alpha_r, cx - px, -pz

    def _rear_toe_angle(self, phi: Jet) -> Jet:
        """Rear toe link's angle above the ground in DSP [rad]: 0 for "flat"; for "rolling" it
        rises from 0 (zero slope, so the motion joins the previous step's flat stance toe)
        to ROLLING_TOE_ANGLE at left toe-off with a C2 smoothstep in the gait phase."""
        if self.rear_toe == "flat":
            return J.const(np.zeros_like(phi.v))
        return ROLLING_TOE_ANGLE * _smoothstep(phi * (1.0 / self._phi_lto))

    def _rear_ankle(self, phi: Jet):
        """Left foot angle and left ankle position in DSP.

        "flat": toe link flat, toe joint fixed at ``contacts["toe_l"]``. "rolling": the toe tip
        fixed at ``contacts["toe_l"] + toe_length`` and the toe link at
        :meth:`_rear_toe_angle` above the ground, so the toe joint rises.
        """
        alpha_l = J.compose(self._ch_foot_l, phi)
        px, pz = _rotate(alpha_l, self._tf, -self._ha)
        if self.rear_toe == "flat":
            return alpha_l, self.contacts["toe_l"] - px, -pz
        lt = float(self.subject.foot.toe_length)
        gamma = self._rear_toe_angle(phi)
        jx = (self.contacts["toe_l"] + lt) - lt * J.cos(gamma)
        jz = lt * J.sin(gamma)
        return alpha_l, jx - px, jz - pz

    @property
    def _toe_return_end(self) -> float:
        """s at which the swing toe is back to neutral (half-way through the swing)."""
        return self._sc1 + 0.5 * (1.0 - self._sc1)

    @property
    def knots(self) -> tuple[float, ...]:
        """s inside the phases where the path is less smooth than elsewhere [-], sorted.

        The ends of the blending windows: the swing leg's start correction (s_c1 +
        SWING_START_WINDOW) and landing correction (1 - SWING_END_WINDOW) and the periodic
        stance-height window (C2: the third derivative of q jumps there), and the end of the
        swing toe's return to neutral (C1: q'' jumps there).
        :func:`~topp_human.solver.assembly.make_grid` puts a grid point on each, so that every
        stage's rows are smooth in s (the discretisation's second order needs that).
        """
        sc1 = self._sc1
        sign = self._zperiod[2]
        candidates = (
            sc1 + SWING_START_WINDOW,
            1.0 - SWING_END_WINDOW,
            self._toe_return_end,
            PERIODIC_WINDOW if sign > 0 else 1.0 - PERIODIC_WINDOW,
        )
        inner = sorted(
            k for k in candidates if any(a + 1e-6 < k < b - 1e-6 for _, a, b in self.phases)
        )
        merged: list[float] = []
        for k in inner:  # knots closer than 1e-6 in s are one grid point
            if not merged or k - merged[-1] > 1e-6:
                merged.append(k)
        return tuple(merged)

    def phase_spec(self, name: str):
        """The :class:`~topp_human.dynamics.phases.PhaseSpec` of a phase on this path: the
        paper's, except that with ``rear_toe="rolling"`` the rear contact of DSP is the toe tip
        alone (a pinned point, x and z), the toe joint being off the ground."""
        from ..dynamics.phases import PHASE_SPECS, ROLLING_DSP_SPEC

        if name == "DSP" and self.rear_toe == "rolling":
            return ROLLING_DSP_SPEC
        return PHASE_SPECS[name]

    def _stance_height(self, s: np.ndarray, phase: str) -> Jet:
        """Hip height of the stance leg with the pattern's knee flexion [m]."""
        l1, l2 = self._l1, self._l2
        phi = self._phi(s, phase)
        x_hip = self.x_initial + self.step_length * J.variable(s)
        _, ank_x, ank_z = self._stance_ankle(phi, phase)
        knee = J.compose(self._ch_knee_r, phi)
        dx = x_hip - ank_x
        lift2 = l1**2 + l2**2 + 2.0 * l1 * l2 * J.cos(knee) - dx * dx
        return ank_z + J.sqrt(Jet(np.maximum(lift2.v, 1e-12), lift2.d1, lift2.d2))

    def _pattern_height(self, s: np.ndarray, phase: str) -> Jet:
        """Stance height made periodic over the step (equal value and slope at s = 0, 1).

        The pattern's stance leg generally ends the step (toe pivot) at another height than it
        starts it (heel strike); the higher end is lowered to the other one's value and slope
        over PERIODIC_WINDOW in s, so the hip is never raised above the pattern's stance leg.
        """
        z = self._stance_height(s, phase)
        d0, dd0, sign = self._zperiod
        sj = J.variable(s)
        if sign > 0:  # start higher: lower the start
            c = (1.0 - _smoothstep(sj * (1.0 / PERIODIC_WINDOW))) * (d0 + dd0 * sj)
        else:  # end higher: lower the end
            u = (sj - (1.0 - PERIODIC_WINDOW)) * (1.0 / PERIODIC_WINDOW)
            c = _smoothstep(u) * (d0 + dd0 * (sj - 1.0))
        return z - c

    def _max_height(self, s: np.ndarray, phase: str) -> np.ndarray:
        """Highest hip for which every closed leg reaches with the knee flexed >= the minimum."""
        l1, l2 = self._l1, self._l2
        reach2 = l1**2 + l2**2 + 2.0 * l1 * l2 * math.cos(MIN_IK_KNEE_FLEXION + 0.01)
        rear2 = l1**2 + l2**2 + 2.0 * l1 * l2 * math.cos(MIN_REAR_KNEE_FLEXION + 0.01)
        phi = self._phi(s, phase)
        x_hip = self.x_initial + self.step_length * s
        _, ax, az = self._stance_ankle(phi, phase)
        zmax = az.v + np.sqrt(np.maximum(reach2 - (x_hip - ax.v) ** 2, 0.0))
        if phase == "DSP":
            _, bx, bz = self._rear_ankle(phi)
            zmax = np.minimum(zmax, bz.v + np.sqrt(np.maximum(rear2 - (x_hip - bx.v) ** 2, 0.0)))
        return zmax

    def _hip_height(self, s: np.ndarray, phase: str) -> Jet:
        """The prescribed hip height z(s) [m]."""
        z = self._pattern_height(s, phase)
        if self._zdrop is not None:
            z = z - J.compose(self._zdrop, J.variable(s))
        return z

    def _swing_correction(self, sj: Jet, c) -> Jet:
        """Swing-leg correction: (value, slope) mismatch at toe-off faded out over
        SWING_START_WINDOW, plus the landing mismatch faded in over the last SWING_END_WINDOW."""
        d0, dd0, d1, dd1 = c
        u0 = (sj - self._sc1) * (1.0 / SWING_START_WINDOW)
        u1 = (sj - (1.0 - SWING_END_WINDOW)) * (1.0 / SWING_END_WINDOW)
        start = (1.0 - _smoothstep(u0)) * (d0 + dd0 * (sj - self._sc1))
        end = _smoothstep(u1) * (d1 + dd1 * (sj - 1.0))
        return start + end

    def _leg_ik(self, x_hip: Jet, z_hip: Jet, ank_x: Jet, ank_z: Jet):
        """Two-link inverse kinematics (knee flexed): thigh angle, shank angle, cos(knee)."""
        l1, l2 = self._l1, self._l2
        vx, vz = ank_x - x_hip, ank_z - z_hip
        cosk = (vx * vx + vz * vz - (l1**2 + l2**2)) * (1.0 / (2.0 * l1 * l2))
        knee = J.arccos(Jet(np.clip(cosk.v, -1.0, 1.0 - 1e-15), cosk.d1, cosk.d2))
        mu = J.arctan2(l2 * J.sin(knee), l1 + l2 * J.cos(knee))
        th1 = J.arctan2(vz, vx) + mu
        return th1, th1 - knee, cosk

    def _raw(self, phase: str, s: np.ndarray) -> dict:
        """Link angles and hip position as jets in s for one phase's formulas."""
        sj = J.variable(s)
        phi = self._phi(s, phase)
        corr = self._corr
        out = {}
        x_hip = self.x_initial + self.step_length * sj
        z_hip = self._hip_height(s, phase)
        out["x_hip"], out["z_hip"] = x_hip, z_hip
        trunk = J.compose(self._ch_trunk, phi)
        out["trunk"] = trunk

        # right (stance) leg: foot angle prescribed, contact fixed, knee by inverse kinematics
        alpha_r, ank_x, ank_z = self._stance_ankle(phi, phase)
        out["thigh_r"], out["shank_r"], out["_cos_knee_r"] = self._leg_ik(
            x_hip, z_hip, ank_x, ank_z
        )
        out["_ankle_z_r"] = ank_z
        out["foot_r"] = alpha_r
        out["toe_r"] = J.const(np.zeros_like(s)) if phase == "SSP_FR" else alpha_r

        # left leg
        if phase == "DSP":
            alpha_l, bx, bz = self._rear_ankle(phi)
            out["thigh_l"], out["shank_l"], out["_cos_knee_l"] = self._leg_ik(x_hip, z_hip, bx, bz)
            out["foot_l"] = alpha_l
            out["toe_l"] = -self._rear_toe_angle(phi)  # toe link pointing down to its tip
        else:
            alpha_l = J.compose(self._ch_foot_l, phi)
            th1l = self._thigh(phi, "l")
            knee_l = J.compose(self._ch_knee_l, phi)
            toe_df = J.const(np.zeros_like(s))
            if corr is not None:
                th1l = th1l + self._swing_correction(sj, corr["thigh_l"])
                knee_l = knee_l + self._swing_correction(sj, corr["knee_l"])
                toe_df = _hermite(sj, self._sc1, self._toe_return_end, *corr["toe_l"])
            out["thigh_l"] = th1l
            out["shank_l"] = th1l - knee_l
            out["foot_l"] = alpha_l
            out["toe_l"] = alpha_l + toe_df
        for side in ("r", "l"):
            out[f"knee_{side}"] = out[f"thigh_{side}"] - out[f"shank_{side}"]
        return out

    def _check(self) -> list[str]:
        """Reasons why the path is invalid (empty if valid), on a dense grid."""
        problems = []
        for name, a, b in self.phases:
            s = np.linspace(a, b, 400)
            raw = self._raw(name, s)
            for key, leg, kmin in (
                ("_cos_knee_r", "stance", MIN_IK_KNEE_FLEXION),
                ("_cos_knee_l", "rear", MIN_REAR_KNEE_FLEXION),
            ):
                if key in raw and np.any(raw[key].v > math.cos(kmin) + 1e-9):
                    i = int(np.argmax(raw[key].v))
                    problems.append(
                        f"in {name} at s = {s[i]:.3f} the {leg} leg cannot reach its contact "
                        f"with the knee flexed at least {math.degrees(kmin):.0f} deg"
                    )
            lift = raw["z_hip"].v - np.maximum(raw["_ankle_z_r"].v, 0.0)
            if np.any(lift < math.sin(MIN_LEG_ELEVATION) * (self._l1 + self._l2)):
                i = int(np.argmin(lift))
                problems.append(
                    f"in {name} at s = {s[i]:.3f} the stance leg would lie flatter than "
                    f"{math.degrees(MIN_LEG_ELEVATION):.0f} deg above the ground"
                )
        return problems

    def phase_of(self, s) -> np.ndarray:
        """Index (0, 1, 2) of the phase each s belongs to; boundaries go to the later phase."""
        s = np.asarray(s, dtype=float)
        idx = np.searchsorted([self._sc1, self._sc2], s, side="right")
        return idx

    def _validate_s(self, s) -> np.ndarray:
        s = np.atleast_1d(np.asarray(s, dtype=float))
        if s.ndim != 1:
            raise ConfigError(f"s must be a 1-D array of path positions, got shape {s.shape}.")
        if not np.all(np.isfinite(s)) or np.any(s < -1e-12) or np.any(s > 1.0 + 1e-12):
            bad = s[~(np.isfinite(s) & (s >= -1e-12) & (s <= 1.0 + 1e-12))][0]
            raise ConfigError(f"path position s = {bad} is outside the valid range [0, 1].")
        return np.clip(s, 0.0, 1.0)

    def evaluate(self, s, phase: str | None = None):
        """Generalized coordinates and their s-derivatives.

        Parameters
        ----------
        s : array_like, shape (N,)
            Path positions in [0, 1].
        phase : str, optional
            Use this phase's formulas (``"DSP"``, ``"SSP_FF"``, ``"SSP_FR"``), for example to
            evaluate a boundary from either side. By default each s uses the phase it lies in
            (a boundary belongs to the later phase).

        Returns
        -------
        q, dq, ddq : ndarray, shape (N, 11)
            q(s) [m, rad], q'(s) = dq/ds and q''(s) = d²q/ds², coordinates in the order of
            :data:`COORDINATES`.
        """
        s = self._validate_s(s)
        out = [np.empty((s.size, len(COORDINATES))) for _ in range(3)]
        if phase is not None:
            if phase not in PHASES:
                raise ConfigError(f"phase = {phase!r} is not one of {PHASES}.")
            groups = [(phase, np.ones(s.size, dtype=bool))]
        else:
            idx = self.phase_of(s)
            groups = [(name, idx == i) for i, name in enumerate(PHASES)]
        for name, mask in groups:
            if not np.any(mask):
                continue
            raw = self._raw(name, s[mask])
            for j, coord in enumerate(COORDINATES):
                jet = raw[coord]
                out[0][mask, j] = jet.v
                out[1][mask, j] = jet.d1
                out[2][mask, j] = jet.d2
        return tuple(out)

    def phase(self, name: str) -> PhasePath:
        """The :class:`PhasePath` of one phase."""
        for pname, a, b in self.phases:
            if pname == name:
                return PhasePath(pname, a, b, self)
        raise ConfigError(f"phase = {name!r} is not one of {PHASES}.")

    def q(self, s, phase: str | None = None) -> np.ndarray:
        """q(s), shape (N, 11) [m, rad]."""
        return self.evaluate(s, phase)[0]

    def joint_angles(self, s, deriv: int = 0, phase: str | None = None) -> dict:
        """Anatomical joint angles (Anderson 2007 convention) or their s-derivatives.

        Parameters
        ----------
        s : array_like, shape (N,)
            Path positions in [0, 1].
        deriv : {0, 1, 2}
            0: angles [rad]; 1: d/ds [rad]; 2: d²/ds² [rad].

        Returns
        -------
        dict of str to ndarray, shape (N,)
            For ``hip_r, knee_r, ankle_r, toe_r, hip_l, knee_l, ankle_l, toe_l``: hip and knee
            flexion, ankle and toe dorsiflexion positive.
        """
        if deriv not in (0, 1, 2):
            raise ConfigError(f"deriv = {deriv!r} is not one of 0, 1, 2.")
        q = self.evaluate(s, phase)[deriv]
        return joint_angles_from_q(q, offsets=deriv == 0)

    def landmarks(self, s, phase: str | None = None) -> dict:
        """Positions of the body's landmarks.

        Returns
        -------
        dict of str to ndarray, shape (N, 2)
            World (x, z) [m] of ``hip``, ``shoulder``, ``knee_*``, ``ankle_*``, ``heel_*``,
            ``toe_*`` (toe joint) and ``tip_*`` (toe tip), for ``*`` in ``r``, ``l``.
        """
        return landmark_positions(self.subject, self.q(s, phase))

    def summary(self) -> str:
        """A human-readable summary: phases, step length, joint ranges."""
        s = np.linspace(0.0, 1.0, 1001)
        ang = self.joint_angles(s)
        z = self.q(s)[:, 1]
        lines = [
            f"step path of a {self.subject.sex} subject ({self.subject.age_group}), "
            f"{self.subject.mass:.1f} kg, {self.subject.height:.2f} m, pattern "
            f"{getattr(self.pattern, 'name', '?')}",
            f"  step length D_s = {self.step_length:.4f} m (pattern's own: "
            f"{self.pattern_step_length:.4f} m; paper: 0.70 m)",
            f"  phases: DSP [0, {self._sc1:.4f}], SSP_FF [{self._sc1:.4f}, {self._sc2:.4f}], "
            f"SSP_FR [{self._sc2:.4f}, 1]   (paper: s_c1 = 0.21, s_c2 = 0.58)",
            f"  hip height: {z.min():.4f} .. {z.max():.4f} m",
            "  joint ranges over the step [deg]:",
        ]
        for name in JOINTS:
            a = np.degrees(ang[name])
            lines.append(f"    {name:8s} {a.min():8.2f} .. {a.max():8.2f}")
        return "\n".join(lines)


def _d(jet: Jet):
    return jet.d1, jet.d2


def joint_angles_from_q(q: np.ndarray, offsets: bool = True) -> dict:
    """Anatomical joint angles from coordinates (or their derivatives when ``offsets=False``).

    Parameters
    ----------
    q : ndarray, shape (N, 11)
        Coordinates (or their s- or time-derivatives).
    offsets : bool
        Add the constant offsets (True for angles, False for derivatives).

    Returns
    -------
    dict of str to ndarray, shape (N,)
    """
    q = np.atleast_2d(q)
    c_hip = math.pi if offsets else 0.0
    c_ank = -0.5 * math.pi if offsets else 0.0
    out = {}
    for side, base in (("r", 3), ("l", 7)):
        thigh, shank, foot, toe = (q[:, base + k] for k in range(4))
        out[f"hip_{side}"] = thigh - q[:, 2] + c_hip
        out[f"knee_{side}"] = thigh - shank
        out[f"ankle_{side}"] = foot - shank + c_ank
        out[f"toe_{side}"] = toe - foot
    return {name: out[name] for name in JOINTS}


def landmark_positions(subject, q: np.ndarray) -> dict:
    """World positions of the landmarks for configurations q, shape (N, 11) -> (N, 2) each."""
    q = np.atleast_2d(q)
    seg, foot = subject.segments, subject.foot
    hip = q[:, 0:2]

    def e(theta):
        return np.stack([np.cos(theta), np.sin(theta)], axis=-1)

    def body(origin, theta, a, b):
        c, s_ = np.cos(theta), np.sin(theta)
        return origin + np.stack([a * c - b * s_, a * s_ + b * c], axis=-1)

    out = {"hip": hip, "shoulder": hip + seg["trunk"].length * e(q[:, 2])}
    for side, base in (("r", 3), ("l", 7)):
        knee = hip + seg[f"thigh_{side}"].length * e(q[:, base])
        ankle = knee + seg[f"shank_{side}"].length * e(q[:, base + 1])
        heel = body(ankle, q[:, base + 2], -foot.heel_back, -foot.ankle_height)
        toe = body(ankle, q[:, base + 2], foot.toe_forward, -foot.ankle_height)
        tip = toe + foot.toe_length * e(q[:, base + 3])
        out.update(
            {
                f"knee_{side}": knee,
                f"ankle_{side}": ankle,
                f"heel_{side}": heel,
                f"toe_{side}": toe,
                f"tip_{side}": tip,
            }
        )
    return out


def _valid_range(subject, pattern, k_max: float = 3.0, rear_toe="flat") -> tuple[float, float]:
    """Approximate valid step-length interval, by bisection on path validity."""
    ref = StepPath(subject, pattern, None, validate=False, rear_toe=rear_toe)
    d0 = ref.pattern_step_length
    if ref._check():
        return (float("nan"), float("nan"))

    def ok(length: float) -> bool:
        ref._setup(length)
        return not ref._check()

    def edge(lo: float, hi: float) -> float:  # lo valid, hi invalid
        for _ in range(VALID_RANGE_BISECTIONS):
            mid = 0.5 * (lo + hi)
            if ok(mid):
                lo = mid
            else:
                hi = mid
        return lo

    low = edge(d0, 0.05 * d0) if not ok(0.05 * d0) else 0.05 * d0
    high = edge(d0, k_max * d0) if not ok(k_max * d0) else k_max * d0
    return low, high


def step_path(
    subject=None, pattern=None, step_length: float | None = None, *, rear_toe: str = "flat"
) -> StepPath:
    """Build the prescribed path of one step.

    Parameters
    ----------
    subject : Subject, optional
        Defaults to :meth:`Subject.default`.
    pattern : GaitPattern or str or path-like, optional
        The normal pattern of motion; a built-in name (``"winter2009"``, the default, or
        ``"winter1991"``) or a CSV file (see :func:`topp_human.pattern.load_pattern`).
    step_length : float, optional
        D_s [m], the hip's forward travel in one step. By default the pattern's own step
        length on this subject: the hip progress over the stance foot implied by the pattern's
        angles and the subject's segment lengths (0.7 m in the paper, whose pattern and
        subject differ; the default subject with the Winter 2009 pattern gives about 0.66 m).
    rear_toe : {"flat", "rolling"}, default "flat"
        The rear foot's contact in DSP. ``"flat"``: the paper's model, the rear toe link flat
        on the ground with its toe joint fixed (the hip is lowered where the rear leg cannot
        reach). ``"rolling"``: the rear toe link rolls about its fixed tip, from flat at heel
        strike to :data:`ROLLING_TOE_ANGLE` at toe-off, as the rear foot does in Winter's data;
        the rear contact is then the tip alone (``docs/step-path.md``).

    Returns
    -------
    StepPath

    Notes
    -----
    The task-space trajectories (Section 3.2) are: trunk angle (its half-cycle-periodic part,
    so every step is the same), both foot angles, hip x through Eq. 22, and for the stance leg
    the knee flexion, from which the hip height follows with the stance contact fixed; the rear
    leg in DSP is closed by inverse kinematics; the swing leg follows the pattern's hip and knee
    angles. Where the pattern's data do not close exactly on this subject's segments (they were
    measured on another body), smooth corrections make the step consistent: the front foot is
    blended to flat by left toe-off and the heel rises from flat at heel-off (both with zero
    angular velocity), the swing leg's hip and knee start where DSP ended and land as the mirror
    of the step's start, the stance knee ends as the mirror of the rear knee at s = 0, and the
    swing toe relaxes from its toe-off dorsiflexion. The step's end is then the mirror of its
    start, so steps repeat.

    A requested ``step_length`` scales the hip's horizontal travel relative to the stance foot
    by ``step_length / pattern_step_length`` (the hip's position at heel strike and its travel
    over the step), keeps the pattern's knee, trunk and foot angles and timing in s, and moves
    the rear foot to ``x = c4 - step_length``; the hip height, thigh angles and the rear leg
    adapt. Step lengths a leg cannot reach raise :class:`~topp_human.errors.PathError` with the
    valid range.
    """
    from ..pattern import GaitPattern, load_pattern
    from ..subject import Subject

    if subject is None:
        subject = Subject.default()
    elif not isinstance(subject, Subject):
        raise ConfigError(
            f"subject = {subject!r} must be a topp_human.Subject (or None for the default "
            "subject), e.g. Subject(mass=70.0, height=1.70, sex='male', age_group='18-25')."
        )
    if not isinstance(pattern, GaitPattern):
        pattern = load_pattern(pattern)  # a name, a path, or None; ConfigError otherwise
    return StepPath(subject, pattern, step_length, rear_toe=rear_toe)
