"""The prescribed path of one step: q(s), q'(s), q''(s) over the phases.

:func:`step_path` builds a :class:`StepPath` from a subject, a gait pattern and a step length:

1. the phase table of the contact model (:mod:`topp_human.path.phases`) says how each leg is
   held in each phase;
2. :class:`~topp_human.path.construction.PathModel` turns it into formulas in the gait phase,
   with the contacts, the phase boundary conditions and the mirror symmetry of the step exact;
3. :func:`~topp_human.path.fit.fit_path` fits the timing map, the foot placement and the
   corrections so that the path follows the pattern as closely as the contacts allow;
4. :mod:`~topp_human.path.validation` checks the result.

The path parameter is the hip's progress (the paper's Eq. 22), ``s = (x_hip - x_i) / D_s``:
``x_hip(s) = x_i + D_s s`` exactly. ``q(s)`` is the configuration at the gait phase
``phi(s)`` (:meth:`StepPath.gait_phase`, the inverse of the timing map), and its derivatives
are exact (jets through every formula). Fitted paths are cached (by the subject's lengths, the
pattern, the step length and the options), so solves that differ only in strength reuse them.
"""

from __future__ import annotations

import logging
import math
from collections import OrderedDict
from dataclasses import dataclass, replace

import numpy as np

from ..dynamics.conventions import COORDINATES, JOINT_ANGLE_JACOBIAN, JOINT_ANGLE_OFFSET, JOINTS
from ..dynamics.model import PlanarHumanModel
from ..errors import ConfigError, PathError
from ..pattern import GaitPattern, load_pattern
from ..pattern.reference import TRIAL_PATTERN, force_plate
from ..subject import Subject
from . import jet as J
from .construction import HIP_REFERENCES, PathModel
from .fidelity import fidelity_of
from .fit import POLISH_GAIN, FitOptions, fit_path, shipped_step_length, warm_start
from .legs import LegGeometry
from .phases import CONTACT_MODELS, PHASES, contact_table
from .timing import initial_timing, inverse_timing, timing_jet
from .validation import check_path, reachable, valid_range

logger = logging.getLogger(__name__)

__all__ = [
    "StepPath",
    "PhasePath",
    "step_path",
    "PHASES",
    "COORDINATES",
    "JOINTS",
    "REAR_TOE_MODELS",
    "mirror",
    "joint_angles_from_q",
    "landmark_positions",
]

#: The contact models (``step_path(..., rear_toe=...)``), see :mod:`topp_human.path.phases`.
REAR_TOE_MODELS = tuple(CONTACT_MODELS)

#: How many fitted paths :func:`step_path` keeps (oldest dropped first).
PATH_CACHE_SIZE = 32

_PATH_CACHE: OrderedDict = OrderedDict()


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


def joint_angles_from_q(q: np.ndarray, offsets: bool = True) -> dict:
    """Anatomical joint angles from coordinates (or their derivatives when ``offsets=False``).

    Parameters
    ----------
    q : ndarray, shape (N, 11)
        Coordinates [m, rad] (or their s- or time-derivatives).
    offsets : bool
        Add the constant offsets (True for angles, False for derivatives).

    Returns
    -------
    dict of str to ndarray, shape (N,)
        Joint name (:data:`JOINTS`) to angle [rad].
    """
    q = np.atleast_2d(q)
    a = q @ JOINT_ANGLE_JACOBIAN.T
    if offsets:
        a = a + JOINT_ANGLE_OFFSET
    return {name: a[:, i] for i, name in enumerate(JOINTS)}


