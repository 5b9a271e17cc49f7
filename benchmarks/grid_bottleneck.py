"""The two cases where a doubled check grid misjudged the speed's grid error (issue 22).

Usage::

    python benchmarks/grid_bottleneck.py      # prints the tables of docs/grid-convergence.md,
                                              # "The bottleneck between grid points"

For each case: the speed on the default (proportional) grid of N = 50 ... 3200 stages, the
SSP_FR grid point nearest to the bottleneck where the profile touches the maximum velocity
curve, and the speed on the grids of 2 m, 2 m + 1 and 2 m - 1 stages per phase of m from two
grids. Errors are relative to the 3200-stage speed. Several minutes (the 3200-stage solves).
The cases are solved on the model on which they were found (:data:`PREVIOUS_MODEL`).
"""

import sys

import numpy as np

import topp_human as th
from topp_human.solver.assembly import make_grid

#: The model on which the two cases were found (the default until 2026-12-23): the paper's point
#: contacts (no loaded sole patch) and the calibration on Winter 1991 alone. On it the doubled
#: check grid misjudged their grid error; docs/grid-convergence.md quotes this model's numbers.
PREVIOUS_MODEL = {
    "foot": th.FootGeometry(heel_depth=0.0, ball_depth=0.0),
    "strength_calibration": "winter1991",
}
#: The two cases: solve keyword arguments (those of tests/test_grid_error.py, on PREVIOUS_MODEL).
CASES = {
    "male 55-65, 0.6 m (kinematic path)": {
        "subject": th.Subject(age_group="55-65", **PREVIOUS_MODEL),
        "step_length": 0.6,
        "path_fit": "kinematic",
    },
    "drawn >65, 80.3 kg, 1.62 m (paper body, kinematic path)": {
        "subject": th.Subject(
            mass=80.29972242670493, height=1.62, age_group=">65", body="paper", **PREVIOUS_MODEL
        ),
        "step_length": 0.3168911931996382 * 1.62,
        "path_fit": "kinematic",
    },
}
#: The phase of each case's bottleneck (where the speed's grid error sits).
BOTTLENECK_PHASE = {"male 55-65, 0.6 m (kinematic path)": "SSP_FR"}
UNIFORM = (50, 100, 200, 400, 800, 1600, 3200)
#: Grids whose 2 m and 2 m +- 1 variants are solved.
BASES = (100, 200)


def _one(kwargs, n_grid):
    return th.solve(**kwargs, n_grid=n_grid, grid_tolerance=None, explain=False)


def _bottleneck(result, phase) -> float:
    """s where the profile is closest to the maximum velocity curve inside ``phase``."""
    _, a, b = next(p for p in result.phases if p[0] == phase)
    inner = (result.s > a + 1e-3) & (result.s < b - 1e-3)
    ratio = np.where(inner, result.sdot / np.maximum(result.sdot_max, 1e-12), 0.0)
    return float(result.s[int(np.argmax(ratio))])


def main() -> int:
    for name, kwargs in CASES.items():
        results = {}
        for n in UNIFORM:
            try:
                results[n] = _one(kwargs, n)
            except th.ToppHumanError as exc:
                print(f"{name}: N = {n}: {type(exc).__name__}", file=sys.stderr)
        ref = results[UNIFORM[-1]].average_speed
        phase = BOTTLENECK_PHASE.get(name, "DSP")
        k = [p[0] for p in results[UNIFORM[-1]].phases].index(phase)
        s_b = _bottleneck(results[UNIFORM[-1]], phase)
        print(f"\n### {name}\n\nbottleneck on {UNIFORM[-1]} stages: {phase}, s = {s_b:.4f}\n")
        print("| N | DSP / SSP_FF / SSP_FR | speed [km/h] | error vs 3200 | nearest grid point |")
        print("|---:|---|---:|---:|---:|")
        for n, r in results.items():
            counts = [len(g) - 1 for g in make_grid(r.path, n)]
            g = make_grid(r.path, n)[k]
            near = g[int(np.argmin(np.abs(g - s_b)))]
            print(
                f"| {n} | {' / '.join(map(str, counts))} | {3.6 * r.average_speed:.6f} | "
                f"{r.average_speed / ref - 1:+.1e} | {near:.5f} ({near - s_b:+.1e}) |"
            )
        print("\n| from | grid (stages per phase) | speed [km/h] | error vs 3200 |")
        print("|---|---|---:|---:|")
        for base in BASES:
            path = results[UNIFORM[-1]].path
            grids = make_grid(path, base)
            m = {p: len(g) - 1 for (p, _, _), g in zip(path.phases, grids, strict=True)}
            for label, add in (("2 m", 0), ("2 m + 1", 1), ("2 m - 1", -1)):
                grid = {p: 2 * k + add for p, k in m.items()}
                v = _one(kwargs, grid).average_speed
                print(
                    f"| {base} ({' / '.join(map(str, m.values()))}): {label} | "
                    f"{' / '.join(map(str, grid.values()))} | {3.6 * v:.6f} | {v / ref - 1:+.1e} |"
                )
    return 0


if __name__ == "__main__":
    sys.exit(main())
