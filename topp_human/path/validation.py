"""Is a fitted step path valid? And for which step lengths can one be built?

A path is valid when, on a dense grid of every phase, each contact makes sense (a heel-pivoting
foot turns toes up, a toe-pivoting one heel up, a rolling toe link stays above the ground and
its toe joint is not plantarflexed), the closed leg reaches its contact with the knee flexed,
the support leg stands at least 30 deg above the ground, and the swing foot stays above the
ground (:attr:`~topp_human.path.construction.PhaseState.penalties`). The fit keeps these as
penalties, so a path may break one by rounding-sized amounts: :data:`ANGLE_TOLERANCE` and
:data:`LENGTH_TOLERANCE` say how much is accepted.
"""

from __future__ import annotations

import math

import numpy as np

from . import jet as J
from .construction import PathModel
from .fit import initial_parameters
from .legs import LegGeometry
from .phases import CONTACT_MODELS
from .timing import initial_timing

__all__ = ["check_path", "reachable", "valid_range", "ANGLE_TOLERANCE", "LENGTH_TOLERANCE"]

#: Largest accepted violation of an angle condition (0.1 deg) [rad].
ANGLE_TOLERANCE = math.radians(0.1)
#: Largest accepted violation of a clearance or reach condition (1 mm) [m].
LENGTH_TOLERANCE = 1e-3
#: Points per phase of the validity check.
CHECK_POINTS = 301
#: How much more than ANGLE_TOLERANCE the unfitted path may miss a closed leg's reach [-].
REACH_SLACK = 115.0
#: Bisection steps at each end of :func:`valid_range` (about 1 mm from [0.2, 2] step lengths).
RANGE_BISECTIONS = 12


def _violations(
    model, params, points: int = CHECK_POINTS, slack: float = 1.0, only: str | None = None
) -> list[str]:
    bcs = model.boundaries(params)
    problems = []
    for k, (a, b) in enumerate(model.intervals):
        phi = np.linspace(a, b, points)
        pj = J.variable(phi)
        st = model.evaluate(k, params, pj, model.x_hip(params, pj), bcs)
        for label, value in st.penalties:
            if only is not None and only not in label:
                continue
            value = np.asarray(value, dtype=float).reshape(-1)
            tol = LENGTH_TOLERANCE if ("ground" in label and "swing" in label) else ANGLE_TOLERANCE
            if "support leg" in label:
                tol = LENGTH_TOLERANCE
            i = int(np.argmin(value))
            if value[i] < -tol * slack:
                problems.append(
                    f"in {model.phases[k].name} at gait phase {phi[i]:.3f}: {label} fails "
                    f"(by {-value[i]:.3g})"
                )
    return problems


def check_path(path) -> list[str]:
    """Reasons why a fitted :class:`~topp_human.path.StepPath` is invalid (empty if valid)."""
    return _violations(path.model, path.parameters)


def reachable(model) -> bool:
    """A quick test before fitting: can the legs span this step at all?

    On the unfitted path (the pattern's own timing and foot placement, no corrections) the
    closed leg must reach its contact with its knee no straighter than about 30 deg beyond
    full extension would allow (``cos`` of the knee within 0.2 of the limit); the fit
    cannot repair more than that.
    """
    return not _violations(model, initial_parameters(model), points=41, slack=REACH_SLACK,
                           only="reaches its contact")  # fmt: skip


def valid_range(subject, pattern, rear_toe: str) -> tuple[float, float]:
    """Approximate interval of step lengths [m] for which :func:`reachable` holds."""
    g = LegGeometry.of(subject)
    *_, length, _ = initial_timing(pattern, g)

    def ok(d: float) -> bool:
        return reachable(PathModel(g, pattern, d, CONTACT_MODELS[rear_toe]))

    if not ok(length):
        return (math.nan, math.nan)

    def edge(good: float, bad: float) -> float:
        if ok(bad):
            return bad
        for _ in range(RANGE_BISECTIONS):
            mid = 0.5 * (good + bad)
            good, bad = (mid, bad) if ok(mid) else (good, mid)
        return good

    return edge(length, 0.2 * length), edge(length, 2.0 * length)
