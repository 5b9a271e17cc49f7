"""The result of a minimum-time solve, and its independent re-check on a denser grid."""

from __future__ import annotations

import logging
import time
from dataclasses import dataclass, field, replace
from types import MappingProxyType

import numpy as np

from .constraints import stack_rows
from .dynamics.conventions import CONTACT_POINTS, JOINT_ANGLE_JACOBIAN, JOINTS
from .dynamics.conventions import joint_angles as _joint_angles
from .errors import SolverError, VerificationError
from .glossary import label
from .report import write_report
from .solver.assembly import eliminate, end_accelerations, freeze_arrays, step_clock
from .solver.backends import LP_BOX
from .solver.passes import LPBackend, stage_mvc, stage_rows_to, u_range
from .subject import LINKS

__all__ = ["Result", "build_result", "format_speed", "VERIFY_GRID_TOL", "VERIFY_DENSE_TOL"]

logger = logging.getLogger(__name__)

#: Largest relative violation accepted at the solve's own grid points (LP precision).
VERIFY_GRID_TOL = 1e-6
#: Largest relative violation accepted between grid points (discretisation error, O(Δs²)).
VERIFY_DENSE_TOL = 5e-2


def _freeze(a):
    a = np.array(a, dtype=float, copy=True)
    a.setflags(write=False)
    return a


