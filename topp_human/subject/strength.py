"""Joint strength: torque limits that depend on joint angle and velocity (Anderson et al. 2007).

The maximum voluntary torque of the hip, knee and ankle follows the model of Anderson, Madigan and
Nussbaum (2007), Eqs. (12)-(14) of the reference paper, with the parameters of their Table 3 for
two sexes and three age groups (package data ``anderson2007_table3_mean.csv`` and
``anderson2007_table3_std.csv``; provenance in ``PROVENANCE_anderson2007.md``). The toe joint has
no Anderson data; it gets the configurable constant limits of :class:`ToeLimits`.

Sign conventions
----------------
Everything in this module uses the **anatomical** convention of Anderson et al.:

* joint angle ``theta`` [rad]: positive = hip flexion, knee flexion, ankle dorsiflexion (toe joint:
  metatarsophalangeal dorsiflexion, i.e. toe extension); 0 = anatomical neutral;
* joint velocity ``thetadot`` [rad/s] = d(theta)/dt, same sign;
* joint torque [N·m]: positive = flexion / dorsiflexion torque.

Each Anderson row (joint, action) gives a non-negative torque in the direction of its own action and
a velocity ``omega`` that is positive when that muscle group shortens (concentric). For the flexor /
dorsiflexor row ``omega = +thetadot``; for the extensor / plantarflexor row ``omega = -thetadot``.
Mapping the anatomical convention to the generalised coordinates of the dynamic model (left/right,
link-relative angles) is the caller's job.

The limits
----------
For each of hip, knee and ankle, :meth:`Strength.limits` returns

    tau_max(theta, thetadot) = P(theta) + s_flex * A_flex(theta, omega = +thetadot)
    tau_min(theta, thetadot) = P(theta) - s_ext  * A_ext(theta,  omega = -thetadot)

with

* ``P(theta) = B1 exp(k1 theta) + B2 exp(k2 theta)`` the passive joint torque [N·m] (Eq. 13), taken
  from the flexor row, which is positive in the flexion direction. In Table 3 the extensor row has
  the same k1, k2 and the opposite B1, B2, so it describes the same passive curve in the extension
  direction. The passive torque is one joint torque, not a capacity: it shifts both limits;
* ``A(theta, omega) = C1 m g h * cos+(C2 (theta - C3)) * f(omega)`` the active torque (Eq. 14)
  with ``g = GRAVITY_ANDERSON = 9.81``, where ``cos+`` is the cosine on its central lobe and 0
  elsewhere and ``f`` is clamped at 0 (see "Clamping" below);
* ``s_flex``, ``s_ext`` the user scale factors of :attr:`Strength.scale` (default 1). **A scale
  factor multiplies the active torque of its joint and direction only**, never the passive torque.

Velocity factor (Eq. 14). With ``a = 2 C4 C5``, ``b = C5 - 3 C4``, ``c = 2 C5 - 4 C4``:

    f(omega) = (a + b omega) / (a + c omega)                     omega >= 0 (concentric)
    f(omega) = (a - b omega) / (a - c omega) * (1 - C6 omega)    omega <  0 (eccentric)

i.e. the eccentric branch is ``f(|omega|) (1 + C6 |omega|)``. ``f(0) = 1``, ``f(C4) = 0.75``,
``f(C5) = 0.5``; the concentric factor reaches zero at ``omega_max = 2 C4 C5 / (3 C4 - C5)`` when
``3 C4 > C5``. For the plantarflexors of every group ``3 C4 < C5``: the concentric factor never
reaches zero but tends to ``b / c`` (about 0.19 for most groups, 0.045 for women over 65) as
omega grows, so these muscles keep a small torque at any shortening speed. If the solver needs a
speed limit for them it must impose it itself.

Clamping (documented deviations from the raw formula)
------------------------------------------------------
* **Angle.** Only the central lobe of the cosine is used: the angle factor is
  ``cos(C2 (theta - C3))`` where ``|C2 (theta - C3)| < pi/2`` and 0 elsewhere. The raw cosine turns
  negative outside this lobe (an active muscle would then pull the wrong way) and positive again
  beyond ``3 pi / 2`` (a second, unphysical hump); both are set to zero. Over the physiological
  ranges (hip -0.8..1.6 rad, knee -0.3..2.7 rad, ankle -1..1 rad) only the first case occurs.
* **Velocity.** ``f(|omega|)`` is set to zero where its numerator ``a + b |omega|`` is <= 0, i.e.
  for ``|omega| >= omega_max``; in the eccentric branch this means that Anderson's mirrored form
  gives no torque for lengthening faster than ``omega_max`` either (it would turn negative; RBDL
  remarks that it "tends to large negative values for fast eccentric contractions"). With the
  clamp the active torque is never negative, so ``tau_min <= tau_max`` holds everywhere.
* **Eccentric plateau** (``Strength(eccentric="plateau")``, the default). Anderson's mirrored
  eccentric form ``f(u) (1 + C6 u)`` rises (or first dips) from 1 at ``u = 0``, peaks, and then
  falls to 0 at ``u = omega_max``, where the clamp above holds it. Measured eccentric torques do
  not fall like that: in vivo, voluntary eccentric torque stays near or above the isometric one
  over the tested speeds (Westing, Seger & Thorstensson 1990, Acta Physiol Scand 140:17-22),
  and Hill-type models keep a plateau (RBDL's Millard 2016 torque muscles refit Anderson's
  eccentric side with a plateau of 1.1 + 0.2 C6). The fall is an extrapolation of the
  concentric fit beyond its measured range, and it matters: a fast-swinging leg whose muscles
  lengthen beyond ``omega_max`` (the dorsiflexors of women over 65: 8.6 rad/s) gets zero
  torque, so no strength factor can give that subject a step (``docs/groups.md``). With the
  plateau, the factor follows Anderson's curve up to the speed of its largest value (0 or a
  stationary point of ``g``: :attr:`AndersonParameters.eccentric_hold`) and holds that value
  beyond it; it is never below 1 (isometric) when lengthening. The plantarflexors
  (``omega_max = inf``) keep Anderson's form. ``eccentric="anderson"`` is Anderson's form
  everywhere, the reference paper's model.
* **Denominator.** ``(a + c|omega|) - (a + b|omega|) = (C5 - C4) |omega|``, so wherever the
  numerator is positive the denominator is at least as large, hence positive, provided
  ``0 < C4 < C5``. All 36 mean rows of Table 3 satisfy this (test ``test_denominator_safe``), so the
  unclamped part of ``f`` has no pole at any velocity. A parameter row with ``C5 <= C4`` (or
  ``C4 <= 0``, ``C6 < 0``) would allow a pole or a sign error; :class:`Strength` rejects such rows
  with :class:`~topp_human.errors.ConfigError` rather than evaluating them.

Properties of the model worth knowing (not changed here)
--------------------------------------------------------
* The eccentric factor is not monotonic for every row: its slope at ``omega = 0-`` is
  ``(C5 - C4) / (2 C4 C5) - C6``, positive (capacity first *falls* below isometric when lengthening
  starts) for the young knee extensors of both sexes, the young-female knee flexors and the
  plantarflexors of every group.
* Where the passive torque exceeds the opposing active capacity, both limits have the same sign
  and a zero joint torque is infeasible; this is the model, not a bug. Isometric values for a
  young male of 70 kg / 1.70 m: ``tau_min > 0`` (no net extensor torque possible) at the knee for
  ``theta < -0.078 rad`` (-4.5 deg; the knee-extensor lobe ends at -0.12 rad and at full
  extension only cos(1.425) = 14 % of their peak is left), at the hip for ``theta < -0.52 rad``
  and at the ankle for ``theta < -0.72 rad`` (plantarflexor lobe ends); ``tau_max < 0`` at the
  hip for ``theta > 0.89 rad`` and at the ankle for ``theta > 0.50 rad`` (dorsiflexors weaker than
  the passive stretch). For women over 65, ``tau_min > 0`` at the knee already for
  ``theta < +0.015 rad``: at full extension their knee extensors cannot overcome the passive
  flexing torque. The thresholds move with body size (passive torque is in N·m, active torque
  scales with m g h) and are checked in ``tests/test_strength.py``.

Derivatives
-----------
:meth:`Strength.limit_derivatives` returns ``d tau_min / d thetadot`` and
``d tau_max / d thetadot`` analytically. The limits are continuous at ``thetadot = 0`` but have a
kink there (concentric and eccentric branches have different slopes). At exactly
``thetadot == 0`` the argument ``side`` chooses which one-sided derivative is returned:
``side = +1`` (default) the right derivative (limit ``thetadot -> 0+``), ``side = -1`` the left one.
Pass ``side = sign(theta'(s))`` to get the derivative along the direction in which
``thetadot = theta'(s) sqrt(x)`` moves as ``x = sdot**2`` grows from zero. At the clamp boundaries
(``|omega| = omega_max``, ``|C2 (theta - C3)| = pi/2``) the derivative of the zero piece (0) is
returned.

References
----------
Anderson DE, Madigan ML, Nussbaum MA (2007). Maximum voluntary joint torque as a function of joint
angle and angular velocity: model development and application to the lower limb. J Biomech
40(14):3105-3113.

Goldmann J-P, Brüggemann G-P (2012). The potential of human toe flexor muscles to produce force.
J Anat 221(2):187-194.
"""

