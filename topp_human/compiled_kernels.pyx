# cython: language_level=3, boundscheck=False, wraparound=False, cdivision=True
"""The compiled kernels (:mod:`topp_human.kernels` chooses whether they run).

- the polygon queries of the passes, the hull, the rows' segments of the point polygons,
  the section points and the stage polygons' parts of :mod:`topp_human.solver.projection`
  (twins there: ``_x_range_python``, ``_slice_python``, ``_hull_python``, ``_ends_python``,
  ``_section_points_python``, ``_stage_parts_python``);
- the torque limits along ṡ of :mod:`topp_human.constraints.torque` (twin:
  ``_AlongSpeed._call_python``).

Each does the floating-point operations of its twin in the same order on the same IEEE
doubles, so the answers are the same bit for bit (``tests/test_kernels.py``; the segments'
ends up to the sign of a zero, see ``_segment``); the twins are the
oracle and the fallback where this module is not built. Python's ``min``/``max`` of two floats
and numpy's ``minimum``/``maximum`` are written out as the comparisons they make (Python's
``max(a, b)`` is ``b`` only where ``b > a``; numpy's ``maximum(a, b)`` is ``a`` where
``a >= b`` or ``a`` is NaN), and the build turns off the contraction of ``a * b + c`` into a
fused multiply-add (``-ffp-contract=off``), which would round once instead of twice.
"""

from libc.math cimport INFINITY, NAN, fabs, isfinite, isnan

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


cdef inline double _merge_area(double x_first, double x_last, double y_big,
                               double merge_tol) noexcept:
    """The hull's area tolerance ``merge_tol size²``, ``size = 1 + max(|x_first|, |x_last|,
    y_big)`` (y_big the largest |y|) with Python's ``max``: a later value replaces the current
    one only where it is larger."""
    cdef double size = fabs(x_first), v = fabs(x_last)
    if v > size:
        size = v
    if y_big > size:
        size = y_big
    size = 1.0 + size
    return merge_tol * size * size


def hull(object P, double merge_tol):
    """Vertices of the convex hull of points P counter-clockwise, a list of tuples, or None
    when fewer than three remain: ``_hull`` (its ``MERGE_TOL`` given as ``merge_tol``)."""
    cdef list pts = sorted(map(tuple, P))
    cdef Py_ssize_t n = len(pts), j
    cdef double v, eps_area
    if n == 0:  # (Python's twin: an IndexError)
        raise IndexError("hull: no points")
    # max(|x_first|, |x_last|, max(|y| over the points)), with Python's max: a later value
    # replaces the current one only where it is larger
    cdef double cur = fabs(<double>(<tuple>pts[0])[1])
    for j in range(1, n):
        v = fabs(<double>(<tuple>pts[j])[1])
        if v > cur:
            cur = v
    eps_area = _merge_area(<double>(<tuple>pts[0])[0], <double>(<tuple>pts[n - 1])[0], cur,
                           merge_tol)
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


cdef inline void _segment(const double[:, :] A, const double[:, :] C, const double[:, :] B,
                          Py_ssize_t e, Py_ssize_t i, double tol, double parallel_tol,
                          double* t_hi, double* t_lo, bint* par) noexcept:
    """Row i's line of polygon e cut by the polygon's other rows: ``projection._line_segments``
    at (e, i), its operations in its order (``coef = A_i C_j - C_i A_j``,
    ``rhs = B_j - B_i (A_i A_j + C_i C_j)``, ``q = rhs / coef``) without its (E, r, r)
    temporaries. The reductions over j are numpy's ``min``, ``max`` and ``any``: a NaN among
    the values gives NaN (here the first one met); where the extreme is a zero that occurs with
    both signs, numpy's answer depends on its SIMD lanes (on the machine), this one's on the
    order of j, so the two can differ there in the sign of that zero (or a NaN's payload)
    only, as numpy on two machines can (``tests/test_kernels.py``)."""
    cdef Py_ssize_t r = A.shape[1], j
    cdef double ai = A[e, i], ci = C[e, i], bi = B[e, i]
    cdef double bound = (-tol) * (1.0 + fabs(bi))
    cdef double aj, cj, coef, dot, rhs, q
    cdef double mn = INFINITY, mx = -INFINITY, nan_hi = NAN, nan_lo = NAN
    cdef bint up, dn, mn_nan = False, mx_nan = False, parallel = False
    for j in range(r):
        aj = A[e, j]
        cj = C[e, j]
        coef = ai * cj
        coef = coef - ci * aj
        dot = ai * aj
        dot = dot + ci * cj
        rhs = B[e, j] - bi * dot
        up = coef > parallel_tol
        dn = coef < -parallel_tol
        if up or dn:
            q = rhs / coef
            if up:
                if isnan(q):
                    if not mn_nan:
                        mn_nan, nan_hi = True, q
                elif q < mn:
                    mn = q
            else:
                if isnan(q):
                    if not mx_nan:
                        mx_nan, nan_lo = True, q
                elif q > mx:
                    mx = q
        elif rhs < bound:
            parallel = True
    t_hi[0] = nan_hi if mn_nan else mn  # (numpy's min and max propagate a NaN)
    t_lo[0] = nan_lo if mx_nan else mx
    par[0] = parallel