@dataclass(frozen=True)
class Result:
    """A time-optimal step. All arrays have shape (N,) or (N, ...) on the solve grid.

    Attributes
    ----------
    average_speed : float
        Distance / duration of the periodic unit [m/s] (step length / step time).
    step_time : float
        Duration of the step [s]; for a stride (``steps = 2``) the mean of its two steps'
        (half the stride's duration, ``t[-1] / 2``), so that ``average_speed`` is still the
        step length over ``step_time``.
    steps : int
        1 for one step; 2 for a stride, the step and its mirror (``solve(stride=True)``, the
        default with a prosthesis): then ``s`` runs over [0, 2], step 2's phases are named
        ``DSP_2``, ``SSP_FF_2``, ``SSP_FR_2``, and joints and contact points keep their physical
        names (``ankle_r`` is the right ankle in both steps; :mod:`topp_human.solver.stride`).
    step_times : tuple of float
        Duration of each step [s] (one entry per step).
    iterations : int
        Solves of the velocity fixed point: with ``fixed_point="restriction"`` the static
        solve, the start windows tried and the climb's iterations (redone ones included); with
        ``"tangent"`` its iterations; 1 for limits without velocity dependence.
    solve_time : float
        Wall time of the solve [s].
    s, sdot, sddot, t : ndarray, shape (N,)
        Path position [-], velocity [1/s], acceleration [1/s²] and time [s]. s̈ varies
        linearly over each stage and may jump at a grid point (a switch); ``sddot`` is its
        value just after each point (the last point: just before it), the one the point's
        torques and forces belong to. ``t`` takes each stage at its mean acceleration,
        2 Δs / (ṡ_i + ṡ_{i+1}) (second-order accurate, as the discretisation).
    phases : tuple of (str, float, float)
        ``(name, s_start, s_end)`` of each phase, in path order.
    sdot_max : ndarray, shape (N,)
        Maximum velocity curve (non-feasible boundary) at the converged limits [1/s].
    switch_points : tuple of float
        s where s̈ switches between its maximum and its minimum.
    torques : dict of str to ndarray, shape (N,)
        Joint torques [N·m], flexion/dorsiflexion positive, on the distal segment; NaN where
        the joint is not actuated in that phase.
    torque_limits : dict of str to ndarray, shape (N, 2)
        [min, max] at the solution's joint angle and velocity [N·m]: the intersection of what
        every constraint family allows the joint (a prosthetic ankle's law gives min = max;
        a joint no family bounds, such as a locked toe, gets [-inf, inf]).
    joint_angles, joint_velocities : dict of str to ndarray, shape (N,)
        [rad], [rad/s].
    contact_forces : dict of str to ndarray, shape (N, 2)
        Ground force on the body at each contact landmark, world (Fx, Fz) [N]; zero when off.
    links : dict of str to dict
        ``mass`` [kg], ``inertia`` [kg·m²], ``com`` (N, 2) [m], ``angle`` (N,) [rad].
    landmarks : dict of str to ndarray, shape (N, 2)
    zmp : ndarray, shape (N,)
        Zero-moment point (centre of pressure of the contact forces) x [m].
    active : tuple of tuple of str
        Binding constraints at each grid point.
    saturation : dict of str to dict of str to float
        Per phase, the fraction of its duration each constraint binds.
    settings : dict
        The options of the solve (friction, torque model, grid, solver, engine, ...), and
        ``fixed_point``, ``iterate_speeds`` (the speeds of the fixed point's accepted iterates
        [m/s], non-decreasing for ``"restriction"``), ``climb_changes`` (``"restriction"``:
        max |Δṡ|/ṡ of each accepted iterate [-]), ``secant_fallbacks`` (``"tangent"``),
        ``check_change_estimate`` (the grid-error check's estimated fixed-point change [-]
        where its warm start stood for its fixed point, else None: :func:`topp_human.solve`)
        and, for ``torque_limits="constant"``, ``constant_box`` (joint to (tau_min, tau_max)
        [N·m]).
    timings : dict
        Wall time [s] spent on the path (``path``), the dynamics and constraint rows of all
        fixed-point iterations (``assembly``), the TOPP-RA passes or SOCP solves (``passes``)
        and building and verifying this result (``result``).
    subject : Subject
        The subject that was solved for.
    path : StepPath
        The step path (pattern, step length, phases) the motion follows.
    grid_error : float or None
        Estimated relative error of ``average_speed`` against the grid-converged speed [-]
        (Richardson, from the solve on its check grid of about twice as many stages,
        :func:`~topp_human.solver.grid.check_grid`: docs/theory.md, "Grid error");
        None when not estimated (``grid_tolerance=None``, or no check solve was possible).
    grid_converged : bool or None
        Whether ``grid_error`` is at most ``settings["grid_tolerance"]``; False when the cap
        (``max_n_grid``) or an explicit ``n_grid`` stopped the refinement first
        (``settings["grid_status"]`` says which); None when not estimated on request.
    grid_speeds : tuple of (int, float)
        (stages, speed [m/s]) of every solve of the refinement, in order (empty without it).
    """

    average_speed: float
    step_time: float
    steps: int
    step_times: tuple
    iterations: int
    solve_time: float
    s: np.ndarray
    sdot: np.ndarray
    sddot: np.ndarray
    t: np.ndarray
    phases: tuple
    sdot_max: np.ndarray
    switch_points: tuple
    torques: dict
    torque_limits: dict
    joint_angles: dict
    joint_velocities: dict
    contact_forces: dict
    links: dict
    landmarks: dict
    zmp: np.ndarray
    active: tuple
    saturation: dict
    settings: dict
    timings: dict
    subject: object = field(repr=False, compare=False)
    path: object = field(repr=False, compare=False)
    _ctx: dict = field(repr=False, compare=False)
    grid_error: float | None = None
    grid_converged: bool | None = None
    grid_speeds: tuple = ()

    def speed_text(self) -> str:
        """The speed in km/h with its grid error, e.g. ``"2.567 km/h ± 0.01 %"``."""
        return format_speed(self.average_speed, self.grid_error, self.grid_converged)

    def verify(self, n_dense: int | None = None) -> dict:
        """Re-check every constraint, the equations of motion and periodicity.

        The motion between grid points is the discretisation's own: on each stage s̈ is
        linear in s (from its start value to its end value), ṡ² its quadratic integral, and
        the free force components interpolate linearly between the stage's ends. Torque
        limits are evaluated exactly (true Anderson curves at the motion's joint velocity),
        not linearised.

        Parameters
        ----------
        n_dense : int, optional
            Points per stage, interior included (default 4).

        Returns
        -------
        dict of str to float
            Largest relative violation per constraint family of the solve, by its name (each
            row relative to its own typical magnitude: ``torque`` and ``prosthesis`` rows of
            0.1 m g h, ``contact`` rows of body weight), ``eom`` (equation residual, of body
            weight), ``periodicity`` (|ṡ(end) - ṡ(0)| / ṡ(0)), and the same on the grid points
            only as ``*_grid``.
        """
        return _verify(self, 4 if n_dense is None else int(n_dense))

    def report(self, path, *, config=None, replay: bool = True, sensitivity: bool = True):
        """Write one self-contained HTML page of this step (:mod:`topp_human.report`).

        The summary, the step beside the paper, the path's fidelity, the recorded walk
        replayed on the model, saturation and sensitivities, every figure as inline SVG, and
        the inputs and package versions. Needs matplotlib (``pip install "topp-human[plot]"``).

        Parameters
        ----------
        path : str or path-like
            Output file (``.html``).
        config : RunConfig, optional
            The configuration this step was solved from (recorded, and used to solve the
            paper's comparison cases).
        replay, sensitivity : bool, default True
            Include those sections.

        Returns
        -------
        pathlib.Path
            The file written.
        """
        return write_report(self, path, config=config, replay=replay, sensitivity=sensitivity)

    @property
    def phase_durations(self) -> dict:
        """Duration of each phase [s] (from ``t`` at the phase boundaries)."""
        out = {}
        for name, a, b in self.phases:
            ia = int(np.argmin(np.abs(self.s - a)))
            ib = int(np.argmin(np.abs(self.s - b)))
            out[name] = float(self.t[ib] - self.t[ia])
        return out

    def step_saturation(self) -> dict:
        """The fraction of the whole step's duration each constraint binds, largest first.

        The per-phase shares of :attr:`saturation` weighted by the phases' durations.

        Returns
        -------
        dict of str to float
            Row name to share of the step time [-].
        """
        durations = self.phase_durations
        total = {}
        for phase, shares in self.saturation.items():
            weight = durations[phase] / self.step_time
            for name, share in shares.items():
                total[name] = total.get(name, 0.0) + share * weight
        return dict(sorted(total.items(), key=lambda kv: -kv[1]))

    def summary(self) -> str:
        """Speed, step time, phases and the most saturated constraints per phase.

        Each constraint is named by its anatomical phrase and its key
        (:func:`topp_human.glossary.label`): ``stance ankle, dorsiflexion
        (torque:ankle_r:max) 92 %`` is the share of that phase's duration during which it binds.
        """
        unit = (
            f"step time {self.step_time:.4f} s"
            if self.steps == 1
            else "stride of two steps, "
            + " + ".join(f"{x:.4f}" for x in self.step_times)
            + f" = {sum(self.step_times):.4f} s"
        )
        lines = [
            f"average speed {self.average_speed:.4f} m/s = {self.speed_text()}, "
            f"{unit}, {self.iterations} fixed-point iterations, "
            f"solved in {self.solve_time:.2f} s",
            "phases: " + ", ".join(f"{n} [{a:.4f}, {b:.4f}]" for n, a, b in self.phases),
        ]
        stride = self.steps > 1
        lines.append("most saturated constraints (share of the phase's duration they bind):")
        for name, shares in self.saturation.items():
            top = [(k, v) for k, v in sorted(shares.items(), key=lambda kv: -kv[1])[:4] if v > 0]
            lines.append(f"  {name}:" + ("" if top else " none"))
            lines += [f"    {100 * v:3.0f} %  {label(k, stride)}" for k, v in top]
        return "\n".join(lines)


