"""Replay a step path at a time law: the ground reactions, torques and margins it needs.

A :class:`~topp_human.path.StepPath` fixes the geometry of the motion, q(s); a time law
(s(t), hence ṡ and s̈) makes it a motion in time. :func:`replay` plays the path at a time law
and measures what the motion needs, point by point, without solving anything:

* the whole-body ground reaction and centre of pressure from whole-body Newton-Euler
  (:func:`~topp_human.dynamics.whole_body.ground_action`): they follow from the motion alone,
  whatever the contact model;
* the joint torques and the per-foot contact forces from the phase's equations of motion
  (:mod:`topp_human.dynamics.phases`). In single support these are unique. In double support
  the force distribution between the feet is not: the replay takes, at each point, the one that
  minimises the largest relative violation over every constraint row (a linear program, as the
  re-check of a :class:`~topp_human.Result` does between grid points);
* every constraint family's margin at that distribution: the largest relative violation of
  its rows (each row relative to its typical magnitude, ``Rows.scale``), 0 where satisfied.

Time laws:

``"recorded"``
    The trial's own timing: the right leg's gait phase advances uniformly in time over the
    pattern's cycle, phi(t) = t / T_stride (``GaitPattern.cycle_duration``), so
    ṡ = (ds/dphi) / T_stride and s̈ = (d²s/dphi²) / T_stride² (the timing map of the path,
    :mod:`topp_human.path.timing`).
``"solution"``
    A :class:`~topp_human.Result`'s own optimal ṡ(s) and s̈(s) on its grid.

``time_scale = k`` slows the law uniformly: t -> k t, ṡ -> ṡ / k, s̈ -> s̈ / k².

The replay is set beside two references at the same gait phase (``shared/notes/
dynamic-consistency.md``):

* the trial's force plate (Winter 2009, Table A.5, package data
  ``winter2009_appendixA_force_plate.csv``): the whole-body ground reaction per kg at phi is the
  right foot's at phi plus the right foot's at phi + 0.5 (the left foot, by the symmetry of the
  stride), frames 28-96 (one stance on the plate), phi = (frame - 28) / 69;
* Winter's (1991) normal-cadence ensemble of the hip, knee and ankle moments [N·m/kg], turned
  into this package's convention (flexion / dorsiflexion positive: the file's extensor and
  plantarflexor moments change sign).
"""

from __future__ import annotations

import logging
import math
from dataclasses import dataclass, field
from types import MappingProxyType

import numpy as np

from .constraints import stack_rows
from .dynamics import PlanarHumanModel
from .dynamics.conventions import CONTACT_POINTS, JOINTS
from .dynamics.model import STANDARD_GRAVITY
from .dynamics.phases import phase_dynamics
from .dynamics.whole_body import ground_action
from .errors import ConfigError, SolverError
from .path import StepPath
from .path.legs import LegGeometry
from .pattern.reference import TRIAL_MASS, force_plate
from .pattern.reference import winter1991_moments as _winter1991
from .solver.assembly import eliminate
from .solver.options import SolveOptions
from .solver.passes import LPBackend
from .solver.problem import constraint_families
from .subject import Subject

logger = logging.getLogger(__name__)

__all__ = [
    "Replay",
    "PhaseWorst",
    "replay",
    "trial_ground_reaction",
    "winter1991_moments",
    "TIME_LAWS",
    "FEASIBLE_TOL",
    "COP_TOL",
    "TRIAL_MASS",
    "DEFAULT_N",
]

#: The time laws of :func:`replay`.
TIME_LAWS = ("recorded", "solution")

#: Weight of |z|_1 in the trial split's LP [-]: small, it only picks one among equal fits.
TIE_WEIGHT = 1e-6

#: The force splits of double support (``replay(..., split=...)``).
SPLITS = ("least_violation", "trial")

#: Largest relative violation [-] of a row that still counts as satisfied: the precision of
#: the stage LPs (``topp_human.result.VERIFY_GRID_TOL``), so that the solver's own optimum,
#: replayed on its grid, is feasible.
FEASIBLE_TOL = 1e-6

#: How far above the least worst violation the tie-break among force distributions may go
#: [-] (relative; :func:`_best_distribution`).
TIE_SLACK = 1e-9

