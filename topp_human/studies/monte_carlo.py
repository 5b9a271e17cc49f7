"""The population study: a Monte Carlo study of people whose strength parameters are drawn
from Anderson et al. (2007), Table 3 (:func:`population`, run on Dask by :func:`run`).

Table 3 gives, per sex and age group, the mean and the standard deviation (SD) of every
parameter of every joint direction (package data ``anderson2007_table3_mean.csv`` and
``..._std.csv``). A drawn person (:func:`draw`) is the group's mean with the **active**
parameters C1-C6 of each of the six joint directions drawn independently:

* **Truncated normal per parameter**, mean and SD of Table 3, cut at ``mean ± truncation SD``
  (default :data:`TRUNCATION` = 2) and, inside that, to the values for which Anderson's Eq. 14
  is defined: ``C1 >= 0``, ``C2 > 0``, ``C4 > 0``, ``C5 > C4`` (C5 is drawn after C4, cut below
  at ``C4 (1 + 1e-3)``), ``C6 >= 0``.
* **No correlations.** The source gives none, so every parameter is drawn independently (a
  strong hip extensor says nothing about the hip flexors here). Real strengths are
  correlated, so the spread of the speed of a real group is likely wider than drawn.
* **Conditioned on normal walking.** A row whose drawn cosine lobe (C2, C3) or velocity
  factor leaves no active torque at some instant of normal walking (Winter 1991) where the
  moment needs that direction is drawn again (up to :data:`REDRAWS` times): such a person
  could not walk normally, and the gait calibration could not raise its limit (for the young
  men about a third of the people of independent draws have such a row, mostly knee flexors
  and ankle dorsiflexors).
* **Passive torque at the group's mean.** Table 3's SDs of the passive parameters (B1, k1, B2,
  k2) are those of fitted exponentials whose amplitudes and exponents trade off against each
  other; drawn independently they give passive torques far outside any measured curve (k2 of
  the young men's hips: mean 5.9, SD 5.0 /rad, so exp(k2 theta) at 1.3 rad could be 2e5 times
  the mean's). ``passive=True`` draws them all the same (each joint once: its flexor row's B's
  and k's, the extensor row's passive curve being the same one).
* **Body size** is the subject's (default 70 kg, 1.70 m): only the strength varies, so the
  step path and the dynamics are shared by every person of a study (see "Speed" below).
* **Gait calibration of the young adults** (``calibration="young"``, the default): every drawn
  person gets the factors of :func:`~topp_human.subject.calibration.reference_calibration`, those
  of the young adults' mean of the person's sex at the study's body size, as
  ``Subject(strength_calibration="gait")`` does: the drawn spread and Anderson's differences
  between groups are kept. ``"own"``: :func:`~topp_human.subject.calibration.gait_calibration`
  raises each drawn person's limits just enough to admit normal walking's moments (a person
  whose drawn plantarflexors could not push off in normal walking would not walk normally
  either; this narrows the spread of the plantarflexors from below and overrides the group
  differences). ``"group"`` applies the group mean's own factors to every person (the drawn
  spread kept, weak ones not raised); ``"none"`` Anderson's parameters as drawn.

Each person is identified by (sex, age group, index) and drawn from its own random stream
(``numpy.random.default_rng([seed, group, index])``), so person 7 is the same whatever ``n``.

Speed: variants that differ only in strength
---------------------------------------------
By default (``fast=False``, since 2026-12-24) every person is solved by :func:`topp_human.solve`
(of :func:`with_strength`): the verified solve, re-checked between grid points, the same record
as a solve of that person alone. On the current default model it is also the faster one: median
0.304 s and mean 0.361 s per person against 0.356 s and 0.715 s for the fast path below, 40 young
men, each way in its own process (``python benchmarks/population.py modes 40``;
docs/tutorials/population.md, "Speed").

With ``fast=True``, :func:`solve_person` reuses, per worker process, one
:class:`~topp_human.solver.batch.StrengthBatch` per body, group and solve options (the shared
step problem: the step path, the grid, the phases' dynamics and elimination, the contact rows'
constraint) anchored at the step of the group's mean subject, built on the first person that
asks for it. A person is then first solved by the **fast path**
(:meth:`StrengthBatch.solve <topp_human.solver.batch.StrengthBatch.solve>`: the tangent
iteration of the velocity fixed point by the whole-step SOCP, started at the mean's step, its
step accepted only if it meets the person's true limits at every grid point). Its grid error is
estimated as the full solve estimates it: from the fast path on the full solve's check grid
(:func:`~topp_human.solver.grid.check_grid`, 2 m + 1 stages per phase of m). At the fixed
point both iterations reach the same step (docs/theory.md; ``tests/test_batch.py`` checks the
speed against :func:`topp_human.solve` of the same person to 1e-6); a grid error above
``grid_tolerance`` is refined as the full solve refines it, and where the next check grid would
exceed ``max_n_grid`` the finest step with an estimate is kept, as the full solve keeps it.
Otherwise (no step, a violation, no convergence, a grid check without a step) the person gets
the full :func:`topp_human.solve` (of :func:`with_strength`), whose status then tells a step, a
proven "infeasible" and a "no step found" apart. Where the fast path's SOCP has no step, the full
solve's proof is tried first on the shared problem (the **fast proof**, :meth:`StrengthBatch.
prove_none <topp_human.solver.batch.StrengthBatch.prove_none>`: the velocity-envelope
relaxation of the person's limits, without the full solve's static solve and start); when it
has no step the person is proven infeasible as the full solve would prove it, else the full
solve runs. The fast path does not run ``Result.verify``'s check between grid points (a
discretisation check, which depends on the grid and the path, not on the strength; the full
solve of the group's mean passed it).
``benchmarks/population.py`` measures both side by side.
"""

