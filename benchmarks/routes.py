"""Where the default verified solve spends its time, and three routes measured against it.

Run from the repository root (about two minutes on 2 cores)::

    python benchmarks/routes.py [ROUNDS]
    python benchmarks/routes.py cached [PROCESSES]   # Table 5 alone (default 7 processes)

Prints five tables (medians over ROUNDS solves, default 15, after a warm-up):

1. **Parts**: the default verified solve (:func:`topp_human.solve` of the default subject)
   split into its stage-problem solves (the static solve, the start, each climb iteration,
   the grid-error check's warm start), the two problem builds (the 100- and the 203-stage
   grid), the re-check of each step at its grid points, the returned step's tangent stages
   and continuous s̈ (:func:`~topp_human.solver.passes.continuous_accelerations`), the Result
   with its re-check on the denser grid, and the rest. Each part is timed by a wrapper
   around the function that does it (only the outermost wrapper counts).
2. **Two threads**: the inner lines of the torque limits (:func:`_inner_lines_by_blocks`, every
   point's line computed on its own) split over two threads against one, the two ways
   interleaved round by round in this process (numpy releases the GIL inside its loops).
3. **The garbage collector**: the time in Python's cyclic collector per solve
   (``gc.callbacks``), and the solve with the collector disabled against enabled, interleaved.
4. **A compiled limit kernel**: the torque limits along ṡ (:class:`_AlongSpeed`, the most
   called numpy kernel of the inner lines) written as a numba kernel with the same
   floating-point operations in the same order, on the calls of one default solve: bit for
   bit against numpy, and its time against numpy's. Skipped with a message when numba is not
   installed (``pip install numba``); numba is not a dependency of topp_human.
5. **numba's disk cache**: what numba costs a new process, as a command-line solve would pay
   it: the import, Table 4's kernel compiled (the first process, an empty cache) or loaded
   from the cache (the later ones) and called once, and the same kernel again through a second
   dispatcher (what each further kernel costs once numba is running), each process fresh,
   ``NUMBA_CACHE_DIR`` a new folder. Skipped like Table 4.

The routes change no result: the threads and the collector leave every operation as it is,
and the kernel is checked bit for bit; the speeds are compared and printed.
"""

from __future__ import annotations

import gc
import statistics
import sys
import time
from concurrent.futures import ThreadPoolExecutor

import numpy as np


def _median_ms(values) -> str:
    return f"{1e3 * statistics.median(values):.1f}"