def segment_ends(const double[:, :] A, const double[:, :] C, const double[:, :] B,
                 object zero_rows, double tol, double parallel_tol, bint vertices=True):
    """Which rows' lines meet the polygon, and the far end of each one's segment:
    ``projection._ends_python`` (its twin), ``(line, ends)``, shapes (E, r) of bool and
    (E, r, 2), for unit rows A, C, B of shape (E, r) and ``zero_rows`` (E, r) of bool, the
    rows that are no constraint. Each row's segment as ``_segment``; then the
    twin's operations element by element: a line meets the polygon where its row is not zero,
    no parallel row excludes it and ``t_lo <= t_hi + tol (1 + |t_lo| + |t_hi|)``; its far end
    is at ``t = t_hi`` (``(t_lo + t_hi) / 2`` where they cross by rounding), 0 off the
    polygon: ``(B A - t C, B C + t A)``. Without ``vertices``, ``ends`` is None."""
    cdef Py_ssize_t E = A.shape[0], r = A.shape[1], e, i
    cdef const unsigned char[:, :] zero = np.asarray(zero_rows, dtype=np.bool_).view(np.uint8)
    if (C.shape[0] != E or C.shape[1] != r or B.shape[0] != E or B.shape[1] != r
            or zero.shape[0] != E or zero.shape[1] != r):
        raise ValueError("segment_ends: A, C, B and zero of different shapes")
    line_arr = np.zeros((E, r), dtype=np.bool_)
    cdef unsigned char[:, ::1] line = line_arr.view(np.uint8)
    ends_arr = np.empty((E, r, 2)) if vertices else None
    cdef double[:, :, ::1] ends
    if vertices:
        ends = ends_arr
    cdef double hi, lo, t, tt, a, c, b
    cdef bint par, on
    for e in range(E):
        for i in range(r):
            _segment(A, C, B, e, i, tol, parallel_tol, &hi, &lo, &par)
            on = (not zero[e, i]) and (not par)
            on = on and lo <= hi + tol * (1.0 + fabs(lo) + fabs(hi))
            line[e, i] = on
            if vertices:
                t = 0.5 * (lo + hi) if lo > hi else hi
                tt = t if on else 0.0
                a = A[e, i]
                c = C[e, i]
                b = B[e, i]
                ends[e, i, 0] = b * a - tt * c
                ends[e, i, 1] = b * c + tt * a
    return line_arr, ends_arr


cdef Py_ssize_t _section_pass(const double[:, :, :] Vq, const double[:, :, :] Wq,
                              const double[:, ::1] psi_v, const double[:, ::1] psi_w,
                              Py_ssize_t k, bint first, Py_ssize_t[::1] ks, double[:, ::1] pts,
                              Py_ssize_t n) noexcept:
    """One of ``_section_points``' two passes on stage k (the vertices of Vq[k] against the
    edges of Wq[k]), its points appended from ``n`` on in numpy's ``nonzero`` order (vertex,
    edge); returns the next ``n``."""
    cdef Py_ssize_t nv = Vq.shape[1], nw = Wq.shape[1], iv, iw, nx
    cdef double f1, f2, den, t, w0x, w0y, wx, wy, vx, vy
    for iv in range(nv):
        vx = Vq[k, iv, 0]
        vy = Vq[k, iv, 1]
        if iv > 0 and vx == Vq[k, iv - 1, 0] and vy == Vq[k, iv - 1, 1]:
            continue  # a repeat of the vertex before (the padding): the same points again
        for iw in range(nw):
            nx = iw + 1 if iw + 1 < nw else 0
            f1 = psi_w[k, iw] - psi_v[k, iv]
            f2 = psi_w[k, nx] - psi_v[k, iv]
            den = f1 - f2
            if not (((f1 <= 0.0 and f2 >= 0.0) or (f1 >= 0.0 and f2 <= 0.0)) and den != 0.0):
                continue
            t = f1 / den
            w0x = Wq[k, iw, 0]
            w0y = Wq[k, iw, 1]
            wx = w0x + t * (Wq[k, nx, 0] - w0x)
            wy = w0y + t * (Wq[k, nx, 1] - w0y)
            ks[n] = k
            if first:  # p = v, q = w
                pts[n, 0] = 0.5 * (vx + wx)
                pts[n, 1] = vy
            else:  # p = w, q = v
                pts[n, 0] = 0.5 * (wx + vx)
                pts[n, 1] = wy
            n += 1
    return n