from __future__ import annotations

import copy
import dataclasses
import functools
import hashlib
import json
import logging
import math
import os
import pathlib
import time
import weakref

import numpy as np

from ..api import solve
from ..errors import ConfigError, InfeasibleError, ToppHumanError
from ..solver.batch import BatchStep, StrengthBatch
from ..solver.grid import check_grid, grid_error
from ..solver.options import MAX_N_GRID, SolveOptions
from ..solver.problem import DEFAULT_N_GRID, build_problem
from ..subject import Subject
from ..subject.calibration import gait_calibration, normal_gait_kinetics, reference_calibration
from ..subject.strength import (
    ACTION_KEYS,
    AGE_GROUPS,
    EXTENSION_ACTION,
    FLEXION_ACTION,
    SEXES,
    Strength,
    anderson_group,
)
from .runner import (
    RESULT_COLUMNS,
    StudyTable,
    as_subject,
    bottleneck,
    check_options,
    progress_bar,
    subject_spec,
)

logger = logging.getLogger(__name__)

__all__ = [
    "ACTIVE_PARAMETERS",
    "PopulationTable",
    "CALIBRATIONS",
    "PASSIVE_PARAMETERS",
    "TRUNCATION",
    "dask_client",
    "draw",
    "parameter_columns",
    "person_strength",
    "population",
    "run",
    "solve_person",
    "with_strength",
]

#: The active parameters of Eq. 14 drawn for every joint direction, with their units.
ACTIVE_PARAMETERS = {"C1": "-", "C2": "1/rad", "C3": "rad", "C4": "rad/s", "C5": "rad/s",
                     "C6": "s/rad"}  # fmt: skip
#: The passive parameters (drawn only with ``passive=True``), with their units.
PASSIVE_PARAMETERS = {"B1": "N·m", "k1": "1/rad", "B2": "N·m", "k2": "1/rad"}
#: Default truncation of the normal distributions, in SDs either side of the mean [-].
TRUNCATION = 2.0
#: Draws of one row before :func:`draw` gives up on a person (see the module docstring).
REDRAWS = 200
#: Gait calibrations of a drawn person (see the module docstring).
CALIBRATIONS = ("young", "own", "group", "none")
_GROUP_INDEX = {
    (sex, age): k
    for k, (sex, age) in enumerate(
        (s, a) for s in ("male", "female") for a in ("18-25", "55-65", ">65")
    )
}


def _limiter(record) -> str:
    """What limits one person: the constraint that binds longest over the step (of a person
    with a step), ``"no step"`` (proven or not found) or ``"error"``."""
    status = record.get("status")
    if status != "ok":
        return "no step" if status in ("infeasible", "no step found") else "error"
    text = record.get("binding") or ""
    return text.split(",")[0].split()[0] if text.strip() else "none"  # "name 51%, ..."


class PopulationTable(StudyTable):
    """The table of a population study (:func:`topp_human.studies.population`): a
    :class:`~topp_human.studies.StudyTable` with a per-group summary."""

    def group_summary(self) -> StudyTable:
        """Per group: people, with a step, the speed's median and quartiles, what limits.

        Returns
        -------
        StudyTable
            One record per group (in the table's order), columns ``sex``, ``age group``, ``n``
            (people), ``with a step``, ``proven none`` (people proven to have no step; the
            others without one: no step found, or an error), ``median [km/h]``, ``q1 [km/h]``,
            ``q3 [km/h]`` (the speed's quartiles over the people with a step, so the IQR is q1
            to q3; None without any), ``top bottleneck`` (what limits most of the group's people:
            the constraint that binds longest over the step, or ``"no step"``) and ``its share
            [-]`` (of the group's people).
        """
        columns = ("sex", "age group", "n", "with a step", "proven none", "median [km/h]",
                   "q1 [km/h]",
                   "q3 [km/h]", "top bottleneck", "its share [-]")  # fmt: skip
        out = []
        groups = dict.fromkeys((r["sex"], r["age group"]) for r in self.records)
        for sex, age in groups:
            rows = [r for r in self.records if (r["sex"], r["age group"]) == (sex, age)]
            v = np.array([3.6 * r["speed [m/s]"] for r in rows
                          if r["status"] == "ok" and r["speed [m/s]"] is not None])  # fmt: skip
            counts: dict = {}
            for r in rows:
                counts[_limiter(r)] = counts.get(_limiter(r), 0) + 1
            top = max(counts, key=lambda k: counts[k])  # the first of a tie, in record order
            if v.size:
                q1, med, q3 = (float(x) for x in np.percentile(v, [25, 50, 75]))
            else:
                q1 = med = q3 = None
            out.append({
                "sex": sex, "age group": age, "n": len(rows), "with a step": int(v.size),
                "proven none": sum(r["status"] == "infeasible" for r in rows),
                "median [km/h]": med, "q1 [km/h]": q1, "q3 [km/h]": q3,
                "top bottleneck": top, "its share [-]": counts[top] / len(rows),
            })  # fmt: skip
        return StudyTable("population by group", columns, out, dict(self.settings))


def _direction_names():
    return tuple(f"{j}_{a}" for j, a in ACTION_KEYS)


