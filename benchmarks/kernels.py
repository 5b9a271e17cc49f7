"""The compiled kernels against their pure-Python twins, alternately in one process.

Run from the repository root, after the README's install (a few minutes on 2 cores)::

    python benchmarks/kernels.py [ROUNDS] [PEOPLE]
    python benchmarks/kernels.py step [ROUNDS] [PEOPLE]   # the 14th step's kernels alone
    python benchmarks/kernels.py floor [PEOPLE]    # DAQP's own share of a population person
    python benchmarks/kernels.py instructions      # instruction counts (valgrind; ~15 min)
    python benchmarks/kernels.py instructions step # the same, this step's kernels alone

Each round solves every case twice, once with the compiled kernels
(:mod:`topp_human.compiled_kernels`) and once with their twins (``TOPP_HUMAN_KERNELS=python``'s
implementation), the order alternating from round to round, so that both see the same load
of a shared machine and the same warm caches. The cases: the default verified solve, one grid
of 100 stages, one of 1600, and a population person (the first PEOPLE young men of the
population's draws, default 6, each solved as the study solves a person). ROUNDS defaults to
9. Printed: the median and minimum of each implementation, their ratio, the medians' ratio to
a bare toppra seidel pass on the case's grid (``solve.py``'s baseline, measured in the same
run), and whether every speed and step time is the same float both ways.

``step``: the same rounds, the compiled kernels all against the compiled kernels without the
fourteenth step's three (:data:`STEP`: the point polygons' row segments and their ends, the
stage polygons' section points, and their hulls and end polygons as tuples, whose twins run
instead): that step's own gain, measured side by side.

``floor``: what the population target leaves the rest of a person's solve while the stage LPs
stay DAQP's (their answers are the results). Every DAQP call of the first PEOPLE young men's
solves (default 12) is captured (its c, G, h), then solved again by ``daqp.solve`` alone, on
arrays built beforehand in the layout of ``DAQPBackend.solve_raw`` (only the copies of the
bounds that DAQP writes into made in the timed loop), 5 rounds; printed: the LPs per person and
DAQP's time per person (medians and ranges), and per LP.

``instructions``: the instructions one solve executes with each implementation, counted by
valgrind's callgrind (repeatable whatever the machine's load; valgrind must be installed).
Each count is a fresh process run under callgrind with ``TOPP_HUMAN_KERNELS`` set: it imports
the package and solves once to warm up, then N more times; the difference between N and 0
over N is one solve's count. The default verified solve with N = 2, and young men 1 to 4 of the
population (person 0 the warm-up) with N = 4. ``instructions step`` counts the compiled kernels
against the same without the fourteenth step's (as ``step`` times them).
"""

from __future__ import annotations

import statistics
import sys
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))
sys.path.insert(0, str(Path(__file__).resolve().parent.parent))

import solve as bench  # noqa: E402 (the toppra baseline of benchmarks/solve.py)

CASES = {
    "default (verified: 100 + check on 200)": ({}, 100),
    "one grid, 100 stages": (dict(grid_tolerance=None), 100),
    "one grid, 1600 stages": (dict(grid_tolerance=None, n_grid=1600), 1600),
}


def _use(compiled: bool, versus: str = "twins") -> None:
    """Run the compiled kernels (True) or, with ``versus`` "twins", their twins (False) from
    now on; with ``versus`` "step", False is the compiled kernels but the fourteenth step's
    (:data:`STEP`), whose twins run."""
    from topp_human import kernels
    from topp_human.constraints import torque
    from topp_human.solver import projection

    use = kernels.compiled() if compiled or versus == "step" else None
    projection._bind(use)
    torque._bind(use)
    if not compiled and versus == "step":
        for name, twin in STEP.items():
            setattr(projection, name, getattr(projection, twin))


#: The fourteenth step's kernels: the binding in ``projection`` and the twin it replaces.
STEP = {
    "_ends": "_ends_python",
    "_section_points": "_section_points_python",
    "_stage_parts": "_stage_parts_python",
}


