r"""Fitting the step path to the pattern: inverse kinematics over the whole step.

The problem. Over the step, find the path that meets every phase's contacts exactly and stays
as close to the pattern as they allow. The unknowns are the timing map (which gait phase the
path shows at each s, :mod:`~topp_human.path.timing`), the hip's position over the front heel
at heel strike (the foot placement), and the corrections of the free variables
(:mod:`~topp_human.path.corrections`); the contacts, the phase boundary conditions and the
mirror symmetry of the step hold by construction (:mod:`~topp_human.path.construction`), so
the fit is an unconstrained nonlinear least-squares problem,

.. math::

    \min_p \sum_{\text{phases}} \sum_i \sum_{j}
        w_j^2 \left[(\theta_j - \hat\theta_j)^2
        + c_1^2 (\theta_j' - \hat\theta_j')^2 + c_2^2 (\theta_j'' - \hat\theta_j'')^2\right]
        + w_\alpha^2 (\alpha - \hat\alpha)^2 + \text{penalties} + \rho^2 |p|^2,

over gait phases phi_i spread evenly in each phase: theta_j are the hip, knee and ankle angles
of both legs and hat theta_j the pattern's at the same gait phase (primes: d/dphi, so the path
also moves like the pattern, not only passes through its postures), alpha the foot angle of a
foot on the ground, and the penalties keep every contact meaningful (a heel-pivoting foot
toes up, a toe-pivoting one heel up, a rolling toe link above the ground), the closed leg's
knee flexed, the swing foot above the ground and the timing map increasing. It is the
inverse-kinematics fit of a model to markers, with the pattern's angles as the markers.

It is solved with :func:`scipy.optimize.least_squares`; the Jacobian comes from forward
differences computed all at once (every parameter's perturbation is one row of a batch that
the formulas evaluate together).
"""

from __future__ import annotations

import json
import logging
import time
from dataclasses import dataclass, field, replace
from importlib import resources

import numpy as np
from scipy.optimize import least_squares

from . import jet as J
from .consistency import DynamicResiduals
from .timing import initial_timing, timing_jet

logger = logging.getLogger(__name__)

__all__ = [
    "FitOptions",
    "FitResult",
    "WARM_START_FILE",
    "fit_path",
    "initial_parameters",
    "polish_fit",
    "shipped_step_length",
    "warm_key",
    "warm_start",
]

#: Relative step of the forward differences of the fit's Jacobian [-].
FD_STEP = 1e-7

#: Relative tolerance of the polishing run of :func:`fit_path` (``ftol``, ``xtol``) [-].
POLISH_TOLERANCE = 1e-10
#: Budget of the polishing run (function evaluations) [-].
POLISH_EVALUATIONS = 150
#: Relative decrease of the cost [-] by which the polishing run must improve on the first
#: fit to be kept: above the drift along the flat floor of a converged fit (6e-8 at the
#: default subject's own step length, 1.6e-7 at 0.70 m), below the gain where the first fit
#: stalled (3.6e-3 at 0.695 m). A converged fit is kept as it is.
POLISH_GAIN = 1e-5

#: The joints whose angles the fit follows.
FIT_JOINTS = ("hip", "knee", "ankle")