def parameter_columns(passive: bool = False) -> tuple:
    """Names of the drawn-parameter columns of a population's records, with units:
    ``"<joint>_<action> <param> [<unit>]"``, e.g. ``"ankle_plantarflexion C1 [-]"``."""
    params = dict(ACTIVE_PARAMETERS)
    if passive:
        params.update(PASSIVE_PARAMETERS)
    return tuple(f"{d} {p} [{u}]" for d in _direction_names() for p, u in params.items())


def _truncnorm(rng, mean, sd, lo, hi) -> float:
    """One draw of N(mean, sd) truncated to [lo, hi] (the mean itself where sd = 0)."""
    from scipy.stats import truncnorm

    if not sd > 0.0:
        return float(min(max(mean, lo), hi))
    a, b = (lo - mean) / sd, (hi - mean) / sd
    return float(truncnorm.rvs(a, b, loc=mean, scale=sd, random_state=rng))


def _walks(row, mean, mass) -> bool:
    """Whether a drawn row has active torque at every instant of normal walking (Winter 1991)
    where the moment needs its direction beyond the passive torque (the test of
    :func:`~topp_human.subject.calibration.gait_calibration`, which cannot calibrate it
    otherwise)."""
    data = normal_gait_kinetics()
    joint = row.joint
    sign = 1.0 if row.action == FLEXION_ACTION[joint] else -1.0
    theta, omega = data.angle[joint], data.velocity[joint]
    passive = mean[(joint, FLEXION_ACTION[joint])].passive(theta)
    needed = sign * (data.moment[joint] * mass - passive) > 0.0
    capacity = row.angle_factor(theta) * row.velocity_factor(sign * omega)
    return bool(np.all(capacity[needed] > 0.0))


def draw(
    sex: str, age_group: str, index: int, seed: int = 0, *, truncation: float = TRUNCATION,
    passive: bool = False, mass: float = 70.0,
) -> dict:  # fmt: skip
    """The drawn Anderson parameters of person ``index`` of a group.

    Parameters
    ----------
    sex : {"male", "female"}
    age_group : {"18-25", "55-65", ">65"}
    index : int
        The person's number in the group (>= 0).
    seed : int, default 0
    truncation : float, default 2
        Cut of every normal distribution, in SDs either side of the mean [-], > 0.
    passive : bool, default False
        Also draw the passive parameters (see the module docstring).
    mass : float, default 70
        Body mass [kg], for normal walking's moments in the redraw test (they are per kg, the
        passive torques in N·m).

    Returns
    -------
    dict of str to float
        Column name (:func:`parameter_columns`) to value, in the parameter's unit.
    """

    if (sex, age_group) not in _GROUP_INDEX:
        raise ConfigError(
            f"group ({sex!r}, {age_group!r}) is not one of Anderson's: sex in ('male', "
            "'female'), age_group in ('18-25', '55-65', '>65')."
        )
    if not (isinstance(truncation, (int, float)) and truncation > 0 and math.isfinite(truncation)):
        raise ConfigError(f"truncation = {truncation!r} must be a number of SDs > 0.")
    mean, std = anderson_group(sex, age_group, "mean"), anderson_group(sex, age_group, "std")
    rng = np.random.default_rng([int(seed), _GROUP_INDEX[(sex, age_group)], int(index)])
    out = {}
    t = float(truncation)
    for key in mean:
        m, s = mean[key], std[key]
        name = f"{key[0]}_{key[1]}"

        def one(p, lo=-math.inf, hi=math.inf, m=m, s=s):
            mu, sd = getattr(m, p), getattr(s, p)
            return _truncnorm(rng, mu, sd, max(lo, mu - t * sd), min(hi, mu + t * sd))

        for _ in range(REDRAWS):
            c1 = one("C1", lo=0.0)
            c2 = one("C2", lo=1e-3)
            c3 = one("C3")
            c4 = one("C4", lo=1e-3)
            c5 = one("C5", lo=c4 * (1.0 + 1e-3))
            c6 = one("C6", lo=0.0)
            row = dataclasses.replace(m, C1=c1, C2=c2, C3=c3, C4=c4, C5=c5, C6=c6)
            if _walks(row, mean, mass):
                break
        else:
            raise ConfigError(
                f"population: no draw of {name} ({sex}, {age_group}, person {index}) in "
                f"{REDRAWS} has active torque wherever normal walking needs it."
            )
        for p, v in zip(ACTIVE_PARAMETERS, (c1, c2, c3, c4, c5, c6), strict=True):
            out[f"{name} {p} [{ACTIVE_PARAMETERS[p]}]"] = v
    if passive:
        for joint, flex in FLEXION_ACTION.items():
            m, s = mean[(joint, flex)], std[(joint, flex)]
            values = {}
            for p in PASSIVE_PARAMETERS:
                mu, sd = getattr(m, p), getattr(s, p)
                lo, hi = mu - t * sd, mu + t * sd
                if mu > 0:  # keep the sign of the mean (the curve's direction)
                    lo = max(lo, 0.0)
                elif mu < 0:
                    hi = min(hi, 0.0)
                values[p] = _truncnorm(rng, mu, sd, lo, hi)
            ext = EXTENSION_ACTION[joint]
            for action, sign in ((flex, 1.0), (ext, -1.0)):  # the same curve in both rows
                for p, unit in PASSIVE_PARAMETERS.items():
                    v = values[p] * (sign if p.startswith("B") else 1.0)
                    out[f"{joint}_{action} {p} [{unit}]"] = v
    return out


