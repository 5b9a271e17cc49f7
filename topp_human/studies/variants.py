"""Variant studies: solves that differ from a reference in one thing, as one table.

Every study here has the signature
``f(subject=None, *, n_jobs=None, progress=None, **solve_options)`` (plus its own keyword
arguments, such as ``factor`` or ``values``) and returns a :class:`~topp_human.studies.StudyTable`
whose ``change [%]`` is relative to the reference variant. Each builds its tasks
``(labels, subject_spec(subject), solve_options)`` and runs them with
:func:`topp_human.studies.runner.run`; :data:`STUDIES` names them for the command line.

* :func:`ablation` -- each constraint family off, velocity dependence off, isometric limits, toe
  joint locked or free;
* :func:`strength` -- one joint's strength (both directions) scaled by ``factor``;
* :func:`friction` -- the friction coefficient;
* :func:`step_length` -- the step length;
* :func:`groups` -- the six Anderson et al. (2007) groups (sex x age group) at the subject's size;
* :func:`prosthesis` -- a transtibial prosthesis: the passive ankle's stiffness, the powered
  ankle's torque and power, on the stance side, the swing side and over a stride.

The population study, people drawn from distributions, is :mod:`topp_human.studies.monte_carlo`.
"""

from __future__ import annotations

import logging
import math
from collections.abc import Callable, Sequence
from dataclasses import replace as _dc_replace

import numpy as np

from ..constraints import PassiveAnkle, PoweredAnkle
from ..errors import ConfigError
from ..path import step_path
from ..subject.strength import ACTIONS, AGE_GROUPS, SEXES, isometric_constant_limits
from .runner import (
    StudyTable,
    as_subject,
    check_options,
    relative,
    run,
    solve_record,
    subject_spec,
    table,
)

logger = logging.getLogger(__name__)

__all__ = [
    "ABLATIONS",
    "STUDIES",
    "ablation",
    "friction",
    "groups",
    "prosthesis",
    "step_length",
    "strength",
]

# --------------------------------------------------------------------------------------------
# The studies
# --------------------------------------------------------------------------------------------

#: The variants of :func:`ablation`: (label, what changes, solve options).
ABLATIONS = (
    ("baseline", "-", {}),
    ("no friction", "friction=None", {"friction": None}),
    ("no ZMP", "zmp=False", {"zmp": False}),
    ("no friction, no ZMP", "friction=None, zmp=False", {"friction": None, "zmp": False}),
    ("static limits", "velocity_dependent=False", {"velocity_dependent": False}),
    ("isometric limits", "torque_limits='isometric'", {"torque_limits": "isometric"}),
    ("constant limits", "torque_limits='constant'", {"torque_limits": "constant"}),
    ("toe locked", "toe='locked'", {"toe": "locked"}),
    ("toe free", "toe='free'", {"toe": "free"}),
    ("rear toe flat", "rear_toe='flat'", {"rear_toe": "flat"}),
)
#: Variants of :func:`ablation` that change the subject: (label, what changes, Subject fields).
SUBJECT_ABLATIONS = (
    ("Anderson's means", "strength_calibration='none'", {"strength_calibration": "none"}),
)


