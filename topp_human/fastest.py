"""The fastest step over step lengths: :func:`fastest`.

:func:`topp_human.solve` finds the fastest step at one step length D_s. People walking fast
lengthen their steps, so a subject's fastest walk is the best of these over D_s. The path
family is the one :func:`topp_human.step_path` builds (``docs/step-path.md``, "Step length"):

* the same joint-angle pattern at every D_s: the path is fitted to the same pattern angles,
  played at the same gait phases, and the hip's horizontal travel over the step is stretched
  (or shrunk) to D_s (``x_hip(s) = x_i + D_s s``); the timing map s(phi), the foot placement
  x_i and the postures' corrections are refitted, so that the contacts still hold exactly;
* the pattern's own step length on the subject (:attr:`StepPath.pattern_step_length`, 0.706 m
  for the default subject) is the one the angles give unchanged; at other step lengths the
  default fit starts from the shipped fit and can stop in another of the fit's local minima
  (dips of 1-2 % in speed); ``path_fit="continued"`` continues the fit along a lattice of
  step lengths instead, so the paths follow one branch of minima
  (:func:`topp_human.path.step_path.continuation_lengths`, ``docs/step-path.md``, "Step
  length"), at several fits per step length;
* a step the legs cannot span raises :class:`~topp_human.errors.PathError`: before fitting when
  the unfitted path's closed leg cannot reach its contact (an estimated valid range,
  :func:`topp_human.path.validation.valid_range`, about [0.14, 0.77] m for the default
  subject: above it the closed leg cannot reach its contact), or after fitting when a checked
  condition of the path fails (``docs/step-path.md``);
* a step length with a path can still have no step for this subject's strength
  (:class:`~topp_human.errors.InfeasibleError`): for most groups only shorter steps have one.

The search is a coarse sweep (default :data:`DEFAULT_FACTORS` times the pattern's own step
length) followed by a golden-section refinement on the bracket around the best swept point.
Step lengths with no path or no step are kept in the sweep with their reason.
"""

from __future__ import annotations

import logging
import math
from dataclasses import dataclass, field

from .api import solve
from .errors import (
    ConfigError,
    ConvergenceError,
    InfeasibleError,
    PathError,
    SolverError,
    VerificationError,
)
from .path.legs import LegGeometry
from .path.timing import initial_timing
from .path.validation import valid_range
from .pattern import GaitPattern, load_pattern
from .subject import Subject

__all__ = [
    "DEFAULT_FACTORS",
    "DEFAULT_XTOL",
    "STEP_LENGTH_LIMITS",
    "FastestResult",
    "SweepPoint",
    "fastest",
]

logger = logging.getLogger(__name__)

#: Step lengths of the default coarse sweep, relative to the pattern's own step length [-]:
#: 0.6, 0.7, ..., 1.3 (8 points). Those beyond the legs' reach are recorded as "no path".
DEFAULT_FACTORS = (0.6, 0.7, 0.8, 0.9, 1.0, 1.1, 1.2, 1.3)
#: Accepted step lengths relative to the pattern's own step length [-]: the interval in which
#: :func:`topp_human.path.validation.valid_range` looks for the legs' reach. Outside it no
#: path can exist (a leg cannot span twice its normal step), so it is an input error.
STEP_LENGTH_LIMITS = (0.2, 2.0)
#: Default width [m] of the final bracket of the refinement (the optimum's step length is
#: known to within it).
DEFAULT_XTOL = 0.005
#: Cap on the refinement's evaluations [-] (a bracket of 1 m needs 13 for 5 mm).
MAX_REFINEMENTS = 30
#: Golden-section fraction 2 - phi [-].
_GOLDEN = 0.5 * (3.0 - math.sqrt(5.0))

#: Statuses of a :class:`SweepPoint`.
STATUSES = ("ok", "no path", "no step", "failed")


