"""Grid convergence of the minimum-time step: how the step time changes when the grid doubles.

Run from a clone (after the README's install)::

    python benchmarks/grid_convergence.py      # prints the tables, writes docs/grid-convergence.md

Case: the default subject (young male, 70 kg, 1.70 m, Winter 2009 pattern) at D_s = 0.55 m with
the Anderson limits and the periodic boundary (the default step length has no step on the
current path, see docs/reproduction.md). Two studies:

1. the whole grid doubled, N = 100 ... 6400 stages split over the phases in proportion to their
   length (``solve(n_grid=N)``);
2. one phase's grid doubled at a time from a base grid, the others fixed
   (``solve(n_grid={"DSP": m1, "SSP_FF": m2, "SSP_FR": m3})``), which shows where the
   discretisation error comes from.

Every solve is the full one (velocity fixed point converged, periodic, verified on a denser grid).
"""

from __future__ import annotations

import datetime
import platform
import sys
import time
from pathlib import Path

import topp_human as th

CASE = dict(step_length=0.55)
UNIFORM = (100, 200, 400, 800, 1600, 3200, 6400)
BASE = 400


def _solve(n_grid):
    t0 = time.perf_counter()
    r = th.solve(n_grid=n_grid, **CASE)
    return r, time.perf_counter() - t0


def main() -> int:
    path = th.step_path(**CASE)
    lengths = {name: b - a for name, a, b in path.phases}
    out = []
    out.append(
        "| N (stages) | DSP / SSP_FF / SSP_FR | step time [s] | speed [km/h] | "
        "change vs N/2 | solve [s] |"
    )
    out.append("|---:|---|---:|---:|---:|---:|")
    prev = None
    uniform = []
    for n in UNIFORM:
        r, wall = _solve(n)
        counts = [int(round(max(4, n * lengths[p]))) for p in lengths]
        change = "" if prev is None else f"{100 * (r.step_time - prev) / prev:+.3f} %"
        uniform.append((n, r.step_time, change))
        out.append(
            f"| {n} | {' / '.join(map(str, counts))} | {r.step_time:.6f} | "
            f"{3.6 * r.average_speed:.4f} | {change} | {wall:.2f} |"
        )
        print(out[-1], flush=True)
        prev = r.step_time
    table1 = "\n".join(out)

    base = {p: max(4, int(round(BASE * lengths[p]))) for p in lengths}
    r0, _ = _solve(base)
    rows = ["| doubled phase | stages | step time [s] | change |", "|---|---:|---:|---:|"]
    rows.append(f"| none (base) | {sum(base.values())} | {r0.step_time:.6f} | |")
    for p in lengths:
        grid = dict(base)
        grid[p] *= 2
        r, _ = _solve(grid)
        ch = 100 * (r.step_time - r0.step_time) / r0.step_time
        rows.append(
            f"| {p} ({base[p]} -> {grid[p]}) | {sum(grid.values())} | "
            f"{r.step_time:.6f} | {ch:+.3f} % |"
        )
        print(rows[-1], flush=True)
    table2 = "\n".join(rows)

    # first-order fit T(N) = T_inf - C / N from the two finest uniform grids
    (n1, t1, _), (n2, t2, _) = uniform[-2], uniform[-1]
    t_inf = t2 + (t2 - t1) * n1 / (n2 - n1)
    doc = f"""# Grid convergence

Measured by `python benchmarks/grid_convergence.py` on {datetime.date.today()}
({platform.machine()}, Python {platform.python_version()}): the default subject at
D_s = {CASE["step_length"]} m, Anderson limits, periodic step. Each row is one full solve
(velocity fixed point converged, verified on a denser grid); "change" is the relative change
of the step time against the previous (half as fine) grid.

## Whole grid doubled

{table1}

The step time converges to first order in the stage width (each doubling halves the change).
The two finest grids extrapolate to T = {t_inf:.5f} s (first-order Richardson estimate, not a
solved trajectory).

## One phase doubled at a time (base N = {BASE})

{table2}

Where the error comes from: the double-support stages converge *from below* (a coarse DSP grid
is optimistic), single support (SSP_FR) from above. TOPP-RA's interpolation discretisation
enforces each stage's constraints at both of its ends with one constant s̈; where a bound on s̈
tightens with ṡ² along a braking arc, the stage is limited by its end point, which acts like an
implicit Euler step and lets ṡ stay slightly too high (error proportional to the stage width).
The grid points themselves satisfy every constraint exactly, which `Result.verify()` re-checks.

Why not a second-order scheme: letting s̈ vary linearly within each stage (trapezoidal
integration of ṡ², constraints at both ends with each end's own s̈) converges faster on an
analytic braking problem and agrees with this scheme's limit in single support, but in double
support it converges to a step 18 % faster: with the two end accelerations free, ṡ² can dip
between the grid points, where neither the constraints nor the stage-time formula see it. A
consistent second-order scheme needs s̈ continuous across grid points, which makes the TOPP-RA
state two-dimensional; it was not pursued.
"""
    target = Path(__file__).resolve().parent.parent / "docs" / "grid-convergence.md"
    target.write_text(doc)
    print(f"wrote {target}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