def landmark_positions(subject, q: np.ndarray) -> dict:
    """World positions of the landmarks (:data:`~topp_human.dynamics.LANDMARKS`) [m].

    Parameters
    ----------
    subject : Subject
    q : ndarray, shape (N, 11)

    Returns
    -------
    dict of str to ndarray, shape (N, 2)
    """
    return PlanarHumanModel.from_subject(subject).landmarks(np.atleast_2d(q))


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
    pattern_step_length : float
        The pattern's own step length on this subject [m]: the hip's progress over the stance
        foot with the pattern's angles and the subject's segment lengths.
    x_initial : float
        x_i, hip position at s = 0 [m] (the front heel is at x = 0).
    contacts : dict of str to float
        Fixed horizontal contact positions [m]: ``heel_r`` (DSP, SSP_FF), ``toe_r`` (the
        stance toe joint, SSP_FR), the rear foot's ``tip_l`` (rolling) or ``toe_l`` (flat) in
        DSP, and ``heel_l_strike``, the left heel at s = 1.
    events : dict of str to float
        Gait-cycle fractions of the events: right heel strike 0, left toe-off, right heel-off,
        left heel strike 0.5.
    rear_toe : str
        The contact model (:data:`REAR_TOE_MODELS`).
    hip_reference : str
        What the hip flexion follows (:data:`~topp_human.path.construction.HIP_REFERENCES`).
    fit : FitResult
        The fit's outcome (cost, evaluations, time).
    knots : tuple
        Points inside the phases where the path is less smooth: none (the corrections are
        polynomials in the gait phase), kept for the grid builder.
    cache_key : tuple
        Set by :func:`step_path`: what the path depends on besides its subject's segments
        (the key of its cache; the phases' dynamics are kept by it too,
        :func:`~topp_human.solver.assembly.prepare_phases`). Absent on a path built
        otherwise.
    """

    def __init__(
        self,
        subject,
        pattern,
        step_length=None,
        *,
        rear_toe: str = "rolling",
        hip_reference: str | None = None,
        fit_options: FitOptions | None = None,
        validate: bool = True,
        warm: bool = True,
    ):
        if rear_toe not in REAR_TOE_MODELS:
            raise ConfigError(
                f"rear_toe = {rear_toe!r} is not one of {REAR_TOE_MODELS}: 'rolling' (the "
                "default: the rear foot rolls over its toe tip in double support, as the gait "
                "data show) or 'flat' (the paper's DSP: rear toe link flat, toe joint fixed)."
            )
        fit_options, hip_reference = resolved_fit(
            fit_options, rear_toe, getattr(pattern, "name", None), hip_reference
        )
        if hip_reference not in HIP_REFERENCES:
            raise ConfigError(
                f"hip_reference = {hip_reference!r} is not one of {HIP_REFERENCES}: 'thigh' "
                "(the pattern's thigh angle from the model's trunk) or 'recorded' (the "
                "pattern's hip channel as recorded)."
            )
        self.subject = subject
        self.pattern = pattern
        self.rear_toe = rear_toe
        self.hip_reference = hip_reference
        self.geometry = LegGeometry.of(subject)
        g = self.geometry
        self.table = contact_table(rear_toe, heel=g.heel_depth > 0.0, ball=g.ball_depth > 0.0)
        *_, self.pattern_step_length, _ = initial_timing(pattern, self.geometry)
        if step_length is None:
            length = self.pattern_step_length
        else:
            if isinstance(step_length, bool) or not isinstance(step_length, (int, float)):
                raise ConfigError(f"step_length = {step_length!r} is not a number [m].")
            length = float(step_length)
            if not math.isfinite(length) or length <= 0.0:
                raise ConfigError(f"step_length = {length} m must be a positive number [m].")
        self.step_length = length
        self.fit_options = fit_options
        self.model = PathModel(
            self.geometry, pattern, length, self.table, hip_reference,
            continuity=fit_options.continuity, trunk_order=fit_options.trunk_order,
            heel_off=_heel_off(fit_options, self.geometry),
        )  # fmt: skip
        if validate and not reachable(self.model):
            raise _no_path(self, ["the legs cannot span this step"])
        start = warm_start(self.model, fit_options) if warm else None
        body = None
        if fit_options.dynamics:
            body = PlanarHumanModel.from_subject(subject)
        if fit_options.continuation and not (
            start is not None and _is_shipped_fit(subject, self.model, fit_options)
        ):
            self.fit = self._continued_fit(start, body, warm)
        else:  # one fit from the shipped start (the shipped fit itself: converged as it is)
            self.fit = fit_path(self.model, fit_options, start=start, body=body, polish=False)
        self._set_parameters(self.fit.parameters)
        if validate:
            problems = check_path(self)
            if problems:
                raise _no_path(self, problems)

    def _continued_fit(self, start, body, warm: bool):
        """The fit at this step length: from the shipped start and from the fits at the
        neighbouring points of the continuation lattice (:func:`continuation_lengths`): the
        one towards the pattern's own step length and, between lattice points, the one
        beyond. Each is polished (:func:`~topp_human.path.fit.polish_fit`), and the lowest
        cost is kept (the shipped start's unless another is lower by
        :data:`~topp_human.path.fit.POLISH_GAIN`)."""
        opts = self.fit_options
        first = fit_path(self.model, opts, start=start, body=body)
        own, length = self.pattern_step_length, self.step_length
        chain = continuation_lengths(own, length)
        neighbours = [chain[-1]] if chain else []
        beyond = lattice_beyond(own, length)
        if beyond is not None:
            neighbours.append(beyond)
        for d in neighbours if warm and start is not None else ():
            try:
                near = step_path(
                    self.subject, self.pattern, d, rear_toe=self.rear_toe,
                    hip_reference=self.hip_reference, fit_options=opts,
                )  # fmt: skip
            except PathError:
                continue
            p = np.array(near.parameters, dtype=float)
            p[self.model.layout.start] *= length / near.step_length
            other = fit_path(self.model, opts, start=p, body=body)
            logger.debug("path at %.4f m: cost %.6g kept, %.6g from the fit at %.4f m",
                         length, first.cost, other.cost, d)  # fmt: skip
            if other.cost < first.cost * (1.0 - POLISH_GAIN):
                first = other
        return first

    def _set_parameters(self, params: np.ndarray) -> None:
        self.parameters = np.asarray(params, dtype=float).copy()
        self.parameters.setflags(write=False)
        m = self.model
        self._bcs = m.boundaries(self.parameters)
        self._a, self._b = m.timing(self.parameters)
        self.x_initial = float(self.parameters[m.layout.start])
        ends = [float(timing_jet(J.variable(np.array([b])), self._a, self._b).v[0])
                for _, b in m.intervals]  # fmt: skip
        starts = [0.0] + ends[:-1]
        ends[-1] = 1.0
        self.phases = tuple(
            (p.name, a, b) for p, a, b in zip(self.table, starts, ends, strict=True)
        )
        self.events = {"right_heel_strike": 0.0, **m.events}
        self.contacts = {"heel_r": 0.0, "heel_l_strike": self.step_length}
        for k, phase in enumerate(self.table):
            for side in "rl":
                leg = phase.leg(side)
                if leg.contact is not None:
                    self.contacts.setdefault(f"{leg.contact}_{side}", m.contact_x[k][side])
        self.knots = ()
        self._phi_cache: OrderedDict = OrderedDict()

    # ----------------------------------------------------------------------------------------
    def timing_map(self, phi) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """The fitted timing map s(phi) and its derivatives (:mod:`topp_human.path.timing`).

        Parameters
        ----------
        phi : array_like, shape (N,)
            Right-leg gait phases [cycle fraction], in [0, 0.5] over the step.

        Returns
        -------
        s, ds_dphi, d2s_dphi2 : ndarray, shape (N,)
            Path position [-] and its first and second derivatives [per cycle, per cycle²]:
            at a time law phi(t) with constant dphi/dt = 1/T, ṡ = ds_dphi / T and
            s̈ = d2s_dphi2 / T² (the recorded law, :func:`topp_human.replay`).
        """
        phi = np.atleast_1d(np.asarray(phi, dtype=float))
        if phi.ndim != 1 or not np.all(np.isfinite(phi)):
            raise ConfigError(f"phi must be a 1-D array of finite gait phases, got {phi!r}.")
        jet = timing_jet(J.variable(phi), self._a, self._b)
        return jet.v.copy(), np.asarray(jet.d1).copy(), np.asarray(jet.d2).copy()

    def gait_phase(self, s) -> np.ndarray:
        """The right leg's gait-cycle fraction at which the pattern is read at path position s.

        Increasing, 0 at s = 0 and 0.5 at s = 1 (the inverse of the fitted timing map).

        Parameters
        ----------
        s : array_like, shape (N,)
            Path positions in [0, 1].

        Returns
        -------
        ndarray, shape (N,)
            phi(s) [cycle fraction].
        """
        return self._phi(self._validate_s(s)).v.copy()

    def _phi(self, s: np.ndarray):
        key = s.tobytes()
        hit = self._phi_cache.get(key)
        if hit is None:
            hit = inverse_timing(s, self._a, self._b)
            if len(self._phi_cache) >= 16:
                self._phi_cache.popitem(last=False)
            self._phi_cache[key] = hit
        return hit

    def fidelity(self):
        """The deviation of the path from its pattern, per joint (see
        :mod:`topp_human.path.fidelity`).

        Returns
        -------
        Fidelity
        """
        return fidelity_of(self)

    def phase_of(self, s) -> np.ndarray:
        """Index (0, 1, 2) of the phase each s belongs to; boundaries go to the later phase."""
        s = np.asarray(s, dtype=float)
        return np.searchsorted([b for _, _, b in self.phases[:-1]], s, side="right")

    def _validate_s(self, s) -> np.ndarray:
        s = np.atleast_1d(np.asarray(s, dtype=float))
        if s.ndim != 1:
            raise ConfigError(f"s must be a 1-D array of path positions, got shape {s.shape}.")
        if not np.all(np.isfinite(s)) or np.any(s < -1e-12) or np.any(s > 1.0 + 1e-12):
            bad = s[~(np.isfinite(s) & (s >= -1e-12) & (s <= 1.0 + 1e-12))][0]
            raise ConfigError(f"path position s = {bad} is outside the valid range [0, 1].")
        return np.clip(s, 0.0, 1.0)

    def state(self, s, phase: str):
        """The phase's :class:`~topp_human.path.construction.PhaseState` at s (jets in s)."""
        k = PHASES.index(phase)
        s = self._validate_s(s)
        phi = self._phi(s)
        x_hip = self.x_initial + self.step_length * J.variable(s)
        return self.model.evaluate(k, self.parameters, phi, x_hip, self._bcs)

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
            st = self.state(s[mask], name)
            for j, jet in enumerate(st.q):
                out[0][mask, j] = np.broadcast_to(jet.v, (int(mask.sum()),))
                out[1][mask, j] = np.broadcast_to(jet.d1, (int(mask.sum()),))
                out[2][mask, j] = np.broadcast_to(jet.d2, (int(mask.sum()),))
        return tuple(out)

    def phase(self, name: str) -> PhasePath:
        """The :class:`PhasePath` of one phase."""
        for pname, a, b in self.phases:
            if pname == name:
                return PhasePath(pname, a, b, self)
        raise ConfigError(f"phase = {name!r} is not one of {PHASES}.")

    def phase_spec(self, name: str):
        """The :class:`~topp_human.path.phases.PhaseSpec` of a phase on this path."""
        for phase in self.table:
            if phase.name == name:
                return phase.spec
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
        """A human-readable summary: phases, step length, joint ranges, fidelity."""
        s = np.linspace(0.0, 1.0, 1001)
        ang = self.joint_angles(s)
        z = self.q(s)[:, 1]
        (_, _, sc1), (_, _, sc2) = self.phases[0], self.phases[1]
        lines = [
            f"step path of a {self.subject.sex} subject ({self.subject.age_group}), "
            f"{self.subject.mass:.1f} kg, {self.subject.height:.2f} m, pattern "
            f"{getattr(self.pattern, 'name', '?')}, contact model {self.rear_toe!r}",
            f"  step length D_s = {self.step_length:.4f} m (pattern's own: "
            f"{self.pattern_step_length:.4f} m; paper: 0.70 m)",
            f"  phases: DSP [0, {sc1:.4f}], SSP_FF [{sc1:.4f}, {sc2:.4f}], "
            f"SSP_FR [{sc2:.4f}, 1]   (paper: s_c1 = 0.21, s_c2 = 0.58)",
            f"  hip height: {z.min():.4f} .. {z.max():.4f} m",
            "  joint ranges over the step [deg]:",
        ]
        for name in JOINTS:
            a = np.degrees(ang[name])
            lines.append(f"    {name:8s} {a.min():8.2f} .. {a.max():8.2f}")
        return "\n".join(lines)