def format_speed(speed, grid_error=None, converged=None) -> str:
    """A speed [m/s] as km/h with its relative grid error [-]: ``"2.567 km/h ± 0.01 %"``.

    Without an estimate: ``"2.567 km/h (grid error not estimated)"``; an estimate above the
    tolerance is marked ``"(above the grid tolerance)"``.
    """
    text = f"{3.6 * speed:.3f} km/h"
    if grid_error is None:
        return text + " (grid error not estimated)"
    text += f" ± {100 * grid_error:.2g} %"
    if converged is False:
        text += " (above the grid tolerance)"
    return text


def _stage_w(stages, prof):
    """Unknowns w at every grid point (stage starts; the last point from the last stage end)."""
    n = len(stages.G)
    out = []
    starts = np.cumsum([0] + [ph.s.size - 1 for ph in stages.phases])
    u_start, u_end = end_accelerations(prof)
    for i in range(n + 1):
        st = min(i, n - 1)
        p = stages.phase_index[st]
        ph = stages.phases[p]
        j = st - starts[p] + (1 if i == n else 0)
        y = prof.y[st]
        k = stages.k[st]
        z = y[2 + k : 2 + 2 * k] if i == n else y[2 : 2 + k]
        u = u_end[st] if i == n else u_start[st]
        x = prof.x[i]
        e = ph.elim
        w = e.Wu[j] * u + e.Wx[j] * x + e.Wc[j] + (e.Nz[j] @ z if k else 0.0)
        out.append((p, j, w))
    return out


def build_result(
    *,
    subject,
    path,
    model,
    stages,
    profile,
    controllable,
    constraints,
    iterations,
    solve_time,
    settings,
    timings=None,
    steps=1,
):
    """Assemble a :class:`Result` from a converged profile (and verify it)."""
    t_start = time.perf_counter()
    timings = {} if timings is None else timings
    law = _time_law(stages, profile, steps)
    ws = _stage_w(stages, profile)
    q, ang, dang = _joint_motion(stages, ws, law.sdot)
    torques, forces = _torques_and_forces(stages, ws)
    limits = _torque_limits(constraints, ang, dang)
    lm = model.landmarks(q)
    fz = sum(f[:, 1] for f in forces.values())
    zmp = sum(lm[p][:, 0] * forces[p][:, 1] for p in CONTACT_POINTS) / fz
    backend = LPBackend()  # the maximum velocity curve's and the binding rows' stage LPs
    mvc = np.array([stage_mvc(stages, i, backend) or 0.0 for i in range(len(stages.G))])
    sdot_max = np.sqrt(np.concatenate([mvc, mvc[-1:]]))
    active, foreign = _active_rows(stages, profile, controllable, backend)
    res = Result(
        average_speed=path.step_length / law.step_time,
        step_time=law.step_time,
        steps=int(steps),
        step_times=law.step_times,
        iterations=iterations,
        solve_time=solve_time,
        s=_freeze(stages.s),
        sdot=_freeze(law.sdot),
        sddot=_freeze(law.sddot),
        t=_freeze(law.t),
        phases=tuple((ph.label, float(ph.s[0]), float(ph.s[-1])) for ph in stages.phases),
        sdot_max=_freeze(sdot_max),
        switch_points=_switch_points(stages, profile),
        torques=MappingProxyType({k: _freeze(v) for k, v in torques.items()}),
        torque_limits=MappingProxyType({k: _freeze(v) for k, v in limits.items()}),
        joint_angles=MappingProxyType({k: _freeze(ang[:, i]) for i, k in enumerate(JOINTS)}),
        joint_velocities=MappingProxyType({k: _freeze(dang[:, i]) for i, k in enumerate(JOINTS)}),
        contact_forces=MappingProxyType({k: _freeze(v) for k, v in forces.items()}),
        links=MappingProxyType(_links(subject, model, q)),
        landmarks=MappingProxyType({k: _freeze(v) for k, v in lm.items()}),
        zmp=_freeze(zmp),
        active=tuple(active),
        saturation=MappingProxyType(_saturation(stages, law.dt, active, foreign)),
        settings=MappingProxyType(dict(settings)),
        timings=MappingProxyType(timings),
        subject=subject,
        path=path,
        _ctx={
            "stages": stages,
            "profile": profile,
            "model": model,
            "constraints": constraints,
        },
    )
    report = res.verify()
    timings["result"] = time.perf_counter() - t_start
    _check_report(report)
    return res


