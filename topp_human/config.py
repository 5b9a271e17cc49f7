"""Subject and run configuration in TOML: :func:`load_config` and :class:`RunConfig`.

A configuration file has two tables, both optional; every key is optional and takes the default
shown. Unknown keys, wrong types and out-of-range values raise
:class:`~topp_human.errors.ConfigError` naming the key by its dotted path (for example
``subject.strength.ankle_plantarflexion``), the bad value, the valid options or range and what to
do. Nothing is silently ignored. ``examples/subject.toml`` is a complete, commented example.

Schema
------
``[subject]`` -- the person (:class:`~topp_human.subject.Subject`)

========================  =========  ===================  ======================================
key                       unit       valid                meaning
========================  =========  ===================  ======================================
``mass``                  kg         [30, 200]            body mass (default 70)
``height``                m          [1.2, 2.3]           stature (default 1.70)
``sex``                   --         "male", "female"     Anderson et al. (2007) strength group
``age_group``             --         "18-25", "55-65",    Anderson et al. (2007) strength group
                                     ">65"                (default "18-25")
========================  =========  ===================  ======================================

``[subject.strength]`` -- scale factors of the *active* joint torque (1 = the subject's
calibrated limits), dimensionless, each in [0, 10]: ``hip_extension``, ``hip_flexion``,
``knee_extension``, ``knee_flexion``, ``ankle_plantarflexion``, ``ankle_dorsiflexion``
(default 1.0 each), and ``uniform`` [-] (default 1.0), which multiplies all six (for example
``uniform = 1.2`` and ``ankle_plantarflexion = 1.5`` give the plantarflexors 1.8).

``strength_calibration`` in ``[subject]``: ``"gait"`` (default; Anderson's limits and the toe's
raised by the factors with which the young adults of the subject's sex admit normal walking's
moments, Winter 1991's and the default pattern's trial, :mod:`topp_human.subject.calibration`),
``"winter1991"`` (Winter 1991 alone), ``"group"`` (each group's own factors) or ``"none"``
(Anderson's published means, the reference paper's model). ``eccentric``: ``"plateau"``
(default; the eccentric velocity factor held at its peak beyond it) or ``"anderson"`` (Anderson's
mirrored form, falling to 0 at fast lengthening; the paper's). ``body``: ``"winter"`` (default;
Winter's HAT) or ``"paper"`` (the paper's Table 1 trunk).

``[subject.toe]`` -- toe (metatarsophalangeal) joint limits
(:class:`~topp_human.subject.strength.ToeLimits`): ``flexion`` and ``extension`` in [0, 1000],
capacities of the toe flexors and extensors [N·m]; with ``per_kg = true`` in N·m/kg, with
``relative_to_ankle = true`` fractions [-] of the ankle plantarflexion peak isometric torque;
``stiffness`` [N·m/rad] a passive MTP spring. Without the table: 0.20 N·m/kg each way and a
25 N·m/rad spring; with the table, unlisted keys take ToeLimits' rules (no spring unless given).

``[subject.foot]`` -- foot proportions (:class:`~topp_human.subject.FootGeometry`), in foot
lengths [-] (the foot length is 0.158 x height): ``heel_back`` (0.24), ``toe_forward``
(0.48), ``toe_length`` (0.28), ``ankle_height`` (0.25), each in (0, 1), with
``heel_back + toe_forward + toe_length`` in [0.8, 1.2]; ``heel_depth`` (0.048) and ``ball_depth``
(0.0062) in [0, 0.2], the contact depths of the sole's loaded patch (0: point contacts, the
paper's); ``toe_mass_fraction`` [-] of the foot
mass in the toe link, in (0, 0.5) (0.1).

``[[subject.prosthesis]]`` -- prosthetic ankles (an array of tables, one per prosthetic side; a
single ``[subject.prosthesis]`` table is one prosthesis): ``type`` = ``"passive"``
(:class:`~topp_human.constraints.PassiveAnkle`) or ``"powered"``
(:class:`~topp_human.constraints.PoweredAnkle`), ``side`` = ``"r"`` or ``"l"``, and the
arguments of that class in its units: passive ``stiffness`` [N·m/rad] (or ``stiffness_per_kg``
[N·m/rad/kg], times the body mass; default 4.5 N·m/rad/kg), ``neutral`` [rad], ``damping``
[N·m·s/rad]; powered ``plantarflexion`` and ``dorsiflexion`` [N·m] (required), ``power`` [W];
both ``shank_mass`` and ``foot_mass`` [kg]. ``examples/prosthesis.toml`` is an example.
The kinds are the devices registered with
:func:`~topp_human.constraints.register_family` (``section="prosthesis"``), each with the
schema of its parameters.

``[run.constraints.NAME]`` -- a constraint family added to the default ones (torque limits,
contact, prostheses): ``NAME`` a family registered with
:func:`~topp_human.constraints.register_family`, the table's keys its parameters (validated
against its schema); ``--constraint NAME:KEY=VALUE,...`` on the command line.

``[run]`` -- the solve (keyword arguments of :func:`topp_human.solve`)

The keys, their units, ranges and defaults are declared once, in
:data:`topp_human.solver.options.OPTIONS`; the table below shows them.

==================  ======  ========================  =======================================
key                 unit    valid                     meaning
==================  ======  ========================  =======================================
``pattern``         --      "winter2009",             normal pattern of motion: a built-in
                            "winter1991" or a path    name or a CSV file, relative to the
                                                      TOML file's folder
``step_length``     m       (0, 2]                    step length D_s (default: the
                                                      pattern's own)
``friction``        --      (0, 5]                    Coulomb friction coefficient (0.67)
``torque_limits``   --      "anderson2007",           angle/velocity-dependent Anderson
                            "isometric",              limits, constant peak isometric, or
                            "constant"                constant limits containing Anderson's
``n_grid``          --      integer in [12, 20000]    stages over the step (default: 100,
                                                      doubled while the re-check fails)
``engine``          --      "toppra", "socp"          TOPP-RA passes or one SOCP (clarabel)
``solver``          --      "auto" or an installed    stage LP back end
                            back end                  (``available_backends()``)
``periodic``        --      bool                      impose ṡ(0) = ṡ(1) (default true)
``tol``             --      (0, 1)                    fixed-point tolerance max |Δṡ|/ṡ (1e-6)
``max_iterations``  --      integer in [1, 1000]      fixed-point iteration budget (50)
``stride``          --      bool                      two steps (the step and its mirror);
                                                      default: with a prosthesis
``grid_tolerance``  --      [1e-5, 0.1] or false      largest estimated relative grid error
                                                      of the speed (1e-3); false: no estimate
``max_n_grid``      --      integer in [24, 20000]    stage cap of the grid refinement, check
                                                      grid included (1600)
==================  ======  ========================  =======================================

Examples
--------
>>> from topp_human.config import config_from_dict
>>> cfg = config_from_dict({"subject": {"mass": 80.0}, "run": {"step_length": 0.55}})
>>> cfg.subject.mass, cfg.solve_options["step_length"]
(80.0, 0.55)
"""

