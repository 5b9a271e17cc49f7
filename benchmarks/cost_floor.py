"""What issue 20's two open targets leave each kind of work, measured on today's solve.

Run from the repository root (under a minute on 2 cores; ``nearest`` a few minutes)::

    python benchmarks/cost_floor.py [ROUNDS] [PEOPLE]
    python benchmarks/cost_floor.py nearest [ROUNDS] [PEOPLE]   # the cases nearest the targets

Two cases: the default verified solve (:func:`topp_human.solve` of the default subject,
ROUNDS solves, default 15) and a population person (PEOPLE young men of the population's draws,
default 10, each solved by :func:`topp_human.solve` with the person's strength, as the study
solves a person by default). Each solve's time is split by the kind of work that spends it,
each kind timed by wrappers around the functions that do it, every second given to the
innermost kind running (so that nothing is counted twice):

- **stage LPs**: the passes' stage LPs (:class:`~topp_human.solver.backends.LPSolver`'s
  ``solve_point`` and ``solve``: DAQP, the exact 2-D solver, HiGHS' confirmations);
- **polygons**: the stage polygons of single support
  (:func:`~topp_human.solver.projection.stage_polygons`);
- **passes**: the backward and forward passes and the periodic search around them
  (:func:`~topp_human.solver.passes.periodic_profile`, ``controllable_sets``, ``_walk``,
  ``continuous_accelerations``), without the LPs and polygons they call;
- **stage rows**: the stage problems' rows, the torque limits' lines among them
  (:func:`~topp_human.solver.assembly.build_stages`);
- **re-checks**: every check of a step against the true limits (each climb iterate's at its
  grid points, :func:`~topp_human.solver.fixed_point.grid_violation`, and the returned step's
  on the denser grid, :func:`~topp_human.result._verify`);
- **the rest**: everything else (the problem's phases and path, the search's logic, the Result's
  arrays).

It also counts the stage sets (calls of ``build_stages``) and the stage-problem solves per
solve, and measures a bare toppra seidel pass on the same path and grid (``solve.py``'s
baseline) in the same run. The last table takes each kind away in turn: what a solve would
still cost if the kinds above it took no time at all, against the targets (20 bare toppra
passes; 0.03 s a person).

Only wrappers are added; the speeds printed are those of the unwrapped solve, checked equal.

``nearest``: what the targets' ratio looks like per stage set, and which cases meet it. Each
configuration (the default verified solve; one grid of 100 stages with the velocity-dependent
limits; the same with the limits at rest, ``velocity_dependent=False``, and with the isometric
ones, which need no fixed point; those two on 400 and 1600 stages too) is solved ROUNDS times
(default 7), interleaved with a bare toppra pass on its grid after each solve, unwrapped; the
stage sets of each are counted in one further solve with the counting wrappers. Then the
first PEOPLE young men (default 6), each solved twice as the main mode solves a person, with
the velocity-dependent limits and with the limits at rest. It prints each case's median, its
ratio to the toppra pass (against the target of 20) and that ratio per stage set.
"""

from __future__ import annotations

import statistics
import sys
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))

import solve as bench  # noqa: E402 (the toppra baseline of benchmarks/solve.py)

KINDS = ("stage LPs", "polygons", "passes", "stage rows", "re-checks")


def _targets():
    """``(kind, owner, attribute)`` of every wrapped function."""
    from topp_human import result as R
    from topp_human.solver import assembly, backends, passes, projection
    from topp_human.solver import fixed_point as F

    return [
        ("stage LPs", backends.LPSolver, "solve_point"),
        ("stage LPs", backends.LPSolver, "solve"),
        ("polygons", projection, "stage_polygons"),
        ("passes", passes, "periodic_profile"),
        ("passes", passes, "controllable_sets"),
        ("passes", passes, "_walk"),
        ("passes", passes, "continuous_accelerations"),
        ("stage rows", assembly, "build_stages"),
        ("re-checks", F, "grid_violation"),
        ("re-checks", R, "_verify"),
    ]