def person_strength(
    sex: str, age_group: str, parameters: dict, *, mass: float = 70.0, height: float = 1.70,
    toe=None, calibration: str = "young",
):  # fmt: skip
    """The :class:`~topp_human.subject.Strength` of a drawn person.

    Parameters
    ----------
    sex, age_group : str
    parameters : dict of str to float
        Drawn values (:func:`draw`); parameters not given keep the group's mean.
    mass : float, default 70
        Body mass [kg].
    height : float, default 1.70
        Stature [m].
    toe : ToeLimits, optional
        Toe-joint limits (default ``ToeLimits()``).
    calibration : {"young", "own", "group", "none"}, default "young"
        See the module docstring.

    Returns
    -------
    Strength

    Raises
    ------
    ConfigError
        On an unknown calibration, or when the gait calibration cannot make normal walking fit
        (normal walking needs a torque where the drawn active torque is zero).
    """
    if calibration not in CALIBRATIONS:
        raise ConfigError(
            f"calibration = {calibration!r} is not one of {CALIBRATIONS}: 'young' (the "
            "young adults' factors of the person's sex), 'own' (the gait calibration with the "
            "person's parameters), 'group' (the group mean's factors) or 'none' (Anderson's "
            "parameters as drawn)."
        )
    mean = Strength.for_group(sex, age_group, mass, height, toe=toe)
    rows = {}
    for key, row in mean.parameters.items():
        prefix = f"{key[0]}_{key[1]} "
        changes = {
            col[len(prefix) :].split(" ", 1)[0]: float(v)
            for col, v in parameters.items()
            if col.startswith(prefix)
        }
        rows[key] = dataclasses.replace(row, **changes)
    strength = dataclasses.replace(mean, parameters=rows)
    if calibration == "young":
        return dataclasses.replace(strength, calibration=reference_calibration(mean))
    if calibration == "own":
        factors = gait_calibration(strength)
        try:
            return dataclasses.replace(strength, calibration=factors)
        except ConfigError as exc:  # a factor beyond Strength's range
            key = max(factors, key=lambda k: factors[k])
            raise ConfigError(
                f"calibration='own' of this {sex} {age_group} person needs a factor of "
                f"{factors[key]:.4g} on {key[0]} {key[1]}: the drawn row has almost no active "
                "torque where the walking records need that direction (a person who could not "
                f"walk normally); {exc} Use calibration='young' (the default) or 'group'."
            ) from exc
    if calibration == "group":
        return dataclasses.replace(strength, calibration=gait_calibration(mean))
    return strength


# --------------------------------------------------------------------------------------------
# Solving one person: the shared problem and the fast path
# --------------------------------------------------------------------------------------------

#: Per worker process: the shared problem and the anchor step of each (body, group, options).
_TEMPLATES: dict = {}


def with_strength(subject, strength):
    """A copy of ``subject`` (same body) whose joint strength is ``strength``.

    :class:`~topp_human.Subject` builds its strength from its group's means; a drawn person's
    (:func:`person_strength`) is set on a copy, as ``Subject.__init__`` sets its own
    (``Subject.replace`` would rebuild the mean, so such a subject must not be ``replace``-d).
    ``topp_human.solve(with_strength(subject, strength))`` is the full solve of the person
    that :func:`solve_person` falls back to.

    Parameters
    ----------
    subject : Subject
        The body (mass, height, foot); its sex and age group should be the strength's.
    strength : Strength

    Returns
    -------
    Subject
    """
    out = copy.copy(subject)
    object.__setattr__(out, "strength", strength)
    object.__setattr__(out, "toe_limits", strength.toe)
    return out


def _options_key(options: dict) -> str:
    return json.dumps(options, sort_keys=True, default=repr)


def _fast_supported(options: dict) -> bool:
    """The fast path covers Anderson's velocity-dependent limits on a given or default grid."""
    return options.get("torque_limits", "anderson2007") == "anderson2007" and bool(
        options.get("velocity_dependent", True)
    )


class _Template:
    """The group's subject of one body, group and solve options, and, built on the first use
    of the fast path (:attr:`batch`), the shared step problem (a
    :class:`~topp_human.solver.batch.StrengthBatch`) anchored at the group mean's step."""

    def __init__(self, body: dict, sex: str, age_group: str, options: dict):
        self.subject = Subject(**body, sex=sex, age_group=age_group)
        self.options = dict(options)

    @functools.cached_property
    def batch(self):
        """The shared :class:`~topp_human.solver.batch.StrengthBatch` (built on first access:
        the problem and the group mean's solve), or None where the fast path does not cover
        the options."""
        options = self.options
        if not _fast_supported(options):
            return None
        n_grid = options.get("n_grid") or DEFAULT_N_GRID
        # the anchor on the shared problem's own grid (no refinement moves it)
        fixed = {**options, "explain": False, "n_grid": n_grid, "grid_tolerance": None}
        batch = StrengthBatch(build_problem(self.subject, SolveOptions(**fixed), n_grid))
        try:
            mean = solve(self.subject, **fixed)
        except ToppHumanError as exc:
            logger.info("population: the group mean has no step (%s); no anchor yet", exc)
        else:
            _remember(batch, mean)
        return batch

    def fast(self, strength, tol: float, start=None) -> BatchStep:
        """The fast path's :class:`~topp_human.solver.batch.BatchStep` of a strength (from
        ``start``, the same strength's step on another grid, first, when given)."""
        if self.batch is None:
            return BatchStep("declined", "the solve options are not covered by the fast path")
        return self.batch.solve(strength, tol, start=start)

    def prove_none(self, strength):
        """The fast proof (:meth:`~topp_human.solver.batch.StrengthBatch.prove_none`)."""
        return None if self.batch is None else self.batch.prove_none(strength)

    def remember(self, result) -> None:
        """Use a full solve's step on this grid as an anchor of the shared problem
        (:func:`_remember`); a template whose fast path was never used (:attr:`batch` not
        built) keeps nothing."""
        batch = self.__dict__.get("batch")  # cached_property's slot: not built, not built now
        if batch is not None:
            _remember(batch, result)