@dataclass(frozen=True)
class _TimeLaw:
    """The profile as a time law on the grid: ṡ [1/s], s̈ just after each point [1/s²], the
    stage durations dt, shape (N - 1,), and the times t [s], the duration of each step and
    their mean (``step_time``) [s]."""

    sdot: np.ndarray
    sddot: np.ndarray
    dt: np.ndarray
    t: np.ndarray
    step_times: tuple
    step_time: float


def _time_law(stages, profile, steps) -> _TimeLaw:
    """The time law of ``profile``: each stage at its mean acceleration, 2 Δs / (ṡ_i + ṡ_i+1);
    raises InfeasibleError where the profile stops (ṡ = 0)."""
    s = stages.s
    sdot, dt, t = step_clock(stages.delta, profile.x)
    u_start, u_end = end_accelerations(profile)
    u = np.concatenate([u_start, u_end[-1:]])  # s̈ just after each grid point (the last: before)
    step_times = tuple(float(np.interp(k + 1.0, s, t) - np.interp(k, s, t)) for k in range(steps))
    return _TimeLaw(sdot, u, dt, t, step_times, float(t[-1]) / steps)


def _joint_motion(stages, ws, sdot):
    """``(q, angles, velocities)`` at the grid points: the coordinates, shape (N, 11) [m, rad],
    and the joint angles [rad] and velocities [rad/s], shape (N, 9) in :data:`JOINTS` order."""
    n = len(ws)
    q = np.zeros((n, 11))
    dq = np.zeros((n, 11))
    for i, (p, j, _) in enumerate(ws):
        q[i] = stages.phases[p].dyn.q[j]
        dq[i] = stages.phases[p].dyn.dq[j]
    ang = _joint_angles(q)
    dang = dq @ np.asarray(JOINT_ANGLE_JACOBIAN).T * sdot[:, None]
    return q, ang, dang


def _torques_and_forces(stages, ws):
    """The joint torques [N·m] (NaN where a joint is not actuated) and the ground forces on the
    body at each contact point, (Fx, Fz) [N] (zero when off), from the unknowns ``ws``."""
    n = len(ws)
    torques = {name: np.full(n, np.nan) for name in JOINTS}
    forces = {name: np.zeros((n, 2)) for name in CONTACT_POINTS}
    for i, (p, _, w) in enumerate(ws):
        spec = stages.phases[p].dyn.spec
        for k, joint in enumerate(spec.actuated):
            torques[joint][i] = w[k]
        off = len(spec.actuated) + len(spec.locked)
        for k, (point, axis) in enumerate(spec.contacts):
            forces[point][i, 0 if axis == "x" else 1] += w[off + k]
    return torques, forces


def _torque_limits(constraints, ang, dang) -> dict:
    """Each joint's [min, max] torque [N·m], shape (N, 2): the intersection of what every
    family allows it at the motion's angles and velocities ([-inf, inf] if none bounds it)."""
    n = ang.shape[0]
    limits = {}
    for k, joint in enumerate(JOINTS):
        lo, hi = np.full(n, -np.inf), np.full(n, np.inf)
        for c in constraints:
            bound = c.joint_limits(joint, ang[:, k], dang[:, k])
            if bound is not None:
                lo, hi = np.maximum(lo, bound[0]), np.minimum(hi, bound[1])
        limits[joint] = np.stack([lo, hi], axis=1)
    return limits