#: How far outside the support a CoP may lie and still count as inside [m]: a ZMP row that
#: binds to the LPs' precision puts it nanometres out.
COP_TOL = 1e-6

#: Points of a replay at the recorded law (uniform in time over the step).
DEFAULT_N = 201


def _freeze(a):
    a = np.array(a, dtype=float, copy=True)
    a.setflags(write=False)
    return a


def trial_ground_reaction(phi) -> tuple[np.ndarray, np.ndarray]:
    """The Appendix A trial's whole-body ground reaction per kg and right-foot CoP at phi.

    The force plate saw the right foot only. By the symmetry of the stride, the left foot's
    force at right-leg phase phi is the right foot's at phi + 0.5, so the whole body's is the
    sum of the two (:func:`topp_human.pattern.reference.force_plate`: frames 28-97, phi =
    (frame - 28) / 69, read periodically and interpolated linearly).

    Parameters
    ----------
    phi : array_like, shape (N,)
        Right-leg gait phase [cycle fraction], in [0, 0.5] over a step.

    Returns
    -------
    grf : ndarray, shape (N, 2)
        Whole-body ground reaction per kg of body mass, (x forward, z up) [N/kg].
    cop_r : ndarray, shape (N,)
        Right foot's centre of pressure relative to its value at right heel strike (frame 28)
        [m], the trial's own foot (not scaled to a subject); ``nan`` where the right foot is
        off the plate.
    """
    phi = np.atleast_1d(np.asarray(phi, dtype=float))
    plate = force_plate()
    on = np.isfinite(plate.cop_heel)
    p = np.mod(phi, 1.0)
    cop_r = np.interp(p, plate.phi[on], plate.foot_span * plate.cop_heel[on])
    cop_r = np.where(p <= plate.stance_end, cop_r, np.nan)
    return plate.whole_body(phi), cop_r


def winter1991_moments(phi) -> dict:
    """Winter's (1991) normal-cadence hip, knee and ankle moments of the right leg at gait
    phase phi (:func:`topp_human.pattern.reference.winter1991_moments`).

    Returns
    -------
    dict of str to ndarray, shape (N,)
        ``hip_r``, ``knee_r``, ``ankle_r`` [N·m/kg], this package's convention (hip and knee
        flexion, ankle dorsiflexion positive: the negative of Winter's extensor and
        plantarflexor moments).
    """
    phi = np.atleast_1d(np.asarray(phi, dtype=float))
    return {f"{j}_r": v for j, v in _winter1991(phi).items()}


# ---------------------------------------------------------------------------------------------
# the result
# ---------------------------------------------------------------------------------------------


@dataclass(frozen=True)
class PhaseWorst:
    """The worst constraint row of a phase along a replay.

    Attributes
    ----------
    phase : str
    violation : float
        Its largest relative violation [-] (0: every row holds at every point of the phase).
    row : str
        The row's label (``"torque:ankle_r:min"``, ``"zmp:heel_r"``, ``"eom"``, ...); the row
        closest to binding when none is violated.
    s : float
        Where [-].
    """

    phase: str
    violation: float
    row: str
    s: float