from __future__ import annotations

import csv
import math
from collections.abc import Iterable, Mapping
from dataclasses import dataclass, field, replace
from functools import cache
from importlib import resources
from types import MappingProxyType

import numpy as np

from ..errors import ConfigError

__all__ = [
    "ACTIONS",
    "ACTION_KEYS",
    "AGE_GROUPS",
    "ECCENTRIC_MODELS",
    "EXTENSION_ACTION",
    "FLEXION_ACTION",
    "GRAVITY_ANDERSON",
    "JOINTS",
    "LIMIT_JOINTS",
    "SEXES",
    "STATISTICS",
    "TOE_JOINT",
    "TOE_ACTION_KEYS",
    "AndersonParameters",
    "Strength",
    "ToeLimits",
    "anderson_group",
    "anderson_table",
    "isometric_constant_limits",
]

#: Gravitational acceleration [m/s²] used by Anderson et al. (2007) to normalise the peak
#: isometric torque: ``C1 = tau_iso / (m g h)`` ("normalized by body weight x height", Table 2 of
#: the reference paper). It is part of the *normalisation* of C1, so it must stay 9.81 whatever
#: gravity the dynamics uses, otherwise the torques would no longer be Anderson's.
GRAVITY_ANDERSON = 9.81

#: Joints covered by Anderson et al. (2007).
JOINTS = ("hip", "knee", "ankle")
#: Exertion directions per joint, in Table 3's order: extensor-type row first.
ACTIONS = {
    "hip": ("extension", "flexion"),
    "knee": ("extension", "flexion"),
    "ankle": ("plantarflexion", "dorsiflexion"),
}
#: The action whose torque is positive in the anatomical convention (flexion / dorsiflexion).
FLEXION_ACTION = {"hip": "flexion", "knee": "flexion", "ankle": "dorsiflexion"}
#: The action whose torque is negative in the anatomical convention.
EXTENSION_ACTION = {"hip": "extension", "knee": "extension", "ankle": "plantarflexion"}
#: The six (joint, action) keys of :attr:`Strength.parameters` and :attr:`Strength.scale`.
ACTION_KEYS = tuple((joint, action) for joint in JOINTS for action in ACTIONS[joint])
SEXES = ("male", "female")
AGE_GROUPS = ("18-25", "55-65", ">65")
#: Eccentric branches of the velocity factor (``Strength(eccentric=...)``, module docstring).
ECCENTRIC_MODELS = ("plateau", "anderson")
#: Statistics available from Table 3.
STATISTICS = ("mean", "std")
#: Name of the toe (metatarsophalangeal) joint, which has no Anderson data.
TOE_JOINT = "toe"
#: Calibration keys of the toe's active capacities (:class:`ToeLimits`), besides the Anderson
#: rows' :data:`ACTION_KEYS` (``Strength(calibration=...)``).
TOE_ACTION_KEYS = ((TOE_JOINT, "flexion"), (TOE_JOINT, "extension"))
#: Joints accepted by :meth:`Strength.limits`.
LIMIT_JOINTS = (*JOINTS, TOE_JOINT)

_PARAMETER_NAMES = ("C1", "C2", "C3", "C4", "C5", "C6", "B1", "k1", "B2", "k2")
_DATA_FILES = {
    "mean": "anderson2007_table3_mean.csv",
    "std": "anderson2007_table3_std.csv",
}


# --------------------------------------------------------------------------------------------
# One row of Table 3
# --------------------------------------------------------------------------------------------


