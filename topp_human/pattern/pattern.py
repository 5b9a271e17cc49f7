r"""Prescribed normal pattern of motion over one gait cycle (paper, Sect. 2.2 and 3.1).

The pattern describes the RIGHT leg over one gait cycle that starts at right heel strike
(:math:`\varphi = 0`). The left leg is assumed to follow the same pattern half a cycle
later: ``left(phi) = right(phi + 0.5)``. Every channel is a :class:`FourierSeries` of the
cycle fraction, in SI units and radians.

Sign conventions (all angles in the sagittal plane, walking direction +x, y up):

``hip``
    hip flexion + (thigh relative to the trunk) [rad].
``knee``
    knee flexion + [rad].
``ankle``
    ankle dorsiflexion + (plantarflexion -) [rad].
``trunk``
    absolute trunk angle, counter-clockwise from +x; pi/2 = upright, > pi/2 leaning back
    [rad].
``foot``
    right foot-to-ground angle; 0 = sole flat, + = toes up, - = heel raised [rad].
``hip_height``
    (optional) hip height above the ground [m].
``forward_speed``
    (optional) forward (walking-direction, +x) speed of the body [m/s], > 0: the pace of
    the pattern, which the step path uses to time its postures.

Gait events, as cycle fractions of the right-leg cycle (see :class:`GaitPattern`):

=====================  =======================================  ======================
event                  value                                    paper (one step)
=====================  =======================================  ======================
right heel strike      0                                        start of DSP, s = 0
left toe-off           ``right_toe_off - 0.5``                  end of DSP, s = s_c1
right heel-off         detected (foot angle < -threshold)       SSP_FF -> SSP_FR
left heel strike       0.5                                      end of the step, s = 1
right toe-off          ``right_toe_off``
=====================  =======================================  ======================
"""

from __future__ import annotations

import logging
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from types import MappingProxyType

import numpy as np
from numpy.typing import ArrayLike
from scipy.optimize import brentq

from topp_human.errors import ConfigError, PatternError
from topp_human.pattern.fourier import DEFAULT_ORDER, FourierSeries

__all__ = [
    "GaitPattern",
    "FootFlat",
    "find_foot_flat",
    "detect_heel_off",
    "CHANNELS",
    "OPTIONAL_CHANNELS",
    "HEEL_OFF_THRESHOLD",
    "FOOT_FLAT_RATE_TOL",
    "CLOSURE_TOL_ANGLE",
    "CLOSURE_TOL_HEIGHT",
    "CLOSURE_TOL_SPEED",
    "FORWARD_SPEED_RANGE",
    "UPRIGHT",
    "ANGLE_RANGES",
    "MAX_PERCENT_GAP",
]

logger = logging.getLogger(__name__)

#: Channels that are angles [rad]; every pattern has them.
ANGLE_CHANNELS = ("hip", "knee", "ankle", "trunk", "foot")
#: Channels a pattern may lack (None): hip height [m] and forward speed [m/s].
OPTIONAL_CHANNELS = ("hip_height", "forward_speed")
#: Channel names, in the order of :attr:`GaitPattern.channels` (which holds the optional
#: ones only when present).
CHANNELS = ANGLE_CHANNELS + OPTIONAL_CHANNELS

#: Absolute trunk angle of an upright trunk [rad] (counter-clockwise from +x).
UPRIGHT = np.pi / 2.0
#: Heel-off threshold: the heel is off once the foot-to-ground angle is below -2 deg [rad].
HEEL_OFF_THRESHOLD = float(np.radians(2.0))
#: Foot-flat detection: the foot is flat where |d(foot angle)/d(phi)| <= 0.25 rad per cycle
#: (about 0.25 rad/s at a 1-s cycle, i.e. 0.14 deg per 1 % of the cycle) [rad/cycle].
FOOT_FLAT_RATE_TOL = 0.25
#: A user-supplied foot-to-ground angle must average within 5 deg of 0 while flat [rad].
FOOT_FLAT_ZERO_TOL = float(np.radians(5.0))
#: Largest accepted mismatch of an angle between the 0 % and 100 % samples [rad].
CLOSURE_TOL_ANGLE = float(np.radians(5.0))
#: Largest accepted mismatch of the hip height between the 0 % and 100 % samples [m].
CLOSURE_TOL_HEIGHT = 0.01
#: Largest accepted mismatch of the forward speed between the 0 % and 100 % samples [m/s]
#: (about 7 % of a normal walking speed; the Winter 2009 stride closes within 0.027 m/s).
CLOSURE_TOL_SPEED = 0.1
#: Plausible range of the absolute trunk angle [rad] (45 deg to 135 deg).
TRUNK_RANGE = (float(np.radians(45.0)), float(np.radians(135.0)))
#: Plausible range of the hip height [m].
HIP_HEIGHT_RANGE = (0.2, 3.0)
#: Plausible range of the forward speed of walking [m/s], both ends excluded: the body
#: never stops or moves back within a normal stride, and 5 m/s (18 km/h) is a fast run; a
#: value above is most likely in km/h.
FORWARD_SPEED_RANGE = (0.0, 5.0)
#: Grid on which a forward-speed series is checked to stay in FORWARD_SPEED_RANGE.
_SPEED_CHECK_GRID = 1000
#: Plausible ranges of the joint angles over a gait cycle [rad] (hip flexion, knee flexion,
#: ankle dorsiflexion). Normal walking stays well inside (Winter 2009: hip -6..23 deg, knee
#: -3..67, ankle -20..7); a sample outside is a sign or unit error (for example knee extension
#: given as positive). The trunk and foot angles have their own checks (TRUNK_RANGE, the
#: foot's flat-stance mean).
ANGLE_RANGES = {
    "hip": (float(np.radians(-60.0)), float(np.radians(100.0))),
    "knee": (float(np.radians(-30.0)), float(np.radians(130.0))),
    "ankle": (float(np.radians(-70.0)), float(np.radians(60.0))),
}
#: Largest gap between consecutive samples (around the cycle, 100 % back to 0 %) [% of the
#: cycle]: the Fourier fit of a cycle with a larger hole is not determined by the data there.
MAX_PERCENT_GAP = 25.0
#: An angle column in degrees whose max |value| is below this is taken to be in radians.
DEG_LOOKS_LIKE_RAD = 2.0
#: Number of grid points per cycle used to bracket event roots before refining them.
_EVENT_GRID_PER_CYCLE = 4000
#: Where to find each optional channel (for the message of a missing one).
_OPTIONAL_SOURCES = {
    "hip_height": "the built-in 'winter2009', or a CSV file with a hip_height_m column",
    "forward_speed": (
        "the built-in 'winter2009' or 'winter1991', or a CSV file with a forward_speed_m_s column"
    ),
}