#: The path fits (``solve(..., path_fit=...)``, :func:`path_fit_arguments`).
PATH_FITS = ("dynamic", "kinematic", "continued")


def path_fit_arguments(path_fit: str) -> dict:
    """The :func:`step_path` keywords of a named path fit.

    ``"dynamic"``: the defaults (the dynamically consistent fit where the pattern has the
    trial's force plate, :func:`resolved_fit`). ``"kinematic"``: the joint angles only,
    as the path was fitted before (``FitOptions(dynamics=False, trunk_order=0,
    continuity=1)``, the hip following the thigh's angle from the pattern's trunk).
    ``"continued"``: the dynamic fit continued along step length
    (``FitOptions(continuation=True)``): smooth in the step length, several fits per step
    length.
    """
    if path_fit == "dynamic":
        return {}
    if path_fit == "continued":
        return {"fit_options": FitOptions(continuation=True)}
    if path_fit == "kinematic":
        return {
            "fit_options": FitOptions(dynamics=False, trunk_order=0, continuity=1),
            "hip_reference": "thigh",
        }
    raise ConfigError(f"path_fit = {path_fit!r} is not one of {PATH_FITS}.")


def resolved_fit(
    fit_options: FitOptions | None,
    rear_toe: str,
    pattern_name: str | None = TRIAL_PATTERN,
    hip_reference: str | None = None,
) -> tuple[FitOptions, str]:
    """The fit options and hip reference a path uses, defaults resolved.

    The dynamically consistent fit applies to the rolling rear toe (the default) on the pattern
    recorded with the force plate (``"winter2009"``, the default). The paper's flat toe, whose
    contacts cannot reproduce the trial's ground reactions (``docs/dynamic-consistency.md``),
    and any other pattern (there is no force plate of its walk) get the kinematic fit.

    * No ``fit_options``: the dynamic fit's defaults (``FitOptions()``, C2 joins, a fitted
      trunk) where it applies, else the kinematic fit as before (:func:`path_fit_arguments`,
      ``"kinematic"``).
    * ``fit_options.dynamics = None``: whether the dynamic fit applies, as above;
      ``heel_off = None``: ``"kinematic"`` (``"pressure"`` is an option: it fits the trial's
      forces less well).
    * ``hip_reference = None``: the anatomical hip (``"recorded"``) with the dynamic fit,
      else the thigh's angle (``"thigh"``, as before).

    Returns
    -------
    (FitOptions, str)
    """
    applies = rear_toe != "flat" and pattern_name == TRIAL_PATTERN
    if fit_options is None:
        opts = FitOptions() if applies else path_fit_arguments("kinematic")["fit_options"]
    else:
        opts = fit_options
    if opts.dynamics is None:
        opts = replace(opts, dynamics=applies)
    if opts.heel_off is None:
        opts = replace(opts, heel_off="kinematic")
    if hip_reference is None:
        hip_reference = "recorded" if opts.dynamics else "thigh"
    return opts, hip_reference