@dataclass(frozen=True)
class AndersonParameters:
    """One row (joint, action, sex, age group) of Anderson et al. (2007), Table 3.

    Attributes
    ----------
    joint : str
        ``"hip"``, ``"knee"`` or ``"ankle"``.
    action : str
        ``"extension"``, ``"flexion"``, ``"plantarflexion"`` or ``"dorsiflexion"``.
    sex : str
        ``"male"`` or ``"female"``.
    age_group : str
        ``"18-25"``, ``"55-65"`` or ``">65"``.
    C1 : float
        Peak active isometric torque normalised by ``m g h`` (g = 9.81) [-].
    C2 : float
        Angular frequency of the torque-angle cosine [1/rad].
    C3 : float
        Angle of the peak active torque [rad] (anatomical convention, flexion +).
    C4 : float
        Concentric velocity at which 75 % of the isometric torque remains [rad/s].
    C5 : float
        Concentric velocity at which 50 % of the isometric torque remains [rad/s].
    C6 : float
        Eccentric velocity coefficient [s/rad].
    B1, B2 : float
        Passive torque amplitudes [N·m], positive in the direction of ``action``.
    k1, k2 : float
        Passive torque exponents [1/rad].
    eccentric : {"anderson", "plateau"}, default "anderson"
        Eccentric branch of the velocity factor (:data:`ECCENTRIC_MODELS`): Anderson's
        mirrored form, which falls to 0 at lengthening speeds beyond ``omega_max``, or the
        same curve held at its peak beyond the peak (see the module docstring, "Eccentric
        plateau"). :class:`Strength` sets it on its rows.

    Notes
    -----
    The methods evaluate the clamped Eq. (14) factors documented in the module docstring. For a
    row of the ``"std"`` table they are meaningless (they are standard deviations).
    """

    joint: str
    action: str
    sex: str
    age_group: str
    C1: float
    C2: float
    C3: float
    C4: float
    C5: float
    C6: float
    B1: float
    k1: float
    B2: float
    k2: float
    eccentric: str = "anderson"

    @property
    def key(self) -> tuple[str, str]:
        """``(joint, action)``."""
        return (self.joint, self.action)

    @property
    def omega_max(self) -> float:
        """Concentric velocity at which the active torque vanishes [rad/s].

        ``2 C4 C5 / (3 C4 - C5)`` if ``3 C4 > C5``, else ``inf`` (the factor tends to
        ``(C5 - 3 C4) / (2 C5 - 4 C4) >= 0`` and never reaches zero: the plantarflexors).
        """
        den = 3.0 * self.C4 - self.C5
        return 2.0 * self.C4 * self.C5 / den if den > 0.0 else math.inf

    def passive(self, theta):
        """Passive torque ``B1 exp(k1 theta) + B2 exp(k2 theta)`` (Eq. 13).

        Parameters
        ----------
        theta : array_like, shape (...)
            Anatomical joint angle [rad].

        Returns
        -------
        ndarray, shape (...)
            Passive torque [N·m], positive in the direction of this row's action.
        """
        th = np.asarray(theta, dtype=float)
        return self.B1 * np.exp(self.k1 * th) + self.B2 * np.exp(self.k2 * th)

    def angle_factor(self, theta):
        """Clamped torque-angle factor: ``cos(C2 (theta - C3))`` on its central lobe, else 0.

        Parameters
        ----------
        theta : array_like, shape (...)
            Anatomical joint angle [rad].

        Returns
        -------
        ndarray, shape (...)
            Factor in [0, 1] [-].
        """
        x = self.C2 * (np.asarray(theta, dtype=float) - self.C3)
        return np.where(np.abs(x) < 0.5 * np.pi, np.cos(x), 0.0)

    def _concentric(self, u):
        """Clamped ``f(u)`` and ``f'(u)`` for ``u >= 0``; zero where the numerator is <= 0."""
        a = 2.0 * self.C4 * self.C5
        num = a + (self.C5 - 3.0 * self.C4) * u
        den = a + (2.0 * self.C5 - 4.0 * self.C4) * u
        active = num > 0.0
        safe_den = np.where(active, den, 1.0)
        f = np.where(active, num / safe_den, 0.0)
        df = np.where(active, a * (self.C4 - self.C5) / safe_den**2, 0.0)
        return f, df

    def velocity_factor(self, omega):
        """Clamped force-velocity factor ``f(omega)`` of Eq. (14).

        Parameters
        ----------
        omega : array_like, shape (...)
            Angular velocity of this row's muscle group [rad/s], positive = concentric.

        Returns
        -------
        ndarray, shape (...)
            Factor [-], ``f(0) = 1``, never negative.
        """
        w = np.asarray(omega, dtype=float)
        # lengthening: the speed held at the plateau's start (inf: Anderson's curve throughout)
        u = np.where(w < 0.0, np.minimum(-w, self.eccentric_hold), w)
        f, _ = self._concentric(u)
        return np.where(w < 0.0, f * (1.0 + self.C6 * u), f)

    def velocity_factor_derivative(self, omega, side=1.0):
        """Derivative ``df/domega`` of :meth:`velocity_factor`.

        Parameters
        ----------
        omega : array_like, shape (...)
            Angular velocity of this row's muscle group [rad/s], positive = concentric.
        side : array_like, broadcastable to ``omega``, default +1
            Where ``omega == 0`` exactly: ``> 0`` returns the concentric (right) derivative
            ``(C4 - C5) / (2 C4 C5)``, ``< 0`` the eccentric (left) derivative
            ``(C5 - C4) / (2 C4 C5) - C6``. Ignored elsewhere.

        Returns
        -------
        ndarray, shape (...)
            Derivative [s/rad]; 0 where the factor is clamped (including exactly at
            ``|omega| = omega_max``).
        """
        w = np.asarray(omega, dtype=float)
        u = np.abs(w)
        f, df = self._concentric(u)
        eccentric = (w < 0.0) | ((w == 0.0) & (np.asarray(side, dtype=float) < 0.0))
        # omega < 0: g(omega) = f(-omega) (1 - C6 omega)  =>  g' = -f'(u)(1 + C6 u) - C6 f(u);
        # 0 on the plateau (u beyond the hold speed).
        slope = np.where(u < self.eccentric_hold, -df * (1.0 + self.C6 * u) - self.C6 * f, 0.0)
        return np.where(eccentric, slope, df)

    @property
    def eccentric_hold(self) -> float:
        """Lengthening speed [rad/s] beyond which the eccentric factor is held constant.

        ``inf`` for ``eccentric="anderson"`` (Anderson's curve everywhere) and for a row
        whose eccentric factor has no finite peak (``omega_max = inf``: the plantarflexors,
        whose factor grows with the lengthening speed). For ``"plateau"``: the speed of the
        largest value of ``g(u) = f(u) (1 + C6 u)`` on ``[0, omega_max]``, among 0 and its
        stationary points (the first, if several tie).
        """
        if self.eccentric == "anderson" or not math.isfinite(self.omega_max):
            return math.inf
        return _hold_speed(self.C4, self.C5, self.C6)

    @property
    def eccentric_peak(self) -> float:
        """Largest eccentric velocity factor ``max over u >= 0 of f(u) (1 + C6 u)`` [-].

        ``inf`` when the factor grows without bound with the lengthening speed: for
        ``3 C4 < C5`` (the plantarflexors of every group) f tends to ``b / c > 0``, so with
        ``C6 > 0`` the eccentric factor grows linearly. See :meth:`velocity_factor_range`.
        """
        return float(self.velocity_factor_range(-math.inf, 0.0)[1])

    def _eccentric_critical_points(self) -> np.ndarray:
        """Lengthening speeds u > 0 [rad/s] where ``g(u) = f(u) (1 + C6 u)`` is stationary.

        With ``a = 2 C4 C5``, ``b = C5 - 3 C4``, ``c = 2 C5 - 4 C4``, the numerator of g' is
        ``b c C6 u² + 2 a b C6 u + a (b + a C6 - c)`` (from ``(N' D - N D') / D²`` with
        ``N = (a + b u)(1 + C6 u)``, ``D = a + c u``); only its roots with ``0 < u < omega_max``
        (where f is not clamped) count.
        """
        return _stationary_points(self.C4, self.C5, self.C6)

    def velocity_factor_range(self, omega_lo, omega_hi):
        """Exact smallest and largest :meth:`velocity_factor` over ``[omega_lo, omega_hi]``.

        Concentric (omega >= 0) the factor never increases with omega, so its extremes are at
        the interval's ends; eccentric it is ``g(u) = f(u)(1 + C6 u)`` with ``u = -omega``,
        whose extremes are at the ends or at its stationary points (roots of a quadratic,
        :meth:`_eccentric_critical_points`). No sampling: the bounds are exact up to rounding,
        so the envelopes built from them are valid relaxations.

        Parameters
        ----------
        omega_lo, omega_hi : array_like, broadcastable, shape (...)
            Ends of the velocity interval of this row's muscle group [rad/s], positive =
            concentric, ``omega_lo <= omega_hi``; ``omega_lo = -inf`` and ``omega_hi = +inf``
            are allowed.

        Returns
        -------
        fmin, fmax : ndarray, broadcast shape
            Smallest and largest factor [-] over the interval (``fmax = inf`` for an
            unbounded eccentric factor, see :attr:`eccentric_peak`; at an infinite end the
            limit of the factor is used, which bounds it).
        """
        lo, hi = np.broadcast_arrays(
            np.asarray(omega_lo, dtype=float), np.asarray(omega_hi, dtype=float)
        )
        if np.any(lo > hi) or np.any(np.isnan(lo)) or np.any(np.isnan(hi)):
            raise ConfigError("velocity_factor_range needs omega_lo <= omega_hi (not NaN).")
        b = self.C5 - 3.0 * self.C4
        c = 2.0 * self.C5 - 4.0 * self.C4
        at_inf = b / c if b > 0.0 else 0.0  # limit of f(u) as u -> inf (clamped at 0)

        def f_of(u):  # concentric factor at u >= 0, inf allowed
            finite = np.isfinite(u)
            val, _ = self._concentric(np.where(finite, u, 0.0))
            return np.where(finite, val, at_inf)

        def g_of(u):  # eccentric factor f(u) (1 + C6 u) at u >= 0, inf allowed
            finite = np.isfinite(u)
            safe = np.where(finite, u, 0.0)
            val = f_of(safe) * (1.0 + self.C6 * safe)
            grows = at_inf > 0.0 and self.C6 > 0.0
            return np.where(finite, val, math.inf if grows else at_inf)

        fmin = np.full(lo.shape, math.inf)
        fmax = np.full(lo.shape, -math.inf)
        # concentric part [max(lo, 0), hi] where hi >= 0: non-increasing in omega
        con = hi >= 0.0
        if np.any(con):
            w1 = np.maximum(lo, 0.0)
            fmax = np.where(con, np.maximum(fmax, f_of(w1)), fmax)
            fmin = np.where(con, np.minimum(fmin, f_of(hi)), fmin)
        # eccentric part u in [max(-hi, 0), -lo] where lo < 0
        ecc = lo < 0.0
        if np.any(ecc):
            hold = self.eccentric_hold  # beyond it the factor is g(hold): clamp the interval
            u1 = np.minimum(np.maximum(-hi, 0.0), hold)
            u2 = np.minimum(-lo, hold)
            cand = [g_of(u1), g_of(u2)]
            for r in self._eccentric_critical_points():
                inside = (u1 < r) & (r < u2)
                gr = float(g_of(np.array(r)))
                cand.append(np.where(inside, gr, np.nan))
            if math.isfinite(self.omega_max):  # g falls to 0 at omega_max and stays there
                inside = (u1 < self.omega_max) & (self.omega_max < u2)
                cand.append(np.where(inside, 0.0, np.nan))
            stack = np.stack(cand)
            fmax = np.where(ecc, np.maximum(fmax, np.nanmax(stack, axis=0)), fmax)
            fmin = np.where(ecc, np.minimum(fmin, np.nanmin(stack, axis=0)), fmin)
        return fmin, fmax