@dataclass(frozen=True)
class SweepPoint:
    """One step length tried by :func:`fastest`.

    Attributes
    ----------
    step_length : float
        D_s [m].
    speed : float or None
        Average speed of the fastest step at D_s [m/s]; None if there is none.
    step_time : float or None
        Its step time [s]; None if there is no step.
    status : {"ok", "no path", "no step", "failed"}
        ``"ok"``: a step; ``"no path"``: :class:`~topp_human.errors.PathError` (the legs
        cannot span D_s, or the fitted path fails a check); ``"no step"``:
        :class:`~topp_human.errors.InfeasibleError` (proven or not: see ``reason``);
        ``"failed"``: the solver or its fixed point failed (``ConvergenceError``,
        ``SolverError``, ``VerificationError``), so nothing is known.
    reason : str
        The error's message ('' for ``"ok"``).
    stage : {"sweep", "refine"}
        Whether the point belongs to the coarse sweep or to the refinement.
    proven : bool or None
        For ``"no step"``: whether it is proven that none exists (on the solve's grid).
    """

    step_length: float
    speed: float | None
    step_time: float | None
    status: str
    reason: str = ""
    stage: str = "sweep"
    proven: bool | None = None

    @property
    def short_reason(self) -> str:
        """A one-line reason: the status, whether proven, and the bottleneck."""
        if self.status == "ok":
            return ""
        if self.status == "no step":
            return "no step (proven)" if self.proven else "no step (none found)"
        if self.status == "no path":
            head = self.reason.split(": ", 1)[-1].split(". ")[0]
            return f"no path: {head}"
        return f"failed: {self.reason.split(':', 1)[0]}"


