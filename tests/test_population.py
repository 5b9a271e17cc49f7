"""Population studies: drawn strengths, the fast path, Dask, Parquet and resuming.

Oracles: Table 3's own means and SDs (the truncation), the full solve of the same person (the
fast path), and the rows written before a run was killed (the resume).
"""

from __future__ import annotations

import os
import signal
import subprocess
import sys
import textwrap
import time

import numpy as np
import pytest

from topp_human import studies
from topp_human.studies import monte_carlo as P
from topp_human.subject.strength import anderson_group

#: Small, quick runs: a coarse grid at the pattern's own step length (with the default feet'
#: sole patches 40 stages at 0.6 m fail the dense re-check; 60 stages at the pattern's length
#: pass it for every one of the young men 0-29). The grid error of their speeds on 60 stages is
#: 0.01-0.30 % (measured, the fast path's check on twice the stages), over the default 0.1 %
#: tolerance for most; 0.5 % keeps that check in play without sending them to the full solve.
OPTIONS = {"n_grid": 60, "grid_tolerance": 5e-3}


def test_draws_are_reproducible_truncated_and_walk():
    mean, std = anderson_group("male", "18-25"), anderson_group("male", "18-25", "std")
    a = P.draw("male", "18-25", 3, seed=1)
    assert a == P.draw("male", "18-25", 3, seed=1)  # the same person whatever else is drawn
    assert a != P.draw("male", "18-25", 4, seed=1)
    assert set(a) == set(P.parameter_columns())
    for k in range(20):
        d = P.draw("male", "18-25", k)
        for (joint, action), row in mean.items():
            for p in P.ACTIVE_PARAMETERS:
                v = d[f"{joint}_{action} {p} [{P.ACTIVE_PARAMETERS[p]}]"]
                mu, sd = getattr(row, p), getattr(std[(joint, action)], p)
                assert mu - 2 * sd - 1e-12 <= v <= mu + 2 * sd + 1e-12
            c4 = d[f"{joint}_{action} C4 [rad/s]"]
            assert d[f"{joint}_{action} C5 [rad/s]"] > c4 > 0
        # every drawn person can be gait-calibrated (normal walking fits its limits)
        strength = P.person_strength("male", "18-25", d)
        assert strength.calibration[("ankle", "plantarflexion")] >= 1.0


def test_the_fast_proof_agrees_with_the_full_solve():
    """Persons proven to have no step by the fast proof (the velocity envelope of their limits
    on the shared problem) get the same verdict from topp_human.solve: proven infeasible, by
    the same relaxation, at the same phase. (A wrong proof would be a false "infeasible".)"""
    found = 0
    for i in range(16):
        task = {"sex": "male", "age_group": "18-25", "index": i,
                "parameters": P.draw("male", "18-25", i), "body": {"mass": 70.0, "height": 1.7},
                "calibration": "own", "options": {"n_grid": 60}, "fast": True}  # fmt: skip
        fast = P.solve_person(task)
        if fast["solved by"] != "fast proof":
            continue
        assert fast["status"] == "infeasible" and "velocity envelope" in fast["reason"]
        full = P.solve_person({**task, "fast": False})
        assert full["status"] == "infeasible" and "velocity envelope" in full["reason"]
        assert full["phase"] == fast["phase"]
        found += 1
        if found == 2:
            break
    assert found == 2


def test_the_fast_path_agrees_with_the_full_solve():
    """Persons solved by the fast path (shared problem, SOCP tangent iteration) and by
    topp_human.solve with the same strength: the same speed to 1e-5 relatively."""
    found = 0
    for i in range(8):
        task = {"sex": "male", "age_group": "18-25", "index": i,
                "parameters": P.draw("male", "18-25", i), "body": {"mass": 70.0, "height": 1.7},
                "calibration": "own", "options": OPTIONS, "fast": True}  # fmt: skip
        fast = P.solve_person(task)
        if fast["solved by"] != "fast path":
            continue
        full = P.solve_person({**task, "fast": False})
        assert full["status"] == "ok"
        assert fast["speed [m/s]"] == pytest.approx(full["speed [m/s]"], rel=1e-5)
        found += 1
        if found == 2:
            break
    assert found == 2