@dataclass(frozen=True)
class FitOptions:
    """Weights and resolution of the path fit (see the module docstring).

    Attributes
    ----------
    samples : int
        Gait phases per phase at which the deviations are taken.
    joint_weight : float
        w_j [1/rad], the same for hip, knee and ankle.
    foot_weight : float
        w_alpha [1/rad], weight of the foot's angle to the ground of a foot in contact.
    toe_weight : float
        Weight of the swinging toe's angle [1/rad]; the pattern has no toe channel, so a swinging
        toe is pulled towards neutral (0), with its slope and curvature.
    slope_weight, curvature_weight : float
        c_1 [cycle] and c_2 [cycle²]: weights of the first and second derivatives with
        respect to the gait phase relative to the angles (0.02 cycle: an error of 1 rad per
        cycle in a slope costs as much as 0.02 rad in an angle).
    height_weight : float
        Weight of the hip height's slope and curvature [1/m] relative to the pattern's
        (half-cycle-periodic part of its ``hip_height`` channel, when it has one): the hip's
        vertical motion, not its level, which depends on the subject's legs (1/0.0175 m: 1 cm
        costs as much as 1 deg).
    timing_weight : float
        Weight of the timing map's departure from a steady hip speed, ``ds/dphi / 2 - 1``
        and of its curvature ``d²s/dphi² / 2`` (times the curvature weight): the pattern's hip
        moves forward at a nearly constant speed, so its gait phase runs evenly with s; without
        this the fit could replay the pattern unevenly to follow its angles, at the cost of
        accelerations the pattern does not have [-].
    penalty_weight : float
        Weight of the validity penalties [1/rad, 1/m].
    ridge : float
        rho, the pull of every correction coefficient towards 0 (keeps the fit unique where
        the pattern does not decide) [1/rad].
    tolerance : float
        Relative tolerance on the cost and the parameters at which the least-squares solver
        stops (``ftol``, ``xtol`` of :func:`scipy.optimize.least_squares`) [-].
    max_evaluations : int
        Budget of the least-squares solver per stage (function evaluations).
    continuity : {1, 2}
        Smoothness of the path across the phase joins: 2 (default) matches value, slope and
        curvature (the accelerations, which the dynamics see, do not jump); 1 value and slope
        (the previous path).
    trunk_order : int
        Harmonics of the trunk's fitted correction (0: the trunk is the pattern's,
        :meth:`~topp_human.path.construction.PathModel.trunk`).
    trunk_weight : float
        Weight of the trunk angle's (and, times ``slope_weight``, its slope's) departure from
        the pattern's [1/rad], when ``trunk_order > 0``.
    dynamics : bool or None
        Add the dynamic residuals at the trial's timing (:mod:`topp_human.path.consistency`):
        ground reaction, centre of pressure, support and single-support moments. None (default):
        on for the rolling rear toe with the built-in ``"winter2009"`` pattern (the trial of
        the force plate), off otherwise (:func:`~topp_human.path.step_path.resolved_fit`).
    heel_off : {"pressure", "kinematic"} or None
        Where SSP_FF ends: ``"pressure"``, where the trial's centre of pressure passes the
        model's toe joint (the foot can turn about the toe joint only once the load is ahead of
        it; 0.333 of the cycle with the default foot); ``"kinematic"``, the pattern's heel-off
        from its foot angle (0.252). None: ``"kinematic"`` (with ``"pressure"`` the dynamic fit
        meets the trial's forces less well: ``docs/dynamic-consistency.md``).
    grf_weight : float
        Weight of the ground reaction's departure from the trial's [1/BW].
    cop_weight : float
        Weight of the centre of pressure's departure from the trial's, as a moment per body
        weight and foot length [-].
    support_weight, support_margin : float
        Weight of the centre of pressure outside the support [-], and how far inside its edges
        it is held [m].
    moment_weight : float
        Weight of the single-support hip, knee and ankle moments' departure from Winter's
        (1991) [kg/(N·m)].
    continuation : bool
        Continue the fit along step length (``solve(..., path_fit="continued")``): at a step
        length other than the shipped fit's, the fit is polished
        (:func:`polish_fit`) and also started from the fitted paths of its neighbours on a
        lattice of step lengths from the pattern's own
        (:func:`~topp_human.path.step_path.continuation_lengths`), and the lowest cost is
        kept, so that the paths follow one branch of the fit's minima and the speed has no
        dips over step length. It costs several fits per step length (about 20-80 s on
        2 cores, against 2-3 s), so it is off by default. Not part of the warm-start key
        (``repr``): the same shipped fit starts both.
    """

    samples: int = 31
    joint_weight: float = 1.0
    foot_weight: float = 0.5
    toe_weight: float = 0.3
    slope_weight: float = 0.02
    curvature_weight: float = 0.001
    height_weight: float = 57.3
    timing_weight: float = 1.0
    penalty_weight: float = 300.0
    ridge: float = 1e-3
    tolerance: float = 1e-6
    max_evaluations: int = 200
    continuity: int = 2
    trunk_order: int = 3
    dynamics: bool | None = None
    heel_off: str | None = None
    trunk_weight: float = 1.0
    grf_weight: float = 2.0
    cop_weight: float = 1.0
    support_weight: float = 30.0
    support_margin: float = 0.01
    moment_weight: float = 0.15
    continuation: bool = field(default=False, repr=False)


