r"""Dynamic consistency: the path's dynamics at the trial's own timing, held to the trial.

A path whose joint angles follow the pattern can still imply ground reactions that the walk
it was recorded from never had: the dynamics see second derivatives, and small angle errors
of high spatial frequency, a trunk that does not lean as it should, or a misplaced mass are
large there. OpenSim's residual reduction (RRA) answers this by adjusting the kinematics until
the model's dynamics agree with the measured ground reactions. The path fit
(:mod:`topp_human.path.fit`) does the same when ``FitOptions(dynamics=True)``: at the trial's
time law (the right leg's gait phase uniform in time, ``phi = t / T`` with T the pattern's
cycle duration, so ``d/dt = (1/T) d/dphi``) it adds, at each of the fit's samples,

* the whole-body ground reaction (rows 0 and 1 of ``M q̈ + h``,
  :mod:`topp_human.dynamics.whole_body`) against the trial's force plate, per body weight
  (:func:`topp_human.pattern.reference.force_plate`), weight ``grf_weight`` [1/BW];
* the centre of pressure against the trial's, each foot's placed relative to its ankle and
  scaled by foot length, the feet combined by the trial's vertical forces, as the moment
  ``(x_p - x_ref) F_z`` per body weight and foot length, weight ``cop_weight``;
* the support: the centre of pressure inside the phase's support (the span of its contact
  points, ``support_margin`` inside), as the moment of the ground action about each edge, a
  one-sided penalty with weight ``support_weight``;
* in single support, the hip, knee and ankle moments of both legs (from the equations of
  motion with the ground action at the centre of pressure, no force distribution needed)
  against Winter's (1991) normal-cadence ensemble, weight ``moment_weight`` [kg/(N·m)].

Mass-scale invariant: with forces per body weight and moments per kg, the residuals depend on
the body's proportions (``Subject(body=...)``), not on its mass.
"""

from __future__ import annotations

import numpy as np

from ..dynamics.conventions import COORDINATES
from ..dynamics.whole_body import action_from_lhs
from ..errors import PathError
from ..pattern.reference import force_plate, winter1991_moments

__all__ = ["DynamicResiduals", "support_landmarks", "single_support_moments"]


def support_landmarks(phase) -> tuple[str, ...]:
    """Landmarks (``heel_r``, ``toe_l``, ...) of a phase's contact points (its force
    components), whose x-span is the support of the centre of pressure."""
    names = []
    for side in "rl":
        for point, _ in phase.leg(side).forces:
            name = f"{point}_{side}"
            if name not in names:
                names.append(name)
    return tuple(names)


def _cross(a, f):
    return a[..., 0] * f[..., 1] - a[..., 1] * f[..., 0]


def single_support_moments(body, q, lhs, stance: str) -> dict:
    """Hip, knee and ankle torques of both legs in single support [N·m].

    The ground's action on the stance foot is whatever it must be (its resultant and moment are
    rows 0, 1 and the sum of the angle rows of ``lhs = M q̈ + h``); the swing leg's torques
    follow from its own rows, tip to hip, and the stance leg's from the foot's and toe's rows
    minus the moment of the ground action about the ankle, then up the leg.

    Parameters
    ----------
    body : PlanarHumanModel
    q, lhs : ndarray, shape (N, 11)
        Configuration and ``M q̈ + h`` [N, N·m].
    stance : {"r", "l"}

    Returns
    -------
    dict of str to ndarray, shape (N,)
        ``"hip_r"``, ``"knee_r"``, ``"ankle_r"`` and the ``_l`` ones, + flexion/dorsiflexion.
    """
    idx = {n: i for i, n in enumerate(COORDINATES)}
    out = {}
    swing = "l" if stance == "r" else "r"
    toe = lhs[:, idx[f"toe_{swing}"]]
    out[f"ankle_{swing}"] = lhs[:, idx[f"foot_{swing}"]] + toe
    out[f"knee_{swing}"] = -lhs[:, idx[f"shank_{swing}"]] - out[f"ankle_{swing}"]
    out[f"hip_{swing}"] = lhs[:, idx[f"thigh_{swing}"]] - out[f"knee_{swing}"]
    action = action_from_lhs(q, lhs)
    force, moment_hip = action.force, action.moment_hip
    hip = q[:, :2]
    links = body.links
    th, sh = q[:, idx[f"thigh_{stance}"]], q[:, idx[f"shank_{stance}"]]
    knee = hip + links[f"thigh_{stance}"].length * np.stack([np.cos(th), np.sin(th)], axis=-1)
    ankle = knee + links[f"shank_{stance}"].length * np.stack([np.cos(sh), np.sin(sh)], axis=-1)
    moment_ankle = moment_hip + _cross(hip - ankle, force)
    foot_rows = lhs[:, idx[f"foot_{stance}"]] + lhs[:, idx[f"toe_{stance}"]]
    out[f"ankle_{stance}"] = foot_rows - moment_ankle
    out[f"knee_{stance}"] = (
        -out[f"ankle_{stance}"] - lhs[:, idx[f"shank_{stance}"]] + _cross(ankle - knee, force)
    )
    out[f"hip_{stance}"] = (
        lhs[:, idx[f"thigh_{stance}"]] - out[f"knee_{stance}"] - _cross(knee - hip, force)
    )
    return out


