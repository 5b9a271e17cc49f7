"""Benchmark of the full minimum-time solve: median times per engine and grid size.

Run from a clone (after the README's install)::

    python benchmarks/solve.py [BASE]         # prints the tables and writes docs/benchmarks.md
    python benchmarks/solve.py fixed-points   # only the two fixed points, printed
    python benchmarks/solve.py grid-error     # only the cost of the grid-error estimate
    python benchmarks/solve.py kept           # a body's later solves (its phases kept) and first
    python benchmarks/solve.py compare BASE   # this tree against another checkout, side by side
    python benchmarks/solve.py compare BASE population people=20   # only the cases so named

``compare BASE`` times this tree against the checkout at BASE (for example main in a temporary
worktree: ``git worktree add --detach /tmp/base main``) in one run: one worker process per tree,
both warmed up, then every configuration solved by each worker in turn (interleaved, so that
both see the same load of a shared machine; which worker goes first alternates, round by round
and configuration by configuration); it prints medians, minima and the ratio
before / after, and the ratio to a bare toppra seidel pass measured by the same workers. With
BASE, the full run puts that table in docs/benchmarks.md too.

Case: the default solve, the paper's experiment: the default subject (young male, 70 kg,
1.70 m, Winter 2009 pattern) at the pattern's own step length (0.706 m) with the Anderson limits
and the periodic boundary; the six groups' engine comparison at D_s = 0.6 m, where more of them
have a step (docs/groups.md). Each configuration: one warm-up, then REPEATS timed
runs; the table gives medians. The baseline is one bare toppra pass (seidel solver, joint
velocity and acceleration limits) over the same 11-coordinate path and the same number of grid
points, measured in the same run: the ratio is our full solve's overhead over the fastest TOPP
kernel.
"""

from __future__ import annotations

import datetime
import platform
import statistics
import sys
import time
import tracemalloc
from pathlib import Path

import numpy as np

import topp_human as th

REPEATS = 5
GRIDS = (100, 200, 400, 800, 1600)
ENGINES = ("toppra", "socp")
CASE: dict = {}  # the default solve
#: One solve per row of the grid and engine tables (no grid-error check solve on 2N).
ONE_GRID = dict(grid_tolerance=None)
#: The six groups' engine comparison: a step length at which more groups walk.
GROUPS_CASE = dict(step_length=0.6)


def _toppra_baseline(path, n):
    import toppra
    import toppra.constraint as tc

    s = np.linspace(0.0, 1.0, 2001)
    q = path.q(s)
    spline = toppra.SplineInterpolator(s, q)
    vlim = np.tile([-20.0, 20.0], (11, 1))
    alim = np.tile([-200.0, 200.0], (11, 1))
    cons = [tc.JointVelocityConstraint(vlim), tc.JointAccelerationConstraint(alim)]
    grid = np.linspace(0.0, 1.0, n + 1)
    algo = toppra.algorithm.TOPPRA(cons, spline, gridpoints=grid, solver_wrapper="seidel")
    t0 = time.perf_counter()
    algo.compute_parameterization(0.0, 0.0)
    return time.perf_counter() - t0


def _groups_table() -> str:
    """Both engines on each of the six Anderson groups at the default grid."""
    lines = [
        "| group | limits | TOPP-RA step time [s] | SOCP step time [s] | relative difference |",
        "|---|---|---|---|---|",
    ]
    for sex in ("male", "female"):
        for age in ("18-25", "55-65", ">65"):
            subject = th.Subject(mass=70.0, height=1.70, sex=sex, age_group=age)
            for limits in ("anderson2007", "isometric", "constant"):
                times = []
                for engine in ENGINES:
                    try:
                        r = th.solve(
                            subject,
                            engine=engine,
                            torque_limits=limits,
                            explain=False,
                            **GROUPS_CASE,
                            **ONE_GRID,
                        )
                        times.append(r.step_time)
                    except th.InfeasibleError:
                        times.append(None)
                    except th.ToppHumanError as exc:  # e.g. a fixed point that did not converge
                        times.append(type(exc).__name__)
                if any(not isinstance(t, float) for t in times):
                    if times == [None, None]:
                        verdict = "both no step"
                    elif all(isinstance(t, (str, type(None))) for t in times):
                        verdict = "neither found a step"
                    else:
                        verdict = "DISAGREE"
                    cells = [
                        "-" if t is None else t if isinstance(t, str) else f"{t:.6f}" for t in times
                    ]
                    row = f"| {sex} {age} | {limits} | {cells[0]} | {cells[1]} | {verdict} |"
                    lines.append(row)
                else:
                    rel = abs(times[1] - times[0]) / times[0]
                    lines.append(
                        f"| {sex} {age} | {limits} | {times[0]:.6f} | {times[1]:.6f} | {rel:.1e} |"
                    )
                print(lines[-1], file=sys.stderr, flush=True)
    return "\n".join(lines)