class Clock:
    """Exclusive time per kind: each second goes to the innermost wrapped call running."""

    def __init__(self):
        self._stack = []  # [kind, start, time of wrapped calls inside]
        self._saved = []
        self.reset()

    def wrap(self, kind, fn):
        def wrapper(*args, **kwargs):
            self.calls[kind] += 1
            self._stack.append([kind, time.perf_counter(), 0.0])
            try:
                return fn(*args, **kwargs)
            finally:
                k, t0, inner = self._stack.pop()
                dt = time.perf_counter() - t0
                self.spent[k] += dt - inner
                if self._stack:
                    self._stack[-1][2] += dt

        return wrapper

    def install(self):
        """Wrap every target, in its own module and wherever a module of topp_human imported
        it by name."""
        from topp_human.solver import problem

        modules = [m for name, m in sys.modules.items() if name.startswith("topp_human")]
        for kind, owner, attr in _targets():
            fn = owner.__dict__[attr]
            new = self.wrap(kind, fn)
            self._saved.append((owner, attr, fn))
            setattr(owner, attr, new)
            if isinstance(owner, type):
                continue
            for m in modules:
                for name, value in list(vars(m).items()):
                    if value is fn and m is not owner:
                        self._saved.append((m, name, fn))
                        setattr(m, name, new)
        solve = problem.StepProblem.solve

        def counted(*args, **kwargs):  # counted, not timed (its time is the kinds')
            self.calls["stage-problem solves"] += 1
            return solve(*args, **kwargs)

        self._saved.append((problem.StepProblem, "solve", solve))
        problem.StepProblem.solve = counted

    def uninstall(self):
        for owner, attr, fn in reversed(self._saved):
            setattr(owner, attr, fn)
        self._saved.clear()

    def reset(self):
        self.spent = dict.fromkeys(KINDS, 0.0)
        self.calls = dict.fromkeys((*KINDS, "stage-problem solves"), 0)

    @property
    def counts(self) -> dict:
        """The stage sets (calls of ``build_stages``) and stage-problem solves so far."""
        return {"stage sets": self.calls["stage rows"],
                "stage-problem solves": self.calls["stage-problem solves"]}  # fmt: skip


def _people(n):
    """The population's first ``n`` young men (default body, the study's calibration), as
    Subjects."""
    import topp_human as th
    from topp_human.studies import monte_carlo as P

    group, body = ("male", "18-25"), {"mass": 70.0, "height": 1.7}
    for i in range(n):
        strength = P.person_strength(*group, P.draw(*group, i), calibration="young", **body)
        yield P.with_strength(th.Subject(**body, sex=group[0], age_group=group[1]), strength)


def _solve(clock, subject, **kw):
    """One solve: ``(wall time, the kinds' times, the counts, the speed)`` (speed None: no
    step); ``kw``: :func:`topp_human.solve`'s keywords (``explain=False`` unless given)."""
    import topp_human as th

    clock.reset()
    t0 = time.perf_counter()
    try:
        speed = th.solve(subject, **{"explain": False, **kw}).average_speed
    except th.ToppHumanError:
        speed = None
    return time.perf_counter() - t0, dict(clock.spent), dict(clock.counts), speed


def _wrapped(clock, subject, **kw):
    """:func:`_solve` with the wrappers installed for that solve only."""
    clock.install()
    try:
        return _solve(clock, subject, **kw)
    finally:
        clock.uninstall()


def _measure(clock, subjects, between=None):
    """Each subject solved twice in turn, plain and with the wrappers (installed for that
    solve only), so that both see the same load: ``(plain, wrapped)`` lists of
    :func:`_solve`'s tuples; ``between`` is called after each pair (the toppra baseline)."""
    plain, wrapped = [], []
    for subject in subjects:
        plain.append(_solve(clock, subject))
        wrapped.append(_wrapped(clock, subject))
        if between is not None:
            between()
    return plain, wrapped