from __future__ import annotations

import difflib
import logging
import math
import os
from collections.abc import Mapping
from dataclasses import dataclass, field
from pathlib import Path
from types import MappingProxyType

from . import api
from .constraints import family_kinds
from .errors import ConfigError, ToppHumanError
from .path import step_path
from .path.step_path import path_fit_arguments
from .pattern.io import BUILTIN_PATTERNS
from .presets import PRESETS, preset_choices
from .schema import Field, number
from .solver.backends import available_backends
from .solver.options import OPTIONS
from .solver.problem import default_constraints
from .subject import FootGeometry, Subject
from .subject.anthropometry import BODIES
from .subject.calibration import CALIBRATIONS
from .subject.strength import AGE_GROUPS, ECCENTRIC_MODELS, SEXES, ToeLimits

try:  # Python >= 3.11
    import tomllib
except ModuleNotFoundError:  # pragma: no cover - Python 3.10
    import tomli as tomllib

logger = logging.getLogger(__name__)

__all__ = [
    "PROSTHESIS_SCHEMA",
    "constraints_from_mapping",
    "constraints_schema",
    "prosthesis_schema",
    "RunConfig",
    "SCHEMA",
    "STRENGTH_KEYS",
    "config_from_dict",
    "load_config",
    "prosthesis_from_mapping",
]

