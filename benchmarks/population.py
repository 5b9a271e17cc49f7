"""Population benchmark: the per-person cost of the fast path beside the full solve.

Run from the repository root (a few minutes on 2 cores)::

    PYTHONPATH=. python benchmarks/population.py [N] > docs/population-benchmark.txt

1. In this process, for N people of the young men (default body, default grid, the pattern's
   own step length, the study's default calibration ``"young"``): each person solved by
   :func:`topp_human.studies.monte_carlo.solve_person` (the shared step problem and the fast
   path, the full solve where it does not apply) and, in the same run, by
   :func:`topp_human.solve` of the same person (the same strength, calibration included:
   :func:`topp_human.studies.monte_carlo.person_strength` with the same ``calibration``).
   Reported: the median cost per person of both, over all people and over those the fast path
   solved, the largest speed difference between the two and their agreement on step or no step.
   (Until 2026-12-24 the full solve's strength was built with the default calibration while
   the fast path's was ``"own"``: two different people, hence the 27-of-40 agreement and the
   12 % speed differences of that re-run.)
2. :func:`topp_human.studies.population` on a LocalCluster with 1 and 2 workers: people per
   second, with and without the cluster's start and the workers' first (template) solves.

``python benchmarks/population.py modes N [SEX,AGE]`` times instead the study's two ways of
solving a person, each in a fresh process of its own as a study's worker runs it (every person
once, in order, by :func:`topp_human.studies.monte_carlo.solve_person`): ``fast=False`` (the
study's default since 2026-12-24, :func:`topp_human.solve` per person) and ``fast=True`` (the
shared problem's fast path first); it prints the median and mean per person of each.
"""

from __future__ import annotations

import sys
import time

import numpy as np

#: The calibration of both solves (the study's default).
CALIBRATION = "young"


def main(n: int = 40) -> None:
    import topp_human
    from topp_human import studies
    from topp_human.studies import monte_carlo as P

    group = ("male", "18-25")
    body = {"mass": 70.0, "height": 1.7}
    rows = []
    P.solve_person(  # build the shared problem and the mean's anchor step first
        {
            "sex": group[0],
            "age_group": group[1],
            "index": 0,
            "parameters": {},
            "body": body,
            "calibration": CALIBRATION,
            "options": {},
            "fast": True,
        }  # fmt: skip
    )
    for i in range(n):
        params = P.draw(*group, i)
        task = {"sex": group[0], "age_group": group[1], "index": i, "parameters": params,
                "body": body, "calibration": CALIBRATION, "options": {},
                "fast": True}  # fmt: skip
        t0 = time.perf_counter()
        rec = P.solve_person(task)
        t_fast = time.perf_counter() - t0
        strength = P.person_strength(*group, params, calibration=CALIBRATION, **body)
        subject = P.with_strength(topp_human.Subject(**body, sex=group[0], age_group=group[1]),
                                  strength)  # fmt: skip
        t0 = time.perf_counter()
        try:
            v_full = topp_human.solve(subject, explain=False).average_speed
            status = "ok"
        except topp_human.ToppHumanError as exc:
            v_full, status = None, type(exc).__name__
        t_full = time.perf_counter() - t0
        rows.append((rec["status"], rec["solved by"], rec["speed [m/s]"], t_fast, status, v_full,
                     t_full))  # fmt: skip
    fast = np.array([r[3] for r in rows])
    full = np.array([r[6] for r in rows])
    on_fast = np.array([r[1] == "fast path" for r in rows])
    diffs = [abs(r[2] - r[5]) / r[5] for r in rows if r[2] is not None and r[5] is not None]
    agree = sum(1 for r in rows if (r[2] is None) == (r[5] is None))
    print(f"# population benchmark: {n} young men, default grid and step length, "
          f"calibration={CALIBRATION!r} in both solves")  # fmt: skip
    print(f"statuses: { {s: sum(1 for r in rows if r[0] == s) for s in {r[0] for r in rows}} }")
    by = {b: sum(1 for r in rows if r[1] == b) for b in {r[1] for r in rows}}
    print(f"solved by the fast path: {int(on_fast.sum())} of {n}; solved by: {by}")
    print(
        f"per person, median [s]: shared problem + fast path {np.median(fast):.4f}, "
        f"full solve {np.median(full):.4f} (ratio {np.median(full) / np.median(fast):.1f})"
    )
    if on_fast.any():
        print(
            f"  people on the fast path: {np.median(fast[on_fast]):.4f} against "
            f"{np.median(full[on_fast]):.4f} for their full solves"
        )
    print(
        f"  the others (fast proof or full solve): {np.median(fast[~on_fast]):.4f} "
        f"against {np.median(full[~on_fast]):.4f}"
        if (~on_fast).any()
        else ""
    )
    print(
        f"largest relative speed difference fast vs full: {max(diffs, default=0.0):.2e}; "
        f"step / no step agree for {agree} of {n}"
    )
    for i, r in enumerate(rows):
        if (r[2] is None) != (r[5] is None) or (
            r[2] is not None and abs(r[2] - r[5]) > 1e-6 * r[5]
        ):
            print(f"  person {i}: {r[0]} by {r[1]} ({r[2]}) against the full solve's {r[4]} "
                  f"({r[5]})")  # fmt: skip
    for workers in (1, 2):
        t0 = time.perf_counter()
        table = studies.population(*group, n=n, seed=1, n_workers=workers, progress=False)
        wall = time.perf_counter() - t0
        solve = sum(r["solve time [s]"] for r in table.records)
        print(
            f"{workers} worker(s): {n} people in {wall:.1f} s = {n / wall:.2f} people/s "
            f"(cluster start and templates included); sum of solve times {solve:.1f} s"
        )


_MODE = r"""
import json, statistics, sys, time
from topp_human.studies import monte_carlo as P
fast, n, group = sys.argv[1] == "fast", int(sys.argv[2]), tuple(sys.argv[3].split(","))
def task(i):
    return {"sex": group[0], "age_group": group[1], "index": i, "parameters": P.draw(*group, i),
            "body": {"mass": 70.0, "height": 1.7}, "calibration": "young", "options": {},
            "fast": fast}
P.solve_person(task(0))  # the worker's first solve (imports; with fast, its shared problem)
walls = []
for i in range(n):
    t0 = time.perf_counter()
    P.solve_person(task(i))
    walls.append(time.perf_counter() - t0)
print(json.dumps(walls))
"""


def modes(n: int, group: str = "male,18-25") -> None:
    """The study's two ways of solving a person, each in its own process (module docstring)."""
    import json
    import statistics
    import subprocess

    print(f"# {n} people of {group}, each solved once by solve_person (its own process per mode)")
    for mode in ("full", "fast"):
        out = subprocess.run(
            [sys.executable, "-c", _MODE, mode, str(n), group],
            capture_output=True, text=True, check=True,
        )  # fmt: skip
        walls = json.loads(out.stdout.strip().splitlines()[-1])
        label = "fast=False (topp_human.solve)" if mode == "full" else "fast=True (fast path)"
        print(f"{label}: median {statistics.median(walls):.3f} s, mean "
              f"{statistics.mean(walls):.3f} s per person")  # fmt: skip


if __name__ == "__main__":
    if sys.argv[1:2] == ["modes"]:
        modes(int(sys.argv[2]) if len(sys.argv) > 2 else 40, *sys.argv[3:4])
    else:
        main(int(sys.argv[1]) if len(sys.argv) > 1 else 40)
