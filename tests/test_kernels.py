"""The compiled kernels (``topp_human/compiled_kernels.pyx``) against their pure-Python twins, bit
for bit.

Oracles:

- the twins (``projection._x_range_python``, ``_slice_python``, ``_hull_python``,
  ``_ends_python``, ``_section_points_python``, ``_stage_parts_python``;
  ``torque._AlongSpeed._call_python``), the
  code that ran before the kernels were compiled: every answer of a kernel must be the same
  floats (compared by their bytes, so even the sign of a zero counts), the same None, the same
  error; the one exception is the rows' segments, whose ends are numpy's ``min`` and ``max``
  over a row: where the extreme is a zero met with both signs (or a NaN), numpy's choice
  depends on its SIMD lanes, so there the sign of that zero (the NaN's payload) may differ,
  and with it the sign of a zero coordinate of a polygon's vertex;
- whole solves run in a fresh process with ``TOPP_HUMAN_KERNELS=python`` (the twins alone)
  against the same solves here (the compiled kernels): speeds, step times, every re-check
  figure, the torques, contact forces and profiles, the same bytes.

The inputs are chosen where the two could part: levels exactly at a vertex and one ulp either
side of it (the crossing tests' strict inequalities), horizontal edges and repeated vertices
(points on a small integer grid), collinear points, slacks of 0 and of the passes' size, and
tiny clouds far from the origin (the hull's merge tolerance); for the torque limits, the
tables of a real solve and random ones with every branch of the velocity factor (clamped or
not, lengthening or not, a numerator at or below 0), at ṡ = 0 and on the inner lines' samples.
"""

from __future__ import annotations

import json
import math
import os
import struct
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

import topp_human as th
from topp_human import kernels as choice
from topp_human.constraints import torque
from topp_human.errors import ConfigError
from topp_human.solver import projection

ROOT = Path(__file__).resolve().parents[1]

kernels = pytest.importorskip(
    "topp_human.compiled_kernels",
    reason="the compiled kernels are not built (test_kernels_are_built says why)",
)


def _bits(v):
    """A value's exact bits: floats by their bytes (so -0.0 != 0.0), sequences element by
    element, None as itself."""
    if v is None:
        return None
    if isinstance(v, float):
        return struct.pack("<d", v)
    return tuple(_bits(x) for x in v)


def test_kernels_are_built():
    """The tree under test runs the compiled kernels: the README's install (``pip install -e
    ".[dev]"``) builds them in place. Skipped only where the twins are asked for."""
    if os.environ.get("TOPP_HUMAN_KERNELS") == "python":
        pytest.skip("TOPP_HUMAN_KERNELS=python: the pure-Python twins are under test")
    assert choice.KERNELS == "compiled", (
        "the compiled kernels are not built in this tree: install it as the README says "
        '(pip install -e ".[dev]", with a C compiler)'
    )
    assert projection._x_range is kernels.x_range
    assert projection._slice is kernels.slice_range
    assert projection._ends.func is kernels.segment_ends
    assert projection._section_points is kernels.section_points
    assert projection._stage_parts.func is kernels.stage_parts
    assert torque._KERNELS is choice.compiled()
    assert torque._KERNELS.along_speed is kernels.along_speed


def _points(rng, n, kind):
    if kind == "normal":
        return rng.normal(0.0, 3.0, (n, 2))
    if kind == "grid":  # horizontal and vertical edges, repeats, collinear points
        return rng.integers(-2, 3, (n, 2)).astype(float) / 2.0
    if kind == "line":
        t = rng.normal(0.0, 1.0, n)
        return np.stack([t, 2.0 * t + 1.0], axis=1)
    if kind == "repeats":
        return rng.normal(0.0, 1.0, (3, 2))[rng.integers(0, 3, n)]
    return 1e3 + rng.normal(0.0, 1e-9, (n, 2))  # "tiny": the merge tolerance decides


KINDS = ["normal", "grid", "line", "repeats", "tiny"]


@settings(max_examples=300, deadline=None)
@given(seed=st.integers(0, 2**31 - 1), n=st.integers(1, 30), kind=st.sampled_from(KINDS))
def test_hull_is_its_twin(seed, n, kind):
    """The same list of the same tuples (or None) on every kind of cloud."""
    pl = _points(np.random.default_rng(seed), n, kind).tolist()
    got = kernels.hull(pl, projection.MERGE_TOL)
    want = projection._hull_python(pl)
    assert _bits(got) == _bits(want)


