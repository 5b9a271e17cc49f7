"""TOML configuration: the documented example loads, every bad input names its key."""

import re
from pathlib import Path

import pytest

import topp_human
from topp_human import ConfigError
from topp_human.config import SCHEMA, STRENGTH_KEYS, config_from_dict, load_config

EXAMPLE = Path(__file__).resolve().parent.parent / "examples" / "subject.toml"


def _write(tmp_path, text, name="run.toml"):
    path = tmp_path / name
    path.write_text(text)
    return path


def _keys(schema, prefix=""):
    for key, spec in schema.items():
        dotted = f"{prefix}.{key}" if prefix else key
        if isinstance(spec, dict):
            yield from _keys(spec, dotted)
        else:
            yield dotted, spec


def test_example_documents_every_key_with_a_unit():
    text = EXAMPLE.read_text()
    section = ""
    seen = set()
    for line in text.splitlines():
        m = re.match(r"^\[([a-z.]+)\]", line)
        if m:
            section = m.group(1)
            continue
        m = re.match(r"^#?\s*([a-z_]+) = [^#]+#(.*)$", line)
        if m and section:
            seen.add(f"{section}.{m.group(1)}")
            comment = m.group(2)
            assert "[" in comment or '"' in comment or "true" in comment, line
    assert seen == {k for k, _ in _keys(SCHEMA)}
    for key, spec in _keys(SCHEMA):
        assert spec.unit, key


def test_example_loads(tmp_path):
    cfg = load_config(EXAMPLE)
    assert cfg.source == EXAMPLE
    assert cfg.subject == topp_human.Subject(
        70.0, 1.70, "male", "18-25", strength_scale=dict.fromkeys(STRENGTH_KEYS, 1.0)
    )
    opts = dict(cfg.solve_options)
    assert "step_length" not in opts  # commented out: the pattern's own step length
    assert opts["friction"] == 0.67
    assert opts["pattern"] == "winter2009"
    assert opts["periodic"] is True
    assert "n_grid" not in opts  # commented out: the solver's default applies
    assert cfg.as_dict()["run"]["engine"] == "toppra"


def test_values_reach_subject_and_solve(monkeypatch):
    cfg = config_from_dict(
        {
            "subject": {
                "mass": 80,  # an integer is a valid number of kilograms
                "height": 1.80,
                "sex": "female",
                "age_group": "55-65",
                "strength": {"uniform": 1.2, "ankle_plantarflexion": 1.5},
                "toe": {"flexion": 20.0, "extension": 10.0},
                "foot": {"toe_mass_fraction": 0.15},
            },
            "run": {"friction": 0.8, "n_grid": 80, "torque_limits": "isometric"},
        }
    )
    s = cfg.subject
    assert (s.mass, s.height, s.sex, s.age_group) == (80.0, 1.80, "female", "55-65")
    assert s.strength.scale[("ankle", "plantarflexion")] == pytest.approx(1.8)
    assert s.strength.scale[("hip", "flexion")] == pytest.approx(1.2)
    assert (s.toe_limits.flexion, s.toe_limits.extension) == (20.0, 10.0)
    assert s.foot_geometry.toe_mass_fraction == 0.15
    calls = {}

    def fake_solve(subject, **kwargs):
        calls.update(kwargs, subject=subject)
        return "result"

    monkeypatch.setattr("topp_human.api.solve", fake_solve)
    assert cfg.solve(engine="socp") == "result"
    assert calls == {
        "subject": s,
        "friction": 0.8,
        "n_grid": 80,
        "torque_limits": "isometric",
        "engine": "socp",
    }


def test_pattern_path_is_relative_to_the_file(tmp_path, monkeypatch):
    (tmp_path / "data").mkdir()
    pattern = tmp_path / "data" / "mine.csv"
    pattern.write_text("placeholder")
    path = _write(tmp_path, '[run]\npattern = "data/mine.csv"\n')
    monkeypatch.chdir("/")
    assert load_config(path).solve_options["pattern"] == str(pattern)
    assert config_from_dict({"run": {"pattern": "Winter1991"}}).solve_options["pattern"] == (
        "winter1991"
    )