@dataclass(frozen=True)
class FitResult:
    """Outcome of :func:`fit_path`.

    Attributes
    ----------
    parameters : ndarray, shape (P,)
        The fitted parameter vector (layout:
        :class:`~topp_human.path.construction.ParameterLayout`).
    cost : float
        Half the sum of squared residuals at the solution.
    evaluations : int
        Function evaluations used.
    seconds : float
        Wall time of the fit [s].
    status : str
        The solver's message.
    """

    parameters: np.ndarray
    cost: float
    evaluations: int
    seconds: float
    status: str


#: Package data file with fitted parameters of the default subject, used as warm starts.
WARM_START_FILE = "path_warm_starts.json"


def warm_key(model, options) -> str:
    """The key of a fit in the warm-start table: pattern, contact model, hip reference,
    parameter layout and fit options (``repr``)."""
    return "|".join(
        (
            getattr(model.pattern, "name", "?"),
            model.contact_model,
            model.hip_reference,
            f"P={model.layout.size}",
            repr(options),
        )
    )


def warm_start(model, options: FitOptions | None = None) -> np.ndarray | None:
    """A starting point from the shipped fits of the default subject, or None.

    The file ``topp_human/data/path_warm_starts.json`` holds the fitted parameters of the
    default subject at the pattern's own step length, per pattern, contact model, hip
    reference, parameter layout and fit options (:func:`warm_key`; written by
    ``python tools/write_warm_starts.py``). A path with the
    same keys starts from them, with the hip's start scaled to its step length; the fit then
    runs to convergence as from any start (tests check that a warm and a cold start reach the
    same parameters). Without a matching entry the fit starts cold.
    """
    entry = _warm_entry(model, options)
    if entry is None:
        return None
    p = np.asarray(entry["parameters"], dtype=float)
    p[model.layout.start] *= model.step_length / float(entry["step_length"])
    return p


def _warm_entry(model, options: FitOptions | None) -> dict | None:
    """The shipped table's entry for this model and options, or None."""
    options = options or FitOptions()
    try:
        table = json.loads(
            (resources.files("topp_human") / "data" / WARM_START_FILE).read_text("utf-8")
        )
    except FileNotFoundError:
        return None
    return table.get(warm_key(model, options))


def shipped_step_length(model, options: FitOptions | None = None) -> float | None:
    """The step length [m] of the shipped fit that :func:`warm_start` starts this model from
    (the default subject's own), or None without one. A model of the default subject at this
    step length starts from its own converged fit."""
    entry = _warm_entry(model, options)
    return None if entry is None else float(entry["step_length"])


def initial_parameters(model) -> np.ndarray:
    """Starting point: the stance leg's own timing, the pattern's foot placement, no
    corrections."""
    a, b, length, x_start = initial_timing(model.pattern, model.geometry, model.layout.order)
    p = np.zeros(model.layout.size)
    sa, sb = model.layout.timing
    p[sa], p[sb] = a, b
    p[model.layout.start] = x_start * model.step_length / length
    return p