def _check_speed_series(series: FourierSeries, where: str = "") -> None:
    """Raise PatternError unless a forward-speed series stays inside FORWARD_SPEED_RANGE.

    Parameters
    ----------
    series : FourierSeries
        Forward speed [m/s] as a function of the cycle fraction.
    where : str, optional
        Prefix of the error message.
    """
    lo, hi = FORWARD_SPEED_RANGE
    phi = np.linspace(0.0, 1.0, _SPEED_CHECK_GRID, endpoint=False)
    values = np.asarray(series(phi))
    bad = np.flatnonzero((values <= lo) | (values >= hi))
    if bad.size:
        i = int(bad[np.argmax(np.abs(values[bad] - 0.5 * (lo + hi)))])
        raise PatternError(
            f"{where}the forward speed reaches {values[i]:.4g} m/s at {100 * phi[i]:.1f} % of "
            f"the cycle, outside the plausible range ({lo:g}, {hi:g}) m/s of walking: the body "
            "must move forward throughout the stride. Give the speed in m/s, positive in the "
            "walking direction."
        )


# ---------------------------------------------------------------------------------- events
def _check_events(right_toe_off: float, right_heel_off: float, where: str = "") -> None:
    """Raise PatternError unless 0 < left TO < right HO < 0.5 < right TO < 1."""
    left_toe_off = right_toe_off - 0.5
    ok = 0.0 < left_toe_off < right_heel_off < 0.5 < right_toe_off < 1.0
    if not (np.isfinite(right_toe_off) and np.isfinite(right_heel_off) and ok):
        raise PatternError(
            f"{where}gait events out of order: need 0 < left_toe_off < right_heel_off < 0.5 "
            f"(left heel strike) < right_toe_off < 1, got right_toe_off={right_toe_off:.4f} "
            f"(left_toe_off={left_toe_off:.4f}), right_heel_off={right_heel_off:.4f} "
            "(cycle fractions from right heel strike). Check the toe-off / heel-off values "
            "(given in percent in files) and that the cycle starts at right heel strike."
        )


def _check_toe_off(right_toe_off: float, where: str = "") -> None:
    """Raise PatternError unless 0.5 < right_toe_off < 1 (heel-off still unknown)."""
    if not (np.isfinite(right_toe_off) and 0.5 < right_toe_off < 1.0):
        raise PatternError(
            f"{where}right toe-off at {100 * right_toe_off:g} % of the cycle is out of range: "
            "it must lie after left heel strike (50 %) and before the next right heel strike "
            "(100 %); normal walking: about 60 %."
        )


@dataclass(frozen=True)
class FootFlat:
    """Flat-foot part of mid-stance found on a (raw) foot angle series.

    Attributes
    ----------
    start, end : float
        Cycle fractions where the flat interval begins and ends.
    reference : float
        Mean of the series over the interval (the foot angle when flat) [rad].
    """

    start: float
    end: float
    reference: float


def find_foot_flat(
    foot: FourierSeries,
    right_toe_off: float,
    rate_tol: float = FOOT_FLAT_RATE_TOL,
) -> FootFlat:
    """Find the flat-foot part of stance on a fitted foot angle.

    The flat interval is the longest contiguous part of stance, ``0 <= phi <= right_toe_off``,
    in which the fitted foot angle changes slowly, ``|d foot / d phi| <= rate_tol``. It is
    searched on a dense grid of the Fourier fit (not on the samples), so that it does not
    depend on the sampling of the data. The flat reference is the mean angle over the
    interval.

    Parameters
    ----------
    foot : FourierSeries
        Foot angle [rad] (absolute or relative: only its rate and mean are used).
    right_toe_off : float
        Right toe-off [cycle fraction], end of stance.
    rate_tol : float, optional
        Largest |d foot / d phi| counted as flat [rad/cycle], default
        :data:`FOOT_FLAT_RATE_TOL`.

    Returns
    -------
    FootFlat

    Raises
    ------
    PatternError
        If no part of stance is flat.
    """
    n = max(int(_EVENT_GRID_PER_CYCLE * right_toe_off), 50)
    phi = np.linspace(0.0, right_toe_off, n + 1)
    flat = np.abs(foot(phi, 1)) <= rate_tol
    if not np.any(flat):
        raise PatternError(
            f"no flat-foot interval in stance (0 to {right_toe_off:.3f}): the foot angle "
            f"rate never falls below {rate_tol} rad/cycle "
            f"(minimum {np.abs(foot(phi, 1)).min():.3f}). Check the foot channel (sign, "
            "units) or give the heel-off event explicitly."
        )
    # Longest run of consecutive True values.
    edges = np.diff(np.concatenate(([0], flat.astype(np.int8), [0])))
    starts = np.flatnonzero(edges == 1)
    ends = np.flatnonzero(edges == -1)  # exclusive
    k = int(np.argmax(ends - starts))
    run = slice(starts[k], ends[k])
    return FootFlat(
        start=float(phi[starts[k]]),
        end=float(phi[ends[k] - 1]),
        reference=float(np.mean(foot(phi[run]))),
    )