def _links(subject, model, q) -> dict:
    """Per link: its mass [kg], inertia [kg·m²], centre of mass (N, 2) [m] and angle (N,)
    [rad] along the motion."""
    links = {}
    for link in LINKS:
        seg = subject.segments[link]
        links[link] = MappingProxyType(
            {
                "mass": seg.mass,
                "inertia": seg.inertia,
                "com": _freeze(model.link_com(link, q)),
                "angle": _freeze(q[:, 2 + LINKS.index(link)]),
            }
        )
    return links


def _binding_rows(stages, st, y, part):
    """The labels of stage ``st``'s rows that bind at ``y`` (relative slack below 1e-7): its
    start rows (``part="start"``) or its end rows (``"end"``)."""
    G, h = stages.G[st], stages.h[st]
    names = stages.names[stages.phase_index[st]]
    m = len(names)
    slack = (h - G @ y) / (1.0 + np.abs(G).sum(axis=1))
    rows = range(m) if part == "start" else range(m, 2 * m)
    return [names[j % m] for j in rows if slack[j] < 1e-7]


def _active_rows(stages, profile, controllable, backend):
    """``(active, foreign)`` at each grid point: the binding rows (the start rows of the stage
    after it and the end rows of the stage before it, each with that stage's own solution; on
    a braking arc, the rows that bind at the controllable set's boundary) and, at a phase
    boundary, those of the previous phase's last stage only."""
    n_st = len(stages.G)
    active = []
    foreign = []  # rows of the previous phase's last stage at a phase boundary
    for i in range(n_st + 1):
        names_i = []
        if i < n_st:
            names_i += _binding_rows(stages, i, np.asarray(profile.y[i], dtype=float), "start")
        if i > 0:
            y = np.array(profile.y[i - 1], dtype=float)
            ends = _binding_rows(stages, i - 1, y, "end")
            names_i += ends
            if i < n_st and stages.phase_index[i - 1] != stages.phase_index[i]:
                foreign.append(set(ends) - set(names_i[: len(names_i) - len(ends)]))
            else:
                foreign.append(set())
        else:
            foreign.append(set())
        if not names_i and i < n_st:
            # on the boundary of the controllable set: u is set by the sets ahead (a braking
            # arc); report the rows that bind at that boundary (the backward-pass LP)
            y_k = _controllable_boundary(stages, i, controllable, backend)
            if y_k is not None and abs(y_k[1] - profile.x[i]) <= 1e-6 * (1.0 + profile.x[i]):
                names_i += _binding_rows(stages, i, y_k, "start")
                names_i += _binding_rows(stages, i, y_k, "end")
        active.append(tuple(dict.fromkeys(names_i)))
    return active, foreign


def _saturation(stages, dt, active, foreign) -> dict:
    """Per phase (by label), the share of its duration each row binds, largest first."""
    saturation = {}
    for p, ph in enumerate(stages.phases):
        idx = np.flatnonzero(stages.phase_index == p)
        total = float(np.sum(dt[idx]))
        shares = {}
        for i in idx:
            for name in active[i]:
                if name in foreign[i]:  # binds at the end of the previous phase, not in this one
                    continue
                shares[name] = shares.get(name, 0.0) + dt[i] / total
        saturation[ph.label] = MappingProxyType(dict(sorted(shares.items(), key=lambda kv: -kv[1])))
    return saturation


def _check_report(report) -> None:
    """Raise VerificationError when a re-check exceeds :data:`VERIFY_GRID_TOL` (at the grid
    points) or :data:`VERIFY_DENSE_TOL` (between them)."""
    bad = {
        k: v
        for k, v in report.items()
        if v > (VERIFY_GRID_TOL if k.endswith("_grid") else VERIFY_DENSE_TOL)
    }
    if bad:
        raise VerificationError(
            f"the solution fails its own re-check: {bad} (tolerances: grid {VERIFY_GRID_TOL}, "
            f"between grid points {VERIFY_DENSE_TOL})"
        )


def _controllable_boundary(stages, i, K, backend):
    """The backward-pass LP solution at stage i: max x with x + 2 Δ u in K[i + 1]."""
    GG, hh = stage_rows_to(stages, i, K[i + 1])
    c = np.zeros(GG.shape[1])
    c[1] = -1.0
    return backend.solve(c, GG, hh)


def _switch_points(stages, profile):
    """s where s̈ switches between maximum and minimum admissible acceleration."""
    backend = LPBackend()
    labels = []
    for i in range(len(stages.G)):
        try:
            rng = u_range(stages, i, profile.x[i], backend)
        except SolverError as exc:  # a label only: an LP without a verdict is left unknown
            logger.debug("switch point label at stage %d: %s", i, exc)
            rng = None
        if rng is None:
            labels.append("?")
            continue
        umin, umax = rng
        u = profile.u[i]
        tol = 1e-6 * (1.0 + abs(umax) + abs(umin))
        labels.append("max" if abs(u - umax) <= tol else ("min" if abs(u - umin) <= tol else "mid"))
    out = []
    last = None
    for i, lab in enumerate(labels):
        if lab in ("max", "min"):
            if last is not None and lab != last:
                out.append(float(stages.s[i]))
            last = lab
    return tuple(out)