def _heel_off(opts: FitOptions, geometry) -> float | None:
    """The heel-off event the path uses: the pattern's (None) or, for ``"pressure"``, where
    the trial's centre of pressure passes the toe joint (:mod:`topp_human.path.consistency`)."""
    if opts.heel_off == "kinematic":
        return None
    g = geometry
    return force_plate().pressure_heel_off(
        (g.heel_back + g.toe_forward) / (g.heel_back + g.toe_forward + g.toe_length)
    )


def _no_path(path: StepPath, problems: list[str]) -> PathError:
    lo, hi = valid_range(path.subject, path.pattern, path.rear_toe)
    return PathError(
        f"No valid step path for step_length = {path.step_length:.4f} m: "
        + "; ".join(problems)
        + f". The valid range for this subject and pattern is about [{lo:.3f}, {hi:.3f}] m "
        f"(the pattern's own step length is {path.pattern_step_length:.3f} m)."
    )


#: Spacing of the continuation lattice in step length, relative to the pattern's own [-].
CONTINUATION_STEP = 0.025


def continuation_lengths(own: float, step_length: float) -> tuple[float, ...]:
    """The lattice step lengths [m] from the pattern's own towards ``step_length``, strictly
    between: ``own * (1 + k * CONTINUATION_STEP)``, k = ±1, ±2, ... (empty within one spacing
    of the pattern's own). The fit at a step length starts from the lattice's last point (its
    neighbour towards the pattern's own), whose fit starts from the one before, so the fits
    follow one branch of minima from the pattern's own step length."""
    k = (step_length / own - 1.0) / CONTINUATION_STEP
    n = math.ceil(abs(k) - 1e-9) - 1  # a lattice point itself starts from the one before
    sign = 1.0 if k > 0 else -1.0
    return tuple(own * (1.0 + sign * j * CONTINUATION_STEP) for j in range(1, n + 1))


