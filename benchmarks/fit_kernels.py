"""Where a result's dependence on numpy's SIMD kernels comes from: the path fit, not the solve.

Run from the repository root on an x86-64 machine with AVX-512 (about 20 s; with ``--tight``
about 3 minutes)::

    python benchmarks/fit_kernels.py [--tight]

Person 59 of ``warm_check.py``'s draw (``tests/test_warm_check.py``'s ``HELD_BACK``: a woman
over 65, 70.52 kg, 1.6415 m, D_s = 0.3028 H; her body and step length have no shipped fit) is
solved in four
processes: with numpy's own kernels and with its AVX2 kernels
(``NPY_DISABLE_CPU_FEATURES``), each on its own path fit and on the other's (the fit's
parameters passed between the processes). Printed: the speeds of the four, the two fits'
costs, evaluations and largest parameter difference. Equal speeds on the same fit mean that
the solve does not depend on the kernels beyond rounding; the fits' difference is what moves
the speed. With ``--tight``: both fits run on at ``FitOptions.tolerance = 1e-10`` (up to 2000
evaluations) instead of the default 1e-6, to show where the default fit stops.
"""

from __future__ import annotations

import json
import os
import subprocess
import sys
import tempfile

AVX2 = "X86_V4 AVX512F AVX512CD AVX512_SKX AVX512_CLX AVX512_CNL AVX512_ICL AVX512_SPR"

_WORKER = r"""
import dataclasses, importlib, json, sys
import numpy as np
import topp_human as th
from topp_human.api import solve_options
from topp_human.path.fit import FitResult
sp = importlib.import_module("topp_human.path.step_path")
mode, path, tol = sys.argv[1], sys.argv[2], float(sys.argv[3])
sys.path.insert(0, sys.argv[4])
from warm_check import drawn_people
*_, subject, length = list(drawn_people(60))[59]
fit_path = sp.fit_path
if mode == "load":
    with open(path) as f:
        saved = json.load(f)
    sp.fit_path = lambda *a, **k: FitResult(np.array(saved["p"]), saved["cost"], 0, 0.0, "")
else:
    def fit(model, options=None, *a, **k):
        if tol:
            options = dataclasses.replace(options, tolerance=tol, max_evaluations=2000)
        fit.out = fit_path(model, options, *a, **k)
        return fit.out
    sp.fit_path = fit
options = th.SolveOptions(grid_tolerance=None, explain=False, step_length=length)
speed = solve_options(subject, options).average_speed
if mode == "save":
    with open(path, "w") as f:
        json.dump({"p": fit.out.parameters.tolist(), "cost": fit.out.cost,
                   "evaluations": fit.out.evaluations}, f)
print(json.dumps({"speed": speed}))
"""


def _run(kernels: str, mode: str, path: str, tol: float) -> float:
    env = dict(os.environ)
    env.pop("NPY_DISABLE_CPU_FEATURES", None)
    if kernels == "AVX2":
        env["NPY_DISABLE_CPU_FEATURES"] = AVX2
    out = subprocess.run(
        [sys.executable, "-c", _WORKER, mode, path, str(tol), os.path.dirname(__file__)],
        env=env, capture_output=True, text=True, check=True,
    )  # fmt: skip
    return json.loads(out.stdout.strip().splitlines()[-1])["speed"]


def main(argv=None) -> None:
    tight = "--tight" in (sys.argv[1:] if argv is None else argv)
    tol = 1e-10 if tight else 0.0
    with tempfile.TemporaryDirectory() as tmp:
        fits = {k: os.path.join(tmp, f"{k}.json") for k in ("own", "AVX2")}
        speeds = {}
        for k in fits:
            speeds[(k, k)] = _run(k, "save", fits[k], tol)
        for k, other in (("own", "AVX2"), ("AVX2", "own")):
            speeds[(k, other)] = _run(k, "load", fits[other], tol)
        saved = {}
        for k, name in fits.items():
            with open(name) as f:
                saved[k] = json.load(f)
    print(f"FitOptions.tolerance = {tol or 1e-6:g}\n")
    print("| kernels of the solve | on the fit of own kernels [m/s] | on the AVX2 fit [m/s] |")
    print("|---|---|---|")
    for k in ("own", "AVX2"):
        print(f"| {k} | {speeds[(k, 'own')]!r} | {speeds[(k, 'AVX2')]!r} |")
    diff = max(abs(a - b) for a, b in zip(saved["own"]["p"], saved["AVX2"]["p"], strict=True))
    print(
        f"\nfits: cost {saved['own']['cost']!r} (own kernels, {saved['own']['evaluations']} "
        f"evaluations) and {saved['AVX2']['cost']!r} (AVX2, {saved['AVX2']['evaluations']}); "
        f"largest parameter difference {diff:.3g}"
    )
    same_fit = max(abs(speeds[("own", k)] / speeds[("AVX2", k)] - 1.0) for k in ("own", "AVX2"))
    between = abs(speeds[("own", "own")] / speeds[("AVX2", "AVX2")] - 1.0)
    print(f"relative speed difference: {same_fit:.1e} on the same fit, {between:.1e} between "
          "the two processes' own fits")  # fmt: skip


if __name__ == "__main__":
    main()