@dataclass(frozen=True)
class FastestResult:
    """The fastest step of a subject over step lengths (:func:`fastest`).

    Attributes
    ----------
    speed : float or None
        The fastest average speed found over the step lengths [m/s]; None if no step length
        tried has a step.
    step_length : float or None
        Its step length D_s [m].
    step_time : float or None
        Its step time [s].
    result : Result or None
        The full solve at the optimum.
    sweep : tuple of SweepPoint
        Every step length tried, coarse sweep and refinement, sorted by step length.
    pattern_step_length : float
        The pattern's own step length on this subject [m].
    valid_range : tuple of float
        The estimated range of step lengths the legs can span [m]
        (:func:`topp_human.path.validation.valid_range`; NaN if not even the pattern's own
        step length can be spanned).
    bracket : tuple of float or None
        The refinement's final bracket [m] (None without refinement or without a step).
    at_edge : bool
        True if the best step length is the shortest or the longest of the coarse sweep: the
        optimum may lie outside the sweep.
    subject : Subject
    settings : dict
        The search's settings (``xtol`` [m], ``refine``) and the solve options used.
    """

    speed: float | None
    step_length: float | None
    step_time: float | None
    result: object | None
    sweep: tuple
    pattern_step_length: float
    valid_range: tuple
    bracket: tuple | None
    at_edge: bool
    subject: object
    settings: dict = field(default_factory=dict)

    @property
    def found(self) -> bool:
        """True if some step length tried has a step."""
        return self.speed is not None

    def summary(self) -> str:
        """The fastest speed, its step length and step time, and the sweep's outcome."""
        sub = self.subject
        ok = [p for p in self.sweep if p.status == "ok"]
        counts = ", ".join(
            f"{n} {st}" for st in STATUSES if (n := sum(p.status == st for p in self.sweep))
        )
        lo, hi = self.valid_range
        lines = [
            f"subject: {sub.sex}, {sub.age_group}, {sub.mass:.1f} kg, {sub.height:.2f} m; "
            f"pattern's own step length {self.pattern_step_length:.4f} m, legs' reach about "
            f"[{lo:.3f}, {hi:.3f}] m",
            f"step lengths tried: {len(self.sweep)} ({counts})",
        ]
        if not self.found:
            lines.append("no step at any step length tried (reasons in the table)")
            return "\n".join(lines)
        rel = self.step_length / self.pattern_step_length
        lines.append(
            f"fastest: {self.speed:.4f} m/s = {3.6 * self.speed:.3f} km/h at step length "
            f"D_s = {self.step_length:.4f} m ({rel:.3f} x the pattern's own), step time "
            f"{self.step_time:.4f} s, cadence {60.0 / self.step_time:.1f} steps/min"
        )
        if self.bracket is not None:
            lines.append(
                f"  optimum's step length bracketed in [{self.bracket[0]:.4f}, "
                f"{self.bracket[1]:.4f}] m"
            )
        if self.at_edge:
            lines.append(
                "  at the edge of the sweep: the optimum may lie beyond it (widen step_lengths)"
            )
        speeds = [p.speed for p in ok]
        lines.append(
            f"  speeds over the step lengths with a step: {3.6 * min(speeds):.3f} to "
            f"{3.6 * max(speeds):.3f} km/h"
        )
        return "\n".join(lines)

    def to_text(self) -> str:
        """The summary and the table of every step length tried (full reasons in
        :attr:`sweep`)."""
        head = (
            f"{'D_s [m]':>8s} {'rel [-]':>8s} {'speed [m/s]':>11s} {'[km/h]':>7s} "
            f"{'step time [s]':>13s}  {'stage':6s} status"
        )
        rows = [self.summary(), "", head]
        for p in self.sweep:
            rel = p.step_length / self.pattern_step_length
            if p.status == "ok":
                best = "  <- fastest" if p.step_length == self.step_length else ""
                rows.append(
                    f"{p.step_length:8.4f} {rel:8.3f} {p.speed:11.4f} {3.6 * p.speed:7.3f} "
                    f"{p.step_time:13.4f}  {p.stage:6s} ok{best}"
                )
            else:
                rows.append(
                    f"{p.step_length:8.4f} {rel:8.3f} {'-':>11s} {'-':>7s} {'-':>13s}  "
                    f"{p.stage:6s} {p.short_reason}"
                )
        return "\n".join(rows)

    def plot(self, ax=None):
        """Speed [km/h] against step length [m]; step lengths without a step are marked.

        Parameters
        ----------
        ax : matplotlib.axes.Axes, optional
            Axes to draw on (default: a new figure).

        Returns
        -------
        matplotlib.figure.Figure
        """
        try:
            import matplotlib

            matplotlib.use("Agg", force=False)
            import matplotlib.pyplot as plt
        except ImportError as exc:  # pragma: no cover - depends on the environment
            raise ConfigError('plotting needs matplotlib: pip install "topp-human[plot]"') from exc
        if ax is None:
            fig, ax = plt.subplots(figsize=(6.0, 4.0))
        else:
            fig = ax.figure
        ok = [p for p in self.sweep if p.status == "ok"]
        if ok:
            ax.plot([p.step_length for p in ok], [3.6 * p.speed for p in ok], "o-", color="C0",
                    label="fastest step at D_s")  # fmt: skip
        floor = 0.0
        markers = {"no path": ("x", "C3"), "no step": ("v", "C1"), "failed": ("s", "0.5")}
        for status, (marker, color) in markers.items():
            pts = [p.step_length for p in self.sweep if p.status == status]
            if pts:
                ax.plot(pts, [floor] * len(pts), marker, color=color, ls="none",
                        label=status, clip_on=False)  # fmt: skip
        if self.found:
            label = f"fastest: {3.6 * self.speed:.2f} km/h at {self.step_length:.3f} m"
            ax.plot([self.step_length], [3.6 * self.speed], "*", color="C2", ms=14, label=label)
        ax.axvline(self.pattern_step_length, color="0.6", lw=0.8, ls=":",
                   label="pattern's own step length")  # fmt: skip
        ax.set_xlabel("step length D_s [m]")
        ax.set_ylabel("speed [km/h]")
        ax.set_ylim(bottom=floor)
        sub = self.subject
        ax.set_title(f"{sub.sex} {sub.age_group}, {sub.mass:.0f} kg, {sub.height:.2f} m")
        ax.legend(fontsize=8)
        return fig


def _number(value, name: str) -> float:
    if isinstance(value, bool) or not isinstance(value, (int, float)):
        raise ConfigError(f"{name} = {value!r} is not a number [m].")
    out = float(value)
    if not math.isfinite(out) or out <= 0.0:
        raise ConfigError(f"{name} = {value!r} must be a positive, finite length [m].")
    return out