def detect_heel_off(
    foot: FourierSeries,
    start: float,
    stop: float,
    threshold: float = HEEL_OFF_THRESHOLD,
) -> float:
    """Find heel-off: the first phase after `start` where the foot angle falls below -threshold.

    The crossing is bracketed on a dense grid of the fitted series and refined by Brent's
    root finding on the series itself, so the result satisfies
    ``foot(phi_ho) == -threshold`` to about 1e-12.

    Parameters
    ----------
    foot : FourierSeries
        Foot-to-ground angle [rad], 0 = sole flat, negative = heel raised.
    start, stop : float
        Search interval [cycle fraction]: from the start of the flat-foot interval to toe-off.
    threshold : float, optional
        Heel-off threshold [rad] (> 0), default :data:`HEEL_OFF_THRESHOLD` (2 deg).

    Returns
    -------
    float
        Heel-off [cycle fraction].

    Raises
    ------
    PatternError
        If the angle does not cross -threshold downwards in ``[start, stop]``.
    """
    if not (np.isfinite(threshold) and threshold > 0.0):
        raise ConfigError(f"heel_off_threshold must be > 0 [rad], got {threshold!r}.")
    n = max(int(_EVENT_GRID_PER_CYCLE * (stop - start)), 50)
    phi = np.linspace(start, stop, n + 1)
    g = np.asarray(foot(phi)) + threshold
    down = np.flatnonzero((g[:-1] >= 0.0) & (g[1:] < 0.0))
    if down.size == 0:
        raise PatternError(
            f"heel-off not found: the foot-to-ground angle does not fall below "
            f"-{np.degrees(threshold):.2f} deg between foot-flat (phi={start:.3f}) and toe-off "
            f"(phi={stop:.3f}); its minimum there is {np.degrees(g.min() - threshold):.2f} deg. "
            "Lower heel_off_threshold or give right_heel_off explicitly."
        )
    j = int(down[0])
    if g[j] == 0.0:
        return float(phi[j])
    return float(brentq(lambda p: foot(p) + threshold, phi[j], phi[j + 1], xtol=1e-14))