#: The six scale-factor keys of ``[subject.strength]`` (``joint_action``).
STRENGTH_KEYS = (
    "hip_extension",
    "hip_flexion",
    "knee_extension",
    "knee_flexion",
    "ankle_plantarflexion",
    "ankle_dorsiflexion",
)

_EXAMPLE = "examples/subject.toml"


def _num(unit, doc, lo, hi, lo_open=False, hi_open=False, **more):
    return number(unit, doc, lo, hi, lo_open, hi_open, **more)


def _schema():
    foot = dict.fromkeys(("heel_back", "toe_forward", "toe_length", "ankle_height"))
    foot_docs = {
        "heel_back": "ankle back to heel",
        "toe_forward": "ankle forward to toe joint",
        "toe_length": "toe joint to toe tip",
        "ankle_height": "ankle above the sole",
    }
    for key in foot:
        foot[key] = _num("foot lengths", foot_docs[key], 0.0, 1.0, True, True)
    foot["toe_mass_fraction"] = _num("-", "share of the foot mass in the toe", 0.0, 0.5, True, True)
    for key, where in (("heel_depth", "heel"), ("ball_depth", "ball of the foot")):
        foot[key] = _num(
            "foot lengths", f"contact depth of the sole's loaded patch at the {where} (0: a point)",
            0.0, 0.2, False, False,
        )  # fmt: skip
    strength = {
        key: _num("-", f"scale of the active {key.replace('_', ' ')} torque", 0.0, 10.0)
        for key in STRENGTH_KEYS
    }
    strength["uniform"] = _num(
        "-", "multiplies all six scale factors", 0.0, 10.0, default=1.0,
        help="uniform scale factor of every joint's active torque (1 = the subject's limits: "
        "Anderson 2007's means, raised by the gait calibration where normal walking needs more, "
        "or as published with --strength-calibration none); multiplies the per-joint factors of "
        "[subject.strength]",
    )  # fmt: skip
    return {
        "subject": {
            "mass": _num("kg", "body mass", 30.0, 200.0, default=70.0, flag=True, metavar="KG"),
            "height": _num("m", "stature", 1.20, 2.30, default=1.70, flag=True, metavar="M"),
            "sex": Field(
                "str",
                "-",
                "strength group",
                choices=SEXES,
                default="male",
                flag=True,
                metavar="SEX",
            ),  # fmt: skip
            "age_group": Field(
                "str",
                "-",
                "strength group",
                choices=AGE_GROUPS,
                default="18-25",
                flag=True,
                metavar="GROUP",
            ),  # fmt: skip
            "strength_calibration": Field(
                "str",
                "-",
                "Anderson limits raised to admit normal walking",
                choices=CALIBRATIONS,
                default="gait",
                flag=True,
                metavar="MODEL",
                help="gait (default: Anderson's limits and the toe's raised by the factors with "
                "which the young adults of the subject's sex admit normal walking's joint "
                "moments, Winter 1991's and the default pattern's trial), winter1991 (Winter 1991 "
                "alone, the previous default), group (each group's own factors) or none "
                "(Anderson's published means, the paper's model)",
            ),
            "eccentric": Field(
                "str",
                "-",
                "eccentric branch of Anderson's velocity factor",
                choices=ECCENTRIC_MODELS,
                default="plateau",
                flag=True,
                metavar="MODEL",
                help="plateau (default: the eccentric velocity factor held at its peak beyond it) "
                "or anderson (Anderson's mirrored form, 0 at fast lengthening; the paper's)",
            ),  # fmt: skip
            "body": Field(
                "str",
                "-",
                "trunk mass model",
                choices=BODIES,
                default="winter",
                flag=True,
                metavar="MODEL",
                help="winter (default: Winter's HAT on its own segment) or paper (Table 1's trunk)",
            ),
            "strength": strength,
            "toe": {
                "flexion": _num("N*m", "toe flexor capacity (N*m/kg with per_kg)", 0.0, 1000.0),
                "extension": _num("N*m", "toe extensor capacity", 0.0, 1000.0),
                "relative_to_ankle": Field("bool", "-", "toe limits as ankle fractions"),
                "per_kg": Field("bool", "-", "toe limits per kg of body mass"),
                "stiffness": _num("N*m/rad", "passive toe (MTP) stiffness", 0.0, 1000.0),
            },
            "foot": foot,
        },
        "run": {
            "preset": Field("str", "-", "named set of modelling choices", choices=tuple(PRESETS)),
            **{name: f for name, f in OPTIONS.items() if f.toml},
        },
    }


