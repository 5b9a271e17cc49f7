"""Equations of motion of each gait phase along the step path (paper Eq. 7 and Section 3.2).

All phases use the full 11 coordinates of :data:`~topp_human.dynamics.COORDINATES`:

    M(q) q'' + h(q, q') = B tau + L lam + J^T F,

where ``tau`` are the phase's actuated joint torques (B: 7, 6 and 7 columns for DSP, SSP_FF and
SSP_FR, as in the paper), ``lam`` the torques of the joints the phase locks (the front toe in
DSP, both toes in SSP_FF, the swing toe in SSP_FR; their motion is prescribed by the path, so
their torque is whatever it must be and has no limit), and ``F`` the contact force components.
Which joints are actuated or locked and which contact force components act is a
:class:`PhaseSpec`, defined here and given by the path (``path.phase_spec(phase)``, built from
its phase table, :mod:`topp_human.path.phases`; this module imports nothing of the path). With
the default contact model DSP has the front heel B (x, z) and the rear toe tip (x, z), a pinned
point about which the rear toe link rolls; with the paper's ``"flat"`` model the rear toe link
stays a body with its own contacts: the rear toe joint C (x, z) and the rear toe tip (z), whose
normal force carries the toe-joint torque into the ground (``shared/notes/contact-model.md``).
SSP_FF has the stance heel (x, z) and toe joint (z); SSP_FR the stance toe joint (x, z) and toe
tip (z). Tangential forces are reported at the heel (SSP_FF) and at the toe joint (SSP_FR).

Along the path q(s), with q̇ = q' ṡ and q̈ = q' s̈ + q'' ṡ², the left-hand side is
``a s̈ + b ṡ² + c`` with ``a = M q'``, ``b = M q'' + h_v(q, q')`` and ``c = g(q)``.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..errors import ConfigError
from .conventions import JOINT_ANGLE_JACOBIAN, JOINTS

__all__ = ["PhaseSpec", "PhaseDynamics", "lock_joints", "phase_dynamics"]


@dataclass(frozen=True)
class PhaseSpec:
    """Which joints are actuated or locked and which contact forces act in a phase.

    Attributes
    ----------
    actuated : tuple of str
        Joints whose torques are unknowns bounded by the strength model.
    locked : tuple of str
        Joints whose motion is prescribed with no torque limit (free torques).
    contacts : tuple of (str, str)
        Contact force components as (landmark, axis) with axis ``"x"`` or ``"z"``.
    """

    actuated: tuple[str, ...]
    locked: tuple[str, ...]
    contacts: tuple[tuple[str, str], ...]

    @property
    def unknowns(self) -> tuple[str, ...]:
        """Names of the stacked unknown vector ``w = [tau, lam, F]``."""
        return (
            tuple(f"tau_{j}" for j in self.actuated)
            + tuple(f"lock_{j}" for j in self.locked)
            + tuple(f"F{axis}_{p}" for p, axis in self.contacts)
        )


@dataclass(frozen=True)
class PhaseDynamics:
    """The phase's equations of motion at N path points.

    Attributes
    ----------
    phase : str
    spec : PhaseSpec
    s : ndarray, shape (N,)
        Path positions [-].
    q, dq, ddq : ndarray, shape (N, 11)
        Path and its s-derivatives.
    mass_matrix : ndarray, shape (N, 11, 11)
        M(q) [kg, kg·m, kg·m²].
    a, b, c : ndarray, shape (N, 11)
        Coefficients of s̈, ṡ² and 1 in the left-hand side [N, N·m].
    B : ndarray, shape (11, n_tau)
        Generalized forces of unit actuated joint torques (constant).
    L : ndarray, shape (11, n_lock)
        Generalized forces of unit locked-joint torques (constant).
    J : ndarray, shape (N, n_F, 11)
        Contact Jacobian rows (one per force component) [m, m/rad].
    A : ndarray, shape (N, 11, n_w)
        ``[B, L, J^T]``: the right-hand side is ``A w`` with ``w = [tau, lam, F]``.
    """

    phase: str
    spec: PhaseSpec
    s: np.ndarray
    q: np.ndarray
    dq: np.ndarray
    ddq: np.ndarray
    mass_matrix: np.ndarray
    a: np.ndarray
    b: np.ndarray
    c: np.ndarray
    B: np.ndarray
    L: np.ndarray
    J: np.ndarray
    A: np.ndarray

    def residual(self, sddot, sdot2, w) -> np.ndarray:
        """Equation-of-motion residual ``a s̈ + b ṡ² + c - A w``, shape (N, 11) [N, N·m]."""
        lhs = self.a * np.reshape(sddot, (-1, 1)) + self.b * np.reshape(sdot2, (-1, 1)) + self.c
        return lhs - np.einsum("nij,nj->ni", self.A, w)


def lock_joints(spec: PhaseSpec, joints=()) -> PhaseSpec:
    """The phase's spec with some toe joints locked wherever they are actuated.

    A prosthetic side has no toe muscles: its toe joint keeps the path's motion and transmits
    whatever torque that needs (a locked joint, :class:`PhaseSpec`), in every phase. The
    columns of A are the same; only the torque moves from the actuated to the locked unknowns.

    Parameters
    ----------
    spec : PhaseSpec
    joints : iterable of str
        Toe joints (``"toe_r"``, ``"toe_l"``) to lock.

    Returns
    -------
    PhaseSpec
    """
    joints = tuple(joints)
    bad = [j for j in joints if not j.startswith("toe_")]
    if bad:
        raise ConfigError(f"lock_joints: only toe joints can be locked, not {bad}.")
    moved = tuple(j for j in spec.actuated if j in joints)
    if not moved:
        return spec
    actuated = tuple(j for j in spec.actuated if j not in joints)
    return PhaseSpec(actuated, spec.locked + moved, spec.contacts)


def phase_dynamics(model, path, phase: str, s, locked=()) -> PhaseDynamics:
    """Evaluate a phase's equations of motion along the step path, vectorised.

    Parameters
    ----------
    model : PlanarHumanModel
        The subject's dynamics model.
    path : StepPath
        The step path.
    phase : {"DSP", "SSP_FF", "SSP_FR"}
        Use this phase's formulas (s may include the phase's end points).
    s : array_like, shape (N,)
        Path positions [-].
    locked : iterable of str, optional
        Toe joints locked in every phase (a prosthetic side, :func:`lock_joints`).

    Returns
    -------
    PhaseDynamics
    """
    names = tuple(name for name, _, _ in path.phases)  # the path's own phase table
    if phase not in names:
        raise ConfigError(f"phase = {phase!r} is not one of {names}.")
    spec = lock_joints(path.phase_spec(phase), locked)
    s = np.atleast_1d(np.asarray(s, dtype=float))
    q, dq, ddq = path.evaluate(s, phase=phase)
    mass = model.mass_matrix(q)
    a = np.einsum("nij,nj->ni", mass, dq)
    b = np.einsum("nij,nj->ni", mass, ddq) + model.velocity_terms(q, dq)
    c = model.gravity(q)
    G = np.asarray(JOINT_ANGLE_JACOBIAN)
    B = G[[JOINTS.index(j) for j in spec.actuated]].T.copy()
    L = G[[JOINTS.index(j) for j in spec.locked]].T.copy()
    rows = []
    for point, axis in spec.contacts:
        jac = model.point_jacobian(point, q)
        rows.append(jac[:, 0 if axis == "x" else 1, :])
    J = np.stack(rows, axis=1)
    A = np.concatenate(
        [
            np.broadcast_to(B, (s.size, *B.shape)),
            np.broadcast_to(L, (s.size, *L.shape)),
            np.transpose(J, (0, 2, 1)),
        ],
        axis=2,
    )
    for arr in (q, dq, ddq, mass, a, b, c, B, L, J, A):
        arr.setflags(write=False)
    return PhaseDynamics(phase, spec, s, q, dq, ddq, mass, a, b, c, B, L, J, A)
