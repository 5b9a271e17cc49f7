"""The grid of a solve: the check grid that estimates its error, and the estimate.

:func:`~topp_human.solve` refines its default grid with these (:mod:`topp_human.api`,
docs/theory.md "Grid error"): the solve on N stages is checked by one on :func:`check_grid`
(about 2N stages, no interior grid point shared), and :func:`grid_error` is Richardson's
estimate of the speed's relative error from the two speeds.
"""

from __future__ import annotations

from .assembly import make_grid

__all__ = ["GRID_ORDER", "check_grid", "grid_error", "phase_stages", "total_stages"]

#: Order of the discretisation's error in the stage width (docs/grid-convergence.md): the
#: order assumed by the grid-error estimate.
GRID_ORDER = 2


def grid_error(speed, finer_speed, order: float = GRID_ORDER, ratio: float = 2.0) -> float:
    """Richardson's estimate of the relative grid error of ``speed`` [-].

    With an error ``C Δ^p`` and the finer grid's stages ``r`` times narrower, the
    grid-converged speed is ``v_f + (v_f - v) / (r^p - 1)``, so the error of ``v`` is
    ``r^p / (r^p - 1) |v_f - v|``, here relative to that extrapolated speed.

    Parameters
    ----------
    speed : float
        Speed on N stages [m/s].
    finer_speed : float
        Speed on ``ratio * N`` stages [m/s].
    order : float
        Order p of the discretisation (default :data:`GRID_ORDER`).
    ratio : float
        Stages of the finer grid over those of ``speed``'s [-], above 1 (default 2).

    Returns
    -------
    float
    """
    rp = float(ratio) ** order
    limit = finer_speed + (finer_speed - speed) / (rp - 1.0)
    return rp / (rp - 1.0) * abs(finer_speed - speed) / abs(limit)


def total_stages(n_grid) -> int:
    """The number of stages of ``n_grid`` (an int, or a dict of stages per phase)."""
    return sum(n_grid.values()) if isinstance(n_grid, dict) else int(n_grid)


def check_grid(path, n_grid) -> dict:
    """The grid that checks a solve on ``n_grid``: ``2 m + 1`` stages in each phase of ``m``.

    Not the doubled grid (``2 m``): that one keeps every grid point of ``n_grid``, so an
    error that sits at those points (a bottleneck of the step, where the profile touches
    the maximum velocity curve between two grid points, is sampled at the same grid point)
    is the same on both grids and a doubling does not see it (docs/grid-convergence.md, "The
    bottleneck between grid points"). With ``2 m + 1`` stages no interior grid point of the
    phase coincides with one of ``n_grid`` (``gcd(m, 2 m + 1) = 1``), and the check's stages
    are still at most half as wide.

    Parameters
    ----------
    path : StepPath
        The step path (its phases; :func:`~topp_human.solver.assembly.make_grid`).
    n_grid : int or dict
        The grid checked: total stages, or stages per phase.

    Returns
    -------
    dict of str to int
        Stages per phase of the check grid.
    """
    return {name: 2 * m + 1 for name, m in phase_stages(path, n_grid).items()}


def phase_stages(path, n_grid) -> dict:
    """Stages per phase of ``n_grid`` on ``path`` (an int is split by
    :func:`~topp_human.solver.assembly.make_grid`)."""
    if isinstance(n_grid, dict):
        return dict(n_grid)
    grids = make_grid(path, n_grid)
    return {name: len(g) - 1 for (name, _, _), g in zip(path.phases, grids, strict=True)}