#: The schema: nested dict of section -> key -> field (type, unit, valid range, description);
#: the ``[run]`` keys are the solve's options (:data:`topp_human.solver.options.OPTIONS`).
#: ``[run.constraints.NAME]`` and ``[[subject.prosthesis]]`` tables take the registered
#: families' schemas (:func:`prosthesis_schema`, :func:`constraints_schema`).
SCHEMA = _schema()


def prosthesis_schema() -> dict:
    """The keys of a ``[[subject.prosthesis]]`` table, by its ``type``: the registered devices
    (:func:`~topp_human.constraints.register_family`, ``section="prosthesis"``)."""
    kinds = family_kinds("prosthesis")
    kind = Field("str", "-", "kind of prosthetic ankle", choices=tuple(kinds))
    return {name: {"type": kind, **k.schema} for name, k in kinds.items()}


def constraints_schema() -> dict:
    """The keys of each ``[run.constraints.NAME]`` table, by ``NAME``: the registered families
    (:func:`~topp_human.constraints.register_family`, ``section="constraints"``)."""
    return {name: dict(k.schema) for name, k in family_kinds("constraints").items()}


#: The keys of a ``[[subject.prosthesis]]`` table, by its ``type`` (the devices registered when
#: this module was imported; :func:`prosthesis_schema` has any registered since).
PROSTHESIS_SCHEMA = prosthesis_schema()


def _check_required(where, key, kind, data, origin):
    for name in kind.required:
        if name not in data:
            f = kind.schema[name]
            _fail(where, f"{key}.{name}", None, "is missing", f.valid(),
                  f"Give {name} ({f.doc}).", origin)  # fmt: skip


def prosthesis_from_mapping(where: str, key: str, data, mass: float, origin=None):
    """A prosthetic ankle from a table ``{"type": ..., "side": ..., ...}``.

    Parameters
    ----------
    where : str
        The file (or "command line") named in errors.
    key : str
        The table's dotted name, e.g. ``"subject.prosthesis[0]"``.
    data : mapping
        The table (see the module docstring).
    mass : float
        Body mass [kg], for ``stiffness_per_kg``.
    origin : str, optional
        Where the table came from (e.g. ``"--prosthesis"``), named in errors.

    Returns
    -------
    (PassiveAnkle or PoweredAnkle, dict)
        The prosthesis and the validated table.

    Raises
    ------
    ConfigError
        Naming the key, the value, the valid values and what to do.
    """
    if not isinstance(data, Mapping):
        _fail(where, key, data, "is not a table", "a table with type, side, ...",
              "Write it as [[subject.prosthesis]] with keys type, side and the device's.",
              origin)  # fmt: skip
    kinds = family_kinds("prosthesis")
    kind = data.get("type")
    if kind not in kinds:
        _fail(where, f"{key}.type", kind, "is missing or not a valid option",
              "one of " + ", ".join(repr(k) for k in kinds),
              "Give type = " + " or ".join(f"{k!r} ({v.doc})" for k, v in kinds.items()) + ".",
              origin)  # fmt: skip
    _check_required(where, key, kinds[kind], data, origin)
    named = {f"{key}.{k}": origin for k in data} if origin else {}
    clean = _validate(where, key, prosthesis_schema()[kind], data, named)
    args = {k: v for k, v in clean.items() if k != "type"}
    try:
        return kinds[kind].make(args, mass), clean
    except ConfigError as exc:
        raise ConfigError(f"{where}: {key}: {exc} Fix the table.") from exc