@dataclass(frozen=True)
class Replay:
    """A step path played at a time law (:func:`replay`). Per-point arrays have shape (N,)
    or (N, 2), in path order.

    Attributes
    ----------
    time_law : str
        ``"recorded"`` or ``"solution"``.
    time_scale : float
        The law's uniform slowing factor k [-] (t -> k t).
    s, t, phi : ndarray, shape (N,)
        Path position [-], time [s] (0 at s = 0) and right-leg gait phase [cycle fraction].
    phase : tuple of str, length N
        The phase of each point (a boundary belongs to the later phase).
    phases : tuple of (str, float, float)
        ``(name, s_start, s_end)`` of the path's phases.
    sdot, sddot : ndarray, shape (N,)
        Path velocity [1/s] and acceleration [1/s²].
    mass : float
        The body's mass [kg].
    grf : ndarray, shape (N, 2)
        Whole-body ground reaction (x forward, z up) [N], from whole-body Newton-Euler.
    grf_bw : ndarray, shape (N, 2)
        The same in body weights [-].
    cop : ndarray, shape (N,)
        Whole-body centre of pressure on the ground, world x [m]; ``nan`` where the vertical
        force is not positive.
    contact_forces : dict of str to ndarray, shape (N, 2)
        Ground force on the body at each contact landmark, world (Fx, Fz) [N], zero when the
        landmark is off the ground; in double support the distribution minimising the largest
        relative violation.
    cop_foot : dict of {"r", "l"} to ndarray, shape (N,)
        Each foot's centre of pressure, world x [m]; ``nan`` where the foot carries no
        positive vertical force.
    support : ndarray, shape (N, 2)
        [x_lo, x_hi] of the phase's support [m]: the span of its contact points (the phase
        table's): DSP rear contact to front heel, SSP_FF heel to toe joint, SSP_FR toe joint to
        tip.
    single_support : ndarray of bool, shape (N,)
        Whether one foot only touches the ground.
    torques : dict of str to ndarray, shape (N,)
        Joint torques [N·m], flexion / dorsiflexion positive, on the distal segment; ``nan``
        where the joint is not actuated in the phase.
    torques_per_kg : dict of str to ndarray, shape (N,)
        The same per kg of body mass [N·m/kg].
    margins : dict of str to ndarray, shape (N,)
        Per constraint family (and ``eom``, the equations' residual in body weights), the
        largest relative violation of its rows [-]: 0 where every row holds, > 0 where one is
        violated.
    worst : ndarray, shape (N,)
        The largest relative violation over every row at each point [-].
    worst_row : tuple of str, length N
        Its row's label.
    per_phase : dict of str to PhaseWorst
    reference_grf : ndarray, shape (N, 2)
        The trial's whole-body ground reaction per kg at the same phi [N/kg]
        (:func:`trial_ground_reaction`).
    reference_cop_r : ndarray, shape (N,)
        The trial's right-foot CoP relative to its heel strike value [m].
    reference_moments : dict of str to ndarray, shape (N,)
        Winter 1991's ``hip_r``, ``knee_r``, ``ankle_r`` moments at the same phi [N·m/kg],
        this package's sign convention (:func:`winter1991_moments`).
    step_time : float
        t at s = 1 [s].
    average_speed : float
        Step length / step time [m/s].
    path : StepPath
    subject : Subject
    """

    time_law: str
    time_scale: float
    s: np.ndarray
    t: np.ndarray
    phi: np.ndarray
    phase: tuple
    phases: tuple
    sdot: np.ndarray
    sddot: np.ndarray
    mass: float
    grf: np.ndarray
    grf_bw: np.ndarray
    cop: np.ndarray
    contact_forces: dict
    cop_foot: dict
    support: np.ndarray
    single_support: np.ndarray
    torques: dict
    torques_per_kg: dict
    margins: dict
    worst: np.ndarray
    worst_row: tuple
    per_phase: dict
    reference_grf: np.ndarray
    reference_cop_r: np.ndarray
    reference_moments: dict
    step_time: float
    average_speed: float
    path: object = field(repr=False, compare=False)
    subject: object = field(repr=False, compare=False)

    @property
    def feasible(self) -> bool:
        """Whether every row holds at every point, to :data:`FEASIBLE_TOL` (relative)."""
        return bool(np.max(self.worst) <= FEASIBLE_TOL)

    @property
    def reference_grf_bw(self) -> np.ndarray:
        """The trial's whole-body ground reaction in body weights, shape (N, 2) [-]."""
        return self.reference_grf / _gravity()

    def cop_excursion(self) -> np.ndarray:
        """How far the whole-body CoP lies outside the support at each point [m], shape (N,):
        0 inside, ``inf`` where the CoP is undefined (vertical force not positive)."""
        lo, hi = self.support[:, 0], self.support[:, 1]
        out = np.maximum(np.maximum(lo - self.cop, self.cop - hi), 0.0)
        return np.where(np.isfinite(self.cop), out, np.inf)

    def metrics(self) -> dict:
        """Summary figures of the replay against the trial and Winter 1991.

        Averages are over the replay's points (uniform in time at the recorded law; the
        solve's grid for ``"solution"``). The references are the trial's at the same gait
        phase, at its own speed whatever the law's ``time_scale``.

        Returns
        -------
        dict of str to float
            ``grf_x_rms``, ``grf_x_max``, ``grf_z_rms``, ``grf_z_max``: the whole-body ground
            reaction's error against the trial's at the same gait phase [BW] (RMS and largest
            absolute value); ``cop_outside_share``: the share of single-support points whose
            CoP is outside the support by more than :data:`COP_TOL` [-];
            ``cop_excursion_max``: the largest distance outside it [m] (``inf`` if the CoP is
            undefined at one); ``moment_rms_hip``,
            ``moment_rms_knee``, ``moment_rms_ankle``: the RMS error of the right (stance in
            single support, front in double support) leg's joint torque per kg against Winter
            1991's moment at the same gait phase, over the whole step [N·m/kg];
            ``worst_violation``: the largest relative violation of any row [-].
        """
        err = self.grf_bw - self.reference_grf_bw
        out = {}
        for k, axis in enumerate("xz"):
            out[f"grf_{axis}_rms"] = float(np.sqrt(np.mean(err[:, k] ** 2)))
            out[f"grf_{axis}_max"] = float(np.max(np.abs(err[:, k])))
        exc = self.cop_excursion()[self.single_support]
        out["cop_outside_share"] = float(np.mean(exc > COP_TOL)) if exc.size else 0.0
        out["cop_excursion_max"] = float(np.max(exc)) if exc.size else 0.0
        for joint, ref in self.reference_moments.items():
            d = self.torques_per_kg[joint] - ref
            out[f"moment_rms_{joint.split('_')[0]}"] = float(np.sqrt(np.nanmean(d**2)))
        out["worst_violation"] = float(np.max(self.worst))
        return out

    def summary(self) -> str:
        """A text table: the law, feasibility, the worst row per phase, and the figures of
        :meth:`metrics`."""
        m = self.metrics()
        law = (
            "the recorded law (gait phase uniform in time over the pattern's cycle)"
            if self.time_law == "recorded"
            else "the solution's own law"
        )
        scale = "" if self.time_scale == 1.0 else f", slowed by {self.time_scale:g}"
        lines = [
            f"replay at {law}{scale}: {self.s.size} points",
            f"  step time {self.step_time:.4f} s, average speed {self.average_speed:.4f} m/s "
            f"= {3.6 * self.average_speed:.3f} km/h",
            f"  feasible: {'yes' if self.feasible else 'no'} (largest relative violation "
            f"{m['worst_violation']:.3g}; tolerance {FEASIBLE_TOL:g})",
            "  phase    worst [-]  row                          at s",
        ]
        for w in self.per_phase.values():
            lines.append(f"  {w.phase:7s} {w.violation:10.4g}  {w.row:28s} {w.s:.4f}")
        lines += [
            "  ground reaction against the trial [BW]:  RMS     max",
            f"    horizontal {'':26s} {m['grf_x_rms']:.3f}   {m['grf_x_max']:.3f}",
            f"    vertical {'':28s} {m['grf_z_rms']:.3f}   {m['grf_z_max']:.3f}",
            f"  CoP outside the support at {100 * m['cop_outside_share']:.0f} % of single-support "
            f"points, by up to {m['cop_excursion_max']:.3f} m",
            "  right leg's moments against Winter 1991 [N·m/kg]: RMS error",
        ]
        for joint in ("hip", "knee", "ankle"):
            lines.append(f"    {joint:6s} {m[f'moment_rms_{joint}']:.3f}")
        return "\n".join(lines)


