"""The frozen objects a user hands to other processes (Dask workers, multiprocessing pools,
caches) survive pickling: they come back equal, their tables still read-only, and solving the
unpickled subject gives the same step bit for bit (the same inputs through the same code)."""

from __future__ import annotations

import pickle
from pathlib import Path
from types import MappingProxyType

import pytest

import topp_human as th
from topp_human.config import load_config

ROOT = Path(__file__).resolve().parents[1]

SUBJECTS = [
    th.Subject(),
    th.Subject(sex="female", age_group="55-65", mass=60.0, height=1.65),
    th.Subject(strength_calibration="winter1991", strength_scale={"ankle_plantarflexion": 0.8}),
]


def _round_trip(obj):
    return pickle.loads(pickle.dumps(obj, protocol=pickle.HIGHEST_PROTOCOL))


@pytest.mark.parametrize("subject", SUBJECTS, ids=["default", "female 55-65", "scaled"])
def test_subject_round_trip_is_equal_and_read_only(subject):
    back = _round_trip(subject)
    assert back == subject
    assert back.strength == subject.strength
    for table in (back.strength.scale, back.strength.calibration):
        assert isinstance(table, MappingProxyType)
        with pytest.raises(TypeError):
            table["anything"] = 1.0  # read-only after the round trip as before it


def test_unpickled_subject_solves_to_the_same_step():
    subject = SUBJECTS[1]
    options = {"n_grid": 60, "grid_tolerance": None, "explain": False}
    before = th.solve(subject, **options)
    after = th.solve(_round_trip(subject), **options)
    assert after.average_speed == before.average_speed
    assert after.step_time == before.step_time
    result = _round_trip(before)
    assert result.average_speed == before.average_speed
    assert list(result.sdot) == list(before.sdot)


def test_run_config_round_trip():
    config = load_config(ROOT / "examples" / "subject.toml")
    back = _round_trip(config)
    assert dict(back.solve_options) == dict(config.solve_options)
    assert isinstance(back.solve_options, MappingProxyType)