@cache
def _stationary_points(C4: float, C5: float, C6: float) -> np.ndarray:
    """Roots in (0, omega_max) of the numerator of g'(u) (see
    :meth:`AndersonParameters._eccentric_critical_points`), read-only array [rad/s]."""
    a = 2.0 * C4 * C5
    b = C5 - 3.0 * C4
    c = 2.0 * C5 - 4.0 * C4
    omega_max = 2.0 * C4 * C5 / (3.0 * C4 - C5) if 3.0 * C4 > C5 else math.inf
    coeffs = np.array([b * c * C6, 2.0 * a * b * C6, a * (b + a * C6 - c)])
    nz = np.flatnonzero(np.abs(coeffs) > 1e-300)
    if nz.size == 0 or nz[0] == 2:  # a constant: no stationary point
        out = np.zeros(0)
    else:
        roots = np.roots(coeffs[nz[0] :])
        real = roots[np.abs(roots.imag) <= 1e-12 * (1.0 + np.abs(roots.real))].real
        out = np.sort(real[(real > 0.0) & (real < omega_max)])
    out.setflags(write=False)
    return out


@cache
def _hold_speed(C4: float, C5: float, C6: float) -> float:
    """Speed u* in [0, omega_max) of the largest eccentric factor g(u) = f(u) (1 + C6 u)
    (finite ``omega_max`` only; see :attr:`AndersonParameters.eccentric_hold`) [rad/s]."""
    a = 2.0 * C4 * C5
    b = C5 - 3.0 * C4
    c = 2.0 * C5 - 4.0 * C4
    best_u, best_g = 0.0, 1.0
    for u in _stationary_points(C4, C5, C6):
        g = (a + b * u) / (a + c * u) * (1.0 + C6 * u)
        if g > best_g:
            best_u, best_g = float(u), g
    return best_u


def _check_usable(row: AndersonParameters) -> None:
    """Reject a mean-parameter row for which the clamped Eq. (14) is not well defined."""
    name = f"Anderson parameters ({row.joint}, {row.action}, {row.sex}, {row.age_group})"
    values = {n: getattr(row, n) for n in _PARAMETER_NAMES}
    bad = [n for n, v in values.items() if not math.isfinite(v)]
    if bad:
        raise ConfigError(f"{name}: non-finite value(s) {bad}.")
    if row.C1 < 0.0 or row.C2 <= 0.0:
        raise ConfigError(f"{name}: need C1 >= 0 and C2 > 0, got C1 = {row.C1}, C2 = {row.C2}.")
    if not 0.0 < row.C4 < row.C5:
        raise ConfigError(
            f"{name}: need 0 < C4 < C5 (75 % torque reached at a lower speed than 50 %), got "
            f"C4 = {row.C4}, C5 = {row.C5}; otherwise the denominator of Eq. (14) can vanish "
            "where the numerator is positive."
        )
    if row.C6 < 0.0:
        raise ConfigError(f"{name}: need C6 >= 0, got C6 = {row.C6}.")
    if row.eccentric not in ECCENTRIC_MODELS:
        raise ConfigError(
            f"{name}: eccentric = {row.eccentric!r} is not one of {ECCENTRIC_MODELS}."
        )


# --------------------------------------------------------------------------------------------
# Table 3
# --------------------------------------------------------------------------------------------


def _check_statistic(statistic) -> str:
    if statistic not in STATISTICS:
        raise ConfigError(
            f"statistic = {statistic!r} is not one of {STATISTICS} (Table 3 of Anderson et al. "
            "2007 gives means and standard deviations)."
        )
    return statistic


@cache
def _load_table(statistic: str) -> tuple[AndersonParameters, ...]:
    source = resources.files("topp_human").joinpath("data", _DATA_FILES[statistic])
    with source.open("r", encoding="utf-8", newline="") as fh:
        reader = csv.DictReader(fh)
        rows = tuple(
            AndersonParameters(
                joint=rec["joint"],
                action=rec["action"],
                sex=rec["sex"],
                age_group=rec["age_group"],
                **{name: float(rec[name]) for name in _PARAMETER_NAMES},
            )
            for rec in reader
        )
    keys = {(r.joint, r.action, r.sex, r.age_group) for r in rows}
    expected = {(j, a, s, g) for (j, a) in ACTION_KEYS for s in SEXES for g in AGE_GROUPS}
    if len(rows) != len(expected) or keys != expected:
        raise ConfigError(
            f"Package data {_DATA_FILES[statistic]} is corrupt: expected the {len(expected)} rows "
            f"(joint, action, sex, age group) of Table 3, found {len(rows)} rows with "
            f"{len(keys & expected)} valid distinct keys. Reinstall topp_human."
        )
    return rows


def anderson_table(statistic: str = "mean") -> tuple[AndersonParameters, ...]:
    """All 36 rows of Anderson et al. (2007), Table 3 (read once from the package data).

    Parameters
    ----------
    statistic : {"mean", "std"}, default "mean"
        Mean values or standard deviations.

    Returns
    -------
    tuple of AndersonParameters, length 36
        3 joints x 2 actions x 2 sexes x 3 age groups, in the order of the CSV file.

    Raises
    ------
    ConfigError
        If ``statistic`` is not ``"mean"`` or ``"std"``.
    """
    return _load_table(_check_statistic(statistic))


def _check_group(sex, age_group) -> None:
    if sex not in SEXES:
        raise ConfigError(f"sex = {sex!r} is not one of {SEXES} (Anderson et al. 2007 groups).")
    if age_group not in AGE_GROUPS:
        raise ConfigError(
            f"age_group = {age_group!r} is not one of {AGE_GROUPS} (Anderson et al. 2007 groups)."
        )


def anderson_group(
    sex: str, age_group: str, statistic: str = "mean"
) -> Mapping[tuple[str, str], AndersonParameters]:
    """The six rows of one sex and age group.

    Parameters
    ----------
    sex : {"male", "female"}
    age_group : {"18-25", "55-65", ">65"}
    statistic : {"mean", "std"}, default "mean"

    Returns
    -------
    mapping of (joint, action) to AndersonParameters
        Read-only, keys :data:`ACTION_KEYS`.

    Raises
    ------
    ConfigError
        On an unknown sex, age group or statistic.
    """
    _check_group(sex, age_group)
    rows = anderson_table(statistic)
    return MappingProxyType({r.key: r for r in rows if r.sex == sex and r.age_group == age_group})


# --------------------------------------------------------------------------------------------
# Toe joint
# --------------------------------------------------------------------------------------------