# ---------------------------------------------------------------------------------- pattern
@dataclass(frozen=True)
class GaitPattern:
    """Normal pattern of motion of the right leg over one gait cycle, plus gait events.

    The cycle starts at right heel strike (``phi = 0``); the left leg follows the same
    pattern half a cycle later. See the module docstring for the sign conventions.

    Parameters
    ----------
    hip, knee, ankle : FourierSeries
        Right hip flexion, knee flexion, ankle dorsiflexion [rad] as functions of phi.
    trunk : FourierSeries
        Absolute trunk angle [rad], counter-clockwise from +x (pi/2 = upright).
    foot : FourierSeries
        Right foot-to-ground angle [rad] (0 = flat, + = toes up).
    right_toe_off : float
        Right toe-off [cycle fraction], in (0.5, 1).
    right_heel_off : float
        Right heel-off [cycle fraction], in (right_toe_off - 0.5, 0.5).
    hip_height : FourierSeries or None, optional
        Hip height [m], if the source has it.
    forward_speed : FourierSeries or None, optional
        Forward (walking-direction) speed of the body over the cycle [m/s], positive
        forward, if the source has it: the pace of the pattern, i.e. how fast the body moves
        forward at each phase. Keyword-only (so the positional order of the other fields is
        unchanged). It must stay inside :data:`FORWARD_SPEED_RANGE`, (0, 5) m/s.
    name : str, optional
        Short name of the pattern.
    source : str, optional
        Provenance text (data source, processing).
    cycle_duration : float or None, optional
        Duration of the gait cycle of the source data [s], if known.
    speed : float or None, optional
        Walking speed of the source data [m/s], if known.
    heel_off_threshold : float, optional
        Threshold used (or that would be used) to detect heel-off [rad].
    foot_flat_reference : float, optional
        Angle subtracted from the source's foot angle to make it 0 when flat [rad]
        (0 if the source gave a foot-to-ground angle).
    foot_flat_interval : tuple of float or None, optional
        (start, end) of the flat-foot interval found in stance [cycle fraction].
    fit_rms : mapping, optional
        RMS residual of the Fourier fit per channel, in the channel's SI unit. For a derived
        channel (a foot angle computed from the joint angles, a forward speed integrated from
        ground reactions) it is the RMS difference from the same quantity derived from the
        samples. Not part of equality.

    Raises
    ------
    PatternError
        If the events are not ordered as 0 < left_toe_off < right_heel_off < 0.5 <
        right_toe_off < 1, or the forward speed leaves (0, 5) m/s.
    """

    hip: FourierSeries
    knee: FourierSeries
    ankle: FourierSeries
    trunk: FourierSeries
    foot: FourierSeries
    right_toe_off: float
    right_heel_off: float
    hip_height: FourierSeries | None = None
    forward_speed: FourierSeries | None = field(default=None, kw_only=True)
    name: str = "custom"
    source: str = ""
    cycle_duration: float | None = None
    speed: float | None = None
    heel_off_threshold: float = HEEL_OFF_THRESHOLD
    foot_flat_reference: float = 0.0
    foot_flat_interval: tuple[float, float] | None = None
    fit_rms: Mapping[str, float] = field(default_factory=dict, compare=False, hash=False)

    def __post_init__(self) -> None:
        """Validate the channels, the event order and the metadata."""
        for name in CHANNELS:
            value = getattr(self, name)
            if value is None and name in OPTIONAL_CHANNELS:
                continue
            if not isinstance(value, FourierSeries):
                kind = "a FourierSeries or None" if name in OPTIONAL_CHANNELS else "a FourierSeries"
                raise ConfigError(f"GaitPattern.{name} must be {kind}, got {type(value).__name__}.")
        if self.forward_speed is not None:
            _check_speed_series(self.forward_speed, f"pattern {self.name!r}: ")
        object.__setattr__(self, "right_toe_off", float(self.right_toe_off))
        object.__setattr__(self, "right_heel_off", float(self.right_heel_off))
        _check_events(self.right_toe_off, self.right_heel_off, where=f"pattern {self.name!r}: ")
        for attr, unit in (("cycle_duration", "s"), ("speed", "m/s")):
            value = getattr(self, attr)
            if value is not None and not (np.isfinite(value) and value > 0):
                raise ConfigError(
                    f"GaitPattern.{attr} must be None or > 0 [{unit}], got {value!r}."
                )
        object.__setattr__(self, "fit_rms", MappingProxyType(dict(self.fit_rms)))

    # -------------------------------------------------------------- channels and events
    @property
    def channels(self) -> Mapping[str, FourierSeries]:
        """Read-only mapping channel name -> FourierSeries, in the order of :data:`CHANNELS`.

        The optional channels (:data:`OPTIONAL_CHANNELS`: ``hip_height``,
        ``forward_speed``) are included only if present.
        """
        out = {name: getattr(self, name) for name in CHANNELS}
        return MappingProxyType({name: value for name, value in out.items() if value is not None})

    @property
    def right_heel_strike(self) -> float:
        """Right heel strike [cycle fraction]: 0 by definition."""
        return 0.0

    @property
    def left_heel_strike(self) -> float:
        """Left heel strike [cycle fraction]: 0.5 (symmetric gait)."""
        return 0.5

    @property
    def left_toe_off(self) -> float:
        """Left toe-off [cycle fraction]: ``right_toe_off - 0.5`` (end of double support)."""
        return self.right_toe_off - 0.5

    @property
    def left_heel_off(self) -> float:
        """Left heel-off [cycle fraction]: ``right_heel_off + 0.5``."""
        return self.right_heel_off + 0.5

    def evaluate(
        self, channel: str, phi: ArrayLike, deriv: int = 0, leg: str = "r"
    ) -> np.ndarray | float:
        """Evaluate a channel or its derivative with respect to the cycle fraction.

        Parameters
        ----------
        channel : str
            One of :data:`CHANNELS`: ``"hip", "knee", "ankle", "trunk", "foot"``, or an
            optional channel the pattern has, ``"hip_height"``, ``"forward_speed"``.
        phi : array_like, any shape
            Cycle fraction of the right-leg cycle (periodic with period 1).
        deriv : int, optional
            Derivative order w.r.t. phi (0 to 3 used by the library) [unit / cycle**deriv].
        leg : {"r", "l"}, optional
            ``"l"`` evaluates the channel half a cycle later, ``y(phi + 0.5)``: the left leg
            under the symmetric-gait assumption (for the whole-body channels ``trunk``,
            ``hip_height`` and ``forward_speed`` it is the value in the mirrored step).

        Returns
        -------
        ndarray or float
            Same shape as `phi`, in [rad] (angles), [m] (hip height) or [m/s] (forward
            speed) per cycle**deriv.

        Raises
        ------
        ConfigError
            If `channel` is not one of :data:`CHANNELS`, or `leg` is not "r" or "l".
        PatternError
            If the pattern lacks the optional `channel`.
        """
        if channel not in CHANNELS:
            raise ConfigError(
                f"unknown gait-pattern channel {channel!r}; valid channels: {', '.join(CHANNELS)}."
            )
        series = getattr(self, channel)
        if series is None:
            raise PatternError(
                f"pattern {self.name!r} has no {channel!r} channel (it has: "
                f"{', '.join(self.channels)}); use a pattern that has it: "
                f"{_OPTIONAL_SOURCES[channel]}."
            )
        if leg not in ("r", "l"):
            raise ConfigError(f"leg must be 'r' or 'l', got {leg!r}.")
        phi_arr = np.asarray(phi, dtype=float)
        if leg == "l":
            phi_arr = phi_arr + 0.5
        return series(phi_arr, deriv)

    # -------------------------------------------------------------- construction
    @classmethod
    def from_samples(
        cls,
        percent: ArrayLike,
        *,
        hip: ArrayLike,
        knee: ArrayLike,
        ankle: ArrayLike,
        trunk: ArrayLike | None = None,
        foot: ArrayLike | None = None,
        hip_height: ArrayLike | None = None,
        forward_speed: ArrayLike | None = None,
        right_toe_off: float,
        right_heel_off: float | None = None,
        units: str = "deg",
        order: int = DEFAULT_ORDER,
        heel_off_threshold: float = HEEL_OFF_THRESHOLD,
        name: str = "custom",
        source: str = "",
        cycle_duration: float | None = None,
        speed: float | None = None,
    ) -> GaitPattern:
        """Build a pattern from samples of the right leg over one gait cycle.

        Parameters
        ----------
        percent : array_like, shape (N,)
            Gait-cycle percent of each sample, strictly increasing in [0, 100], 0 = right heel
            strike. If both 0 and 100 are present, the 100 % sample is used only to check
            that the cycle closes (within :data:`CLOSURE_TOL_ANGLE` = 5 deg,
            :data:`CLOSURE_TOL_HEIGHT` = 1 cm and :data:`CLOSURE_TOL_SPEED` = 0.1 m/s) and is
            then dropped.
        hip, knee, ankle : array_like, shape (N,)
            Hip flexion +, knee flexion +, ankle dorsiflexion + [`units`].
        trunk : array_like, shape (N,), optional
            Absolute trunk angle, 90 deg = upright, > 90 deg leaning back [`units`]. If
            omitted the trunk is upright (pi/2) throughout.
        foot : array_like, shape (N,), optional
            Right foot-to-ground angle, 0 = sole flat, + = toes up [`units`]. If omitted it
            is derived from the joint angles, ``hip - knee + ankle + (trunk - pi/2)``, minus
            its mean over the flat-foot part of stance (see :func:`find_foot_flat`).
        hip_height : array_like, shape (N,), optional
            Hip height above the ground [m] (never scaled by `units`).
        forward_speed : array_like, shape (N,), optional
            Forward (walking-direction) speed of the body [m/s], in (0, 5), positive forward
            (never scaled by `units`): the pace of the pattern.
        right_toe_off : float
            Right toe-off [% of the cycle], in (50, 100).
        right_heel_off : float, optional
            Right heel-off [% of the cycle]. If omitted it is detected: the first phase
            after foot-flat at which the fitted foot angle falls below -heel_off_threshold.
        units : {"deg", "rad"}, optional
            Unit of all angle arrays.
        order : int, optional
            Order of the Fourier fits (default 8).
        heel_off_threshold : float, optional
            Heel-off threshold [rad], default 2 deg.
        name, source : str, optional
            Name and provenance text.
        cycle_duration : float, optional
            Gait-cycle duration [s].
        speed : float, optional
            Walking speed [m/s].

        Returns
        -------
        GaitPattern

        Raises
        ------
        PatternError
            On missing or non-finite samples, a bad percent axis, too few samples,
            implausible units, a cycle that does not close, or events out of order.
        """
        if units not in ("deg", "rad"):
            raise ConfigError(f"units must be 'deg' or 'rad', got {units!r}.")
        raw = {"hip": hip, "knee": knee, "ankle": ankle, "trunk": trunk, "foot": foot}
        angles = {
            key: None if value is None else to_radians(value, units, key)
            for key, value in raw.items()
        }
        height = None if hip_height is None else _finite_column(hip_height, "hip_height")
        pace = None if forward_speed is None else _finite_column(forward_speed, "forward_speed")
        toe_off = percent_event(right_toe_off, "right_toe_off")
        heel_off = (
            None if right_heel_off is None else percent_event(right_heel_off, "right_heel_off")
        )
        return build_pattern(
            percent,
            angles["hip"],
            angles["knee"],
            angles["ankle"],
            trunk=angles["trunk"],
            foot=angles["foot"],
            hip_height=height,
            forward_speed=pace,
            right_toe_off=toe_off,
            right_heel_off=heel_off,
            foot_is_relative=True,
            order=order,
            heel_off_threshold=heel_off_threshold,
            name=name,
            source=source,
            cycle_duration=cycle_duration,
            speed=speed,
        )


