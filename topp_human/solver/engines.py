"""The engines of a solve, by name: what turns a step's stage problems into a profile.

An engine is a function ``engine(problem, stages, v_guess) -> (profile, K, v)``:

problem : StepProblem
    The shared problem (:class:`~topp_human.solver.problem.StepProblem`); an engine reads its
    ``periodic`` (impose ṡ(0) = ṡ(1)) and ``backend`` (the stage LP back end).
stages : Stages
    The assembled stage problems (:func:`~topp_human.solver.assembly.build_stages`).
v_guess : float or None
    A guess of the periodic ṡ(0)² [1/s²] (the previous fixed-point iterate's), which an engine
    may use or ignore.

It returns the profile (:class:`~topp_human.solver.passes.Profile`), the controllable sets,
shape (N + 1, 2) [1/s²], and ṡ(0)² [1/s²]; without a step it raises
:class:`~topp_human.errors.NoStep` with a :class:`~topp_human.errors.Verdict` (its cause in
words), and :meth:`~topp_human.solver.problem.StepProblem.certify` then decides whether the
stages are proven to have none.

The engines are a registry, like the LP back ends (:mod:`topp_human.solver.backends`):
:func:`register_engine` adds one, :func:`unregister_engine` removes an added one, and
:data:`ENGINES` (a read-only view, name to function) and :data:`ENGINE_NAMES` (the names)
are what :class:`~topp_human.solver.options.SolveOptions`, the option schema
(:data:`~topp_human.solver.options.OPTIONS`), the TOML ``[run]`` table and the command line's
``--engine`` read: a registered name is valid everywhere at once. Built in:

``"toppra"``
    :func:`toppra_engine`, the TOPP-RA passes (the default).
``"socp"``
    :func:`socp_engine`, the whole step as one second-order cone program, an independent check.

This module sits below the problem (:mod:`topp_human.solver.problem`) and the options, which
both read it; it knows the stage solvers only.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from types import MappingProxyType

from ..errors import ConfigError, InfeasibleError, NoStep, Verdict
from .passes import X_CAP, controllable_sets, forward_pass, periodic_profile
from .socp import solve_socp

__all__ = [
    "BUILTIN_ENGINES",
    "ENGINES",
    "ENGINE_NAMES",
    "available_engines",
    "get_engine",
    "register_engine",
    "socp_engine",
    "toppra_engine",
    "unregister_engine",
]


def toppra_engine(problem, stages, v_guess=None):
    """The ``"toppra"`` engine: TOPP-RA passes, with the periodic search of
    :func:`~topp_human.solver.passes.periodic_profile` when ``problem.periodic``.

    Parameters
    ----------
    problem : StepProblem
    stages : Stages
        The assembled stage problems (:func:`~topp_human.solver.assembly.build_stages`).
    v_guess : float, optional
        A guess of the periodic ṡ(0)² [1/s²] (the previous iterate's).

    Returns
    -------
    (profile, K, v)
        The profile, the controllable sets, shape (N + 1, 2) [1/s²], and ṡ(0)² [1/s²].

    Raises
    ------
    NoStep
        Without a step; its ``controllable`` is ``(K, fail)``, the free terminal set's
        controllable sets and the stage where they empty (None: they do not).
    """
    K, fail = controllable_sets(stages, (0.0, X_CAP), problem.backend)
    if not problem.periodic and fail is not None:
        raise NoStep(
            Verdict(
                f"no admissible motion through the step: from s = {stages.s[fail]:.4f} on, "
                "no state can reach the end of the step (empty controllable set)"
            ),
            controllable=(K, fail),
        )
    try:
        if problem.periodic:
            return periodic_profile(stages, problem.backend, v_guess=v_guess, free=(K, fail))
        prof = forward_pass(stages, K[0, 1], K, problem.backend)
        return prof, K, prof.x[0]
    except InfeasibleError as exc:  # the passes' answer, in words: the verdict's cause
        raise NoStep(exc.verdict, controllable=(K, fail)) from exc


def socp_engine(problem, stages, v_guess=None):
    """The ``"socp"`` engine: the whole step as one second-order cone program
    (:func:`~topp_human.solver.socp.solve_socp`), an independent check of ``"toppra"``.

    Parameters and returns as :func:`toppra_engine` (``v_guess`` is not used); a failure
    (:class:`~topp_human.errors.NoStep`) carries the SOCP's own verdict as its ``socp`` (with
    clarabel's certificate, if it gave one).
    """
    try:
        prof = solve_socp(stages, problem.periodic)
    except InfeasibleError as exc:
        raise NoStep(exc.verdict, socp=exc.verdict) from exc
    K, _ = controllable_sets(stages, (0.0, X_CAP), problem.backend)
    return prof, K, prof.x[0]


#: The engines shipped with the package; :func:`unregister_engine` refuses to remove them
#: (``"toppra"`` is every solve's default).
BUILTIN_ENGINES = ("toppra", "socp")

_REGISTRY: dict[str, Callable] = {"toppra": toppra_engine, "socp": socp_engine}

#: The registered engines, name to function, in registration order (a read-only, live view
#: of the registry: an engine registered later appears in it).
ENGINES = MappingProxyType(_REGISTRY)


class _Names(Sequence):
    """The registered engine names, read from the registry at each use (a live view that
    behaves as a tuple of str: ``in``, iteration, indexing, ``len``)."""

    def __getitem__(self, index):
        return tuple(_REGISTRY)[index]

    def __len__(self) -> int:
        return len(_REGISTRY)

    def __repr__(self) -> str:
        return repr(tuple(_REGISTRY))


#: The registered engine names (a live sequence of str, in registration order): the valid
#: values of ``engine=``, the choices of the option schema's ``engine`` Field.
ENGINE_NAMES = _Names()


def available_engines() -> tuple[str, ...]:
    """The registered engine names, in registration order.

    Returns
    -------
    tuple of str
    """
    return tuple(_REGISTRY)


def register_engine(name: str, engine: Callable, *, replace: bool = False) -> None:
    """Add an engine to the registry: ``engine=name`` then selects it in
    :func:`~topp_human.solve`, :class:`~topp_human.solver.options.SolveOptions`, the TOML
    ``[run]`` table and the command line's ``--engine``.

    Parameters
    ----------
    name : str
        Its name (a Python identifier, e.g. ``"my_engine"``).
    engine : callable
        ``engine(problem, stages, v_guess) -> (profile, K, v)`` (see the module's text); it
        raises :class:`~topp_human.errors.NoStep` without a step.
    replace : bool
        Allow replacing an engine already registered under ``name``.

    Raises
    ------
    ConfigError
        When ``name`` is not an identifier, is taken and ``replace`` is False, or ``engine``
        is not callable.
    """
    if not isinstance(name, str) or not name.isidentifier():
        raise ConfigError(
            f"register_engine: name = {name!r} must be a Python identifier (a string such as "
            "'my_engine'); it becomes a valid engine= value."
        )
    if not callable(engine):
        raise ConfigError(
            f"register_engine({name!r}): {engine!r} is not callable; give a function "
            "engine(problem, stages, v_guess) -> (profile, K, v)."
        )
    if name in _REGISTRY and not replace:
        raise ConfigError(
            f"an engine named {name!r} is already registered ({available_engines()}); choose "
            "another name, or pass replace=True to replace it"
        )
    _REGISTRY[name] = engine


def unregister_engine(name: str) -> None:
    """Remove an engine added by :func:`register_engine` (a test's, for example).

    Parameters
    ----------
    name : str

    Raises
    ------
    ConfigError
        When no engine is registered under ``name``, or it is a built-in one
        (:data:`BUILTIN_ENGINES`).
    """
    if name in BUILTIN_ENGINES:
        raise ConfigError(
            f"unregister_engine: {name!r} is a built-in engine {BUILTIN_ENGINES} and cannot be "
            "removed; replace it with register_engine(name, engine, replace=True) instead."
        )
    if name not in _REGISTRY:
        raise ConfigError(
            f"unregister_engine: no engine named {name!r} is registered; registered: "
            f"{available_engines()}."
        )
    del _REGISTRY[name]


def get_engine(name: str) -> Callable:
    """The engine registered under ``name``.

    Parameters
    ----------
    name : str

    Returns
    -------
    callable
        ``engine(problem, stages, v_guess) -> (profile, K, v)``.

    Raises
    ------
    ConfigError
        When no engine is registered under ``name``.
    """
    try:
        return _REGISTRY[name]
    except (KeyError, TypeError):
        raise ConfigError(
            f"engine = {name!r} is not a registered engine; registered: {available_engines()} "
            "(register_engine adds one)."
        ) from None
