"""Smooth corrections of the pattern, with exact boundary conditions.

Each free variable of a phase (:mod:`topp_human.path.legs`) is the pattern's own value plus a
correction, a function of the gait phase phi on the phase's interval [phi_a, phi_b]:

    v(phi) = ref(phi) + H(phi) + B(t) P(t),       t = (phi - phi_a) / (phi_b - phi_a),

* ``H`` meets the boundary conditions: where the variable must start (or end) at a given value,
  slope and curvature — the neighbouring phase's state, or a contact's pin — ``H`` is the
  quintic Hermite curve (both ends) or the quadratic Taylor polynomial (one end) that closes
  the gap between the pattern and that value, slope and curvature, so the path is C2 across
  the phase joins (its accelerations, which the dynamics see, do not jump);
* ``B(t) = t³ (if the start is constrained) (1 - t)³ (if the end is)`` vanishes to second
  order at the constrained ends, so the free part cannot break a boundary condition;
* ``P`` is a Chebyshev polynomial of degree n in ``2 t - 1``; its n + 1 coefficients are fitted
  (:mod:`topp_human.path.fit`).

A :class:`Boundary` without a curvature (``curvature=None``) asks for value and slope only;
then ``H`` is the cubic Hermite curve or the straight line and ``B`` has squares, as before
(the C1 path, ``FitOptions(continuity=1)``).

The correction is a polynomial in phi (C-infinity inside the phase, no knots), and it meets
the boundary conditions exactly whatever the coefficients. Coefficient and boundary arrays may
carry a leading batch axis.
"""

from __future__ import annotations

from functools import cache

import numpy as np
from numpy.polynomial import chebyshev as C

from . import jet as J
from .jet import Jet

__all__ = ["Boundary", "CorrectionBasis", "correction_from_basis", "DEFAULT_DEGREE"]

#: Degree of the fitted polynomial of a correction.
DEFAULT_DEGREE = 5


class Boundary:
    """Value, slope and curvature (d/dphi, d²/dphi²) a variable must take at one end of its
    phase.

    Parameters
    ----------
    value, slope : float or ndarray, shape (B, 1)
        Target value [rad] and slope [rad per cycle].
    curvature : float or ndarray, shape (B, 1), optional
        Target second derivative [rad per cycle²]; None asks for value and slope only (C1).
    """

    __slots__ = ("value", "slope", "curvature")

    def __init__(self, value, slope, curvature=None):
        self.value = value
        self.slope = slope
        self.curvature = curvature

    def __repr__(self) -> str:
        return f"Boundary({self.value!r}, {self.slope!r}, {self.curvature!r})"


@cache
def _derivative_matrices(degree: int) -> tuple[np.ndarray, np.ndarray]:
    eye = np.eye(degree + 1)
    d1 = C.chebder(eye, 1, axis=0)
    d2 = C.chebder(eye, 2, axis=0) if degree >= 2 else np.zeros((1, degree + 1))
    return d1, d2


def _chebyshev(u: Jet, coef: np.ndarray) -> Jet:
    """Chebyshev series with coefficients ``coef`` (shape (n+1,) or (B, n+1)) at the jet u."""
    degree = coef.shape[-1] - 1
    d1m, d2m = _derivative_matrices(degree)
    t0 = C.chebvander(u.v, degree)  # (N, n+1)
    t1 = C.chebvander(u.v, max(degree - 1, 0)) @ d1m if degree >= 1 else 0.0 * t0
    t2 = C.chebvander(u.v, max(degree - 2, 0)) @ d2m if degree >= 2 else 0.0 * t0
    if coef.ndim == 1:
        f0, f1, f2 = t0 @ coef, t1 @ coef, t2 @ coef
    else:
        f0, f1, f2 = coef @ t0.T, coef @ t1.T, coef @ t2.T
    return u.chain(f0, f1, f2)