def constraints_from_mapping(where: str, data, mass: float, origin=None):
    """The families of a ``[run.constraints]`` table ``{NAME: {parameters}, ...}``.

    Parameters
    ----------
    where : str
        The file (or "command line") named in errors.
    data : mapping
        The table: one sub-table per registered family (an empty one takes its defaults).
    mass : float
        Body mass [kg], for parameters given per kg.
    origin : str, optional
        Where the table came from (e.g. ``"--constraint"``), named in errors.

    Returns
    -------
    (list of PathConstraint, dict)
        The families, in the table's order, and the validated table.

    Raises
    ------
    ConfigError
        An unregistered name or a bad parameter (naming the key, the value, the valid values
        and what to do).
    """
    kinds = family_kinds("constraints")
    if not isinstance(data, Mapping):
        _fail(where, "run.constraints", data, "is not a table", "[run.constraints.NAME] tables",
              "Write one table per family, e.g. [run.constraints.NAME] with its parameters.",
              origin)  # fmt: skip
    out, clean = [], {}
    for name, table in data.items():
        key = f"run.constraints.{name}"
        if name not in kinds:
            _fail(where, key, table, "is not a registered constraint family"
                  + did_you_mean(name, kinds), ", ".join(kinds) or "none registered",
                  "Use a registered name (topp_human.constraints.register_family), or import "
                  "the module that registers it.", origin)  # fmt: skip
        if not isinstance(table, Mapping):
            table = {}
        _check_required(where, key, kinds[name], table, origin)
        named = {f"{key}.{k}": origin for k in table} if origin else {}
        clean[name] = _validate(where, key, dict(kinds[name].schema), table, named)
        try:
            out.append(kinds[name].make(clean[name], mass))
        except ConfigError as exc:
            raise ConfigError(f"{where}: {key}: {exc} Fix the table.") from exc
    return out, clean


def did_you_mean(word, candidates) -> str:
    """`` (did you mean 'x'?)`` for the closest of ``candidates`` to a mistyped ``word`` (or
    ``""`` when none is close: :func:`difflib.get_close_matches`, cutoff 0.6)."""
    if not isinstance(word, str):
        return ""
    close = difflib.get_close_matches(word, [str(c) for c in candidates], n=1, cutoff=0.6)
    if not close:
        close = [c for c in map(str, candidates) if c.lower() == word.strip().lower()]
    return f" (did you mean {close[0]!r}?)" if close else ""


def _fail(where: str, key: str, value, problem: str, valid: str, todo: str, origin=None) -> None:
    shown = f"{key} (from {origin})" if origin else key
    raise ConfigError(
        f"{where}: {shown} = {value!r} {problem}; valid: {valid}. {todo}".replace(" .", ".")
    )