def ablation(subject=None, *, n_jobs=None, progress=None, **solve_options) -> StudyTable:
    """Which constraint family limits the speed: solve with each one relaxed or changed.

    Variants (:data:`ABLATIONS`), each on top of ``solve_options``: the baseline; no friction
    limit (``friction=None``); no ZMP rows (``zmp=False``: only the total normal force of each
    supporting body must be >= 0); neither; Anderson limits at zero joint velocity
    (``velocity_dependent=False``); constant peak isometric limits
    (``torque_limits="isometric"``, the paper's comparison case); constant limits that contain
    Anderson's (``torque_limits="constant"``, a relaxation); the toe joint ``"locked"``
    (unbounded torque) or ``"free"`` (zero torque); the paper's flat rear toe link in double
    support (``rear_toe="flat"``); and the subject with Anderson's published mean strength
    (``strength_calibration="none"``, :data:`SUBJECT_ABLATIONS`), the paper's strength model.
    See :func:`topp_human.solve` and :class:`~topp_human.Subject` for each.

    Dropping a constraint family can only keep or raise the speed, and so can the constant
    limits (they contain Anderson's); the static, isometric and toe variants change limits in
    both directions and can go either way.

    Parameters
    ----------
    subject : Subject, optional
        Default :meth:`Subject.default`.
    n_jobs : int, optional
        Worker processes (None: one per CPU; 1: in this process).
    progress : bool, optional
        Progress bar (None: when stderr is a terminal).
    **solve_options
        Passed to :func:`topp_human.solve` for every variant (step_length, n_grid, ...).

    Returns
    -------
    StudyTable
        Columns ``variant``, ``option`` and the result columns; ``change [%]`` relative to the
        baseline.
    """
    subject = as_subject(subject)
    check_options("ablation", solve_options)
    spec = subject_spec(subject)
    tasks = [
        ({"variant": label, "option": what}, spec, {**solve_options, **change})
        for label, what, change in ABLATIONS
    ]
    tasks += [
        (
            {"variant": label, "option": what},
            subject_spec(subject.replace(**fields)),
            solve_options,
        )
        for label, what, fields in SUBJECT_ABLATIONS
    ]
    records = run("ablation", tasks, n_jobs, progress)
    relative(records, 0)
    return table("ablation", ("variant", "option"), records, subject, solve_options)


#: Joints of :func:`strength`.
STRENGTH_JOINTS = ("hip", "knee", "ankle", "toe")


def _scaled_subject(subject, joint: str, factor: float):
    """The subject with one joint's strength (both directions) multiplied by ``factor``."""

    if joint == "toe":
        toe = subject.strength.toe
        return subject.replace(
            toe_limits=_dc_replace(
                toe, flexion=toe.flexion * factor, extension=toe.extension * factor
            )
        )
    scale = dict(subject.strength.scale)
    for action in ACTIONS[joint]:
        scale[(joint, action)] = scale[(joint, action)] * factor
    return subject.replace(strength_scale=scale)


def strength(
    subject=None,
    *,
    factor: float = 1.2,
    joints: Sequence[str] = STRENGTH_JOINTS,
    n_jobs=None,
    progress=None,
    **solve_options,
) -> StudyTable:
    """Speed gained by making one joint stronger (both legs, both directions).

    For each joint the active-torque scale factors of both directions (hip extension and
    flexion, knee extension and flexion, ankle plantarflexion and dorsiflexion) are multiplied
    by ``factor``; for the toe, both toe-joint limits. The paper concludes that the stance
    ankle limits the speed most.

    Parameters
    ----------
    subject : Subject, optional
        Default :meth:`Subject.default`.
    factor : float, default 1.2
        Strength factor [-] (1.2 = 20 % stronger), in (0, 10].
    joints : sequence of {"hip", "knee", "ankle", "toe"}
        Joints to scale, one variant each.
    n_jobs, progress, **solve_options
        See :func:`ablation`.

    Returns
    -------
    StudyTable
        Columns ``joint`` (``"-"`` for the baseline), ``scale [-]`` and the result columns;
        ``change [%]`` relative to the baseline.
    """
    subject = as_subject(subject)
    check_options("strength", solve_options)
    if isinstance(factor, bool) or not isinstance(factor, (int, float)) or not 0 < factor <= 10:
        raise ConfigError(f"factor = {factor!r} must be a number in (0, 10] (1.2 = +20 %).")
    joints = tuple(joints)
    bad = [j for j in joints if j not in STRENGTH_JOINTS]
    if bad or not joints:
        raise ConfigError(f"joints = {joints!r}: each must be one of {STRENGTH_JOINTS}.")
    tasks = [({"joint": "-", "scale [-]": 1.0}, subject_spec(subject), dict(solve_options))]
    for joint in joints:
        scaled = _scaled_subject(subject, joint, float(factor))
        tasks.append(
            (
                {"joint": joint, "scale [-]": float(factor)},
                subject_spec(scaled),
                dict(solve_options),
            )
        )
    records = run("strength", tasks, n_jobs, progress)
    relative(records, 0)
    return table("strength", ("joint", "scale [-]"), records, subject, solve_options)


#: Friction coefficients of :func:`friction` (None = no friction limit).
FRICTION_VALUES = (0.2, 0.3, 0.4, 0.5, 0.67, 0.8, 1.0, None)