def _people(n):
    from topp_human.studies import monte_carlo as M

    return [
        {"sex": "male", "age_group": "18-25", "index": i, "parameters": M.draw("male", "18-25", i),
         "body": {"mass": 70.0, "height": 1.7}, "calibration": "young", "options": {},
         "fast": False}
        for i in range(n)
    ]  # fmt: skip


def main(rounds: int = 9, people: int = 6, versus: str = "twins") -> None:
    import topp_human as th
    from topp_human import kernels
    from topp_human.studies import monte_carlo as M

    if kernels.compiled() is None:
        raise SystemExit(
            "the compiled kernels are not built here (topp_human.kernels.KERNELS is "
            f'{kernels.KERNELS!r}): install as the README says (pip install -e ".[dev]")'
        )
    path = th.step_path()
    crowd = _people(people)

    def run(name, compiled):
        _use(compiled, versus)
        if name == "population":
            out = []
            for rec in crowd:
                t0 = time.perf_counter()
                r = M.solve_person(rec)
                t = time.perf_counter() - t0
                out.append((t, (r.get("speed [m/s]"), r.get("step time [s]"))))
            return out
        kw, _ = CASES[name]
        t0 = time.perf_counter()
        r = th.solve(**kw)
        return [(time.perf_counter() - t0, (r.average_speed, r.step_time))]

    names = [*CASES, "population"]
    times = {(n, c): [] for n in names for c in (True, False)}
    values = {}
    for n in names:  # warm-up (and the population's templates)
        for c in (True, False):
            run(n, c)
    passes = {n: [] for n in CASES}
    for r in range(rounds):
        for j, n in enumerate(names):
            order = (True, False) if (r + j) % 2 == 0 else (False, True)
            for c in order:
                out = run(n, c)
                times[(n, c)].extend(t for t, _ in out)
                values.setdefault((n, c), [v for _, v in out])
            if n in CASES:
                passes[n].append(bench._toppra_baseline(path, CASES[n][1]))
    _use(True)
    other = "twins" if versus == "twins" else "without the step's kernels"
    lines = [
        f"| case | compiled: median [ms] | min [ms] | {other}: median [ms] | min [ms] | "
        f"{other} / compiled | compiled / toppra pass | {other} / toppra pass "
        "| the same floats |",
        "|---|---|---|---|---|---|---|---|---|",
    ]
    for n in names:
        a, b = times[(n, True)], times[(n, False)]
        ma, mb = statistics.median(a), statistics.median(b)
        if n in CASES:
            tp = statistics.median(passes[n])
            ratios = f"{ma / tp:.0f} | {mb / tp:.0f}"
        else:
            ratios = "- | -"
        label = n if n in CASES else f"population, per person ({people} young men)"
        same = "yes" if values[(n, True)] == values[(n, False)] else "NO"
        lines.append(
            f"| {label} | {1e3 * ma:.1f} | {1e3 * min(a):.1f} | {1e3 * mb:.1f} | "
            f"{1e3 * min(b):.1f} | {mb / ma:.2f} | {ratios} | {same} |"
        )
    print("\n".join(lines))