class CorrectionBasis:
    """The parts of a correction that depend only on the gait phases, not on the pattern or
    the coefficients (built once per set of points when the fit evaluates them many times).

    Parameters
    ----------
    phi : Jet
        Gait phases (values shape (N,)).
    a, b : float
        The phase's interval of phi.
    has_start, has_end : bool
        Which ends carry a boundary condition.
    degree : int
        Degree of the free polynomial.
    c2 : bool, default False
        Whether the conditions include the curvature (quintic Hermite, cubic bubble).
    """

    def __init__(
        self, phi: Jet, a: float, b: float, has_start: bool, has_end: bool, degree: int,
        c2: bool = False,
    ):  # fmt: skip
        self.phi, self.a, self.b = phi, a, b
        self.has_start, self.has_end = has_start, has_end
        self.c2 = c2
        one, zero = np.ones_like(phi.v), np.zeros_like(phi.v)
        if c2:
            self._quintic(phi, a, b, has_start, has_end, one)
        elif has_start and has_end:
            length = b - a
            t = (phi - a) * (1.0 / length)
            t2 = t * t
            t3 = t2 * t
            self.hermite = (
                2.0 * t3 - 3.0 * t2 + 1.0,
                (t3 - 2.0 * t2 + t) * length,
                -2.0 * t3 + 3.0 * t2,
                (t3 - t2) * length,
            )
        elif has_start:
            self.hermite = (J.const(one), phi - a, None, None)
        elif has_end:
            self.hermite = (None, None, J.const(one), phi - b)
        else:
            self.hermite = (None, None, None, None)
        t = (phi - a) * (1.0 / (b - a))
        bubble = J.const(one)
        power = 3 if c2 else 2
        if has_start:
            bubble = bubble * t**power
        if has_end:
            bubble = bubble * (1.0 - t) ** power
        cols = [bubble * _chebyshev(2.0 * t - 1.0, e) for e in np.eye(degree + 1)]
        self.free = tuple(np.stack([np.broadcast_to(getattr(c, k), zero.shape) for c in cols])
                          for k in ("v", "d1", "d2"))  # fmt: skip

    def _quintic(self, phi: Jet, a: float, b: float, has_start: bool, has_end: bool, one):
        """Basis of the value, slope and curvature conditions (C2): ``hermite`` holds the
        functions multiplying the start's (value, slope, curvature) gaps, then the end's."""
        length = b - a
        if has_start and has_end:
            t = (phi - a) * (1.0 / length)
            t2 = t * t
            t3, t4, t5 = t2 * t, t2 * t2, t2 * t2 * t
            self.hermite = (
                1.0 - 10.0 * t3 + 15.0 * t4 - 6.0 * t5,
                (t - 6.0 * t3 + 8.0 * t4 - 3.0 * t5) * length,
                (0.5 * t2 - 1.5 * t3 + 1.5 * t4 - 0.5 * t5) * length**2,
                10.0 * t3 - 15.0 * t4 + 6.0 * t5,
                (-4.0 * t3 + 7.0 * t4 - 3.0 * t5) * length,
                (0.5 * t3 - t4 + 0.5 * t5) * length**2,
            )
        elif has_start:
            u = phi - a
            self.hermite = (J.const(one), u, 0.5 * u * u, None, None, None)
        elif has_end:
            u = phi - b
            self.hermite = (None, None, None, J.const(one), u, 0.5 * u * u)
        else:
            self.hermite = (None,) * 6


def correction_from_basis(basis: CorrectionBasis, coef, ref: Jet, ref_ends, start, end) -> Jet:
    """A free variable on its phase, the pattern plus its correction, from a prebuilt
    :class:`CorrectionBasis`.

    ``ref`` is the pattern's value at the basis' points and ``ref_ends`` its (value, slope,
    curvature) at the two ends, ``((v_a, d_a, c_a), (v_b, d_b, c_b))``.
    """
    value = ref
    h = basis.hermite
    if basis.c2:
        for k, bc in enumerate((start, end)):
            if bc is None:
                continue
            ends = ref_ends[k]
            gaps = (bc.value - ends[0], bc.slope - ends[1], bc.curvature - ends[2])
            for gap, fn in zip(gaps, h[3 * k : 3 * k + 3], strict=True):
                value = value + gap * fn
    else:
        if start is not None:
            v0, d0 = ref_ends[0][0], ref_ends[0][1]
            value = value + (start.value - v0) * h[0] + (start.slope - d0) * h[1]
        if end is not None:
            v1, d1 = ref_ends[1][0], ref_ends[1][1]
            value = value + (end.value - v1) * h[2] + (end.slope - d1) * h[3]
    coef = np.asarray(coef, dtype=float)
    if coef.shape[-1] == 0:
        return value
    fv, f1, f2 = basis.free
    return value + Jet(coef @ fv, coef @ f1, coef @ f2)