def _verify(res: Result, n_dense: int) -> dict:
    per_stage = _stage_violations(res, n_dense)
    out = {fam: float(arr.max()) for fam, arr in per_stage.items()}
    if res.settings["periodic"]:
        out["periodicity"] = abs(res.sdot[-1] - res.sdot[0]) / res.sdot[0]
        out["periodicity_grid"] = out["periodicity"]
    return out


def _stage_violations(res: Result, n_dense: int) -> dict:
    """Largest relative violation per family and stage, shape (N,) each (see ``verify``)."""
    ctx = res._ctx
    stages, prof, model = ctx["stages"], ctx["profile"], ctx["model"]
    constraints = ctx["constraints"]
    constraints = [c for c in constraints if c.physical]
    path = res.path
    weight = model.total_mass * 9.81  # body weight [N], the scale of the equations' residual
    n_st = len(stages.G)
    keys = [*dict.fromkeys(c.family for c in constraints), "eom"]
    out = {key + end: np.zeros(n_st) for key in keys for end in ("", "_grid")}
    starts = np.cumsum([0] + [ph.s.size - 1 for ph in stages.phases])
    theta = np.linspace(0.0, 1.0, max(n_dense, 2))
    u_start, u_end = end_accelerations(prof)
    for p, ph in enumerate(stages.phases):
        idx = np.arange(starts[p], starts[p] + ph.s.size - 1)
        s0 = stages.s[idx]
        d = stages.delta[idx]
        ss = (s0[:, None] + theta[None, :] * d[:, None]).ravel()
        # s̈ linear over the stage, ṡ² its integral: x(θ) = x_i + 2 Δ (u_s θ + (u_e - u_s) θ²/2)
        us, ue = u_start[idx][:, None], u_end[idx][:, None]
        uu = (us + (ue - us) * theta[None, :]).ravel()
        xx = (
            prof.x[idx][:, None]
            + 2.0 * d[:, None] * (us * theta[None, :] + 0.5 * (ue - us) * theta[None, :] ** 2)
        ).ravel()
        k = stages.k[idx[0]]
        dyn, elim = _dense_dynamics(ph, model, path, ss, idx - starts[p], theta.size)
        if k:
            # The free components z are coordinates in a null-space basis that is not continuous
            # in s, so interpolate the physical unknowns w between the stage's ends and take
            # the nearest w that satisfies the equations of motion at each interior point.
            e0 = ph.elim
            j0 = idx - starts[p]
            zs = np.stack([prof.y[i][2 : 2 + k] for i in idx])
            ze = np.stack([prof.y[i][2 + k : 2 + 2 * k] for i in idx])
            x_end = prof.x[idx] + 2.0 * prof.u[idx] * d
            ws = (
                e0.Wu[j0] * us
                + e0.Wx[j0] * prof.x[idx, None]
                + e0.Wc[j0]
                + np.einsum("njk,nk->nj", e0.Nz[j0], zs)
            )
            we = (
                e0.Wu[j0 + 1] * ue
                + e0.Wx[j0 + 1] * x_end[:, None]
                + e0.Wc[j0 + 1]
                + np.einsum("njk,nk->nj", e0.Nz[j0 + 1], ze)
            )
            wl = (
                ws[:, None, :] * (1 - theta)[None, :, None] + we[:, None, :] * theta[None, :, None]
            ).reshape(ss.size, -1)
            wp = elim.w(uu, xx)
            zz = np.einsum("njk,nj->nk", elim.Nz, wl - wp)
        else:
            zz = None
        w = elim.w(uu, xx, zz)
        eom = np.max(np.abs(dyn.residual(uu, xx, w)), axis=1) / weight
        on_grid = np.isin(np.arange(ss.size) % theta.size, [0, theta.size - 1])
        sd = np.sqrt(np.maximum(xx, 0.0))
        families = {}
        for c in constraints:
            viol = c.relative_violation(dyn, w, sd)
            families[c.family] = np.maximum(families.get(c.family, 0.0), viol)
        if k:
            # Between grid points the force distribution is not unique: the question is whether
            # SOME distribution satisfies every constraint at the motion's (s, ṡ, s̈). Solve for
            # the distribution that minimises the largest relative violation.
            # (only where the interpolated distribution violates something: elsewhere the
            # minimum with the best one's violation, >= 0, is 0 already)
            need = ~on_grid & np.any([families[c.family] > 0.0 for c in constraints], axis=0)
            if need.any():
                sel = np.flatnonzero(need)
                best = _best_distribution(
                    _dyn_at(dyn, sel), _elim_at(elim, sel), constraints, uu[sel], xx[sel]
                )
                chosen = one_distribution({f: families[f][sel] for f in best}, best)
                for fam, arr in chosen.items():
                    families[fam][sel] = arr
        families["eom"] = eom
        shape = (idx.size, theta.size)
        for fam, arr in families.items():
            out[fam][idx] = arr.reshape(shape).max(axis=1)
            out[fam + "_grid"][idx] = np.where(on_grid, arr, 0.0).reshape(shape).max(axis=1)
    return out