def friction(
    subject=None,
    *,
    values: Sequence[float | None] = FRICTION_VALUES,
    n_jobs=None,
    progress=None,
    **solve_options,
) -> StudyTable:
    """Speed against the Coulomb friction coefficient.

    Parameters
    ----------
    subject : Subject, optional
        Default :meth:`Subject.default`.
    values : sequence of float or None
        Friction coefficients mu [-] in (0, 5]; ``None`` = no friction limit.
    n_jobs, progress, **solve_options
        See :func:`ablation` (``friction`` itself is not a common option here).

    Returns
    -------
    StudyTable
        Columns ``friction [-]`` and the result columns; ``change [%]`` relative to the
        paper's mu = 0.67 when it is among the values, else to the first value.
    """
    subject = as_subject(subject)
    check_options("friction", solve_options, reserved=("friction",))
    values = tuple(values)
    if not values:
        raise ConfigError("friction: values is empty; give friction coefficients, e.g. (0.5, 1).")
    spec = subject_spec(subject)
    tasks = [({"friction [-]": mu}, spec, {**solve_options, "friction": mu}) for mu in values]
    records = run("friction", tasks, n_jobs, progress)
    relative(records, values.index(0.67) if 0.67 in values else 0)
    return table("friction", ("friction [-]",), records, subject, solve_options)


#: Step lengths of :func:`step_length`, relative to the pattern's own.
STEP_LENGTH_FACTORS = (0.7, 0.8, 0.9, 1.0, 1.1)


def step_length(
    subject=None,
    *,
    values: Sequence[float] | None = None,
    n_jobs=None,
    progress=None,
    **solve_options,
) -> StudyTable:
    """Speed against the step length.

    Parameters
    ----------
    subject : Subject, optional
        Default :meth:`Subject.default`.
    values : sequence of float, optional
        Step lengths D_s [m]. Default: :data:`STEP_LENGTH_FACTORS` times the pattern's own step
        length on this subject (the default of :func:`topp_human.solve`).
    n_jobs, progress, **solve_options
        See :func:`ablation` (``step_length`` itself is not a common option here).

    Returns
    -------
    StudyTable
        Columns ``step length [m]``, ``relative [-]`` (to the pattern's own step length) and
        the result columns; ``change [%]`` relative to the pattern's own step length when it is
        among the values, else to the first value.
    """

    subject = as_subject(subject)
    check_options("step_length", solve_options, reserved=("step_length",))
    own = float(step_path(subject, solve_options.get("pattern")).step_length)
    if values is None:
        values = tuple(f * own for f in STEP_LENGTH_FACTORS)
    values = tuple(float(v) for v in values)
    if not values or any(not math.isfinite(v) or v <= 0 for v in values):
        raise ConfigError(f"step_length: values = {values!r} must be positive lengths [m].")
    spec = subject_spec(subject)
    tasks = [
        ({"step length [m]": v, "relative [-]": v / own}, spec, {**solve_options, "step_length": v})
        for v in values
    ]
    records = run("step_length", tasks, n_jobs, progress)
    ref = next((i for i, v in enumerate(values) if abs(v - own) <= 1e-9 * own), 0)
    relative(records, ref)
    return table(
        "step_length", ("step length [m]", "relative [-]"), records, subject, solve_options
    )


def groups(subject=None, *, n_jobs=None, progress=None, **solve_options) -> StudyTable:
    """The six Anderson et al. (2007) strength groups (sex x age group) at the subject's size.

    Every variant keeps the subject's mass, height, foot, scale factors and toe limits and
    changes only the sex and age group (hence the Anderson parameters).

    Parameters
    ----------
    subject : Subject, optional
        Default :meth:`Subject.default`.
    n_jobs, progress, **solve_options
        See :func:`ablation`.

    Returns
    -------
    StudyTable
        Columns ``sex``, ``age group`` and the result columns; ``change [%]`` relative to the
        subject's own group.
    """

    subject = as_subject(subject)
    check_options("groups", solve_options)
    tasks, ref = [], 0
    for sex in SEXES:
        for age in AGE_GROUPS:
            if (sex, age) == (subject.sex, subject.age_group):
                ref = len(tasks)
            variant = subject.replace(sex=sex, age_group=age)
            tasks.append(
                ({"sex": sex, "age group": age}, subject_spec(variant), dict(solve_options))
            )
    records = run("groups", tasks, n_jobs, progress)
    relative(records, ref)
    return table("groups", ("sex", "age group"), records, subject, solve_options)


