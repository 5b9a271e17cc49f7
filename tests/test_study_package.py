"""The study layer as a package: ``topp_human.studies`` keeps the names of the former module, and
the former modules ``topp_human.population`` and ``topp_human.runner`` still work, with a
``DeprecationWarning`` that names the new path.

Oracles: the names each former module had (listed here from main at 9d15cd6, not read from the
code under test), object identity with the new homes, and pickles written under the old module
paths (the bytes a table pickled before the move holds).
"""

from __future__ import annotations

import csv
import importlib
import pickle
import pkgutil
import subprocess
import sys
import types

import pytest

import topp_human as th
from topp_human import studies
from topp_human.cli import main
from topp_human.studies import monte_carlo, runner, variants

#: ``from topp_human.studies import X`` before the package: the study layer's names of the former
#: module (its ``__all__``, its documented constants and the runner's functions it imported;
#: not the incidental imports of other floors such as ``np`` or ``ConfigError``), with the
#: module that holds each now.
FORMER_STUDIES = {
    **dict.fromkeys(
        ("ABLATIONS", "BOX_FRACTIONS", "FRICTION_VALUES", "PLACEMENTS", "POWER_VALUES",
         "PROSTHESIS_MEASURES", "STEP_LENGTH_FACTORS", "STIFFNESS_VALUES", "STRENGTH_JOINTS",
         "STUDIES", "SUBJECT_ABLATIONS", "ablation", "friction", "groups", "prosthesis",
         "step_length", "strength"),
        variants,
    ),
    **dict.fromkeys(
        ("RESULT_COLUMNS", "StudyTable", "as_subject", "check_options", "relative", "run",
         "solve_record", "subject_spec", "table"),
        runner,
    ),
    "population": monte_carlo,
}  # fmt: skip
#: The public names of the former ``topp_human.runner``.
FORMER_RUNNER = (
    "RESULT_COLUMNS", "StudyTable", "as_subject", "bottleneck", "check_options", "progress_bar",
    "relative", "resolve_jobs", "run", "run_variant", "solve_parameters", "solve_record",
    "subject_spec", "table",
)  # fmt: skip
#: The study layer's public names of the former ``topp_human.population`` (its own and the
#: runner's it imported).
FORMER_POPULATION = (
    "ACTIVE_PARAMETERS", "CALIBRATIONS", "EXTRA_COLUMNS", "OWN_COLUMNS", "PASSIVE_PARAMETERS",
    "PopulationTable", "REDRAWS", "RESULT_COLUMNS", "StudyTable", "TRUNCATION", "as_subject",
    "bottleneck", "check_options", "dask_client", "draw", "parameter_columns", "person_strength",
    "progress_bar", "run", "run_key", "solve_person", "subject_spec", "with_strength",
)  # fmt: skip


@pytest.mark.parametrize("name", sorted(FORMER_STUDIES))
def test_the_package_keeps_the_former_names(name):
    home = FORMER_STUDIES[name]
    assert getattr(studies, name) is getattr(home, name)
    namespace: dict = {}
    exec(f"from topp_human.studies import {name}", namespace)
    assert namespace[name] is getattr(home, name)


def test_the_studies_are_the_functions_and_all_is_importable():
    assert studies.population is monte_carlo.population
    assert isinstance(studies.population, types.FunctionType)
    assert studies.run is runner.run  # the runner's run, not the population's
    assert studies.STUDIES["ablation"] is studies.ablation
    for name in studies.__all__:
        assert hasattr(studies, name), name


def test_no_function_shadows_a_module_of_the_package():
    """``import topp_human.studies.X as m`` gives the module X (a function of the same name
    re-exported by the package would win that lookup, and ``studies.population`` is one)."""
    names = [m.name for m in pkgutil.iter_modules(studies.__path__)]
    assert sorted(names) == ["monte_carlo", "runner", "variants"]
    for name in names:
        module = importlib.import_module(f"topp_human.studies.{name}")
        assert getattr(studies, name) is module


@pytest.mark.parametrize(
    ("old", "new", "names"),
    [
        ("topp_human.runner", runner, FORMER_RUNNER),
        ("topp_human.population", monte_carlo, FORMER_POPULATION),
    ],
)
def test_the_former_modules_warn_and_give_the_same_objects(old, new, names):
    module = importlib.import_module(old)
    for name in names:
        with pytest.warns(DeprecationWarning, match=rf"{old} is deprecated.*{new.__name__}"):
            value = getattr(module, name)
        assert value is getattr(new, name), name
    with pytest.warns(DeprecationWarning, match=new.__name__):
        namespace: dict = {}
        exec(f"from {old} import {names[-1]}", namespace)
    assert namespace[names[-1]] is getattr(new, names[-1])
    with pytest.raises(AttributeError, match=new.__name__):
        module.no_such_name  # noqa: B018