#: Timed runs per fixed point in the comparison (interleaved, so both see the same load).
FIXED_POINT_REPEATS = 11


def _emit(lines) -> str:
    """The table of ``lines``, printed to stderr as it is made (a long run shows progress)."""
    table = "\n".join(lines)
    print(table, file=sys.stderr, flush=True)
    return table


def _interleaved(variants: dict, repeats: int) -> tuple[dict, dict]:
    """Time the default solve with each variant's keywords, interleaved (one warm-up each) so
    that every variant sees the same load: (wall times per variant [s], last result)."""
    walls = {k: [] for k in variants}
    last = {}
    for kw in variants.values():  # warm-up
        th.solve(**CASE, **kw)
    for _ in range(repeats):
        for name, kw in variants.items():
            t0 = time.perf_counter()
            r = th.solve(**CASE, **kw)
            walls[name].append(time.perf_counter() - t0)
            last[name] = r
    return walls, last


def _fixed_points_table() -> str:
    """The default solve with each velocity fixed point, interleaved in one run."""
    walls, last = _interleaved(
        {fp: {"fixed_point": fp, **ONE_GRID} for fp in ("restriction", "tangent")},
        FIXED_POINT_REPEATS,
    )
    lines = [
        "| fixed point | median solve [s] | min [s] | max [s] | solves | passes [s] "
        "| dynamics + rows [s] | speed [km/h] |",
        "|---|---|---|---|---|---|---|---|",
    ]
    for fixed_point, w in walls.items():
        r = last[fixed_point]
        lines.append(
            f"| {fixed_point} | {statistics.median(w):.3f} | {min(w):.3f} | {max(w):.3f} | "
            f"{r.iterations} | {r.timings['passes']:.3f} | {r.timings['assembly']:.3f} | "
            f"{3.6 * r.average_speed:.6f} |"
        )
    a, b = last["restriction"], last["tangent"]
    lines.append("")
    lines.append(
        f"Step times differ by {abs(a.step_time - b.step_time) / b.step_time:.1e} (relative); "
        f"median ratio restriction / tangent "
        f"{statistics.median(walls['restriction']) / statistics.median(walls['tangent']):.2f}."
    )
    return _emit(lines)


def _grid_error_table() -> str:
    """The default solve with its grid-error estimate (the default) and without, and one
    solve on the doubled grid (the previous estimate's check), interleaved."""
    variants = {
        "grid_tolerance=1e-3 (default)": {},
        "grid_tolerance=None": ONE_GRID,
        "grid_tolerance=None, n_grid=200 (the doubled grid)": {"n_grid": 200, **ONE_GRID},
    }
    walls, last = _interleaved(variants, REPEATS)
    lines = [
        "| solve | median solve [s] | min [s] | max [s] | grids solved (stages) | result's stages "
        "| speed |",
        "|---|---|---|---|---|---|---|",
    ]
    for name, w in walls.items():
        r = last[name]
        grids = " + ".join(str(g) for g, _ in r.grid_speeds) or str(r.settings["n_grid"])
        lines.append(
            f"| {name} | {statistics.median(w):.3f} | {min(w):.3f} | {max(w):.3f} | {grids} | "
            f"{r.settings['n_grid']} | {r.speed_text()} |"
        )
    on, off, doubled = (statistics.median(w) for w in walls.values())
    a, b, _ = last.values()
    lines.append("")
    lines.append(
        f"The estimate adds {on - off:.3f} s ({100 * (on / off - 1):.0f} %) to the default "
        f"solve; the speeds differ by {abs(a.average_speed / b.average_speed - 1):.1e} "
        f"(relative). A check on the doubled grid (the estimate before its check grid had "
        f"2m + 1 stages per phase) would add the solve on 200 stages, {doubled:.3f} s "
        f"({100 * doubled / off:.0f} %)."
    )
    return _emit(lines)