def parts(subject, rounds: int) -> None:
    """Table 1: the solve by part."""
    import topp_human as th
    from topp_human import api
    from topp_human.solver import fixed_point as F
    from topp_human.solver import problem as P
    from topp_human.solver import strategies as S

    record: dict = {}
    stack: list = []

    def timed(label_of, fn):
        def wrapper(*args, **kwargs):
            label = label_of(args, kwargs)
            stack.append(label)
            t0 = time.perf_counter()
            try:
                return fn(*args, **kwargs)
            finally:
                dt = time.perf_counter() - t0
                stack.pop()
                if not stack:  # only the outermost timed call counts (no double counting)
                    record.setdefault(label, []).append(dt)

        return wrapper

    def solve_label(args, kwargs):
        frame = sys._getframe(2)
        name = frame.f_code.co_name
        if name == "feasible_start":
            warm = sys._getframe(3).f_locals.get("warm") is not None
            return "check: warm start solve (203 stages)" if warm else "coarse: start solve"
        if name == "_climb_to_fixed_point":
            return "coarse: static solve"
        if name == "climb":
            return "coarse: climb iteration(s)"
        return f"solve from {name}"

    def build_label(args, kwargs):
        n = args[2] if len(args) > 2 else kwargs.get("n_grid")
        return "problem build (203 stages)" if isinstance(n, dict) else "problem build (100)"

    saved = (P.StepProblem.solve, S.build_problem, api.build_result, F._verified,
             S.tangent_stages, S.continuous_accelerations)  # fmt: skip
    P.StepProblem.solve = timed(solve_label, saved[0])
    S.build_problem = timed(build_label, saved[1])
    api.build_result = timed(lambda a, k: "returned step: its Result and re-check", saved[2])
    F._verified = timed(lambda a, k: "re-check of each step at its grid points", saved[3])
    S.tangent_stages = timed(lambda a, k: "returned step: its tangent stages", saved[4])
    S.continuous_accelerations = timed(lambda a, k: "returned step: continuous s̈", saved[5])
    try:
        th.solve(subject)
        record.clear()
        totals = []
        per_round = []
        for _ in range(rounds):
            before = {k: len(v) for k, v in record.items()}
            t0 = time.perf_counter()
            th.solve(subject)
            totals.append(time.perf_counter() - t0)
            per_round.append({k: sum(v[before.get(k, 0) :]) for k, v in record.items()})
    finally:
        (P.StepProblem.solve, S.build_problem, api.build_result, F._verified,
         S.tangent_stages, S.continuous_accelerations) = saved  # fmt: skip
    labels = sorted(per_round[0], key=lambda k: -statistics.median(r.get(k, 0) for r in per_round))
    total = statistics.median(totals)
    print(f"\nTable 1. The default verified solve by part ({rounds} solves, medians)\n")
    print("| part | calls per solve | median [ms] | share of the median total |")
    print("|---|---|---|---|")
    accounted = 0.0
    for k in labels:
        med = statistics.median(r.get(k, 0.0) for r in per_round)
        accounted += med
        calls = len(record[k]) / rounds
        print(f"| {k} | {calls:g} | {1e3 * med:.1f} | {100 * med / total:.0f} % |")
    rest = total - accounted
    print(f"| the rest | | {1e3 * rest:.1f} | "
          f"{100 * rest / total:.0f} % |")  # fmt: skip
    print(f"| **total** | | **{1e3 * total:.1f}** | 100 % |")


