"""The ``topp-human`` command line (also ``python -m topp_human``).

Subcommands:

``topp-human solve [CONFIG]``
    Solve the minimum-time step of the subject and run of a TOML file (default subject and
    run without one), print its speed, step time and most saturated constraints; with
    ``--plots`` draw the figures and with ``--export csv,json,mot`` write the result files
    into ``--out DIR``.
``topp-human path [CONFIG]``
    Show the prescribed step path: phases, step length, hip height and joint ranges.
``topp-human study NAME [CONFIG]``
    Run a study of :mod:`topp_human.studies` (``ablation``, ``strength``, ``friction``,
    ``step_length``, ``groups``), print its table and write it as CSV into ``--out DIR``.
    ``topp-human study population --group male,18-25 --n 200 --out runs.parquet`` draws people
    from Anderson's Table 3 and solves them on Dask (``--scheduler tcp://host:8786`` for an
    existing cluster), appending every solve to the Parquet file and resuming from it.
``topp-human replay [CONFIG]``
    Play the step path at a time law (by default the trial's own: the gait phase uniform in
    time) and print what the motion needs against the constraints, the trial's force plate and
    Winter 1991's moments (:func:`topp_human.replay`); ``--plots`` draws them.
``topp-human sensitivity [CONFIG]``
    Solve, then print the ranked sensitivities of the speed to every capacity (d speed / d ln
    factor, from the optimal multipliers: :func:`topp_human.sensitivity`).
``topp-human fastest [CONFIG] [--step-lengths a,b,...]``
    Search the step length for the fastest step (:func:`topp_human.fastest`) and print the
    speed against step length; ``--plots`` draws it. Exits with 3 if no step length has a step.

Without a subcommand, ``topp-human [options]`` is ``topp-human solve [options]``, except that
when no step exists it prints the explanation and the step path and exits with 0 (``solve``
exits with 3).

Exit codes: 0 success; 1 unexpected error; 2 bad input or configuration (ConfigError,
PatternError, PathError, bad command line); 3 no step exists (InfeasibleError); 4 the solver or
an iteration failed (ConvergenceError, SolverError, VerificationError).
"""

from __future__ import annotations

import argparse
import logging
import math
import os
import sys
import textwrap
import traceback
from pathlib import Path

import numpy as np

from . import export, plots, studies
from .config import SCHEMA, config_from_dict, did_you_mean, load_config, tomllib
from .constraints import family_kinds
from .constraints.prosthesis import PROSTHESIS_SIDES
from .dynamics.conventions import COORDINATES
from .errors import (
    ConfigError,
    ConvergenceError,
    InfeasibleError,
    PathError,
    PatternError,
    SolverError,
    ToppHumanError,
    VerificationError,
)
from .export import CONVENTIONS, write_json, write_table
from .fastest import DEFAULT_XTOL, fastest
from .glossary import label
from .paper import comparison_rows
from .pattern.io import BUILTIN_PATTERNS
from .plots import FIGURE_FORMATS, X_AXES
from .replay import replay
from .schema import NO_DEFAULT
from .sensitivities import sensitivity
from .solver.options import SolveOptions
from .solver.problem import constraint_families
from .studies.monte_carlo import PopulationTable, dask_client, run
from .subject.strength import AGE_GROUPS, SEXES
from .version import __version__

__all__ = [
    "main",
    "build_parser",
    "EXIT_OK",
    "EXIT_UNEXPECTED",
    "EXIT_INPUT",
    "EXIT_INFEASIBLE",
    "EXIT_SOLVER",
    "DEFAULT_OUT",
]

EXIT_OK = 0
EXIT_UNEXPECTED = 1
EXIT_INPUT = 2
EXIT_INFEASIBLE = 3
EXIT_SOLVER = 4

#: Default output folder of ``--out`` (relative to the current directory). Files are written
#: only with ``--plots``, ``--export`` or by ``study``.
DEFAULT_OUT = "topp-human-out"

COMMANDS = ("solve", "path", "study", "sensitivity", "replay", "fastest")
EXPORT_FORMATS = ("csv", "json", "mot")

EPILOG = f"""\
exit codes:
  0  success
  1  unexpected error (a bug: please report it with the traceback)
  2  bad input: configuration file, option value, gait pattern or unreachable step length
     (the message names the key and the valid values)
  3  no step exists for this subject and run (the message names the phase, the path
     position s and the binding constraints; try a shorter --step-length, a larger
     --strength-scale or a higher --friction)
  4  the solver or an iteration failed (convergence, LP back end, self-check); try another
     --solver, --engine or a finer --n-grid

Without a subcommand, `topp-human [options]` runs `solve`; if no step exists it prints why,
shows the step path and exits with 0 (an explicit `topp-human solve` exits with 3).
Output files go to --out DIR (default ./{DEFAULT_OUT}/): figures in DIR/figures/, CSV tables in
DIR/csv/, DIR/result.json, DIR/stride.mot, study tables in DIR/study_NAME.csv.

examples:
  topp-human                                   the default subject (young male, 70 kg, 1.70 m)
  topp-human solve --step-length 0.55 --plots --export csv,json,mot
  topp-human solve examples/subject.toml --friction 0.5
  topp-human path --step-length 0.6
  topp-human study strength --jobs 2
  topp-human study population --group male,18-25 --n 200 --out runs.parquet
  topp-human sensitivity --step-length 0.6
  topp-human replay --plots                    the path at the trial's own timing
  topp-human solve --prosthesis powered:r:plantarflexion=150,dorsiflexion=60 --step-length 0.6
  topp-human study prosthesis --step-length 0.6 --n-grid 60
  topp-human fastest --step-lengths 0.5,0.6,0.7 --plots   the fastest step over step lengths
"""


def _wrap(text: str) -> str:
    return textwrap.fill(text, 92)