class DynamicResiduals:
    """The dynamic residuals of the path fit (see the module docstring) for one PathModel.

    Parameters
    ----------
    model : PathModel
    body : PlanarHumanModel
    samples : list of ndarray
        The fit's gait phases per phase.
    options : FitOptions
    """

    def __init__(self, model, body, samples, options):
        if body is None:
            raise PathError("the dynamically consistent fit needs the subject's body model.")
        period = getattr(model.pattern, "cycle_duration", None)
        if period is None:
            raise PathError(
                f"pattern {getattr(model.pattern, 'name', '?')!r} has no cycle duration, which "
                "the dynamically consistent fit needs (its time law); give the pattern's "
                "cycle_duration or fit with FitOptions(dynamics=False)."
            )
        self.model, self.body, self.options = model, body, options
        self.period = float(period)
        self.weight = body.total_mass * body.gravity_acceleration  # body weight [N]
        plate = force_plate()
        self.foot_length = (
            model.geometry.heel_back + model.geometry.toe_forward + model.geometry.toe_length
        )
        g = body.gravity_acceleration
        self.grf, self.cop_ref, self.moments, self.support = [], [], [], []
        for phase, phi in zip(model.phases, samples, strict=True):
            self.grf.append(plate.whole_body(phi) / g)  # per body weight
            right, left = plate.right_foot(phi)[:, 1], plate.right_foot(phi + 0.5)[:, 1]
            c_r, c_l = plate.right_cop(phi), plate.right_cop(phi + 0.5)
            self.cop_ref.append((np.nan_to_num(c_r), np.nan_to_num(c_l), right, left))
            self.support.append(support_landmarks(phase))
            if all(phase.leg(s).contact is None or s == phase.support for s in "rl"):
                ref = winter1991_moments(phi)
                ref_l = winter1991_moments(phi + 0.5)
                both = {f"{j}_r": v for j, v in ref.items()}
                both.update({f"{j}_l": v for j, v in ref_l.items()})
                self.moments.append((phase.support, both))
            else:
                self.moments.append(None)

    def __call__(self, k: int, state) -> list:
        """Residual arrays (B, N) of phase k for its evaluated state (a PhaseState)."""
        opt = self.options
        q = np.stack(np.broadcast_arrays(*[j.v for j in state.q]), axis=-1)
        d1 = np.stack(np.broadcast_arrays(*[j.d1 for j in state.q]), axis=-1)
        d2 = np.stack(np.broadcast_arrays(*[j.d2 for j in state.q]), axis=-1)
        q, d1, d2 = np.broadcast_arrays(q, d1, d2)
        shape = q.shape[:-1]
        flat = (-1, q.shape[-1])
        T = self.period
        qf = q.reshape(flat)
        lhs = self.body.inverse_dynamics(qf, d1.reshape(flat) / T, d2.reshape(flat) / T**2)
        action = action_from_lhs(qf, lhs)
        force, moment_hip = action.force, action.moment_hip
        bw, lf = self.weight, self.foot_length
        out = []
        grf = self.grf[k]
        out.append(opt.grf_weight * (force[:, 0] / bw - np.tile(grf[:, 0], _reps(shape))))
        out.append(opt.grf_weight * (force[:, 1] / bw - np.tile(grf[:, 1], _reps(shape))))

        def moment_about(x):  # moment of the ground action about the ground point x [N·m]
            return moment_hip - qf[:, 1] * force[:, 0] + (qf[:, 0] - x) * force[:, 1]

        xs = np.stack([self.body.point_position(n, qf)[:, 0] for n in self.support[k]], axis=1)
        lo, hi = xs.min(axis=1) + opt.support_margin, xs.max(axis=1) - opt.support_margin
        out.append(opt.support_weight * np.maximum(moment_about(hi), 0.0) / (bw * lf))
        out.append(opt.support_weight * np.minimum(moment_about(lo), 0.0) / (bw * lf))
        c_r, c_l, f_r, f_l = (np.tile(a, _reps(shape)) for a in self.cop_ref[k])
        ankle_r = self.body.point_position("ankle_r", qf)[:, 0]
        ankle_l = self.body.point_position("ankle_l", qf)[:, 0]
        total = np.maximum(f_r + f_l, 1e-9)
        target = ((ankle_r + c_r * lf) * f_r + (ankle_l + c_l * lf) * f_l) / total
        out.append(opt.cop_weight * moment_about(target) / (bw * lf))
        if self.moments[k] is not None and opt.moment_weight > 0.0:
            stance, ref = self.moments[k]
            tau = single_support_moments(self.body, qf, lhs, stance)
            mass = self.body.total_mass
            for name, r in ref.items():
                out.append(opt.moment_weight * (tau[name] / mass - np.tile(r, _reps(shape))))
        return [a.reshape(shape) for a in out]


def _reps(shape) -> int:
    """How many times a per-sample array repeats in a flattened (B, N) batch."""
    return int(np.prod(shape[:-1])) if len(shape) > 1 else 1