def _check_value(where, key, f: Field, value, origin=None):
    unit = "dimensionless" if f.unit == "-" else f"unit {f.unit}"
    todo = f"Fix {key} ({f.doc}, {unit}) or remove it to use the default."
    if f.false_is_none and value is False:
        return None
    if f.kind == "bool":
        if not isinstance(value, bool):
            _fail(where, key, value, "is not a boolean", f.valid(), todo, origin)
        return value
    if f.kind in ("str", "path"):
        if not isinstance(value, str) or not value.strip():
            _fail(where, key, value, "is not a non-empty string", f.valid(), todo, origin)
        if f.choices is not None and value not in f.choices:
            _fail(where, key, value, "is not a valid option" + did_you_mean(value, f.choices),
                  f.valid(), todo, origin)  # fmt: skip
        return value
    if f.kind == "int":
        if isinstance(value, bool) or not isinstance(value, int):
            _fail(where, key, value, "is not an integer", f.valid(), todo, origin)
    elif isinstance(value, bool) or not isinstance(value, (int, float)):
        _fail(where, key, value, "is not a number", f.valid(), todo, origin)
    x = float(value)
    if not math.isfinite(x):
        _fail(where, key, value, "is not finite", f.valid(), todo, origin)
    if not f.contains(x):
        extra = ""
        if key == "subject.height" and x > 3.0:
            extra = " (give the height in metres, not centimetres)"
        if key == "subject.mass" and x > 200.0:
            extra = " (give the mass in kilograms)"
        _fail(where, key, value, f"is out of range{extra}", f.valid(), todo, origin)
    return int(value) if f.kind == "int" else x


def _validate(where, prefix, schema, data, origins):
    """Check a table against its schema; return the plain validated dict."""
    if not isinstance(data, Mapping):
        _fail(
            where,
            prefix,
            data,
            "is not a table",
            "a TOML table [" + prefix + "]",
            f"Write it as a [{prefix}] section with keys {', '.join(schema)}.",
        )
    out = {}
    for key, value in data.items():
        dotted = f"{prefix}.{key}" if prefix else key
        if key not in schema:
            valid = ", ".join(schema)
            _fail(
                where,
                dotted,
                value,
                "is an unknown key" + did_you_mean(key, schema),
                valid,
                f"Remove or rename it (spelling? see {_EXAMPLE}).",
                origins.get(dotted),
            )
        spec = schema[key]
        if isinstance(spec, dict):
            out[key] = _validate(where, dotted, spec, value, origins)
        else:
            out[key] = _check_value(where, dotted, spec, value, origins.get(dotted))
    return out


def _resolve_pattern(where, value, base_dir, origin):
    if value.strip().lower() in BUILTIN_PATTERNS:
        return value.strip().lower()
    path = Path(os.path.expanduser(value))
    if not path.is_absolute():
        path = (Path(base_dir) if base_dir is not None else Path.cwd()) / path
    if not path.is_file():
        _fail(
            where,
            "run.pattern",
            value,
            f"is neither a built-in pattern nor an existing file (looked at {str(path)!r})",
            f"{', '.join(BUILTIN_PATTERNS)} or a CSV path relative to the configuration file",
            "Fix the path or use a built-in name.",
            origin,
        )
    return str(path)


def _merge(base: Mapping, extra: Mapping) -> dict:
    out = dict(base)
    for key, value in extra.items():
        if isinstance(value, Mapping) and isinstance(out.get(key), Mapping):
            out[key] = _merge(out[key], value)
        else:
            out[key] = value
    return out


