"""The constraint extension point: rows on the phase's unknowns and on ṡ².

A constraint answers one question: at these path points of a phase, which linear inequalities

    C_w(s) · w + C_x(s) · x <= d(s),     x = ṡ²,

hold, where ``w = [tau, lam, F]`` stacks the phase's actuated joint torques, locked-joint torques
and contact force components (:class:`~topp_human.dynamics.PhaseDynamics`)? The stage assembly
(:mod:`topp_human.solver.assembly`) substitutes the equations of motion
``A w = a s̈ + b ṡ² + c`` to obtain toppra's canonical rows in (s̈, ṡ², extra variables).
Velocity-dependent limits are linearised in x around a reference ``x_ref`` (one value per
point); ``x_ref = None`` means the static limits (ṡ = 0).

Every constraint can also re-check a finished motion exactly (:meth:`PathConstraint.violation`).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

__all__ = ["Rows", "PathConstraint", "stack_rows"]


@dataclass(frozen=True)
class Rows:
    """Inequalities ``C_w w + C_x x <= d`` at N points.

    Attributes
    ----------
    Cw : ndarray, shape (N, m, n_w)
        Coefficients of the unknowns w [1 / unit of w].
    Cx : ndarray, shape (N, m)
        Coefficients of x = ṡ² [s²].
    d : ndarray, shape (N, m)
        Right-hand sides (same unit as the row).
    names : tuple of str, length m
        Row labels, ``"<family>:<item>"`` (e.g. ``"torque:ankle_r:max"``, ``"friction:heel_r"``).
    scale : ndarray, shape (m,)
        A typical magnitude of each row [N·m or N], to express violations relatively.
    """

    Cw: np.ndarray
    Cx: np.ndarray
    d: np.ndarray
    names: tuple[str, ...]
    scale: np.ndarray


def stack_rows(parts: list[Rows]) -> Rows:
    """Concatenate the rows of several constraints (same points, same unknowns)."""
    parts = [p for p in parts if p.d.shape[1] > 0]
    return Rows(
        np.concatenate([p.Cw for p in parts], axis=1),
        np.concatenate([p.Cx for p in parts], axis=1),
        np.concatenate([p.d for p in parts], axis=1),
        tuple(n for p in parts for n in p.names),
        np.concatenate([p.scale for p in parts]),
    )


class PathConstraint:
    """Base class of path constraints (one family of rows each)."""

    #: Family name used in row labels and in the verification report.
    family: str = "constraint"

    def rows(self, dyn, x_ref: np.ndarray | None = None) -> Rows:
        """Rows at the points of ``dyn`` (a PhaseDynamics), linearised around ``x_ref``.

        Parameters
        ----------
        dyn : PhaseDynamics
            The phase's equations of motion at N points.
        x_ref : ndarray, shape (N,), optional
            Reference ṡ² [1/s²] for velocity-dependent limits; None for static limits.
        """
        raise NotImplementedError

    def violation(self, dyn, w: np.ndarray, sdot: np.ndarray) -> dict[str, np.ndarray]:
        """Exact (not linearised) violation of each row at a finished motion.

        Parameters
        ----------
        dyn : PhaseDynamics
        w : ndarray, shape (N, n_w)
            Unknowns (torques, locked torques, forces) of the motion.
        sdot : ndarray, shape (N,)
            Path velocity [1/s].

        Returns
        -------
        dict of str to ndarray, shape (N,)
            Row label to ``max(0, lhs - rhs)`` [N·m or N]; zero where satisfied.
        """
        rows = self.rows(dyn, np.asarray(sdot, dtype=float) ** 2)
        lhs = np.einsum("nmj,nj->nm", rows.Cw, w) + rows.Cx * (np.asarray(sdot) ** 2)[:, None]
        excess = np.maximum(lhs - rows.d, 0.0)
        return {name: excess[:, k] for k, name in enumerate(rows.names)}
