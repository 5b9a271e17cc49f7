"""The build of the compiled kernels; everything else of the project is in pyproject.toml.

``topp_human.compiled_kernels`` (docs/architecture.md, "Compiled kernels") is built from Cython
as an optional extension: without a C compiler the install goes on, and the kernels'
pure-Python twins run, the same numbers more slowly. ``-ffp-contract=off`` keeps ``a * b + c``
rounded twice, as Python and numpy round it (no fused multiply-add), so that both give the same
numbers bit for bit.
"""

from setuptools import Extension, setup

setup(
    ext_modules=[
        Extension(
            "topp_human.compiled_kernels",
            ["topp_human/compiled_kernels.pyx"],
            extra_compile_args=["-ffp-contract=off"],
            optional=True,
        )
    ]
)