# ---------------------------------------------------------------------------------- helpers
def percent_event(value: float, label: str) -> float:
    """Convert an event given in percent of the cycle to a cycle fraction.

    Parameters
    ----------
    value : float
        Event [% of the cycle], in [0, 100).
    label : str
        Name used in error messages.

    Returns
    -------
    float
        Cycle fraction in [0, 1).
    """
    try:
        v = float(value)
    except (TypeError, ValueError) as exc:
        raise PatternError(f"{label} must be a number in percent, got {value!r}.") from exc
    if not (np.isfinite(v) and 0.0 <= v < 100.0):
        raise PatternError(
            f"{label} = {value!r} is out of range: give it in percent of the gait cycle, "
            "0 <= value < 100 (counted from right heel strike)."
        )
    if 0.0 < v <= 1.0:
        raise PatternError(
            f"{label} = {v} looks like a cycle fraction; events are given in percent of the "
            f"gait cycle (e.g. {100 * v:g}). Multiply by 100."
        )
    return v / 100.0


def to_radians(values: ArrayLike, unit: str, label: str, where: str = "") -> np.ndarray:
    """Convert an angle column to radians, rejecting values that look like the other unit.

    Parameters
    ----------
    values : array_like, shape (N,)
        Angles in `unit`.
    unit : {"deg", "rad"}
        Declared unit.
    label : str
        Column name used in error messages.
    where : str, optional
        Prefix of error messages (e.g. the file name).

    Returns
    -------
    ndarray, shape (N,)
        Angles [rad].

    Raises
    ------
    PatternError
        If a degree column has max |value| < 2 (it is almost surely in radians: the joint
        angles of a gait cycle span tens of degrees) or a radian column has a value with
        |value| > 2 pi (it is in degrees), or if a value is not finite.
    """
    arr = _finite_column(values, label, where)
    peak = float(np.max(np.abs(arr))) if arr.size else 0.0
    if unit == "deg":
        if peak < DEG_LOOKS_LIKE_RAD:
            raise PatternError(
                f"{where}column {label!r} is declared in degrees but max |value| = {peak:.3f} < "
                f"{DEG_LOOKS_LIKE_RAD}: it looks like radians (a gait cycle moves the knee by "
                "about 60 deg). Convert it to degrees or declare it in radians (_rad)."
            )
        return np.radians(arr)
    if peak > 2.0 * np.pi:
        raise PatternError(
            f"{where}column {label!r} is declared in radians but max |value| = {peak:.3f} > "
            "2*pi: it looks like degrees. Convert it to radians or declare it in degrees (_deg)."
        )
    return arr


