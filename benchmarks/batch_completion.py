"""A full pass's stage solutions completed all at once, against each as it is taken.

Run from the repository root (about three minutes on 2 cores)::

    python benchmarks/batch_completion.py [ROUNDS]

A full forward pass (the one whose stage solutions a solve keeps: d and the free contact-force
components, besides u) used to complete each polygon step as it took it
(``passes._polygon_y``, a few dozen Python operations per stage). Since issue 20's eleventh
step it takes its steps as the periodic search does, u alone, and completes all of them at
once after the pass (``passes._polygon_ys``: the same floating-point operations, on arrays).
``passes.BATCH_COMPLETION = False`` gives the old way. Both are run here in one process,
alternately, ROUNDS times (default 7) on each case:

* the default verified solve (100 stages, the grid-error check on 203);
* the ten young men the population study draws first (``monte_carlo.solve_person``, the
  study's default full solve, the default body, calibration ``"young"``; one of them has no
  step, proven), each timed.

Prints the median and minimum time per solve of each way and their ratio, the time inside the
completion itself (the batch, or the stage-by-stage completions) per solve, and whether every
speed, step time and grid-error speed is the same in both ways, bit for bit.
"""

from __future__ import annotations

import statistics
import sys
import time

import topp_human as th
from topp_human.solver import passes
from topp_human.studies import monte_carlo as P

PEOPLE = 10


def person(i):
    return {"sex": "male", "age_group": "18-25", "index": i,
            "parameters": P.draw("male", "18-25", i), "body": {"mass": 70.0, "height": 1.7},
            "calibration": "young", "options": {}, "fast": False}  # fmt: skip


class Timer:
    """Seconds spent inside the wrapped completion functions (the batch, or stage by stage)."""

    def __init__(self):
        self.seconds = 0.0
        self._ys, self._step = passes._polygon_ys, passes._complete_step

    def _wrap(self, f):
        def timed(*args):
            t0 = time.perf_counter()
            try:
                return f(*args)
            finally:
                self.seconds += time.perf_counter() - t0

        return timed

    def __enter__(self):
        passes._polygon_ys = self._wrap(self._ys)
        passes._complete_step = self._wrap(self._step)
        return self

    def __exit__(self, *exc):
        passes._polygon_ys, passes._complete_step = self._ys, self._step


def run(case, batch):
    """(seconds, seconds in completion, the numbers compared) of one case in one way."""
    passes.BATCH_COMPLETION = batch
    try:
        with Timer() as timer:
            t0 = time.perf_counter()
            if case == "default":
                r = th.solve()
                numbers = (r.average_speed, r.step_time, r.grid_speeds)
            else:
                rec = P.solve_person(person(case))
                numbers = (rec["speed [m/s]"], rec["step time [s]"], rec["grid error [-]"])
            wall = time.perf_counter() - t0
        return wall, timer.seconds, numbers
    finally:
        passes.BATCH_COMPLETION = True


def main(rounds: int) -> None:
    cases = ["default", *range(PEOPLE)]
    for case in cases:  # warm-up (paths, kept phases, the population's templates)
        run(case, True)
    runs = {(c, b): [] for c in cases for b in (True, False)}
    for _ in range(rounds):
        for case in cases:
            for batch in (False, True):
                runs[case, batch].append(run(case, batch))
    same = all(
        r[2] == q[2] for c in cases for r, q in zip(runs[c, True], runs[c, False], strict=True)
    )
    print(f"{rounds} rounds, both ways alternately in one process")
    print()
    print("| case | each as taken: median [s] | min [s] | all at once: median [s] | min [s] "
          "| ratio | completion, each as taken [ms] | completion, all at once [ms] |")  # fmt: skip
    print("|---|---|---|---|---|---|---|---|")
    groups = {"default verified solve": ["default"], "population, per person": cases[1:]}
    for name, members in groups.items():
        old = [r for c in members for r in runs[c, False]]
        new = [r for c in members for r in runs[c, True]]
        mo, mn = statistics.median(r[0] for r in old), statistics.median(r[0] for r in new)
        co = 1e3 * statistics.median(r[1] for r in old)
        cn = 1e3 * statistics.median(r[1] for r in new)
        print(f"| {name} | {mo:.3f} | {min(r[0] for r in old):.3f} | {mn:.3f} | "
              f"{min(r[0] for r in new):.3f} | {mo / mn:.2f} | {co:.1f} | {cn:.1f} |")  # fmt: skip
    print()
    print(f"every speed, step time and grid-error figure the same bit for bit: {same}")


if __name__ == "__main__":
    main(int(sys.argv[1]) if len(sys.argv) > 1 else 7)
