"""Exception tree of topp_human, and the verdict of a solve without a step.

Every error raised on purpose by the library derives from :class:`ToppHumanError`, so that a
caller can catch the library's own failures without catching programming errors. Messages
name the offending field, the bad value, the valid range or options, and what to do.

A solve without a step raises :class:`InfeasibleError`, which carries a frozen
:class:`Verdict` (``err.verdict``): the :class:`Bottleneck` (phase, s, binding rows), whether
it is proven and by which relaxation, the best bounds, the velocity envelope's windows, the
:class:`Certificate` that decided it, and the :class:`Explanation` (the strength or friction
that would allow a step). The message is built from the verdict
(:attr:`Verdict.message`), and the error's attributes (``err.phase``, ``err.proven``, ...)
read it. Inside the solver the same verdict travels in :class:`NoStep` (internal), which the
public functions turn into the caller's :class:`InfeasibleError` once, at their edge; the
stage solvers (:func:`~topp_human.solver.passes.periodic_profile`,
:func:`~topp_human.solver.socp.solve_socp`) raise an :class:`InfeasibleError` whose verdict is
their cause alone (the SOCP's with clarabel's certificate when it has one).

Example::

    try:
        topp_human.solve(subject)
    except topp_human.InfeasibleError as err:
        v = err.verdict
        print(v.bottleneck.phase, v.bottleneck.s, v.binding, v.proven, v.certificate)
"""

from __future__ import annotations

from dataclasses import dataclass, field