def _remember(batch, result) -> None:
    """A full solve's step on ``batch``'s grid as its anchor (the first, while there is none;
    else a further start, :meth:`~topp_human.solver.batch.StrengthBatch.add_anchor`)."""
    x = np.asarray(result.sdot, dtype=float) ** 2
    s = np.asarray(result.s, dtype=float)
    if x.size == batch.n_points and np.allclose(s, batch.s) and np.all(x > 0.0):
        batch.add_anchor(x)


def _template(body: dict, sex: str, age_group: str, options: dict) -> _Template:
    key = (_options_key(body), sex, age_group, _options_key(options))
    if key not in _TEMPLATES:
        _TEMPLATES[key] = _Template(body, sex, age_group, options)
    return _TEMPLATES[key]


def _binding_text(binding) -> str:
    """``"name 51%, ..."`` of (name, share) pairs, as ``runner.bottleneck`` writes it."""
    return ", ".join(f"{k} {100 * v:.0f}%" for k, v in binding)


def solve_person(task: dict) -> dict:
    """Solve one drawn person (runs in a Dask worker): a record, never an exception.

    Parameters
    ----------
    task : dict
        ``sex``, ``age_group``, ``index``, ``parameters`` (from :func:`draw`), ``body``
        (Subject keyword arguments: mass, height, foot, toe_limits), ``calibration``,
        ``options`` (solve options) and ``fast`` (try the fast path first).

    Returns
    -------
    dict
        The result columns of :data:`topp_human.studies.RESULT_COLUMNS`, ``solve time [s]``
        and ``solved by`` (``"fast path"``, ``"fast proof"`` (no step, proven by the velocity
        envelope on the shared problem), ``"full solve"`` or ``"-"`` when no strength could be
        built).
    """

    t0 = time.perf_counter()
    rec = dict.fromkeys(RESULT_COLUMNS)
    rec["reason"] = ""
    rec["solved by"] = "-"
    try:
        options = dict(task["options"])
        options["explain"] = False
        body = dict(task["body"])
        strength = person_strength(
            task["sex"], task["age_group"], task["parameters"], mass=body.get("mass", 70.0),
            height=body.get("height", 1.70), toe=body.get("toe_limits"),
            calibration=task.get("calibration", "young"),
        )  # fmt: skip
        tmpl = _template(body, task["sex"], task["age_group"], task["options"])
        tol = float(options.get("tol", 1e-6))
        fast = tmpl.fast(strength, tol) if task.get("fast") else None
        error = None
        if fast is not None and fast.status == "step":
            fast, error = _fast_grid_check(fast, task, tmpl, strength, tol)
        if fast is not None and fast.status == "step":
            speed, T = fast.speed, fast.step_time
            rec.update({"status": "ok", "phase": fast.phase, "s [-]": fast.s,
                        "binding": _binding_text(fast.binding)})  # fmt: skip
            rec["grid error [-]"] = error
            rec["solved by"] = "fast path"
        elif (
            fast is not None
            and fast.status == "no SOCP step"
            and (proof := tmpl.prove_none(strength))
        ):
            rec["solved by"] = "fast proof"
            raise proof
        else:
            if fast is not None:
                logger.info("population fast path: %s (%s); full solve", fast.status, fast.reason)
            rec["solved by"] = "full solve"
            result = solve(with_strength(tmpl.subject, strength), **options)
            for key, other in _TEMPLATES.items():  # its step starts later people's iterations
                if key[:3] == (_options_key(body), task["sex"], task["age_group"]):
                    other.remember(result)
            speed, T = float(result.average_speed), float(result.step_time)
            rec["grid error [-]"] = result.grid_error
            rec["status"] = "ok"
            rec["phase"], rec["s [-]"], rec["binding"] = bottleneck(result)
        rec["speed [m/s]"], rec["speed [km/h]"], rec["step time [s]"] = speed, 3.6 * speed, T
    except InfeasibleError as exc:
        rec["status"] = "infeasible" if exc.proven else "no step found"
        rec["phase"] = exc.phase
        rec["s [-]"] = None if exc.s is None else float(exc.s)
        rec["binding"] = ", ".join(exc.binding) or None
        rec["reason"] = str(exc)
    except Exception as exc:  # noqa: BLE001 - a failed solve is a row, never a crash
        rec["status"] = type(exc).__name__
        rec["reason"] = str(exc) or repr(exc)
    rec["solve time [s]"] = time.perf_counter() - t0
    return rec