def floor(people: int = 12, rounds: int = 5) -> None:
    import daqp
    import numpy as np

    from topp_human.solver import backends as B
    from topp_human.studies import monte_carlo as M

    crowd = _people(people)
    M.solve_person(crowd[0])  # warm-up (the population's templates)
    captured = {i: [] for i in range(people)}
    who = [0]
    original = B.DAQPBackend.solve_raw

    def capture(self, c, G, h):
        captured[who[0]].append((c.copy(), G.copy(), h.copy()))
        return original(self, c, G, h)

    B.DAQPBackend.solve_raw = capture
    try:
        for i, rec in enumerate(crowd):
            who[0] = i
            M.solve_person(rec)
    finally:
        B.DAQPBackend.solve_raw = original
    built = {}
    for i, lps in captured.items():
        built[i] = []
        for c, G, h in lps:  # solve_raw's layout: the box first, the rows without lower bounds
            m, n = G.shape
            upper = np.concatenate((np.full(n, B.LP_BOX), h))
            lower = np.full(n + m, -B.DAQP_NO_BOUND)
            lower[:n] = -B.LP_BOX
            built[i].append((np.zeros((n, n)), c, G, upper, lower, np.zeros(n + m, dtype=np.intc)))
    spent = {i: [] for i in built}
    options = B.DAQPBackend.options
    for _ in range(rounds):
        for i, lps in built.items():
            t0 = time.perf_counter()
            for H, c, G, u, lo, s in lps:  # (DAQP writes into its bounds: fresh copies)
                daqp.solve(H, c, G, u.copy(), lo.copy(), s.copy(), **options)
            spent[i].append(time.perf_counter() - t0)
    counts = [len(captured[i]) for i in range(people)]
    per = [statistics.median(spent[i]) for i in range(people)]
    print(f"stage LPs by DAQP per person: median {statistics.median(counts):.0f} "
          f"({min(counts)} to {max(counts)})")  # fmt: skip
    print(f"DAQP's time per person: median {1e3 * statistics.median(per):.1f} ms "
          f"({1e3 * min(per):.1f} to {1e3 * max(per):.1f} ms)")  # fmt: skip
    print(f"per LP: {1e6 * sum(per) / sum(counts):.1f} us")


def _counted(case: str, n: int, versus: str = "twins") -> None:
    """The process that ``instructions`` counts: a warm-up solve, then n more (with ``versus``
    "step", the compiled kernels without the fourteenth step's)."""
    import topp_human as th
    from topp_human.studies import monte_carlo as M

    if versus == "step":
        _use(False, "step")
    if case == "default":
        for _ in range(n + 1):
            th.solve()
    else:
        for rec in _people(n + 1):
            M.solve_person(rec)


def instructions(versus: str = "twins") -> None:
    import os
    import re
    import subprocess

    here = str(Path(__file__).resolve())
    repeats = {"default": 2, "population": 4}

    def count(case, n, choice):
        kernels = "compiled" if choice == "step" else choice
        proc = subprocess.run(
            ["valgrind", "--tool=callgrind", "--callgrind-out-file=/dev/null", sys.executable,
             here, "_counted", case, str(n), "step" if choice == "step" else "twins"],
            env={**os.environ, "TOPP_HUMAN_KERNELS": kernels}, capture_output=True, text=True,
            check=True,
        )  # fmt: skip
        return int(re.search(r"Collected : (\d+)", proc.stderr).group(1))

    other, label_other = ("python", "twins") if versus == "twins" else ("step", "without the step")
    lines = [
        f"| case | {label_other} [10⁹ instructions] | compiled [10⁹ instructions] "
        f"| {label_other} / compiled |",
        "|---|---|---|---|",
    ]
    for case, n in repeats.items():
        per = {}
        for choice in (other, "compiled"):
            per[choice] = (count(case, n, choice) - count(case, 0, choice)) / n
        label = "default verified solve" if case == "default" else "population person"
        lines.append(
            f"| {label} (N = {n}) | {per[other] / 1e9:.3f} | {per['compiled'] / 1e9:.3f} | "
            f"{per[other] / per['compiled']:.2f} |"
        )
    print("\n".join(lines))


if __name__ == "__main__":
    if sys.argv[1:2] == ["floor"]:
        floor(*[int(a) for a in sys.argv[2:3]])
    elif sys.argv[1:2] == ["instructions"]:
        instructions(*sys.argv[2:3])
    elif sys.argv[1:2] == ["_counted"]:
        _counted(sys.argv[2], int(sys.argv[3]), *sys.argv[4:5])
    elif sys.argv[1:2] == ["step"]:
        main(*[int(a) for a in sys.argv[2:4]], versus="step")
    else:
        main(*[int(a) for a in sys.argv[1:3]])