#: Timed rounds of ``kept`` (each: both ways once).
KEPT_REPEATS = 21


def _kept_table() -> str:
    """The default solve with the phases of its body kept (every later solve of one body) and
    with them cleared before each solve (a body's first solve in a process, its path already
    fitted: the solve as it was before the phases were kept), interleaved."""
    from topp_human.solver import assembly

    walls = {"phases kept (a later solve of the body)": [], "phases cleared (its first solve)": []}
    speeds = {}
    th.solve(**CASE)
    for _ in range(KEPT_REPEATS):
        for name in walls:
            if name.startswith("phases cleared"):
                assembly._PREPARED.clear()
            t0 = time.perf_counter()
            r = th.solve(**CASE)
            walls[name].append(time.perf_counter() - t0)
            speeds[name] = r.average_speed
    lines = [
        "| solve | median solve [s] | min [s] | max [s] | speed [m/s] |",
        "|---|---|---|---|---|",
    ]
    for name, w in walls.items():
        lines.append(
            f"| {name} | {statistics.median(w):.3f} | {min(w):.3f} | {max(w):.3f} | "
            f"{speeds[name]!r} |"
        )
    kept, cleared = (statistics.median(w) for w in walls.values())
    lines.append("")
    lines.append(
        f"Keeping the phases saves {cleared - kept:.3f} s ({100 * (1 - kept / cleared):.0f} %) "
        f"of a later solve of the body; the speeds are equal: "
        f"{len(set(speeds.values())) == 1}."
    )
    return _emit(lines)


#: Timed rounds of ``compare`` (each round: every configuration once per tree; which tree
#: solves a configuration first alternates from round to round, so an even number of rounds
#: gives each tree the first turn equally often).
COMPARE_REPEATS = 6
#: ``compare``'s configurations: name -> (solve keywords, stages for the toppra baseline).
COMPARE_CASES = {
    "default (verified: 100 + check on 200)": ({}, 100),
    "one grid, 100 stages": (dict(grid_tolerance=None), 100),
    "one grid, 400 stages": (dict(grid_tolerance=None, n_grid=400), 400),
    "one grid, 1600 stages": (dict(grid_tolerance=None, n_grid=1600), 1600),
    "socp, one grid, 100 stages": (dict(engine="socp", grid_tolerance=None), 100),
    # the one-stage-set solves nearest issue 20's ratio target (``cost_floor.py nearest``)
    "limits at rest, one grid, 1600 stages": (
        dict(grid_tolerance=None, velocity_dependent=False, n_grid=1600),
        1600,
    ),
    "isometric limits, one grid, 1600 stages": (
        dict(grid_tolerance=None, torque_limits="isometric", n_grid=1600),
        1600,
    ),
}
#: People of ``compare``'s population cases (young men, the default body and options, the
#: study's default calibration ``"young"``; until 2026-12-24 these used ``"own"``): one case
#: with each tree's default way of solving a person (``monte_carlo.run``'s ``fast``: the full
#: solve since 2026-12-24, the fast path before), one with the fast path and its grid check
#: (as ``benchmarks/population.py``).
COMPARE_PEOPLE = 6

_WORKER = r"""
import json, statistics, sys, time
sys.path.insert(0, sys.argv[1])
sys.path.insert(0, sys.argv[1] + "/benchmarks")
import topp_human as th
try:
    from topp_human.studies import monte_carlo as P
except ImportError:  # a BASE from before the studies package
    from topp_human import population as P
import inspect
import solve as bench
path = th.step_path()
DEFAULT_FAST = inspect.signature(P.run).parameters["fast"].default
TEMPLATES = {}
def person(i, fast):
    group = ("male", "18-25")
    return {"sex": group[0], "age_group": group[1], "index": i,
            "parameters": P.draw(*group, i), "body": {"mass": 70.0, "height": 1.7},
            "calibration": "young", "options": {},
            "fast": DEFAULT_FAST if fast is None else fast}
for line in sys.stdin:
    cmd = json.loads(line)
    if cmd["what"] == "solve":
        t0 = time.perf_counter()
        r = th.solve(**cmd["kw"])
        wall = time.perf_counter() - t0
        out = {"wall": wall, "speed": r.average_speed, "step_time": r.step_time,
               "checks": [v for _, v in r.grid_speeds],
               "base": bench._toppra_baseline(path, cmd["n"]), "file": th.__file__}
    else:  # population: every person once, per-person times
        # each population case keeps its own templates (its anchors), as its own study would
        P._TEMPLATES = TEMPLATES.setdefault(bool(cmd["fast"]), {})
        walls, speeds = [], []
        for i in range(cmd["people"]):
            t0 = time.perf_counter()
            rec = P.solve_person(person(i, cmd["fast"]))
            walls.append(time.perf_counter() - t0)
            speeds.append(rec["speed [m/s]"])
        out = {"walls": walls, "speeds": speeds}
    print(json.dumps(out), flush=True)
"""


