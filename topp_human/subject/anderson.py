"""
The maximum voluntary torque of the hip, knee and ankle follows the model of Anderson, Madigan and
Nussbaum (2007), Eqs. (12)-(14) of the reference paper, with the parameters of their Table 3 for
two sexes and three age groups (package data ``anderson2007_table3_mean.csv`` and
``anderson2007_table3_std.csv``; provenance in ``PROVENANCE_anderson2007.md``). The toe joint has
no Anderson data; it gets the configurable constant limits of
:class:`~topp_human.subject.toe.ToeLimits`. :class:`~topp_human.subject.strength.Strength`
combines both for one subject.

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
For each of hip, knee and ankle, :meth:`~topp_human.subject.strength.Strength.limits` returns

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
* ``s_flex``, ``s_ext`` the user scale factors of
  :attr:`~topp_human.subject.strength.Strength.scale` (default 1). **A scale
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
  ``C4 <= 0``, ``C6 < 0``) would allow a pole or a sign error;
  :class:`~topp_human.subject.strength.Strength` rejects such rows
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
:meth:`~topp_human.subject.strength.Strength.limit_derivatives` returns
``d tau_min / d thetadot`` and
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

"""

from __future__ import annotations

import csv
import math
from collections.abc import Mapping
from dataclasses import dataclass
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
    "SEXES",
    "STATISTICS",
    "AndersonParameters",
    "StackedParameters",
    "anderson_group",
    "anderson_table",
    "check_group",
    "check_usable",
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
#: The six (joint, action) keys of ``Strength.parameters`` and ``Strength.scale``
#: (:class:`~topp_human.subject.strength.Strength`).
ACTION_KEYS = tuple((joint, action) for joint in JOINTS for action in ACTIONS[joint])
SEXES = ("male", "female")
AGE_GROUPS = ("18-25", "55-65", ">65")
#: Eccentric branches of the velocity factor (``Strength(eccentric=...)``, module docstring).
ECCENTRIC_MODELS = ("plateau", "anderson")
#: Statistics available from Table 3.
STATISTICS = ("mean", "std")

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
        plateau"). :class:`~topp_human.subject.strength.Strength` sets it on its rows.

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
            Factor, between 0 and 1 [-].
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


@dataclass(frozen=True, eq=False)
class StackedParameters:
    """Several rows of Table 3 side by side, evaluated on arrays in one call per factor.

    Each attribute is an array of shape (J,), one entry per row; the methods take arrays whose
    last axis has length J (row j of the stack applies to ``[..., j]``) and evaluate the same
    clamped Eq. (13)-(14) factors as the methods of :class:`AndersonParameters` of the same
    name, with the same floating-point operations in the same order, so they return the same
    values bit for bit (``tests/test_strength_arrays.py`` checks them against the row methods).
    Build it with :meth:`of`.

    Attributes
    ----------
    C1, C2, C3, C4, C5, C6, B1, k1, B2, k2 : ndarray, shape (J,)
        The rows' parameters (units as in :class:`AndersonParameters`).
    hold : ndarray, shape (J,)
        The rows' :attr:`AndersonParameters.eccentric_hold` [rad/s] (``inf``: none).
    """

    C1: np.ndarray
    C2: np.ndarray
    C3: np.ndarray
    C4: np.ndarray
    C5: np.ndarray
    C6: np.ndarray
    B1: np.ndarray
    k1: np.ndarray
    B2: np.ndarray
    k2: np.ndarray
    hold: np.ndarray

    @classmethod
    def of(cls, rows) -> StackedParameters:
        """The stack of ``rows`` (a sequence of :class:`AndersonParameters`), in their order."""
        values = {name: np.array([getattr(r, name) for r in rows], dtype=float)
                  for name in _PARAMETER_NAMES}  # fmt: skip
        values["hold"] = np.array([r.eccentric_hold for r in rows], dtype=float)
        for arr in values.values():
            arr.setflags(write=False)
        return cls(**values)

    def take(self, index) -> StackedParameters:
        """The rows ``index`` (an index array, shape (R,)) as a stack of shape (R, 1), for
        inputs of shape (R, M) whose row r uses row ``index[r]`` of this stack."""
        return StackedParameters(
            **{name: getattr(self, name)[index][:, None] for name in (*_PARAMETER_NAMES, "hold")}
        )

    def passive(self, theta):
        """:meth:`AndersonParameters.passive` per row; ``theta`` shape (..., J) [rad] -> [N·m]."""
        th = np.asarray(theta, dtype=float)
        return self.B1 * np.exp(self.k1 * th) + self.B2 * np.exp(self.k2 * th)

    def angle_factor(self, theta):
        """:meth:`AndersonParameters.angle_factor` per row; shape (..., J) [rad] -> [-]."""
        x = self.C2 * (np.asarray(theta, dtype=float) - self.C3)
        return np.where(np.abs(x) < 0.5 * np.pi, np.cos(x), 0.0)

    def _concentric(self, u, derivative=True):
        """Clamped ``f(u)`` and (with ``derivative``, else None) ``f'(u)`` per row, u >= 0."""
        a = 2.0 * self.C4 * self.C5
        num = a + (self.C5 - 3.0 * self.C4) * u
        den = a + (2.0 * self.C5 - 4.0 * self.C4) * u
        active = num > 0.0
        safe_den = np.where(active, den, 1.0)
        f = np.where(active, num / safe_den, 0.0)
        if not derivative:
            return f, None
        df = np.where(active, a * (self.C4 - self.C5) / safe_den**2, 0.0)
        return f, df

    def velocity_factor(self, omega):
        """:meth:`AndersonParameters.velocity_factor` per row; shape (..., J) [rad/s] -> [-]."""
        w = np.asarray(omega, dtype=float)
        lengthening = w < 0.0
        u = np.where(lengthening, np.minimum(-w, self.hold), w)
        f, _ = self._concentric(u, derivative=False)
        return np.where(lengthening, f * (1.0 + self.C6 * u), f)

    def velocity_factor_derivative(self, omega, side=1.0):
        """:meth:`AndersonParameters.velocity_factor_derivative` per row; shape (..., J)
        [rad/s] -> [s/rad] (``side`` broadcastable, the one-sided choice at ``omega == 0``)."""
        w = np.asarray(omega, dtype=float)
        u = np.abs(w)
        f, df = self._concentric(u)
        eccentric = (w < 0.0) | ((w == 0.0) & (np.asarray(side, dtype=float) < 0.0))
        slope = np.where(u < self.hold, -df * (1.0 + self.C6 * u) - self.C6 * f, 0.0)
        return np.where(eccentric, slope, df)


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


def check_usable(row: AndersonParameters) -> None:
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


def check_group(sex, age_group) -> None:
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
    check_group(sex, age_group)
    rows = anderson_table(statistic)
    return MappingProxyType({r.key: r for r in rows if r.sex == sex and r.age_group == age_group})