@dataclass(frozen=True)
class RunConfig:
    """A validated configuration: a subject and the keyword arguments of :func:`~topp_human.solve`.

    Attributes
    ----------
    subject : Subject
        The person (body size, strength groups and scale factors, toe limits, foot).
    solve_options : mapping of str to object
        Keyword arguments of :func:`topp_human.solve` (only the keys given, so that the solver's
        defaults apply to the others). ``pattern`` is a built-in name or an absolute path.
    source : pathlib.Path or None
        The TOML file it came from (None when built from a dict).
    data : mapping
        The validated configuration as nested plain dicts (the inputs, for records and JSON).
    """

    subject: object
    solve_options: Mapping = field(default_factory=lambda: MappingProxyType({}))
    source: Path | None = None
    data: Mapping = field(default_factory=lambda: MappingProxyType({}), repr=False)

    def solve(self, **overrides):
        """Solve the minimum-time step of this configuration.

        Parameters
        ----------
        **overrides
            Keyword arguments of :func:`topp_human.solve` that replace the configured ones.

        Returns
        -------
        Result
        """
        return api.solve(self.subject, **{**self.solve_options, **overrides})  # at call time

    def step_path(self):
        """The prescribed step path of this configuration (:func:`topp_human.step_path`)."""
        return step_path(
            self.subject.intact(),  # the path depends on the segment lengths only
            self.solve_options.get("pattern"),
            self.solve_options.get("step_length"),
            rear_toe=self.solve_options.get("rear_toe", "rolling"),
            **path_fit_arguments(self.solve_options.get("path_fit", "dynamic")),
        )

    def as_dict(self) -> dict:
        """The validated configuration as nested plain dicts (JSON- and TOML-friendly)."""

        def plain(m):
            return {k: plain(v) if isinstance(v, Mapping) else v for k, v in m.items()}

        return plain(self.data)


def config_from_dict(
    data: Mapping | None = None,
    *,
    base_dir: str | os.PathLike | None = None,
    source: str | os.PathLike | None = None,
    overrides: Mapping | None = None,
    origins: Mapping[str, str] | None = None,
) -> RunConfig:
    """Validate a configuration given as nested mappings (the parsed TOML).

    Parameters
    ----------
    data : mapping, optional
        ``{"subject": {...}, "run": {...}}`` as described in the module docstring.
    base_dir : path-like, optional
        Folder against which a relative ``run.pattern`` path is resolved (default: the current
        directory).
    source : path-like, optional
        Name of the file the data came from, used in error messages.
    overrides : mapping, optional
        Same layout as ``data``; merged over it before validation (command-line options).
    origins : mapping of str to str, optional
        Dotted key -> where its value came from (e.g. ``{"run.friction": "--friction"}``), named
        in error messages.

    Returns
    -------
    RunConfig

    Raises
    ------
    ConfigError
        On an unknown key, a wrong type or an out-of-range value (the message names the dotted
        key, the value, the valid values and what to do).
    """
    where = str(source) if source is not None else "configuration"
    raw = _merge(data or {}, overrides or {})
    origins = dict(origins or {})
    tables = None
    if isinstance(raw.get("subject"), Mapping) and "prosthesis" in raw["subject"]:
        raw["subject"] = dict(raw["subject"])
        tables = raw["subject"].pop("prosthesis")
    families = None
    if isinstance(raw.get("run"), Mapping) and "constraints" in raw["run"]:
        raw["run"] = dict(raw["run"])
        families = raw["run"].pop("constraints")
    clean = _validate(where, "", SCHEMA, raw, origins)
    sub = dict(clean.get("subject", {}))
    run = dict(clean.get("run", {}))
    if "preset" in run:  # the preset's choices where the file does not set them
        choices = preset_choices(run["preset"])
        for key, value in choices["subject"].items():
            sub.setdefault(key, value)
        for key, value in choices["solve"].items():
            run.setdefault(key, value)

    if "pattern" in run:
        run["pattern"] = _resolve_pattern(
            where, run["pattern"], base_dir, origins.get("run.pattern")
        )
    if "solver" in run and run["solver"] != "auto":
        names = available_backends()
        if run["solver"] not in names:
            _fail(
                where,
                "run.solver",
                run["solver"],
                "is not an installed stage LP back end",
                "'auto', " + ", ".join(repr(n) for n in names),
                "Choose one of these, or install the back end (pip install qpsolvers[NAME]).",
                origins.get("run.solver"),
            )

    strength = dict(sub.get("strength", {}))
    uniform = strength.pop("uniform", 1.0)
    scale = None
    if strength or uniform != 1.0:
        scale = {key: uniform * strength.get(key, 1.0) for key in STRENGTH_KEYS}

    def build(section, fn, *args, **kwargs):
        try:
            return fn(*args, **kwargs)
        except ConfigError as exc:
            raise ConfigError(f"{where}: {section}: {exc} Fix the [{section}] table.") from exc

    foot = build("subject.foot", FootGeometry, **sub.get("foot", {})) if "foot" in sub else None
    toe = build("subject.toe", ToeLimits, **sub.get("toe", {})) if "toe" in sub else None
    keys = ("mass", "height", "sex", "age_group", "strength_calibration", "eccentric", "body")
    body = {k: sub[k] for k in keys if k in sub}
    prostheses = []
    if tables is not None:
        if isinstance(tables, Mapping):
            tables = [tables]
        if not isinstance(tables, (list, tuple)):
            _fail(where, "subject.prosthesis", tables, "is not a table or an array of tables",
                  "[[subject.prosthesis]] tables", "Write one table per prosthetic side.",
                  origins.get("subject.prosthesis"))  # fmt: skip
        mass = float(sub.get("mass", 70.0))
        sub = {**sub, "prosthesis": []}
        for i, table in enumerate(tables):
            device, valid = prosthesis_from_mapping(
                where, f"subject.prosthesis[{i}]", table, mass, origins.get("subject.prosthesis")
            )
            prostheses.append(device)
            sub["prosthesis"].append(valid)
    subject = build("subject", Subject, **body, strength_scale=scale, foot=foot, toe_limits=toe,
                    prosthesis=prostheses or None)  # fmt: skip
    if families is not None:  # added to the default families
        added, run["constraints"] = constraints_from_mapping(
            where, families, float(sub.get("mass", 70.0)), origins.get("run.constraints")
        )
        options = {k: v for k, v in run.items() if k not in ("preset", "constraints")}
        options["constraints"] = (default_constraints, *added)
    else:
        options = {k: v for k, v in run.items() if k != "preset"}
    return RunConfig(
        subject=subject,
        # the preset is resolved above: solve() gets its choices, not its name
        solve_options=MappingProxyType(options),
        source=None if source is None else Path(source),
        data=MappingProxyType({"subject": sub, "run": run}),
    )