def _export_list(text: str) -> tuple[str, ...]:
    items = tuple(dict.fromkeys(x.strip().lower() for x in text.split(",") if x.strip()))
    bad = [x for x in items if x not in EXPORT_FORMATS]
    if bad or not items:
        raise argparse.ArgumentTypeError(
            f"unknown export format(s) {', '.join(bad) or repr(text)}; valid: "
            f"{', '.join(EXPORT_FORMATS)} (comma-separated, e.g. csv,json,mot)"
        )
    return items


def _figure_formats(text: str) -> tuple[str, ...]:
    items = tuple(dict.fromkeys(x.strip().lower() for x in text.split(",") if x.strip()))
    bad = [x for x in items if x not in FIGURE_FORMATS]
    if bad or not items:
        raise argparse.ArgumentTypeError(
            f"unknown figure format(s) {', '.join(bad) or repr(text)}; valid: "
            f"{', '.join(FIGURE_FORMATS)} (comma-separated, e.g. png,svg)"
        )
    return items


def _dpi(text: str) -> int:
    try:
        value = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"{text!r} is not an integer [dots per inch]") from None
    if not 10 <= value <= 1200:
        raise argparse.ArgumentTypeError(f"--dpi {value} is outside [10, 1200] dots per inch")
    return value


def _positive_int(text: str) -> int:
    try:
        value = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"{text!r} is not an integer") from None
    if value < 1:
        raise argparse.ArgumentTypeError(f"{value} must be >= 1")
    return value


def _grid_tolerance(text: str):
    """A relative grid tolerance, or ``off`` (False: the TOML key's "no estimate")."""
    if text.strip().lower() in ("off", "none", "false"):
        return False
    try:
        return float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(
            f"{text!r} is neither a number (a relative error, e.g. 1e-3) nor off"
        ) from None


def _length_list(text: str) -> tuple[float, ...]:
    """``a,b,...`` as step lengths [m] (checked further by :func:`topp_human.fastest`)."""
    try:
        return tuple(float(x) for x in text.split(",") if x.strip())
    except ValueError:
        raise argparse.ArgumentTypeError(
            f"{text!r} is not a comma-separated list of step lengths [m], e.g. 0.5,0.6,0.7"
        ) from None


def _study_param(text: str) -> tuple[str, object]:
    key, sep, value = text.partition("=")
    key = key.strip()
    if not sep or not key.isidentifier():
        raise argparse.ArgumentTypeError(f"{text!r} is not KEY=VALUE (e.g. factor=1.5)")
    try:
        parsed = tomllib.loads(f"v = {value.strip()}")["v"]
    except tomllib.TOMLDecodeError:
        parsed = value.strip()  # a bare word: a string
    return key, parsed


def _key_values(item_text: str, text: str, table: dict) -> dict:
    """``KEY=VALUE,...`` (TOML values) into ``table``."""
    for item in filter(None, (x.strip() for x in item_text.split(","))):
        key, sep, value = item.partition("=")
        if not sep or not key.strip().isidentifier():
            raise argparse.ArgumentTypeError(
                f"{item!r} in {text!r} is not KEY=VALUE (e.g. stiffness=315, damping=2)"
            )
        try:
            table[key.strip()] = tomllib.loads(f"v = {value.strip()}")["v"]
        except tomllib.TOMLDecodeError:
            raise argparse.ArgumentTypeError(
                f"{item!r} in {text!r}: {value.strip()!r} is not a number"
            ) from None
    return table


def _prosthesis_spec(text: str) -> dict:
    """``KIND:SIDE[:KEY=VALUE,...]`` as a ``[[subject.prosthesis]]`` table (a dict); KIND a
    registered device (:func:`~topp_human.constraints.family_kinds`)."""

    kinds = family_kinds("prosthesis")
    kind, _, rest = text.partition(":")
    side, _, params = rest.partition(":")
    kind, side = kind.strip().lower(), side.strip().lower()
    if kind not in kinds or side not in PROSTHESIS_SIDES:
        raise argparse.ArgumentTypeError(
            f"{text!r} is not KIND:SIDE[:KEY=VALUE,...] with KIND {' or '.join(kinds)} and SIDE "
            f"{' or '.join(PROSTHESIS_SIDES)}, e.g. passive:r:stiffness=315 or "
            "powered:r:plantarflexion=120,dorsiflexion=40"
        )
    return _key_values(params, text, {"type": kind, "side": side})


def _constraint_spec(text: str) -> tuple[str, dict]:
    """``NAME[:KEY=VALUE,...]`` as a ``[run.constraints.NAME]`` table: ``(NAME, table)``."""
    kinds = family_kinds("constraints")
    name, _, params = text.partition(":")
    name = name.strip()
    if name not in kinds:
        raise argparse.ArgumentTypeError(
            f"{text!r}: {name!r} is not a registered constraint family"
            + did_you_mean(name, kinds)
            + f"; valid: {', '.join(kinds) or 'none registered'} (NAME[:KEY=VALUE,...])"
        )
    return name, _key_values(params, text, {})


def _field_help(f) -> str:
    """A flag's help from its Field: the text, the unit, the valid values and the default
    (unless the text says them)."""
    text = f.help or f.doc
    if f.choices is not None and not f.help:
        text += ": " + " or ".join(map(str, f.choices))
    valid = ""
    if f.lo is not None or f.hi is not None:
        valid = ", " + f.interval().replace(", ", "..") + (" or off" if f.false_is_none else "")
    unit = f" [{f.unit}]" if f.kind in ("float", "int") else ""
    shown = ""
    if f.default not in (None, NO_DEFAULT) and "default" not in text:
        shown = f" ({f.default:g})" if isinstance(f.default, (int, float)) else f" ({f.default})"
    return f"{text}{unit}{valid}{shown}"


_TYPES = {"float": float, "int": int}