def _fast_grid_check(fast, task, tmpl, strength, tol):
    """The fast path's step with its grid error, refined as the full solve refines
    (:func:`topp_human.solve`'s grid refinement, by the fast path on each grid).

    The error of the step on a grid is estimated from the fast path on the full solve's check
    grid of it (:func:`topp_human.solver.grid.check_grid`, 2 m + 1 stages per phase of m) by
    :func:`topp_human.solver.grid.grid_error`. Above ``grid_tolerance`` with the default
    grid, the check's step becomes the step and its own check grid the next check, while the
    check has at most ``max_n_grid`` stages; with ``n_grid`` given, the step keeps its error
    (as the full solve: no refinement). Returns ``(step, error)``: where the next check grid
    has more than ``max_n_grid`` stages, the finest step whose error was estimated, with that
    error (above the tolerance), as the full solve returns it (``_refine`` in
    :mod:`topp_human.api`); ``(None, None)`` where the full solve is to decide (a check
    without a step, or no estimate at all: the first check grid beyond ``max_n_grid``); with
    ``grid_tolerance = None``: ``(fast, None)``."""

    options = task["options"]
    tolerance = options.get("grid_tolerance", 1e-3)
    if tolerance is None:
        return fast, None
    cap = options.get("max_n_grid", MAX_N_GRID)
    path = tmpl.batch.problem.path
    n, stages = options.get("n_grid") or DEFAULT_N_GRID, tmpl.batch.n_stages
    best = (None, None)  # the finest step with an estimate, and its estimate
    while True:
        finer_grid = check_grid(path, n)
        fine = sum(finer_grid.values())
        if fine > cap:
            if best[0] is not None:
                logger.info("population fast path: grid error %.3g > %g on %d stages, the "
                            "check grid of %d stages exceeds max_n_grid = %d", best[1],
                            tolerance, best[0].grid.size - 1, fine, cap)  # fmt: skip
            return best  # without one, the full solve reports why there is none
        finer = _template(task["body"], task["sex"], task["age_group"],
                          {**options, "n_grid": finer_grid})  # fmt: skip
        check = finer.fast(strength, tol, start=fast)  # from the step on the coarser grid
        if check.status != "step":
            logger.info("population fast path: the grid check's %s (%s)", check.status,
                        check.reason)  # fmt: skip
            return None, None
        error = grid_error(fast.speed, check.speed, ratio=fine / stages)
        best = (fast, error)
        if error <= tolerance or options.get("n_grid") is not None:
            return fast, error
        logger.info("population fast path: grid error %.3g > %g on %d stages, refined",
                    error, tolerance, stages)  # fmt: skip
        n, stages, fast = finer_grid, fine, check


def run_key(body: dict, options: dict, seed: int, truncation: float, passive: bool,
            calibration: str, fast: bool) -> str:  # fmt: skip
    """A short hash of everything that makes a record (but the person): the resume key."""
    text = json.dumps(
        {"body": body, "options": options, "seed": seed, "truncation": truncation,
         "passive": passive, "calibration": calibration, "fast": fast},
        sort_keys=True, default=repr,
    )  # fmt: skip
    return hashlib.sha256(text.encode()).hexdigest()[:16]


# --------------------------------------------------------------------------------------------
# The study: Dask, Parquet, resume
# --------------------------------------------------------------------------------------------

#: Columns of a population's records before the drawn parameters and the result columns.
OWN_COLUMNS = ("sex", "age group", "person", "run")
#: Columns after the result columns.
EXTRA_COLUMNS = ("solve time [s]", "solved by")


def _groups(sex, age_group) -> list:
    sexes = (sex,) if isinstance(sex, str) else tuple(sex)
    ages = (age_group,) if isinstance(age_group, str) else tuple(age_group)
    bad = [s for s in sexes if s not in SEXES] + [a for a in ages if a not in AGE_GROUPS]
    if bad or not sexes or not ages:
        raise ConfigError(
            f"population: unknown group {bad or (sex, age_group)!r}; sex in {SEXES} and "
            f"age_group in {AGE_GROUPS} (a name or a list of names each)."
        )
    return [(s, a) for s in sexes for a in ages]


def _read_parquet(path) -> list:
    import pyarrow.parquet as pq

    return pq.read_table(path).to_pylist()


def _write_parquet(path, records: list) -> None:
    """Write all records atomically: a temporary file, then a rename.

    A Parquet file is readable only once its footer is written (at close), so a writer killed
    mid-run would leave nothing readable; rewriting the file after every solve and renaming it
    into place keeps a complete file at every moment (cost: a few ms per solve).
    """
    import pyarrow as pa
    import pyarrow.parquet as pq

    table = pa.Table.from_pylist(records)
    tmp = path.with_name(path.name + ".tmp")
    pq.write_table(table, tmp)
    os.replace(tmp, path)


def dask_client(scheduler, n_workers):
    """A Dask client: of a new LocalCluster (one single-threaded worker process per core, or
    ``n_workers``) or of the scheduler at ``scheduler``. Returns (client, cluster or None)."""
    try:
        from dask.distributed import Client, LocalCluster
    except ImportError as exc:
        raise ConfigError(
            'population studies run on Dask: pip install "topp-human[studies]" '
            "(dask[distributed] and pyarrow)"
        ) from exc
    if scheduler is not None:
        if isinstance(scheduler, Client):
            return scheduler, None
        if not isinstance(scheduler, str):
            raise ConfigError(
                f"scheduler = {scheduler!r} must be None (a LocalCluster on this machine), an "
                "address such as 'tcp://host:8786' or a dask.distributed.Client."
            )
        try:
            return Client(scheduler, timeout="20s"), None
        except OSError as exc:
            raise ConfigError(
                f"scheduler = {scheduler!r}: no Dask scheduler answers there ({exc}); start "
                "one with `dask scheduler` and workers with `dask worker ADDRESS`."
            ) from exc

    n = n_workers or os.cpu_count() or 1
    # no dashboard; the scheduler's HTTP server (health routes), which it starts even without
    # one, on a free local port rather than on 8787 (taken by any other Dask on the machine,
    # when distributed warns on stderr)
    cluster = LocalCluster(
        n_workers=n, threads_per_worker=1, processes=True, dashboard_address=None,
        scheduler_kwargs={"dashboard": False, "dashboard_address": "127.0.0.1:0"},
    )  # fmt: skip
    client = Client(cluster)
    client.register_plugin(_closing_heartbeat_plugin(), name="topp-human-closing-heartbeat")
    return client, cluster