def _finite_column(values: ArrayLike, label: str, where: str = "") -> np.ndarray:
    try:
        arr = np.asarray(values, dtype=float)
    except (TypeError, ValueError) as exc:
        raise PatternError(f"{where}column {label!r} must be numeric: {exc}") from exc
    if arr.ndim != 1:
        raise PatternError(
            f"{where}column {label!r} must be one-dimensional, got shape {arr.shape}."
        )
    bad = np.flatnonzero(~np.isfinite(arr))
    if bad.size:
        i = int(bad[0])
        raise PatternError(
            f"{where}column {label!r}, sample {i}: value {arr[i]} is not finite; fill or remove "
            "the sample."
        )
    return arr


def _check_percent(percent: np.ndarray, rows: Sequence[str], where: str) -> None:
    bad = np.flatnonzero(~np.isfinite(percent))
    if bad.size:
        i = int(bad[0])
        raise PatternError(f"{where}cycle_percent, {rows[i]}: value {percent[i]} is not finite.")
    out = np.flatnonzero((percent < 0.0) | (percent > 100.0))
    if out.size:
        i = int(out[0])
        raise PatternError(
            f"{where}cycle_percent, {rows[i]}: value {percent[i]:g} is outside [0, 100]; give "
            "the percent of one gait cycle counted from right heel strike."
        )
    step = np.flatnonzero(np.diff(percent) <= 0.0)
    if step.size:
        i = int(step[0]) + 1
        raise PatternError(
            f"{where}cycle_percent, {rows[i]}: value {percent[i]:g} does not increase (previous "
            f"{percent[i - 1]:g}); cycle_percent must be strictly increasing."
        )
    if percent.size > 2 and percent[-1] <= 1.0:
        raise PatternError(
            f"{where}cycle_percent runs from {percent[0]:g} to {percent[-1]:g}: it looks like a "
            "cycle fraction (0..1); give the percent of the gait cycle (0..100), i.e. multiply "
            "by 100."
        )
    if percent.size >= 2:
        gaps = np.diff(np.concatenate((percent, [percent[0] + 100.0])))
        j = int(np.argmax(gaps))
        if gaps[j] > MAX_PERCENT_GAP:
            end = percent[(j + 1) % percent.size]
            raise PatternError(
                f"{where}cycle_percent has a gap of {gaps[j]:g} % of the cycle, from "
                f"{percent[j]:g} % ({rows[j]}) to {end:g} %, larger than {MAX_PERCENT_GAP:g} %: "
                "the samples must cover the whole gait cycle (0..100 %, 0 = right heel strike). "
                "Supply the missing part of the cycle."
            )


def build_pattern(
    percent: ArrayLike,
    hip: np.ndarray,
    knee: np.ndarray,
    ankle: np.ndarray,
    *,
    trunk: np.ndarray | None,
    foot: np.ndarray | None,
    hip_height: np.ndarray | None,
    forward_speed: np.ndarray | None = None,
    right_toe_off: float,
    right_heel_off: float | None,
    foot_is_relative: bool,
    order: int = DEFAULT_ORDER,
    heel_off_threshold: float = HEEL_OFF_THRESHOLD,
    name: str = "custom",
    source: str = "",
    cycle_duration: float | None = None,
    speed: float | None = None,
    labels: Mapping[str, str] | None = None,
    rows: Sequence[str] | None = None,
    where: str = "",
) -> GaitPattern:
    """Fit the channels and find the events; the common back end of all pattern loaders.

    Parameters
    ----------
    percent : array_like, shape (N,)
        Gait-cycle percent, strictly increasing in [0, 100].
    hip, knee, ankle : ndarray, shape (N,)
        Joint angles [rad] (signs as in :class:`GaitPattern`).
    trunk : ndarray, shape (N,) or None
        Absolute trunk angle [rad]; None = upright (pi/2).
    foot : ndarray, shape (N,) or None
        Foot angle [rad]: foot-to-ground if `foot_is_relative`, else any angle that is
        constant while the foot is flat (e.g. an absolute segment angle); its flat-foot mean
        is then subtracted. None = derived from the joint angles (and then made relative).
    hip_height : ndarray, shape (N,) or None
        Hip height [m].
    forward_speed : ndarray, shape (N,) or None, optional
        Forward speed of the body [m/s], in :data:`FORWARD_SPEED_RANGE` (default None: no
        forward-speed channel).
    right_toe_off : float
        Right toe-off [cycle fraction].
    right_heel_off : float or None
        Right heel-off [cycle fraction]; None = detect.
    foot_is_relative : bool
        Whether `foot` is already a foot-to-ground angle (0 = flat).
    order, heel_off_threshold, name, source, cycle_duration, speed
        As in :meth:`GaitPattern.from_samples` (threshold in [rad]).
    labels : mapping, optional
        Channel name -> column name for error messages.
    rows : sequence of str, optional
        Row description of each sample for error messages (default ``"sample i"``).
    where : str, optional
        Prefix of every error message (e.g. the file name).

    Returns
    -------
    GaitPattern
    """
    labels = dict(labels or {})
    for key in CHANNELS:
        labels.setdefault(key, key)
    percent = np.asarray(percent, dtype=float).reshape(-1)
    rows = list(rows) if rows is not None else [f"sample {i}" for i in range(percent.size)]
    _check_percent(percent, rows, where)
    given = {"hip": hip, "knee": knee, "ankle": ankle, "trunk": trunk, "foot": foot}
    given["hip_height"] = hip_height
    given["forward_speed"] = forward_speed
    data = _sampled_channels(given, percent, labels, rows, where)
    _check_angles(data, labels, rows, where)
    _check_height_and_speed(data, labels, rows, where)
    if right_heel_off is None:
        _check_toe_off(right_toe_off, where)
    else:
        _check_events(right_toe_off, right_heel_off, where)
    keep = _one_cycle(percent, data, labels, rows, where, name)
    phi = percent[keep] / 100.0
    _check_enough_samples(phi, order, where)
    series, fit_rms = _fit_channels(phi, {k: arr[keep] for k, arr in data.items()}, order)
    foot_is_relative = foot_is_relative and "foot" in data  # one from the joints is not
    flat, reference, series["foot"] = _foot_flat(
        series["foot"], right_toe_off, right_heel_off, foot_is_relative, labels, where, name
    )
    if right_heel_off is None:  # then flat is not None: _foot_flat raised otherwise
        try:
            right_heel_off = detect_heel_off(
                series["foot"], flat.start, right_toe_off, heel_off_threshold
            )
        except PatternError as exc:
            raise PatternError(f"{where}{exc}") from exc
    return GaitPattern(
        hip=series["hip"],
        knee=series["knee"],
        ankle=series["ankle"],
        trunk=series["trunk"],
        foot=series["foot"],
        hip_height=series.get("hip_height"),
        forward_speed=series.get("forward_speed"),
        right_toe_off=right_toe_off,
        right_heel_off=right_heel_off,
        name=name,
        source=source,
        cycle_duration=cycle_duration,
        speed=speed,
        heel_off_threshold=heel_off_threshold,
        foot_flat_reference=reference,
        foot_flat_interval=None if flat is None else (flat.start, flat.end),
        fit_rms=fit_rms,
    )