def test_a_failing_person_is_a_row():
    task = {"sex": "male", "age_group": "18-25", "index": 0, "parameters": {"bad": 1.0},
            "body": {"mass": 70.0, "height": 1.7}, "calibration": "nonsense",
            "options": OPTIONS, "fast": True}  # fmt: skip
    rec = P.solve_person(task)
    assert rec["status"] == "ConfigError" and "calibration" in rec["reason"]


SCRIPT = textwrap.dedent(
    """
    import sys
    from topp_human import studies
    if __name__ == "__main__":
        studies.population("male", "18-25", n=int(sys.argv[2]), out=sys.argv[1], n_workers=1,
                           progress=False, n_grid=60, grid_tolerance=5e-3)
    """
)


def _rows(path) -> int:
    """Rows of a Parquet file that the run may be replacing right now (0 if unreadable): read
    from one snapshot of its bytes, since a reader that opens the path twice can see two
    files."""
    import pyarrow as pa
    import pyarrow.parquet as pq

    try:
        return pq.read_table(pa.BufferReader(path.read_bytes())).num_rows
    except (OSError, pa.ArrowException):
        return 0


def test_a_killed_run_resumes_and_loses_nothing(tmp_path):
    """Kill a run after its first rows are written, resume it: the rows written before the
    kill are kept as they were, only the missing people are solved, none twice."""
    pyarrow = pytest.importorskip("pyarrow.parquet")  # in the studies and dev extras
    out = tmp_path / "runs.parquet"
    script = tmp_path / "run.py"
    script.write_text(SCRIPT)
    n = 30
    env = {**os.environ, "PYTHONPATH": os.getcwd()}
    proc = subprocess.Popen(
        [sys.executable, str(script), str(out), str(n)], env=env, start_new_session=True,
        stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL,
    )  # fmt: skip
    try:
        deadline = time.monotonic() + 120
        while time.monotonic() < deadline:
            if out.exists() and _rows(out) >= 2:
                break
            time.sleep(0.05)
        else:
            pytest.fail("the run wrote no rows in 120 s")
    finally:
        os.killpg(proc.pid, signal.SIGKILL)  # the run, its cluster and its workers
        proc.wait()
    before = pyarrow.read_table(out).to_pylist()
    assert 2 <= len(before) < n
    table = studies.population(
        "male", "18-25", n=n, out=out, n_workers=1, progress=False, **OPTIONS
    )
    assert [r["person"] for r in table.records] == list(range(n))
    after = pyarrow.read_table(out).to_pylist()
    assert len(after) == n  # nothing solved twice
    for r in before:
        same = next(a for a in after if a["person"] == r["person"])
        assert same == r  # kept as written
    statuses = {r["status"] for r in table.records}
    assert statuses <= {"ok", "infeasible", "no step found", "ConvergenceError"}
    df = table.to_dataframe()
    assert list(df.columns) == list(table.columns)
    assert np.all(df.loc[df["status"] == "ok", "speed [m/s]"] > 0)
    # a re-run with the same arguments solves nothing
    t0 = time.perf_counter()
    again = studies.population("male", "18-25", n=n, out=out, progress=False, **OPTIONS)
    assert time.perf_counter() - t0 < 5.0
    assert again.records == table.records


def _record(sex, age, person, status, speed=None, binding=""):
    return {"sex": sex, "age group": age, "person": person, "status": status,
            "speed [m/s]": speed, "binding": binding}  # fmt: skip