def load_config(
    path: str | os.PathLike,
    *,
    overrides: Mapping | None = None,
    origins: Mapping[str, str] | None = None,
) -> RunConfig:
    """Read and validate a TOML configuration file.

    Parameters
    ----------
    path : path-like
        The TOML file (schema in the module docstring; example: ``examples/subject.toml``).
    overrides, origins : mapping, optional
        See :func:`config_from_dict` (values that replace the file's, and where they came from).

    Returns
    -------
    RunConfig

    Raises
    ------
    ConfigError
        The file is missing or unreadable, is not valid TOML, or has an unknown key or a bad
        value (the message names the dotted key).
    """
    path = Path(os.path.expanduser(os.fspath(path)))
    if not path.is_file():
        raise ConfigError(
            f"configuration file {str(path)!r} does not exist (looked at "
            f"{str(path.absolute())!r}); give the path of a TOML file (see {_EXAMPLE})."
        )
    try:
        with path.open("rb") as fh:
            data = tomllib.load(fh)
    except tomllib.TOMLDecodeError as exc:
        raise ConfigError(
            f"{path}: not valid TOML: {exc}. Fix the syntax (see {_EXAMPLE})."
        ) from exc
    except (OSError, UnicodeDecodeError) as exc:
        raise ConfigError(f"{path}: cannot be read: {exc}.") from exc
    logger.info("configuration read from %s", path)
    try:
        return config_from_dict(
            data,
            base_dir=path.parent,
            source=path,
            overrides=overrides,
            origins=origins,
        )
    except ConfigError:
        raise
    except ToppHumanError as exc:  # pragma: no cover - defensive
        raise ConfigError(f"{path}: {exc}") from exc