@pytest.mark.parametrize(
    ("text", "key", "hint"),
    [
        # unknown keys, at every level
        (
            "[subject.strength]\nankle_pf = 1.2\n",
            "subject.strength.ankle_pf",
            "ankle_plantarflexion",
        ),
        ("[subject]\nweight = 70\n", "subject.weight", "mass"),
        ("[runs]\nfriction = 0.5\n", "runs", "run"),
        ("[run]\nfrition = 0.5\n", "run.frition", "friction"),
        # wrong types
        ('[subject]\nmass = "70"\n', "subject.mass", "a number"),
        ("[run]\nn_grid = 80.5\n", "run.n_grid", "an integer"),
        ('[run]\nperiodic = "yes"\n', "run.periodic", "true or false"),
        ("subject = 3\n", "subject", "table"),
        ("[subject.foot]\nheel_back = true\n", "subject.foot.heel_back", "a number"),
        # out of range / invalid option
        ("[subject]\nheight = 170\n", "subject.height", "centimetres"),
        ("[run]\nfriction = 0.0\n", "run.friction", "(0, 5]"),
        ("[run]\nn_grid = 5\n", "run.n_grid", "[12, 20000]"),
        ("[subject.strength]\nknee_flexion = -1\n", "subject.strength.knee_flexion", "[0, 10]"),
        ('[subject]\nsex = "m"\n', "subject.sex", "'female'"),
        ('[run]\nengine = "cvx"\n', "run.engine", "'socp'"),
        ('[run]\nsolver = "gurobi_xyz"\n', "run.solver", "'auto'"),
        ('[run]\npattern = "missing.csv"\n', "run.pattern", "winter2009"),
        ("[run]\nstep_length = nan\n", "run.step_length", "finite"),
        # constraints across keys: the table is named
        ("[subject.foot]\nheel_back = 0.6\ntoe_forward = 0.6\n", "subject.foot", "0.8 to 1.2"),
    ],
)
def test_bad_input_names_the_key(tmp_path, text, key, hint):
    path = _write(tmp_path, text)
    with pytest.raises(ConfigError) as info:
        load_config(path)
    msg = str(info.value)
    assert key in msg
    assert hint in msg
    assert str(path) in msg  # which file


def test_missing_file_and_bad_syntax(tmp_path):
    with pytest.raises(ConfigError, match="nothere.toml.*does not exist"):
        load_config(tmp_path / "nothere.toml")
    path = _write(tmp_path, "[subject\nmass = 70\n")
    with pytest.raises(ConfigError, match="not valid TOML"):
        load_config(path)


def test_overrides_win_and_name_their_origin(tmp_path):
    path = _write(tmp_path, "[run]\nfriction = 0.5\nstep_length = 0.6\n")
    cfg = load_config(path, overrides={"run": {"friction": 0.9}})
    assert cfg.solve_options["friction"] == 0.9
    assert cfg.solve_options["step_length"] == 0.6
    with pytest.raises(ConfigError, match=r"run\.friction \(from --friction\) = 7\.0"):
        load_config(
            path, overrides={"run": {"friction": 7.0}}, origins={"run.friction": "--friction"}
        )


@pytest.mark.parametrize(
    "text, wrong, meant",
    [
        ("[subject]\nmas = 70\n", "subject.mas", "mass"),
        ("[subject]\nheigth = 1.7\n", "subject.heigth", "height"),
        ("[run]\nfricton = 0.6\n", "run.fricton", "friction"),
        ("[run]\nsteplength = 0.6\n", "run.steplength", "step_length"),
        ('[run]\ntorque_limits = "isometirc"\n', "run.torque_limits", "isometric"),
        ('[run]\nengine = "SOCP"\n', "run.engine", "socp"),
    ],
)
def test_mistyped_key_or_option_gets_a_suggestion(tmp_path, text, wrong, meant):
    with pytest.raises(ConfigError) as err:
        load_config(_write(tmp_path, text))
    msg = str(err.value)
    assert wrong in msg
    assert f"(did you mean {meant!r}?)" in msg


def test_no_suggestion_for_a_key_like_none(tmp_path):
    with pytest.raises(ConfigError) as err:
        load_config(_write(tmp_path, "[run]\nzzzz = 1\n"))
    assert "did you mean" not in str(err.value)