#: The per-point arrays of a PhaseDynamics (its B and L are constant).
_PER_POINT = ("s", "q", "dq", "ddq", "mass_matrix", "a", "b", "c", "J", "A")


def _dense_dynamics(ph, model, path, ss, j0, n_theta):
    """The phase's dynamics and elimination at the re-check's points ``ss``, shape
    (len(j0) * n_theta,): stage ``j0[i]``'s points ``θ = 0, ..., 1`` in turn.

    The first and last points of each stage are its grid points, whose dynamics the phase
    has (``ph.dyn``, ``ph.elim``: the same formulas at the same s, to the rounding of
    ``s_j + Δ_j``); only the interior points are evaluated here. They depend on the phase's
    body, path and points alone, so they are kept on ``ph`` (shared by the solves of one
    body, :func:`~topp_human.solver.assembly.prepare_phases`), read-only, by the points.
    """
    kept = ph.__dict__.setdefault("_dense_dynamics", {})
    key = (np.asarray(ss, dtype=float).tobytes(), np.asarray(j0).tobytes(), int(n_theta))
    hit = kept.get(key)
    if hit is None:
        hit = _evaluate_dense(ph, model, path, ss, j0, n_theta)
        freeze_arrays(*hit)
        while len(kept) >= DENSE_KEPT:
            kept.pop(next(iter(kept)))
        kept[key] = hit
    return hit


#: How many point sets :func:`_dense_dynamics` keeps per phase (oldest dropped first) [-].
DENSE_KEPT = 4


def _evaluate_dense(ph, model, path, ss, j0, n_theta):
    """:func:`_dense_dynamics`, evaluated."""
    grid = np.zeros((j0.size, n_theta), dtype=int)
    grid[:, 0], grid[:, -1] = j0, j0 + 1
    interior = np.zeros((j0.size, n_theta), dtype=bool)
    interior[:, 1:-1] = True
    interior = interior.ravel()
    if not interior.any():
        sel = grid.ravel()
        return _dyn_at(ph.dyn, sel), _elim_at(ph.elim, sel)
    dyn_in = ph.dynamics(model, path, ss[interior])
    elim_in = eliminate(dyn_in)
    at_grid = grid.ravel()[~interior]

    def merged(inner, outer):
        out = np.empty((ss.size, *inner.shape[1:]), dtype=inner.dtype)
        out[interior] = inner
        out[~interior] = outer[at_grid]
        return out

    dyn = replace(dyn_in, **{f: merged(getattr(dyn_in, f), getattr(ph.dyn, f)) for f in _PER_POINT})
    elim = type(elim_in)(
        *(merged(getattr(elim_in, f), getattr(ph.elim, f)) for f in ("Wu", "Wx", "Wc", "Nz"))
    )
    return dyn, elim


def _dyn_at(dyn, sel):
    """The phase dynamics at some of its points (index array ``sel``)."""
    return replace(dyn, **{f: getattr(dyn, f)[sel] for f in _PER_POINT})


def _elim_at(elim, sel):
    """The elimination at some of its points (index array ``sel``)."""
    return type(elim)(elim.Wu[sel], elim.Wx[sel], elim.Wc[sel], elim.Nz[sel])


def one_distribution(interpolated: dict, best: dict) -> dict:
    """Per point, the families' violations of ONE force distribution: the best one
    (:func:`_best_distribution`) where its largest violation over the families is below the
    interpolated one's, else the interpolated one.

    A family-wise minimum of the two would read each family from whichever distribution suits
    it, though no single distribution need meet them all: a re-check more lenient than the
    constraints.

    Parameters
    ----------
    interpolated, best : dict of str to ndarray, shape (N,)
        Relative violation (>= 0) per family at each of N points, the same families in both.

    Returns
    -------
    dict of str to ndarray, shape (N,)
    """
    if set(interpolated) != set(best):
        raise ValueError(f"families differ: {sorted(interpolated)} and {sorted(best)}")
    worst_lin = np.max([interpolated[f] for f in best], axis=0)
    worst_best = np.max([best[f] for f in best], axis=0)
    use = worst_best < worst_lin
    return {f: np.where(use, best[f], interpolated[f]) for f in best}


