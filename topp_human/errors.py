"""Exception tree of topp_human.

Every error raised on purpose by the library derives from :class:`ToppHumanError`, so that a
caller can catch the library's own failures without catching programming errors. Messages
name the offending field, the bad value, the valid range or options, and what to do.
"""

from __future__ import annotations

__all__ = [
    "ToppHumanError",
    "ConfigError",
    "PatternError",
    "PathError",
    "InfeasibleError",
    "ConvergenceError",
    "SolverError",
    "VerificationError",
]


class ToppHumanError(Exception):
    """Base class of every error raised by topp_human."""


class ConfigError(ToppHumanError, ValueError):
    """An input value (subject, option, configuration key) is invalid."""


class PatternError(ToppHumanError, ValueError):
    """A gait pattern (built-in or user file) is malformed or inconsistent."""


class PathError(ToppHumanError):
    """The prescribed step path cannot be built (for example a leg cannot reach)."""


class InfeasibleError(ToppHumanError):
    """No motion satisfies the constraints.

    Raised by :func:`~topp_human.solve` when no (periodic) step exists. ``str(err)`` explains
    where and why, and what would make a step possible.

    Attributes
    ----------
    phase : str or None
        Phase of the bottleneck (``"DSP"``, ``"SSP_FF"``, ``"SSP_FR"``), None if unknown.
    s : float or None
        Path position of the bottleneck [-], in [0, 1].
    binding : tuple of str
        Names of the constraint rows that bind (or conflict) there, e.g.
        ``"torque:ankle_r:max"``, ``"friction:foot_r:-"``, ``"zmp:tip_l"``.
    strength_scale : float or None
        Smallest uniform factor k [-] on every active-torque scale factor and both toe limits
        at which a step exists (bisection, see :func:`topp_human.minimum_strength_scale`), or
        None if it was not searched or none was found up to the search bound
        (:attr:`strength_scale_reason` says which).
    strength_scale_reason : str or None
        Why :attr:`strength_scale` is None (not searched, none up to the bound, search failed).
    friction_required : float or None
        Smallest Coulomb friction coefficient [-] at which a step exists, or None (see
        :attr:`friction_reason`).
    friction_reason : str or None
        Why :attr:`friction_required` is None.
    grid_too_coarse : bool
        True if the caller's explicit grid was coarse and the default grid has a step (the
        discretisation, not the body, is then the cause).
    """

    phase: str | None = None
    s: float | None = None
    binding: tuple = ()
    strength_scale: float | None = None
    strength_scale_reason: str | None = None
    friction_required: float | None = None
    friction_reason: str | None = None
    grid_too_coarse: bool = False


class ConvergenceError(ToppHumanError):
    """An iteration (velocity fixed point, bisection) did not converge."""


class SolverError(ToppHumanError):
    """A numerical back end failed or is not installed."""


class VerificationError(ToppHumanError):
    """A computed solution violates its own constraints beyond tolerance."""