def _compare(base: str, only=(), people: int = COMPARE_PEOPLE) -> str:
    """This tree against the checkout at ``base``, interleaved in one run (module docstring).

    ``only``: the cases whose name contains one of these strings (all without); ``people``:
    the population case's people."""
    import json
    import os
    import subprocess

    here = str(Path(__file__).resolve().parent.parent)
    trees = {"before": str(Path(base).resolve()), "after": here}
    workers = {
        k: subprocess.Popen(
            [sys.executable, "-c", _WORKER, path],
            stdin=subprocess.PIPE,
            stdout=subprocess.PIPE,
            text=True,
            env={**os.environ, "PYTHONPATH": path},
        )  # fmt: skip
        for k, path in trees.items()
    }

    def ask(name, cmd):
        w = workers[name]
        w.stdin.write(json.dumps(cmd) + "\n")
        w.stdin.flush()
        return json.loads(w.stdout.readline())

    cmds = {k: {"what": "solve", "kw": kw, "n": n} for k, (kw, n) in COMPARE_CASES.items()}
    cmds["population, per person (the study's default)"] = {
        "what": "people", "people": people, "fast": None,
    }  # fmt: skip
    cmds["population, per person (fast path)"] = {"what": "people", "people": people, "fast": True}
    if only:
        cmds = {k: v for k, v in cmds.items() if any(o in k for o in only)}
    runs = {(k, t): [] for k in cmds for t in trees}
    for cmd in cmds.values():  # warm-up (and the population's templates)
        for t in trees:
            ask(t, cmd)
    for r in range(COMPARE_REPEATS):
        for c, (k, cmd) in enumerate(cmds.items()):
            # the first turn alternates: "before" always going first gave ratios of 1.04 and
            # 1.07 on the default with the same tree on both sides (a worker that has waited
            # while the other solved may start colder)
            for t in list(trees)[:: 1 if (r + c) % 2 == 0 else -1]:
                runs[k, t].append(ask(t, cmd))
                print(f"{k} {t}", file=sys.stderr, flush=True)
    for w in workers.values():
        w.stdin.close()
        w.wait()
    lines = [
        "| case | before: median [s] | min [s] | after: median [s] | min [s] "
        "| ratio before / after | mean before / after [s] | toppra seidel pass [s] "
        "| after / toppra | largest relative change of a speed |",
        "|---|---|---|---|---|---|---|---|---|---|",
    ]
    for k, cmd in cmds.items():
        b, a = runs[k, "before"], runs[k, "after"]
        if cmd["what"] == "solve":
            wb, wa = [r["wall"] for r in b], [r["wall"] for r in a]
            base_pass = statistics.median(r["base"] for r in b + a)
            pairs = [(x["speed"], y["speed"]) for x, y in zip(a, b, strict=True)]
            for x, y in zip(a, b, strict=True):  # the grid-error checks' speeds too
                pairs += list(zip(x["checks"], y["checks"], strict=True))
            tail = f"{base_pass:.4f} | {statistics.median(wa) / base_pass:.0f}"
        else:
            wb = [w for r in b for w in r["walls"]]
            wa = [w for r in a for w in r["walls"]]
            pairs = [(x, y) for r, q in zip(a, b, strict=True)
                     for x, y in zip(r["speeds"], q["speeds"], strict=True) if x and y]  # fmt: skip
            tail = "- | -"
        change = max((abs(x / y - 1) for x, y in pairs), default=float("nan"))
        mb, ma = statistics.median(wb), statistics.median(wa)
        means = f"{statistics.mean(wb):.3f} / {statistics.mean(wa):.3f}"
        cells = f"{mb:.3f} | {min(wb):.3f} | {ma:.3f} | {min(wa):.3f} | {mb / ma:.2f} | {means}"
        lines.append(f"| {k} | {cells} | {tail} | {change:.1e} |")
    return _emit(lines)