def _gravity() -> float:
    return STANDARD_GRAVITY


# ---------------------------------------------------------------------------------------------
# replay
# ---------------------------------------------------------------------------------------------


def _check_time_scale(time_scale) -> float:
    if isinstance(time_scale, bool) or not isinstance(time_scale, (int, float)):
        raise ConfigError(
            f"time_scale = {time_scale!r} is not a number: give a positive factor [-] that slows "
            "the time law uniformly (1: as recorded; 2: half as fast)."
        )
    k = float(time_scale)
    if not math.isfinite(k) or k <= 0.0:
        raise ConfigError(
            f"time_scale = {time_scale!r} must be a positive finite factor [-] (1: as recorded; "
            "2: half as fast)."
        )
    return k


def _check_n(n) -> int:
    if isinstance(n, bool) or not isinstance(n, (int, np.integer)) or not 3 <= int(n) <= 100000:
        raise ConfigError(
            f"n = {n!r} must be an integer number of points in [3, 100000] (default {DEFAULT_N})."
        )
    return int(n)


def _recorded_law(path, n: int, k: float):
    """s, ṡ, s̈, t, phi at n points uniform in time: phi(t) = t / (k T_stride)."""
    T = getattr(path.pattern, "cycle_duration", None)
    if T is None or not T > 0.0:
        raise ConfigError(
            f"the pattern {getattr(path.pattern, 'name', '?')!r} has no cycle duration, so it "
            "has no recorded time law; give the pattern a cycle_duration [s] (GaitPattern), or "
            "replay a Result with time_law='solution'."
        )
    phi = np.linspace(0.0, 0.5, n)
    s, d1, d2 = path.timing_map(phi)  # the path's timing map s(phi) (topp_human.path.timing)
    s = np.clip(s, 0.0, 1.0)
    s[0], s[-1] = 0.0, 1.0
    period = k * float(T)
    return s, d1 / period, d2 / period**2, phi * period, phi