__all__ = [
    "ToppHumanError",
    "ConfigError",
    "PatternError",
    "PathError",
    "InfeasibleError",
    "Verdict",
    "Bottleneck",
    "Certificate",
    "Explanation",
    "NoStep",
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


#: The kinds of :class:`Bottleneck`: rows that bind at a finite ṡ_max, rows in conflict at an
#: empty stage, and where a relaxation's own sets emptied (its cause names the rows).
BOTTLENECK_KINDS = ("bind", "conflict", "relaxation")

#: The kinds of :class:`Certificate`.
CERTIFICATE_KINDS = ("controllable set", "clarabel", "bound tightening")


@dataclass(frozen=True)
class Bottleneck:
    """Where a solve without a step is stuck.

    Attributes
    ----------
    phase : str or None
        Phase label (``"DSP"``, ``"SSP_FF"``, ``"SSP_FR"``; ``"DSP_2"``, ... in a stride).
    s : float or None
        Path position [-] of the stage (its first grid point).
    binding : tuple of str
        The constraint rows that bind (or conflict) there, ``"<family>:<item>"``.
    kind : {"bind", "conflict", "relaxation"}
        ``"bind"``: the stage with the lowest maximum velocity ``sdot_max``, and the rows
        binding at it; ``"conflict"``: an empty stage, and the rows binding at its
        least-infeasible point; ``"relaxation"``: where a relaxation's controllable or
        reachable sets emptied (the rows of its infeasibility certificate).
    sdot_max : float or None
        The stage's largest admissible ṡ [1/s] (``"bind"`` only).
    """

    phase: str | None
    s: float | None
    binding: tuple = ()
    kind: str = "bind"
    sdot_max: float | None = None

    def __post_init__(self):
        if self.kind not in BOTTLENECK_KINDS:
            raise ConfigError(f"Bottleneck.kind = {self.kind!r} is not one of {BOTTLENECK_KINDS}.")
        object.__setattr__(self, "binding", tuple(self.binding))

    def sentence(self) -> str:
        """The sentence of the message that names it ("" for a relaxation's, which its cause
        names)."""
        if self.kind == "relaxation":
            return ""
        if self.kind == "conflict":
            where = " (no admissible (s̈, ṡ²) at all)"
        else:
            where = "" if self.sdot_max is None else f" (ṡ_max = {self.sdot_max:.3f} /s)"
        at = "" if self.s is None else f" at s = {self.s:.4f}"
        rows = ", ".join(self.binding) or "no single row"
        return f"The bottleneck is in {self.phase}{at}{where}, where {rows} {self.kind}."


@dataclass(frozen=True)
class Certificate:
    """The evidence that a set of stage problems has no step.

    Attributes
    ----------
    kind : {"controllable set", "clarabel", "bound tightening"}
        ``"controllable set"``: the backward controllable sets empty (exact);
        ``"clarabel"``: clarabel's certificate that the whole-step SOCP is primal infeasible;
        ``"bound tightening"``: the velocity envelope's windows of ṡ² empty.
    stage : int or None
        The stage where the sets empty (None where the certificate has no stage).
    status : str or None
        The back end's status (clarabel's ``"PrimalInfeasible"``), else None.
    """

    kind: str
    stage: int | None = None
    status: str | None = None

    def __post_init__(self):
        if self.kind not in CERTIFICATE_KINDS:
            raise ConfigError(
                f"Certificate.kind = {self.kind!r} is not one of {CERTIFICATE_KINDS}."
            )


@dataclass(frozen=True)
class Explanation:
    """What would make a step possible: the searches of ``solve(..., explain=True)``.

    Attributes
    ----------
    strength_scale : float or None
        The uniform strength factor [-] at which a step exists, or None (see the reason).
    strength_scale_reason : str or None
        Why ``strength_scale`` is None.
    friction_required : float or None
        The friction coefficient [-] at which a step exists, or None (see the reason).
    friction_reason : str or None
        Why ``friction_required`` is None.
    grid_too_coarse : bool
        The caller's coarse grid has no step and the default grid has one.
    sentences : tuple of str
        The message's sentences on the searches (factors, brackets, what to try).
    """

    strength_scale: float | None = None
    strength_scale_reason: str | None = None
    friction_required: float | None = None
    friction_reason: str | None = None
    grid_too_coarse: bool = False
    sentences: tuple = ()


#: The explanation of a verdict that was not explained (nothing searched).
NOT_EXPLAINED = Explanation()


@dataclass(frozen=True)
class Verdict:
    """What a solve without a step found, as data: the message is built from it.

    Parameters are the attributes. Two verdicts compare equal when their fields do, except
    ``bounds`` (arrays; not compared).

    Attributes
    ----------
    cause : str
        What the solve that found no step said, in words (the first part of the message).
    context : str or None
        The solve's settings that the message names, e.g. ``"fixed-point iteration 0,
        torque_limits='anderson2007'"``.
    bottleneck : Bottleneck or None
        Where the step is stuck, and the rows that bind there.
    proven : bool
        Whether it is proven (on the solve's grid) that no step exists.
    relaxation : str or None
        The problem shown to have no step when ``proven`` (a relaxation of the requested
        limits, or, with ``exact``, the requested model itself); when not, the relaxation whose
        speed is ``upper_bound``.
    exact : bool
        ``relaxation`` names the requested model (no velocity dependence: its solve is exact).
    lower_bound, upper_bound : float or None
        When not proven: the last verified step's speed and the relaxation's [m/s].
    stated : bool
        The message states what is proven or not (the solve's final verdict; False for a
        finding on the way, such as a relaxation's own).
    bounds : SpeedBounds or None
        The velocity envelope's last non-empty windows of ṡ² [1/s²], when its tightening
        proved infeasibility (still valid bounds). Not compared.
    certificate : Certificate or None
        The evidence of infeasibility that decided the solve, if any.
    explanation : Explanation or None
        The strength or friction that would allow a step (``explain=True``), else None.
    """

    cause: str
    context: str | None = None
    bottleneck: Bottleneck | None = None
    proven: bool = False
    relaxation: str | None = None
    exact: bool = False
    lower_bound: float | None = None
    upper_bound: float | None = None
    stated: bool = False
    bounds: object = field(default=None, compare=False, repr=False)
    certificate: Certificate | None = None
    explanation: Explanation | None = None

    @property
    def phase(self) -> str | None:
        """The bottleneck's phase, or None."""
        return None if self.bottleneck is None else self.bottleneck.phase

    @property
    def s(self) -> float | None:
        """The bottleneck's path position [-], or None."""
        return None if self.bottleneck is None else self.bottleneck.s

    @property
    def binding(self) -> tuple:
        """The bottleneck's binding rows (empty without a bottleneck)."""
        return () if self.bottleneck is None else self.bottleneck.binding

    def proof_sentence(self) -> str:
        """The sentence on what is proven (or not, with the best bounds)."""
        if self.proven and self.exact:
            return (
                f"Proven on this grid: {self.relaxation} has no step (a model without velocity "
                "dependence: the solve is exact for it)."
            )
        if self.proven:
            return (
                f"Proven on this grid: the {self.relaxation} relaxation of Anderson's limits has "
                "no step, so Anderson's limits have none."
            )
        lower = (
            "none (no step that meets the limits was found)"
            if self.lower_bound is None
            else f"{3.6 * self.lower_bound:.4g} km/h (the last verified step)"
        )
        upper = (
            ""
            if self.upper_bound is None
            else f"; the {self.relaxation} relaxation allows up to "
            f"{3.6 * self.upper_bound:.4g} km/h"
        )
        return f"Not proven: a step may exist but none was found. Best lower bound: {lower}{upper}."

    @property
    def message(self) -> str:
        """The message of its :class:`InfeasibleError`: the cause, the context, the
        bottleneck's sentence, what is proven (when ``stated``) and the explanation's
        sentences."""
        text = self.cause if self.context is None else f"{self.cause} ({self.context})."
        where = "" if self.bottleneck is None else self.bottleneck.sentence()
        if where:
            text = f"{text} {where}"
        if self.stated:
            text = f"{text} {self.proof_sentence()}"
        if self.explanation is not None:
            text = f"{text} " + " ".join(self.explanation.sentences)
        return text

    def __str__(self) -> str:
        return self.message


class InfeasibleError(ToppHumanError):
    """No motion satisfies the constraints.

    Raised by :func:`~topp_human.solve` when no (periodic) step exists. ``str(err)`` explains
    where and why, and what would make a step possible; it is the :attr:`Verdict.message` of
    :attr:`verdict`, which holds the same findings as data. The attributes below read the
    verdict (they cannot be set: build the error from a :class:`Verdict`).

    Parameters
    ----------
    verdict : Verdict or str
        What the solve found; a string is a verdict with that cause and nothing else.

    Attributes
    ----------
    verdict : Verdict
        The typed verdict: bottleneck, proof, bounds, certificate and explanation.
    phase : str or None
        Phase of the bottleneck (``"DSP"``, ``"SSP_FF"``, ``"SSP_FR"``; in a stride's second
        step ``"DSP_2"``, ...), None if unknown.
    s : float or None
        Path position of the bottleneck [-], in [0, 1] ([0, 2] for a stride).
    binding : tuple of str
        Names of the constraint rows that bind (or conflict) there, ``"<family>:<item>"``, from
        whatever families the solve had, e.g. ``"torque:ankle_r:max"``,
        ``"friction:foot_r:-"``, ``"zmp:tip_l"``, ``"prosthesis:ankle_r:min"``.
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
    proven : bool
        True only when it is proven (on the solve's grid) that no step exists: a valid
        relaxation of the requested limits has no step (:attr:`relaxation` names it), or the
        requested model has no velocity dependence and its own solve is infeasible (then
        :attr:`relaxation` names that model). False when a step may exist but none was found;
        the message then says so, with the best lower bound (:attr:`lower_bound`).
    relaxation : str or None
        The problem shown to have no step when :attr:`proven` (``"velocity envelope"``, or the
        model itself, e.g. ``"torque_limits='isometric'"``); when not proven, the relaxation
        whose speed is :attr:`upper_bound`, if one was solved.
    lower_bound : float or None
        When not proven: the speed of the last step found that meets the limits [m/s], or None
        if none was found.
    upper_bound : float or None
        When not proven: the speed of the relaxation's fastest step [m/s] (no step can be
        faster), or None if it was not solved.
    bounds : SpeedBounds or None
        The velocity envelope's last windows of ṡ² that were not empty (still valid bounds),
        when its tightening proved that no step exists.
    certificate : Certificate or None
        The evidence that the stages have no step, when the solve was decided by one.
    """

    def __init__(self, verdict: Verdict | str = ""):
        if not isinstance(verdict, Verdict):
            verdict = Verdict(cause=str(verdict))
        super().__init__(verdict.message)
        self.verdict = verdict

    def __reduce__(self):  # rebuilt from its verdict (processes, pickles)
        return type(self), (self.verdict,)

    phase = property(lambda self: self.verdict.phase, doc="See the class docstring.")
    s = property(lambda self: self.verdict.s, doc="See the class docstring.")
    binding = property(lambda self: self.verdict.binding, doc="See the class docstring.")
    proven = property(lambda self: self.verdict.proven, doc="See the class docstring.")
    relaxation = property(lambda self: self.verdict.relaxation, doc="See the class docstring.")
    lower_bound = property(lambda self: self.verdict.lower_bound, doc="See the class docstring.")
    upper_bound = property(lambda self: self.verdict.upper_bound, doc="See the class docstring.")
    bounds = property(lambda self: self.verdict.bounds, doc="See the class docstring.")
    certificate = property(lambda self: self.verdict.certificate, doc="See the class docstring.")

    @property
    def _explanation(self) -> Explanation:
        return self.verdict.explanation or NOT_EXPLAINED

    strength_scale = property(lambda self: self._explanation.strength_scale)
    strength_scale_reason = property(lambda self: self._explanation.strength_scale_reason)
    friction_required = property(lambda self: self._explanation.friction_required)
    friction_reason = property(lambda self: self._explanation.friction_reason)
    grid_too_coarse = property(lambda self: self._explanation.grid_too_coarse)


class NoStep(ToppHumanError):
    """A solve inside the solver found no step (internal: never raised out of a public
    function; an engine of :data:`~topp_human.solver.problem.ENGINES` raises it).

    The engines, the fixed points and the relaxations raise it with exactly one
    :class:`Verdict`; the public functions (:func:`~topp_human.solve`,
    :func:`~topp_human.velocity_envelope`, ...) turn it into the :class:`InfeasibleError` the
    caller sees, once, at their edge.

    Parameters
    ----------
    verdict : Verdict
    controllable : (ndarray, int or None), optional
        What the ``"toppra"`` engine computed on the same stages: the controllable sets of the
        free terminal set, shape (N + 1, 2) [1/s²], and the stage where they empty (None: they
        do not), so that :meth:`~topp_human.solver.problem.StepProblem.certify` does not
        compute them again.
    socp : Verdict, optional
        The whole-step SOCP's own verdict, when the ``"socp"`` engine failed (its
        :attr:`Verdict.certificate` is set when clarabel proved the SOCP primal infeasible).
    """

    def __init__(self, verdict: Verdict, controllable=None, socp: Verdict | None = None):
        super().__init__(verdict.message)
        self.verdict = verdict
        self.controllable = controllable
        self.socp = socp

    def __reduce__(self):
        return type(self), (self.verdict, self.controllable, self.socp)


class ConvergenceError(ToppHumanError):
    """An iteration (velocity fixed point, bisection) did not converge."""


class SolverError(ToppHumanError):
    """A numerical back end failed or is not installed."""


class VerificationError(ToppHumanError):
    """A computed solution violates its own constraints beyond tolerance."""