def threads(subject, rounds: int) -> None:
    """Table 2: the inner lines over two threads against one."""
    import topp_human as th
    from topp_human.constraints import torque as T

    pool = ThreadPoolExecutor(2)
    serial = T._inner_lines_by_blocks
    inner = T._inner_lines

    def two_threads(limits_at, s_lo, s_a, s_hi, values, tangents, kinks=None, check=False):
        n = s_lo.shape[0]
        if n < 4:
            return serial(limits_at, s_lo, s_a, s_hi, values, tangents, kinks, check)
        futures = []
        for idx in (np.arange(0, n // 2), np.arange(n // 2, n)):

            def limits_block(sd, rows, which=None, idx=idx):
                return limits_at(sd, idx if rows is None else idx[rows], which)

            futures.append(pool.submit(
                inner, limits_block, s_lo[idx], s_a[idx], s_hi[idx],
                (values[0][idx], values[1][idx]), (tangents[0][idx], tangents[1][idx]),
                None if kinks is None else kinks[idx], check,
            ))  # fmt: skip
        got = [f.result() for f in futures]
        return tuple(
            tuple(np.concatenate([p[side][j] for p in got]) for j in (0, 1)) for side in (0, 1)
        )

    times = {"one thread (as is)": [], "two threads": []}
    speeds = {}
    for way in (serial, two_threads):  # warm-up of each
        T._inner_lines_by_blocks = way
        th.solve(subject)
    try:
        for _ in range(rounds):
            for label, way in (("one thread (as is)", serial), ("two threads", two_threads)):
                T._inner_lines_by_blocks = way
                t0 = time.perf_counter()
                res = th.solve(subject)
                times[label].append(time.perf_counter() - t0)
                speeds[label] = res.average_speed
    finally:
        T._inner_lines_by_blocks = serial
        pool.shutdown()
    one, two = (statistics.median(times[k]) for k in times)
    print(f"\nTable 2. The inner lines over two threads ({rounds} rounds, interleaved)\n")
    print("| way | median solve [ms] | ratio to one thread | speed [m/s] |")
    print("|---|---|---|---|")
    for k, v in times.items():
        print(f"| {k} | {_median_ms(v)} | {statistics.median(v) / one:.2f} | {speeds[k]!r} |")
    print(f"\nTwo threads take {two / one:.2f} times as long as one.")


def collector(subject, rounds: int) -> None:
    """Table 3: the cyclic garbage collector's share."""
    import topp_human as th

    th.solve(subject)
    spent = []
    start = [0.0]

    def callback(phase, info):
        if phase == "start":
            start[0] = time.perf_counter()
        else:
            spent.append(time.perf_counter() - start[0])

    times = {"collector enabled (as is)": [], "collector disabled": []}
    gc.callbacks.append(callback)
    try:
        for _ in range(rounds):
            spent.clear()
            t0 = time.perf_counter()
            th.solve(subject)
            times["collector enabled (as is)"].append(time.perf_counter() - t0)
            in_gc = sum(spent)
            times.setdefault("in the collector", []).append(in_gc)
            gc.disable()
            try:
                t0 = time.perf_counter()
                th.solve(subject)
                times["collector disabled"].append(time.perf_counter() - t0)
            finally:
                gc.enable()
    finally:
        gc.callbacks.remove(callback)
    on = statistics.median(times["collector enabled (as is)"])
    print(f"\nTable 3. Python's cyclic garbage collector ({rounds} rounds, interleaved)\n")
    print("| measure | median [ms] | share of the solve |")
    print("|---|---|---|")
    for k, v in times.items():
        print(f"| {k} | {_median_ms(v)} | {100 * statistics.median(v) / on:.0f} % |")


def limits_kernel(tab, sd, side, out):
    """:class:`~topp_human.constraints.torque._AlongSpeed`'s operations, entry by entry, for
    numba (Tables 4 and 5): one side's limits (``side`` 0: tau_min, 1: tau_max) of the rows
    ``tab`` (shape (R, 8), one side's table) at ṡ = ``sd`` (shape (R, M)), written to ``out``
    (shape (R, M)) [N·m]."""
    n_rows, n_sd = sd.shape
    clamp = False
    boost = False
    for r in range(n_rows):
        clamp = clamp or np.isfinite(tab[r, 3])
        boost = boost or tab[r, 4] != 0.0
    for r in range(n_rows):
        a, b, c, hold, c6, k, p, sp = tab[r, 0], tab[r, 1], tab[r, 2], tab[r, 3], \
            tab[r, 4], tab[r, 5], tab[r, 6], tab[r, 7]  # fmt: skip
        for j in range(n_sd):
            u = sp * sd[r, j]
            if clamp:
                u = min(u, hold)
            num = b * u
            num += a
            den = c * u
            den += a
            if num > 0.0:
                num = num / den
            num = max(num, 0.0)
            if boost:
                f = c6 * u
                f += 1.0
                num *= f
            num *= k
            out[r, j] = p - num if side == 0 else num + p


def compiled(subject, rounds: int) -> None:
    """Table 4: the torque limits along ṡ as a numba kernel, on the calls of one solve."""
    try:
        import numba
    except ImportError:
        print("\nTable 4 skipped: numba is not installed (`pip install numba` to measure it).")
        return
    import topp_human as th
    from topp_human.constraints import torque as T

    calls = []
    numpy_call = T._AlongSpeed.__call__

    def capture(self, sd, rows, which=None):
        calls.append((self, np.array(sd), None if rows is None else np.array(rows), which))
        return numpy_call(self, sd, rows, which)

    T._AlongSpeed.__call__ = capture
    try:
        th.solve(subject)
    finally:
        T._AlongSpeed.__call__ = numpy_call

    side_kernel = numba.njit(cache=False)(limits_kernel)

    def kernel_call(self, sd, rows, which=None):
        got = [None, None]
        for side in (0, 1) if which is None else (which,):
            tab = self.tables[side] if rows is None else self.tables[side][rows]
            out = np.empty(sd.shape)
            side_kernel(np.ascontiguousarray(tab), np.ascontiguousarray(sd), side, out)
            got[side] = out
        return got[0], got[1]

    differ = compared = 0
    for self, sd, rows, which in calls:
        for x, y in zip(numpy_call(self, sd, rows, which), kernel_call(self, sd, rows, which),
                        strict=True):  # fmt: skip
            if x is not None:
                compared += 1
                differ += not np.array_equal(x.view(np.int64), y.view(np.int64))

    def all_calls(fn):
        t0 = time.perf_counter()
        for self, sd, rows, which in calls:
            fn(self, sd, rows, which)
        return time.perf_counter() - t0

    times = {"numpy (as is)": [], f"numba {numba.__version__}": []}
    for _ in range(rounds):
        times["numpy (as is)"].append(all_calls(numpy_call))
        times[f"numba {numba.__version__}"].append(all_calls(kernel_call))
    base = statistics.median(times["numpy (as is)"])
    print(f"\nTable 4. The torque limits along ṡ on the {len(calls)} calls of one default solve "
          f"({rounds} rounds)\n")  # fmt: skip
    print("| kernel | median, all calls [ms] | ratio to numpy | results that differ in a bit |")
    print("|---|---|---|---|")
    for k, v in times.items():
        print(f"| {k} | {_median_ms(v)} | {statistics.median(v) / base:.2f} | "
              f"{0 if k.startswith('numpy') else differ} of {compared} |")  # fmt: skip


_CACHED = r"""
import json, sys, time
import numpy as np
t0 = time.perf_counter()
import numba
t1 = time.perf_counter()
sys.path.insert(0, sys.argv[1])
import routes
kernel = numba.njit(cache=True)(routes.limits_kernel)
tab = np.zeros((2, 8))
sd = np.ones((2, 3))
out = np.empty((2, 3))
kernel(tab, sd, 0, out)
t2 = time.perf_counter()
again = numba.njit(cache=True)(routes.limits_kernel)  # a second dispatcher: a further kernel
again(tab, sd, 0, out)
t3 = time.perf_counter()
print(json.dumps([t1 - t0, t2 - t1, t3 - t2]))
"""


def cached(processes: int) -> None:
    """Table 5: what numba costs a new process with its disk cache: the import, the kernel of
    Table 4 compiled (the first process, an empty cache) or loaded from the cache (the others)
    and called once, and the same kernel through a second dispatcher (a further kernel), each
    in a fresh process with ``NUMBA_CACHE_DIR`` a new folder."""
    import json
    import os
    import subprocess
    import tempfile

    try:
        import numba
    except ImportError:
        print("\nTable 5 skipped: numba is not installed (`pip install numba` to measure it).")
        return
    here = os.path.dirname(os.path.abspath(__file__))
    rows = []
    with tempfile.TemporaryDirectory() as cache:
        env = dict(os.environ, NUMBA_CACHE_DIR=cache)
        for _ in range(processes):
            t0 = time.perf_counter()
            out = subprocess.run([sys.executable, "-c", _CACHED, here], env=env, check=True,
                                 capture_output=True, text=True).stdout  # fmt: skip
            rows.append((*json.loads(out), time.perf_counter() - t0))
        files = sum(len(f) for _, _, f in os.walk(cache))
    first, later = rows[0], rows[1:]
    print(
        f"\nTable 5. numba {numba.__version__} in a new process, with its disk cache "
        f"({processes} processes in turn; the cache held {files} files after them)\n"
    )
    print("| process | import numba [s] | the kernel compiled or loaded, and called once [s] "
          "| the same kernel again by a second dispatcher [s] | whole process [s] |")  # fmt: skip
    print("|---|---|---|---|---|")
    cells = " | ".join(f"{v:.3f}" for v in first)
    print(f"| first (empty cache: compiled) | {cells} |")
    if later:
        cells = " | ".join(f"{statistics.median(r[j] for r in later):.3f}" for j in range(4))
        print(f"| later (from the cache), median of {len(later)} | {cells} |")


def main(rounds: int = 15) -> None:
    import topp_human as th

    subject = th.Subject.default()
    parts(subject, rounds)
    threads(subject, rounds)
    collector(subject, rounds)
    compiled(subject, rounds)
    cached(7)


if __name__ == "__main__":
    if sys.argv[1:2] == ["cached"]:
        cached(int(sys.argv[2]) if len(sys.argv) > 2 else 7)
    else:
        main(int(sys.argv[1]) if len(sys.argv) > 1 else 15)