def _phase_index(phases, s) -> np.ndarray:
    return np.searchsorted([b for _, _, b in phases[:-1]], s, side="right")


def replay(
    result_or_path,
    time_law: str = "recorded",
    *,
    time_scale: float = 1.0,
    subject=None,
    n: int | None = None,
    constraints=None,
    split: str = "least_violation",
) -> Replay:
    """Play a step path at a time law and measure what the motion needs.

    Parameters
    ----------
    result_or_path : Result or StepPath
        A solve's result (its path, subject, model and constraint families are used) or a
        step path (:func:`~topp_human.step_path`).
    time_law : {"recorded", "solution"}, default "recorded"
        ``"recorded"``: the trial's own timing, the right leg's gait phase uniform in time over
        the pattern's cycle (``phi = t / T_stride``); ``"solution"``: the Result's optimal
        ṡ(s), s̈(s) on its grid (a Result of one step only).
    time_scale : float, default 1
        Slow the law uniformly by this factor k > 0 [-]: ṡ / k, s̈ / k², t k.
    subject : Subject, optional
        The body and strength to replay with (default: the Result's or the path's subject).
        Its segment lengths must be the path's.
    n : int, optional
        Points of the recorded law, uniform in time over the step, in [3, 100000]
        (default :data:`DEFAULT_N`). With ``"solution"`` the Result's grid is used and ``n``
        must be None.
    constraints : list, optional
        The constraint families the margins are measured against, as in
        :func:`~topp_human.solve` (families or factories ``f(subject, options)``). Default: the
        Result's own, or for a path :func:`~topp_human.solver.problem.default_constraints` at
        the default solve options.
    split : {"least_violation", "trial"}, default "least_violation"
        How double support's force is split between the feet: ``"least_violation"``, among the
        splits that violate the rows least the one nearest the least-norm solution of the
        equations of motion; ``"trial"``, whatever the rows, the split whose right-foot force
        is nearest (L1) the trial's right-foot force at the same gait phase (per kg times the
        subject's mass): the trial's own split, so that double support's joint moments compare
        with measured ones (the margins are then those of that split).

    Returns
    -------
    Replay

    Raises
    ------
    ConfigError
        A bad time law, factor, point count, subject or input (the message names it and the
        valid choices).
    """
    if isinstance(getattr(result_or_path, "path", None), StepPath):  # a Result (duck-typed)
        res = result_or_path
        path = res.path
    elif isinstance(result_or_path, StepPath):
        res, path = None, result_or_path
    else:
        raise ConfigError(
            f"replay: {type(result_or_path).__name__} {result_or_path!r:.60} is neither a "
            "topp_human.Result nor a StepPath; give a solve's result (topp_human.solve()) or a "
            "path (topp_human.step_path())."
        )
    if time_law not in TIME_LAWS:
        raise ConfigError(
            f"time_law = {time_law!r} is not one of {TIME_LAWS}: 'recorded' (the trial's own "
            "timing, gait phase uniform in time) or 'solution' (a Result's optimal law); to slow "
            "a law uniformly, pass time_scale=k."
        )
    k = _check_time_scale(time_scale)
    if time_law == "solution":
        if res is None:
            raise ConfigError(
                "time_law = 'solution' needs a Result (its optimal ṡ(s)); a StepPath has no time "
                "law of its own: replay(topp_human.solve(...), 'solution'), or use 'recorded'."
            )
        if res.steps != 1:
            raise ConfigError(
                f"time_law = 'solution' replays a Result of one step; this one has steps = "
                f"{res.steps} (a stride). Replay its path at the recorded law instead: "
                "replay(result, 'recorded')."
            )
        if n is not None:
            raise ConfigError(
                f"n = {n!r}: with time_law = 'solution' the Result's own grid is replayed; "
                "leave n unset (None)."
            )
    n = DEFAULT_N if n is None else _check_n(n)

    if subject is None:
        subject = res.subject if res is not None else path.subject
    elif not isinstance(subject, Subject):
        raise ConfigError(f"subject = {subject!r} must be a topp_human.Subject or None.")
    if LegGeometry.of(subject.intact()) != LegGeometry.of(path.subject.intact()):
        raise ConfigError(
            "subject: its segment lengths differ from the path's (the path was built for "
            "another body); build the path for this subject: topp_human.step_path(subject)."
        )
    if res is not None and subject is res.subject:
        model = res._ctx["model"]
    else:
        model = PlanarHumanModel.from_subject(subject)
    if constraints is None and res is not None and subject is res.subject:
        families = [c for c in res._ctx["constraints"] if c.physical]
    else:
        families = constraint_families(subject, SolveOptions(constraints=constraints))
        families = [c for c in families if c.physical]
    locked = tuple(p.toe for p in subject.prosthesis)

    if time_law == "recorded":
        s, sdot, sddot, t, phi = _recorded_law(path, n, k)
        phases = path.phases
    else:
        s = np.asarray(res.s, dtype=float)
        sdot, sddot, t = res.sdot / k, res.sddot / k**2, res.t * k
        phi = path.gait_phase(np.clip(s, 0.0, 1.0))
        phases = res.phases
    if split not in SPLITS:
        raise ConfigError(
            f"split = {split!r} is not one of {SPLITS}: 'least_violation' (nearest the "
            "least-norm solution) or 'trial' (nearest the trial's right-foot force)."
        )
    return _replay(path, subject, model, families, locked, time_law, k, s, sdot, sddot, t, phi,
                   phases, split)  # fmt: skip


