"""The suite runs on numpy's kernels up to X86_V3 (``tests/conftest.py``): check that it does.

The pin works only if numpy was not imported before ``tests/conftest.py`` set
``NPY_DISABLE_CPU_FEATURES``; if a plugin or a changed conftest imported it first, this test says
so (the docs-number tests would then fail on an AVX-512 machine for a reason they do not name).
"""

from __future__ import annotations

import platform

import numpy as np
import pytest
from conftest import KERNELS

try:
    from numpy._core._multiarray_umath import __cpu_features__ as FEATURES
except ImportError:  # numpy 1.x
    from numpy.core._multiarray_umath import __cpu_features__ as FEATURES


@pytest.mark.skipif(platform.machine() not in ("x86_64", "AMD64"), reason="x86-64 kernels only")
def test_numpy_runs_no_kernel_above_avx2():
    if KERNELS == "caller":
        pytest.skip("NPY_DISABLE_CPU_FEATURES was set by the caller (its own kernels asked)")
    assert KERNELS == "pinned", "numpy was imported before tests/conftest.py could pin its kernels"
    # numpy's dispatch targets above AVX2 (a disabled one reads False; the AVX512F-style
    # feature flags stay True, they are no targets of numpy 2's dispatch)
    active = sorted(f for f in ("X86_V4", "AVX512_SKX", "AVX512_ICL", "AVX512_SPR")
                    if FEATURES.get(f))  # fmt: skip
    assert not active, (
        f"numpy {np.__version__} runs its {', '.join(active)} kernels although tests/conftest.py "
        "disabled them before its import: numpy may name its targets otherwise now (update "
        "conftest.ABOVE_AVX2)"
    )