def _add_fields(g, fields: dict) -> None:
    """One flag per Field with ``flag`` set (``--name-with-dashes``)."""
    for name, f in fields.items():
        if not getattr(f, "flag", False):
            continue
        kind = _grid_tolerance if f.false_is_none else _TYPES.get(f.kind)
        g.add_argument("--" + name.replace("_", "-"), dest=name, type=kind,
                       metavar=f.metavar or None, help=_field_help(f))  # fmt: skip


def _family_help(section: str) -> str:
    """The registered families of ``section`` and their parameters, for a flag's help."""
    out = []
    for name, kind in family_kinds(section).items():
        keys = ",".join(f"{k}={f.unit}" for k, f in kind.schema.items() if k != "side")
        out.append(f"{name}{':SIDE' if section == 'prosthesis' else ''}[:{keys}]")
    return "; ".join(out)


#: The command-line options that set a key of the configuration, by their ``argparse`` name:
#: the subject's and the run's flagged fields (:data:`~topp_human.config.SCHEMA`, from
#: :data:`~topp_human.solver.options.OPTIONS`) and the flags written by hand below.
_OVERRIDES = {
    **{name: f"subject.{name}" for name, f in SCHEMA["subject"].items()
       if getattr(f, "flag", False)},
    "strength_scale": "subject.strength.uniform",
    "prosthesis": "subject.prosthesis",
    "preset": "run.preset",
    **{name: f"run.{name}" for name, f in SCHEMA["run"].items() if getattr(f, "flag", False)},
    "stride": "run.stride",
    "constraint": "run.constraints",
}  # fmt: skip


def _add_config_options(p: argparse.ArgumentParser) -> None:
    p.add_argument(
        "config",
        nargs="?",
        metavar="CONFIG",
        help="TOML file with [subject] and [run] tables (schema: examples/subject.toml); "
        "default: the default subject and run. Options below override the file.",
    )
    g = p.add_argument_group("subject (override the [subject] table)")
    _add_fields(g, SCHEMA["subject"])
    g.add_argument(
        "--strength-scale",
        type=float,
        metavar="FACTOR",
        help=_field_help(SCHEMA["subject"]["strength"]["uniform"]),
    )
    g.add_argument(
        "--prosthesis",
        action="append",
        type=_prosthesis_spec,
        metavar="KIND:SIDE[:KEY=VALUE,...]",
        help="a prosthetic ankle (repeat for both sides; replaces the file's "
        f"[[subject.prosthesis]]): {_family_help('prosthesis')}. Side r is the step's stance "
        "leg",
    )
    g = p.add_argument_group("run (override the [run] table)")
    g.add_argument(
        "--preset",
        metavar="NAME",
        help="paper: every choice of the reference paper (flat rear toe, Anderson's means "
        "with their eccentric form, Table 1's body, the kinematic path fit, 0.70 m); keys "
        "given in the file or on the command line win",
    )
    _add_fields(g, SCHEMA["run"])
    g.add_argument(
        "--stride",
        action=argparse.BooleanOptionalAction,
        default=None,
        help="solve a stride of two steps (the step and its mirror) instead of one step "
        "(default: a stride exactly when the subject has a prosthesis)",
    )
    g.add_argument(
        "--free-ends",
        action="store_true",
        default=None,
        help="do not impose the periodic step ṡ(0) = ṡ(1) (fastest single step)",
    )
    g.add_argument(
        "--constraint",
        action="append",
        type=_constraint_spec,
        metavar="NAME[:KEY=VALUE,...]",
        help="add a registered constraint family to the default ones (repeatable; merged over "
        "the file's [run.constraints.NAME] tables): "
        + (_family_help("constraints") or "none registered"),
    )
    p.add_argument("-v", "--verbose", action="store_true", help="log progress to stderr")


def _add_output_options(p, *, plots=True, formats=EXPORT_FORMATS, report=False) -> None:
    g = p.add_argument_group("output")
    g.add_argument(
        "--out",
        type=Path,
        metavar="DIR",
        default=Path(DEFAULT_OUT),
        help=f"folder for the files written (default ./{DEFAULT_OUT}/, created when needed)",
    )
    if plots:
        g.add_argument(
            "--plots",
            action="store_true",
            help="draw the figures (phase plane, torques, ZMP, saturation, ...) as image files "
            "into DIR/figures/ (needs matplotlib: pip install 'topp-human[plot]')",
        )

        g.add_argument(
            "--format",
            type=_figure_formats,
            metavar="FORMATS",
            default=("png",),
            help="with --plots: figure file formats, comma-separated: png, svg, pdf (png)",
        )
        g.add_argument(
            "--dpi",
            type=_dpi,
            metavar="DPI",
            default=100,
            help="with --plots: resolution of the PNG figures [dots per inch], 10..1200 (100)",
        )
        g.add_argument(
            "--x-axis",
            choices=X_AXES,
            default="s",
            help="with --plots: the x axis of the figures over the step: s (path parameter), "
            "percent (%% of the step's duration) or time [s] (s)",
        )
    if report:
        g.add_argument(
            "--report",
            type=Path,
            metavar="FILE",
            help="write one self-contained HTML page (summary, the paper's table, fidelity, "
            "replay, saturation, sensitivities, every figure as SVG, inputs and versions) to "
            "FILE, e.g. report.html (needs matplotlib: pip install 'topp-human[plot]')",
        )
    if formats:
        g.add_argument(
            "--export",
            type=_export_list,
            metavar="FORMATS",
            default=(),
            help="comma-separated: "
            + ", ".join(
                {
                    "csv": "csv (tidy tables with units in DIR/csv/)",
                    "json": "json (DIR/result.json: arrays, inputs, package versions)",
                    "mot": "mot (DIR/stride.mot: OpenSim motion of the step and its mirror, "
                    "joint angles [deg] vs time [s])",
                }[f]
                for f in formats
            ),
        )