def _closing_heartbeat_plugin():
    """:class:`ClosingHeartbeatFilter` as a ``distributed`` WorkerPlugin (``register_plugin``
    takes subclasses only; the class is made here because distributed is an optional import,
    and cloudpickle sends it to the workers by value, its bases by reference)."""
    from distributed.diagnostics.plugin import WorkerPlugin

    class ClosingHeartbeatPlugin(ClosingHeartbeatFilter, WorkerPlugin):
        pass

    return ClosingHeartbeatPlugin()


HEARTBEAT_RACE = "Failed to communicate with scheduler during heartbeat."
#: the worker states (``distributed.core.Status`` names) in which the heartbeat race is dropped
CLOSING = frozenset({"closing", "closing_gracefully", "closed"})


class _ClosingHeartbeat(logging.Filter):
    """Drops the worker's heartbeat error once that worker is closing (see
    :class:`ClosingHeartbeatFilter`); every other record, and this one while the worker runs,
    passes."""

    def __init__(self, worker):
        super().__init__()
        self._worker = weakref.ref(worker)

    def filter(self, record: logging.LogRecord) -> bool:
        if record.msg != HEARTBEAT_RACE:
            return True
        worker = self._worker()
        return worker is not None and worker.status.name not in CLOSING


class ClosingHeartbeatFilter:
    """A Dask worker plugin, installed on the LocalClusters made here (never on a user's
    cluster): it silences one known race of ``distributed``'s shutdown, and nothing else.

    A closing worker stops its heartbeat's timer and then closes its own connection pool; a
    heartbeat already in flight then fails on the closed stream, and ``distributed.worker``
    logs ``"Failed to communicate with scheduler during heartbeat."`` at ERROR with a
    traceback (dask/distributed#9032, #7192), after a study whose every person was solved.
    The filter drops that one message from a worker whose status is closing or closed; while
    the worker runs, the message (a scheduler that does not answer) is still logged.

    The filter stays on the logger through the worker's close (``Worker.close`` removes its
    plugins before it closes the pool, so there is no teardown that removes it: WorkerPlugin's
    own does nothing); the worker process ends with the worker.
    """

    def setup(self, worker) -> None:
        logging.getLogger("distributed.worker").addFilter(_ClosingHeartbeat(worker))


def run(
    sex, age_group, n: int, seed: int = 0, out=None, scheduler=None, *, subject=None,
    n_workers: int | None = None, progress=None, truncation: float = TRUNCATION,
    passive: bool = False, calibration: str = "young", fast: bool = False, **solve_options,
):  # fmt: skip
    """The population study (:func:`topp_human.studies.population` documents the arguments).

    Returns
    -------
    StudyTable
    """
    groups = _groups(sex, age_group)
    if isinstance(n, bool) or not isinstance(n, (int, np.integer)) or n < 1:
        raise ConfigError(f"population: n = {n!r} must be a positive integer (people per group).")
    if isinstance(seed, bool) or not isinstance(seed, (int, np.integer)) or seed < 0:
        raise ConfigError(f"population: seed = {seed!r} must be an integer >= 0.")
    if calibration not in CALIBRATIONS:
        raise ConfigError(
            f"population: calibration = {calibration!r} is not one of {CALIBRATIONS}."
        )
    check_options("population", solve_options, reserved=("explain", "callback"))
    subject = as_subject(subject)
    spec = subject_spec(subject)
    body = {k: spec[k] for k in ("mass", "height", "foot", "toe_limits")}
    if spec.get("strength_scale"):
        raise ConfigError(
            "population: the subject's strength_scale would apply on top of every drawn "
            "person; give a subject without it (only its body size, foot and toe are used)."
        )
    key = run_key(
        {k: repr(v) for k, v in body.items()}, solve_options, int(seed), float(truncation),
        bool(passive), calibration, bool(fast),
    )  # fmt: skip
    columns = OWN_COLUMNS + parameter_columns(passive) + RESULT_COLUMNS + EXTRA_COLUMNS
    path = None if out is None else pathlib.Path(out)
    stored: list = []
    if path is not None and path.exists():
        try:
            stored = _read_parquet(path)
        except Exception as exc:  # noqa: BLE001 - an unreadable file is an input error
            raise ConfigError(
                f"population: out = {str(path)!r} exists but is not a readable Parquet file "
                f"({exc}); give another file or remove it."
            ) from exc
    done = {
        (r.get("sex"), r.get("age group"), r.get("person")): r
        for r in stored
        if r.get("run") == key
    }
    tasks = []
    for s, a in groups:
        for i in range(int(n)):
            if (s, a, i) in done:
                continue
            tasks.append(
                {
                    "sex": s, "age_group": a, "index": i,
                    "parameters": draw(s, a, i, seed, truncation=truncation, passive=passive,
                                       mass=body["mass"]),
                    "body": body, "calibration": calibration, "options": dict(solve_options),
                    "fast": bool(fast),
                }
            )  # fmt: skip
    logger.info(
        "population: %d people in %d group(s), %d already in %s, %d to solve",
        n * len(groups), len(groups), n * len(groups) - len(tasks), path, len(tasks),
    )  # fmt: skip

    def record_of(task, rec):
        out_rec = {"sex": task["sex"], "age group": task["age_group"], "person": task["index"],
                   "run": key}  # fmt: skip
        out_rec.update(task["parameters"])
        out_rec.update({c: rec.get(c) for c in RESULT_COLUMNS + EXTRA_COLUMNS})
        return out_rec

    new: list = []
    if tasks:
        bar = progress_bar(progress, len(tasks), "population")
        client, cluster = dask_client(scheduler, n_workers)
        try:
            from dask.distributed import as_completed

            futures = client.map(solve_person, tasks, pure=False)
            index = {f.key: t for f, t in zip(futures, tasks, strict=True)}
            for fut in as_completed(futures):
                task = index[fut.key]
                try:
                    rec = fut.result()
                except Exception as exc:  # noqa: BLE001 - a lost worker, a bug: still a row
                    rec = {c: None for c in RESULT_COLUMNS + EXTRA_COLUMNS}
                    rec.update(status=type(exc).__name__, reason=str(exc) or repr(exc))
                new.append(record_of(task, rec))
                if path is not None:
                    _write_parquet(path, stored + new)
                if bar is not None:
                    bar.update(1)
        finally:
            if bar is not None:
                bar.close()
            if client is not scheduler:  # made here (a LocalCluster's or an address's)
                client.close()
            if cluster is not None:
                cluster.close()
    mine = {(r["sex"], r["age group"], r["person"]): r for r in (*done.values(), *new)}
    records = [
        {c: mine[(s, a, i)].get(c) for c in columns}
        for s, a in groups
        for i in range(int(n))
        if (s, a, i) in mine
    ]
    settings = {
        "subject": spec, "seed": int(seed), "n": int(n), "groups": groups,
        "truncation": float(truncation), "passive": bool(passive), "calibration": calibration,
        "fast": bool(fast), "run": key, "out": None if path is None else str(path),
        **solve_options,
    }  # fmt: skip
    return PopulationTable("population", columns, records, settings)