@dataclass(frozen=True)
class ToeLimits:
    """Torque limits of the toe (metatarsophalangeal, MTP) joint.

    Anderson et al. (2007) have no toe data, and the reference paper does not give its toe
    limits. The limits are an active capacity in each direction plus an optional passive MTP
    spring, which shifts both limits as Anderson's passive torques do::

        tau_min(theta) = -flexion * unit - stiffness * theta
        tau_max(theta) = +extension * unit - stiffness * theta

    with theta the MTP angle (dorsiflexion +) and ``unit`` 1 N·m, the body mass (``per_kg``)
    or the ankle plantarflexion peak (``relative_to_ankle``).

    The default, ``ToeLimits()``: an active cap of 0.20 N·m/kg each way and a passive spring of
    25 N·m/rad about neutral. The cap is the isometric MTP plantarflexion moment of untrained
    young men (0.21-0.24 N·m/kg; Goldmann, Sanno, Willwacher, Heinrich & Brüggemann 2013, J
    Sports Sci 31(4):424), rounded down; the spring is the passive MTP stiffness of published
    walking simulations (Falisse, Afschrift & De Groote 2022, PLoS ONE 17:e0256311), the
    reversed windlass of the plantar aponeurosis. With the toe dorsiflexed the spring adds
    flexor capacity: 14 + 12 = 26 N·m at 28 deg for 70 kg. The toe extensors are given the
    same cap (in stance the flexor limit is the one that matters). Provenance and the
    alternatives in ``topp_human/data/PROVENANCE_foot.md``.

    Other choices: ``ToeLimits(14.2, 14.2)``, the previous default, a box of the active toe
    flexors alone (maximal voluntary isometric moment, Goldmann & Brüggemann 2012, J Anat
    221:187); ``ToeLimits.per_body_mass(0.30)``, a net box per body mass (measured net MTP moments:
    0.13 N·m/kg in walking, 0.69-0.75 in jumping); ``ToeLimits.fraction_of_ankle(0.12)``.

    Parameters
    ----------
    flexion : float, optional
        Active capacity of the toe flexors (MTP plantarflexion torque, anatomically negative),
        in N·m, N·m/kg (``per_kg``) or a fraction of the ankle plantarflexion peak
        (``relative_to_ankle``); finite and >= 0. Omitted (with ``extension``): the default
        above. Only one given: the other is the same.
    extension : float, optional
        Active capacity of the toe extensors (MTP dorsiflexion torque), same unit.
    relative_to_ankle : bool, default False
        ``flexion`` and ``extension`` are fractions of :meth:`Strength.peak_isometric`
        ``("ankle", "plantarflexion")`` (which includes the ankle plantarflexion scale factor).
    per_kg : bool, default False
        ``flexion`` and ``extension`` are in N·m per kg of body mass.
    stiffness : float, optional
        Passive MTP stiffness [N·m/rad], finite and >= 0; 0 for an explicit box unless given.

    Examples
    --------
    >>> ToeLimits()                       # 0.20 N·m/kg each way + a 25 N·m/rad spring
    ToeLimits(flexion=0.2, extension=0.2, relative_to_ankle=False, per_kg=True, stiffness=25.0)
    >>> ToeLimits(14.2, 14.2)             # the previous default: +/- 14.2 N·m, no spring
    ToeLimits(flexion=14.2, extension=14.2, relative_to_ankle=False, per_kg=False, stiffness=0.0)
    >>> ToeLimits.per_body_mass(0.30)     # a net box of +/- 0.30 N·m/kg
    ToeLimits(flexion=0.3, extension=0.3, relative_to_ankle=False, per_kg=True, stiffness=0.0)
    """

    flexion: float | None = None
    extension: float | None = None
    relative_to_ankle: bool = False
    per_kg: bool = False
    stiffness: float | None = None

    def __post_init__(self) -> None:
        set_ = object.__setattr__
        for name in ("relative_to_ankle", "per_kg"):
            if not isinstance(getattr(self, name), (bool, np.bool_)):
                raise ConfigError(
                    f"ToeLimits {name} = {getattr(self, name)!r} must be True or False."
                )
            set_(self, name, bool(getattr(self, name)))
        if self.relative_to_ankle and self.per_kg:
            raise ConfigError(
                "ToeLimits: relative_to_ankle and per_kg are both True; the capacities are in one "
                "unit: N·m (both False), N·m/kg (per_kg) or ankle fractions (relative_to_ankle)."
            )
        default = self.flexion is None and self.extension is None
        if default and not (self.relative_to_ankle or self.per_kg):
            set_(self, "flexion", DEFAULT_TOE_CAPACITY)
            set_(self, "extension", DEFAULT_TOE_CAPACITY)
            set_(self, "per_kg", True)
            if self.stiffness is None:
                set_(self, "stiffness", DEFAULT_TOE_STIFFNESS)
        elif default:
            raise ConfigError(
                "ToeLimits: give flexion (and optionally extension) with relative_to_ankle or "
                "per_kg, e.g. ToeLimits.per_body_mass(0.30)."
            )
        if self.flexion is None:
            set_(self, "flexion", self.extension)
        if self.extension is None:
            set_(self, "extension", self.flexion)
        if self.stiffness is None:
            set_(self, "stiffness", 0.0)
        unit = (
            "fraction of the ankle plantarflexion peak"
            if self.relative_to_ankle
            else ("N·m/kg" if self.per_kg else "N·m")
        )
        for name, what in (("flexion", unit), ("extension", unit), ("stiffness", "N·m/rad")):
            value = getattr(self, name)
            if isinstance(value, bool) or not isinstance(value, (int, float, np.floating)):
                raise ConfigError(f"ToeLimits {name} = {value!r} is not a number ({what}).")
            if not math.isfinite(value) or value < 0.0:
                raise ConfigError(
                    f"ToeLimits {name} = {value!r} must be finite and >= 0 (a capacity in {what})."
                )
            set_(self, name, float(value))

    @classmethod
    def fraction_of_ankle(cls, flexion: float, extension: float | None = None) -> ToeLimits:
        """Toe limits as fractions of the ankle plantarflexion peak isometric torque.

        Parameters
        ----------
        flexion : float
            Toe-flexor capacity as a fraction of ``scale * C1 m g h`` of the plantarflexors [-].
        extension : float, optional
            Toe-extensor fraction [-]; defaults to ``flexion``.
        """
        return cls(flexion, flexion if extension is None else extension, relative_to_ankle=True)

    @classmethod
    def per_body_mass(cls, flexion: float, extension: float | None = None, stiffness: float = 0.0):
        """A box in N·m per kg of body mass (a net MTP capacity), with an optional spring.

        Parameters
        ----------
        flexion : float
            Toe-flexor capacity [N·m/kg].
        extension : float, optional
            Toe-extensor capacity [N·m/kg]; defaults to ``flexion``.
        stiffness : float, default 0
            Passive MTP stiffness [N·m/rad].
        """
        return cls(flexion, extension, per_kg=True, stiffness=stiffness)

    def bounds(self, strength: Strength) -> tuple[float, float]:
        """The active capacities as ``(tau_min, tau_max)`` of the toe joint [N·m], anatomical
        convention, without the spring (:meth:`passive`).

        Parameters
        ----------
        strength : Strength
            For the body mass (``per_kg``) or the ankle peak (``relative_to_ankle``).

        Returns
        -------
        tuple of float
            ``(-flexion capacity, +extension capacity)`` in N·m.
        """
        if self.relative_to_ankle:
            unit = strength.peak_isometric("ankle", "plantarflexion")
        elif self.per_kg:
            unit = strength.mass
        else:
            unit = 1.0
        cal = strength.calibration
        flexion = self.flexion * cal.get((TOE_JOINT, "flexion"), 1.0)
        extension = self.extension * cal.get((TOE_JOINT, "extension"), 1.0)
        return (-flexion * unit, extension * unit)

    def passive(self, theta):
        """The passive MTP torque ``-stiffness * theta`` [N·m] at MTP angles theta [rad]."""
        return -self.stiffness * np.asarray(theta, dtype=float)


#: Active toe capacity of the default ToeLimits, each way [N·m/kg] (Goldmann et al. 2013).
DEFAULT_TOE_CAPACITY = 0.20
#: Passive MTP stiffness of the default ToeLimits [N·m/rad] (Falisse et al. 2022).
DEFAULT_TOE_STIFFNESS = 25.0


# --------------------------------------------------------------------------------------------
# Strength of one subject
# --------------------------------------------------------------------------------------------


def _parse_scale_key(key) -> tuple[str, str]:
    valid = ", ".join(f"({j!r}, {a!r}) or '{j}_{a}'" for j, a in ACTION_KEYS)
    if isinstance(key, str):
        joint, sep, action = key.partition("_")
        candidate = (joint, action) if sep else None
    elif isinstance(key, tuple) and len(key) == 2:
        candidate = key
    else:
        candidate = None
    if candidate not in ACTION_KEYS:
        raise ConfigError(f"Strength scale key {key!r} is unknown; valid keys: {valid}.")
    return candidate


#: Largest accepted strength scale factor [-]: no one is 50 times as strong as Anderson's mean;
#: a larger value is almost surely a percentage (100 meaning 1.0).
MAX_SCALE = 50.0


def _parse_scale_value(key, value) -> float:
    if isinstance(value, bool) or not isinstance(value, (int, float, np.integer, np.floating)):
        raise ConfigError(
            f"Strength scale[{key!r}] = {value!r} is not a number; give a factor in "
            f"[0, {MAX_SCALE:g}] (1 = the subject's limits: Anderson's means as calibrated)."
        )
    value = float(value)
    if not math.isfinite(value) or not 0.0 <= value <= MAX_SCALE:
        hint = (
            f" (a factor, not a percentage: {value:g} % would be {value / 100:g})"
            if math.isfinite(value) and value > MAX_SCALE
            else ""
        )
        raise ConfigError(
            f"Strength scale[{key!r}] = {value} must be finite and >= 0 and <= {MAX_SCALE:g} "
            f"(valid range [0, {MAX_SCALE:g}]){hint}; it multiplies the active torque of that "
            "joint and direction (1 = Anderson's means as calibrated, 0 = no active torque)."
        )
    return value