def test_hull_of_no_points_raises_as_its_twin():
    with pytest.raises(IndexError):
        projection._hull_python([])
    with pytest.raises(IndexError):
        kernels.hull([], projection.MERGE_TOL)


def _levels(rng, values, m):
    """Levels at the values themselves, one ulp either side, and random ones across and
    beyond their range."""
    values = np.asarray(values, dtype=float)
    lo, hi = float(values.min()), float(values.max())
    pick = values[rng.integers(0, values.size, m)]
    out = list(pick) + list(np.nextafter(pick, np.inf)) + list(np.nextafter(pick, -np.inf))
    out += list(rng.uniform(lo - 0.2 * (hi - lo) - 1e-3, hi + 0.2 * (hi - lo) + 1e-3, m))
    return [float(v) for v in out]


def _polygon(seed, n, kind):
    """A convex polygon counter-clockwise (the twin hull of n points), as (u, x) tuples; with
    ``kind`` "grid", a polygon with repeated and level vertices padded in (the passes' padded
    polygons repeat a vertex)."""
    rng = np.random.default_rng(seed)
    hull = projection._hull_python(_points(rng, n, kind).tolist())
    if hull is None:
        return None, rng
    if kind == "grid" and len(hull) > 3:
        j = int(rng.integers(0, len(hull)))
        hull = hull[: j + 1] + [hull[j]] + hull[j + 1 :]
    u, x = zip(*hull, strict=True)
    return (u, x), rng


@settings(max_examples=300, deadline=None)
@given(
    seed=st.integers(0, 2**31 - 1),
    n=st.integers(3, 16),
    kind=st.sampled_from(["normal", "grid", "tiny"]),
    delta=st.sampled_from([0.0, 0.005, 0.02, 0.5]),
)
def test_x_range_is_its_twin(seed, n, kind, delta):
    """Bands whose ends sit at a vertex's next state, an ulp off it, or anywhere: the same
    (min, max) or None."""
    poly, rng = _polygon(seed, n, kind)
    if poly is None:
        return
    u, x = poly
    two_d = 2.0 * delta
    w = [xi + two_d * ui for ui, xi in zip(u, x, strict=True)]
    levels = _levels(rng, w, 6)
    for _ in range(12):
        a, b = sorted(rng.choice(levels, 2))
        got = kernels.x_range(u, x, two_d, float(a), float(b))
        want = projection._x_range_python(u, x, two_d, float(a), float(b))
        assert _bits(got) == _bits(want), (u, x, two_d, a, b)


@settings(max_examples=300, deadline=None)
@given(
    seed=st.integers(0, 2**31 - 1),
    n=st.integers(3, 16),
    kind=st.sampled_from(["normal", "grid", "tiny"]),
    slack=st.sampled_from([0.0, 1e-9, 0.25]),
)
def test_slice_is_its_twin(seed, n, kind, slack):
    """Lines through a vertex, an ulp off it, or anywhere, with and without slack: the same
    (min, max) or None, and the polygon as lists as well as tuples."""
    poly, rng = _polygon(seed, n, kind)
    if poly is None:
        return
    px, py = poly
    for level in _levels(rng, py, 6):
        want = projection._slice_python(px, py, level, slack)
        assert _bits(kernels.slice_range(px, py, level, slack)) == _bits(want)
        assert _bits(kernels.slice_range(list(px), list(py), level, slack)) == _bits(want)


