"""Joint torque limits: Anderson et al. (2007) angle- and velocity-dependent, or constant."""

from __future__ import annotations

import math
from types import MappingProxyType

import numpy as np

from .. import kernels
from ..dynamics.conventions import JOINT_ANGLE_JACOBIAN, JOINTS
from ..dynamics.conventions import joint_angles as _joint_angles
from ..errors import ConfigError
from ..subject.strength import ACTIONS, EXTENSION_ACTION, FLEXION_ACTION, isometric_constant_limits
from .base import PathConstraint, Rows, Secant, SpeedWindow, reference_points

__all__ = ["TorqueLimits", "TORQUE_MODELS", "TOE_MODELS", "INNER_SAMPLES", "constant_envelope"]

#: The compiled kernels, or None where their twins run (:mod:`topp_human.kernels`; :func:`_bind`).
_KERNELS = kernels.compiled()


def _bind(compiled) -> None:
    """Run the compiled kernels ``compiled`` (:func:`topp_human.kernels.compiled`), or the
    twin :meth:`_AlongSpeed._call_python` where it is None."""
    global _KERNELS
    _KERNELS = compiled


#: Names of the torque-limit models.
TORQUE_MODELS = ("anderson2007", "isometric", "constant")
#: Toe-joint models: the strength's torque box, a rigid (unbounded) or a passive (zero) joint.
TOE_MODELS = ("limited", "locked", "free")

#: Samples of ṡ per point over an inner window (lo, hi] from which the slope of the inner
#: linear bound is taken (besides the exact derivative at lo). The solver re-checks the true
#: limits after each solve and narrows the window where sampling missed a dip.
INNER_SAMPLES = 16


def constant_envelope(strength, angles: dict, speed: dict) -> dict:
    """Constant limits that contain Anderson's: the envelope over angles and velocities.

    For each joint and direction, the largest Anderson limit (active and passive torque,
    eccentric factor included) over the given joint angles and over every joint velocity
    ``|theta_dot| <= speed[joint]``, from the exact ranges of
    :meth:`~topp_human.subject.Strength.limit_range` (no sampling in velocity). With the angles
    that a step visits and a bound on the velocities any step can reach, every motion that
    meets Anderson's limits meets these.

    Parameters
    ----------
    strength : Strength
    angles : dict of str to ndarray, shape (M,)
        Joint (``"hip_r"``, ..., ``"toe_l"``) to the anatomical angles it visits [rad].
    speed : dict of str to float
        Joint to a bound on its angular speed [rad/s] (``inf`` allowed: then the eccentric
        factor's peak over all velocities, infinite for the plantarflexors).

    Returns
    -------
    dict of str to (float, float)
        Joint to ``(tau_min, tau_max)`` [N·m], anatomical convention.
    """
    out = {}
    for joint, theta in angles.items():
        base = joint.rsplit("_", 1)[0]
        w = float(speed.get(joint, math.inf))
        t_lo, _, _, t_hi = strength.limit_range(base, np.asarray(theta, float), -w, w)
        out[joint] = (float(np.min(t_lo)), float(np.max(t_hi)))
    return out


#: :func:`_largest_excess` computes the excess over its lines on more than twice this many
#: samples of ṡ by blocks of rows of about this many [-]: on whole (points × samples) arrays
#: of a fine grid numpy's passes run at memory speed.
EXCESS_BLOCK = 32768

#: A left side of an inner window (below its anchor) shorter than this, relatively in ṡ, is
#: ignored: over it the line through the anchor departs from the limit by O(side²) only (the
#: climb's windows start 1e-7 below their anchor, LOWER_SLACK of the fixed point).
NEGLIGIBLE_SIDE = 1e-5


def _sample(lo, hi, m, include_lo, include_hi):
    """m samples per row between lo and hi, shape (N, m): ends included or not."""
    if include_lo and not include_hi:
        t = np.arange(m) / m
    elif include_hi and not include_lo:
        t = np.arange(1, m + 1) / m
    else:
        t = np.linspace(0.0, 1.0, m)
    return lo[:, None] + (hi - lo)[:, None] * t[None, :]


def _extreme_secant(limits_at, which, s_a, tau_a, sign, side, coarse, left):
    """Extreme secant slope of ``sign * tau`` from the anchor over one side of the window.

    Left side ``[s_lo, s_a)``: the largest ``(tau(a) - tau(x)) / (a - x)``; right side
    ``(s_a, s_hi]``: the smallest ``(tau(x) - tau(a)) / (x - a)`` (for ``sign * tau``). Taken
    on the side's coarse samples of ṡ (``coarse``: samples and both limits there), then,
    where the extreme is not at a sample at either end of the side, refined twice around it
    (:data:`INNER_SAMPLES` samples each time), so that the error of a smooth limit falls with
    the square of the final spacing. -inf (left) or +inf (right) where the side is empty.
    """
    m = INNER_SAMPLES
    a, b = side
    sd0, taus0 = coarse
    if left:  # a side shorter than NEGLIGIBLE_SIDE of the anchor holds no secant worth a line
        short = (s_a - a) <= NEGLIGIBLE_SIDE * s_a
        if np.all(short):
            return np.full(s_a.shape, -np.inf)

    def secants(sd, tau, xa):
        gap = sd**2 - xa
        ok = np.abs(gap) > 1e-12 * (1.0 + xa)
        sec = (sign * tau - sign * tau_a_col(xa)) / np.where(ok, gap, 1.0)
        return np.where(ok, sec, -np.inf if left else np.inf)

    xa_all = (s_a**2)[:, None]
    tau_a_all = tau_a[:, None]

    def tau_a_col(xa):  # the anchor values matching the rows being refined
        return tau_a_all if xa.shape[0] == tau_a_all.shape[0] else sub_tau_a

    sec = secants(sd0, taus0[which], xa_all)
    pick = np.argmax if left else np.argmin
    rows = np.arange(sec.shape[0])
    idx = pick(sec, axis=1)
    best = sec[rows, idx]
    interior = (idx > 0) & (idx < sd0.shape[1] - 1)
    if left:
        best = np.where(short, -np.inf, best)
        interior &= ~short
    if not np.any(interior):
        return best
    sel = np.flatnonzero(interior)
    sub_tau_a = tau_a_all[sel]
    centre = sd0[sel, idx[sel]]
    width = ((b - a) / m)[sel]
    sub_best = best[sel]
    for _ in range(2):
        c_lo = np.maximum(centre - width, a[sel])
        c_hi = np.minimum(centre + width, b[sel])
        sd = _sample(c_lo, c_hi, m, True, True)
        tau = limits_at(sd, sel, which)[which]
        sec = secants(sd, tau, xa_all[sel])
        k = pick(sec, axis=1)
        fine = sec[np.arange(sel.size), k]
        sub_best = np.maximum(sub_best, fine) if left else np.minimum(sub_best, fine)
        centre = sd[np.arange(sel.size), k]
        width = 2.0 * width / (m - 1)
    best = best.copy()
    best[sel] = sub_best
    return best