@pytest.mark.parametrize(
    ("old", "table"),
    [
        ("topp_human.runner", runner.StudyTable("t", ("a",), [{"a": 1.5}], {"n": 1})),
        ("topp_human.population", monte_carlo.PopulationTable("p", ("a",), [{"a": 2.0}], {})),
    ],
)
def test_a_table_pickled_under_the_former_module_still_loads(old, table):
    data = pickle.dumps(table, protocol=2)  # GLOBAL opcodes: "module\nname\n" as text
    new = type(table).__module__.encode()
    assert data.count(new + b"\n") == 1
    before = data.replace(new + b"\n", old.encode() + b"\n")
    with pytest.warns(DeprecationWarning, match=old):
        loaded = pickle.loads(before)
    assert type(loaded) is type(table)
    assert loaded == table


def test_the_package_itself_imports_no_deprecated_module():
    """Importing the package, its studies and the command line emits none of the warnings."""
    code = "import topp_human, topp_human.studies, topp_human.cli"
    done = subprocess.run(
        [sys.executable, "-W", "error:topp_human.:DeprecationWarning", "-c", code],
        capture_output=True,
        text=True,
        timeout=120,
    )
    assert done.returncode == 0, done.stderr


# --------------------------------------------------------------------------------------------
# The recipe of docs/architecture.md, "A study": a new study built on the runner alone
# --------------------------------------------------------------------------------------------

#: Body masses of the recipe's study [kg]; the last is the reference of ``change [%]``.
MASSES = (60.0, 70.0)
#: The grid of its solves: with n_grid given there is no refinement, and 60 stages pass the
#: dense re-check on the default subject at the pattern's own step length (test_population).
RECIPE_OPTIONS = {"n_grid": 60}


def mass_study(subject=None, *, masses=MASSES, n_jobs=None, progress=None, **solve_options):
    """Speed against body mass, written as the recipe says (runner functions only)."""
    subject = runner.as_subject(subject)
    runner.check_options("mass", solve_options)
    tasks = [
        ({"mass [kg]": m}, runner.subject_spec(subject.replace(mass=m)), dict(solve_options))
        for m in masses
    ]
    records = runner.run("mass", tasks, n_jobs, progress)
    runner.relative(records, len(masses) - 1)
    return runner.table("mass", ("mass [kg]",), records, subject, solve_options)


@pytest.fixture(scope="module")
def direct_speeds():
    """The oracle: topp_human.solve of each variant's subject, called directly."""
    return [th.solve(th.Subject(mass=m), **RECIPE_OPTIONS).average_speed for m in MASSES]


def test_the_recipe_study_gives_the_direct_solves(direct_speeds):
    table = mass_study(**RECIPE_OPTIONS, n_jobs=1, progress=False)
    assert table.columns == ("mass [kg]", *studies.RESULT_COLUMNS)
    assert [r["status"] for r in table.records] == ["ok", "ok"]
    # the same solve of the same subject (rebuilt from its spec): equal to rounding
    speeds = [r["speed [m/s]"] for r in table.records]
    assert speeds == pytest.approx(direct_speeds, rel=1e-9)
    change = 100.0 * (direct_speeds[0] / direct_speeds[1] - 1.0)
    assert table.records[0]["change [%]"] == pytest.approx(change, rel=1e-6, abs=1e-9)
    assert table.records[1]["change [%]"] == 0.0


def test_the_recipe_study_runs_from_the_command_line(direct_speeds, tmp_path, monkeypatch):
    """Registered in STUDIES, it is ``topp-human study mass``, with its CSV."""
    monkeypatch.setitem(studies.STUDIES, "mass", mass_study)
    argv = ["study", "mass", "--n-grid", "60", "--jobs", "1", "--no-progress"]
    assert main([*argv, "--out", str(tmp_path)]) == 0
    with (tmp_path / "study_mass.csv").open(encoding="utf-8") as fh:
        rows = list(csv.DictReader(fh))
    assert [float(r["mass [kg]"]) for r in rows] == list(MASSES)
    speeds = [float(r["speed [m/s]"]) for r in rows]
    assert speeds == pytest.approx(direct_speeds, rel=1e-9)