def _table(title, rows, budget):
    walls = [r[0] for r in rows]
    total = statistics.median(walls)
    med = {k: statistics.median(r[1][k] for r in rows) for k in KINDS}
    med["the rest"] = statistics.median(r[0] - sum(r[1].values()) for r in rows)
    counts = {k: statistics.median(r[2][k] for r in rows) for k in rows[0][2]}
    print(f"\n{title}: {len(rows)} solves, median {1e3 * total:.1f} ms; per solve (medians) "
          + ", ".join(f"{v:g} {k}" for k, v in counts.items()))  # fmt: skip
    print("\n| kind of work | median [ms] | share of the median solve |")
    print("|---|---|---|")
    for k, v in med.items():
        print(f"| {k} | {1e3 * v:.1f} | {100 * v / total:.0f} % |")
    print("\n| taken away (no time at all) | what the solve would still cost [ms] | target [ms] "
          "| still over the target |")  # fmt: skip
    print("|---|---|---|---|")
    left = total
    gone = []
    for k in (*KINDS, "the rest"):
        left -= med[k]
        gone.append(k)
        print(f"| {' + '.join(gone)} | {1e3 * max(left, 0.0):.1f} | {1e3 * budget:.1f} | "
              f"{max(left, 0.0) / budget:.1f}× |")  # fmt: skip
        if left <= budget:
            break
    return counts


def main(rounds: int = 15, people: int = 10) -> None:
    import topp_human as th

    path = th.step_path()
    base = []

    def baseline():
        base.append(bench._toppra_baseline(path, 100))

    th.solve()  # warm-up: imports, the shipped fit, numpy's first calls
    baseline()
    base.clear()
    subjects = list(_people(people))
    clock = Clock()
    plain, default = _measure(clock, [None] * rounds, baseline)
    plain_people, persons = _measure(clock, subjects)
    assert [r[3] for r in default] == [r[3] for r in plain], "the wrappers changed a speed"
    assert [r[3] for r in persons] == [r[3] for r in plain_people], "the wrappers changed a speed"
    pass_time = statistics.median(base)
    print(f"# issue 20's targets against today's solve ({time.strftime('%Y-%m-%d')}); one bare "
          f"toppra seidel pass on 100 stages (after each default solve): median "
          f"{1e3 * pass_time:.2f} ms")  # fmt: skip
    print(f"# unwrapped, in the same run: the default solve {_ms(plain)} ms, a person "
          f"{_ms(plain_people)} ms (medians, each solve just before its wrapped one); the tables "
          "are of the wrapped solves")  # fmt: skip
    counts = _table("The default verified solve", default, 20.0 * pass_time)
    sets = counts["stage sets"]
    print(f"\n20 toppra passes are {1e3 * 20.0 * pass_time:.1f} ms: "
          f"{1e3 * 20.0 * pass_time / sets:.1f} ms for each of the default's {sets:g} stage "
          "sets.")  # fmt: skip
    solved = [r for r in persons if r[3] is not None]
    print(f"\n{len(solved)} of {people} people have a step.")
    counts = _table("A population person (all of them)", persons, 0.03)
    print(f"\n0.03 s a person is {30.0 / counts['stage sets']:.1f} ms for each of a person's "
          f"{counts['stage sets']:g} stage sets (median).")  # fmt: skip
    print(f"\nspeeds unchanged by the wrappers: default {plain[0][3]!r} m/s")


#: ``nearest``'s configurations: name -> (solve keywords, stages of its toppra pass): the
#: first two of ``solve.py compare``'s cases, then the solves with one stage set (limits that
#: do not depend on the velocity) on 100, 400 and 1600 stages (the last two also ``compare``'s).
NEAREST = {
    **{k: bench.COMPARE_CASES[k] for k in list(bench.COMPARE_CASES)[:2]},
    **{
        f"{name}, one grid, {n} stages": (
            dict(grid_tolerance=None, **limits, **({} if n == 100 else {"n_grid": n})),
            n,
        )
        for n in (100, 400, 1600)
        for name, limits in (
            ("limits at rest", dict(velocity_dependent=False)),
            ("isometric limits", dict(torque_limits="isometric")),
        )
    },
}