class _Objective:
    """Residuals of the fit for a batch of parameter vectors."""

    def __init__(self, model, options: FitOptions, body=None):
        self.model = model
        self.options = options
        self.dynamics = None
        self.samples = [np.linspace(a, b, options.samples) for a, b in model.intervals]
        self.jets = [J.variable(phi) for phi in self.samples]
        # pattern references at the samples (constant during the fit)
        self.refs = []
        for phase, phi in zip(model.phases, self.samples, strict=True):
            refs = {}
            for s in "rl":
                for name in FIT_JOINTS:
                    refs[(s, name)] = model.reference_at(name, s, phi)
                if phase.leg(s).contact is not None and "alpha" in phase.leg(s).variables:
                    refs[(s, "alpha")] = model.reference_at("alpha", s, phi)
                if "toe" in phase.leg(s).variables:
                    refs[(s, "toe")] = model.reference_at("toe", s, phi)
            self.refs.append(refs)
        height = model.pattern.channels.get("hip_height")
        self.height = None
        if height is not None:  # the pattern's hip height, its half-cycle-periodic part
            even = height.even()
            self.height = [J.compose(even, J.variable(phi)) for phi in self.samples]
        speed = getattr(model.pattern, "forward_speed", None)
        self.pace = [np.full(phi.shape, 2.0) for phi in self.samples]
        if speed is not None:  # ds/dphi of the pattern's own pace (half-cycle-periodic part)
            even = speed.even()
            mean = even.a0
            self.pace = [2.0 * even(phi) / mean for phi in self.samples]
        self.coefficients = np.ones(model.layout.size, dtype=bool)
        self.coefficients[: model.layout.start + 1] = False
        self.trunk_ref = None
        if model.trunk_order > 0:  # the trunk follows the pattern's (its full channel)
            self.trunk_ref = [J.compose(model.pattern.channels["trunk"], J.variable(phi))
                              for phi in self.samples]  # fmt: skip
        if options.dynamics:
            self.dynamics = DynamicResiduals(model, body, self.samples, options)

    def __call__(self, params: np.ndarray) -> np.ndarray:
        """Residuals, shape (B, R) for params (B, P)."""
        opt = self.options
        model = self.model
        states = model.evaluate_all(params, self.jets)
        out = []
        w = opt.joint_weight
        for k, pj in enumerate(self.jets):
            st = states[k]
            refs = self.refs[k]
            for (s, name), ref in refs.items():
                got = st.legs[s][name]
                if name == "alpha":
                    out.append(opt.foot_weight * (got.v - ref.v))
                    continue
                wj = opt.toe_weight if name == "toe" else w
                out.append(wj * (got.v - ref.v))
                out.append(wj * opt.slope_weight * (got.d1 - ref.d1))
                out.append(wj * opt.curvature_weight * (got.d2 - ref.d2))
            for _, pen in st.penalties:
                out.append(opt.penalty_weight * np.minimum(pen, 0.0))
            if self.height is not None:
                z, zr = st.q[1], self.height[k]
                wh = opt.height_weight
                out.append(wh * opt.slope_weight * (z.d1 - zr.d1))
                out.append(wh * opt.curvature_weight * (z.d2 - zr.d2))
            if self.trunk_ref is not None:
                got, ref = st.q[2], self.trunk_ref[k]  # the trunk of the evaluated state
                wt = opt.trunk_weight
                out.append(wt * (got.v - ref.v))
                out.append(wt * opt.slope_weight * (got.d1 - ref.d1))
            if self.dynamics is not None:
                out += self.dynamics(k, st)
            a, b = model.timing(params)
            sj = timing_jet(pj, a, b)
            out.append(opt.penalty_weight * np.minimum(sj.d1 - 0.2, 0.0))
            out.append(opt.timing_weight * (sj.d1 / self.pace[k] - 1.0))
            out.append(opt.timing_weight * opt.curvature_weight * 0.5 * sj.d2)
        batch = params.shape[0]
        res = [np.broadcast_to(np.asarray(r, dtype=float), (batch, np.shape(r)[-1])) for r in out]
        res.append(opt.ridge * params[:, self.coefficients])
        return np.concatenate(res, axis=1)