def population(
    sex="male",
    age_group="18-25",
    n: int = 100,
    seed: int = 0,
    out=None,
    scheduler=None,
    **solve_options,
) -> StudyTable:
    """Speeds of a population: n people per group, strength drawn from Anderson's Table 3.

    Each person's active strength parameters (C1-C6 of the six joint directions) are drawn from
    truncated normal distributions with Table 3's mean and SD (independently: the source gives
    no correlations), at the subject's body size; see :mod:`topp_human.studies.monte_carlo` for
    the distribution, the gait calibration and the fast path. Runs on Dask (``dask.distributed``).

    Parameters
    ----------
    sex : str or sequence of str, default "male"
        ``"male"``, ``"female"`` or both (every combination with ``age_group`` is a group).
    age_group : str or sequence of str, default "18-25"
        ``"18-25"``, ``"55-65"``, ``">65"`` or several.
    n : int, default 100
        People per group.
    seed : int, default 0
        Person i of a group is the same for every n with the same seed.
    out : str or path-like, optional
        A Parquet file (e.g. ``"runs.parquet"``): every finished solve is written to it as it
        completes (the file rewritten atomically, so it is complete at every moment), and a
        re-run with the same arguments solves only the people it does not hold yet.
    scheduler : str or dask.distributed.Client, optional
        None: a ``LocalCluster`` with one single-threaded worker process per core of this
        machine (``n_workers`` to choose); an address (``"tcp://host:8786"``) or a client of an
        existing Dask cluster, to go past one machine (every worker needs topp_human).
    **solve_options
        Passed to :func:`topp_human.solve` (``explain`` is always False: no strength search per
        person), and the population's own keywords: ``subject`` (body size, foot and toe
        limits; default :meth:`Subject.default`), ``n_workers``, ``progress`` (a bar of the
        solves done; None: when stderr is a terminal), ``truncation`` (SDs, default 2),
        ``passive`` (also draw the passive parameters, default False), ``calibration``
        (``"young"``, ``"own"``, ``"group"`` or ``"none"``), ``fast`` (default False: every
        person by :func:`topp_human.solve`; True: the shared problem's SOCP fast path first,
        slower on the current default model, see :mod:`topp_human.studies.monte_carlo`).

    Returns
    -------
    StudyTable
        One record per person, in group and person order. Columns: ``sex``, ``age group``,
        ``person`` (its index), ``run`` (the hash of the arguments that resumes it), the drawn
        parameters (``"<joint>_<action> <param> [<unit>]"``), the result columns of the other
        studies (``status``: ``"ok"``, ``"infeasible"`` (proven), ``"no step found"`` (not
        proven) or the error's class name, with its message in ``reason``; ``change [%]`` is
        not filled), ``solve time [s]`` and ``solved by`` (``"full solve"``; with
        ``fast``, also ``"fast path"`` or ``"fast proof"``). A solve that fails is a row,
        never an exception.

    Examples
    --------
    >>> from topp_human import studies
    >>> table = studies.population("male", "18-25", n=20, out="runs.parquet")  # doctest: +SKIP
    >>> table.to_dataframe().groupby("status")["speed [m/s]"].describe()       # doctest: +SKIP
    """
    return run(sex, age_group, n, seed, out, scheduler, **solve_options)