def lattice_beyond(own: float, step_length: float) -> float | None:
    """The continuation lattice's first point [m] beyond ``step_length`` (away from the
    pattern's own), or None if ``step_length`` is a lattice point (whose fit starts only from
    the point before it, so that the lattice's fits never start from each other in a loop)."""
    k = (step_length / own - 1.0) / CONTINUATION_STEP
    if abs(k - round(k)) < 1e-9:
        return None
    return own * (1.0 + math.copysign(math.ceil(abs(k)), k) * CONTINUATION_STEP)


def _is_shipped_fit(subject, model, fit_options) -> bool:
    """Is this the shipped, converged fit itself: the default body (of this foot) at the
    shipped fit's step length (:func:`~topp_human.path.fit.shipped_step_length`)?"""
    if shipped_step_length(model, fit_options) != model.step_length:
        return False
    return subject.segments == Subject(foot=subject.foot_geometry).segments


def _cache_key(subject, pattern, step_length, rear_toe, hip_reference, fit_options):
    g = LegGeometry.of(subject)
    pattern_key = (getattr(pattern, "name", None), id(pattern))
    try:
        pattern_key = hash(pattern)
    except TypeError:
        pass
    return (g, pattern_key, step_length, rear_toe, hip_reference, fit_options)


def step_path(
    subject=None,
    pattern=None,
    step_length: float | None = None,
    *,
    rear_toe: str = "rolling",
    hip_reference: str | None = None,
    fit_options: FitOptions | None = None,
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
        length on this subject (:attr:`StepPath.pattern_step_length`).
    rear_toe : {"rolling", "flat"}, default "rolling"
        The contact model (:mod:`topp_human.path.phases`): ``"rolling"``, the rear foot rolls
        over its toe tip in double support as the gait data show; ``"flat"``, the paper's DSP
        with the rear toe link flat and its toe joint fixed.
    hip_reference : {"thigh", "recorded"}, optional
        What the path's hip flexion follows: the pattern's thigh angle measured from the
        model's trunk, or the pattern's hip channel as recorded, the anatomical hip (thigh
        relative to trunk). Default: ``"recorded"`` with the dynamically consistent fit,
        ``"thigh"`` with the kinematic one (:func:`resolved_fit`, ``docs/step-path.md``).
    fit_options : FitOptions, optional
        Weights and resolution of the fit (:class:`~topp_human.path.fit.FitOptions`); default
        the dynamically consistent fit where the trial's force plate applies
        (:func:`resolved_fit`, ``docs/dynamic-consistency.md``).

    Returns
    -------
    StepPath

    Raises
    ------
    PathError
        If no valid path exists for this step length (the message gives the valid range).

    Notes
    -----
    The path follows the pattern as closely as each phase's contacts allow: see
    :mod:`topp_human.path.fit` for the problem solved and ``docs/step-path.md`` for the
    resulting fidelity. Paths are cached; the same arguments return the same object.
    """
    if subject is None:
        subject = Subject.default()
    elif not isinstance(subject, Subject):
        raise ConfigError(
            f"subject = {subject!r} must be a topp_human.Subject (or None for the default "
            "subject), e.g. Subject(mass=70.0, height=1.70, sex='male', age_group='18-25')."
        )
    if not isinstance(pattern, GaitPattern):
        pattern = load_pattern(pattern)  # a name, a path, or None; ConfigError otherwise
    if fit_options is not None and not isinstance(fit_options, FitOptions):
        raise ConfigError(f"fit_options = {fit_options!r} must be a FitOptions or None.")
    fit_options, hip_reference = resolved_fit(
        fit_options, rear_toe, getattr(pattern, "name", None), hip_reference
    )
    key = _cache_key(subject, pattern, step_length, rear_toe, hip_reference, fit_options)
    hit = _PATH_CACHE.get(key)
    if hit is not None and hit.subject.segments == subject.segments:
        _PATH_CACHE.move_to_end(key)
        return _rebind(hit, subject)
    path = StepPath(
        subject, pattern, step_length, rear_toe=rear_toe, hip_reference=hip_reference,
        fit_options=fit_options,
    )  # fmt: skip
    path.cache_key = key  # what the path depends on besides its subject's segments
    _PATH_CACHE[key] = path
    if len(_PATH_CACHE) > PATH_CACHE_SIZE:
        _PATH_CACHE.popitem(last=False)
    return path


def _rebind(path: StepPath, subject) -> StepPath:
    """The cached path for another subject with the same lengths (strength may differ)."""
    if path.subject is subject:
        return path
    clone = object.__new__(StepPath)
    clone.__dict__.update(path.__dict__)
    clone.subject = subject
    return clone