def fit_path(
    model, options: FitOptions | None = None, start=None, body=None, polish: bool = True
) -> FitResult:
    """Fit a :class:`~topp_human.path.construction.PathModel`'s parameters to its pattern.

    Parameters
    ----------
    model : PathModel
    options : FitOptions, optional
    start : ndarray, shape (P,), optional
        Starting parameters (default :func:`initial_parameters`).
    body : PlanarHumanModel, optional
        The subject's masses and inertias, needed when ``options.dynamics`` (the dynamic
        residuals, :mod:`topp_human.path.consistency`).
    polish : bool, default True
        After the fit, run on with tighter tests (:data:`POLISH_TOLERANCE`) and keep the result
        if it lowers the cost by more than :data:`POLISH_GAIN` (relative). False for a start
        that is already a converged fit of this very problem (the shipped fit of the default
        subject at its own step length, :func:`warm_start`).

    Returns
    -------
    FitResult
    """
    options = options or FitOptions()
    t0 = time.perf_counter()
    evaluations = 0
    if start is None:
        # continuation: the validity penalties first at a tenth of their weight (the fit then
        # converges in a few Gauss-Newton steps), then at full weight from there; a dynamic fit
        # starts from the kinematic one
        p = initial_parameters(model)
        stages = [replace(options, penalty_weight=0.1 * options.penalty_weight, dynamics=False),
                  replace(options, dynamics=False)]  # fmt: skip
        if options.dynamics:
            stages.append(options)
    else:  # a start near the solution (a warm start): the full problem at once
        p = np.asarray(start, dtype=float).copy()
        stages = [options]
    for stage in stages:
        objective = _Objective(model, stage, body)

        def fun(x, objective=objective):
            return objective(x[None, :])[0]

        def jac(x, objective=objective):
            h = FD_STEP * np.maximum(1.0, np.abs(x))
            r = objective(np.vstack([x[None, :], x[None, :] + np.diag(h)]))
            return ((r[1:] - r[0]) / h[:, None]).T

        sol = least_squares(
            fun, p, jac=jac, method="lm", ftol=options.tolerance, xtol=options.tolerance,
            max_nfev=options.max_evaluations,
        )  # fmt: skip
        p = np.asarray(sol.x)
        evaluations += int(sol.nfev)
        logger.debug("path fit stage: cost %.4g, %d evaluations", sol.cost, sol.nfev)
    seconds = time.perf_counter() - t0
    logger.info(
        "path fit: cost %.4g after %d evaluations (%.2f s): %s", sol.cost, evaluations, seconds,
        sol.message,
    )  # fmt: skip
    fit = FitResult(p, float(sol.cost), evaluations, seconds, str(sol.message))
    return polish_fit(model, options, fit, body) if polish else fit


def polish_fit(model, options: FitOptions, fit: FitResult, body=None) -> FitResult:
    """Run on from a fit with tighter tests; the result if it lowers the cost markedly.

    The solver's stopping tests are relative to a cost dominated by the pattern's irreducible
    misfit, so it can stop on a stalled step in a narrow valley, far from the minimum (at
    0.695 m for the default subject: cost 3.2744 where the minimum is 3.2626, and a step 1.7 %
    slower). The fit runs on from there with :data:`POLISH_TOLERANCE`; its end point is kept
    if it lowers the cost by more than :data:`POLISH_GAIN` (relative), else ``fit`` is
    returned unchanged (a converged fit only drifts along the valley's floor).
    """
    t0 = time.perf_counter()
    objective = _Objective(model, options, body)

    def fun(x):
        return objective(x[None, :])[0]

    def jac(x):
        h = FD_STEP * np.maximum(1.0, np.abs(x))
        r = objective(np.vstack([x[None, :], x[None, :] + np.diag(h)]))
        return ((r[1:] - r[0]) / h[:, None]).T

    again = least_squares(
        fun, fit.parameters, jac=jac, method="lm", ftol=POLISH_TOLERANCE, xtol=POLISH_TOLERANCE,
        max_nfev=POLISH_EVALUATIONS,
    )  # fmt: skip
    seconds = fit.seconds + time.perf_counter() - t0
    evaluations = fit.evaluations + int(again.nfev)
    logger.debug("path fit polish: cost %.6g -> %.6g (%d evaluations)", fit.cost, again.cost,
                 again.nfev)  # fmt: skip
    if again.cost < fit.cost * (1.0 - POLISH_GAIN):
        return FitResult(np.asarray(again.x), float(again.cost), evaluations, seconds,
                         str(again.message))  # fmt: skip
    return replace(fit, evaluations=evaluations, seconds=seconds)