def _compare_section(table: str, base: str) -> str:
    """The docs' section of :func:`_compare`'s table."""
    return f"""
## Before and after (`python benchmarks/solve.py compare {base}`)

This tree ("after") against the checkout at `{base}` ("before"), {COMPARE_REPEATS} rounds
interleaved in one run after a warm-up of each (one worker process per tree). The verified
default is `solve()` as it stands (`grid_tolerance=1e-3`: 100 stages, then the grid-error check
on 200); "one grid" is `grid_tolerance=None`. "after / toppra": the median over one bare toppra
seidel pass on the same path and number of stages (the same workers). Population: the
population module's per-person solve (`solve_person`) for {COMPARE_PEOPLE} young men, every
person timed, as each tree's study solves a person by default, and by the fast path with its
grid check. The last column compares every speed of the
two trees, the grid-error checks' included.

{table}
"""


#: Headings of the page's sections that record earlier before/after runs: a fresh run keeps them.
HISTORY_HEADINGS = (
    "## Issue 20",
    "## Before and after issue 20",
    "## Two estimates corrected",
    "## The climb's three stops audited",
)


def _with_history(doc: str, old: str) -> str:
    """``doc`` with the history sections of the page ``old`` (:data:`HISTORY_HEADINGS`, in
    their order) inserted before its first section that is not one: the measured tables are
    written afresh, the records of earlier comparisons are not lost."""
    history, keep = [], False
    for line in old.splitlines(keepends=True):
        if line.startswith("## "):
            keep = line.startswith(HISTORY_HEADINGS)
        if keep:
            history.append(line)
    if not history:
        return doc
    lines = doc.splitlines(keepends=True)
    fresh = [i for i, line in enumerate(lines) if line.startswith("## ")]
    first = next((i for i in fresh if not lines[i].startswith(HISTORY_HEADINGS)), len(lines))
    block = "".join(history).rstrip("\n") + "\n\n"
    return "".join(lines[:first]) + block + "".join(lines[first:])


def _checkout(base: str) -> str:
    """``base`` if it is a checkout of the project (a folder with ``topp_human/`` and
    ``benchmarks/solve.py``); else exits with what to pass instead."""
    root = Path(base)
    if (
        not (root / "topp_human" / "__init__.py").is_file()
        or not (root / "benchmarks" / "solve.py").is_file()
    ):
        sys.exit(
            f"BASE = {base!r} is not a checkout of topp_human (a folder holding topp_human/ and "
            "benchmarks/solve.py). Pass a folder, not a git ref: for example "
            "`git worktree add --detach /tmp/base main`, then `compare /tmp/base`."
        )
    return base