def _step_lengths(step_lengths, own: float, reach) -> tuple[float, ...]:
    """The sweep's step lengths [m], checked (sorted; no value dropped)."""
    lo, hi = STEP_LENGTH_LIMITS[0] * own, STEP_LENGTH_LIMITS[1] * own
    if step_lengths is None:
        return tuple(f * own for f in DEFAULT_FACTORS)
    if isinstance(step_lengths, (int, float)):
        step_lengths = (step_lengths,)
    if isinstance(step_lengths, (str, bytes)):
        raise ConfigError(
            f"step_lengths = {step_lengths!r} must be a sequence of numbers [m], e.g. "
            "(0.5, 0.6, 0.7), not a string."
        )
    try:
        values = [_number(v, "step_lengths item") for v in step_lengths]
    except TypeError:
        raise ConfigError(
            f"step_lengths = {step_lengths!r} must be a sequence of step lengths [m], e.g. "
            "(0.5, 0.6, 0.7), or None for the default sweep."
        ) from None
    if len(values) < 2:
        raise ConfigError(
            f"step_lengths = {step_lengths!r}: give at least two step lengths [m] (a bracket to "
            "search), or use topp_human.solve(subject, step_length=...) for one."
        )
    if len(set(values)) != len(values):
        raise ConfigError(f"step_lengths = {step_lengths!r} repeats a value; give each once.")
    for v in values:
        if not lo <= v <= hi:
            raise ConfigError(
                f"step length {v} m is out of range: accepted are "
                f"[{lo:.3f}, {hi:.3f}] m ({STEP_LENGTH_LIMITS[0]}-{STEP_LENGTH_LIMITS[1]} x the "
                f"pattern's own step length, {own:.3f} m, on this subject); the legs can span "
                f"about [{reach[0]:.3f}, {reach[1]:.3f}] m. Give step lengths within the legs' "
                "reach, or step_lengths=None for the default sweep."
            )
    return tuple(sorted(values))