def _parse_calibration(calibration) -> dict[tuple[str, str], float]:
    """A calibration mapping: the Anderson rows' factors (as :func:`_parse_scale`) and the
    toe's (:data:`TOE_ACTION_KEYS`, default 1.0)."""
    if calibration is None:
        return _parse_scale(None) | dict.fromkeys(TOE_ACTION_KEYS, 1.0)
    if not isinstance(calibration, Mapping):
        raise ConfigError(
            f"Strength calibration = {calibration!r} must be a mapping of (joint, action) to a "
            "factor."
        )
    toe = dict.fromkeys(TOE_ACTION_KEYS, 1.0)
    rows = {}
    for k, v in calibration.items():
        key = tuple(k.split("_", 1)) if isinstance(k, str) else k
        if key in TOE_ACTION_KEYS:
            toe[key] = _parse_scale_value(k, v)
        else:
            rows[k] = v
    return _parse_scale(rows) | toe


def _parse_scale(scale) -> dict[tuple[str, str], float]:
    """Normalise a user scale mapping (keys (joint, action) or 'joint_action') to all six keys."""
    out = dict.fromkeys(ACTION_KEYS, 1.0)
    if scale is None:
        return out
    items = scale.items() if isinstance(scale, Mapping) else scale
    try:
        items = list(items)
        pairs = [(k, v) for k, v in items]
    except (TypeError, ValueError):
        raise ConfigError(
            f"Strength scale = {scale!r} must be a mapping of (joint, action) to a factor."
        ) from None
    seen: dict[tuple[str, str], object] = {}
    for k, v in pairs:
        parsed = _parse_scale_key(k)
        if parsed in seen:
            raise ConfigError(f"Strength scale gives {parsed} twice ({seen[parsed]!r} and {k!r}).")
        seen[parsed] = k
        out[parsed] = _parse_scale_value(k, v)
    return out


def _check_body(name: str, value, unit: str, upper: float) -> float:
    if isinstance(value, bool) or not isinstance(value, (int, float, np.integer, np.floating)):
        raise ConfigError(f"Strength {name} = {value!r} is not a number; give it in {unit}.")
    value = float(value)
    if not math.isfinite(value) or value <= 0.0:
        raise ConfigError(f"Strength {name} = {value} must be finite and > 0 {unit}.")
    if value > upper:
        raise ConfigError(
            f"Strength {name} = {value} {unit} is implausible (> {upper} {unit}); "
            f"give it in {unit}."
        )
    return value


def _check_joint(joint, allowed: Iterable[str]) -> str:
    allowed = tuple(allowed)
    if joint not in allowed:
        raise ConfigError(f"joint = {joint!r} is not one of {allowed}.")
    return joint


def _as_float_array(name: str, value) -> np.ndarray:
    try:
        arr = np.asarray(value, dtype=float)
    except (TypeError, ValueError):
        raise ConfigError(f"{name} = {value!r} is not numeric.") from None
    if not np.all(np.isfinite(arr)):
        raise ConfigError(f"{name} contains non-finite values (NaN or inf).")
    return arr