def section_points(const double[:, :, :] Qs, const double[:, :, :] Qe, const double[::1] delta):
    """The section points of many stages: ``projection._section_points`` (its twin),
    ``(stage, points)``, shapes (n,) and (n, 2), the same floating-point operations in the
    same order and the points in the same order: the twin's stable sort by stage of its two
    passes, that is stage by stage, the start polygon's vertices against the end's edges, then
    the end's vertices against the start's edges, each in numpy's ``nonzero`` order."""
    cdef Py_ssize_t S = Qs.shape[0], V = Qs.shape[1], k, j, n = 0
    if Qe.shape[0] != S or Qe.shape[1] != V or Qs.shape[2] != 2 or Qe.shape[2] != 2:
        raise ValueError("section_points: Qs and Qe of different shapes, or not (S, V, 2)")
    if delta.shape[0] != S:
        raise ValueError("section_points: one delta per stage")
    psi_s_arr = np.empty((S, V))
    psi_e_arr = np.empty((S, V))
    cdef double[:, ::1] psi_s = psi_s_arr, psi_e = psi_e_arr
    cdef double dl
    for k in range(S):
        dl = delta[k]
        for j in range(V):
            psi_s[k, j] = Qs[k, j, 1] + dl * Qs[k, j, 0]
            psi_e[k, j] = Qe[k, j, 1] - dl * Qe[k, j, 0]
    cdef Py_ssize_t cap = 2 * S * V * V  # (each pass: at most V x V points a stage)
    stage_arr = np.empty(cap, dtype=np.intp)
    points_arr = np.empty((cap, 2))
    cdef Py_ssize_t[::1] st = stage_arr
    cdef double[:, ::1] pt = points_arr
    for k in range(S):
        n = _section_pass(Qs, Qe, psi_s, psi_e, k, True, st, pt, n)
        n = _section_pass(Qe, Qs, psi_e, psi_s, k, False, st, pt, n)
    return stage_arr[:n].copy(), points_arr[:n].copy()


cdef inline bint _before(const double[:, ::1] p, Py_ssize_t i, Py_ssize_t j) noexcept:
    """Python's ``tuple(p[i]) < tuple(p[j])`` for points without a NaN: the first coordinate
    decides unless the two are equal (-0.0 == 0.0), then the second."""
    if p[i, 0] != p[j, 0]:
        return p[i, 0] < p[j, 0]
    return p[i, 1] < p[j, 1]


cdef void _merge_sort(const double[:, ::1] p, Py_ssize_t* idx, Py_ssize_t* tmp,
                      Py_ssize_t n) noexcept:
    """Sort the indices ``idx[:n]`` of points ``p`` by ``_before``, stably (bottom-up merges):
    equal points keep their order, so the permutation is ``sorted``'s (any stable sort gives
    the same one under the same order)."""
    cdef Py_ssize_t width = 1, lo, mid, hi, i, j, k
    cdef Py_ssize_t* src = idx
    cdef Py_ssize_t* dst = tmp
    cdef Py_ssize_t* swap
    while width < n:
        lo = 0
        while lo < n:
            mid = min(lo + width, n)
            hi = min(lo + 2 * width, n)
            i, j, k = lo, mid, lo
            while i < mid and j < hi:
                if _before(p, src[j], src[i]):  # strictly before: ties take the left run's
                    dst[k] = src[j]
                    j += 1
                else:
                    dst[k] = src[i]
                    i += 1
                k += 1
            while i < mid:
                dst[k] = src[i]
                i += 1
                k += 1
            while j < hi:
                dst[k] = src[j]
                j += 1
                k += 1
            lo = hi
        swap = src
        src = dst
        dst = swap
        width *= 2
    if src != idx:
        for i in range(n):
            idx[i] = src[i]


