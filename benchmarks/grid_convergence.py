"""Grid convergence of the minimum-time step: how the speed changes when the grid doubles.

Run from a clone (after the README's install)::

    python benchmarks/grid_convergence.py      # prints the tables, writes docs/grid-convergence.md

Cases: the default solve (the default subject, young male, 70 kg, 1.70 m, Winter 2009 pattern,
at the pattern's own step length, 0.706 m) with Anderson, isometric and constant-envelope
limits; the paper's flat rear toe; and the male >65 at D_s = 0.6 m. Two studies:

1. the whole grid doubled, N = 25 ... 1600 stages split over the phases in proportion to their
   length (``solve(n_grid=N)``);
2. one phase's grid doubled at a time from the default grid, the others fixed
   (``solve(n_grid={"DSP": m1, "SSP_FF": m2, "SSP_FR": m3})``), which shows where the remaining
   discretisation error comes from.

Every solve is the full one (velocity fixed point converged, periodic, verified on a denser grid).
"""

from __future__ import annotations

import csv
import datetime
import platform
import sys
import time
from pathlib import Path

import topp_human as th
from topp_human.solver.assembly import make_grid
from topp_human.solver.problem import DEFAULT_N_GRID

CASES = {
    "default solve (Anderson)": {},
    "default, isometric": dict(torque_limits="isometric"),
    "default, constant envelope": dict(torque_limits="constant"),
    "default, flat rear toe (the paper's contact)": dict(rear_toe="flat"),
    "male >65, 0.6 m, Anderson": dict(subject=th.Subject(age_group=">65"), step_length=0.6),
}
UNIFORM = (25, 50, 100, 200, 400, 800, 1600)
CRITERION = 1e-3  # the issue's: speed change below 0.1 % when the grid is doubled


def _solve(kwargs, n_grid):
    t0 = time.perf_counter()
    try:
        r = th.solve(n_grid=n_grid, explain=False, **kwargs)
    except th.ToppHumanError as exc:
        return None, time.perf_counter() - t0, type(exc).__name__
    return r, time.perf_counter() - t0, None


def _uniform(name, kwargs, data):
    rows = [
        "| N (stages) | DSP / SSP_FF / SSP_FR | speed [km/h] | change vs N/2 | solve [s] |",
        "|---:|---|---:|---:|---:|",
    ]
    path = th.step_path(
        kwargs.get("subject"),
        step_length=kwargs.get("step_length"),
        rear_toe=kwargs.get("rear_toe", "rolling"),
    )
    prev, first_ok, first_step, changes = None, None, None, []
    for n in UNIFORM:
        counts = " / ".join(str(g.size - 1) for g in make_grid(path, n))
        r, wall, err = _solve(kwargs, n)
        if r is None:
            rows.append(f"| {n} | {counts} | ({err}) | | {wall:.2f} |")
            data.append([name, n, *counts.split(" / "), "", "", f"{wall:.3f}"])
            prev = None
        else:
            v = 3.6 * r.average_speed
            first_step = n if first_step is None else first_step
            if prev is not None:
                changes.append((n, abs(v / prev - 1)))
            change = "" if prev is None else f"{100 * (v - prev) / prev:+.3f} %"
            if prev is not None and abs(v / prev - 1) < CRITERION and first_ok is None:
                first_ok = n // 2
            rows.append(f"| {n} | {counts} | {v:.5f} | {change} | {wall:.2f} |")
            rel = "" if prev is None else f"{100 * (v - prev) / prev:.6f}"
            data.append([name, n, *counts.split(" / "), f"{v:.7f}", rel, f"{wall:.3f}"])
            prev = v
        print(name, rows[-1], flush=True)
    later = [c for n, c in changes if first_ok is not None and n >= 2 * first_ok]
    worst = f"{100 * max(later):.3f} %" if later else ""
    return "\n".join(rows), first_ok, first_step, worst


def _per_phase(kwargs):
    path = th.step_path(kwargs.get("subject"), step_length=kwargs.get("step_length"))
    base = {
        name: g.size - 1
        for (name, _, _), g in zip(path.phases, make_grid(path, DEFAULT_N_GRID), strict=True)
    }
    r0, _, _ = _solve(kwargs, base)
    rows = ["| doubled phase | stages | speed [km/h] | change |", "|---|---:|---:|---:|"]
    rows.append(f"| none (default grid) | {sum(base.values())} | {3.6 * r0.average_speed:.5f} | |")
    for p in base:
        grid = dict(base)
        grid[p] *= 2
        r, _, _ = _solve(kwargs, grid)
        ch = 100 * (r.average_speed - r0.average_speed) / r0.average_speed
        rows.append(
            f"| {p} ({base[p]} -> {grid[p]}) | {sum(grid.values())} | "
            f"{3.6 * r.average_speed:.5f} | {ch:+.3f} % |"
        )
        print(rows[-1], flush=True)
    return "\n".join(rows)