def main() -> int:
    if sys.argv[1:2] in (["-h"], ["--help"], ["help"]):
        print(__doc__)
        return 0
    if sys.argv[1:2] == ["compare"]:
        if len(sys.argv) < 3:
            sys.exit("compare needs BASE, the folder of another checkout (see --help).")
        _checkout(sys.argv[2])
        extra = sys.argv[3:]
        people = [int(a.split("=", 1)[1]) for a in extra if a.startswith("people=")]
        only = tuple(a for a in extra if not a.startswith("people="))
        print(_compare(sys.argv[2], only, *people[-1:]))
        return 0
    if sys.argv[1:] == ["fixed-points"]:
        print(_fixed_points_table())
        return 0
    if sys.argv[1:] == ["grid-error"]:
        print(_grid_error_table())
        return 0
    if sys.argv[1:] == ["kept"]:
        print(_kept_table())
        return 0
    if len(sys.argv) > 2:
        sys.exit(f"unexpected arguments {sys.argv[2:]} (see --help).")
    base = _checkout(sys.argv[1]) if len(sys.argv) == 2 else None
    compare = "" if base is None else _compare_section(_compare(base), base)
    path = th.step_path(step_length=CASE.get("step_length"))
    rows = []
    for engine in ENGINES:
        for n in GRIDS:
            try:
                th.solve(engine=engine, n_grid=n, **CASE, **ONE_GRID)  # warm-up
            except th.ToppHumanError as exc:  # a configuration without a step: a row saying so
                rows.append((engine, n, type(exc).__name__))
                print(f"{engine:7s} N={n:5d} {type(exc).__name__}: {exc}", file=sys.stderr)
                continue
            walls, parts, base = [], [], []
            for _ in range(REPEATS):
                t0 = time.perf_counter()
                r = th.solve(engine=engine, n_grid=n, **CASE, **ONE_GRID)
                walls.append(time.perf_counter() - t0)
                parts.append(dict(r.timings))
                base.append(_toppra_baseline(path, n))
            tracemalloc.start()
            th.solve(engine=engine, n_grid=n, **CASE, **ONE_GRID)
            peak = tracemalloc.get_traced_memory()[1] / 2**20
            tracemalloc.stop()
            med = {k: statistics.median(p[k] for p in parts) for k in parts[0]}
            wall = statistics.median(walls)
            rows.append(
                (
                    engine,
                    n,
                    wall,
                    med,
                    r.iterations,
                    peak,
                    statistics.median(base),
                    r.average_speed * 3.6,
                )
            )
            print(f"{engine:7s} N={n:5d} median {wall:.3f} s", file=sys.stderr, flush=True)
    head = (
        "| engine | N | median solve [s] | path [s] | dynamics + rows [s] | passes / SOCP [s] "
        "| result + verify [s] | iterations | peak memory [MiB] | toppra seidel pass [s] "
        "| ratio | speed [km/h] |\n|---|---|---|---|---|---|---|---|---|---|---|---|"
    )
    lines = [head]
    for row in rows:
        if len(row) == 3:
            engine, n, error = row
            lines.append(f"| {engine} | {n} | {error} |" + " - |" * 9)
            continue
        engine, n, wall, med, it, peak, base, speed = row
        lines.append(
            f"| {engine} | {n} | {wall:.3f} | {med['path']:.3f} | {med['assembly']:.3f} | "
            f"{med['passes']:.3f} | {med['result']:.3f} | {it} | {peak:.1f} | {base:.4f} | "
            f"{wall / base:.0f} | {speed:.4f} |"
        )
    table = "\n".join(lines)
    print(table)
    fixed_points = _fixed_points_table()
    grid = _grid_error_table()
    groups = _groups_table()
    print(groups)
    doc = f"""# Benchmarks

Measured by `python benchmarks/solve.py` on {datetime.date.today().isoformat()},
{platform.machine()} machine with {len(__import__("os").sched_getaffinity(0))} cores,
Python {platform.python_version()}; a shared machine, so treat differences below ~20 % as noise.
{compare}
Case: the default solve: default subject at the pattern's own step length (0.706 m), Anderson
limits (velocity fixed point), periodic step, one solve on N stages (`grid_tolerance=None`;
the default's grid-error estimate, a second solve on its check grid of 2m + 1 stages per phase,
is measured below).
Median of {REPEATS} runs after a warm-up. "dynamics + rows" is the equations of motion and the
constraint rows of every fixed-point iteration; "passes / SOCP" the TOPP-RA passes (periodic
search included) or the clarabel solves; "result + verify" building the Result and re-checking it
between grid points. Ratio: our full solve over one bare toppra seidel pass (joint velocity and
acceleration limits) on the same path and grid, measured in the same run.

{table}

## The two velocity fixed points (the default solve)

The default solve with `fixed_point="restriction"` (every iterate a verified step, the default)
and with `fixed_point="tangent"` (the earlier tangent iteration), {FIXED_POINT_REPEATS} runs each,
interleaved after one warm-up each. "solves": the fixed point's solves (static, start and climb
iterations; static and tangent iterations).

{fixed_points}

## The grid-error estimate (the default solve)

The default solve (`grid_tolerance=1e-3`: the solve on 100 stages, 24 / 26 / 49 per phase, then
its check on 49 / 53 / 99, docs/theory.md "Grid error") against one solve on the default grid
(`grid_tolerance=None`) and one on the doubled grid, {REPEATS} runs each, interleaved after one
warm-up each.

{grid}

## Both engines for the six Anderson groups (default grid, D_s = 0.6 m)

One solve per group, limit model and engine (70 kg, 1.70 m, `n_grid` default, no grid-error
check); "no step" means
both engines raise `InfeasibleError`. The relative difference is between the two step times.

{groups}
"""
    out = Path(__file__).resolve().parent.parent / "docs" / "benchmarks.md"
    out.write_text(_with_history(doc, out.read_text() if out.exists() else ""))
    print(f"wrote {out}", file=sys.stderr)
    return 0


if __name__ == "__main__":
    sys.exit(main())
