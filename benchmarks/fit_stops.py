"""Where the dynamic path fit stops for bodies without a shipped fit, and what running on gives.

Run from the repository root (about a minute and a half per person on 2 cores)::

    python benchmarks/fit_stops.py [N]

For N people drawn as ``benchmarks/warm_check.py`` draws them (seed 5: sex and age group in
turn, mass 55-90 kg, height 1.55-1.90 m, step length 0.30-0.36 of the height), the path is
fitted twice: with the default :class:`~topp_human.path.fit.FitOptions` (``tolerance`` 1e-6,
the fit every solve of such a body uses) and run on at ``tolerance`` 1e-10 (up to 2000
evaluations). Printed per person: each fit's cost, evaluations and stopping message, and the
speed of one solve on each path (default grid, ``grid_tolerance=None``); then the range of
the relative cost decrease and of the speed change.
"""

from __future__ import annotations

import dataclasses
import importlib
import sys

from warm_check import drawn_people


def main(n: int = 8, seed: int = 5) -> None:
    import topp_human as th
    from topp_human.api import solve_options

    sp = importlib.import_module("topp_human.path.step_path")
    fit_path = sp.fit_path
    tol = [None]
    fits = []

    def fit(model, options=None, *args, **kw):
        if tol[0] is not None:
            options = dataclasses.replace(options, tolerance=tol[0], max_evaluations=2000)
        out = fit_path(model, options, *args, **kw)
        fits.append(out)
        return out

    sp.fit_path = fit
    rows = []
    print("| person | sex | age group | default fit: cost, evaluations, stop | speed [m/s] "
          "| run on at 1e-10: cost, evaluations | speed [m/s] | cost lower by [-] | speed "
          "changes by [-] |\n|---|---|---|---|---|---|---|---|---|")  # fmt: skip
    try:
        for k, sex, age, subject, length in drawn_people(n, seed):
            options = th.SolveOptions(grid_tolerance=None, explain=False, step_length=length)
            cells = []
            for t in (None, 1e-10):
                tol[0] = t
                fits.clear()
                sp._PATH_CACHE.clear()  # the key does not see the patched tolerance
                try:
                    speed = solve_options(subject, options).average_speed
                except th.ToppHumanError as err:
                    speed = type(err).__name__
                f = fits[-1] if fits else None
                cells.append((f, speed))
            (f0, v0), (f1, v1) = cells
            if f0 is None or f1 is None:
                print(f"| {k} | {sex} | {age} | no fit | | | | | |")
                continue
            drop = 1.0 - f1.cost / f0.cost
            change = v1 / v0 - 1.0 if isinstance(v0, float) and isinstance(v1, float) else None
            rows.append((drop, change))
            stop = " and ".join(t for t in ("ftol", "xtol") if f"`{t}`" in f0.status) or f0.status
            v0s = f"{v0:.6f}" if isinstance(v0, float) else v0
            v1s = f"{v1:.6f}" if isinstance(v1, float) else v1
            ch = f"{change:+.1e}" if change is not None else "-"
            print(f"| {k} | {sex} | {age} | {f0.cost:.5f}, {f0.evaluations}, {stop} | {v0s} "
                  f"| {f1.cost:.5f}, {f1.evaluations} | {v1s} | {drop:.1e} | {ch} |",
                  flush=True)  # fmt: skip
    finally:
        sp.fit_path = fit_path
    if rows:
        drops = [d for d, _ in rows]
        changes = [c for _, c in rows if c is not None]
        print(f"\n{len(rows)} people: cost lower by {min(drops):.1e} to {max(drops):.1e}"
              + (f"; speed changes by {min(changes):+.1e} to {max(changes):+.1e}"
                 if changes else ""))  # fmt: skip


if __name__ == "__main__":
    main(int(sys.argv[1]) if len(sys.argv) > 1 else 8)
