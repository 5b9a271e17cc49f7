"""Joint torque limits: Anderson et al. (2007) angle- and velocity-dependent, or constant."""

from __future__ import annotations

import math

import numpy as np

from ..dynamics.conventions import JOINT_ANGLE_JACOBIAN, JOINTS
from ..dynamics.conventions import joint_angles as _joint_angles
from ..errors import ConfigError
from ..subject.strength import isometric_constant_limits
from .base import PathConstraint, Rows

__all__ = ["TorqueLimits", "TORQUE_MODELS", "TOE_MODELS"]

#: Names of the torque-limit models.
TORQUE_MODELS = ("anderson2007", "isometric")
#: Toe-joint models: the strength's torque box, a rigid (unbounded) or a passive (zero) joint.
TOE_MODELS = ("limited", "locked", "free")


class TorqueLimits(PathConstraint):
    """Box limits ``tau_min <= tau_j <= tau_max`` on every actuated joint of a phase (Eq. 15).

    Parameters
    ----------
    strength : Strength
        The subject's strength (Anderson parameters, scale factors, toe limits).
    model : {"anderson2007", "isometric"}
        ``"anderson2007"``: Eqs. 12-14, depending on the joint angle and on the angular velocity
        ``theta_dot = theta'(s) ṡ`` (hip, knee, ankle); ``"isometric"``: the constant peak
        isometric torques of :func:`~topp_human.subject.strength.isometric_constant_limits`
        (the paper's comparison case). The toe joint uses ``strength.toe`` in both models.
    velocity_dependent : bool, default True
        ``False`` evaluates the Anderson limits at ``theta_dot = 0`` at every speed (angle
        dependent only; no linearisation, so the solver needs no fixed point). No effect on
        ``"isometric"``, which does not depend on velocity.
    toe : {"limited", "locked", "free"}, default "limited"
        The toe (metatarsophalangeal) joint where it is actuated (the rear foot in DSP, the
        stance foot in SSP_FR): ``"limited"`` the constant box of ``strength.toe``;
        ``"locked"`` no torque rows (the joint transmits any torque it must, as a rigid foot
        would; limits reported as -inf, +inf); ``"free"`` a passive hinge, ``tau_toe = 0``
        (both limits 0), so the toe link carries no moment and the stance foot pivots freely
        about the toe joint.

    Notes
    -----
    The Anderson limits are not linear in x = ṡ². Around a reference ``x_ref > 0`` they are
    replaced by their tangent in x:
    ``tau_lim(x) ~ tau_lim(x_ref) + tau_lim'(theta_dot) theta' (x - x_ref) / (2 sqrt(x_ref))``,
    exact at ``x = x_ref``; with ``x_ref = None`` (or where ``x_ref <= 0``) the static limits
    (theta_dot = 0) are used. The fixed point in :mod:`topp_human.solver` moves ``x_ref`` to the
    solution until it no longer changes, so the converged solution satisfies the true limits.
    With ``linearisation = "secant"`` the chord through the static limit (x = 0) and the limit at
    x_ref is used instead (also exact at x_ref; see the attribute).
    """

    family = "torque"

    def __init__(
        self,
        strength,
        model: str = "anderson2007",
        *,
        velocity_dependent: bool = True,
        toe: str = "limited",
    ):
        if model not in TORQUE_MODELS:
            raise ConfigError(
                f"torque_limits = {model!r} is not one of {TORQUE_MODELS}: 'anderson2007' "
                "(angle and velocity dependent) or 'isometric' (constant peak torques)."
            )
        if not isinstance(velocity_dependent, bool):
            raise ConfigError(
                f"velocity_dependent = {velocity_dependent!r} must be True (Anderson limits at "
                "the joint velocity) or False (at theta_dot = 0)."
            )
        if toe not in TOE_MODELS:
            raise ConfigError(
                f"toe = {toe!r} is not one of {TOE_MODELS}: 'limited' (toe torque box), "
                "'locked' (unbounded toe torque, rigid foot) or 'free' (zero toe torque, "
                "passive hinge)."
            )
        self.strength = strength
        self.model = model
        self.velocity_dependent = velocity_dependent
        self.toe = toe
        self._constant = isometric_constant_limits(strength) if model == "isometric" else None
        #: How the velocity-dependent limits are linearised in x around x_ref: "tangent"
        #: (the default; Newton-like, quadratic convergence of the fixed point) or "secant"
        #: (the chord through the static limit at x = 0 and the limit at x_ref). Both are exact
        #: at x_ref, so a converged fixed point meets the true limits either way; the solver
        #: falls back to the secant when a tangent iteration leaves no admissible motion (the
        #: tangent under-estimates a convex limit below x_ref).
        self.linearisation = "tangent"

    @property
    def depends_on_velocity(self) -> bool:
        """Whether the limits change with the joint velocity (the solver then iterates)."""
        return self._constant is None and self.velocity_dependent

    def limits(self, joint: str, theta, thetadot):
        """True limits (tau_min, tau_max) [N·m] of an anatomical joint such as ``"ankle_r"``."""
        base = joint.rsplit("_", 1)[0]
        theta = np.asarray(theta, dtype=float)
        if base == "toe" and self.toe != "limited":
            bound = math.inf if self.toe == "locked" else 0.0
            return np.full(theta.shape, -bound), np.full(theta.shape, bound)
        if self._constant is not None:
            lo, hi = self._constant[base]
            return np.full(theta.shape, lo), np.full(theta.shape, hi)
        if not self.velocity_dependent:
            thetadot = np.zeros(np.broadcast_shapes(theta.shape, np.shape(thetadot)))
        return self.strength.limits(base, theta, thetadot)

    def _limits_and_slopes(self, joint, theta, dtheta, x_ref):
        """Limits at x_ref and their slopes in x (zero for static or constant limits)."""
        n = theta.shape[0]
        if x_ref is None:
            x_ref = np.zeros(n)
        x_ref = np.asarray(x_ref, dtype=float)
        sdot = np.sqrt(np.maximum(x_ref, 0.0))
        lo, hi = self.limits(joint, theta, dtheta * sdot)
        base = joint.rsplit("_", 1)[0]
        if not self.depends_on_velocity or base == "toe":
            return lo, hi, np.zeros(n), np.zeros(n)
        moving = x_ref > 0.0
        if self.linearisation == "secant":
            lo0, hi0 = self.limits(joint, theta, np.zeros(n))
            inv = np.where(moving, 1.0 / np.where(moving, x_ref, 1.0), 0.0)
            return lo, hi, (lo - lo0) * inv, (hi - hi0) * inv
        side = np.where(dtheta >= 0.0, 1.0, -1.0)
        dlo, dhi = self.strength.limit_derivatives(base, theta, dtheta * sdot, side=side)
        factor = np.where(moving, dtheta / (2.0 * np.where(moving, sdot, 1.0)), 0.0)
        return lo, hi, dlo * factor, dhi * factor

    def rows(self, dyn, x_ref=None) -> Rows:
        n = dyn.s.size
        n_w = dyn.A.shape[2]
        actuated = dyn.spec.actuated
        if self.toe == "locked":  # no rows for the toe: its torque is unbounded
            actuated = tuple(j for j in actuated if not j.startswith("toe_"))
        angles = _joint_angles(dyn.q)
        dangles = dyn.dq @ np.asarray(JOINT_ANGLE_JACOBIAN).T
        m = 2 * len(actuated)
        Cw = np.zeros((n, m, n_w))
        Cx = np.zeros((n, m))
        d = np.zeros((n, m))
        names, scale = [], []
        peak = self.strength.torque_unit * 0.1  # ~ 0.1 m g h, a typical peak torque [N·m]
        for r, joint in enumerate(actuated):
            k = dyn.spec.actuated.index(joint)  # column of its torque in w
            j = JOINTS.index(joint)
            lo, hi, slo, shi = self._limits_and_slopes(joint, angles[:, j], dangles[:, j], x_ref)
            xr = np.zeros(n) if x_ref is None else np.maximum(np.asarray(x_ref, float), 0.0)
            # tau - shi x <= hi - shi x_ref
            Cw[:, 2 * r, k] = 1.0
            Cx[:, 2 * r] = -shi
            d[:, 2 * r] = hi - shi * xr
            # -tau + slo x <= -lo + slo x_ref
            Cw[:, 2 * r + 1, k] = -1.0
            Cx[:, 2 * r + 1] = slo
            d[:, 2 * r + 1] = -lo + slo * xr
            names += [f"torque:{joint}:max", f"torque:{joint}:min"]
            scale += [peak, peak]
        return Rows(Cw, Cx, d, tuple(names), np.asarray(scale))