def main() -> int:
    sections, summary = [], []
    data = [["case", "N", "DSP stages", "SSP_FF stages", "SSP_FR stages"]]
    data[0] += ["speed [km/h]", "change vs N/2 [%]", "solve [s]"]
    for name, kwargs in CASES.items():
        table, first_ok, first_step, worst = _uniform(name, kwargs, data)
        sections.append(f"### {name}\n\n{table}\n")
        summary.append(
            f"| {name} | {first_step if first_step is not None else 'none'} | "
            f"{first_ok if first_ok is not None else '> ' + str(UNIFORM[-2])} | {worst} |"
        )
    rows = {(r[0], r[1]): r for r in data[1:]}
    default_change = float(rows[("default solve (Anderson)", 2 * DEFAULT_N_GRID)][6])
    per_phase = _per_phase(CASES["default solve (Anderson)"])
    doc = f"""# Grid convergence

Measured by `python benchmarks/grid_convergence.py` on {datetime.date.today()}
({platform.machine()}, Python {platform.python_version()}) on the default model (the loaded sole
patch of a pivoting foot, the gait calibration on Winter 1991 and the recorded trial). Each row
is one full solve (velocity fixed point converged, periodic, re-checked between the grid points
by `Result.verify`); "change" is the relative change of the speed against the previous (half as
fine) grid.

## The default grid

`solve` uses {DEFAULT_N_GRID} stages by default (`topp_human.solver.problem.DEFAULT_N_GRID`),
split over the phases in proportion to their length, with a grid point on each phase boundary
and on any knot of the path (`StepPath.knots`, none on the step paths). On the default solve
doubling it changes the speed by {default_change:+.3f} % (tables below; `tests/test_engine.py`
checks that it stays below 0.1 % for Anderson's limits and the constant envelope). Per case:
the smallest N that returns a step, the smallest N from which doubling changes the speed by
less than {100 * CRITERION:g} %, and the largest change of a doubling from that N on:

| case | step from N | doubling < {100 * CRITERION:g} % from N | largest change from N on |
|---|---:|---:|---:|
{chr(10).join(summary)}

A row marked with an error's name is a solve that did not return a step at that grid. On the
loaded sole patch the coarse grids fail their own re-check (`VerificationError`): the contact
rows, which hold at the grid points, are broken by more than 5 % between them (the default
subject on 50 stages: the re-check's `contact` family at 5.2 %), and `solve` refuses the
result, naming a finer grid. From the default grid on every case here converges from either
side within a few hundredths of a per cent, not always monotonically; other cases can converge
more slowly: pass `n_grid` and compare with `2 * n_grid` when the answer matters to 0.1 % (or
rely on `solve`'s own check grid, `Result.grid_error`).

`tests/test_docs_numbers.py` ("grid-convergence.md") checks this page against the run that
wrote it (`docs/grid-convergence.csv`) and re-solves the 50-, 100- and 200-stage rows of every
case, the one-phase table and the cheap rows of the bottleneck section. The solve times are
from the one run that wrote the page, on a shared machine, and are not checked.

## Whole grid doubled

The same numbers as plot data: `docs/grid-convergence.csv` (one row per solve).

{chr(10).join(sections)}
## One phase doubled at a time (the default solve)

{per_phase}

## The bottleneck between grid points

Measured by `python benchmarks/grid_bottleneck.py` on 2026-12-23: the two cases where the
grid-error estimate from a doubled check grid missed the error against 8N by more than a
factor 3 (issue 22). Errors are against the speed on 3200 stages. They were found on the model
that was then the default, and this section and the benchmark stay on it
(`grid_bottleneck.PREVIOUS_MODEL`): the paper's point contacts,
`FootGeometry(heel_depth=0, ball_depth=0)`, and `strength_calibration="winter1991"`; the
current default (the loaded sole patch and the gait calibration) gives both cases other
speeds.

**The male 55–65 at D_s = 0.6 m** (kinematic path). His speed is set by a bottleneck late in
SSP_FR, where the profile touches the maximum velocity curve with the right toe's and the left
knee's minimum torques binding (s = 0.9653 on 3200 stages). The discrete profile meets that
curve at the grid points only, so the speed depends on how close the nearest grid point comes
to the touching point:

| N | DSP / SSP_FF / SSP_FR | speed [km/h] | error | nearest SSP_FR grid point |
|---:|---|---:|---:|---:|
| 50 | 12 / 13 / 25 | 2.312634 | +3.3e-2 | 0.95963 (−5.7e-3) |
| 100 | 24 / 26 / 50 | 2.259207 | +8.7e-3 | 0.96972 (+4.4e-3) |
| 200 | 47 / 52 / 101 | 2.239925 | +1.1e-4 | 0.96502 (−2.9e-4) |
| 400 | 94 / 104 / 202 | 2.239885 | +9.6e-5 | 0.96502 (−2.9e-4) |
| 800 | 188 / 208 / 404 | 2.239874 | +9.0e-5 | 0.96502 (−2.9e-4) |
| 1600 | 376 / 416 / 807 | 2.239694 | +1.0e-5 | 0.96561 (+2.9e-4), 0.96498 (−3.2e-4) |
| 3200 | 753 / 832 / 1615 | 2.239671 | | (the touching point) |

The 200, 400 and 800 grids are nested in SSP_FR (101, 202 and 404 stages) and share the grid
point 0.96502, the nearest to the bottleneck on all three: their speeds agree to 2e-5 and keep
a common error of 1e-4. The 1600 grid (807 stages, not 808) is the first without that point;
it has one on either side of the bottleneck, and the speed drops by 8e-5. The estimate on 200
stages from the doubled grid was therefore 2.3e-5 against a true error of 1.1e-4 (a factor 4.8
low; 10 on the model on which the case was found): the doubling keeps the grid point that
carries the error. Grids with 2m ± 1 stages in each phase of m share no interior point with the
m grid and sample the bottleneck anew:

| from | grid | speed [km/h] | error |
|---|---|---:|---:|
| 100 (24 / 26 / 50): 2m | 48 / 52 / 100 | 2.240506 | +3.7e-4 |
| 100: 2m + 1 | 49 / 53 / 101 | 2.239921 | +1.1e-4 |
| 100: 2m − 1 | 47 / 51 / 99 | 2.241492 | +8.1e-4 |
| 200 (47 / 52 / 101): 2m | 94 / 104 / 202 | 2.239885 | +9.6e-5 |
| 200: 2m + 1 | 95 / 105 / 203 | 2.239741 | +3.1e-5 |
| 200: 2m − 1 | 93 / 103 / 201 | 2.240116 | +2.0e-4 |

**The drawn man** (>65, 80.3 kg, 1.62 m, the paper's body, D_s = 0.513 m, kinematic path). His
bottleneck is near the end of double support (s = 0.2188 on 3200 stages; the right ankle's and
the left hip's maximum torques bind, then the left toe's minimum), and his speed is carried by
the DSP grid: grids with the same DSP stages have the same speed to 3e-6 (47 / 52 / 101 and
47 / 51 / 99; 95 / 104 / 201 and 95 / 105 / 203). Below 800 stages the error changes sign from
grid to grid: between grid points the profile may pass above the curve (too fast), and a
switch of s̈ inside a stage makes it slow (too slow), by amounts that depend on where the
points fall:

| N | DSP / SSP_FF / SSP_FR | speed [km/h] | error |
|---:|---|---:|---:|
| 50 | 12 / 13 / 25 | 1.929286 | −4.8e-4 |
| 100 | 24 / 26 / 50 | 1.929976 | −1.3e-4 |
| 200 | 47 / 52 / 101 | 1.930434 | +1.1e-4 |
| 400 | 95 / 104 / 201 | 1.930293 | +3.8e-5 |
| 800 | 190 / 207 / 403 | 1.930218 | −7e-7 |
| 1600 | 380 / 415 / 806 | 1.930222 | +1.6e-6 |
| 3200 | 759 / 830 / 1611 | 1.930219 | |

| from | grid | speed [km/h] | error |
|---|---|---:|---:|
| 100 (24 / 26 / 50): 2m | 48 / 52 / 100 | 1.930304 | +4.4e-5 |
| 100: 2m + 1 | 49 / 53 / 101 | 1.930194 | −1.3e-5 |
| 100: 2m − 1 | 47 / 51 / 99 | 1.930431 | +1.1e-4 |
| 200 (47 / 52 / 101): 2m | 94 / 104 / 202 | 1.930262 | +2.2e-5 |
| 200: 2m + 1 | 95 / 105 / 203 | 1.930293 | +3.8e-5 |
| 200: 2m − 1 | 93 / 103 / 201 | 1.930236 | +8.7e-6 |

At about 100 stages the error ranges over −1.3e-4 to +1.1e-4 with the grid. The estimate on
100 stages from the default 200 grid (47 / 52 / 101, not nested with 24 / 26 / 50) compares
two errors of opposite sign: when the case was found (on an earlier model) it was 1.8e-4
against a true error of 1.4e-5 (12 times high; the 100 grid was then a lucky one), on this
section's model 3.2e-4 against 1.26e-4 (2.5 times).

**What the estimate does now** (`topp_human.solver.grid.check_grid`, docs/theory.md "Grid
error"): the check grid has 2m + 1 stages in each phase of m. For the male the refinement goes
100 → 203 (49 / 53 / 101) → 409 (99 / 107 / 203), and the result on 203 stages has the estimate
1.06e-4 against 1.13e-4 (8N, 1624 stages). The drawn man's result stays on 100 stages, with the
estimate 1.49e-4 against 1.25e-4 (800 stages). Neither a three-grid estimate (the observed
order of N/2, N, 2N) nor a safeguard on non-monotone sequences would have found the male's
error: on the nested 200, 400, 800 his speeds converge with an observed order of 1.9, as if
asymptotic. For the drawn man the bracket holds because the check (−1.3e-5) is one of the good
grids of its resolution. The estimate is 4/3 |e_N − e_check|: more than a factor 3 low only
if the check's error e_check is within 25 % of the result's e_N (same sign), and high by
4/3 (1 + |e_check / e_N|) if it has the opposite sign.

## The discretisation

Each stage [s_i, s_(i+1)] lies inside one phase. The path acceleration s̈ varies linearly over
it, from u_i - d_i at its start to u_i + d_i at its end, so ṡ² is quadratic in s and
ṡ²(s_(i+1)) = ṡ²(s_i) + 2 Δ u_i exactly (the trapezoidal rule for d(ṡ²)/ds = 2 s̈). The
constraints are imposed at both ends of every stage, each end with its own s̈ and its own free
contact-force components, so every grid point satisfies every constraint of the stages on both
of its sides (checked to 1e-6 by `Result.verify()`), and s̈ may jump at a grid point (a switch
of the bang-bang solution) but not inside a stage. The stage time is 2 Δ / (ṡ_i + ṡ_(i+1)).

Why not one constant s̈ per stage (TOPP-RA's own "interpolation" discretisation, used here
before): where an acceleration bound binds and moves along the path, a constant s̈ must meet the
tighter of its two ends and loses O(Δ) along the whole arc, so the speed converged to first
order (about 2 % low at 100 stages). With the two ends free the error is second order on such
arcs: on the analytic problem s̈ <= 1 + s the stages reproduce ṡ² = (1 + s)² exactly at the
grid points and the step time's error falls by 3.99 and 4.00 per doubling
(`tests/test_engine.py::test_trapezoidal_stages_follow_a_moving_bound_to_second_order`).

Two conditions make that hold on the step path:

* each phase's end points are evaluated with that phase's own formulas: the path is only C1 at
  the gait events (the stance foot lands flat at s_c1, the heel rises at s_c2), so the other
  side's q'' is wrong there by O(1)
  (`tests/test_path.py::test_phase_end_points_use_their_own_phase_formulas`).
  Before this was fixed, DSP's last point took SSP_FF's q'' (the front foot's angular
  acceleration 0 instead of 11.4 /1), a phantom bound on ṡ² at one point that no refinement
  removes; the speeds published before (1.67 km/h at 0.55 m, converging to 1.64) were held
  back by it;
* inside a phase the path is smooth: its corrections are polynomials in the gait phase, so it
  has no knots (`StepPath.knots` is empty; the grid builder would put a grid point on any,
  since inside a stage a kink of the rows cannot be followed by a linear s̈, and the motion
  between the grid points would break a constraint by an amount that does not shrink with the
  stage width).

The speed then converges from either side within a few hundredths of a per cent; the remaining
error comes from the switch points, which fall inside stages.
"""
    target = Path(__file__).resolve().parent.parent / "docs" / "grid-convergence.md"
    target.write_text(doc)
    with target.with_suffix(".csv").open("w", newline="") as fh:
        csv.writer(fh).writerows(data)
    print(f"wrote {target} and {target.with_suffix('.csv')}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
