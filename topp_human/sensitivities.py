"""Which capacity to train: exact sensitivities of the speed from one solve's multipliers.

The analysis is :mod:`topp_human.multipliers` (:func:`sensitivity`, :class:`Sensitivity`,
:func:`binding_shares`), re-exported here; this module adds its oracle,
:func:`finite_difference`, central differences of full solves.
"""

from __future__ import annotations

import dataclasses
import logging
import math

from .api import solve
from .errors import ConfigError, ConvergenceError
from .multipliers import (
    CAPACITIES,
    CAPACITY_ROWS,
    KINK_ATOL,
    KINK_RTOL,
    STRENGTH_NAMES,
    Sensitivity,
    binding_shares,
    sensitivity,
)

logger = logging.getLogger(__name__)

__all__ = [
    "CAPACITIES",
    "CAPACITY_ROWS",
    "KINK_ATOL",
    "KINK_RTOL",
    "STRENGTH_NAMES",
    "Sensitivity",
    "binding_shares",
    "finite_difference",
    "sensitivity",
]


def finite_difference(subject, name: str, h: float, **solve_options) -> tuple[float, float, float]:
    """Central finite difference of the speed in ln(factor) of one capacity: the oracle.

    Parameters
    ----------
    subject : Subject
    name : str
        One of :data:`CAPACITIES`.
    h : float
        Relative step [-]: the factor is ``1 ± h`` times the subject's (for friction, mu).
    **solve_options
        Passed to :func:`topp_human.solve` (``friction`` is the base coefficient). Where the
        default climb does not converge (:class:`~topp_human.errors.ConvergenceError`), the
        solve is redone with ``fixed_point="tangent"``, which converges to the same fixed point
        (docs/theory.md).

    Returns
    -------
    (derivative, v_minus, v_plus) : tuple of float
        ``(v(1 + h) - v(1 - h)) / (ln(1 + h) - ln(1 - h))`` [m/s] and both speeds [m/s].
    """
    if name not in CAPACITIES:
        raise ConfigError(f"name = {name!r} is not one of {CAPACITIES}.")
    if not 0.0 < h < 0.5:
        raise ConfigError(f"h = {h!r} must be in (0, 0.5) (a relative step).")
    speeds = []
    for f in (1.0 - h, 1.0 + h):
        options = dict(solve_options)
        # both sides on one grid: a refinement that stops on different grids is no derivative
        options.setdefault("grid_tolerance", None)
        subj = subject
        if name in STRENGTH_NAMES:
            scale = {f"{k[0]}_{k[1]}": val for k, val in subject.strength.scale.items()}
            scale[name] = scale[name] * f
            subj = subject.replace(strength_scale=scale)
        elif name == "friction":
            options["friction"] = f * options.get("friction", 0.67)
        else:
            toe = subject.strength.toe
            field_name = name.split("_", 1)[1]
            toe = dataclasses.replace(toe, **{field_name: getattr(toe, field_name) * f})
            subj = subject.replace(toe_limits=toe)
        try:
            res = solve(subj, **options)
        except ConvergenceError:  # the climb can stall on its slack; the tangent iteration
            logger.info("finite difference %s x %g: the climb stalled; tangent iteration", name, f)
            res = solve(subj, **{**options, "fixed_point": "tangent"})
        speeds.append(float(res.average_speed))
    return (speeds[1] - speeds[0]) / (math.log1p(h) - math.log1p(-h)), speeds[0], speeds[1]