def build_parser() -> argparse.ArgumentParser:
    """The argument parser of ``topp-human`` (subcommands ``solve``, ``path``, ``study``)."""
    fmt = argparse.RawDescriptionHelpFormatter
    parser = argparse.ArgumentParser(
        prog="topp-human",
        description=_wrap(
            "Minimum-time walking of a nine-link planar human: how fast can this "
            "person walk, and which joint or balance condition stops them? Units are SI (kg, m, "
            "s, rad, N, N*m) unless stated."
        ),
        epilog=EPILOG,
        formatter_class=fmt,
    )
    parser.add_argument("--version", action="version", version=f"topp-human {__version__}")
    sub = parser.add_subparsers(dest="command", metavar="COMMAND")

    p = sub.add_parser(
        "solve",
        help="solve the minimum-time step (default when no command is given)",
        description=_wrap(
            "Solve the minimum-time step of a subject along the normal pattern of "
            "motion and print the speed [m/s, km/h], the step time [s] and the most saturated "
            "constraints of each phase."
        ),
        epilog=EPILOG,
        formatter_class=fmt,
    )
    _add_config_options(p)
    _add_output_options(p, report=True)
    p.add_argument("--solve", action="store_true", help=argparse.SUPPRESS)  # old flag

    p = sub.add_parser(
        "path",
        help="show the prescribed step path (phases, step length, joint ranges)",
        description=_wrap(
            "Build the prescribed step path and print its phases (s_c1, s_c2), step "
            "length [m], hip height [m] and joint ranges [deg]. With --export csv/json write the "
            "path q(s) and joint angles on 201 points of s."
        ),
        epilog=EPILOG,
        formatter_class=fmt,
    )
    _add_config_options(p)
    _add_output_options(p, plots=False, formats=("csv", "json"))

    p = sub.add_parser(
        "study",
        help="run a study (ablation, strength, friction, step_length, groups, prosthesis, "
        "population)",
        description=_wrap(
            "Run one of the studies of topp_human.studies on the subject and run of "
            "CONFIG, print its table (with units) and write it as DIR/study_NAME.csv."
        ),
        epilog=EPILOG,
        formatter_class=fmt,
    )
    p.add_argument(
        "name",
        metavar="NAME",
        help="ablation, strength, friction, step_length, groups, prosthesis or population",
    )
    _add_config_options(p)
    _add_output_options(p, plots=False, formats=())
    p.add_argument(
        "--jobs",
        type=_positive_int,
        metavar="N",
        help="parallel processes [-] (default: the study's choice, about the CPU count)",
    )
    p.add_argument(
        "--param",
        action="append",
        default=[],
        type=_study_param,
        metavar="KEY=VALUE",
        help="an argument of the study function, VALUE in TOML syntax (repeatable), e.g. "
        "--param factor=1.5 (strength), --param 'values=[0.5, 0.55, 0.6]' (step_length [m]), "
        "--param 'joints=[\"ankle\"]'",
    )
    p.add_argument("--no-progress", action="store_true", help="no progress bar")
    g = p.add_argument_group("population (study population only)")
    g.add_argument(
        "--group",
        action="append",
        default=[],
        metavar="SEX,AGE",
        help="a group [sex,age], e.g. male,18-25 (repeatable; 'all' for the six; default "
        "male,18-25)",
    )
    g.add_argument(
        "--n", type=_positive_int, default=100, metavar="N", help="people per group [-] (100)"
    )
    g.add_argument("--seed", type=int, default=0, metavar="SEED", help="random seed [-] (0)")
    g.add_argument(
        "--plots",
        action="store_true",
        help="draw the speed per group and what limits its people into "
        "DIR/figures/population.png (DIR: --out, or the Parquet file's folder; needs "
        "matplotlib)",
    )
    g.add_argument(
        "--scheduler",
        metavar="ADDRESS",
        help="an existing Dask scheduler [address], e.g. tcp://host:8786 (default: a "
        "LocalCluster with one worker per core; --jobs sets its workers)",
    )

    p = sub.add_parser(
        "sensitivity",
        help="rank the capacities by the speed they would add (from one solve's multipliers)",
        description=_wrap(
            "Solve the step of CONFIG, then print d(speed)/d(ln capacity) [m/s] for the six "
            "strength scales, the toe flexors and extensors and friction, ranked, with the "
            "gain of +10 %, per N*m, per leg and per phase (topp_human.sensitivity)."
        ),
        epilog=EPILOG,
        formatter_class=fmt,
    )
    _add_config_options(p)

    p = sub.add_parser(
        "replay",
        help="play the step path at a time law: ground reactions, CoP, torques and margins "
        "against the trial and Winter 1991",
        description=_wrap(
            "Play the step path of CONFIG at a time law (default: the trial's own, the gait "
            "phase uniform in time over the pattern's cycle) and print whether every "
            "constraint holds along it (the worst row per phase), the ground reaction's error "
            "against the trial's force plate [BW], how far the CoP leaves the support [m] and "
            "the stance leg's moments against Winter 1991 [N*m/kg] (topp_human.replay)."
        ),
        epilog=EPILOG,
        formatter_class=fmt,
    )
    _add_config_options(p)
    _add_output_options(p, formats=())
    g = p.add_argument_group("time law")
    g.add_argument(
        "--time-law",
        default="recorded",
        metavar="LAW",
        help="recorded (default: the trial's timing, gait phase uniform in time) or solution "
        "(solve first and replay the optimum on its grid)",
    )
    g.add_argument(
        "--time-scale",
        type=float,
        default=1.0,
        metavar="K",
        help="slow the law uniformly by this factor [-], > 0 (1; 2 is half as fast)",
    )
    g.add_argument(
        "--n",
        type=_positive_int,
        default=None,
        metavar="N",
        help="points of the recorded law, uniform in time over the step [-], 3..100000 (201)",
    )
    g.add_argument(
        "--split",
        default="least_violation",
        metavar="SPLIT",
        help="double support's force split: least_violation (default: the split that violates "
        "the limits least) or trial (the trial's right-foot force, for moments to compare)",
    )

    p = sub.add_parser(
        "fastest",
        help="the fastest step over step lengths: speed against step length",
        description=_wrap(
            "Search the step length D_s for the fastest step of CONFIG's subject "
            "(topp_human.fastest): a coarse sweep, then a golden-section refinement around "
            "the best step length; print the speed [m/s, km/h] and step time [s] at every step "
            "length tried, with the reason where there is no step. Exits with 3 if none has one."
        ),
        epilog=EPILOG,
        formatter_class=fmt,
    )
    _add_config_options(p)
    _add_output_options(p, formats=())
    g = p.add_argument_group("step lengths")
    g.add_argument(
        "--step-lengths",
        type=_length_list,
        metavar="A,B,...",
        help="the coarse sweep's step lengths [m], at least two, comma-separated (default: "
        "0.6, 0.7, ..., 1.3 x the pattern's own step length)",
    )
    g.add_argument(
        "--xtol",
        type=float,
        default=None,
        metavar="M",
        help="width of the refinement's final bracket [m], > 0 (0.005)",
    )
    parser.epilog = _options_by_command(sub) + "\n" + EPILOG
    return parser


