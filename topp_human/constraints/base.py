"""The constraint extension point: rows on the phase's unknowns and on ṡ².

A constraint answers one question: at these path points of a phase, which linear inequalities

    C_w(s) · w + C_x(s) · x <= d(s),     x = ṡ²,

hold, where ``w = [tau, lam, F]`` stacks the phase's actuated joint torques, locked-joint torques
and contact force components (:class:`~topp_human.dynamics.PhaseDynamics`)? The stage assembly
(:mod:`topp_human.solver.assembly`) substitutes the equations of motion
``A w = a s̈ + b ṡ² + c`` to obtain toppra's canonical rows in (s̈, ṡ², extra variables).
Velocity-dependent limits are replaced by linear functions of x, chosen by the reference
given to :meth:`PathConstraint.rows`:

* ``None``: the static limits (ṡ = 0);
* an array ``x_ref`` (one value per point): the tangent (or secant) at ``x_ref``, exact there;
* a :class:`Secant` ``x_ref``: the chord through the static limit (x = 0) and the limit at
  ``x_ref``, exact there too (the fallback of the tangent fixed point);
* a :class:`SpeedWindow` ``[lo, hi]`` per point: a bound that holds over the whole window, from
  inside the true limits (``kind = "inner"``, a restriction: every motion it admits with x in
  the window meets the true limits) or from outside them (``kind = "outer"``, a relaxation:
  every motion that meets the true limits with x in the window is admitted).

Every constraint can also re-check a finished motion exactly (:meth:`PathConstraint.violation`).

The plug-in interface
---------------------
A constraint family is one subclass of :class:`PathConstraint`; the solver, the verification
of a :class:`~topp_human.Result`, its saturation shares and the explanation of an
:class:`~topp_human.InfeasibleError` loop over whatever families a solve was given
(``solve(..., constraints=...)``), and need nothing else from a family than:

* :attr:`~PathConstraint.family`, the prefix of its row labels and its key in
  ``Result.verify()``;
* :meth:`~PathConstraint.rows`, its rows at a phase's points for a reference (above), each row
  with a typical magnitude in ``Rows.scale`` (violations are reported relative to it);
* :attr:`~PathConstraint.depends_on_velocity`: whether its rows change with ṡ (then the solver
  runs the velocity fixed point, and re-checks the family exactly at every iterate);
* :attr:`~PathConstraint.inner_is_restriction`: whether its inner-window rows lie inside its
  true rows (the climb's iterates then meet it exactly; otherwise it is met at the converged
  fixed point only, where the rows are exact);
* optionally :meth:`~PathConstraint.for_subject` (defaults that depend on the subject),
  :meth:`~PathConstraint.joint_limits` (the torque range it allows a joint, for
  ``Result.torque_limits``) and :attr:`~PathConstraint.remedies` (the knob that relaxes its
  rows, which the explanation of an infeasible step searches).
* optionally the :class:`StrengthFamily` capability, for the family made of the subject's
  strength: :attr:`~StrengthFamily.strength`, :meth:`~StrengthFamily.with_strength` (the same
  family for another strength: a :class:`~topp_human.solver.batch.StrengthBatch` swaps it per
  person), :meth:`~StrengthFamily.constant_box` and :meth:`~StrengthFamily.with_box` (its
  constant box over a step, the ``torque_limits="constant"`` relaxation). The solver finds
  the family by these members, not by its class.

A family becomes a key of the TOML configuration and of the command line by
:func:`register_family`: its name, the schema of its parameters (one
:class:`~topp_human.schema.Field` each) and where it is written (a ``[run.constraints.NAME]``
table and ``--constraint NAME:KEY=VALUE,...``, or, for a prosthetic device, a
``[[subject.prosthesis]]`` table with ``type = NAME`` and ``--prosthesis NAME:SIDE:...``).
:func:`bound_rows` writes rows on one joint torque, :func:`check_number` validates a parameter.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Mapping
from dataclasses import dataclass, field
from types import MappingProxyType
from typing import Protocol, runtime_checkable

import numpy as np

from ..errors import ConfigError
from ..schema import Field

__all__ = [
    "FAMILY_KINDS",
    "FAMILY_SECTIONS",
    "REMEDIES",
    "FamilyKind",
    "bound_rows",
    "check_number",
    "family_kinds",
    "register_family",
    "remedies_of",
    "PathConstraint",
    "Rows",
    "Secant",
    "SpeedWindow",
    "StrengthFamily",
    "empty_rows",
    "reference_points",
    "stack_rows",
]


@dataclass(frozen=True)
class Rows:
    """Inequalities ``C_w w + C_x x <= d`` at N points.

    Attributes
    ----------
    Cw : ndarray, shape (N, m, n_w)
        Coefficients of the unknowns w [1 / unit of w].
    Cx : ndarray, shape (N, m)
        Coefficients of x = ṡ² [s²].
    d : ndarray, shape (N, m)
        Right-hand sides (same unit as the row).
    names : tuple of str, length m
        Row labels, ``"<family>:<item>"`` (e.g. ``"torque:ankle_r:max"``, ``"friction:heel_r"``).
    scale : ndarray, shape (m,)
        A typical magnitude of each row [N·m or N], to express violations relatively.
    """

    Cw: np.ndarray
    Cx: np.ndarray
    d: np.ndarray
    names: tuple[str, ...]
    scale: np.ndarray


#: The kinds of :class:`SpeedWindow`.
WINDOW_KINDS = ("inner", "outer")


@dataclass(frozen=True)
class SpeedWindow:
    """A window ``lo <= x <= hi`` of x = ṡ² at each point of a phase.

    Velocity-dependent constraints bound their limits over the window, and
    :class:`~topp_human.constraints.window.WindowRows` adds the window itself as rows.

    Attributes
    ----------
    lo, hi : ndarray, shape (N,)
        Ends of the window [1/s²], ``0 <= lo <= hi``; ``hi`` may be ``inf``.
    kind : {"inner", "outer"}
        ``"inner"``: each limit is replaced by a linear function of x that lies inside the true
        limit over the window (below an upper limit, above a lower one), exact at ``anchor``:
        the rows then admit only motions that meet the true limits (a restriction).
        ``"outer"``: by the constant that bounds the limit from outside over the window: the
        rows admit every motion that meets the true limits with x in the window (a
        relaxation).
    anchor : ndarray, shape (N,), optional
        Where an inner bound touches the limit [1/s²], in [lo, hi] (default ``lo``). Unused by
        outer windows.
    checked : bool, default False
        Inner windows anchored inside: check each line over the whole window on refined
        samples and lower it by any excess found (slower; the solver asks for it when a start's
        step fails its re-check against the true limits).
    """

    lo: np.ndarray
    hi: np.ndarray
    kind: str = "inner"
    anchor: np.ndarray | None = None
    checked: bool = False

    def __post_init__(self):
        lo = np.asarray(self.lo, dtype=float)
        hi = np.asarray(self.hi, dtype=float)
        if self.kind not in WINDOW_KINDS:
            raise ValueError(f"SpeedWindow kind = {self.kind!r} is not one of {WINDOW_KINDS}.")
        if lo.shape != hi.shape or np.any(~(lo >= 0.0)) or np.any(~(hi >= lo)):
            raise ValueError("SpeedWindow needs arrays of one shape with 0 <= lo <= hi.")
        anchor = lo if self.anchor is None else np.asarray(self.anchor, dtype=float)
        if anchor.shape != lo.shape or np.any(~(anchor >= lo)) or np.any(~(anchor <= hi)):
            raise ValueError("SpeedWindow anchor must lie in [lo, hi] at every point.")
        object.__setattr__(self, "lo", lo)
        object.__setattr__(self, "hi", hi)
        object.__setattr__(self, "anchor", anchor)


@dataclass(frozen=True)
class Secant:
    """A reference ṡ² for the secant linearisation of velocity-dependent rows.

    A velocity-dependent limit ``tau(x)`` is replaced by the chord through its static value
    ``tau(0)`` and ``tau(x_ref)``: exact at ``x = 0`` and at ``x = x_ref``. The tangent fixed
    point (``solve(fixed_point="tangent")``) falls back on it when an iteration with tangents
    has no step.

    Attributes
    ----------
    x : ndarray, shape (N,)
        Reference ṡ² at the points [1/s²], >= 0.
    """

    x: np.ndarray

    def __post_init__(self):
        object.__setattr__(self, "x", np.maximum(np.asarray(self.x, dtype=float), 0.0))


def reference_points(x_ref, n: int) -> np.ndarray:
    """The reference ṡ² at n points [1/s²] of a reference (None: zeros; an array or a
    :class:`Secant`: its values; a :class:`SpeedWindow`: its anchor)."""
    if x_ref is None:
        return np.zeros(n)
    if isinstance(x_ref, Secant):
        return x_ref.x
    if isinstance(x_ref, SpeedWindow):
        return x_ref.anchor
    return np.maximum(np.asarray(x_ref, dtype=float), 0.0)


def empty_rows(n: int, n_w: int) -> Rows:
    """No rows at n points (a family with nothing to say about a phase)."""
    return Rows(np.zeros((n, 0, n_w)), np.zeros((n, 0)), np.zeros((n, 0)), (), np.zeros(0))


def stack_rows(parts: list[Rows]) -> Rows:
    """Concatenate the rows of several constraints (same points, same unknowns)."""
    parts = [p for p in parts if p.d.shape[1] > 0]
    return Rows(
        np.concatenate([p.Cw for p in parts], axis=1),
        np.concatenate([p.Cx for p in parts], axis=1),
        np.concatenate([p.d for p in parts], axis=1),
        tuple(n for p in parts for n in p.names),
        np.concatenate([p.scale for p in parts]),
    )


#: What relaxes the rows of each label prefix: prefix -> knob, from every family class's
#: :attr:`PathConstraint.remedies` (filled as the classes are defined).
REMEDIES: dict[str, str] = {}


def remedies_of(binding) -> set[str]:
    """The knobs (:attr:`PathConstraint.remedies`) that relax the rows labelled ``binding``.

    Parameters
    ----------
    binding : iterable of str
        Row labels ``"<prefix>:<item>"`` (e.g. ``"torque:ankle_r:max"``).

    Returns
    -------
    set of str
        E.g. ``{"strength", "friction"}``; rows of families without a remedy add nothing.
    """
    prefixes = {str(b).split(":", 1)[0] for b in binding}
    return {REMEDIES[p] for p in prefixes if p in REMEDIES}


class PathConstraint:
    """Base class of path constraints: one family of rows each (see the module docstring).

    Subclasses set :attr:`family` and implement :meth:`rows`; the rest has defaults.
    """

    #: The knob that relaxes this family's rows, by the prefix of their labels: ``"strength"``
    #: (the uniform strength factor of the subject), ``"friction"`` (the friction
    #: coefficient), ``"device"`` (another prosthesis: no factor of the subject helps). The
    #: explanation of an infeasible step (:mod:`topp_human.solver.diagnosis`) searches the
    #: knobs of the rows that bind; an empty mapping (the default) names none.
    remedies: Mapping[str, str] = MappingProxyType({})

    def __init_subclass__(cls, **kwargs):
        super().__init_subclass__(**kwargs)
        for prefix, knob in cls.__dict__.get("remedies", {}).items():
            if REMEDIES.get(prefix, knob) != knob:
                raise TypeError(
                    f"{cls.__name__}.remedies: rows {prefix!r} are relaxed by {REMEDIES[prefix]!r} "
                    f"already (another family); a label prefix has one remedy, not {knob!r}."
                )
            REMEDIES[prefix] = knob

    #: Family name: the prefix of the row labels and the key of ``Result.verify()``.
    family: str = "constraint"
    #: Whether a finished motion is verified against this family (False for the solver's own
    #: devices, such as the window rows of the velocity fixed point).
    physical: bool = True
    #: Whether the rows for an inner :class:`SpeedWindow` lie inside the family's true rows over
    #: the window (a restriction). The velocity fixed point's climb accepts only iterates that
    #: meet the true rows of such families; a family without a linear restriction (an equality
    #: that is not linear in ṡ², e.g. a damper's ``c theta' sqrt(x)``) is linearised at the
    #: window's anchor and met exactly at the converged fixed point (re-checked there).
    inner_is_restriction: bool = True

    @property
    def depends_on_velocity(self) -> bool:
        """Whether the rows change with ṡ (the solver then runs the velocity fixed point)."""
        return False

    def for_subject(self, subject) -> PathConstraint:
        """This family with its subject-dependent defaults filled in (default: itself).

        The solver calls it once per solve with the subject being solved, before any row is
        asked for, so that a family can scale a default with the body size.
        """
        return self

    def rows(self, dyn, x_ref: np.ndarray | Secant | SpeedWindow | None = None) -> Rows:
        """Rows at the points of ``dyn`` (a PhaseDynamics), linearised around ``x_ref``.

        Parameters
        ----------
        dyn : PhaseDynamics
            The phase's equations of motion at N points.
        x_ref : ndarray, shape (N,), Secant or SpeedWindow, optional
            Reference ṡ² [1/s²] for velocity-dependent limits (tangent there), a
            :class:`Secant`, or a window of ṡ² over which to bound them (see the module
            docstring); None for static limits. Constraints that do not depend on the velocity
            ignore it.

        Returns
        -------
        Rows
            Shapes (N, m, n_w), (N, m), (N, m), with ``n_w = dyn.A.shape[2]``.
        """
        raise NotImplementedError

    def joint_limits(self, joint: str, theta, thetadot):
        """The torque range this family allows ``joint`` at the given state, or None.

        Parameters
        ----------
        joint : str
            ``"hip_r"``, ..., ``"toe_l"``.
        theta, thetadot : ndarray, shape (N,)
            Anatomical joint angle [rad] and angular velocity [rad/s].

        Returns
        -------
        (ndarray, ndarray) or None
            ``(tau_min, tau_max)`` [N·m], shape (N,) each, anatomical convention; None when
            the family does not bound this joint's torque (the default).
        """
        return None

    def violation(self, dyn, w: np.ndarray, sdot: np.ndarray) -> dict[str, np.ndarray]:
        """Exact (not linearised) violation of each row at a finished motion.

        Parameters
        ----------
        dyn : PhaseDynamics
        w : ndarray, shape (N, n_w)
            Unknowns (torques, locked torques, forces) of the motion.
        sdot : ndarray, shape (N,)
            Path velocity [1/s].

        Returns
        -------
        dict of str to ndarray, shape (N,)
            Row label to ``max(0, lhs - rhs)`` [N·m or N]; zero where satisfied.
        """
        excess, rows = self._excess(dyn, w, sdot)
        return {name: excess[:, k] for k, name in enumerate(rows.names)}

    def relative_violation(self, dyn, w: np.ndarray, sdot: np.ndarray) -> np.ndarray:
        """Largest exact violation of the family's rows at each point, relative to each row's
        typical magnitude (``Rows.scale``).

        Parameters
        ----------
        dyn : PhaseDynamics
        w : ndarray, shape (N, n_w)
        sdot : ndarray, shape (N,)
            Path velocity [1/s].

        Returns
        -------
        ndarray, shape (N,)
            [-]; 0 where every row holds (and where the family has no rows).
        """
        excess, rows = self._excess(dyn, w, sdot)
        if excess.shape[1] == 0:
            return np.zeros(excess.shape[0])
        return np.max(excess / rows.scale[None, :], axis=1)

    def _excess(self, dyn, w, sdot):
        x = np.asarray(sdot, dtype=float) ** 2
        rows = self.rows(dyn, x)  # exact at x (the tangent point)
        lhs = np.einsum("nmj,nj->nm", rows.Cw, w) + rows.Cx * x[:, None]
        return np.maximum(lhs - rows.d, 0.0), rows


@runtime_checkable
class StrengthFamily(Protocol):
    """The capability of a family made of the subject's strength (found by its members).

    The solver looks the family up as the first of a problem's families that has all four
    members (:attr:`~topp_human.solver.problem.StepProblem.strength_family`; the default one
    is :class:`~topp_human.constraints.TorqueLimits`); any :class:`PathConstraint` may give
    them.

    Attributes
    ----------
    strength : Strength
        The :class:`~topp_human.subject.strength.Strength` its limits are made of.
    """

    strength: object

    def with_strength(self, strength) -> PathConstraint:
        """The same family (every other parameter kept) for another ``strength``."""

    def constant_box(self, angles: Mapping, speed: Mapping) -> dict:
        """The constant limits that contain the family's over these joint angles and speeds.

        Parameters
        ----------
        angles : dict of str to ndarray
            Joint (``"hip_r"``, ..., ``"toe_l"``) to the angles the step visits [rad].
        speed : dict of str to float
            Joint to the largest ``|theta_dot|`` a step can reach there [rad/s].

        Returns
        -------
        dict of str to (float, float)
            Joint to ``(tau_min, tau_max)`` [N·m].
        """

    def with_box(self, box: Mapping) -> PathConstraint:
        """The family that bounds each joint by ``box`` (as :meth:`constant_box` returns it)
        instead: the relaxation of ``torque_limits="constant"``."""


def check_number(owner: str, name: str, value, lo: float, hi: float, unit: str, what: str,
                 lo_open: bool = False) -> float:  # fmt: skip
    """``value`` as a float in [lo, hi] (or (lo, hi]), else a ConfigError naming it.

    Parameters
    ----------
    owner : str
        Who has the parameter (a class name), named in the message.
    name : str
        The parameter's name.
    value : object
        The value given.
    lo, hi : float
        The valid range [unit].
    unit : str
        Its unit, e.g. ``"N*m/rad"``.
    what : str
        What it is, e.g. ``"the spring's stiffness"`` (the message says what to give).
    lo_open : bool, default False
        Exclude ``lo``.

    Returns
    -------
    float
    """
    left = "(" if lo_open else "["
    if isinstance(value, bool) or not isinstance(value, (int, float, np.integer, np.floating)):
        raise ConfigError(
            f"{owner} {name} = {value!r} is not a number; give {what} in {unit}, within "
            f"{left}{lo:g}, {hi:g}] {unit}."
        )
    value = float(value)
    bad_lo = value <= lo if lo_open else value < lo
    if not math.isfinite(value) or bad_lo or value > hi:
        sign = " (it is negative)" if value < 0 <= lo else ""
        raise ConfigError(
            f"{owner} {name} = {value:g} {unit} is outside the valid range {left}{lo:g}, {hi:g}] "
            f"{unit}{sign}; give {what} in {unit}."
        )
    return value


def bound_rows(dyn, joint: str, bounds: list, scale: float) -> Rows:
    """Rows on one joint torque from a list of one-sided linear bounds in x.

    Parameters
    ----------
    dyn : PhaseDynamics
    joint : str
        An actuated joint of the phase (``"ankle_r"``, ...).
    bounds : list of (str, int, ndarray, ndarray, ndarray, ndarray)
        ``(name, sign, value, slope, anchor, active)`` per row, arrays of shape (N,): with
        ``sign = +1`` the row ``tau <= value + slope (x - anchor)``, with ``-1`` the row
        ``tau >= value + slope (x - anchor)`` [N·m, N·m·s², 1/s²]; ``active`` (bool) switches
        the row off where False (no bound there).
    scale : float
        Typical magnitude of the rows [N·m].

    Returns
    -------
    Rows
    """
    n = dyn.s.size
    n_w = dyn.A.shape[2]
    k = dyn.spec.actuated.index(joint)
    m = len(bounds)
    Cw = np.zeros((n, m, n_w))
    Cx = np.zeros((n, m))
    d = np.zeros((n, m))
    names = []
    for r, (name, sign, value, slope, anchor, active) in enumerate(bounds):
        on = np.asarray(active, dtype=float)
        value = np.where(active, value, 0.0)
        slope = np.where(active, slope, 0.0)
        # sign * (tau - slope x) <= sign * (value - slope anchor)
        Cw[:, r, k] = sign * on
        Cx[:, r] = -sign * slope
        d[:, r] = sign * (value - slope * anchor) * on
        names.append(name)
    return Rows(Cw, Cx, d, tuple(names), np.full(m, float(scale)))


#: Where a registered family is written: ``"constraints"``, a ``[run.constraints.NAME]`` table
#: and ``--constraint NAME:KEY=VALUE,...`` (added to the default families); ``"prosthesis"``, a
#: ``[[subject.prosthesis]]`` table with ``type = NAME`` and ``--prosthesis NAME:SIDE:...`` (a
#: device of the subject, :attr:`~topp_human.Subject.prosthesis`).
FAMILY_SECTIONS = ("constraints", "prosthesis")


@dataclass(frozen=True)
class FamilyKind:
    """A family that the configuration and the command line know by name.

    Attributes
    ----------
    name : str
        Its key: ``[run.constraints.NAME]``, ``--constraint NAME:...`` (or the ``type`` of a
        ``[[subject.prosthesis]]`` table).
    cls : type
        The :class:`PathConstraint` subclass.
    schema : mapping of str to Field
        Its parameters: type, unit, valid range, default, description.
    section : {"constraints", "prosthesis"}
        Where it is written (:data:`FAMILY_SECTIONS`).
    required : tuple of str
        Parameters without a default (the table must give them).
    build : callable
        ``build(args, mass) -> PathConstraint`` from the validated parameters and the body
        mass [kg] (for parameters given per kg); default ``cls(**args)``.
    doc : str
        One line on what it is (listed in messages and in the flag's help).
    """

    name: str
    cls: type
    schema: Mapping
    section: str = "constraints"
    required: tuple = ()
    build: Callable | None = field(default=None, compare=False)
    doc: str = ""

    def make(self, args: Mapping, mass: float) -> PathConstraint:
        """The family from validated parameters ``args`` (body mass ``mass`` [kg])."""
        if self.build is not None:
            return self.build(dict(args), float(mass))
        return self.cls(**args)


#: The registered families, by name (:func:`register_family`).
FAMILY_KINDS: dict[str, FamilyKind] = {}


def register_family(name: str, schema: Mapping, *, section: str = "constraints",
                    required=(), build=None, doc: str = ""):  # fmt: skip
    """Register a family class under ``name`` for the TOML configuration and the command line
    (a class decorator).

    Parameters
    ----------
    name : str
        Its key (a Python identifier).
    schema : mapping of str to Field
        Its parameters (``Field.default`` is informative: the class's own default applies to a
        parameter not given).
    section : {"constraints", "prosthesis"}, default "constraints"
        See :data:`FAMILY_SECTIONS`.
    required : iterable of str
        Parameters the table must give.
    build : callable, optional
        ``build(args, mass) -> PathConstraint`` (default: the class called with ``args``).
    doc : str
        One line on what it is.

    Returns
    -------
    callable
        The decorator; it returns the class unchanged.

    Raises
    ------
    ValueError
        ``name`` is not an identifier, ``section`` unknown, a schema entry not a Field, or the
        name taken by another class.
    """
    if not isinstance(name, str) or not name.isidentifier():
        raise ValueError(f"register_family: name = {name!r} must be an identifier (e.g. knee_cap).")
    if section not in FAMILY_SECTIONS:
        raise ValueError(f"register_family: section = {section!r} is not in {FAMILY_SECTIONS}.")
    bad = [k for k, v in schema.items() if not isinstance(v, Field)]
    if bad:
        raise ValueError(f"register_family({name!r}): schema entries {bad} are not Fields.")
    missing = [k for k in required if k not in schema]
    if missing:
        raise ValueError(f"register_family({name!r}): required {missing} are not in the schema.")

    def decorate(cls):
        if not (isinstance(cls, type) and issubclass(cls, PathConstraint)):
            raise ValueError(f"register_family({name!r}): {cls!r} is not a PathConstraint class.")
        old = FAMILY_KINDS.get(name)
        if old is not None and old.cls.__qualname__ != cls.__qualname__:
            raise ValueError(
                f"register_family: {name!r} is taken by {old.cls.__qualname__}; choose another "
                "name."
            )
        FAMILY_KINDS[name] = FamilyKind(
            name, cls, MappingProxyType(dict(schema)), section, tuple(required), build, doc
        )
        return cls

    return decorate


def family_kinds(section: str) -> dict[str, FamilyKind]:
    """The registered families written in ``section`` (:data:`FAMILY_SECTIONS`), by name."""
    return {k: v for k, v in FAMILY_KINDS.items() if v.section == section}