def _replay(path, subject, model, families, locked, law, k, s, sdot, sddot, t, phi, phases,
            split="least_violation"):  # fmt: skip
    N = s.size
    weight = model.total_mass * _gravity()
    index = _phase_index(phases, s)
    names = [p[0] for p in phases]
    points = sorted({*CONTACT_POINTS, *(p for ph in path.table for p, _ in ph.spec.contacts)})
    forces = {p: np.zeros((N, 2)) for p in points}
    torques = {j: np.full(N, np.nan) for j in JOINTS}
    fam_names = [*dict.fromkeys(c.family for c in families), "eom"]
    margins = {f: np.zeros(N) for f in fam_names}
    worst = np.zeros(N)
    worst_row = [""] * N
    grf = np.zeros((N, 2))
    cop = np.zeros(N)
    support = np.zeros((N, 2))
    single = np.zeros(N, dtype=bool)
    cop_foot = {side: np.full(N, np.nan) for side in "rl"}
    for p, name in enumerate(names):
        sel = np.flatnonzero(index == p)
        if sel.size == 0:
            continue
        dyn = phase_dynamics(model, path, name, s[sel], locked)
        elim = eliminate(dyn)
        u, x = sddot[sel], sdot[sel] ** 2
        parts = [c.rows(dyn, x) for c in families]  # exact at x (the tangent point)
        rows = stack_rows(parts)
        family_of = np.array([c.family for c, r in zip(families, parts, strict=True)
                              for _ in r.names])  # fmt: skip
        target = None
        if split == "trial" and elim.Nz.shape[2]:
            right = [j for j, (pt, _) in enumerate(dyn.spec.contacts) if pt.endswith("_r")]
            off = len(dyn.spec.actuated) + len(dyn.spec.locked)
            S = np.zeros((2, elim.Nz.shape[1]))
            for j in right:
                S[0 if dyn.spec.contacts[j][1] == "x" else 1, off + j] = 1.0
            per_kg = force_plate().right_foot(phi[sel])
            target = (S, per_kg * model.total_mass)
        z = _best_distribution(rows, elim, u, x, target) if elim.Nz.shape[2] else None
        w = elim.w(u, x, z)
        lhs = np.einsum("nmj,nj->nm", rows.Cw, w) + rows.Cx * x[:, None]
        rel = np.maximum(lhs - rows.d, 0.0) / rows.scale[None, :]
        slack = (lhs - rows.d) / rows.scale[None, :]  # < 0 inside: for the nearest row
        for f in fam_names[:-1]:
            mask = family_of == f
            if np.any(mask):
                margins[f][sel] = rel[:, mask].max(axis=1)
        eom = np.max(np.abs(dyn.residual(u, x, w)), axis=1) / weight
        margins["eom"][sel] = eom
        j = np.argmax(slack, axis=1)
        top = slack[np.arange(sel.size), j]
        by_eom = eom > np.maximum(top, 0.0)
        worst[sel] = np.where(by_eom, eom, np.maximum(top, 0.0))
        for i, jj, e in zip(sel, j, by_eom, strict=True):
            worst_row[i] = "eom" if e else rows.names[jj]
        spec = dyn.spec
        for jn, joint in enumerate(spec.actuated):
            torques[joint][sel] = w[:, jn]
        off = len(spec.actuated) + len(spec.locked)
        for kk, (point, axis) in enumerate(spec.contacts):
            forces[point][sel, 0 if axis == "x" else 1] += w[:, off + kk]
        # whole-body Newton-Euler at the motion (independent of the distribution)
        qd = dyn.dq * sdot[sel, None]
        qdd = dyn.dq * u[:, None] + dyn.ddq * x[:, None]
        action = ground_action(model, dyn.q, qd, qdd)
        grf[sel] = action.force
        cop[sel] = action.cop
        lm = model.landmarks(dyn.q)
        pts = list(dict.fromkeys(pt for pt, _ in spec.contacts))
        xs = np.stack([lm[pt][:, 0] for pt in pts], axis=1)
        support[sel, 0], support[sel, 1] = xs.min(axis=1), xs.max(axis=1)
        sides = {pt.rsplit("_", 1)[1] for pt in pts}
        single[sel] = len(sides) == 1
        for side in sides:
            own = [pt for pt in pts if pt.endswith("_" + side)]
            fz = sum(forces[pt][sel, 1] for pt in own)
            mom = sum(lm[pt][:, 0] * forces[pt][sel, 1] for pt in own)
            with np.errstate(divide="ignore", invalid="ignore"):
                cop_foot[side][sel] = np.where(fz > 0.0, mom / fz, np.nan)
    per_phase = {}
    for p, name in enumerate(names):
        sel = np.flatnonzero(index == p)
        if sel.size:
            i = sel[int(np.argmax(worst[sel]))]
            per_phase[name] = PhaseWorst(name, float(worst[i]), worst_row[i], float(s[i]))
    ref_grf, ref_cop = trial_ground_reaction(phi)
    ref_mom = winter1991_moments(phi)
    mass = float(model.total_mass)
    step_time = float(np.interp(1.0, s, t))
    logger.info(
        "replay (%s, x%g) of %d points: largest relative violation %.3g", law, k, N, worst.max()
    )
    frz = lambda d: MappingProxyType({key: _freeze(v) for key, v in d.items()})  # noqa: E731
    single.setflags(write=False)
    return Replay(
        time_law=law,
        time_scale=k,
        s=_freeze(s),
        t=_freeze(t),
        phi=_freeze(phi),
        phase=tuple(names[i] for i in index),
        phases=tuple(phases),
        sdot=_freeze(sdot),
        sddot=_freeze(sddot),
        mass=mass,
        grf=_freeze(grf),
        grf_bw=_freeze(grf / weight),
        cop=_freeze(cop),
        contact_forces=frz(forces),
        cop_foot=frz(cop_foot),
        support=_freeze(support),
        single_support=single,
        torques=frz(torques),
        torques_per_kg=frz({j: v / mass for j, v in torques.items()}),
        margins=frz(margins),
        worst=_freeze(worst),
        worst_row=tuple(worst_row),
        per_phase=MappingProxyType(per_phase),
        reference_grf=_freeze(ref_grf),
        reference_cop_r=_freeze(ref_cop),
        reference_moments=frz(ref_mom),
        step_time=step_time,
        average_speed=float(path.step_length / step_time),
        path=path,
        subject=subject,
    )