# --------------------------------------------------------------------------------------------
# Prosthesis
# --------------------------------------------------------------------------------------------

#: Where the prosthesis is in :func:`prosthesis`: on the step's stance leg (one step, the next
#: taken as its mirror), on its swing leg (the same), or on one leg over a stride of two steps.
PLACEMENTS = ("stance", "swing", "stride")
#: Passive stiffnesses of :func:`prosthesis` [N·m/rad/kg]: 1x to 2x the intact ankle's
#: walking quasi-stiffness (4.5 N·m/rad/kg, ``topp_human/data/PROVENANCE_prosthesis.md``).
STIFFNESS_VALUES = (4.5, 5.625, 6.75, 7.875, 9.0)
#: Peak power limits of the powered ankle in :func:`prosthesis` [W/kg] (None: no limit).
POWER_VALUES = (None, 4.0, 2.0, 1.0)
#: Torque boxes of the powered ankle in :func:`prosthesis`, as fractions of the intact
#: ankle's peak isometric torques [-] (without a power limit).
BOX_FRACTIONS = (1.0, 0.8, 0.6)
#: Columns of :func:`prosthesis` that describe the prosthetic ankle's solution.
PROSTHESIS_MEASURES = (
    "torque min [N·m]",
    "torque max [N·m]",
    "power max [W]",
    "power min [W]",
)


def _placement(placement: str) -> tuple[str, bool]:
    """(side, stride) of a placement."""
    return ("l" if placement == "swing" else "r"), placement == "stride"


def _run_prosthesis_variant(task) -> dict:
    """A prosthesis variant's record, with the ankle's torque and power along the solution."""
    labels = task[0]
    record, result = solve_record(task)
    record.update(dict.fromkeys(PROSTHESIS_MEASURES))
    if result is not None:
        joint = f"ankle_{labels['_side']}"
        tau = np.asarray(result.torques[joint])
        power = tau * np.asarray(result.joint_velocities[joint])
        record["torque min [N·m]"] = float(np.nanmin(tau))
        record["torque max [N·m]"] = float(np.nanmax(tau))
        record["power max [W]"] = float(np.nanmax(power))
        record["power min [W]"] = float(np.nanmin(power))
    record.pop("_side", None)
    return record


