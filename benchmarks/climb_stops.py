"""Every stop of the velocity fixed point's climb, audited against the true limits.

Run from the repository root (about ten minutes on 2 cores)::

    python benchmarks/climb_stops.py [N]

The climb (:func:`topp_human.solver.fixed_point.climb`) ends a converged climb by one of three
rules: the change max |Δṡ|/ṡ of an iterate below ``tol`` (``tol`` where the iterate was
accepted; ``tol, slower iterate`` where it was slower than the last accepted step, which the
climb returns instead), the superlinear estimate of the next change below ``tol``
(``superlinear``, :data:`~topp_human.solver.fixed_point.SUPERLINEAR`), or an iterate no faster
than the last accepted one to within :data:`~topp_human.solver.fixed_point.STALLED`, its
change at least ``tol`` (``stalled``). Each rule assumes that nothing but the true limits
holds the step back; the two last test it
(:data:`~topp_human.solver.fixed_point.BINDING_GAP`). Here every converged climb of the solves
below is followed by

- the gap of the rows that bind its last step (:func:`~topp_human.solver.fixed_point.
  binding_gap`: how much further the true limits would let a binding row go [-]), and
- how much a continued climb from that step moves its step time (``tol`` 1e-10, no
  superlinear stop, at most 30 iterations) [-].

The solves: the default subject; ``N`` people drawn as ``benchmarks/warm_check.py`` draws them
(seed 5); the reproduction's Anderson cases and the six groups' default bodies
(``benchmarks/reproduction.py``); ``N`` people per group drawn by the population study
(:func:`topp_human.studies.monte_carlo.solve_person`, its default: the full solve, calibration
``"young"``). Printed: one row per converged climb, then per rule the number of stops and the
largest gap and move. The stop's rule is read from the climb's log (its superlinear message,
whether its last solved iterate was the one it returned, and that iterate's change).
"""

from __future__ import annotations

import logging
import sys

from warm_check import drawn_people


class _Records(logging.Handler):
    """The fixed-point module's log records of one climb."""

    def __init__(self):
        super().__init__(logging.INFO)
        self.records = []

    def emit(self, record):
        self.records.append(record)


def main(n: int = 13) -> None:
    import topp_human as th
    from topp_human.api import solve_options
    from topp_human.solver import fixed_point as fp
    from topp_human.solver import strategies
    from topp_human.studies import monte_carlo

    records = _Records()
    log = logging.getLogger(fp.__name__)
    log.addHandler(records)
    log.setLevel(logging.INFO)
    climb = fp.climb
    rows = []
    label = [""]

    def audited(problem, start, tol, max_iterations, callback=None):
        records.records.clear()
        out = climb(problem, start, tol, max_iterations, callback)
        state, history, converged = out[0], out[1], out[2]
        if not converged:
            return out
        solved = [r for r in records.records if r.msg.startswith("climb iteration %d: step time")]
        if any(r.msg.startswith("climb: next change estimated") for r in records.records):
            rule = "superlinear"
        elif solved and solved[-1].args[1] != history[-1]:
            # the last solved iterate was slower and not taken: its change below tol (the tol
            # rule) or not (the stalled stop)
            rule = "tol, slower iterate" if solved[-1].args[2] < tol else "stalled"
        else:
            rule = "tol"
        gap = fp.binding_gap(problem, state)
        superlinear, fp.SUPERLINEAR = fp.SUPERLINEAR, 0.0
        try:
            more = climb(problem, state, 1e-10, 30)
        finally:
            fp.SUPERLINEAR = superlinear
        move = 1.0 - more[1][-1] / history[-1]
        rows.append((rule, gap, move))
        print(f"| {label[0]} | {state.x.size} | {rule} | {len(history) - 1} | {gap:.2e} "
              f"| {move:.2e} |", flush=True)  # fmt: skip
        return out

    strategies.climb = audited
    print("| solve | grid points | rule | iterations | binding gap | continued climb moves "
          "the step time by |\n|---|---|---|---|---|---|")  # fmt: skip

    def attempt(name, solve, *args, **kw):
        label[0] = name
        try:
            solve(*args, **kw)
        except th.ToppHumanError as err:
            print(f"| {name} | - | {type(err).__name__} | | | |", flush=True)

    try:
        attempt("default", th.solve, explain=False)
        for k, sex, age, subject, length in drawn_people(n):
            options = th.SolveOptions(explain=False, step_length=length)
            attempt(f"drawn {k} ({sex}, {age})", solve_options, subject, options)
        means = th.Subject(strength_calibration="none")
        point = th.Subject(foot=th.FootGeometry(heel_depth=0.0, ball_depth=0.0))
        previous = th.Subject(
            strength_calibration="winter1991",
            foot=th.FootGeometry(heel_depth=0.0, ball_depth=0.0),
        )
        for name, subject, kw in (
            ("flat rear toe", th.Subject(), {"rear_toe": "flat"}),
            ("Anderson's means", means, {}),
            ("point contacts", point, {}),
            ("point contacts, winter1991", previous, {}),
        ):
            attempt(name, th.solve, subject, explain=False, **kw)
        groups = [(s, a) for s in ("male", "female") for a in ("18-25", "55-65", ">65")]
        for sex, age in groups:
            subject = th.Subject(sex=sex, age_group=age)
            attempt(f"group {sex} {age}", th.solve, subject, explain=False)
        for sex, age in groups:
            for i in range(n):
                task = {
                    "sex": sex, "age_group": age, "index": i,
                    "parameters": monte_carlo.draw(sex, age, i),
                    "body": {"mass": 70.0, "height": 1.7}, "calibration": "young",
                    "options": {}, "fast": False,
                }  # fmt: skip
                label[0] = f"population {sex} {age} #{i}"
                monte_carlo.solve_person(task)  # a record, never an exception
    finally:
        strategies.climb = climb
        log.removeHandler(records)
    print("\n| rule | stops | largest binding gap | largest move |\n|---|---|---|---|")
    for rule in ("tol", "tol, slower iterate", "superlinear", "stalled"):
        sel = [row for row in rows if row[0] == rule]
        if sel:
            gap, move = max(g for _, g, _ in sel), max(abs(m) for _, _, m in sel)
            print(f"| {rule} | {len(sel)} | {gap:.2e} | {move:.2e} |")
        else:
            print(f"| {rule} | 0 | - | - |")
    print(f"\nBINDING_GAP = {fp.BINDING_GAP:g}")


if __name__ == "__main__":
    main(int(sys.argv[1]) if len(sys.argv) > 1 else 13)
