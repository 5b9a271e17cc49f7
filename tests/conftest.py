"""The suite's numerical platform: numpy's x86-64 kernels up to X86_V3 (AVX2).

numpy chooses its SIMD kernels when it is imported, by what the CPU offers. On a machine with
AVX-512 (numpy's X86_V4 and AVX512_ICL targets) its kernels of sin, cos, exp and the like round
some results differently in the last bit from the AVX2 ones. The stored references of the suite
and the numbers quoted in the docs were computed with the AVX2 kernels. A last-bit difference
mostly stays one (the default subject's main job prints the same 6.609 km/h ± 0.038 % on both),
but the dynamic path fit of a body or step length without a shipped warm start can amplify it
into another local minimum of the fit's cost. On an AVX-512 machine (AMD EPYC, numpy 2.4.6,
scipy 1.17.1, 2026-12-24) 21 tests of the suite failed for that reason alone: the ablation
tutorial's 6.587 km/h at 0.65 m became 6.581 km/h, the default subject's cold fit ended at cost
4.19 instead of 3.40, the grid points of five stored cases moved by up to 6e-11. With the kernels
below AVX-512 all 21 passed (``docs/status.md``, "Results and the CPU").

So that the suite checks the documented numbers on every x86-64 machine, this file asks numpy for
kernels up to X86_V3, before anything imports numpy (pytest reads this file first). A
``NPY_DISABLE_CPU_FEATURES`` set by the caller is kept: ``NPY_DISABLE_CPU_FEATURES= python -m
pytest`` runs the suite on the CPU's own kernels (expect those tests to fail on AVX-512). The
names cover numpy 2.x's targets and the older AVX512_* ones; numpy ignores those the CPU lacks.
"""

from __future__ import annotations

import os
import sys

#: numpy's dispatch targets above X86_V3 (AVX2, FMA3), by their names in numpy 1.x and 2.x.
ABOVE_AVX2 = "X86_V4 AVX512F AVX512CD AVX512_SKX AVX512_CLX AVX512_CNL AVX512_ICL AVX512_SPR"

#: How the kernels were chosen: "pinned" (this file set the variable before numpy's import),
#: "caller" (the caller's own NPY_DISABLE_CPU_FEATURES kept) or "too late" (numpy was imported
#: before this file: the pin cannot act; tests/test_platform.py fails then).
if "numpy" in sys.modules:
    KERNELS = "too late"
elif "NPY_DISABLE_CPU_FEATURES" in os.environ:
    KERNELS = "caller"
else:
    os.environ["NPY_DISABLE_CPU_FEATURES"] = ABOVE_AVX2
    KERNELS = "pinned"