def _options_by_command(sub) -> str:
    """The top-level help's list of every subcommand's options (their help texts and units:
    ``topp-human COMMAND --help``, and docs/cli.md)."""
    lines = ["options of each command (units, defaults and valid values: topp-human COMMAND",
             "--help; all of them in docs/cli.md):"]  # fmt: skip
    for name, p in sub.choices.items():
        flags = []
        for action in p._actions:
            if action.help == argparse.SUPPRESS or isinstance(action, argparse._HelpAction):
                continue
            if isinstance(action, argparse.BooleanOptionalAction):
                flags.append(action.option_strings[0].replace("--", "--[no-]", 1))
            elif action.option_strings:
                flags.append(max(action.option_strings, key=len))
            else:
                flags.append(action.metavar or action.dest)
        body = textwrap.fill(" ".join(flags), 92, initial_indent="    ",
                             subsequent_indent="    ", break_on_hyphens=False)  # fmt: skip
        lines += [f"  {name}:", body]
    return "\n".join(lines) + "\n"


# ---------------------------------------------------------------------------------------------
# configuration from the arguments
# ---------------------------------------------------------------------------------------------


def _config(args):
    """The RunConfig of the CONFIG file (or the defaults) with the command-line overrides."""

    overrides: dict = {}
    origins: dict = {}
    for attr, dotted in _OVERRIDES.items():
        value = getattr(args, attr, None)
        if value is None:
            continue
        if attr == "constraint":  # (name, table) pairs: a table of tables
            value = dict(value)
        node = overrides
        *parents, leaf = dotted.split(".")
        for key in parents:
            node = node.setdefault(key, {})
        node[leaf] = value
        origins[dotted] = "--" + attr.replace("_", "-")
    if getattr(args, "free_ends", None):
        overrides.setdefault("run", {})["periodic"] = False
        origins["run.periodic"] = "--free-ends"
    if "pattern" in overrides.get("run", {}):
        # a pattern file on the command line is relative to the current directory

        value = overrides["run"]["pattern"]
        if value.strip().lower() not in BUILTIN_PATTERNS:
            overrides["run"]["pattern"] = str(Path(value).absolute())
    if args.config:
        return load_config(args.config, overrides=overrides, origins=origins)
    return config_from_dict({}, source="command line", overrides=overrides, origins=origins)


# ---------------------------------------------------------------------------------------------
# error reporting
# ---------------------------------------------------------------------------------------------


def exit_code(exc: BaseException) -> int:
    """The exit code for an exception (see the module docstring)."""
    if isinstance(exc, InfeasibleError):
        return EXIT_INFEASIBLE
    if isinstance(exc, (ConvergenceError, SolverError, VerificationError)):
        return EXIT_SOLVER
    if isinstance(exc, (ConfigError, PatternError, PathError)):
        return EXIT_INPUT
    return EXIT_UNEXPECTED


def _infeasible_text(exc: InfeasibleError) -> str:
    proven = bool(exc.proven)
    relaxation = exc.relaxation
    if proven:
        head = "no step exists for this subject and run (proven on this grid)."
    else:
        head = "no step was found for this subject and run; a step may exist (not proven)."
    lines = [head, f"  {exc}"]
    if proven:
        lines.append(f"  proven by: {relaxation} has no step")
    else:
        lower, upper = exc.lower_bound, exc.upper_bound
        lines.append(
            "  not proven: best lower bound "
            + ("none (no step found)" if lower is None else f"{3.6 * float(lower):.3f} km/h")
            + (
                ""
                if upper is None
                else f"; upper bound {3.6 * float(upper):.3f} km/h ({relaxation} relaxation)"
            )
        )
    phase, s = exc.phase, exc.s
    if phase is not None or s is not None:
        where = f"  bottleneck: phase {phase}" if phase is not None else "  bottleneck:"
        if s is not None:
            where += f", s = {float(s):.4f}"
        lines.append(where)
    binding = exc.binding
    if binding:
        lines.append("  binding constraints:")
        lines += [f"    {label(str(b))}" for b in binding]
    scale = exc.strength_scale
    if scale is not None:
        lines.append(
            f"  a step exists with every joint's active strength scaled by {float(scale):.3f} "
            "(--strength-scale)"
        )
    mu = exc.friction_required
    if mu is not None:
        lines.append(f"  friction coefficient required: {float(mu):.3f} (--friction)")
    todo = ["a shorter --step-length"]
    if any(str(b).startswith("prosthesis:") for b in (binding or ())):
        todo.insert(0, "another --prosthesis (its law or limits bind at the bottleneck)")
    # the error says when strength or friction alone was searched and cannot help
    if scale is not None or exc.strength_scale_reason is None:
        todo.append("a larger --strength-scale")
    if mu is not None or exc.friction_reason is None:
        todo.append("a higher --friction")
    todo.append("--free-ends (a single, non-repeating step)")
    lines.append("  what to do: try " + ", ".join(todo))
    return "\n".join(lines)