def test_the_passes_queries_on_a_solve_are_the_twins(monkeypatch):
    """Every stage polygon of the default solve (both kinds of single support, every stage
    set of its climb and check), asked what the passes ask it: x over bands at and around
    its own vertices' next states, u at and around its vertices' x, and d through its end
    polygons: the same answers from the kernels and the twins."""
    from topp_human.solver import passes

    made = []
    original = passes.stage_polygons

    def recording(*args, **kwargs):
        out = original(*args, **kwargs)
        made.extend(p for p in out if p is not None)
        return out

    monkeypatch.setattr(passes, "stage_polygons", recording)
    th.solve()
    assert len(made) > 500
    rng = np.random.default_rng(3)
    asked = 0
    for poly in made[:: max(1, len(made) // 400)]:
        two_d = 2.0 * poly.delta
        w = [xi + two_d * ui for ui, xi in zip(poly.u, poly.x, strict=True)]
        for a in _levels(rng, w, 2):
            b = float(rng.choice(_levels(rng, w, 1)))
            lo, hi = min(a, b), max(a, b)
            got = kernels.x_range(poly.u, poly.x, two_d, lo, hi)
            assert _bits(got) == _bits(projection._x_range_python(poly.u, poly.x, two_d, lo, hi))
            asked += 1
        for px, py in (poly.start, poly.end, (poly.u, poly.x)):
            for level in _levels(rng, py, 2):
                slack = projection.POLY_TOL * (1.0 + abs(level))
                got = kernels.slice_range(px, py, level, slack)
                assert _bits(got) == _bits(projection._slice_python(px, py, level, slack))
                asked += 1
    assert asked > 10000


def _unit_rows(rng, E, r, kind):
    """Rows A, C, B of E polygons of r rows each, (A, C) unit normals, as the polygons'
    segments take them (views with a stride, as ``_point_polygons`` passes them): "normal"
    random ones; "grid" normals and right-hand sides on a small grid (parallel, opposite and
    repeated rows, right-hand sides of 0, so ties and zeros of both signs); "special" a grid
    with infinite and NaN right-hand sides mixed in."""
    if kind == "normal":
        R = rng.normal(0.0, 1.0, (E, r, 3))
    else:
        R = rng.integers(-2, 3, (E, r, 3)).astype(float)
        R[..., 2] *= rng.choice([1.0, -1.0], (E, r))  # zeros of both signs among the b
    n = np.hypot(R[..., 0], R[..., 1])
    n = np.where(n == 0.0, 1.0, n)
    R[..., 0] /= n
    R[..., 1] /= n
    if kind == "special":
        R[..., 2] = np.where(
            rng.random((E, r)) < 0.1, rng.choice([np.inf, -np.inf, np.nan], (E, r)), R[..., 2]
        )
    return R[..., 0], R[..., 1], R[..., 2]


def _same_but_zero_signs(got, want):
    """The same float64 arrays bit for bit, except that where both hold a zero its sign may
    differ, and where both hold a NaN its payload: numpy's ``min`` and ``max`` over a row
    return, among equal zeros of both signs (or among NaNs), the one its SIMD lanes meet
    first, which depends on the machine's vector width; the kernel, the first in the row's
    order."""
    assert got.shape == want.shape and got.dtype == want.dtype
    assert np.array_equal(np.isnan(got), np.isnan(want))
    same = ((got == 0.0) & (want == 0.0)) | np.isnan(got)
    g, w = np.where(same, 0.0, got), np.where(same, 0.0, want)
    assert g.tobytes() == w.tobytes()


@settings(max_examples=300, deadline=None)
@given(
    seed=st.integers(0, 2**31 - 1),
    E=st.integers(1, 8),
    r=st.integers(1, 24),
    kind=st.sampled_from(["normal", "grid", "special"]),
)
def test_segment_ends_are_their_twin(seed, E, r, kind):
    """Which lines meet the polygon, and each segment's far end: the same flags and the same
    ends (up to the sign of a zero, above), on random rows, on grid rows full of ties,
    parallel rows and zeros, and on rows with infinite and NaN right-hand sides; some rows
    marked as no constraint; with and without the ends."""
    rng = np.random.default_rng(seed)
    A, C, B = _unit_rows(rng, E, r, kind)
    zero = rng.random((E, r)) < 0.1
    for vertices in (True, False):
        with np.errstate(invalid="ignore"):  # (NaN and infinite right-hand sides)
            want = projection._ends_python(A, C, B, zero, projection.POLY_TOL, vertices)
        got = kernels.segment_ends(
            A, C, B, zero, projection.POLY_TOL, projection.PARALLEL_TOL, vertices
        )
        assert got[0].dtype == want[0].dtype and np.array_equal(got[0], want[0])
        if vertices:
            _same_but_zero_signs(got[1], want[1])
        else:
            assert got[1] is None and want[1] is None


@settings(max_examples=300, deadline=None)
@given(seed=st.integers(0, 2**31 - 1), E=st.integers(1, 6), r=st.integers(3, 14))
def test_point_polygons_are_the_same_with_either_ends(seed, E, r):
    """The polygons of grid rows (half-integer coefficients, zeros of both signs) from the
    kernel's segments and from the twin's: the same vertices, flags and edges, bit for bit but
    for the sign of a zero coordinate (a segment's zero end, above, reaches a vertex where the
    row's ``b a`` is a zero too), which numpy alone leaves to the machine as well."""
    rng = np.random.default_rng(seed)
    a, c, b = (np.round(rng.normal(0.0, 2.0, (E, r))) / 2.0 for _ in range(3))
    b = np.abs(b) * rng.choice([1.0, -1.0], (E, r), p=[0.9, 0.1])
    tol = projection.POLY_TOL
    compiled = projection._ends
    try:
        projection._ends = projection._ends_python
        want = projection._point_polygons(a, c, b, tol)
    finally:
        projection._ends = compiled
    got = projection._point_polygons(a, c, b, tol)
    _same_but_zero_signs(got[0], want[0])
    for g, w in zip(got[1:], want[1:], strict=True):
        assert g.dtype == w.dtype and np.array_equal(g, w)


@settings(max_examples=300, deadline=None)
@given(
    seed=st.integers(0, 2**31 - 1),
    S=st.integers(1, 10),
    n=st.integers(3, 12),
    kind=st.sampled_from(["normal", "grid", "tiny"]),
    delta=st.sampled_from([0.0, 0.005, 0.5]),
)
def test_section_points_are_their_twin(seed, S, n, kind, delta):
    """The stages and points of padded end polygons (the padding repeats a vertex; "grid"
    polygons have level edges, so sections at a vertex exactly and zero denominators): the
    same bytes, in the same order."""
    rng = np.random.default_rng(seed)
    polys = []
    for _ in range(20 * S):
        hull = projection._hull_python(_points(rng, n, kind).tolist())
        if hull is not None:
            polys.append(np.asarray(hull))
        if len(polys) == 2 * S:
            break
    if len(polys) < 2 * S:
        return  # (clouds without an area: nothing to cut)
    Q = projection._padded(polys, max(p.shape[0] for p in polys))
    dl = np.full(S, delta) * rng.uniform(0.5, 1.5, S)
    got = kernels.section_points(Q[:S], Q[S:], dl)
    want = projection._section_points_python(Q[:S], Q[S:], dl)
    for g, w in zip(got, want, strict=True):
        assert g.dtype == w.dtype and g.shape == w.shape and g.tobytes() == w.tobytes()


def test_polygons_of_a_solve_are_the_twins(monkeypatch):
    """Every point polygon's rows and every pair of end polygons the default solve projects
    (all its stage sets): the kernels' lines and segment ends (up to the sign of a zero,
    above), and its section points, the twins' bytes."""
    rows, ends = [], []
    bound, section = projection._ends, projection._section_points

    def seg(A, C, B, zero, tol, vertices=True):
        rows.append((A.copy(), C.copy(), B.copy(), zero.copy(), tol, vertices))
        return bound(A, C, B, zero, tol, vertices=vertices)

    def sec(Qs, Qe, delta):
        ends.append((Qs.copy(), Qe.copy(), delta.copy()))
        return section(Qs, Qe, delta)

    monkeypatch.setattr(projection, "_ends", seg)
    monkeypatch.setattr(projection, "_section_points", sec)
    th.solve()
    monkeypatch.undo()
    assert len(rows) > 20 and len(ends) > 10
    assert any(not v for *_, v in rows)  # (the subsets' edges too)
    for A, C, B, zero, tol, vertices in rows:
        got = kernels.segment_ends(A, C, B, zero, tol, projection.PARALLEL_TOL, vertices)
        want = projection._ends_python(A, C, B, zero, tol, vertices)
        assert np.array_equal(got[0], want[0])
        if vertices:
            _same_but_zero_signs(got[1], want[1])
    for Qs, Qe, delta in ends:
        got = kernels.section_points(Qs, Qe, delta)
        want = projection._section_points_python(Qs, Qe, delta)
        for g, w in zip(got, want, strict=True):
            assert g.dtype == w.dtype and g.tobytes() == w.tobytes()


def _parts_twin(pts, bounds, Qs, Qe, merge_tol=projection.MERGE_TOL):
    """``projection._stage_parts_python`` with the pure-Python hull (the oracle all through),
    its merge tolerance ``merge_tol``."""
    compiled, tol = projection._hull, projection.MERGE_TOL
    try:
        projection._hull, projection.MERGE_TOL = projection._hull_python, merge_tol
        return projection._stage_parts_python(pts, bounds, Qs, Qe)
    finally:
        projection._hull, projection.MERGE_TOL = compiled, tol


@settings(max_examples=300, deadline=None)
@given(
    seed=st.integers(0, 2**31 - 1),
    S=st.integers(1, 8),
    n=st.integers(0, 40),
    kind=st.sampled_from([*KINDS, "signed zeros", "nan"]),
    merge_tol=st.sampled_from([projection.MERGE_TOL, 0.0]),
)
def test_stage_parts_are_their_twin(seed, S, n, kind, merge_tol):
    """Each stage's hull and end polygons from its section points: the same tuples of the same
    floats (or None), on every kind of cloud: repeated and collinear points, ties in the
    first coordinate, zeros of both signs (equal in Python's sort, so their input order
    decides), empty stages, and a stage with a NaN (which goes to ``hull`` itself); with the
    merge tolerance 0 too, where a collinear turn's area is exactly the tolerance."""
    rng = np.random.default_rng(seed)
    base = "grid" if kind in ("signed zeros", "nan") else kind
    pts = _points(rng, n, base) if n else np.zeros((0, 2))
    if kind == "signed zeros" and n:
        pts = pts * rng.choice([1.0, -1.0], pts.shape)  # -0.0 among the zeros
    if kind == "nan" and n:
        pts[rng.integers(0, n)] = [np.nan, 0.5]
    cuts = np.sort(rng.integers(0, n + 1, S - 1)) if S > 1 else np.zeros(0, dtype=int)
    bounds = np.concatenate([[0], cuts, [n]]).astype(np.intp)
    V = int(rng.integers(3, 7))
    Q = rng.integers(-2, 3, (2 * S, V, 2)).astype(float)
    Q[:, -1] = Q[:, -2]  # padding: a repeated last vertex
    got = kernels.stage_parts(np.ascontiguousarray(pts), bounds, Q[:S], Q[S:], merge_tol)
    assert _bits(got) == _bits(_parts_twin(pts, bounds, Q[:S], Q[S:], merge_tol))


def test_stage_parts_of_a_solve_are_their_twin(monkeypatch):
    """Every stage set the default solve projects (its climb's and its check's): each stage's
    vertices and end polygons, the same bytes from the kernel and the twin."""
    seen = []
    bound = projection._stage_parts

    def recording(pts, bounds, Qs, Qe):
        seen.append((pts.copy(), bounds.copy(), Qs.copy(), Qe.copy()))
        return bound(pts, bounds, Qs, Qe)

    monkeypatch.setattr(projection, "_stage_parts", recording)
    th.solve()
    monkeypatch.undo()
    assert len(seen) > 10
    stages = 0
    for pts, bounds, Qs, Qe in seen:
        got = kernels.stage_parts(pts, bounds, Qs, Qe, projection.MERGE_TOL)
        assert _bits(got) == _bits(_parts_twin(pts, bounds, Qs, Qe))
        stages += sum(p is not None for p in got)
    assert stages > 500


def test_polygon_kernels_refuse_mismatched_shapes():
    A = np.zeros((2, 3))
    with pytest.raises(ValueError, match="different shapes"):
        kernels.segment_ends(A, np.zeros((2, 4)), A, A > 0, 1e-9, 1e-12)
    with pytest.raises(ValueError, match="different shapes"):
        kernels.segment_ends(A, A, A, np.zeros((2, 2), dtype=bool), 1e-9, 1e-12)
    Q = np.zeros((2, 3, 2))
    with pytest.raises(ValueError, match="different shapes"):
        kernels.section_points(Q, np.zeros((2, 4, 2)), np.zeros(2))
    with pytest.raises(ValueError, match="one delta per stage"):
        kernels.section_points(Q, Q, np.zeros(3))
    bounds = np.array([0, 2, 5], dtype=np.intp)
    with pytest.raises(IndexError, match="points 2:5 of 4"):
        kernels.stage_parts(np.zeros((4, 2)), bounds, Q, Q, 1e-12)
    with pytest.raises(ValueError, match="fewer end polygons"):
        kernels.stage_parts(np.zeros((5, 2)), bounds, Q[:1], Q[:1], 1e-12)


def test_bad_kernel_choice_is_a_config_error(monkeypatch):
    built = choice._BUILT  # (whatever TOPP_HUMAN_KERNELS chose for this process)
    monkeypatch.setenv("TOPP_HUMAN_KERNELS", "fast")
    with pytest.raises(ConfigError, match=r"TOPP_HUMAN_KERNELS='fast'.*'compiled'.*'python'"):
        choice._choose(built, None)
    monkeypatch.setenv("TOPP_HUMAN_KERNELS", "python")
    assert choice._choose(built, None) is None
    monkeypatch.setenv("TOPP_HUMAN_KERNELS", "compiled")
    assert choice._choose(built, None) is built


def test_compiled_asked_for_but_not_built_is_a_config_error(monkeypatch):
    """``TOPP_HUMAN_KERNELS=compiled`` where the module cannot be imported: an error that
    says how to build it, not the twins in silence."""
    missing = ImportError("No module named 'topp_human.compiled_kernels'")
    monkeypatch.setenv("TOPP_HUMAN_KERNELS", "compiled")
    with pytest.raises(ConfigError, match=r"not built \(No module named.*pip install -e"):
        choice._choose(None, missing)
    monkeypatch.delenv("TOPP_HUMAN_KERNELS")
    assert choice._choose(None, missing) is None  # unset: the twins, logged


#: The solves compared across the two implementations: the default (both single supports
#: projected, the climb and its check), the flat rear toe, the isometric limits on 400 stages
#: and a woman (other limits, another path).
SOLVES = {
    "default": {},
    "flat rear toe": {"rear_toe": "flat"},
    "isometric, 400 stages": {"torque_limits": "isometric", "n_grid": 400,
                              "grid_tolerance": None},
    "woman": {"sex": "female"},
}  # fmt: skip

_DIGEST = r"""
import json, struct, sys
import numpy as np
import topp_human as th
from topp_human import kernels

def digest(r):
    arrays = [r.sdot, r.sddot, r.t, *r.torques.values(), *r.contact_forces.values()]
    return {
        "speed": r.average_speed.hex(),
        "step_time": r.step_time.hex(),
        "verify": {k: float(v).hex() for k, v in r.verify().items()},
        "verify8": {k: float(v).hex() for k, v in r.verify(8).items()},
        "arrays": [np.asarray(a, dtype=float).tobytes().hex() for a in arrays],
    }

out = {"kernels": kernels.KERNELS}
for name, kw in json.loads(sys.argv[1]).items():
    kw = dict(kw)
    sex = kw.pop("sex", None)
    subject = th.Subject(sex=sex) if sex else None
    out[name] = digest(th.solve(subject, **kw))
print(json.dumps(out))
"""


def _digests(kernel_choice):
    env = dict(os.environ, TOPP_HUMAN_KERNELS=kernel_choice)
    proc = subprocess.run(
        [sys.executable, "-c", _DIGEST, json.dumps(SOLVES)],
        cwd=ROOT, env=env, capture_output=True, text=True, timeout=600, check=False,
    )  # fmt: skip
    assert proc.returncode == 0, proc.stderr[-2000:]
    return json.loads(proc.stdout.strip().splitlines()[-1])


def test_whole_solves_are_the_same_with_either_implementation():
    """Four solves by the twins alone and by the compiled kernels, each in its own fresh
    process: every figure the same bytes."""
    python, compiled = _digests("python"), _digests("compiled")
    assert python.pop("kernels") == "python" and compiled.pop("kernels") == "compiled"
    for name in SOLVES:
        assert python[name] == compiled[name], name
    assert math.isfinite(float.fromhex(compiled["default"]["speed"]))


# ---- the torque limits along ṡ ------------------------------------------------------------


def _call_both(limits, sd, rows, which):
    got = limits(sd, rows, which)
    want = limits._call_python(sd, rows, which)
    for g, w in zip(got, want, strict=True):
        if w is None:
            assert g is None
        else:
            assert g.dtype == w.dtype and g.shape == w.shape
            assert g.tobytes() == w.tobytes()


def test_torque_limits_of_a_solve_are_their_twins(monkeypatch):
    """Every ``_AlongSpeed`` of the default solve's torque lines, called as the inner lines
    call it and on more: all points and subsets of them, one side and both, at ṡ = 0, on
    the windows' samples and on random ṡ up to the samples' cap (1e6)."""
    made = []
    original = torque._AlongSpeed.__init__

    def recording(self, *args, **kwargs):
        original(self, *args, **kwargs)
        made.append(self)

    monkeypatch.setattr(torque._AlongSpeed, "__init__", recording)
    th.solve()
    assert len(made) >= 3  # (one per phase of each setup of the torque lines)
    rng = np.random.default_rng(5)
    for limits in made:
        R = limits.tables[0].shape[0]
        for sd in (np.zeros((R, 3)), rng.uniform(0.0, 12.0, (R, 16)),
                   rng.uniform(0.0, 1e6, (R, 2)), np.full((R, 1), 3.7)):  # fmt: skip
            for which in (None, 0, 1):
                _call_both(limits, sd, None, which)
            rows = np.flatnonzero(rng.random(R) < 0.3)
            _call_both(limits, sd[rows], rows, None)
            _call_both(limits, sd[rows][:, ::-1], rows, 1)  # a strided ṡ


@settings(max_examples=200, deadline=None)
@given(seed=st.integers(0, 2**31 - 1), R=st.integers(1, 12), M=st.integers(1, 20))
def test_random_torque_tables_are_their_twins(seed, R, M):
    """Random tables with every branch: plateau speeds finite or infinite, C6 zero or not
    (a point that lengthens or not), numerators that go to or below zero (b < 0), speeds 0,
    and a selection of rows with repeats."""
    rng = np.random.default_rng(seed)

    class Par:  # the StackedParameters columns _AlongSpeed reads
        def __init__(self):
            C4 = rng.uniform(0.05, 1.0, (R, 1))
            self.C4 = C4
            self.C5 = C4 * rng.uniform(0.2, 6.0, (R, 1))  # C5 < 3 C4 too: b < 0
            self.hold = np.where(rng.random((R, 1)) < 0.5, rng.uniform(0.5, 20.0, (R, 1)),
                                 np.inf)  # fmt: skip
            self.C6 = np.where(rng.random((R, 1)) < 0.5, rng.uniform(0.0, 2.0, (R, 1)), 0.0)

    dtheta = rng.normal(0.0, 1.0, R) * (rng.random(R) < 0.8)  # some exactly 0
    limits = torque._AlongSpeed(
        Par(), Par(), rng.normal(0.0, 5.0, R), rng.uniform(0.0, 300.0, R),
        rng.uniform(0.0, 300.0, R), dtheta,
    )  # fmt: skip
    sd = rng.uniform(0.0, 15.0, (R, M)) * (rng.random((R, M)) < 0.9)
    for which in (None, 0, 1):
        _call_both(limits, sd, None, which)
    rows = rng.integers(0, R, max(1, R // 2))
    _call_both(limits, sd[rows], rows, None)


def test_torque_kernel_refuses_rows_outside_its_table():
    """A row index outside the table, or ṡ rows that do not match the points: an error, as
    the twin's numpy indexing and broadcasting give one (no read outside the table)."""
    limits = torque._AlongSpeed(*_tiny_parameters(), np.zeros(2), np.ones(2), np.ones(2),
                                np.ones(2))  # fmt: skip
    table = limits.tables[0]
    with pytest.raises(IndexError, match="row 2 of a table of 2"):
        kernels.along_speed(table, np.array([2]), np.ones((1, 3)), 0)
    with pytest.raises(IndexError, match="row -1 of a table of 2"):
        kernels.along_speed(table, np.array([-1]), np.ones((1, 3)), 0)
    with pytest.raises(IndexError):
        limits._call_python(np.ones((1, 3)), np.array([2]))
    with pytest.raises(TypeError, match="row indices, not bool values"):
        kernels.along_speed(table, np.array([True, False]), np.ones((1, 3)), 0)
    with pytest.raises(ValueError, match="3 rows of sdot for 2 points"):
        kernels.along_speed(table, None, np.ones((3, 3)), 0)
    with pytest.raises(ValueError):
        limits._call_python(np.ones((3, 3)), None)


def _tiny_parameters():
    class Par:
        C4 = np.full((2, 1), 0.2)
        C5 = np.full((2, 1), 0.9)
        hold = np.full((2, 1), np.inf)
        C6 = np.zeros((2, 1))

    return Par(), Par()