cdef Py_ssize_t _chain_idx(const double[:, ::1] p, Py_ssize_t* pts, Py_ssize_t n,
                           Py_ssize_t* out, double eps_area) noexcept:
    """``_chain`` on point indices (``pts[:n]``, sorted): the indices kept, in ``out``;
    returns how many."""
    cdef Py_ssize_t m = 0, j
    cdef double ox, oy, qx, qy, px, py
    for j in range(n):
        px = p[pts[j], 0]
        py = p[pts[j], 1]
        while m >= 2:
            ox = p[out[m - 2], 0]
            oy = p[out[m - 2], 1]
            qx = p[out[m - 1], 0]
            qy = p[out[m - 1], 1]
            if (qx - ox) * (py - oy) - (qy - oy) * (px - ox) <= eps_area:
                m -= 1
            else:
                break
        out[m] = pts[j]
        m += 1
    return m


cdef tuple _distinct(const double[:, :, :] Q, Py_ssize_t s):
    """Polygon s of padded polygons Q (shape (S, V, 2)) without the vertices equal to the one
    before them: ``(tuple of first coordinates, tuple of second)``."""
    cdef list xs = [Q[s, 0, 0]], ys = [Q[s, 0, 1]]
    cdef Py_ssize_t v
    for v in range(1, Q.shape[1]):
        if Q[s, v, 0] != Q[s, v - 1, 0] or Q[s, v, 1] != Q[s, v - 1, 1]:
            xs.append(Q[s, v, 0])
            ys.append(Q[s, v, 1])
    return (tuple(xs), tuple(ys))


def stage_parts(const double[:, ::1] pts, const Py_ssize_t[::1] bounds,
                const double[:, :, :] Qs, const double[:, :, :] Qe, double merge_tol):
    """Each stage's ``(u, x, start, end)`` of a ``StagePolygon`` (None where its hull has no
    area or it has no points): ``projection._stage_parts_python`` (its twin). Stage j's
    section points are ``pts[bounds[j]:bounds[j + 1]]``; its hull is ``hull``'s (the points
    sorted as Python sorts their tuples, then the two monotone chains), its end polygons
    those of ``Qs[j]``, ``Qe[j]`` without repeated vertices. A stage with a NaN among its
    points is passed to ``hull`` itself (Python's sort of NaNs is its own)."""
    cdef Py_ssize_t S = bounds.shape[0] - 1, j, a, b, n, i, nl, nu, m
    cdef double v, cur, eps_area
    cdef bint has_nan
    if Qs.shape[0] < S or Qe.shape[0] < S:
        raise ValueError("stage_parts: fewer end polygons than stages")
    cdef list out = []
    cdef Py_ssize_t cap = pts.shape[0] + 1
    idx_arr = np.empty(4 * cap, dtype=np.intp)
    cdef Py_ssize_t[::1] buf = idx_arr
    cdef Py_ssize_t* idx = &buf[0]
    cdef Py_ssize_t* tmp = idx + cap
    cdef Py_ssize_t* lower = tmp + cap
    cdef Py_ssize_t* upper = lower + cap
    for j in range(S):
        a = bounds[j]
        b = bounds[j + 1]
        if b <= a:
            out.append(None)
            continue
        if a < 0 or b > pts.shape[0]:
            raise IndexError(f"stage_parts: points {a}:{b} of {pts.shape[0]}")
        n = b - a
        has_nan = False
        for i in range(n):
            idx[i] = a + i
            if isnan(pts[a + i, 0]) or isnan(pts[a + i, 1]):
                has_nan = True
        if has_nan:
            P = hull(np.asarray(pts[a:b]).tolist(), merge_tol)
            if P is None:
                out.append(None)
            else:
                pu, px = zip(*P)
                out.append((pu, px, _distinct(Qs, j), _distinct(Qe, j)))
            continue
        _merge_sort(pts, idx, tmp, n)
        # size = 1 + max(|x_first|, |x_last|, max |y|), with Python's max
        cur = fabs(pts[idx[0], 1])
        for i in range(1, n):
            v = fabs(pts[idx[i], 1])
            if v > cur:
                cur = v
        eps_area = _merge_area(pts[idx[0], 0], pts[idx[n - 1], 0], cur, merge_tol)
        nl = _chain_idx(pts, idx, n, lower, eps_area)
        for i in range(n // 2):  # pts.reverse()
            m = idx[i]
            idx[i] = idx[n - 1 - i]
            idx[n - 1 - i] = m
        nu = _chain_idx(pts, idx, n, upper, eps_area)
        if (nl - 1) + (nu - 1) < 3:
            out.append(None)
            continue
        us = []
        xs = []
        for i in range(nl - 1):
            us.append(pts[lower[i], 0])
            xs.append(pts[lower[i], 1])
        for i in range(nu - 1):
            us.append(pts[upper[i], 0])
            xs.append(pts[upper[i], 1])
        out.append((tuple(us), tuple(xs), _distinct(Qs, j), _distinct(Qe, j)))
    return out
