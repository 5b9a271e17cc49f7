"""Which implementation of the compiled kernels runs: the Cython module
:mod:`topp_human.compiled_kernels`, built at install, or the pure-Python twins beside the code
that calls them.

The kernels are the innermost scalar and element-wise loops of the solve: the polygon queries
of the passes and the hull's monotone chain (:mod:`topp_human.solver.projection`), and the
torque limits along ṡ of the torque lines (:mod:`topp_human.constraints.torque`). Each does
the floating-point operations of its twin in the same order on the same doubles, so both give
the same numbers bit for bit (``tests/test_kernels.py``); the twins are the oracle and the
fallback where the module is not built (an install without a C compiler goes on without it).

The environment variable ``TOPP_HUMAN_KERNELS``, read once at import, chooses: ``compiled``
(an error where the module is not built), ``python`` (the twins), or unset (the compiled
kernels where built, else the twins, logged at INFO).
"""

from __future__ import annotations

import logging
import os
from types import SimpleNamespace

from .errors import ConfigError

#: The kernels of :mod:`topp_human.compiled_kernels` that the solver binds.
NAMES = (
    "x_range",
    "slice_range",
    "hull",
    "along_speed",
    "segment_ends",
    "section_points",
    "stage_parts",
)

try:
    # (the module by its full name: ``from . import`` would read as importing the package)
    import topp_human.compiled_kernels as compiled_kernels

    _BUILT = SimpleNamespace(**{name: getattr(compiled_kernels, name) for name in NAMES})
except (ImportError, AttributeError) as exc:  # not built (no C compiler), or an older build
    _BUILT, _MISSING = None, exc
else:
    _MISSING = None

logger = logging.getLogger(__name__)

__all__ = ["CHOICES", "KERNELS", "NAMES", "compiled"]

#: The values of ``TOPP_HUMAN_KERNELS`` (besides unset).
CHOICES = ("compiled", "python")


def _choose(built, missing):
    """The compiled kernels ``built`` (a namespace of them, or None where ``missing``, the
    ImportError, says why), or None for the twins, as ``TOPP_HUMAN_KERNELS`` asks."""
    asked = os.environ.get("TOPP_HUMAN_KERNELS", "")
    if asked not in ("", *CHOICES):
        raise ConfigError(
            f"TOPP_HUMAN_KERNELS={asked!r}: use 'compiled' (the kernels built at install, an "
            "error where they are not), 'python' (their pure-Python twins, the same numbers "
            "more slowly) or leave it unset (the compiled ones where built)."
        )
    if asked == "python":
        return None
    if built is None:
        if asked == "compiled":
            raise ConfigError(
                f"TOPP_HUMAN_KERNELS='compiled' but the kernels are not built ({missing}): "
                'install from the source tree with a C compiler (pip install -e ".[dev]"), '
                "or unset the variable to run their pure-Python twins."
            ) from missing
        logger.info("compiled kernels not built (%s): their pure-Python twins run", missing)
    return built


_CHOSEN = _choose(_BUILT, _MISSING)

#: ``"compiled"`` where :mod:`topp_human.compiled_kernels` runs, ``"python"`` where the twins
#: do.
KERNELS = "python" if _CHOSEN is None else "compiled"


def compiled():
    """The compiled kernels that run (a namespace with one attribute per name of
    :data:`NAMES`), or None where the twins run."""
    return _CHOSEN