def fastest(
    subject=None,
    step_lengths=None,
    *,
    refine: bool = True,
    xtol: float = DEFAULT_XTOL,
    **solve_options,
) -> FastestResult:
    """The fastest step of a subject over step lengths.

    For each step length D_s the path is :func:`topp_human.step_path` at that length: the same
    joint-angle pattern with the hip's horizontal travel stretched to D_s, its timing map,
    foot placement and postures refitted (``docs/step-path.md``, "Step length"). Each is solved
    by :func:`topp_human.solve`. First a coarse sweep over ``step_lengths``, then (with
    ``refine``) a golden-section search on the bracket formed by the best swept step length
    and its two neighbours in the sweep, until the bracket is narrower than ``xtol``. A step
    length without a step (or without a path) counts as slower than any step, so an optimum
    against the legs' reach is found at that edge.

    Parameters
    ----------
    subject : Subject, optional
        Default :meth:`Subject.default`.
    step_lengths : sequence of float, optional
        The coarse sweep's step lengths D_s [m], at least two, each in
        :data:`STEP_LENGTH_LIMITS` times the pattern's own step length. Default:
        :data:`DEFAULT_FACTORS` (0.6 to 1.3) times the pattern's own step length on this
        subject. Step lengths beyond the legs' reach are tried and recorded as ``"no path"``.
    refine : bool, default True
        Refine around the best swept step length (False: the best swept point is the answer).
    xtol : float, default :data:`DEFAULT_XTOL`
        Width of the refinement's final bracket [m], > 0.
    **solve_options
        Passed to :func:`topp_human.solve` at every step length (``n_grid``, ``friction``,
        ``pattern``, ...); not ``step_length``. ``explain`` defaults to False here (the
        strength search of an infeasible solve would be repeated at every step length without
        a step); pass ``explain=True`` to have it in each point's reason.

    Returns
    -------
    FastestResult
        ``found`` False (speed None) if no step length tried has a step; the sweep says why
        for each.

    Raises
    ------
    ConfigError
        A bad argument: a step length that is not a positive number, out of range (the
        message gives the value and the accepted range), repeated, fewer than two; ``xtol``
        not positive; ``step_length`` among the solve options; or any invalid solve option.
    """
    if subject is None:
        subject = Subject.default()
    elif not isinstance(subject, Subject):
        raise ConfigError(
            f"subject = {subject!r} must be a topp_human.Subject (or None for the default subject)."
        )
    if "step_length" in solve_options:
        raise ConfigError(
            "fastest: step_length is not a solve option here; give the step lengths to search "
            "as step_lengths=(...) [m] (--step-lengths A,B,... on the command line)."
        )
    if not isinstance(refine, bool):
        raise ConfigError(f"refine = {refine!r} must be True or False.")
    xtol = _number(xtol, "xtol")
    solve_options = {"explain": False, **solve_options}
    pattern = solve_options.get("pattern")
    if not isinstance(pattern, GaitPattern):
        pattern = load_pattern(pattern)
    *_, own, _ = initial_timing(pattern, LegGeometry.of(subject))
    own = float(own)
    reach = valid_range(subject, pattern, solve_options.get("rear_toe", "rolling"))
    sweep_lengths = _step_lengths(step_lengths, own, reach)

    points: dict[float, SweepPoint] = {}
    results: dict[float, object] = {}

    def evaluate(d: float, stage: str) -> float:
        """Speed at step length d [m/s], -inf without a step; recorded in ``points``."""
        if d in points:
            p = points[d]
            return -math.inf if p.speed is None else p.speed
        try:
            r = solve(subject, step_length=d, **solve_options)
        except PathError as exc:
            p = SweepPoint(d, None, None, "no path", str(exc), stage)
        except InfeasibleError as exc:
            p = SweepPoint(d, None, None, "no step", str(exc), stage, bool(exc.proven))
        except (ConvergenceError, SolverError, VerificationError) as exc:
            logger.warning("fastest: the solve at D_s = %.4f m failed: %s", d, exc)
            p = SweepPoint(d, None, None, "failed", f"{type(exc).__name__}: {exc}", stage)
        else:
            p = SweepPoint(d, float(r.average_speed), float(r.step_time), "ok", "", stage)
            results[d] = r
        points[d] = p
        logger.info("fastest: D_s = %.4f m (%s): %s", d, stage,
                    p.status if p.speed is None else f"{3.6 * p.speed:.3f} km/h")  # fmt: skip
        return -math.inf if p.speed is None else p.speed

    speeds = [evaluate(d, "sweep") for d in sweep_lengths]
    best = max(range(len(speeds)), key=lambda i: speeds[i])
    found = math.isfinite(speeds[best])
    bracket = None
    if found and refine:
        a = sweep_lengths[max(best - 1, 0)]
        b = sweep_lengths[min(best + 1, len(speeds) - 1)]
        bracket = _golden(lambda d: evaluate(d, "refine"), a, sweep_lengths[best], speeds[best],
                          b, xtol)  # fmt: skip
    if found:
        d_best = max(results, key=lambda d: points[d].speed)
        p = points[d_best]
        speed, d_opt, t_opt, res = p.speed, d_best, p.step_time, results[d_best]
    else:
        speed = d_opt = t_opt = res = None
    at_edge = found and d_opt in (sweep_lengths[0], sweep_lengths[-1])
    settings = {"xtol": xtol, "refine": refine, "step_lengths": sweep_lengths, **solve_options}
    return FastestResult(
        speed=speed, step_length=d_opt, step_time=t_opt, result=res,
        sweep=tuple(points[d] for d in sorted(points)), pattern_step_length=own,
        valid_range=tuple(float(x) for x in reach), bracket=bracket, at_edge=at_edge,
        subject=subject, settings=settings,
    )  # fmt: skip


def _golden(f, a: float, m: float, fm: float, b: float, xtol: float) -> tuple[float, float]:
    """Golden-section search for the maximum of ``f`` on [a, b], starting from the triple
    a <= m <= b with ``f(m) = fm`` not below ``f`` at a and b (Kiefer 1953; Press et al.,
    *Numerical Recipes*, 3rd ed., section 10.2). Returns the final bracket [m]."""
    for _ in range(MAX_REFINEMENTS):
        if b - a <= xtol:
            break
        x = m + _GOLDEN * (b - m) if b - m >= m - a else m - _GOLDEN * (m - a)
        fx = f(x)
        if fx > fm:
            a, b = (m, b) if x > m else (a, m)
            m, fm = x, fx
        else:
            a, b = (a, x) if x > m else (x, b)
    else:
        logger.warning("fastest: refinement stopped after %d evaluations with bracket "
                       "[%.4f, %.4f] m", MAX_REFINEMENTS, a, b)  # fmt: skip
    return (a, b)