def _report_error(exc: BaseException) -> int:
    code = exit_code(exc)
    if isinstance(exc, InfeasibleError):
        print(f"topp-human: {_infeasible_text(exc)}", file=sys.stderr)
    elif code == EXIT_UNEXPECTED:
        traceback.print_exception(type(exc), exc, exc.__traceback__, file=sys.stderr)
        print(
            f"topp-human: unexpected error {type(exc).__name__}: {exc} (please report it with "
            "the traceback above)",
            file=sys.stderr,
        )
    else:
        print(f"topp-human: error: {type(exc).__name__}: {exc}", file=sys.stderr)
    return code


# ---------------------------------------------------------------------------------------------
# commands
# ---------------------------------------------------------------------------------------------


def _write_outputs(result, cfg, args) -> list[Path]:
    out = Path(args.out)
    files: list[Path] = []
    formats = args.export or ()
    if "csv" in formats:
        files += export.to_csv(result, out / "csv")
    if "json" in formats:
        inputs = cfg.as_dict()
        inputs["source"] = None if cfg.source is None else str(cfg.source)
        files.append(export.to_json(result, out / "result.json", inputs=inputs))
    if "mot" in formats:
        files.append(export.to_mot(result, out / "stride.mot"))
    if args.plots:
        draw = _plot_report()
        files += [
            Path(f)
            for f in draw(
                result, out / "figures", dpi=args.dpi, formats=args.format, x_axis=args.x_axis
            )
        ]
    if getattr(args, "report", None) is not None:
        files.append(result.report(args.report, config=cfg))
    return files


def _save_figure(fig, stem: Path, args) -> list[Path]:
    """``fig`` as ``stem.<format>`` in every ``--format``, at ``--dpi``."""
    stem.parent.mkdir(parents=True, exist_ok=True)
    paths = []
    for fmt in getattr(args, "format", ("png",)):
        target = stem.with_suffix(f".{fmt}")
        fig.savefig(target, dpi=getattr(args, "dpi", 100), format=fmt)
        paths.append(target)
    return paths


def _plot_report():
    """``topp_human.plots.report``, checked before solving (matplotlib, the function)."""
    try:
        import matplotlib  # noqa: F401
    except ImportError:
        raise ConfigError(
            "--plots needs matplotlib, which is not installed: pip install 'topp-human[plot]'"
        ) from None

    report = getattr(plots, "report", None)
    if report is None:
        raise ConfigError(
            "--plots needs topp_human.plots.report, which this version does not have; "
            "draw single figures with topp_human.plots from Python"
        )
    return report


def _cmd_solve(args, implicit: bool) -> int:
    cfg = _config(args)
    if args.plots or args.report is not None:
        _plot_report()
    try:
        result = cfg.solve()
    except InfeasibleError as exc:
        files = _write_no_step(exc, cfg, args)
        if files:
            print(f"no step: wrote {len(files)} file(s) about why to {Path(args.out)}/:")
            for f in files:
                print(f"  {f}")
        if implicit and not args.solve:
            print(f"topp-human: {_infeasible_text(exc)}")
            print()
            print(cfg.step_path().summary())
            print()
            print(
                "note: no step exists at these settings. Without a subcommand topp-human "
                "reports this and exits with 0; `topp-human solve` exits with 3. A step that "
                "exists: `topp-human solve --step-length 0.55`."
            )
            return EXIT_OK
        raise
    opts = cfg.solve_options
    step_length = result.average_speed * result.step_time
    print(
        f"subject: {cfg.subject.sex}, {cfg.subject.age_group}, {cfg.subject.mass:.1f} kg, "
        f"{cfg.subject.height:.2f} m; pattern {opts.get('pattern', 'winter2009')}, "
        f"step length D_s = {step_length:.4f} m"
    )
    print(result.summary())
    if implicit and not args.solve:
        print()
        print(_paper_comparison(cfg, result))
        path = cfg.step_path()
        worst = path.fidelity().worst()
        print(
            f"\nstep path: follows the pattern within {math.degrees(worst[0]):.1f} deg RMS and "
            f"{math.degrees(worst[1]):.1f} deg max at every hip, knee and ankle "
            "(`topp-human path` prints the table)"
        )
        print(_recorded_walk_line(cfg, path))
    files = _write_outputs(result, cfg, args)
    if files:
        where = Path(args.out)
        inside = all(where in Path(f).parents for f in files)
        print(f"wrote {len(files)} file(s)" + (f" to {where}/:" if inside else ":"))
        for f in files:
            print(f"  {f}")
    return EXIT_OK


def _recorded_walk_line(cfg, path) -> str:
    """One line on the recorded walk replayed on the model (``docs/dynamic-consistency.md``)."""

    rep = replay(path, subject=cfg.subject, n=101)
    m = rep.metrics()
    worst = ", ".join(f"{w.phase} {w.row}" for w in rep.per_phase.values() if w.violation > 1e-6)
    verdict = "feasible" if rep.feasible else f"not feasible ({worst})"
    return (
        f"recorded walk ({3.6 * rep.average_speed:.2f} km/h at the trial's timing, "
        "`topp-human replay`): ground reaction within "
        f"{m['grf_x_rms']:.3f} / {m['grf_z_rms']:.3f} BW RMS (horizontal / vertical) of the "
        f"trial's force plate; {verdict} (docs/dynamic-consistency.md)"
    )


def _paper_comparison(cfg, result) -> str:
    """The main job's table: this step beside the paper's reported results
    (:func:`topp_human.paper.comparison_rows`)."""
    rows = comparison_rows(result, cfg)
    width = max(len(r[0]) for r in rows)
    mid = min(60, max(len(r[1]) for r in rows))  # longer cells wrap onto continuation lines
    lines = ["the paper's experiment, side by side (docs/reproduction.md):",
             f"  {'quantity':{width}s}  {'topp_human':{mid}s}  paper"]  # fmt: skip
    for a, b, c in rows:
        parts = textwrap.wrap(b, mid) or [""]
        lines.append(f"  {a:{width}s}  {parts[0]:{mid}s}  {c}")
        lines += [f"  {'':{width}s}  {part}" for part in parts[1:]]
    return "\n".join(lines)


