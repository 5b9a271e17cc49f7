# cython: language_level=3, boundscheck=False, wraparound=False, cdivision=True
"""The compiled kernels (:mod:`topp_human.kernels` chooses whether they run).

- the polygon queries of the passes and the hull of :mod:`topp_human.solver.projection`
  (twins there: ``_x_range_python``, ``_slice_python``, ``_hull_python``);
- the torque limits along ṡ of :mod:`topp_human.constraints.torque` (twin:
  ``_AlongSpeed._call_python``).

Each does the floating-point operations of its twin in the same order on the same IEEE
doubles, so the answers are the same bit for bit (``tests/test_kernels.py``); the twins are the
oracle and the fallback where this module is not built. Python's ``min``/``max`` of two floats
and numpy's ``minimum``/``maximum`` are written out as the comparisons they make (Python's
``max(a, b)`` is ``b`` only where ``b > a``; numpy's ``maximum(a, b)`` is ``a`` where
``a >= b`` or ``a`` is NaN), and the build turns off the contraction of ``a * b + c`` into a
fused multiply-add (``-ffp-contract=off``), which would round once instead of twice.
"""

from libc.math cimport INFINITY, fabs, isfinite, isnan

import numpy as np


cdef inline tuple _as_tuple(object seq):
    return <tuple>seq if type(seq) is tuple else tuple(seq)


cdef inline void _widen(double v, double* lo, double* hi) noexcept:
    """The twins' ``if v < lo: lo = v`` then ``if v > hi: hi = v``."""
    if v < lo[0]:
        lo[0] = v
    if v > hi[0]:
        hi[0] = v


def x_range(object us, object xs, double two_d, double w_lo, double w_hi):
    """(min, max) of x over the polygon (vertices ``us``, ``xs`` in (u, x), counter-clockwise)
    with ``w_lo <= x + two_d u <= w_hi``, or None: ``StagePolygon.x_range``."""
    cdef tuple tu = _as_tuple(us), tx = _as_tuple(xs)
    cdef Py_ssize_t n = len(tu), j, k, side
    cdef double lo = INFINITY, hi = -INFINITY
    cdef double wj, wk, xj, xk, t, xt, level
    if len(tx) < n:  # (Python's twin: an IndexError)
        raise IndexError("x_range: fewer x than u")
    if n == 0:
        return None
    # w of vertex 0, kept for the last edge's end (each w computed as the Python twin's list)
    cdef double w0 = <double>tx[0] + two_d * <double>tu[0]
    wj = w0
    for j in range(n):
        xj = <double>tx[j]
        if w_lo <= wj and wj <= w_hi:
            _widen(xj, &lo, &hi)
        k = j + 1 if j + 1 < n else 0
        xk = <double>tx[k]
        wk = w0 if k == 0 else xk + two_d * <double>tu[k]
        if wj != wk:
            for side in range(2):
                level = w_lo if side == 0 else w_hi
                if (wj < level and level < wk) or (wk < level and level < wj):
                    t = (level - wj) / (wk - wj)
                    if 0.0 > t:  # max(t, 0.0)
                        t = 0.0
                    if 1.0 < t:  # min(t, 1.0)
                        t = 1.0
                    xt = xj + t * (xk - xj)
                    _widen(xt, &lo, &hi)
        wj = wk
    if lo > hi:
        return None
    return lo, hi


def slice_range(object px, object py, double level, double slack=0.0):
    """(min, max) of the first coordinate of a convex polygon on the line second coordinate =
    level, or None; vertices within ``slack`` of the line count as on it: ``_slice``."""
    cdef tuple tx = _as_tuple(px), ty = _as_tuple(py)
    cdef Py_ssize_t n = len(tx), j, k
    cdef double lo = INFINITY, hi = -INFINITY
    cdef double yj, yk, v, xj
    if len(ty) < n:  # (Python's twin: an IndexError)
        raise IndexError("slice_range: fewer second coordinates than first")
    for j in range(n):
        yj = <double>ty[j]
        xj = <double>tx[j]
        if fabs(yj - level) <= slack:
            _widen(xj, &lo, &hi)
        k = j + 1 if j + 1 < n else 0
        yk = <double>ty[k]
        if (yj < level and level < yk) or (yk < level and level < yj):
            v = xj + (level - yj) / (yk - yj) * (<double>tx[k] - xj)
            _widen(v, &lo, &hi)
    if lo > hi:
        return None
    return lo, hi


