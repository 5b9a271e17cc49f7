"""The start's order on drawn people: the envelope first against its early rounds first.

Run from the repository root (about four minutes on 2 cores)::

    python benchmarks/envelope_order.py [REPEATS]

Where the static solve's first start window has no verified step, the solve used to solve the
whole velocity envelope (bound tightening to 6 rounds, the envelope's step, its windows); since
issue 20's tenth step it runs ``EARLY_ENVELOPE_ROUNDS`` rounds of the tightening first (where
the proofs came), then tries the static shape's second window, and finishes the envelope only
without a step there (:func:`topp_human.solver.strategies._climb_to_fixed_point`). Both orders
are run here in one process, person by person in turn (``EARLY_ENVELOPE_ROUNDS = None`` is the
old order), on 78 people drawn by the population study (the default body, calibration
``"young"``): 30 young men and 12 of each other group but the young women's 12.

Prints two tables:

1. every person whose solve reached the envelope (old order): the tightening's outcome (a
   proof in round r, or bounds after r rounds), the median solve time of each order over
   REPEATS solves (default 3) and the relative difference of the speeds;
2. per group and overall: the mean and median time per person of each order and their ratio.
"""

from __future__ import annotations

import statistics
import sys
import time

import topp_human as th
from topp_human.errors import NoStep
from topp_human.solver import relaxation as R
from topp_human.solver import strategies as S
from topp_human.studies import monte_carlo as P

GROUPS = (("male", "18-25", 30), ("female", "18-25", 12), ("male", "55-65", 12),
          ("female", ">65", 12), ("male", ">65", 12))  # fmt: skip
NEW = S.EARLY_ENVELOPE_ROUNDS


def person(sex, age_group, index):
    strength = P.person_strength(sex, age_group, P.draw(sex, age_group, index), mass=70.0,
                                 height=1.70, calibration="young")  # fmt: skip
    body = th.Subject(mass=70.0, height=1.70, sex=sex, age_group=age_group)
    return P.with_strength(body, strength)


def solve(subject, early):
    """(seconds, speed or None, status) of one solve in one order."""
    S.EARLY_ENVELOPE_ROUNDS = early
    t0 = time.perf_counter()
    try:
        r = th.solve(subject, explain=False)
        return time.perf_counter() - t0, r.average_speed, "step"
    except th.InfeasibleError as exc:
        return time.perf_counter() - t0, None, "proven none" if exc.proven else "none found"
    finally:
        S.EARLY_ENVELOPE_ROUNDS = NEW


def tightening(subject):
    """The old order's tightening of ``subject``: ``"proof in round r"``, ``"bounds, r
    rounds"`` or None (no envelope)."""
    seen = []
    original = R.speed_bounds

    def recording(problem, periodic=True, rounds=R.TIGHTEN_ROUNDS, start=None):
        try:
            b = original(problem, periodic, rounds, start)
        except NoStep as exc:
            seen.append(f"proof in round {exc.verdict.bounds.rounds}")
            raise
        seen.append(f"bounds, {b.rounds} rounds")
        return b

    S.speed_bounds = recording
    try:
        solve(subject, None)
    finally:
        S.speed_bounds = original
    return seen[0] if seen else None


def main(repeats: int = 3) -> None:
    solve(th.Subject(), NEW)  # warm-up (imports, the kept phases of the default body)
    rows, per_group = [], {}
    for sex, age, count in GROUPS:
        for i in range(count):
            subject = person(sex, age, i)
            solve(subject, NEW)  # warm-up of this body and group
            old, new = [], []
            for _ in range(repeats):  # in turn, so that both see the same load
                old.append(solve(subject, None))
                new.append(solve(subject, NEW))
            t_old = statistics.median(t for t, _, _ in old)
            t_new = statistics.median(t for t, _, _ in new)
            per_group.setdefault(f"{sex} {age}", []).append((t_old, t_new))
            what = tightening(subject)
            if what is not None:
                v_old, v_new = old[0][1], new[0][1]
                diff = "-" if v_old is None or v_new is None else f"{v_new / v_old - 1:.1e}"
                rows.append((f"{sex} {age} #{i}", old[0][2], what, t_old, t_new, diff))
            print(f"{sex} {age} #{i}: {t_old:.3f} s / {t_new:.3f} s", file=sys.stderr)
    print(f"\nTable 1. People whose solve reached the velocity envelope (old order), medians "
          f"of {repeats} solves\n")  # fmt: skip
    print("| person | outcome | tightening (old order) | envelope first [s] | early rounds "
          "first [s] | speed, relative difference |")  # fmt: skip
    print("|---|---|---|---|---|---|")
    for name, status, what, t_old, t_new, diff in rows:
        print(f"| {name} | {status} | {what} | {t_old:.3f} | {t_new:.3f} | {diff} |")
    print("\nTable 2. Time per person [s] by group\n")
    print("| group | people | mean, envelope first | mean, early rounds first | ratio | "
          "median, envelope first | median, early rounds first |")  # fmt: skip
    print("|---|---|---|---|---|---|---|")
    every = [p for v in per_group.values() for p in v]
    for name, pairs in [*per_group.items(), ("all", every)]:
        mo = statistics.mean(a for a, _ in pairs)
        mn = statistics.mean(b for _, b in pairs)
        print(f"| {name} | {len(pairs)} | {mo:.3f} | {mn:.3f} | {mo / mn:.2f} | "
              f"{statistics.median(a for a, _ in pairs):.3f} | "
              f"{statistics.median(b for _, b in pairs):.3f} |")  # fmt: skip


if __name__ == "__main__":
    main(int(sys.argv[1]) if len(sys.argv) > 1 else 3)