def _best_distribution(rows, elim, u, x, target=None) -> np.ndarray:
    """Per point, the free force components z minimising the largest relative violation of
    the rows (each relative to its ``Rows.scale``).

    Two LPs per point:

    1. in (z, t): min t subject to ``(C_w (w_p + N z) + C_x x - d) / scale <= t``, the least
       worst violation t*;
    2. in (z, p): min sum p subject to ``-p <= z <= p`` and the rows within
       t* + :data:`TIE_SLACK`: among the distributions that reach t*, the one nearest (in
       L1) to the least-norm solution of the equations of motion (z = 0, ``w_p``). Without
       it the first LP's optimum is any vertex of a face when the worst row does not depend
       on the split, and the split jumps from point to point.

    With ``target = (S, f)`` (S (2, n_w) picking the right foot's force components, f (N, 2)
    [N]; :func:`replay`'s ``split="trial"``) one LP instead, whatever the rows: min
    ``|S w - f|_1 + TIE_WEIGHT |z|_1``.

    Returns
    -------
    ndarray, shape (N, k)
        0 at a point where no LP gives an answer (logged as a warning).
    """
    backend = LPBackend()
    wp = elim.w(u, x)
    k = elim.Nz.shape[2]
    out = np.zeros((u.size, k))
    eye = np.eye(k)
    for i in range(u.size):
        if target is not None:
            out[i] = _trial_split(backend, elim.Nz[i], wp[i], *target, i, k)
            continue
        A = rows.Cw[i] @ elim.Nz[i] / rows.scale[:, None]
        b = (rows.d[i] - rows.Cx[i] * x[i] - rows.Cw[i] @ wp[i]) / rows.scale
        c = np.zeros(k + 1)
        c[-1] = 1.0
        try:
            y = backend.solve(c, np.hstack([A, -np.ones((A.shape[0], 1))]), b)
            if y is not None:
                cap = float(y[-1]) + TIE_SLACK * max(1.0, abs(float(y[-1])))
                G = np.block([[A, np.zeros((A.shape[0], k))], [eye, -eye], [-eye, -eye]])
                h = np.concatenate([b + cap, np.zeros(2 * k)])
                y2 = backend.solve(np.concatenate([np.zeros(k), np.ones(k)]), G, h)
                y = y if y2 is None else y2
        except SolverError as exc:
            y = None
            logger.warning("replay: the distribution LP failed at point %d (%s)", i, exc)
        if y is None:
            logger.warning(
                "replay: no force distribution found at point %d; the least-norm one is used", i
            )
            continue
        out[i] = y[:k]
    return out


def _trial_split(backend, Nz, wp, S, f, i, k) -> np.ndarray:
    """The free components z whose right-foot force ``S (wp + Nz z)`` is nearest (L1) ``f[i]``,
    with :data:`TIE_WEIGHT` |z|_1 to make it unique; variables (z, p, r): min 1'p + eps 1'r,
    -p <= S N z - gap <= p, -r <= z <= r."""
    SN, gap = S @ Nz, f[i] - S @ wp
    two, eye = np.eye(2), np.eye(k)
    zk, z2 = np.zeros((k, 2)), np.zeros((2, k))
    G = np.block([[SN, -two, z2], [-SN, -two, z2], [eye, zk, -eye], [-eye, zk, -eye]])
    h = np.concatenate([gap, -gap, np.zeros(2 * k)])
    c = np.concatenate([np.zeros(k), np.ones(2), np.full(k, TIE_WEIGHT)])
    try:
        y = backend.solve(c, G, h)
    except SolverError as exc:
        logger.warning("replay: the trial-split LP failed at point %d (%s)", i, exc)
        y = None
    if y is None:
        logger.warning("replay: no trial split at point %d; the least-norm one is used", i)
        return np.zeros(k)
    return y[:k]