def _largest_excess(
    limits_at, which, sign, s_lo, s_hi, xa, value, slope, m, candidates=3, only=None
):
    """Largest ``line - sign * tau`` over [s_lo, s_hi] for the lines ``value + slope (x - a)``:
    on m samples of ṡ, then refined twice around each of the ``candidates`` largest samples
    (a line nearly tangent to the limit exceeds it, if at all, on a narrow bump next to the
    samples closest to it), m samples each time. With ``only`` (a mask, shape (N,)) only at
    those points (each point's excess is computed on its own, so the same values there), 0
    elsewhere."""
    if only is not None:
        sel = np.flatnonzero(only)
        out = np.zeros(s_lo.shape)
        if sel.size:

            def limits_sel(sd, rows, which_=None):
                return limits_at(sd, sel if rows is None else sel[rows], which_)

            out[sel] = _largest_excess(limits_sel, which, sign, s_lo[sel], s_hi[sel], xa[sel],
                                       value[sel], slope[sel], m, candidates)  # fmt: skip
        return out
    sd0 = _sample(s_lo, s_hi, m, True, True)
    rows = np.arange(sd0.shape[0])

    def excess_at(sd):
        # line - sign * tau, in place (sign = ±1: the same numbers as line - sign * tau);
        # a large array by blocks of rows, whose temporaries stay in the cache
        n_sd, m_sd = sd.shape
        big = n_sd * m_sd > 2 * EXCESS_BLOCK
        step = max(1, EXCESS_BLOCK // max(m_sd, 1)) if big else n_sd
        out = np.empty((n_sd, m_sd))
        for i in range(0, n_sd, max(step, 1)):
            part = slice(i, i + step)
            line = sd[part] ** 2
            line -= xa[part, None]
            line *= slope[part, None]
            line += value[part, None]
            tau = limits_at(sd[part], rows[part] if big else None, which)[which]
            if sign == 1.0:
                np.subtract(line, tau, out=out[part])
            elif sign == -1.0:
                np.add(line, tau, out=out[part])
            else:
                out[part] = line - sign * tau
        return out

    ex0 = excess_at(sd0)
    best = ex0.max(axis=1)
    order = np.argsort(-ex0, axis=1)[:, :candidates]
    # the candidates side by side, shape (N, C, m): each one refined on its own samples, the
    # same numbers as one candidate at a time (the maximum does not depend on the order)
    n, c = order.shape
    t = np.linspace(0.0, 1.0, m)  # _sample's with both ends
    centre = sd0[rows[:, None], order]
    width = np.broadcast_to(((s_hi - s_lo) / (m - 1))[:, None], (n, c))
    lo_end, hi_end = s_lo[:, None], s_hi[:, None]
    for _ in range(2):
        c_lo = np.maximum(centre - width, lo_end)
        c_hi = np.minimum(centre + width, hi_end)
        sd = c_lo[:, :, None] + (c_hi - c_lo)[:, :, None] * t
        ex = excess_at(sd.reshape(n, c * m)).reshape(n, c, m)
        k = np.argmax(ex, axis=2)[:, :, None]
        best = np.maximum(
            best, np.take_along_axis(ex, k, axis=2)[:, :, 0].max(axis=1, initial=-np.inf)
        )
        centre = np.take_along_axis(sd, k, axis=2)[:, :, 0]
        width = 2.0 * width / (m - 1)
    return best


def _inner_lines(limits_at, s_lo, s_a, s_hi, values, tangents, kinks=None, check=False):
    """Lines inside the limits over windows [lo, hi], as tight as possible at an anchor a.

    For an upper limit tau(x), the line ``tau(a) + beta (x - a)`` lies below it over [lo, hi]
    if and only if ``L <= beta <= R``, with ``L`` the largest secant slope
    ``(tau(a) - tau(x)) / (a - x)`` over ``[lo, a)`` and ``R`` the smallest
    ``(tau(x) - tau(a)) / (x - a)`` over ``(a, hi]``; then the tangent slope clipped to
    ``[L, R]`` is taken (the tangent where the limit is convex, the chord to ``hi`` where it is
    concave above ``a``). Where ``L > R`` (the anchor is not on the limit's lower convex
    envelope, as for a concave limit with ``lo < a``) the line is the envelope's edge over
    the anchor: the chord between a point left and a point right of ``a`` with the lowest
    value at ``a``, lowered by its largest excess over a fine check of the window. With
    ``check``, where the anchor lies inside the window (a start, not the climb), every line is
    checked so and lowered by any excess found. Mirrored
    (upper concave envelope) for a lower limit. The secants come from samples of ṡ refined
    around the extremes (:func:`_extreme_secant`, kinks included); the solver re-checks the
    true limits at its solution, so an error between samples cannot pass unnoticed.

    Parameters
    ----------
    limits_at : callable
        ``limits_at(sdot, rows, which=None)`` with sdot of shape (R, M) [1/s] returns
        ``(tau_min, tau_max)``, shape (R, M) each [N·m], at the points ``rows`` (indices; None:
        all N); with ``which`` = 0 or 1 only that one (the other None).
    s_lo, s_a, s_hi : ndarray, shape (N,)
        ṡ at the window's ends and at the anchor [1/s], ``s_lo <= s_a <= s_hi``.
    values, tangents : (ndarray, ndarray), shape (N,) each
        ``(tau_min, tau_max)`` at the anchor [N·m] and their slopes in x there [N·m·s²].
    kinks : ndarray, shape (N, k), optional
        ṡ [1/s] where a limit has a kink (the clamp of the velocity factor), sampled too.
    check : bool
        Check every line over its whole window (see above; the window's ``checked``).

    Returns
    -------
    (value, slope) for tau_max, (value, slope) for tau_min : ndarray, shape (N,) each
        Each line's value at the anchor [N·m] and slope in x [N·m·s²].
    """
    m = INNER_SAMPLES
    xa = s_a**2
    sides = {True: (s_lo, s_a), False: (s_a, s_hi)}
    coarse = {}
    for left, (a, b) in sides.items():
        sd = _sample(a, b, m, include_lo=left, include_hi=not left)
        if kinks is not None:
            inside = (kinks >= a[:, None]) & (kinks <= b[:, None])
            sd = np.sort(np.concatenate([sd, np.where(inside, kinks, sd[:, :1])], axis=1), axis=1)
        coarse[left] = (sd, limits_at(sd, None))
    out = []
    for which, sign in ((1, 1.0), (0, -1.0)):  # tau_max: a line below; tau_min: above
        # work with sign * tau, below which the line must lie
        lower, upper = (
            _extreme_secant(
                limits_at, which, s_a, values[which], sign, sides[left], coarse[left], left
            )
            for left in (True, False)
        )
        slope = np.clip(sign * tangents[which], lower, np.maximum(lower, upper))
        value = sign * values[which]
        bad = lower > upper
        if np.any(bad):
            # chords between a left sample (ends included) and a right one: the lowest at a;
            # at the points where L > R only (each point's chord is its own, so the same
            # numbers as computed everywhere and selected there)
            sel = np.flatnonzero(bad)

            def limits_sel(sd, rows, which_=None, sel=sel):
                return limits_at(sd, sel if rows is None else sel[rows], which_)

            lo_b, a_b, hi_b, xa_b = s_lo[sel], s_a[sel], s_hi[sel], xa[sel]
            left = _sample(lo_b, a_b, m, True, False)
            right = _sample(a_b, hi_b, m, False, True)
            x_l, x_r = left**2, right**2
            xl = np.where(x_l < xa_b[:, None], x_l, np.nan)[:, :, None]
            xr = np.where(x_r > xa_b[:, None], x_r, np.nan)[:, None, :]
            yl = (sign * limits_sel(left, None, which)[which])[:, :, None]
            yr = (sign * limits_sel(right, None, which)[which])[:, None, :]
            chord_slope = (yr - yl) / (xr - xl)
            at_a = yl + chord_slope * (xa_b[:, None, None] - xl)
            flat = np.where(np.isnan(at_a), np.inf, at_a).reshape(at_a.shape[0], -1)
            best = np.argmin(flat, axis=1)
            rows = np.arange(flat.shape[0])
            c_val = flat[rows, best]
            c_slope = chord_slope.reshape(at_a.shape[0], -1)[rows, best]
            excess = _largest_excess(
                limits_sel, which, sign, lo_b, hi_b, xa_b, c_val, c_slope, 8 * m
            )
            c_val = c_val - np.maximum(np.where(np.isfinite(excess), excess, 0.0), 0.0)
            use = np.isfinite(c_val)
            value = value.copy()
            slope = slope.copy()
            value[sel[use]] = c_val[use]
            slope[sel[use]] = c_slope[use]
        inside = (s_a - s_lo) > NEGLIGIBLE_SIDE * s_a  # the anchor is inside the window
        if check and np.any(inside):
            # a start's window (the climb anchors at its window's start): the secants' samples
            # can miss a second basin; check the line over the whole window and lower it by
            # any excess found (exactness at the anchor is not needed there)
            excess = _largest_excess(
                limits_at, which, sign, s_lo, s_hi, xa, value, slope, 8 * m, only=inside
            )
            value = value - np.where(inside & np.isfinite(excess), np.maximum(excess, 0.0), 0.0)
        out.append((sign * value, sign * slope))
    return out[0], out[1]


#: :func:`_inner_lines_by_blocks` computes the lines of more than twice this many points by
#: blocks of this many [-] (fine grids: their (points × samples) arrays stay in the cache).
INNER_BLOCK = 512


def _inner_lines_by_blocks(limits_at, s_lo, s_a, s_hi, values, tangents, kinks=None, check=False):
    """:func:`_inner_lines`, by blocks of :data:`INNER_BLOCK` points where there are many:
    every point's line is computed on its own there, so the same numbers as in one call."""
    n = s_lo.shape[0]
    if n <= 2 * INNER_BLOCK:
        return _inner_lines(limits_at, s_lo, s_a, s_hi, values, tangents, kinks, check)
    parts = []
    for i in range(0, n, INNER_BLOCK):
        idx = np.arange(i, min(i + INNER_BLOCK, n))

        def limits_block(sd, rows, which=None, idx=idx):
            return limits_at(sd, idx if rows is None else idx[rows], which)

        parts.append(_inner_lines(
            limits_block, s_lo[idx], s_a[idx], s_hi[idx], (values[0][idx], values[1][idx]),
            (tangents[0][idx], tangents[1][idx]), None if kinks is None else kinks[idx], check,
        ))  # fmt: skip
    return tuple(
        tuple(np.concatenate([p[side][j] for p in parts]) for j in (0, 1)) for side in (0, 1)
    )


class _AlongSpeed:
    """The limits of stacked points along ṡ at fixed angles, as :func:`_inner_lines` asks for
    them: ``P + K_flex f_flex(theta' ṡ)`` and ``P - K_ext f_ext(-theta' ṡ)``.

    The factors are :meth:`~topp_human.subject.anderson.StackedParameters.velocity_factor`'s,
    with the same floating-point operations on every entry, so the same values bit for bit
    (``tests/test_torque_rows_fast.py``); what is saved is the work that does not depend on
    ṡ. With ṡ >= 0 the sign of ``theta' ṡ`` is that of ``theta'``, so a point's muscle group
    lengthens (or not) at every ṡ of it: its speed ``u = |theta'| ṡ`` (equal to ``-w`` or to
    ``w`` for ``w = theta' ṡ``, to the bit) is clamped at the group's plateau speed and its
    factor multiplied by ``1 + C6 u`` where it lengthens, and at ``+inf`` and by ``1 + 0 u =
    1`` where it shortens (no change to the bit). ``u = 0`` (ṡ = 0 or theta' = 0) gives 1 on
    either branch. The coefficients of Eq. (14) are computed once per point.

    Parameters
    ----------
    flex, ext : StackedParameters
        The rows of every stacked point, shape (R, 1) each (``take``).
    passive, k_flex, k_ext, dtheta : ndarray, shape (R,)
        Passive torque [N·m], peak active torques times the angle factors [N·m] and theta'
        [rad] at the points.
    """

    def __init__(self, flex, ext, passive, k_flex, k_ext, dtheta):
        speed = np.abs(dtheta)

        def table(par, k, lengthens):
            a = 2.0 * par.C4 * par.C5  # as StackedParameters._concentric
            b = par.C5 - 3.0 * par.C4
            c = 2.0 * par.C5 - 4.0 * par.C4
            hold = np.where(lengthens[:, None], par.hold, np.inf)
            c6 = np.where(lengthens[:, None], par.C6, 0.0)
            cols = [a, b, c, hold, c6, k[:, None], passive[:, None], speed[:, None]]
            return np.concatenate([np.broadcast_to(v, (speed.size, 1)) for v in cols], axis=1)

        # flexors lengthen where theta' < 0, extensors where theta' > 0
        self.tables = (table(ext, k_ext, dtheta > 0.0), table(flex, k_flex, dtheta < 0.0))

    def __call__(self, sd, rows, which=None):
        """``(tau_min, tau_max)`` at ṡ = ``sd`` (shape (R', M), finite and >= 0: the inner
        lines' samples are, their windows' tops capped at 1e6) of the points ``rows``
        (indices; None: all), only ``which`` (0 or 1) if given (the other None) [N·m]: by
        the compiled kernel where it runs (:mod:`topp_human.kernels`), else by
        :meth:`_call_python`, the same numbers."""
        if _KERNELS is None or sd.ndim != 2 or sd.dtype != np.float64:
            return self._call_python(sd, rows, which)
        out = [None, None]
        for side in (0, 1) if which is None else (which,):
            out[side] = _KERNELS.along_speed(self.tables[side], rows, sd, side)
        return out[0], out[1]

    def _call_python(self, sd, rows, which=None):
        """:meth:`__call__` in numpy: the twin of the compiled kernel (its oracle)."""
        out = [None, None]
        speed = None
        for side in (0, 1) if which is None else (which,):
            tab = self.tables[side] if rows is None else self.tables[side][rows]
            a, b, c, hold, c6, k, p, sp = (tab[:, j : j + 1] for j in range(8))
            if speed is None:
                speed = sp * sd
            u = np.minimum(speed, hold) if np.isfinite(hold).any() else speed
            num = b * u
            num += a
            den = c * u
            den += a
            # f = num / den where num > 0 (den > 0 there: 0 < C4 < C5), else 0; num is never
            # -0 (a > 0), so the maximum with 0 sets exactly the clamped entries to +0
            np.divide(num, den, out=num, where=num > 0.0)
            np.maximum(num, 0.0, out=num)
            if c6.any():
                den = c6 * u
                den += 1.0
                num *= den
            num *= k
            if side == 0:
                out[0] = np.subtract(p, num, out=num)
            else:
                num += p
                out[1] = num
        return out[0], out[1]


def _concentric_convex(strength, joint) -> bool:
    """Whether every concentric factor of ``joint`` is convex in x = ṡ² (``C5 >= 1.8 C4``).

    See :meth:`TorqueLimits._outer`: ``d²f/dx²`` has the sign of ``a + 3 c u`` over the
    unclamped range ``u < omega_max``, which is positive there if ``c >= 0`` or
    ``omega_max <= a / (3 |c|)``, i.e. ``9 C4 <= 5 C5``.
    """
    return all(
        9.0 * strength.parameters[(joint, act)].C4 <= 5.0 * strength.parameters[(joint, act)].C5
        for act in ACTIONS[joint]
    )


class TorqueLimits(PathConstraint):
    """Box limits ``tau_min <= tau_j <= tau_max`` on every actuated joint of a phase (Eq. 15).

    Parameters
    ----------
    strength : Strength
        The subject's strength (Anderson parameters, scale factors, toe limits).
    model : {"anderson2007", "isometric", "constant"}
        ``"anderson2007"``: Eqs. 12-14, depending on the joint angle and on the angular velocity
        ``theta_dot = theta'(s) ṡ`` (hip, knee, ankle). ``"isometric"``: the constant peak
        active isometric torques of
        :func:`~topp_human.subject.strength.isometric_constant_limits` (the paper's comparison
        case; passive torque and eccentric gain left out, so it is neither inside nor outside
        Anderson's limits). ``"constant"``: a constant box per joint that contains Anderson's
        limits over the angles the step visits and the velocities a step can reach (a
        relaxation; :func:`constant_envelope`), given as ``box``. The toe joint uses
        ``strength.toe`` in every model.
    velocity_dependent : bool, default True
        ``False`` evaluates the Anderson limits at ``theta_dot = 0`` at every speed (angle
        dependent only; no linearisation, so the solver needs no fixed point). No effect on
        ``"isometric"`` and ``"constant"``, which do not depend on velocity.
    toe : {"limited", "locked", "free"}, default "limited"
        The toe (metatarsophalangeal) joint where it is actuated (the rear foot in DSP, the
        stance foot in SSP_FR): ``"limited"`` the constant box of ``strength.toe``;
        ``"locked"`` no torque rows (the joint transmits any torque it must, as a rigid foot
        would; limits reported as -inf, +inf); ``"free"`` a passive hinge, ``tau_toe = 0``
        (both limits 0), so the toe link carries no moment and the stance foot pivots freely
        about the toe joint.
    box : dict of str to (float, float), optional
        For ``"constant"`` (required there): joint (``"hip_r"``, ..., ``"ankle_l"``) to its
        constant ``(tau_min, tau_max)`` [N·m], e.g. from :func:`constant_envelope`. The toe
        joints keep ``strength.toe``.
    exclude : iterable of str, optional
        Joints (``"ankle_r"``, ``"toe_l"``, ...) this family does not bound: no rows, and
        :meth:`joint_limits` returns None for them. A prosthesis replaces its ankle's Anderson
        limits this way (:meth:`~topp_human.Subject.prosthetic_joints`).

    Notes
    -----
    The Anderson limits are not linear in x = ṡ². The reference given to :meth:`rows` selects
    how they are replaced by linear functions of x:

    * ``None``: the static limits (theta_dot = 0);
    * an array ``x_ref``: the tangent in x,
      ``tau_lim(x) ~ tau_lim(x_ref) + tau_lim'(theta_dot) theta' (x - x_ref) / (2 sqrt(x_ref))``,
      exact at ``x = x_ref`` (static where ``x_ref <= 0``); a
      :class:`~topp_human.constraints.base.Secant` (or an array with ``linearisation =
      "secant"``): the chord through the static limit (x = 0) and the limit at x_ref instead.
      Exact at x_ref either way, which is what :meth:`violation` uses;
    * a :class:`~topp_human.constraints.base.SpeedWindow` ``[lo, hi]``, ``kind = "inner"``:
      for an upper limit the line through its value at ``lo`` with the smallest secant slope
      ``(tau(x) - tau(lo)) / (x - lo)`` over ``(lo, hi]`` (the tangent where the limit is
      convex in x, the chord to ``hi`` where it is concave), which lies below the limit over
      the window; mirrored (largest slope) for a lower limit. The slope is taken from
      :data:`INNER_SAMPLES` samples of ṡ and the exact derivative at ``lo``; the solver
      re-checks the true limits. At ``lo = 0`` (where dτ/dx is unbounded) the exact constant
      inner bound over the window is used instead (the smallest upper, the largest lower
      limit);
    * a ``SpeedWindow`` with ``kind = "outer"``: the exact constant outer bound over the window
      (largest upper, smallest lower limit over its velocities, eccentric factor included); a
      limit that is unbounded over the window (the plantarflexors' eccentric factor with an
      infinite window) gives no row.
    """

    family = "torque"
    #: The knob that relaxes its rows: the subject's uniform strength factor.
    remedies = MappingProxyType({"torque": "strength"})

    def __init__(
        self,
        strength,
        model: str = "anderson2007",
        *,
        velocity_dependent: bool = True,
        toe: str = "limited",
        box: dict | None = None,
        exclude=(),
    ):
        if model not in TORQUE_MODELS:
            raise ConfigError(
                f"torque_limits = {model!r} is not one of {TORQUE_MODELS}: 'anderson2007' "
                "(angle and velocity dependent), 'isometric' (constant peak isometric torques) "
                "or 'constant' (constant limits that contain Anderson's)."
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
        self.exclude = tuple(exclude)
        unknown = [j for j in self.exclude if j not in JOINTS]
        if unknown:
            raise ConfigError(
                f"exclude = {self.exclude!r}: {unknown} not among the joints {JOINTS}."
            )
        self._box = None
        if model == "isometric":
            iso = isometric_constant_limits(strength)
            self._box = {j: iso[j.rsplit("_", 1)[0]] for j in JOINTS}
        elif model == "constant":
            needed = [j for j in JOINTS if not j.startswith("toe_") and j not in self.exclude]
            if box is None or any(j not in box for j in needed):
                raise ConfigError(
                    "torque_limits = 'constant' needs its box: a dict joint -> (tau_min, "
                    f"tau_max) for {needed} (solve computes it; see constant_envelope)."
                )
            toe_box = strength.toe.bounds(strength)
            self._box = {j: box.get(j, toe_box) for j in JOINTS}
        #: How the velocity-dependent limits are linearised around a plain array x_ref:
        #: "tangent" (Newton-like) or "secant" (the chord through the static limit at x = 0
        #: and the limit at x_ref). Both are exact at x_ref. The solver does not change it: its
        #: tangent fixed point asks for the secant with a :class:`Secant` reference instead.
        self.linearisation = "tangent"

    def with_strength(self, strength) -> TorqueLimits:
        """The same limits (model, velocity dependence, toe model, box, excluded joints) for
        another :class:`~topp_human.subject.strength.Strength`."""
        box = dict(self._box) if self.model == "constant" else None  # the box stays as it is
        return TorqueLimits(strength, self.model, velocity_dependent=self.velocity_dependent,
                            toe=self.toe, box=box, exclude=self.exclude)  # fmt: skip

    def constant_box(self, angles, speed) -> dict:
        """:func:`constant_envelope` of its strength (the
        :class:`~topp_human.constraints.StrengthFamily` capability)."""
        return constant_envelope(self.strength, angles, speed)

    def with_box(self, box) -> TorqueLimits:
        """The ``"constant"`` model with ``box`` (toe model and excluded joints kept)."""
        return TorqueLimits(self.strength, "constant", toe=self.toe, box=box, exclude=self.exclude)

    @property
    def depends_on_velocity(self) -> bool:
        """Whether the limits change with the joint velocity (the solver then iterates)."""
        return self._box is None and self.velocity_dependent

    def joint_limits(self, joint: str, theta, thetadot):
        """:meth:`limits`, or None for an excluded joint (see ``exclude``)."""
        if joint in self.exclude:
            return None
        return self.limits(joint, theta, thetadot)

    def limits(self, joint: str, theta, thetadot):
        """True limits (tau_min, tau_max) [N·m] of an anatomical joint such as ``"ankle_r"``."""
        base = joint.rsplit("_", 1)[0]
        theta = np.asarray(theta, dtype=float)
        if base == "toe" and self.toe != "limited":
            bound = math.inf if self.toe == "locked" else 0.0
            return np.full(theta.shape, -bound), np.full(theta.shape, bound)
        if self._box is not None:
            lo, hi = self._box[joint]
            return np.full(theta.shape, lo), np.full(theta.shape, hi)
        if not self.velocity_dependent:
            thetadot = np.zeros(np.broadcast_shapes(theta.shape, np.shape(thetadot)))
        return self.strength.limits(base, theta, thetadot)

    # ---- linear bounds in x = ṡ² ------------------------------------------------------------
    # Each helper returns (lo, hi, slo, shi, anchor, active): the rows
    #   tau <= hi + shi (x - anchor),   tau >= lo + slo (x - anchor)
    # at every point; ``active`` (2, N) is False where a row is void (an unbounded limit).

    def _tangent(self, joint, theta, dtheta, x_ref):
        """Limits at x_ref and their slopes in x (zero for static or constant limits)."""
        n = theta.shape[0]
        secant = self.linearisation == "secant"
        if isinstance(x_ref, Secant):
            secant = True
        x_ref = reference_points(x_ref, n)
        sdot = np.sqrt(x_ref)
        lo, hi = self.limits(joint, theta, dtheta * sdot)
        base = joint.rsplit("_", 1)[0]
        flat = np.zeros(n)
        if not self.depends_on_velocity or base == "toe":
            return lo, hi, flat, flat, x_ref, None
        moving = x_ref > 0.0
        if secant:
            lo0, hi0 = self.limits(joint, theta, np.zeros(n))
            inv = np.where(moving, 1.0 / np.where(moving, x_ref, 1.0), 0.0)
            return lo, hi, (lo - lo0) * inv, (hi - hi0) * inv, x_ref, None
        side = np.where(dtheta >= 0.0, 1.0, -1.0)
        dlo, dhi = self.strength.limit_derivatives(base, theta, dtheta * sdot, side=side)
        factor = np.where(moving, dtheta / (2.0 * np.where(moving, sdot, 1.0)), 0.0)
        return lo, hi, dlo * factor, dhi * factor, x_ref, None

    def _tangent_joints(self, joints, theta, dtheta, x_ref):
        """:meth:`_tangent` of several velocity-dependent Anderson joints at once.

        ``theta``, ``dtheta``: shape (N, J), column j for ``joints[j]`` (hip, knee, ankle of
        either side; no toe, and only when :attr:`depends_on_velocity`). Returns the tuple of
        :meth:`_tangent` for each joint, the same values bit for bit (the strength functions
        on all columns at once: :meth:`~topp_human.subject.strength.Strength.limits_of`).
        """
        n = theta.shape[0]
        secant = self.linearisation == "secant" or isinstance(x_ref, Secant)
        x_ref = np.broadcast_to(reference_points(x_ref, n), (n,))
        sdot = np.sqrt(x_ref)
        bases = [joint.rsplit("_", 1)[0] for joint in joints]
        lo, hi = self.strength.limits_of(bases, theta, dtheta * sdot[:, None])
        moving = x_ref > 0.0
        if secant:
            lo0, hi0 = self.strength.limits_of(bases, theta, np.zeros(theta.shape))
            inv = np.where(moving, 1.0 / np.where(moving, x_ref, 1.0), 0.0)[:, None]
            slo, shi = (lo - lo0) * inv, (hi - hi0) * inv
        else:
            side = np.where(dtheta >= 0.0, 1.0, -1.0)
            dlo, dhi = self.strength.limit_derivatives_of(
                bases, theta, dtheta * sdot[:, None], side=side
            )
            den = (2.0 * np.where(moving, sdot, 1.0))[:, None]
            factor = np.where(moving[:, None], dtheta / den, 0.0)
            slo, shi = dlo * factor, dhi * factor
        return [(lo[:, c], hi[:, c], slo[:, c], shi[:, c], x_ref, None) for c in range(len(joints))]

    def _inner_setup(self, joints, theta, dtheta):
        """What :meth:`_inner_joints` needs of the joints' angles and angular rates alone:
        ``(limits_at, kinks, side)``, the limits along ṡ of the stacked points
        (:class:`_AlongSpeed`), the ṡ of their velocity factors' clamps, shape (J N, 2), and
        the one-sided choice of the derivatives at rest, shape (N, J). :meth:`rows` keeps it
        per phase (the fixed point's iterations rebuild the rows of the same phases)."""
        n, n_j = theta.shape
        bases = [joint.rsplit("_", 1)[0] for joint in joints]
        flex, ext, k_flex, k_ext = self.strength.stacked(bases)
        rows_flex = [self.strength.parameters[(j, FLEXION_ACTION[j])] for j in bases]
        rows_ext = [self.strength.parameters[(j, EXTENSION_ACTION[j])] for j in bases]
        speed = np.abs(dtheta)
        moving = speed > 0.0
        safe = np.where(moving, speed, 1.0)
        kinks = np.stack(
            [
                np.where(moving, np.array([r.omega_max for r in rows]) / safe, np.inf)
                for rows in (rows_flex, rows_ext)
            ],
            axis=2,
        )  # (N, J, 2): ṡ where a velocity factor reaches its clamp (inf: never)

        def stack(v):  # (N, J, ...) -> (J N, ...), joint after joint
            return np.swapaxes(v, 0, 1).reshape(n_j * n, *v.shape[2:])

        passive = stack(flex.passive(theta))
        kf = stack(k_flex * flex.angle_factor(theta))
        ke = stack(k_ext * ext.angle_factor(theta))
        owner = np.repeat(np.arange(n_j), n)  # the joint of each stacked point
        limits_at = _AlongSpeed(flex.take(owner), ext.take(owner), passive, kf, ke, stack(dtheta))
        return limits_at, stack(kinks), np.where(dtheta >= 0.0, 1.0, -1.0)

    def _inner_joints(self, joints, theta, dtheta, window: SpeedWindow, setup=None):
        """:meth:`_window` of several velocity-dependent Anderson joints over an inner window.

        ``theta``, ``dtheta``: shape (N, J), column j for ``joints[j]`` (no toe). The points of
        all joints are stacked joint after joint into one :func:`_inner_lines` call whose
        limits are evaluated on stacked parameter rows (each stacked point with its joint's
        row); every point's line is computed on its own, so the result is :meth:`_window`'s,
        joint by joint, bit for bit. ``setup``: :meth:`_inner_setup` of the same arguments
        (computed here if None). Returns the tuple of :meth:`_window` for each joint.
        """
        n, n_j = theta.shape
        bases = [joint.rsplit("_", 1)[0] for joint in joints]
        flat = np.zeros(n)
        a, b = np.sqrt(window.lo), np.sqrt(window.hi)
        x0 = window.anchor
        a0 = np.sqrt(x0)
        lines = x0 > 0.0
        if np.all(lines):
            lo_c = hi_c = np.zeros((n, n_j))
        else:
            still = dtheta == 0.0
            v1 = dtheta * a[:, None]
            v2 = dtheta * np.where(still, 0.0, b[:, None])
            t_lo, t_hi = np.minimum(v1, v2), np.maximum(v1, v2)
            ranges = [
                self.strength.limit_range(base, theta[:, c], t_lo[:, c], t_hi[:, c])
                for c, base in enumerate(bases)
            ]
            lo_c = np.stack([r[1] for r in ranges], axis=1)
            hi_c = np.stack([r[2] for r in ranges], axis=1)
        if not np.any(lines):
            return [(lo_c[:, c], hi_c[:, c], flat, flat, flat, None) for c in range(n_j)]
        limits_at, kinks, side = (
            self._inner_setup(joints, theta, dtheta) if setup is None else setup
        )
        tile = np.tile
        a0_all = tile(a0, n_j)
        # the limits at the anchors (Strength.limits_of's numbers, the angle parts kept)
        lo0, hi0 = (v[:, 0] for v in limits_at(a0_all[:, None], None))
        w0 = dtheta * a0[:, None]
        dlo, dhi = self.strength.limit_derivatives_of(bases, theta, w0, side=side)
        den = (2.0 * np.where(lines, a0, 1.0))[:, None]
        factor = np.where(lines[:, None], dtheta / den, 0.0)

        def stack(v):  # (N, J) -> (J N,), joint after joint
            return np.swapaxes(v, 0, 1).reshape(n_j * n)

        (v_hi, s_hi), (v_lo, s_lo) = _inner_lines_by_blocks(
            limits_at,
            tile(a, n_j),
            a0_all,
            tile(np.minimum(b, 1e6), n_j),
            (lo0, hi0),
            (stack(dlo * factor), stack(dhi * factor)),
            kinks,
            window.checked,
        )
        out = []
        for c in range(n_j):
            part = slice(c * n, (c + 1) * n)
            hi = np.where(lines, v_hi[part], hi_c[:, c])
            lo = np.where(lines, v_lo[part], lo_c[:, c])
            shi = np.where(lines, s_hi[part], 0.0)
            slo = np.where(lines, s_lo[part], 0.0)
            out.append((lo, hi, slo, shi, x0, None))
        return out

    def _window(self, joint, theta, dtheta, window: SpeedWindow):
        """Inner (restriction) or outer (relaxation) bounds over the window, see the Notes."""
        base = joint.rsplit("_", 1)[0]
        n = theta.shape[0]
        flat = np.zeros(n)
        if not self.depends_on_velocity or base == "toe":
            lo, hi = self.limits(joint, theta, flat)
            return lo, hi, flat, flat, flat, None
        a, b = np.sqrt(window.lo), np.sqrt(window.hi)
        still = dtheta == 0.0  # the joint does not move along the path here
        v1 = dtheta * a
        v2 = dtheta * np.where(still, 0.0, b)  # no 0 * inf
        t_lo, t_hi = np.minimum(v1, v2), np.maximum(v1, v2)
        if window.kind == "outer":
            mn_lo, _, _, mx_hi = self.strength.limit_range(base, theta, t_lo, t_hi)
            return self._outer(base, theta, dtheta, window, (mn_lo, mx_hi))
        # inner: the line inside the limit over [lo, hi], tightest at the anchor a (see
        # _inner_lines); the exact constant bound where a = 0 (where dtau/dx is unbounded)
        x0 = window.anchor
        a0 = np.sqrt(x0)
        lines = x0 > 0.0
        if np.all(lines):
            lo_c = hi_c = flat
        else:
            _, lo_c, hi_c, _ = self.strength.limit_range(base, theta, t_lo, t_hi)
        if not np.any(lines):
            return lo_c, hi_c, flat, flat, flat, None
        lo0, hi0 = self.strength.limits(base, theta, dtheta * a0)
        side = np.where(dtheta >= 0.0, 1.0, -1.0)
        dlo, dhi = self.strength.limit_derivatives(base, theta, dtheta * a0, side=side)
        factor = np.where(lines, dtheta / (2.0 * np.where(lines, a0, 1.0)), 0.0)
        flex = self.strength.parameters[(base, FLEXION_ACTION[base])]
        ext = self.strength.parameters[(base, EXTENSION_ACTION[base])]
        speed = np.abs(dtheta)
        kinks = np.stack(
            [
                np.where(speed > 0.0, row.omega_max / np.where(speed > 0.0, speed, 1.0), np.inf)
                for row in (flex, ext)
            ],
            axis=1,
        )  # ṡ where a velocity factor reaches its clamp (inf: never)

        # the limits along ṡ at fixed angles: P + K_flex f_flex(theta' ṡ) and
        # P - K_ext f_ext(-theta' ṡ), the angle-dependent parts evaluated once
        passive = flex.passive(theta)
        k_flex = self.strength.peak_isometric(base, flex.action) * flex.angle_factor(theta)
        k_ext = self.strength.peak_isometric(base, ext.action) * ext.angle_factor(theta)

        def limits_at(sd, rows, which=None):
            sel = slice(None) if rows is None else rows
            w = dtheta[sel, None] * sd
            p = passive[sel, None]
            lo = None if which == 1 else p - k_ext[sel, None] * ext.velocity_factor(-w)
            hi = None if which == 0 else p + k_flex[sel, None] * flex.velocity_factor(w)
            return lo, hi

        (v_hi, s_hi), (v_lo, s_lo) = _inner_lines_by_blocks(
            limits_at,
            a,
            a0,
            np.minimum(b, 1e6),
            (lo0, hi0),
            (dlo * factor, dhi * factor),
            kinks,
            window.checked,
        )
        hi = np.where(lines, v_hi, hi_c)
        lo = np.where(lines, v_lo, lo_c)
        shi = np.where(lines, s_hi, 0.0)
        slo = np.where(lines, s_lo, 0.0)
        return lo, hi, slo, shi, x0, None

    def _outer(self, base, theta, dtheta, window, extremes):
        """Outer bounds over the window: chords of concentric limits, else exact constants.

        A concentric limit is convex in x (upper limit) or concave (lower limit) wherever its
        muscle group shortens: with ``u = |theta'| sqrt(x)`` the factor ``f(u)`` of Eq. (14)
        has ``d²f/dx² = u (u f'' - f') / (4 x²)`` and ``u f'' - f' = a (C5 - C4)(a + 3 c u) /
        (a + c u)³``, positive over the unclamped range whenever ``C5 >= 1.8 C4`` (every row of
        Table 3; checked by :func:`_concentric_convex`), and the clamp ``max(f, 0)`` keeps it
        convex. So the chord between the window's ends lies outside the limit over the window.
        Eccentric limits get the exact extreme over the window (a constant), and where that is
        unbounded (the plantarflexors with an infinite window) the row is void.
        """
        mn_lo, mx_hi = extremes
        n = theta.shape[0]
        flat = np.zeros(n)
        active = np.stack([np.isfinite(mx_hi), np.isfinite(mn_lo)])
        lo = np.where(active[1], mn_lo, 0.0)
        hi = np.where(active[0], mx_hi, 0.0)
        slo, shi = flat.copy(), flat.copy()
        x1, x2 = window.lo, window.hi
        span = np.isfinite(x2) & (x2 > x1 * (1.0 + 1e-12) + 1e-300)
        if np.any(span) and _concentric_convex(self.strength, base):
            w1, w2 = np.sqrt(x1), np.sqrt(np.where(span, x2, x1))
            lo1, hi1 = self.strength.limits(base, theta, dtheta * w1)
            lo2, hi2 = self.strength.limits(base, theta, dtheta * w2)
            width = np.where(span, x2 - x1, 1.0)
            chord_hi = span & (dtheta > 0.0)  # flexors shorten: tau_max convex in x
            chord_lo = span & (dtheta < 0.0)  # extensors shorten: tau_min concave in x
            hi = np.where(chord_hi, hi1, hi)
            shi = np.where(chord_hi, (hi2 - hi1) / width, shi)
            lo = np.where(chord_lo, lo1, lo)
            slo = np.where(chord_lo, (lo2 - lo1) / width, slo)
            active = active | np.stack([chord_hi, chord_lo])
        anchor = np.where(np.isfinite(x1), x1, 0.0)
        return lo, hi, slo, shi, anchor, active

    def __getstate__(self):
        """Pickled without the phases kept by :meth:`_phase` (rebuilt on use)."""
        state = self.__dict__.copy()
        state.pop("_kept_phases", None)
        return state

    #: How many phases :meth:`_phase` keeps (those of the last few problems solved) [-].
    KEPT_PHASES = 24

    def _phase(self, dyn):
        """``(angles, dangles, kept)`` of a phase's points: the joint angles and their
        derivatives in s, shape (N, 9) each, and a dict for more of what depends on the
        angles alone (:meth:`_inner_setup`). Kept per phase (the ``dyn`` object) and
        strength: the fixed point's iterations rebuild the rows of the same phases."""
        cache = self.__dict__.setdefault("_kept_phases", {})
        entry = cache.get(id(dyn))
        if entry is None or entry[0] is not dyn or entry[1] is not self.strength:
            while len(cache) >= self.KEPT_PHASES:
                cache.pop(next(iter(cache)))
            angles = _joint_angles(dyn.q)
            dangles = dyn.dq @ np.asarray(JOINT_ANGLE_JACOBIAN).T
            entry = (dyn, self.strength, angles, dangles, {})
            cache[id(dyn)] = entry
        return entry[2], entry[3], entry[4]

    def rows(self, dyn, x_ref=None) -> Rows:
        n = dyn.s.size
        n_w = dyn.A.shape[2]
        actuated = dyn.spec.actuated
        if self.toe == "locked":  # no rows for the toe: its torque is unbounded
            actuated = tuple(j for j in actuated if not j.startswith("toe_"))
        actuated = tuple(j for j in actuated if j not in self.exclude)
        angles, dangles, kept = self._phase(dyn)
        m = 2 * len(actuated)
        Cw = np.zeros((n, m, n_w))
        Cx = np.zeros((n, m))
        d = np.zeros((n, m))
        names, scale = [], []
        peak = self.strength.torque_unit * 0.1  # ~ 0.1 m g h, a typical peak torque [N·m]
        window = isinstance(x_ref, SpeedWindow)
        # the velocity-dependent Anderson joints' tangents or secants all in one evaluation
        together = []
        inner = window and x_ref.kind == "inner"
        if (inner or not window) and self.depends_on_velocity:
            together = [j for j in actuated if not j.startswith("toe_")]
        cols = [JOINTS.index(j) for j in together]
        batch = {}
        if together:
            th, dth = angles[:, cols], dangles[:, cols]
            if inner:
                key = ("inner", tuple(together))
                if key not in kept:
                    kept[key] = self._inner_setup(together, th, dth)
                bounds = self._inner_joints(together, th, dth, x_ref, kept[key])
            else:
                bounds = self._tangent_joints(together, th, dth, x_ref)
            batch = dict(zip(together, bounds, strict=True))
        for r, joint in enumerate(actuated):
            k = dyn.spec.actuated.index(joint)  # column of its torque in w
            j = JOINTS.index(joint)
            if joint in batch:
                bounds = batch[joint]
            elif window:
                bounds = self._window(joint, angles[:, j], dangles[:, j], x_ref)
            else:
                bounds = self._tangent(joint, angles[:, j], dangles[:, j], x_ref)
            lo, hi, slo, shi, xr, active = bounds
            on_hi = 1.0 if active is None else active[0].astype(float)
            on_lo = 1.0 if active is None else active[1].astype(float)
            # tau - shi x <= hi - shi x_ref
            Cw[:, 2 * r, k] = on_hi
            Cx[:, 2 * r] = -shi
            d[:, 2 * r] = (hi - shi * xr) * on_hi
            # -tau + slo x <= -lo + slo x_ref
            Cw[:, 2 * r + 1, k] = -on_lo
            Cx[:, 2 * r + 1] = slo
            d[:, 2 * r + 1] = (-lo + slo * xr) * on_lo
            names += [f"torque:{joint}:max", f"torque:{joint}:min"]
            scale += [peak, peak]
        return Rows(Cw, Cx, d, tuple(names), np.asarray(scale))