@dataclass(frozen=True)
class Strength:
    """Joint strength of one subject: Anderson et al. (2007) limits for hip, knee, ankle, and toe.

    Build it with :meth:`for_group`. All torques are in N·m, angles in rad, velocities in rad/s, in
    the anatomical convention of the module docstring (flexion / dorsiflexion positive).

    Parameters
    ----------
    mass : float
        Body mass [kg].
    height : float
        Stature [m].
    sex : {"male", "female"}
    age_group : {"18-25", "55-65", ">65"}
    parameters : mapping of (joint, action) to AndersonParameters
        Mean Table 3 rows, keys :data:`ACTION_KEYS`.
    std : mapping of (joint, action) to AndersonParameters
        Standard-deviation rows, same keys (informative; not used in the limits).
    scale : mapping, optional
        Factor per (joint, action) multiplying the **active** torque of that joint and direction
        (passive torque unchanged); keys ``(joint, action)`` tuples or ``"joint_action"`` strings
        such as ``"ankle_plantarflexion"``. Missing keys default to 1.0. Each factor must be in
        [0, 50] (:data:`MAX_SCALE`).
    toe : ToeLimits, optional
        Limits of the toe joint (default :class:`ToeLimits` ``()``).
    calibration : mapping, optional
        Factor per (joint, action) on the active torque, applied with ``scale`` (their product
        multiplies Anderson's C1): the gait calibration of
        :func:`~topp_human.subject.calibration.gait_calibration`
        (:func:`~topp_human.subject.calibration.calibrated`); the keys
        :data:`TOE_ACTION_KEYS` multiply the toe's active capacities (:meth:`ToeLimits.bounds`).
        Missing keys default to 1.0.
    eccentric : {"plateau", "anderson"}, default "plateau"
        Eccentric branch of the velocity factor (:data:`ECCENTRIC_MODELS`; module docstring,
        "Eccentric plateau"), set on every row of ``parameters``.

    Raises
    ------
    ConfigError
        On an invalid sex, age group, body size, scale key or value, or parameter row.

    Examples
    --------
    >>> s = Strength.for_group("male", "18-25", mass=75.0, height=1.75)
    >>> round(s.peak_isometric("hip", "extension"), 1)
    207.3
    >>> lo, hi = s.limits("knee", 0.5, 2.0)    # tau_min, tau_max [N·m]
    >>> s2 = s.with_scale(ankle_plantarflexion=1.2)
    """

    mass: float
    height: float
    sex: str
    age_group: str
    parameters: Mapping[tuple[str, str], AndersonParameters] = field(repr=False, hash=False)
    std: Mapping[tuple[str, str], AndersonParameters] = field(repr=False, hash=False)
    scale: Mapping[tuple[str, str], float] | None = field(default=None, hash=False)
    toe: ToeLimits = field(default_factory=ToeLimits)
    calibration: Mapping[tuple[str, str], float] | None = field(default=None, hash=False)
    eccentric: str = "plateau"

    def __post_init__(self) -> None:
        set_ = object.__setattr__
        set_(self, "mass", _check_body("mass", self.mass, "kg", 500.0))
        set_(self, "height", _check_body("height", self.height, "m", 3.0))
        _check_group(self.sex, self.age_group)
        for name in ("parameters", "std"):
            table = getattr(self, name)
            if not isinstance(table, Mapping) or set(table) != set(ACTION_KEYS):
                raise ConfigError(
                    f"Strength {name} must map exactly the keys {ACTION_KEYS} to "
                    "AndersonParameters."
                )
            for key, row in table.items():
                if not isinstance(row, AndersonParameters) or row.key != key:
                    raise ConfigError(f"Strength {name}[{key!r}] = {row!r} is not the row {key}.")
            set_(self, name, MappingProxyType({k: table[k] for k in ACTION_KEYS}))
        if not isinstance(self.eccentric, str) or self.eccentric not in ECCENTRIC_MODELS:
            raise ConfigError(
                f"Strength eccentric = {self.eccentric!r} is not one of {ECCENTRIC_MODELS}: "
                "'plateau' (the eccentric factor held at its peak beyond it, the default) or "
                "'anderson' (Anderson's mirrored form, which falls to 0 at fast lengthening)."
            )
        set_(
            self,
            "parameters",
            MappingProxyType(
                {
                    k: r if r.eccentric == self.eccentric else replace(r, eccentric=self.eccentric)
                    for k, r in self.parameters.items()
                }
            ),
        )
        for row in self.parameters.values():
            _check_usable(row)
        set_(self, "scale", MappingProxyType(_parse_scale(self.scale)))
        set_(self, "calibration", MappingProxyType(_parse_calibration(self.calibration)))
        if not isinstance(self.toe, ToeLimits):
            raise ConfigError(f"Strength toe = {self.toe!r} must be a ToeLimits.")

    # ---- construction -------------------------------------------------------------------

    @classmethod
    def for_group(
        cls,
        sex: str,
        age_group: str,
        mass: float,
        height: float,
        scale: Mapping | None = None,
        toe: ToeLimits | None = None,
        calibration: Mapping | None = None,
        eccentric: str = "plateau",
    ) -> Strength:
        """Strength of a subject of the given group and size, with Table 3 mean parameters.

        Parameters
        ----------
        sex : {"male", "female"}
        age_group : {"18-25", "55-65", ">65"}
        mass : float
            Body mass [kg].
        height : float
            Stature [m].
        scale : mapping, optional
            Active-torque scale factors, see the class docstring. Default 1.0 for all six.
        toe : ToeLimits, optional
            Toe-joint limits; default ``ToeLimits()``.
        calibration : mapping, optional
            Explicit factors per (joint, action) on the active torque (class docstring);
            None: Anderson's published means. The named calibrations (``"gait"``,
            ``"group"``) are :func:`~topp_human.subject.calibration.calibrated`.
        eccentric : {"plateau", "anderson"}, default "plateau"
            Eccentric branch of the velocity factor (class docstring).

        Returns
        -------
        Strength

        Raises
        ------
        ConfigError
            On an invalid group, size, scale or calibration.
        """
        _check_group(sex, age_group)
        strength = cls(
            mass=mass,
            height=height,
            sex=sex,
            age_group=age_group,
            parameters=anderson_group(sex, age_group, "mean"),
            std=anderson_group(sex, age_group, "std"),
            scale=scale,
            toe=ToeLimits() if toe is None else toe,
            eccentric=eccentric,
        )
        if calibration is None:
            return strength
        if isinstance(calibration, str):
            raise ConfigError(
                f"Strength.for_group(calibration={calibration!r}) takes explicit factors; for a "
                "named calibration use topp_human.subject.calibration.calibrated(strength, "
                f"{calibration!r}) or Subject(strength_calibration={calibration!r})."
            )
        return replace(strength, calibration=calibration)

    def with_scale(self, scale: Mapping | None = None, /, **factors: float) -> Strength:
        """A copy with some scale factors **set** to new values (others kept).

        Parameters
        ----------
        scale : mapping, optional
            ``{(joint, action) or "joint_action": factor}``.
        **factors : float
            Keyword form, e.g. ``with_scale(ankle_plantarflexion=1.2, hip_flexion=0.8)``.

        Returns
        -------
        Strength
        """
        new = dict(self.scale)
        new.update(_parse_scale_partial(scale))
        new.update(_parse_scale_partial(factors))
        return replace(self, scale=new)

    def scaled(self, factor: float, actions: Iterable | None = None) -> Strength:
        """A copy with the scale factors of ``actions`` (default: all six) **multiplied** by
        ``factor``.

        Parameters
        ----------
        factor : float
            Multiplier, finite and >= 0.
        actions : iterable of (joint, action) or "joint_action", optional
            Which directions to scale; default all of :data:`ACTION_KEYS`.

        Returns
        -------
        Strength
        """
        factor = _parse_scale_value("factor", factor)
        keys = ACTION_KEYS if actions is None else [_parse_scale_key(k) for k in actions]
        new = dict(self.scale)
        for key in keys:
            new[key] = new[key] * factor
        return replace(self, scale=new)

    def with_toe(self, toe: ToeLimits) -> Strength:
        """A copy with other toe-joint limits."""
        return replace(self, toe=toe)

    # ---- scalar properties ----------------------------------------------------------------

    @property
    def torque_unit(self) -> float:
        """Normalisation ``m g h`` of Anderson's C1, with g = :data:`GRAVITY_ANDERSON` [N·m]."""
        return self.mass * GRAVITY_ANDERSON * self.height

    def peak_isometric(self, joint: str, action: str) -> float:
        """Peak active isometric torque ``scale * calibration * C1 * m g h`` [N·m] of one joint
        direction.

        This is the maximum over theta of the active isometric torque (passive excluded).

        Parameters
        ----------
        joint : {"hip", "knee", "ankle"}
        action : str
            One of ``ACTIONS[joint]``.

        Returns
        -------
        float
            Non-negative magnitude [N·m].
        """
        key = self._key(joint, action)
        factor = self.scale[key] * self.calibration[key]
        return factor * self.parameters[key].C1 * self.torque_unit

    # ---- vectorised evaluation ------------------------------------------------------------

    def _key(self, joint, action) -> tuple[str, str]:
        _check_joint(joint, JOINTS)
        if action not in ACTIONS[joint]:
            raise ConfigError(
                f"action = {action!r} is not one of {ACTIONS[joint]} for the {joint}."
            )
        return (joint, action)

    def passive_torque(self, joint: str, theta):
        """Passive joint torque P(theta), flexion / dorsiflexion positive.

        Parameters
        ----------
        joint : {"hip", "knee", "ankle"}
        theta : array_like, shape (...)
            Anatomical joint angle [rad].

        Returns
        -------
        ndarray, shape (...)
            Passive torque [N·m] (the flexor row's Eq. 13).
        """
        _check_joint(joint, JOINTS)
        th = _as_float_array("theta", theta)
        return self.parameters[(joint, FLEXION_ACTION[joint])].passive(th)

    def active_torque(self, joint: str, action: str, theta, omega):
        """Scaled, clamped active torque ``scale * C1 m g h * cos+ * f(omega)`` of one row.

        Parameters
        ----------
        joint : {"hip", "knee", "ankle"}
        action : str
            One of ``ACTIONS[joint]``.
        theta : array_like, shape (...)
            Anatomical joint angle [rad].
        omega : array_like, broadcastable with ``theta``
            Velocity of that muscle group [rad/s], positive = concentric (for the flexor row
            ``+thetadot``, for the extensor row ``-thetadot``).

        Returns
        -------
        ndarray, broadcast shape
            Non-negative torque magnitude [N·m] in the direction of ``action``.
        """
        key = self._key(joint, action)
        th = _as_float_array("theta", theta)
        om = _as_float_array("omega", omega)
        row = self.parameters[key]
        return self.peak_isometric(*key) * row.angle_factor(th) * row.velocity_factor(om)

    def limits(self, joint: str, theta, thetadot):
        """Torque limits ``(tau_min, tau_max)`` at given joint angles and velocities.

        Parameters
        ----------
        joint : {"hip", "knee", "ankle", "toe"}
        theta : array_like, shape (...)
            Anatomical joint angle [rad] (flexion / dorsiflexion +).
        thetadot : array_like, broadcastable with ``theta``
            Anatomical joint angular velocity [rad/s].

        Returns
        -------
        tau_min, tau_max : ndarray, broadcast shape
            Torque limits [N·m], flexion / dorsiflexion positive, ``tau_min <= tau_max``.
            ``tau_max = P + s_flex A_flex(theta, +thetadot)``,
            ``tau_min = P - s_ext A_ext(theta, -thetadot)``; for the toe, the constants of
            :attr:`toe` broadcast to the shape.

        Raises
        ------
        ConfigError
            On an unknown joint or non-finite input.
        """
        _check_joint(joint, LIMIT_JOINTS)
        th = _as_float_array("theta", theta)
        thd = _as_float_array("thetadot", thetadot)
        shape = np.broadcast_shapes(th.shape, thd.shape)
        if joint == TOE_JOINT:
            lo, hi = self.toe.bounds(self)
            passive = np.broadcast_to(self.toe.passive(th), shape)
            return passive + lo, passive + hi
        flex = self.parameters[(joint, FLEXION_ACTION[joint])]
        ext = self.parameters[(joint, EXTENSION_ACTION[joint])]
        passive = flex.passive(th)
        a_flex = (
            self.peak_isometric(joint, flex.action)
            * flex.angle_factor(th)
            * flex.velocity_factor(thd)
        )
        a_ext = (
            self.peak_isometric(joint, ext.action)
            * ext.angle_factor(th)
            * ext.velocity_factor(-thd)
        )
        tau_min = np.broadcast_to(passive - a_ext, shape).copy()
        tau_max = np.broadcast_to(passive + a_flex, shape).copy()
        return tau_min, tau_max

    def limit_derivatives(self, joint: str, theta, thetadot, side=1.0):
        """Analytic derivatives ``(d tau_min / d thetadot, d tau_max / d thetadot)``.

        Parameters
        ----------
        joint : {"hip", "knee", "ankle", "toe"}
        theta : array_like, shape (...)
            Anatomical joint angle [rad].
        thetadot : array_like, broadcastable with ``theta``
            Anatomical joint angular velocity [rad/s].
        side : array_like, broadcastable, default +1
            Which one-sided derivative to return where ``thetadot == 0`` exactly (the limits have a
            kink there): ``+1`` the right derivative (``thetadot -> 0+``: flexors concentric,
            extensors eccentric), ``-1`` the left one. Ignored where ``thetadot != 0``. For a
            path ``thetadot = theta'(s) sqrt(x)`` pass ``side = sign(theta'(s))``.

        Returns
        -------
        dtau_min, dtau_max : ndarray, broadcast shape
            Derivatives [N·m·s/rad]. Zero where the active part is clamped (outside the cosine
            lobe, beyond ``omega_max``, exactly at those boundaries) and for the toe.
        """
        _check_joint(joint, LIMIT_JOINTS)
        th = _as_float_array("theta", theta)
        thd = _as_float_array("thetadot", thetadot)
        sd = _as_float_array("side", side)
        if np.any(sd == 0.0):
            raise ConfigError(
                "side must be +1 or -1 (the sign of the one-sided derivative), not 0."
            )
        shape = np.broadcast_shapes(th.shape, thd.shape, sd.shape)
        if joint == TOE_JOINT:
            return np.zeros(shape), np.zeros(shape)
        flex = self.parameters[(joint, FLEXION_ACTION[joint])]
        ext = self.parameters[(joint, EXTENSION_ACTION[joint])]
        # tau_max = P + K_f cos_f(theta) f_f(+thetadot): d/dthetadot = K_f cos_f f_f'(+thetadot).
        d_max = (
            self.peak_isometric(joint, flex.action)
            * flex.angle_factor(th)
            * flex.velocity_factor_derivative(thd, side=sd)
        )
        # tau_min = P - K_e cos_e(theta) f_e(-thetadot): d/dthetadot = +K_e cos_e f_e'(-thetadot);
        # the side of thetadot maps to the opposite side of omega = -thetadot.
        d_min = (
            self.peak_isometric(joint, ext.action)
            * ext.angle_factor(th)
            * ext.velocity_factor_derivative(-thd, side=-sd)
        )
        return np.broadcast_to(d_min, shape).copy(), np.broadcast_to(d_max, shape).copy()

    def limit_range(self, joint: str, theta, thetadot_lo, thetadot_hi):
        """Exact ranges of both limits over an interval of joint velocity, at each angle.

        The velocity factor's extremes come from
        :meth:`AndersonParameters.velocity_factor_range` (no sampling), so the outer ends bound
        the limits over the whole interval: they define envelopes that contain Anderson's
        admissible set (relaxations), and the inner ends define constant limits that lie inside
        it (restrictions).

        Parameters
        ----------
        joint : {"hip", "knee", "ankle", "toe"}
        theta : array_like, shape (...)
            Anatomical joint angle [rad].
        thetadot_lo, thetadot_hi : array_like, broadcastable with ``theta``
            Ends of the joint-velocity interval [rad/s], ``thetadot_lo <= thetadot_hi``;
            infinite ends allowed.

        Returns
        -------
        tau_min_lo, tau_min_hi, tau_max_lo, tau_max_hi : ndarray, broadcast shape
            ``tau_min`` ranges over ``[tau_min_lo, tau_min_hi]`` and ``tau_max`` over
            ``[tau_max_lo, tau_max_hi]`` [N·m] (``-inf`` / ``+inf`` where the eccentric factor
            is unbounded over the interval). For ``"toe"`` the toe limits at theta (its box
            and its passive spring; no velocity dependence).
        """
        _check_joint(joint, LIMIT_JOINTS)
        th = _as_float_array("theta", theta)
        lo = np.asarray(thetadot_lo, dtype=float)
        hi = np.asarray(thetadot_hi, dtype=float)
        if np.any(np.isnan(lo)) or np.any(np.isnan(hi)) or np.any(lo > hi):
            raise ConfigError("limit_range needs thetadot_lo <= thetadot_hi (not NaN).")
        shape = np.broadcast_shapes(th.shape, lo.shape, hi.shape)
        if joint == TOE_JOINT:  # no velocity dependence: the passive spring and the box
            t_lo, t_hi = self.toe.bounds(self)
            p = np.broadcast_to(self.toe.passive(th), shape)
            return p + t_lo, p + t_lo, p + t_hi, p + t_hi
        flex = self.parameters[(joint, FLEXION_ACTION[joint])]
        ext = self.parameters[(joint, EXTENSION_ACTION[joint])]
        passive = flex.passive(th)
        k_flex = self.peak_isometric(joint, flex.action) * flex.angle_factor(th)
        k_ext = self.peak_isometric(joint, ext.action) * ext.angle_factor(th)
        f_lo, f_hi = flex.velocity_factor_range(lo, hi)  # omega = +thetadot
        e_lo, e_hi = ext.velocity_factor_range(-hi, -lo)  # omega = -thetadot

        def times(k, f):  # k f with 0 * inf = 0 (no active torque outside the cosine lobe)
            return np.where(k > 0.0, k * np.where(k > 0.0, f, 0.0), 0.0)

        out = (
            passive - times(k_ext, e_hi),
            passive - times(k_ext, e_lo),
            passive + times(k_flex, f_lo),
            passive + times(k_flex, f_hi),
        )
        return tuple(np.broadcast_to(v, shape).copy() for v in out)

    def isometric_limits(self, joint: str, theta):
        """Static limits ``limits(joint, theta, 0)``: angle-dependent, velocity-independent.

        Parameters
        ----------
        joint : {"hip", "knee", "ankle", "toe"}
        theta : array_like, shape (...)
            Anatomical joint angle [rad].

        Returns
        -------
        tau_min, tau_max : ndarray, shape (...)
            Torque limits [N·m] (passive included), flexion / dorsiflexion positive.
        """
        return self.limits(joint, theta, 0.0)


