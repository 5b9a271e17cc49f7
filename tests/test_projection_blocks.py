"""The point polygons computed by blocks of polygons against the whole computation at once.

Oracle: :func:`~topp_human.solver.projection.point_polygons` with one block (the
computation before the blocks, the same operations), bit for bit: every polygon's segments
are its own, so cutting the polygons into blocks may not change a single number. The polygons
themselves are checked against HiGHS in ``tests/test_projection.py``.
"""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from topp_human.solver import projection


def _rows(seed, E, r):
    """E random row sets of r rows around the origin: bounded polygons, some empty, with
    repeated, parallel and zero rows among them."""
    rng = np.random.default_rng(seed)
    ang = rng.uniform(0.0, 2 * np.pi, (E, r))
    a, c = np.cos(ang) * rng.uniform(0.5, 2.0, (E, r)), np.sin(ang) * rng.uniform(0.5, 2.0, (E, r))
    b = rng.uniform(-0.2, 1.0, (E, r))
    if r > 3:
        a[:, 1], c[:, 1], b[:, 1] = a[:, 0], c[:, 0], b[:, 0]  # a repeated row
        a[:, 2], c[:, 2], b[:, 2] = -a[:, 0], -c[:, 0], rng.uniform(-1.0, 1.0, E)  # parallel
        a[::3, 3], c[::3, 3] = 0.0, 0.0  # zero rows, b >= 0 or not
    return a, c, b


@settings(max_examples=40, deadline=None)
@given(st.integers(0, 2**31 - 1), st.integers(1, 60), st.integers(3, 30), st.integers(1, 5000))
def test_point_polygons_by_blocks_equal_one_piece(seed, E, r, block):
    """Any block size (one polygon at a time, uneven ends, one block) gives the vertices, the
    flags and the edges of the computation in one piece, bit for bit; the subset path too."""
    a, c, b = _rows(seed, E, r)
    old = projection.POLY_BLOCK
    try:
        projection.POLY_BLOCK = 10**12
        whole = projection._point_polygons(a, c, b, projection.POLY_TOL)
        whole_sub = projection.point_polygons(a, c, b)
        projection.POLY_BLOCK = block
        parts = projection._point_polygons(a, c, b, projection.POLY_TOL)
        parts_sub = projection.point_polygons(a, c, b)
    finally:
        projection.POLY_BLOCK = old
    for x, y in zip(parts, whole, strict=True):
        assert x.shape == y.shape and np.array_equal(x, y)
    for x, y in zip(parts_sub, whole_sub, strict=True):
        assert x.shape == y.shape and np.array_equal(x, y)


@pytest.mark.parametrize("E", [1, 700])
def test_point_polygons_by_default_blocks_equal_one_piece(E):
    """The default block on many polygons (700 of 38 + 4 rows: 19 blocks) and on one."""
    a, c, b = _rows(3, E, 38)
    got = projection._point_polygons(a, c, b, projection.POLY_TOL)
    old = projection.POLY_BLOCK
    try:
        projection.POLY_BLOCK = 10**12
        want = projection._point_polygons(a, c, b, projection.POLY_TOL)
    finally:
        projection.POLY_BLOCK = old
    for x, y in zip(got, want, strict=True):
        assert x.shape == y.shape and np.array_equal(x, y)


@settings(max_examples=60, deadline=None)
@given(st.integers(0, 2**31 - 1), st.integers(1, 12), st.integers(1, 9))
def test_distinct_vertices_equal_the_vertex_by_vertex_selection(seed, S, V):
    """_distinct_vertices gives, polygon by polygon, the vertices that differ from the one
    before them, as the selection vertex by vertex over the padded arrays did (repeats in
    the middle, padding at the end, a polygon of one vertex repeated)."""
    rng = np.random.default_rng(seed)
    Q = rng.integers(0, 3, (S, V, 2)).astype(float) / 3.0  # few values: many repeats
    Q[:, V // 2 :] = Q[:, V // 2 - 1 : V // 2] if V > 1 else Q[:, :1]  # padding
    flat, at = projection._distinct_vertices(Q)
    first = projection._first_of_repeats(Q).tolist()
    for j in range(S):
        want = [v for v, new in zip(Q[j].tolist(), first[j], strict=True) if new]
        assert flat[at[j] : at[j + 1]] == want
    assert at[-1] == len(flat)