cdef list _chain(list points, double eps_area):
    """The monotone chain of ``hull`` over sorted points (tuples (x, y)): the points kept
    (the same tuple objects), each turn left by more than ``eps_area``: ``_chain_python``."""
    cdef list out = []
    cdef Py_ssize_t n = 0
    cdef double ox, oy, qx, qy, px, py
    cdef object p
    cdef tuple o, q
    for p in points:
        px = <double>p[0]
        py = <double>p[1]
        while n >= 2:
            o = out[n - 2]
            q = out[n - 1]
            ox = <double>o[0]
            oy = <double>o[1]
            qx = <double>q[0]
            qy = <double>q[1]
            if (qx - ox) * (py - oy) - (qy - oy) * (px - ox) <= eps_area:
                out.pop()
                n -= 1
            else:
                break
        out.append(p)
        n += 1
    return out


def hull(object P, double merge_tol):
    """Vertices of the convex hull of points P counter-clockwise, a list of tuples, or None
    when fewer than three remain: ``_hull`` (its ``MERGE_TOL`` given as ``merge_tol``)."""
    cdef list pts = sorted(map(tuple, P))
    cdef Py_ssize_t n = len(pts), j
    cdef double size, v, eps_area
    if n == 0:  # (Python's twin: an IndexError)
        raise IndexError("hull: no points")
    # max(|x_first|, |x_last|, max(|y| over the points)), with Python's max: a later value
    # replaces the current one only where it is larger
    cdef double cur = fabs(<double>(<tuple>pts[0])[1])
    for j in range(1, n):
        v = fabs(<double>(<tuple>pts[j])[1])
        if v > cur:
            cur = v
    size = fabs(<double>(<tuple>pts[0])[0])
    v = fabs(<double>(<tuple>pts[n - 1])[0])
    if v > size:
        size = v
    if cur > size:
        size = cur
    size = 1.0 + size
    eps_area = merge_tol * size * size
    cdef list lower = _chain(pts, eps_area)
    pts.reverse()
    cdef list out = lower[:-1] + _chain(pts, eps_area)[:-1]
    if len(out) < 3:
        return None
    return out


def along_speed(const double[:, ::1] table, object rows, const double[:, :] sd, int side):
    """One side of ``_AlongSpeed.__call__``: the limits at ṡ = ``sd`` (shape (R', M)) of the
    points ``rows`` (indices into the table's rows; None: all), from the table of
    ``_AlongSpeed.tables[side]`` (columns a, b, c, hold, C6, k, passive, speed; shape (R, 8)):
    ``passive - k f`` (side 0, tau_min) or ``k f + passive`` (side 1, tau_max) [N·m]."""
    cdef Py_ssize_t n_rows = table.shape[0], M = sd.shape[1], i, j, r
    cdef const Py_ssize_t[:] idx = None
    cdef bint clamp = False, lengthens = False
    cdef double a, b, c, hold, c6, k, p, sp, u, num, den
    if rows is not None:
        rows = np.asarray(rows)
        if rows.dtype.kind not in "iu":  # (a mask would select, not index, in the twin)
            raise TypeError(f"along_speed: row indices, not {rows.dtype} values")
        idx = rows.astype(np.intp, copy=False)
        for i in range(idx.shape[0]):
            if idx[i] < 0 or idx[i] >= n_rows:
                raise IndexError(f"along_speed: row {idx[i]} of a table of {n_rows}")
    cdef Py_ssize_t n = n_rows if rows is None else idx.shape[0]
    if sd.shape[0] != n:
        raise ValueError(f"along_speed: {sd.shape[0]} rows of sdot for {n} points")
    # the twin's tests over the points asked for: a clamp where some hold is finite, the
    # eccentric factor where some C6 is not 0
    for i in range(n):
        r = i if idx is None else idx[i]
        if isfinite(table[r, 3]):
            clamp = True
        if table[r, 4] != 0.0:
            lengthens = True
    out = np.empty((n, M))
    cdef double[:, ::1] o = out
    for i in range(n):
        r = i if idx is None else idx[i]
        a = table[r, 0]
        b = table[r, 1]
        c = table[r, 2]
        hold = table[r, 3]
        c6 = table[r, 4]
        k = table[r, 5]
        p = table[r, 6]
        sp = table[r, 7]
        for j in range(M):
            u = sp * sd[i, j]
            if clamp and not (u <= hold or isnan(u)):  # numpy's minimum(u, hold)
                u = hold
            num = b * u
            num = num + a
            den = c * u
            den = den + a
            if num > 0.0:
                num = num / den
            if not (num >= 0.0 or isnan(num)):  # numpy's maximum(num, 0.0)
                num = 0.0
            if lengthens:
                den = c6 * u
                den = den + 1.0
                num = num * den
            num = num * k
            o[i, j] = p - num if side == 0 else num + p
    return out