def _parse_scale_partial(scale) -> dict[tuple[str, str], float]:
    """Parse only the given entries of a scale mapping (no defaults added)."""
    if scale is None:
        return {}
    if not isinstance(scale, Mapping):
        raise ConfigError(
            f"Strength scale = {scale!r} must be a mapping of (joint, action) to a factor."
        )
    full = _parse_scale(scale)
    given = {_parse_scale_key(k) for k in scale}
    return {k: full[k] for k in given}


# --------------------------------------------------------------------------------------------
# Constant (isometric) comparison model
# --------------------------------------------------------------------------------------------


def isometric_constant_limits(strength: Strength) -> dict[str, tuple[float, float]]:
    """Angle- and velocity-independent limits for the paper's constant-torque comparison case.

    The paper compares with "a constant joint torque limit, from non-angle specific isometric torque
    data" (its ref. [18], not available here). This function defines that case from the same
    Anderson parameters, so that the comparison isolates the angle and velocity dependence:

    * hip, knee, ankle: ``tau_max = +scale_flex * C1_flex m g h`` and
      ``tau_min = -scale_ext * C1_ext m g h``, i.e. the **peak active isometric torque** of each
      direction (the maximum over theta of the active isometric curve, at ``theta = C3``), passive
      torque excluded (it is not a capacity and is not constant);
    * toe: the constants of ``strength.toe``.

    The box is the static peak capacity, not an envelope of the Anderson limits: those add the
    passive torque, and their eccentric factor exceeds 1 for most rows at moderate lengthening
    speeds, so at some angles and velocities they reach beyond the box.

    Parameters
    ----------
    strength : Strength

    Returns
    -------
    dict of str to (float, float)
        ``{"hip": (tau_min, tau_max), "knee": ..., "ankle": ..., "toe": ...}`` [N·m], anatomical
        convention.
    """
    if not isinstance(strength, Strength):
        raise ConfigError(f"isometric_constant_limits needs a Strength, got {strength!r}.")
    out = {
        joint: (
            -strength.peak_isometric(joint, EXTENSION_ACTION[joint]),
            strength.peak_isometric(joint, FLEXION_ACTION[joint]),
        )
        for joint in JOINTS
    }
    out[TOE_JOINT] = strength.toe.bounds(strength)
    return out