def _write_no_step(exc, cfg, args) -> list[Path]:
    """With --export / --plots and no step: the explanation (JSON), the prescribed path (CSV)
    and a figure of where it fails; a ``.mot`` needs a timed motion, so none is written."""

    formats = set(args.export or ())
    if not formats and not args.plots:
        return []
    out = Path(args.out)
    path = cfg.step_path()
    files: list[Path] = []
    if "json" in formats:
        inputs = cfg.as_dict()
        inputs["source"] = None if cfg.source is None else str(cfg.source)
        files.append(
            export.infeasibility_to_json(
                exc, out / "no_step.json", subject=cfg.subject, inputs=inputs, step_path=path
            )
        )
    if "csv" in formats:
        files += _write_path(path, out, ("csv",))
    if "mot" in formats:
        print("stride.mot not written: there is no step, so no motion in time")
    if args.plots:
        plt = plots._pyplot()
        fig = plots.no_step(path, exc)
        files += _save_figure(fig, out / "figures" / "no_step", args)
        plt.close(fig)
    return files


def _write_path(path, out, formats) -> list[Path]:
    """The prescribed path as ``path.csv`` / ``path.json`` in ``out`` (``formats``)."""
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    s = np.linspace(0.0, 1.0, 201)
    q = path.q(s)
    ang = path.joint_angles(s)
    units = {"x_hip": "m", "z_hip": "m"}
    columns = ["s [-]"] + [f"{c} [{units.get(c, 'rad')}]" for c in COORDINATES]
    columns += [f"angle_{j} [rad]" for j in ang] + ["gait_phase [-]"]
    data = [s] + [q[:, i] for i in range(q.shape[1])] + [np.asarray(v) for v in ang.values()]
    data.append(path.gait_phase(s))
    files = []
    if "csv" in formats:
        f = out / "path.csv"
        write_table(f, columns, data)
        files.append(f)
    if "json" in formats:
        f = out / "path.json"
        doc = {
            "step_length [m]": path.step_length,
            "conventions": CONVENTIONS,
            "contact_model": path.rear_toe,
            "phases": [{"name": n, "s_start": a, "s_end": b} for n, a, b in path.phases],
            "fidelity [rad, m]": {
                r.name: {"rms": r.rms, "max": r.max, "s_at_max": r.s_at_max}
                for r in path.fidelity().rows
            },
            "columns": dict(zip(columns, data, strict=True)),
        }
        files.append(write_json(f, doc))
    return files


def _cmd_path(args) -> int:
    cfg = _config(args)
    path = cfg.step_path()
    print(path.summary())
    print(path.fidelity().to_text())
    files = _write_path(path, args.out, args.export) if args.export else []
    if files:
        print(f"wrote {len(files)} file(s) to {Path(args.out)}/:")
        for f in files:
            print(f"  {f}")
    return EXIT_OK


def _population_groups(items) -> tuple[list, list]:
    pairs = []
    for item in items or ["male,18-25"]:
        if item.strip().lower() == "all":
            pairs += [(s, a) for s in SEXES for a in AGE_GROUPS]
            continue
        sex, sep, age = (x.strip() for x in item.partition(","))
        if not sep or sex not in SEXES or age not in AGE_GROUPS:
            raise ConfigError(
                f"--group {item!r} is not SEX,AGE with SEX in {SEXES} and AGE in {AGE_GROUPS} "
                "(e.g. --group male,18-25), or 'all'"
            )
        pairs.append((sex, age))
    return list(dict.fromkeys(pairs))


def _cmd_population(args, cfg, params) -> int:
    pairs = _population_groups(args.group)
    if args.plots:
        _plot_report()
    if not args.verbose:
        _quiet_dask()
    out = Path(args.out)
    if out.suffix != ".parquet":
        out.mkdir(parents=True, exist_ok=True)
        out = out / "study_population.parquet"
    tables = []
    client, cluster = dask_client(args.scheduler, args.jobs)  # one cluster for every group
    try:
        for sex, age in pairs:  # one group at a time: the pairs need not be a product
            tables.append(
                run(
                    sex, age, args.n, args.seed, out, client, subject=cfg.subject,
                    n_workers=args.jobs, progress=False if args.no_progress else None,
                    **dict(cfg.solve_options), **params,
                )
            )  # fmt: skip
    finally:
        client.close()
        if cluster is not None:
            cluster.close()
    records = [r for t in tables for r in t.records]
    table = PopulationTable("population", tables[0].columns, records, tables[0].settings)
    print(table.group_summary().to_text())
    print(f"wrote {out}")
    if args.plots:
        plt = plots._pyplot()
        fig = plots.population(table)
        target = out.parent / "figures" / "population.png"
        target.parent.mkdir(parents=True, exist_ok=True)
        fig.savefig(target, dpi=100)
        plt.close(fig)
        print(f"wrote {target}")
    return EXIT_OK


def _quiet_dask() -> None:
    """Dask's scheduler and nannies log every start and stop at INFO (importing distributed
    sets its logger to INFO, and main's handler prints what reaches the root): keep only its
    warnings, so that the summary is not buried (``--verbose`` shows them)."""
    try:
        import distributed  # noqa: F401 - its import sets the levels of its loggers
    except ImportError:  # the error comes from population.dask_client, with what to install
        return
    for name in ("distributed", "tornado", "bokeh"):
        logging.getLogger(name).setLevel(logging.WARNING)