def test_group_summary_of_known_records():
    """Hand-made records: speeds 1, 2, 3, 4 m/s (3.6 ... 14.4 km/h; quartiles by linear
    interpolation 6.3, 9.0, 11.7 km/h), one person proven without a step, one not found."""
    recs = [
        _record("male", "18-25", 0, "ok", 1.0, "torque:ankle_r:max 51%, zmp:tip_r 20%"),
        _record("male", "18-25", 1, "ok", 2.0, "torque:ankle_r:max 40%"),
        _record("male", "18-25", 2, "infeasible", None, "torque:knee_l:min, zmp:tip_r"),
        _record("male", "18-25", 3, "ok", 3.0, "zmp:tip_r 60%, torque:ankle_r:max 10%"),
        _record("male", "18-25", 4, "ok", 4.0, "torque:ankle_r:max 45%"),
        _record("male", "18-25", 5, "no step found", None, ""),
        _record("female", ">65", 0, "infeasible", None, "torque:ankle_r:max"),
        _record("female", ">65", 1, "infeasible", None, "torque:ankle_r:max"),
    ]
    table = P.PopulationTable("population", tuple(recs[0]), recs, {})
    rows = table.group_summary().records
    assert [(r["sex"], r["age group"]) for r in rows] == [("male", "18-25"), ("female", ">65")]
    young, old = rows
    assert (young["n"], young["with a step"], young["proven none"]) == (6, 4, 1)
    assert young["median [km/h]"] == pytest.approx(9.0, abs=1e-12)
    assert young["q1 [km/h]"] == pytest.approx(6.3, abs=1e-12)
    assert young["q3 [km/h]"] == pytest.approx(11.7, abs=1e-12)
    assert young["top bottleneck"] == "torque:ankle_r:max"
    assert young["its share [-]"] == pytest.approx(3 / 6)
    assert (old["n"], old["with a step"], old["proven none"]) == (2, 0, 2)
    assert old["median [km/h]"] is None and old["top bottleneck"] == "no step"
    assert old["its share [-]"] == 1.0
    text = table.group_summary().to_text()
    assert "top bottleneck" in text and "11.7" in text


def test_population_cli_is_quiet_and_summarises(tmp_path):
    """`topp-human study population` (2 people): no Dask INFO line without --verbose, the
    per-group table and, with --plots, the figure."""
    pytest.importorskip("matplotlib")
    out = tmp_path / "pop.parquet"
    cmd = [sys.executable, "-m", "topp_human", "study", "population", "--group", "male,18-25",
           "--n", "2", "--jobs", "1", "--n-grid", "60", "--grid-tolerance", "0.005", "--out",
           str(out), "--no-progress", "--plots"]  # fmt: skip
    env = {**os.environ, "PYTHONPATH": os.pathsep.join(sys.path)}
    proc = subprocess.run(cmd, capture_output=True, text=True, timeout=300, env=env)
    assert proc.returncode == 0, proc.stderr
    assert "INFO" not in proc.stderr, proc.stderr
    assert "distributed" not in proc.stderr, proc.stderr
    lines = proc.stdout.splitlines()
    head = next(k for k, ln in enumerate(lines) if ln.startswith("sex "))
    for col in ("n", "with a step", "median [km/h]", "q1 [km/h]", "q3 [km/h]", "top bottleneck"):
        assert col in lines[head]
    assert lines[head + 2].split()[:3] == ["male", "18-25", "2"]
    png = (tmp_path / "figures" / "population.png").read_bytes()
    assert png[:8] == b"\x89PNG\r\n\x1a\n"


def test_the_default_solves_every_person_as_topp_human_solve():
    """The study's default (``fast=False``): every record is :func:`topp_human.solve` of that
    person, solved here on its own (the group's subject with the drawn, calibrated strength),
    to the last bit; the fast path's shared problem is never built."""
    import topp_human as th

    P._TEMPLATES.clear()  # this process's templates (the LocalCluster's worker has its own)
    table = studies.population("male", "18-25", n=3, n_workers=1, progress=False, **OPTIONS)
    assert [r["solved by"] for r in table.records] == ["full solve"] * 3
    for r in table.records:
        drawn = P.draw("male", "18-25", r["person"])
        strength = P.person_strength("male", "18-25", drawn)
        subject = P.with_strength(th.Subject(sex="male", age_group="18-25"), strength)
        try:
            res = th.solve(subject, explain=False, **OPTIONS)
        except th.InfeasibleError as exc:
            assert r["status"] == ("infeasible" if exc.proven else "no step found")
            continue
        assert r["status"] == "ok"
        assert r["speed [m/s]"] == res.average_speed
        assert r["step time [s]"] == res.step_time
        assert r["grid error [-]"] == res.grid_error
    # in this process too: solve_person without the fast path builds no shared problem
    task = {"sex": "male", "age_group": "18-25", "index": 0, "parameters": drawn,
            "body": {"mass": 70.0, "height": 1.7}, "calibration": "young",
            "options": OPTIONS, "fast": False}  # fmt: skip
    assert P.solve_person(task)["solved by"] == "full solve"
    assert all("batch" not in t.__dict__ for t in P._TEMPLATES.values())  # never built
