"""The phases' dynamics kept across solves of one body (``assembly.prepare_phases``) and the
re-check's dense dynamics kept on them (``result._dense_dynamics``).

The oracle is the same solve with nothing kept: every cache is cleared, the subject solved
afresh, and each array of the two Results compared bit for bit. A kept computation that
depended on anything but the body, the path and the grid (the strength, the constraints, the
options) would show here as a difference.
"""

from __future__ import annotations

import pickle

import numpy as np
import pytest

import topp_human as th
from topp_human.dynamics.model import PlanarHumanModel
from topp_human.solver import assembly

FAST = {"n_grid": 60, "grid_tolerance": None}


def _arrays(res) -> dict:
    """Every per-point output of a Result, by name."""
    out = {"s": res.s, "sdot": res.sdot, "sddot": res.sddot, "zmp": res.zmp,
           "sdot_max": res.sdot_max}  # fmt: skip
    for group in ("torques", "torque_limits", "contact_forces"):
        for k, v in getattr(res, group).items():
            out[f"{group}:{k}"] = v
    return {k: np.asarray(v) for k, v in out.items()}


def _same_bits(a, b) -> bool:
    """Equal to the last bit (NaN where the other has NaN, -0.0 apart from 0.0)."""
    a, b = np.ascontiguousarray(a), np.ascontiguousarray(b)
    return a.shape == b.shape and a.tobytes() == b.tobytes()


def _assert_same(res, ref):
    assert res.average_speed == ref.average_speed
    assert res.step_time == ref.step_time
    got, want = _arrays(res), _arrays(ref)
    assert got.keys() == want.keys()
    for k in want:
        assert _same_bits(got[k], want[k]), k
    assert res.verify() == ref.verify()
    assert res.active == ref.active


def _cold(subject, **options):
    assembly._PREPARED.clear()
    return th.solve(subject, **options)


def test_a_second_solve_of_a_body_reuses_its_phases_and_returns_the_same_step():
    subject = th.Subject()
    ref = _cold(subject, **FAST)
    assert len(assembly._PREPARED) == 1
    kept = next(iter(assembly._PREPARED.values()))
    again = th.solve(subject, **FAST)
    assert len(assembly._PREPARED) == 1  # no new entry: the phases were found
    assert all(a is b for a, b in zip(again._ctx["stages"].phases, kept, strict=True))
    _assert_same(again, ref)


def test_people_who_differ_in_strength_share_the_phases_and_match_a_cold_solve():
    """A population's people (the group's body, their own strength): the second person's
    solve on the first one's phases equals its solve with nothing kept."""
    first = th.Subject(strength_scale={"hip_flexion": 1.2})
    second = th.Subject(strength_scale={"ankle_plantarflexion": 0.7})
    ref = _cold(second, **FAST)
    assembly._PREPARED.clear()
    th.solve(first, **FAST)
    shared = th.solve(second, **FAST)
    assert len(assembly._PREPARED) == 1
    _assert_same(shared, ref)


@pytest.mark.parametrize(
    "other",
    [
        {"mass": 80.0},  # another body: other masses, the same lengths
        {"height": 1.80},  # other lengths
    ],
    ids=["mass", "height"],
)
def test_another_body_gets_its_own_phases(other):
    ref = _cold(th.Subject(**other), **FAST)
    assembly._PREPARED.clear()
    th.solve(th.Subject(), **FAST)
    res = th.solve(th.Subject(**other), **FAST)
    assert len(assembly._PREPARED) == 2
    _assert_same(res, ref)


def test_other_options_on_one_body_match_a_cold_solve():
    """An ablation: the same body without the ZMP conditions, and on another grid (a new
    entry), each equal to its solve with nothing kept."""
    subject = th.Subject()
    default_grid = {"n_grid": 100, "grid_tolerance": None}
    for before, options in (
        (default_grid, {**default_grid, "zmp": False}),  # the same phases, other constraints
        (FAST, {**FAST, "n_grid": 70}),  # another grid: a new entry
    ):
        ref = _cold(subject, **options)
        assembly._PREPARED.clear()
        th.solve(subject, **before)
        _assert_same(th.solve(subject, **options), ref)


def test_kept_arrays_are_read_only():
    assembly._PREPARED.clear()
    res = th.solve(th.Subject(), **FAST)
    ph = res._ctx["stages"].phases[0]
    for arr in (ph.s, ph.dyn.A, ph.dyn.mass_matrix, ph.elim.Nz, ph.elim.Wu):
        with pytest.raises(ValueError, match="read-only"):
            arr[0] = 0.0
    res.verify()
    dyn, elim = next(iter(ph.__dict__["_dense_dynamics"].values()))
    with pytest.raises(ValueError, match="read-only"):
        dyn.A[0] = 0.0


def test_the_cache_is_bounded():
    assembly._PREPARED.clear()
    subject = th.Subject()
    for n in range(60, 60 + assembly.PREPARED_CACHE_SIZE + 3):
        th.solve(subject, n_grid=n, grid_tolerance=None)
    assert len(assembly._PREPARED) == assembly.PREPARED_CACHE_SIZE


def test_a_path_not_made_by_step_path_is_not_kept():
    """Without the key :func:`~topp_human.path.step_path` records, nothing is kept."""
    path = th.step_path(th.Subject())

    class Unkeyed:
        def __getattr__(self, name):
            if name == "cache_key":
                raise AttributeError(name)
            return getattr(path, name)

    model = PlanarHumanModel.from_subject(th.Subject())
    grids = assembly.make_grid(path, 30)
    assert assembly._prepared_key(model, Unkeyed(), grids, 1, ()) is None
    assert assembly._prepared_key(model, path, grids, 1, ()) is not None


def test_the_dense_dynamics_are_kept_and_the_recheck_unchanged():
    assembly._PREPARED.clear()
    res = th.solve(th.Subject(), **FAST)
    first = res.verify()
    kept = res._ctx["stages"].phases[0].__dict__["_dense_dynamics"]
    assert len(kept) == 1
    assert res.verify() == first
    assert len(kept) == 1
    assert res.verify(n_dense=6) == res.verify(n_dense=6)
    assert len(kept) == 2  # another point set, kept beside the first


def test_a_result_pickles_without_the_kept_dense_dynamics():
    assembly._PREPARED.clear()
    res = th.solve(th.Subject(), **FAST)
    report = res.verify()
    ph = res._ctx["stages"].phases[0]
    assert "_dense_dynamics" in ph.__dict__
    back = pickle.loads(pickle.dumps(ph))
    assert "_dense_dynamics" not in back.__dict__
    for a, b in ((back.s, ph.s), (back.dyn.A, ph.dyn.A), (back.elim.Nz, ph.elim.Nz)):
        assert _same_bits(np.asarray(a), np.asarray(b))
    assert report == res.verify()