def prosthesis(
    subject=None,
    *,
    placements: Sequence[str] = PLACEMENTS,
    stiffness: Sequence[float] = STIFFNESS_VALUES,
    neutral: float = 0.0,
    damping: float = 0.0,
    power: Sequence[float | None] = POWER_VALUES,
    box: Sequence[float] = BOX_FRACTIONS,
    n_jobs=None,
    progress=None,
    **solve_options,
) -> StudyTable:
    """How fast with a transtibial prosthesis, and which prosthetic ankle walks fastest?

    Variants, each solved with ``solve_options``:

    * **intact**: the subject without prosthesis (one step), the reference of ``change [%]``;
    * **passive**: a :class:`~topp_human.constraints.PassiveAnkle` of each ``stiffness``
      (per kg of body mass), ``neutral`` angle and ``damping``;
    * **powered**: a :class:`~topp_human.constraints.PoweredAnkle` whose box is the intact
      ankle's peak isometric torques (plantarflexion and dorsiflexion, the subject's Anderson
      limits at rest, :func:`~topp_human.subject.strength.isometric_constant_limits`) with
      each peak ``power`` limit (per kg of body mass), and, without a power limit, the box
      scaled by each of ``box``;

    each at every placement:

    * ``"stance"``: on the step's stance leg (``side="r"``), one step; the next step is taken
      to be its mirror image, i.e. the prosthesis is on the stance leg of every step (as if
      both legs had one, each worn only in stance);
    * ``"swing"``: on the step's swing leg (``side="l"``: the rear, pushing-off foot in double
      support, then the swinging foot), one step, the mirror likewise;
    * ``"stride"``: on the right leg over a stride of two steps, the step with the prosthesis
      in stance then the step with it in swing (:mod:`topp_human.solver.stride`): the gait of
      a unilateral amputee.

    Parameters
    ----------
    subject : Subject, optional
        Default :meth:`Subject.default`; any prosthesis it has is replaced by the variants'.
    placements : sequence of {"stance", "swing", "stride"}
    stiffness : sequence of float
        Passive stiffnesses [N·m/rad/kg] (default 1x to 2x 4.5 N·m/rad/kg).
    neutral : float
        Passive neutral angle [rad].
    damping : float
        Passive damping [N·m·s/rad].
    power : sequence of float or None
        Peak power limits of the powered ankle [W/kg]; None: no limit.
    box : sequence of float
        Fractions [-] of the intact ankle's peak isometric torques for the powered ankle's box
        (no power limit); 1.0 repeats the ``power=None`` variant and is skipped then.
    n_jobs, progress, **solve_options
        See :func:`ablation` (``stride`` is what the placements vary: not a common option).

    Returns
    -------
    StudyTable
        Columns ``ankle`` (``intact``, ``passive``, ``powered``), ``placement``,
        ``stiffness [N·m/rad/kg]``, ``plantarflexion [N·m]``, ``dorsiflexion [N·m]``,
        ``power limit [W]``, the prosthetic ankle's (the intact right ankle's) torque range and
        peak generated and absorbed power along the solution (``torque min [N·m]``, ``torque
        max [N·m]``, ``power max [W]``, ``power min [W]``), and the result columns.
    """
    subject = as_subject(subject).intact()
    check_options("prosthesis", solve_options, reserved=("stride",))
    placements = tuple(placements)
    bad = [p for p in placements if p not in PLACEMENTS]
    if bad or not placements:
        raise ConfigError(f"placements = {placements!r}: each must be one of {PLACEMENTS}.")
    for name, values in (("stiffness", stiffness), ("box", box)):
        if any(isinstance(v, bool) or not isinstance(v, (int, float)) or not v >= 0
               for v in values):  # fmt: skip
            raise ConfigError(f"{name} = {tuple(values)!r} must be non-negative numbers.")
    if any(v is not None and (isinstance(v, bool) or not isinstance(v, (int, float)) or v <= 0)
           for v in power):  # fmt: skip
        raise ConfigError(f"power = {tuple(power)!r} must be positive numbers [W/kg] or None.")
    mass = subject.mass
    lo, hi = isometric_constant_limits(subject.strength)["ankle"]
    pf, df = -float(lo), float(hi)
    none = {"stiffness [N·m/rad/kg]": None, "plantarflexion [N·m]": None,
            "dorsiflexion [N·m]": None, "power limit [W]": None}  # fmt: skip
    tasks = [({"ankle": "intact", "placement": "-", **none, "_side": "r"},
              subject_spec(subject), {**solve_options, "stride": False})]  # fmt: skip
    for placement in placements:
        side, stride = _placement(placement)
        options = {**solve_options, "stride": stride}
        for k in stiffness:
            device = PassiveAnkle(side, k * mass, neutral=neutral, damping=damping)
            labels = {"ankle": "passive", "placement": placement, **none,
                      "stiffness [N·m/rad/kg]": float(k), "_side": side}  # fmt: skip
            tasks.append((labels, subject_spec(subject.replace(prosthesis=device)), options))
        powered = [(1.0, p) for p in power] + [(f, None) for f in box if not (
            f == 1.0 and None in power)]  # fmt: skip
        for f, p in powered:
            watts = None if p is None else p * mass
            device = PoweredAnkle(side, f * pf, f * df, power=watts)
            labels = {"ankle": "powered", "placement": placement, **none,
                      "plantarflexion [N·m]": f * pf, "dorsiflexion [N·m]": f * df,
                      "power limit [W]": watts, "_side": side}  # fmt: skip
            tasks.append((labels, subject_spec(subject.replace(prosthesis=device)), options))
    records = run("prosthesis", tasks, n_jobs, progress, worker=_run_prosthesis_variant)
    relative(records, 0)
    own = ("ankle", "placement", *none, *PROSTHESIS_MEASURES)
    return table("prosthesis", own, records, subject, solve_options)


#: Study name to function, for the command line (``topp-human study NAME``).
STUDIES: dict[str, Callable[..., StudyTable]] = {
    "ablation": ablation,
    "strength": strength,
    "friction": friction,
    "step_length": step_length,
    "groups": groups,
    "prosthesis": prosthesis,
}
