"""The grid-error check's warm-start estimate against the climb's true next change.

Run from the repository root (about a minute on 2 cores)::

    python benchmarks/warm_check.py [N]

For N people drawn with a fixed seed (sex and age group in turn, mass 55-90 kg, height
1.55-1.90 m, step length 0.30-0.36 of the height; the default options on the default grid):
the coarse solve, then its check (:func:`topp_human.solver.strategies.fixed_point_step` with
``quick``) and, where the warm start is taken as the check's fixed point, one more climb from
it (:meth:`~topp_human.solver.strategies.PendingStep.converged`). Printed per person: the
estimate (:func:`topp_human.solver.fixed_point.warm_change_estimate`), the true next change,
their ratio, how far the check's speed moves, and the largest gap between the true limits and
the rows that bind the warm start (:func:`topp_human.solver.fixed_point.binding_gap`), with
whether the rule takes the start as the fixed point (estimate times
:data:`~topp_human.solver.fixed_point.WARM_SAFETY` below ``tol`` and gap at most
:data:`~topp_human.solver.fixed_point.BINDING_GAP`). Then the range of the ratios and of the
moves, over all people with an estimate and over those the rule accepts. A person whose
estimate is above ``tol / WARM_SAFETY`` is still solved here with its estimate (``quick``
refuses it, so the estimate is computed from the warm start directly).
"""

from __future__ import annotations

import sys

import numpy as np


def drawn_people(n: int, seed: int = 5):
    """The people this benchmark draws (and ``climb_stops.py``, ``fit_stops.py`` and
    ``fit_kernels.py`` with it): sex and age group in turn, mass 55-90 kg, height 1.55-1.90 m,
    step length 0.30-0.36 of the height.

    Yields
    ------
    k, sex, age_group, subject, step_length
        The person's number, group, :class:`~topp_human.Subject` and step length [m].
    """
    import topp_human as th

    rng = np.random.default_rng(seed)
    for k in range(n):
        sex, age = ("male", "female")[k % 2], ("18-25", "55-65", ">65")[(k // 2) % 3]
        mass, height, r = rng.uniform(55, 90), rng.uniform(1.55, 1.9), rng.uniform(0.3, 0.36)
        yield k, sex, age, th.Subject(mass=mass, height=height, sex=sex, age_group=age), r * height


def main(n: int = 24, seed: int = 5) -> None:
    import topp_human as th
    from topp_human.api import solve_options
    from topp_human.solver.fixed_point import (
        BINDING_GAP,
        WARM_SAFETY,
        binding_gap,
        feasible_start,
        step_time,
        warm_change_estimate,
    )
    from topp_human.solver.grid import check_grid
    from topp_human.solver.strategies import fixed_point_step, warm_candidates

    ratios, moves, kept = [], [], []
    tol = 1e-6  # SolveOptions.tol's default [-]
    print("| person | sex | age group | estimate | next change | ratio | speed moves by "
          "| binding gap | taken as the fixed point |")  # fmt: skip
    print("|---|---|---|---|---|---|---|---|---|")
    for k, sex, age, subject, length in drawn_people(n, seed):
        options = th.SolveOptions(grid_tolerance=None, explain=False, step_length=length)
        try:
            coarse = solve_options(subject, options)
        except th.InfeasibleError:
            print(f"| {k} | {sex} | {age} | no step | | | | | |")
            continue
        finer = check_grid(coarse.path, coarse.settings["n_grid"])
        full = fixed_point_step(coarse.subject, options, finer, warm=coarse)
        window = list(warm_candidates(full.problem, coarse))
        start, _ = feasible_start(full.problem, window)
        if start is None:
            print(f"| {k} | {sex} | {age} | no warm start | | | | | |")
            continue
        _, _, hi, anchor = window[0]
        est = warm_change_estimate(coarse.settings["climb_changes"], start.x, anchor, hi)
        if est is None:
            print(f"| {k} | {sex} | {age} | none | | | | | |")
            continue
        # the climb from the warm start: the full check's first accepted change
        nxt = full.settings["climb_changes"][0]
        length = coarse.path.step_length * full.problem.steps  # the periodic unit's [m]
        move = abs(length / step_time(start.stages, start.x) / full.average_speed - 1.0)
        gap = binding_gap(full.problem, start)
        taken = WARM_SAFETY * est < tol and gap <= BINDING_GAP
        ratios.append(nxt / est)
        moves.append(move)
        if taken:
            kept.append((nxt / est, move, gap))
        print(f"| {k} | {sex} | {age} | {est:.2e} | {nxt:.2e} | {nxt / est:.3f} | {move:.2e} "
              f"| {gap:.1e} | {'yes' if taken else 'no'} |")  # fmt: skip
    print()
    print(
        f"{len(ratios)} people with an estimate: next change / estimate from "
        f"{min(ratios):.3f} to {max(ratios):.2f} (WARM_SAFETY = {WARM_SAFETY:g}); the check's "
        f"speed moves by at most {max(moves):.1e}"
    )
    if kept:
        print(
            f"{len(kept)} taken as the fixed point (BINDING_GAP = {BINDING_GAP:g}): next change / "
            f"estimate from {min(r for r, _, _ in kept):.3f} to {max(r for r, _, _ in kept):.2f}, "
            f"the speed moves by at most {max(m for _, m, _ in kept):.1e}, binding gaps "
            f"{min(g for _, _, g in kept):.1e} to {max(g for _, _, g in kept):.1e}"
        )


if __name__ == "__main__":
    main(int(sys.argv[1]) if len(sys.argv) > 1 else 24)