def _sampled_channels(given, percent, labels, rows, where) -> dict[str, np.ndarray]:
    """The channels given (None: absent) as float arrays, one finite value per sample."""
    data = {k: np.asarray(v, dtype=float) for k, v in given.items() if v is not None}
    for key, arr in data.items():
        if arr.shape != percent.shape:
            raise PatternError(
                f"{where}column {labels[key]!r} has {arr.size} samples but cycle_percent has "
                f"{percent.size}; every column needs one value per row."
            )
        bad = np.flatnonzero(~np.isfinite(arr))
        if bad.size:
            raise PatternError(
                f"{where}column {labels[key]!r}, {rows[int(bad[0])]}: value is not finite."
            )
    return data


def _check_angles(data, labels, rows, where) -> None:
    """The joint angles in :data:`ANGLE_RANGES` and the trunk in :data:`TRUNK_RANGE` [rad]."""
    for key, (lo, hi) in ANGLE_RANGES.items():
        if key not in data:
            continue
        bad = np.flatnonzero((data[key] < lo) | (data[key] > hi))
        if bad.size:
            i = int(bad[0])
            raise PatternError(
                f"{where}column {labels[key]!r}, {rows[i]}: {key} angle "
                f"{np.degrees(data[key][i]):.2f} deg is outside the plausible range "
                f"[{np.degrees(lo):.0f}, {np.degrees(hi):.0f}] deg for walking. Check the sign "
                "convention (hip and knee flexion +, ankle dorsiflexion +) and "
                "the unit of the column."
            )
    if "trunk" in data:
        lo, hi = TRUNK_RANGE
        bad = np.flatnonzero((data["trunk"] < lo) | (data["trunk"] > hi))
        if bad.size:
            i = int(bad[0])
            raise PatternError(
                f"{where}column {labels['trunk']!r}, {rows[i]}: trunk angle "
                f"{np.degrees(data['trunk'][i]):.2f} deg is outside "
                f"[{np.degrees(lo):.0f}, {np.degrees(hi):.0f}] deg. The trunk angle is absolute "
                "(90 deg = upright, > 90 deg leaning back); if you have a tilt from vertical, "
                "add 90 deg."
            )


def _check_height_and_speed(data, labels, rows, where) -> None:
    """The hip height in :data:`HIP_HEIGHT_RANGE` [m] and the forward speed in
    :data:`FORWARD_SPEED_RANGE` [m/s], both ends excluded (with a hint at km/h)."""
    if "hip_height" in data:
        lo, hi = HIP_HEIGHT_RANGE
        bad = np.flatnonzero((data["hip_height"] <= lo) | (data["hip_height"] >= hi))
        if bad.size:
            i = int(bad[0])
            raise PatternError(
                f"{where}column {labels['hip_height']!r}, {rows[i]}: hip height "
                f"{data['hip_height'][i]:g} m is outside the plausible range ({lo}, {hi}) m. "
                "Give it in metres (not cm or mm)."
            )
    if "forward_speed" in data:
        lo, hi = FORWARD_SPEED_RANGE
        speed_data = data["forward_speed"]
        bad = np.flatnonzero((speed_data <= lo) | (speed_data >= hi))
        if bad.size:
            i = int(bad[0])
            hint = ""
            if hi <= speed_data[i] < 3.6 * hi:
                hint = (
                    f" It looks like km/h: {speed_data[i]:g} km/h is {speed_data[i] / 3.6:.4g} m/s."
                )
            elif speed_data[i] < lo:
                hint = " A negative speed: does the x axis of the data point backwards?"
            raise PatternError(
                f"{where}column {labels['forward_speed']!r}, {rows[i]}: forward speed "
                f"{speed_data[i]:g} m/s is outside the plausible range ({lo:g}, {hi:g}) m/s "
                "for walking (both ends excluded). Give it in m/s, positive in the walking "
                f"direction.{hint}"
            )


