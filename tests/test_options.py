"""One option schema: :data:`topp_human.solver.options.OPTIONS` declares every solve option
once (unit, range, default, help), and every place that spells the options out agrees with it.

The TOML ``[run]`` table and the command-line flags are generated from the schema; the
signatures of the wrappers (``solve``, ``SolveOptions``, ``velocity_envelope``) and the keys of
``Result.settings`` are written out by hand and checked here. The ranges are checked at the
edges: a value at an end of a closed range is accepted by every layer that validates it, one
just beyond (1e-9 relative) is refused by all, with a message that names the key, the value and
the range.
"""

from __future__ import annotations

import argparse
import dataclasses
import inspect
import re

import pytest

import topp_human as th
import topp_human.config as config
from topp_human.api import solve
from topp_human.cli import build_parser
from topp_human.config import SCHEMA, config_from_dict
from topp_human.constraints import ContactConditions
from topp_human.schema import NO_DEFAULT
from topp_human.solver.options import OPTIONS, SolveOptions, check_grid
from topp_human.solver.relaxation import velocity_envelope


def _keyword_defaults(fn) -> dict:
    return {
        name: p.default
        for name, p in inspect.signature(fn).parameters.items()
        if p.kind is inspect.Parameter.KEYWORD_ONLY
    }


def test_solve_options_are_the_schema():
    """SolveOptions has one field per option, in the schema's defaults."""
    fields = {f.name: f.default for f in dataclasses.fields(SolveOptions)}
    assert set(fields) == set(OPTIONS)
    for name, f in OPTIONS.items():
        assert f.default is not NO_DEFAULT, name
        assert fields[name] == f.default, name


def test_solve_signature_is_the_schema():
    """solve's keywords are the options (and the preset), each with the schema's default."""
    kw = _keyword_defaults(solve)
    assert set(kw) == {*OPTIONS, "preset"}
    for name, f in OPTIONS.items():
        assert kw[name] == f.default, name


def test_velocity_envelope_takes_options_at_their_defaults():
    kw = _keyword_defaults(velocity_envelope)
    assert set(kw) <= set(OPTIONS), set(kw) - set(OPTIONS)
    for name, default in kw.items():
        assert default == OPTIONS[name].default, name


def test_the_run_table_is_generated_from_the_schema():
    run = dict(SCHEMA["run"])
    assert run.pop("preset").choices == ("paper",)
    assert run == {k: f for k, f in OPTIONS.items() if f.toml}


def _flags() -> dict:
    parser = build_parser()
    sub = next(a for a in parser._actions if isinstance(a, argparse._SubParsersAction))
    return {s: a for a in sub.choices["solve"]._actions for s in a.option_strings}


def test_every_flagged_option_is_a_flag_with_its_range():
    """A flagged option is ``--name-with-dashes``, its help states the range and unit."""
    flags = _flags()
    for section in ("subject", "run"):
        for name, f in SCHEMA[section].items():
            if not getattr(f, "flag", False):
                continue
            action = flags["--" + name.replace("_", "-")]
            assert action.dest == name
            if f.lo is not None:
                assert f.interval().replace(", ", "..") in action.help, name
                assert f"[{f.unit}]" in action.help, name


def test_result_settings_record_the_recorded_options():
    """The keys of Result.settings that are options are exactly the recorded ones."""
    r = th.solve(step_length=0.6, n_grid=120, explain=False, torque_limits="isometric")
    recorded = {k for k, f in OPTIONS.items() if f.recorded}
    assert set(r.settings) & set(OPTIONS) == recorded
    # given above, or resolved (the back end's name, the families' names, the fixed point run:
    # None for the isometric limits, which do not depend on the velocity)
    given = {"pattern", "step_length", "solver", "constraints", "n_grid", "torque_limits",
             "fixed_point"}  # fmt: skip
    for name in recorded - given:
        assert r.settings[name] == OPTIONS[name].default, name


def _edges(f):
    """(inside, outside) values at each end of the range of a numeric field."""
    out = []
    for end, sign, is_open in ((f.lo, -1.0, f.lo_open), (f.hi, 1.0, f.hi_open)):
        if end is None:
            continue
        step = 1 if f.kind == "int" else 1e-9 * max(abs(end), 1.0)
        beyond = end + sign * step
        inside = end - sign * step if is_open else end
        if f.kind == "int":
            inside, beyond = int(inside), int(beyond)
        out.append((inside, beyond))
    return out


NUMERIC = [k for k, f in OPTIONS.items() if f.toml and f.kind in ("int", "float")]


@pytest.mark.parametrize("name", NUMERIC)
def test_the_toml_key_accepts_the_range_and_refuses_beyond(name):
    f = OPTIONS[name]
    for inside, beyond in _edges(f):
        assert config_from_dict({"run": {name: inside}}).solve_options[name] == inside
        with pytest.raises(th.ConfigError) as info:
            config_from_dict({"run": {name: beyond}})
        text = str(info.value)
        assert f"run.{name} = {beyond!r}" in text and f.interval() in text


# the options SolveOptions validates itself (friction: the contact family; step_length: the
# step path, against the pattern's reach)
VALIDATED = ["tol", "max_iterations", "max_n_grid", "grid_tolerance"]


@pytest.mark.parametrize("name", VALIDATED)
def test_solve_options_accept_the_same_range(name):
    for inside, beyond in _edges(OPTIONS[name]):
        assert getattr(SolveOptions(**{name: inside}), name) == inside
        with pytest.raises(th.ConfigError, match=name):
            SolveOptions(**{name: beyond})


def test_n_grid_and_friction_ranges_are_the_schema():
    """Removed duplicates: the grid check and the contact family use the schema's ranges."""
    for inside, beyond in _edges(OPTIONS["n_grid"]):
        assert check_grid(inside) == inside
        with pytest.raises(th.ConfigError, match=rf"n_grid = {beyond}.*\[12, 20000\]"):
            check_grid(beyond)
    for inside, beyond in _edges(OPTIONS["friction"]):
        assert ContactConditions(inside).friction == inside
        with pytest.raises(th.ConfigError, match=r"friction = .*\(0, 5\]"):
            ContactConditions(beyond)


@pytest.mark.parametrize("name", NUMERIC)
def test_the_config_docstring_table_states_the_schema_range(name):
    """The [run] table of topp_human.config's docstring (read by people, not generated) gives
    each numeric key the schema's range, ends and brackets."""
    f = OPTIONS[name]
    (line,) = [ln for ln in config.__doc__.splitlines() if ln.startswith(f"``{name}``")]
    m = re.search(r"([\[(])([-+.\de]+), ([-+.\de]+)([\])])", line)
    assert m, line
    assert (m[1] == "(", float(m[2]), float(m[3]), m[4] == ")") == (
        f.lo_open, f.lo, f.hi, f.hi_open,
    )  # fmt: skip


def test_the_subject_flags_state_the_subjects_defaults():
    """The subject's flagged keys show Subject's own defaults (its signature)."""
    params = inspect.signature(th.Subject).parameters
    flagged = {k: f for k, f in SCHEMA["subject"].items() if getattr(f, "flag", False)}
    assert flagged
    for name, f in flagged.items():
        assert params[name].default == f.default, name