def _cmd_replay(args) -> int:
    cfg = _config(args)
    if args.time_law == "solution":
        result = cfg.solve()
        rep = replay(result, "solution", time_scale=args.time_scale, n=args.n, split=args.split)
    else:
        options = SolveOptions(**dict(cfg.solve_options))
        families = constraint_families(cfg.subject, options)
        rep = replay(cfg.step_path(), args.time_law, time_scale=args.time_scale,
                     subject=cfg.subject, n=args.n, constraints=families,
                     split=args.split)  # fmt: skip
    sub = cfg.subject
    print(
        f"subject: {sub.sex}, {sub.age_group}, {sub.mass:.1f} kg, {sub.height:.2f} m; pattern "
        f"{cfg.solve_options.get('pattern', 'winter2009')}, step length D_s = "
        f"{rep.path.step_length:.4f} m"
    )
    print(rep.summary())
    if args.plots:
        plt = plots._pyplot()
        fig = plots.replay(rep)
        for target in _save_figure(fig, Path(args.out) / "figures" / "replay", args):
            print(f"wrote {target}")
        plt.close(fig)
    return EXIT_OK


def _cmd_sensitivity(args) -> int:
    cfg = _config(args)
    result = cfg.solve()
    print(result.summary())
    print(sensitivity(result).to_text())
    return EXIT_OK


def _cmd_fastest(args) -> int:
    cfg = _config(args)
    xtol = DEFAULT_XTOL if args.xtol is None else args.xtol
    res = fastest(cfg.subject, args.step_lengths, xtol=xtol, **dict(cfg.solve_options))
    print(res.to_text())
    if args.plots:
        try:
            import matplotlib.pyplot as plt
        except ImportError:
            raise ConfigError(
                "--plots needs matplotlib, which is not installed: pip install 'topp-human[plot]'"
            ) from None
        fig = res.plot()
        out = Path(args.out) / "figures"
        out.mkdir(parents=True, exist_ok=True)
        target = out / "fastest.png"
        fig.savefig(target, dpi=100)
        plt.close(fig)
        print(f"wrote {target}")
    return EXIT_OK if res.found else EXIT_INFEASIBLE


def _cmd_study(args) -> int:
    registry = getattr(studies, "STUDIES", {})
    if args.name not in registry and args.name != "population":
        hint = did_you_mean(args.name, [*registry, "population"])
        raise ConfigError(
            f"study {args.name!r} is unknown{hint}; valid: {', '.join(registry)}, population "
            "(e.g. `topp-human study strength`)"
        )
    cfg = _config(args)
    progress = False if args.no_progress else None
    params = dict(args.param)
    clash = sorted(set(params) & {*cfg.solve_options, "n_jobs", "progress"})
    if clash:
        raise ConfigError(
            f"--param {clash[0]} is also a run option (CONFIG [run] or its own command-line "
            "option); give it once"
        )
    if args.name == "population":
        return _cmd_population(args, cfg, params)
    table = registry[args.name](
        cfg.subject, n_jobs=args.jobs, progress=progress, **dict(cfg.solve_options), **params
    )
    print(table.to_text())
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    f = out / f"study_{args.name}.csv"
    table.to_csv(f)
    print(f"wrote {f}")
    return EXIT_OK


# ---------------------------------------------------------------------------------------------
# entry point
# ---------------------------------------------------------------------------------------------


def _silence_stdout() -> None:
    """Point stdout at /dev/null so that the interpreter's final flush does not fail again."""
    try:
        devnull = os.open(os.devnull, os.O_WRONLY)
        os.dup2(devnull, sys.stdout.fileno())
    except (OSError, ValueError, AttributeError):  # pragma: no cover - no real stdout
        pass


def main(argv: list[str] | None = None) -> int:
    """Run ``topp-human`` with the given arguments.

    Parameters
    ----------
    argv : list of str, optional
        The arguments (default ``sys.argv[1:]``).

    Returns
    -------
    int
        The exit code: 0 success, 1 unexpected error, 2 bad input or configuration, 3 no
        step exists, 4 solver or convergence failure.
    """
    argv = list(sys.argv[1:] if argv is None else argv)
    first = argv[0] if argv else None
    # no subcommand: options, or a CONFIG file, come first (a bare word is a mistyped command)
    implicit = first is None or (
        first not in COMMANDS
        and first not in ("-h", "--help", "--version")
        and (first.startswith("-") or first.endswith(".toml") or Path(first).is_file())
    )
    if implicit:
        argv = ["solve", *argv]
    elif first not in COMMANDS and first not in ("-h", "--help", "--version"):
        print(
            f"topp-human: error: {first!r} is not a command{did_you_mean(first, COMMANDS)}; "
            f"valid: {', '.join(COMMANDS)} (or options and a CONFIG file for solve; "
            "topp-human --help)",
            file=sys.stderr,
        )
        return EXIT_INPUT
    parser = build_parser()
    try:
        args = parser.parse_args(argv)
    except SystemExit as exc:  # --help, --version, or a usage error (argparse exits with 2)
        return int(exc.code or 0) if not isinstance(exc.code, str) else EXIT_INPUT
    if args.command is None:
        parser.print_help()
        return EXIT_OK
    logging.basicConfig(
        level=logging.INFO if args.verbose else logging.WARNING,
        format="%(levelname)s %(name)s: %(message)s",
    )

    try:
        if args.command == "solve":
            return _cmd_solve(args, implicit)
        if args.command == "path":
            return _cmd_path(args)
        if args.command == "sensitivity":
            return _cmd_sensitivity(args)
        if args.command == "replay":
            return _cmd_replay(args)
        if args.command == "fastest":
            return _cmd_fastest(args)
        return _cmd_study(args)
    except KeyboardInterrupt:
        print("topp-human: interrupted", file=sys.stderr)
        return 130
    except BrokenPipeError:  # output piped into a reader that stopped (e.g. `| head`)
        _silence_stdout()
        return 141
    except ToppHumanError as exc:
        return _report_error(exc)
    except Exception as exc:  # noqa: BLE001 - the last resort of a command line
        return _report_error(exc)