def _best_distribution(dyn, elim, constraints, u, x):
    """Per point, the free force components minimising the largest relative violation (each
    row relative to its ``Rows.scale``).

    At point n the LP is: minimise t over (z, t) subject to ``A_n z - t <= b_n`` (and the LP
    box), with ``A_n = C_w N_z / scale`` and ``b_n = (d - C_x x - C_w w_p) / scale``. With one
    free component, whose minimum is a V (:func:`_min_max_1d`), it is solved for all points at
    once; elsewhere (several components, or a minimum that is flat, unbounded or at the box)
    by the stage LP back end, point by point. There the back end's own optimum is taken
    unconfirmed where its z meets every row (``A_n z <= b_n`` in floating point): z is then a
    distribution under which no row is violated, which is the answer whatever the LP's exact
    optimum, so the confirmation could only return the same zeros. Elsewhere the LP is solved
    confirmed (:meth:`~topp_human.solver.passes.LPBackend.solve`). On fine grids DAQP's
    optimum often misses the row of t by up to 7e-7 (relative) at a degenerate vertex, each
    such LP then confirmed by HiGHS at about 1.5 ms: 153 of 763 LPs of an isometric solve on
    1600 stages, every one of them with a z that meets every row.

    Returns, per constraint family, the family's largest relative violation (>= 0) at that
    distribution, shape (N,).
    """
    parts = [c.rows(dyn, x) for c in constraints]  # exact at x (tangent point)
    rows = stack_rows(parts)
    scale = rows.scale
    family_of = np.array([c.family for c, r in zip(constraints, parts, strict=True)
                          for _ in r.names])  # fmt: skip
    wp = elim.w(u, x)
    A = np.matmul(rows.Cw, elim.Nz) / scale[None, :, None]  # (N, m, k)
    b = (rows.d - rows.Cx * x[:, None] - np.einsum("nmj,nj->nm", rows.Cw, wp)) / scale
    k = A.shape[2]
    z = np.full((u.size, k), np.nan)
    if k == 1:
        z[:, 0] = _min_max_1d(A[:, :, 0], b)
    viol = np.maximum(np.einsum("nmk,nk->nm", A, np.nan_to_num(z)) - b, 0.0)
    backend = LPBackend()
    c = np.zeros(k + 1)
    c[-1] = 1.0
    for n in np.flatnonzero(np.isnan(z[:, 0])):  # the rest: the LP, point by point
        G = np.hstack([A[n], -np.ones((A.shape[1], 1))])
        y = backend.unconfirmed(c, G, b[n])
        excess = None if y is None else A[n] @ y[:k] - b[n]
        if excess is None or excess.max() > 0.0:  # no certificate: the confirmed LP
            y = backend.solve(c, G, b[n])  # the optimum, or None (infeasible)
            excess = None if y is None else A[n] @ y[:k] - b[n]
        viol[n] = np.inf if excess is None else np.maximum(excess, 0.0)
    families = {cons.family: np.zeros(u.size) for cons in constraints}
    for f in families:
        sel = family_of == f
        if np.any(sel):
            families[f] = viol[:, sel].max(axis=1)
    return families


#: Points of :func:`_min_max_1d` per block (its pairs of rows take points × m² floats).
_BLOCK = 256


def _min_max_1d(a, b):
    """``argmin_z max_j (a_j z - b_j)`` at each point, where that minimum is a V, else NaN.

    A convex piecewise-linear function of one variable has its minimum where the largest
    line switches from a falling to a rising one, so (by LP duality) its value is the
    largest of the crossings of a rising line p (a_p > 0) with a falling one q (a_q < 0),
    ``z_pq = (b_p - b_q) / (a_p - a_q)``, and the minimiser is that crossing, unique unless a
    flat line (a_j = 0) is as high. NaN (the LP decides) where there is no rising or no
    falling line, a flat line reaches the minimum, or the crossing is outside half the LP
    box.

    Parameters
    ----------
    a, b : ndarray, shape (N, m)
        Slopes and offsets of each point's lines [-].

    Returns
    -------
    ndarray, shape (N,)
    """
    out = np.full(a.shape[0], np.nan)
    for lo in range(0, a.shape[0], _BLOCK):
        ab, bb = a[lo : lo + _BLOCK], b[lo : lo + _BLOCK]
        ap, aq = ab[:, :, None], ab[:, None, :]
        pair = (ap > 0.0) & (aq < 0.0)
        with np.errstate(divide="ignore", invalid="ignore"):
            zc = (bb[:, :, None] - bb[:, None, :]) / (ap - aq)
            value = np.where(pair, ap * zc - bb[:, :, None], -np.inf)
        best = value.reshape(ab.shape[0], -1).argmax(axis=1)
        rows = np.arange(ab.shape[0])
        t = value.reshape(ab.shape[0], -1)[rows, best]
        zs = zc.reshape(ab.shape[0], -1)[rows, best]
        flat = np.where(ab == 0.0, -bb, -np.inf).max(axis=1)
        ok = (
            np.isfinite(t)
            & (flat < t - 1e-12 * (1.0 + np.abs(t)))
            & (np.abs(zs) <= 0.5 * LP_BOX)
            & (np.abs(t) <= 0.5 * LP_BOX)
        )
        out[lo : lo + _BLOCK] = np.where(ok, zs, np.nan)
    return out