def _one_cycle(percent, data, labels, rows, where, name) -> np.ndarray:
    """The samples of one cycle, shape (N,) of bool: a 100 % sample, when there is a 0 % one,
    describes the same instant; it is checked to close the cycle (:data:`CLOSURE_TOL_ANGLE`,
    :data:`CLOSURE_TOL_HEIGHT`, :data:`CLOSURE_TOL_SPEED`) and dropped."""
    keep = np.ones(percent.size, dtype=bool)
    if percent[-1] == 100.0 and percent[0] == 0.0:
        for key, arr in data.items():
            diff = float(arr[-1] - arr[0])
            if key == "hip_height":
                tol, show = CLOSURE_TOL_HEIGHT, f"{diff:.4f} m > {CLOSURE_TOL_HEIGHT} m"
            elif key == "forward_speed":
                tol, show = CLOSURE_TOL_SPEED, f"{diff:.4f} m/s > {CLOSURE_TOL_SPEED} m/s"
            else:
                tol = CLOSURE_TOL_ANGLE
                show = f"{np.degrees(diff):.2f} deg > {np.degrees(tol):.1f} deg"
            if abs(diff) > tol:
                raise PatternError(
                    f"{where}column {labels[key]!r}: the gait cycle does not close: the value "
                    f"at 100 % ({rows[-1]}) differs from the value at 0 % ({rows[0]}) by "
                    f"{show}. The first and last rows must be consecutive right heel strikes "
                    "of one stride; check the cycle boundaries or the data."
                )
        keep[-1] = False  # duplicate of the 0 % sample
    elif percent[-1] != 100.0:
        logger.info(
            "pattern %r: no 100 %% sample, so the closure of the cycle is not checked.", name
        )
    return keep


def _check_enough_samples(phi, order, where) -> None:
    """An order-``order`` Fourier fit needs 2 order + 1 samples in one cycle (``phi``)."""
    n_needed = 2 * order + 1
    if phi.size < n_needed:
        raise PatternError(
            f"{where}too few samples: an order-{order} Fourier fit needs at least {n_needed} "
            f"samples in [0, 100) % of the cycle, got {phi.size}. Supply more rows (e.g. "
            "every 2 %) or lower the order."
        )


def _fit_channels(phi, samples, order) -> tuple[dict[str, FourierSeries], dict[str, float]]:
    """The Fourier fit of each channel sampled at the cycle fractions ``phi``, and its RMS
    residual [rad, m or m/s]; an absent trunk is upright, an absent foot angle is derived from
    the joint angles, ``hip - knee + ankle + (trunk - pi/2)`` (not yet made relative)."""
    series: dict[str, FourierSeries] = {}
    fit_rms: dict[str, float] = {}
    for key, arr in samples.items():
        series[key] = FourierSeries.fit(phi, arr, order)
        fit_rms[key] = float(np.sqrt(np.mean((series[key](phi) - arr) ** 2)))
    if "trunk" not in series:
        series["trunk"] = FourierSeries.constant(UPRIGHT, order)
        fit_rms["trunk"] = 0.0
    if "foot" not in series:
        derived = series["hip"] - series["knee"] + series["ankle"] + (series["trunk"] - UPRIGHT)
        derived_samples = samples["hip"] - samples["knee"] + samples["ankle"]
        if "trunk" in samples:
            derived_samples = derived_samples + (samples["trunk"] - UPRIGHT)
        series["foot"] = derived
        fit_rms["foot"] = float(np.sqrt(np.mean((derived(phi) - derived_samples) ** 2)))
    return series, fit_rms


def _foot_flat(foot, right_toe_off, right_heel_off, foot_is_relative, labels, where, name):
    """``(flat, reference, foot)``: the flat-foot interval of stance (:class:`FootFlat`, or
    None when a foot-to-ground angle and the heel-off are given and none is found), the foot
    angle's mean over it [rad] and the foot-to-ground angle (FourierSeries [rad]): ``foot``
    minus the reference, unless ``foot`` is already foot-to-ground (then it is checked to
    average 0 within :data:`FOOT_FLAT_ZERO_TOL`, and the reference is 0)."""
    flat: FootFlat | None
    try:
        flat = find_foot_flat(foot, right_toe_off)
    except PatternError as exc:
        if right_heel_off is None or not foot_is_relative:
            raise PatternError(f"{where}{exc}") from exc
        flat = None
        logger.warning("pattern %r: no flat-foot interval found in stance.", name)
    reference = 0.0
    if flat is not None and not foot_is_relative:
        reference = flat.reference
        foot = foot - reference
        logger.debug(
            "pattern %r: foot flat on [%.4f, %.4f], reference %.3f deg",
            name,
            flat.start,
            flat.end,
            np.degrees(reference),
        )
    elif flat is not None and abs(flat.reference) > FOOT_FLAT_ZERO_TOL:
        raise PatternError(
            f"{where}column {labels['foot']!r}: the foot-to-ground angle averages "
            f"{np.degrees(flat.reference):.1f} deg over the flat-foot part of stance "
            f"(phi {flat.start:.3f} to {flat.end:.3f}), not 0 +/- "
            f"{np.degrees(FOOT_FLAT_ZERO_TOL):.0f} deg. Give the angle of the sole to the "
            "ground (0 = flat, + = toes up), not the absolute foot segment angle."
        )
    return flat, reference, foot