def _count(clock, subject, **kw):
    """The stage sets of one :func:`_solve` with the wrappers, and its speed."""
    _, _, counts, speed = _wrapped(clock, subject, **kw)
    return counts["stage sets"], speed


def nearest(rounds: int = 7, people: int = 6) -> None:
    """The configurations of :data:`NEAREST` against the 20 toppra passes, and people with
    and without velocity-dependent limits against 0.03 s (module docstring)."""
    import topp_human as th

    path = th.step_path()
    clock = Clock()
    walls = {name: [] for name in NEAREST}
    passes = {name: [] for name in NEAREST}
    sets, speeds = {}, {}
    for name, (kw, n) in NEAREST.items():  # warm-up, and the stage sets counted
        th.solve(**kw)
        bench._toppra_baseline(path, n)
        sets[name], speeds[name] = _count(clock, None, explain=True, **kw)
    for _ in range(rounds):
        for name, (kw, n) in NEAREST.items():
            wall, _, _, speed = _solve(clock, None, explain=True, **kw)  # as solve.py's
            walls[name].append(wall)
            passes[name].append(bench._toppra_baseline(path, n))
            assert speed == speeds[name], f"{name}: the wrappers changed the speed"
    print(f"# issue 20's ratio target per stage set ({time.strftime('%Y-%m-%d')}); each "
          f"configuration {rounds} times, a toppra pass on its grid after each solve")  # fmt: skip
    print("\n| configuration | stage sets | median solve [ms] | toppra pass [ms] | ratio "
          "(target ≤ 20) | ratio per stage set | speed [m/s] |")  # fmt: skip
    print("|---|---|---|---|---|---|---|")
    for name in NEAREST:
        wall, base = statistics.median(walls[name]), statistics.median(passes[name])
        ratio = wall / base
        print(f"| {name} | {sets[name]} | {1e3 * wall:.1f} | {1e3 * base:.2f} | {ratio:.1f} "
              f"| {ratio / sets[name]:.1f} | {speeds[name]:.4f} |")  # fmt: skip
    subjects = list(_people(people))
    cases = {"Anderson limits (the study's)": {}, "limits at rest": dict(velocity_dependent=False)}
    print(f"\n| a population person ({people} young men) | stage sets: median (range) | "
          "median [ms] | min [ms] | max [ms] | over 0.03 s | people with a step |")  # fmt: skip
    print("|---|---|---|---|---|---|---|")
    for label, kw in cases.items():
        counted = [_count(clock, subject, **kw) for subject in subjects]
        times = []
        for _ in range(2):
            for subject, (_, speed) in zip(subjects, counted, strict=True):
                wall, _, _, got = _solve(clock, subject, **kw)
                times.append(wall)
                assert got == speed, f"{label}: the wrappers changed a speed"
        med = statistics.median(times)
        n_sets = [c[0] for c in counted]
        print(f"| {label} | {statistics.median(n_sets):g} ({min(n_sets)}-{max(n_sets)}) | "
              f"{1e3 * med:.1f} | "
              f"{1e3 * min(times):.1f} | {1e3 * max(times):.1f} | {med / 0.03:.1f}× | "
              f"{sum(c[1] is not None for c in counted)} of {people} |")  # fmt: skip


def _ms(rows) -> str:
    return f"{1e3 * statistics.median(r[0] for r in rows):.1f}"


if __name__ == "__main__":
    if sys.argv[1:2] == ["nearest"]:
        nearest(*(int(a) for a in sys.argv[2:4]))
    else:
        main(*(int(a) for a in sys.argv[1:3]))
