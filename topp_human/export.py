"""Exports of a :class:`~topp_human.Result`: tidy CSV tables, JSON and an OpenSim ``.mot`` motion.

* :func:`to_csv` writes one tidy table per quantity (one row per grid point or per item, one
  column per variable) with the unit in every column header, e.g. ``torque_hip_r [N*m]``.
  Missing values (a joint that is not actuated in a phase) are written as ``NaN``.
* :func:`to_json` writes the result's arrays, its inputs (the solve settings, the subject and,
  when given, the run configuration) and the versions of the packages that computed it. NaN and
  infinities are written as JSON ``null``, so the file is strict JSON.
* :func:`to_mot` writes the time-optimal motion as an OpenSim motion file (joint angles in
  degrees against time in seconds), to be loaded onto a sagittal-plane OpenSim model.

Every value is SI (m, kg, s, rad, N, N·m) except the ``.mot`` angles, which OpenSim expects in
degrees (``inDegrees=yes``); that file is the only place where degrees are written.

Every file states its units and sign conventions (:data:`CONVENTIONS`) in its header: the CSV
tables in ``#`` comment lines before the column names (read them with :func:`read_csv`, or
``pandas.read_csv(path, comment="#")``), the JSON under ``"conventions"``, the ``.mot`` in the
free text before ``endheader``.
"""

from __future__ import annotations

import csv
import dataclasses
import importlib.metadata
import json
import logging
import math
import os
import platform
from pathlib import Path

import numpy as np

from .dynamics.conventions import JOINTS
from .errors import ConfigError
from .version import __version__

logger = logging.getLogger(__name__)

__all__ = [
    "to_csv",
    "to_json",
    "to_mot",
    "read_csv",
    "result_tables",
    "package_versions",
    "infeasibility_to_json",
    "MOT_COLUMNS",
    "CONVENTIONS",
    "CSV_FORMAT_VERSION",
    "JSON_FORMAT_VERSION",
]

#: Version of the CSV layout (tables, column names) written by :func:`to_csv` (2: the ``#``
#: header lines of units and conventions).
CSV_FORMAT_VERSION = 2
#: Version of the JSON layout written by :func:`to_json` (2: ``"conventions"``).
JSON_FORMAT_VERSION = 2

#: The units and sign conventions every export states in its header.
CONVENTIONS = {
    "units": "SI: m, s, kg, rad, rad/s, N, N*m (each CSV column's unit in brackets; [-] "
    "dimensionless); the .mot's angles in degrees",
    "frame": "world frame: x forward (the walking direction), z up, gravity along -z; the "
    "origin is on the ground at the right (stance) heel at s = 0 (heel strike)",
    "path": "s: path position [-], 0 at heel strike of the right foot, 1 at heel strike of the "
    "left (a stride: 2 at the right's next); sdot = ds/dt [1/s]",
    "joints": "joint angles and torques: hip and knee flexion positive, ankle and toe "
    "dorsiflexion positive (extension, plantarflexion negative; Anderson et al. 2007); a torque "
    "acts on the distal segment, its reaction on the proximal one; NaN: not actuated there",
    "links": "link angles: absolute, counter-clockwise from +x toward +z (atan2(z, x)), so an "
    "upright trunk is +pi/2 rad",
    "forces": "contact forces: the ground's force on the body at each contact landmark, "
    "(Fx, Fz) in the world frame (Fz > 0 pushes up, Fx > 0 forward); zero off the ground",
    "sides": "_r: right leg (stance at the step's start), _l: left; a stride's second step "
    "keeps these physical names",
}

#: The conventions each CSV table states (keys of :data:`CONVENTIONS`).
_TABLE_CONVENTIONS = {
    "profile": ("path",),
    "torques": ("joints", "sides"),
    "torque_limits": ("joints", "sides"),
    "joint_angles": ("joints", "sides"),
    "joint_velocities": ("joints", "sides"),
    "contact_forces": ("forces", "frame", "sides"),
    "zmp": ("frame",),
    "landmarks": ("frame", "sides"),
    "links": ("frame", "links", "sides"),
    "path": ("path", "frame", "links", "joints", "sides"),
}

#: Distributions whose versions :func:`package_versions` records.
_PACKAGES = ("topp-human", "numpy", "scipy", "toppra", "qpsolvers", "clarabel")

#: ``.mot`` column name of each joint angle (``names="opensim"``): the coordinate names of
#: OpenSim's full-body gait models (Rajagopal et al. 2016). The values keep topp_human's
#: anatomical signs (hip and knee flexion, ankle and toe dorsiflexion positive), which are those
#: of the Rajagopal model for hip, knee and ankle; gait2392's ``knee_angle`` is negative in
#: flexion (negate that column for it).
MOT_COLUMNS = {
    "hip_r": "hip_flexion_r",
    "knee_r": "knee_angle_r",
    "ankle_r": "ankle_angle_r",
    "toe_r": "mtp_angle_r",
    "hip_l": "hip_flexion_l",
    "knee_l": "knee_angle_l",
    "ankle_l": "ankle_angle_l",
    "toe_l": "mtp_angle_l",
}


# ---------------------------------------------------------------------------------------------
# helpers
# ---------------------------------------------------------------------------------------------


def _fmt(x) -> str:
    """A float as the shortest text that reads back to the same float; NaN / Inf spelled out."""
    if isinstance(x, str):
        return x
    x = float(x)
    if math.isnan(x):
        return "NaN"
    if math.isinf(x):
        return "Inf" if x > 0 else "-Inf"
    return repr(x)


def _phase_of(result) -> list[str]:
    """Phase name of each grid point (the phase of the stage that starts there)."""
    names = []
    for s in np.asarray(result.s):
        name = result.phases[-1][0]
        for ph, a, b in result.phases:
            if a - 1e-12 <= s < b - 1e-12:
                name = ph
                break
        names.append(name)
    return names


def result_tables(result) -> dict[str, tuple[list[str], list]]:
    """The tidy tables written by :func:`to_csv`, without writing them.

    Parameters
    ----------
    result : Result

    Returns
    -------
    dict of str to (list of str, list of sequence)
        Table name -> (column headers with units, columns). Grid tables have one row per grid
        point of the solve.
    """
    s, t = np.asarray(result.s), np.asarray(result.t)
    head = (["s [-]", "t [s]"], [s, t])

    def grid(cols, data):
        return head[0] + cols, head[1] + data

    tables: dict[str, tuple[list[str], list]] = {}
    tables["profile"] = grid(
        ["sdot [1/s]", "sddot [1/s^2]", "sdot_max [1/s]", "phase [-]", "active [-]"],
        [
            np.asarray(result.sdot),
            np.asarray(result.sddot),
            np.asarray(result.sdot_max),
            _phase_of(result),
            [";".join(a) for a in result.active],
        ],
    )
    tables["torques"] = grid(
        [f"torque_{j} [N*m]" for j in result.torques],
        [np.asarray(v) for v in result.torques.values()],
    )
    cols, data = [], []
    for j, lim in result.torque_limits.items():
        lim = np.asarray(lim)
        cols += [f"torque_min_{j} [N*m]", f"torque_max_{j} [N*m]"]
        data += [lim[:, 0], lim[:, 1]]
    tables["torque_limits"] = grid(cols, data)
    tables["joint_angles"] = grid(
        [f"angle_{j} [rad]" for j in result.joint_angles],
        [np.asarray(v) for v in result.joint_angles.values()],
    )
    tables["joint_velocities"] = grid(
        [f"velocity_{j} [rad/s]" for j in result.joint_velocities],
        [np.asarray(v) for v in result.joint_velocities.values()],
    )
    cols, data = [], []
    for p, f in result.contact_forces.items():
        f = np.asarray(f)
        cols += [f"force_x_{p} [N]", f"force_z_{p} [N]"]
        data += [f[:, 0], f[:, 1]]
    tables["contact_forces"] = grid(cols, data)
    tables["zmp"] = grid(["zmp_x [m]"], [np.asarray(result.zmp)])
    cols, data = [], []
    for p, xy in result.landmarks.items():
        xy = np.asarray(xy)
        cols += [f"{p}_x [m]", f"{p}_z [m]"]
        data += [xy[:, 0], xy[:, 1]]
    tables["landmarks"] = grid(cols, data)
    cols, data = [], []
    for link, props in result.links.items():
        com = np.asarray(props["com"])
        cols += [f"com_x_{link} [m]", f"com_z_{link} [m]", f"angle_{link} [rad]"]
        data += [com[:, 0], com[:, 1], np.asarray(props["angle"])]
    tables["links"] = grid(cols, data)
    links = list(result.links)
    tables["link_properties"] = (
        ["link [-]", "mass [kg]", "inertia [kg*m^2]"],
        [
            links,
            [float(result.links[k]["mass"]) for k in links],
            [float(result.links[k]["inertia"]) for k in links],
        ],
    )
    rows = [(ph, c, v) for ph, shares in result.saturation.items() for c, v in shares.items()]
    tables["saturation"] = (
        ["phase [-]", "constraint [-]", "share [-]"],
        [[r[0] for r in rows], [r[1] for r in rows], [float(r[2]) for r in rows]],
    )
    tables["phases"] = (
        ["phase [-]", "s_start [-]", "s_end [-]"],
        [
            [p[0] for p in result.phases],
            [float(p[1]) for p in result.phases],
            [float(p[2]) for p in result.phases],
        ],
    )
    tables["switch_points"] = (["s [-]"], [[float(x) for x in result.switch_points]])
    summary = [
        ("average_speed", result.average_speed, "m/s"),
        ("step_time", result.step_time, "s"),
        ("step_length", float(result.path.step_length), "m"),
        ("iterations", result.iterations, "-"),
        ("solve_time", result.solve_time, "s"),
        ("grid_error", _nan_if_none(result.grid_error), "- (relative, of average_speed)"),
    ]
    tables["summary"] = (
        ["quantity [-]", "value", "unit [-]"],
        [[r[0] for r in summary], [float(r[1]) for r in summary], [r[2] for r in summary]],
    )
    return tables


def _nan_if_none(x) -> float:
    return math.nan if x is None else float(x)


def csv_header(table: str) -> list[str]:
    """The ``#`` comment lines that open a CSV table: what it is, its units and the sign
    conventions of its columns (:data:`CONVENTIONS`).

    Parameters
    ----------
    table : str
        The table's name (``"torques"``, ``"profile"``, ...; ``"path"`` for ``topp-human path``).

    Returns
    -------
    list of str
    """
    lines = [f"# topp_human {__version__} table {table} (CSV format {CSV_FORMAT_VERSION}; "
             "lines starting with # are comments)",
             f"# units: {CONVENTIONS['units']}"]  # fmt: skip
    lines += [f"# {key}: {CONVENTIONS[key]}" for key in _TABLE_CONVENTIONS.get(table, ())]
    return lines


def write_table(path: Path, columns: list[str], data: list, table: str | None = None) -> None:
    """A CSV file of ``columns`` (headers with units) and ``data`` (one sequence per column),
    opened by ``#`` lines of the table's units and sign conventions (``table``: its key in
    :data:`CONVENTIONS`, default the file name's stem)."""
    n = len(data[0]) if data else 0
    with path.open("w", newline="", encoding="utf-8") as fh:
        for line in csv_header(table or path.stem):
            fh.write(line + "\n")
        w = csv.writer(fh, lineterminator="\n")
        w.writerow(columns)
        for i in range(n):
            w.writerow([_fmt(col[i]) for col in data])


# ---------------------------------------------------------------------------------------------
# CSV
# ---------------------------------------------------------------------------------------------


def to_csv(result, out_dir: str | os.PathLike) -> list[Path]:
    """Write the result as tidy CSV tables, one per quantity.

    Parameters
    ----------
    result : Result
    out_dir : path-like
        Folder (created if needed). Files: ``profile.csv`` (s [-], t [s], ṡ [1/s], s̈ [1/s²],
        ṡ_max [1/s], phase, binding constraints separated by ``;``), ``torques.csv`` [N·m],
        ``torque_limits.csv`` [N·m], ``joint_angles.csv`` [rad], ``joint_velocities.csv``
        [rad/s], ``contact_forces.csv`` [N], ``zmp.csv`` [m], ``landmarks.csv`` [m],
        ``links.csv`` (CoM [m], angle [rad]), ``link_properties.csv`` (mass [kg], inertia
        [kg·m²]), ``saturation.csv`` (share of each phase's duration [-]), ``phases.csv``,
        ``switch_points.csv`` and ``summary.csv`` (speed, step time, step length, ...).

    Returns
    -------
    list of pathlib.Path
        The files written.
    """
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    files = []
    for name, (columns, data) in result_tables(result).items():
        path = out / f"{name}.csv"
        write_table(path, columns, data)
        files.append(path)
    logger.info("wrote %d CSV tables to %s", len(files), out)
    return files


def read_csv(path: str | os.PathLike) -> dict[str, np.ndarray | list]:
    """Read back a table written by :func:`to_csv`.

    Parameters
    ----------
    path : path-like

    Returns
    -------
    dict of str to ndarray or list of str
        Column header (with its unit) -> float array, or list of strings for text columns
        (the ``#`` header lines are skipped).
    """
    with Path(path).open(newline="", encoding="utf-8") as fh:
        rows = list(csv.reader(line for line in fh if not line.startswith("#")))
    header, body = rows[0], rows[1:]
    out: dict[str, np.ndarray | list] = {}
    for k, name in enumerate(header):
        col = [r[k] for r in body]
        try:
            out[name] = np.array([float(v) for v in col], dtype=float)
        except ValueError:
            out[name] = col
    return out


# ---------------------------------------------------------------------------------------------
# JSON
# ---------------------------------------------------------------------------------------------


def package_versions() -> dict[str, str | None]:
    """Versions of topp_human and of the numerical packages it uses (None when missing).

    Returns
    -------
    dict of str to str or None
        Keys ``topp_human``, ``numpy``, ``scipy``, ``toppra``, ``qpsolvers``, ``clarabel`` and
        ``python``.
    """
    out: dict[str, str | None] = {}
    for dist in _PACKAGES:
        key = dist.replace("-", "_")
        try:
            out[key] = importlib.metadata.version(dist)
        except importlib.metadata.PackageNotFoundError:
            out[key] = __version__ if key == "topp_human" else None
    out["python"] = platform.python_version()
    return out


def jsonable(x):
    """Plain JSON values: arrays to lists, NaN / Inf to None, mappings and tuples recursed."""
    if isinstance(x, np.ndarray):
        return jsonable(x.tolist())
    if isinstance(x, dict) or hasattr(x, "items"):
        return {str(k): jsonable(v) for k, v in x.items()}
    if isinstance(x, (list, tuple)):
        return [jsonable(v) for v in x]
    if isinstance(x, (bool, np.bool_)):
        return bool(x)
    if isinstance(x, (int, np.integer)):
        return int(x)
    if isinstance(x, (float, np.floating)):
        x = float(x)
        return x if math.isfinite(x) else None
    if isinstance(x, Path):
        return str(x)
    if x is None or isinstance(x, str):
        return x
    return repr(x)


def write_json(path: str | os.PathLike, doc) -> Path:
    """``doc`` as strict JSON (NaN / Inf as null) in ``path``, its folder created if needed."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text(json.dumps(jsonable(doc), indent=1, allow_nan=False) + "\n", encoding="utf-8")
    logger.info("wrote %s", path)
    return path


def subject_record(subject) -> dict | None:
    """The subject's inputs as plain values (size, groups, strength factors and models, foot,
    toe limits, prostheses), for JSON records; None for None."""
    if subject is None:
        return None
    scale = {f"{j}_{a}": float(v) for (j, a), v in subject.strength.scale.items()}
    return {
        "mass": subject.mass,
        "height": subject.height,
        "sex": subject.sex,
        "age_group": subject.age_group,
        "strength_scale": scale,
        "strength_calibration": subject.strength_calibration,
        "calibration_factors": {
            f"{j}_{a}": float(v) for (j, a), v in subject.strength.calibration.items()
        },
        "eccentric": subject.eccentric,
        "body": subject.body,
        "foot": dataclasses.asdict(subject.foot_geometry),
        "toe_limits": dataclasses.asdict(subject.toe_limits),
        "prosthesis": [
            {"type": type(p).__name__, **dataclasses.asdict(p)}
            for p in getattr(subject, "prosthesis", ())
        ],
    }


#: Units of the JSON arrays and scalars.
_UNITS = {
    "average_speed": "m/s",
    "step_time": "s",
    "step_length": "m",
    "solve_time": "s",
    "grid_error": "- (relative error of average_speed against the grid-converged speed)",
    "s": "-",
    "t": "s",
    "sdot": "1/s",
    "sddot": "1/s^2",
    "sdot_max": "1/s",
    "torques": "N*m",
    "torque_limits": "N*m ([min, max] per grid point)",
    "joint_angles": "rad",
    "joint_velocities": "rad/s",
    "contact_forces": "N ([Fx, Fz] per grid point, world frame)",
    "landmarks": "m ([x, z] per grid point)",
    "links.mass": "kg",
    "links.inertia": "kg*m^2",
    "links.com": "m ([x, z] per grid point)",
    "links.angle": "rad",
    "zmp": "m",
    "saturation": "- (share of the phase's duration)",
    "timings": "s",
}


def to_json(result, path: str | os.PathLike, *, inputs=None, subject=None) -> Path:
    """Write the result, its inputs and the package versions as one strict-JSON file.

    Parameters
    ----------
    result : Result
    path : path-like
        Output file (its folder is created if needed).
    inputs : mapping, optional
        The run configuration (e.g. :meth:`topp_human.config.RunConfig.as_dict`), stored under
        ``inputs.config``.
    subject : Subject, optional
        The subject (default: the one the result was solved for).

    Returns
    -------
    pathlib.Path
        The file written. Its keys: ``format``, ``format_version``, ``versions``, ``inputs``
        (``settings``, ``subject``, ``config``), ``units``, ``conventions``
        (:data:`CONVENTIONS`), ``scalars``, ``phases``,
        ``switch_points``, ``arrays`` (every grid array of the result, NaN as ``null``),
        ``saturation`` and ``timings``.
    """
    subject = result.subject if subject is None else subject
    links = {
        name: {
            "mass": props["mass"],
            "inertia": props["inertia"],
            "com": props["com"],
            "angle": props["angle"],
        }
        for name, props in result.links.items()
    }
    doc = {
        "format": "topp_human.result",
        "format_version": JSON_FORMAT_VERSION,
        "versions": package_versions(),
        "inputs": {
            "settings": dict(result.settings),
            "subject": subject_record(subject),
            "config": inputs,
        },
        "units": _UNITS,
        "conventions": CONVENTIONS,
        "scalars": {
            "average_speed": result.average_speed,
            "step_time": result.step_time,
            "steps": result.steps,
            "step_length": float(result.path.step_length),
            "iterations": result.iterations,
            "solve_time": result.solve_time,
            "grid_error": result.grid_error,
            "grid_converged": result.grid_converged,
            "grid_speeds": [[int(n), float(v)] for n, v in result.grid_speeds],
            "speed_text": result.speed_text(),
        },
        "phases": [{"name": n, "s_start": a, "s_end": b} for n, a, b in result.phases],
        "switch_points": list(result.switch_points),
        "arrays": {
            "s": result.s,
            "t": result.t,
            "sdot": result.sdot,
            "sddot": result.sddot,
            "sdot_max": result.sdot_max,
            "zmp": result.zmp,
            "torques": result.torques,
            "torque_limits": result.torque_limits,
            "joint_angles": result.joint_angles,
            "joint_velocities": result.joint_velocities,
            "contact_forces": result.contact_forces,
            "landmarks": result.landmarks,
            "links": links,
            "active": [list(a) for a in result.active],
        },
        "saturation": result.saturation,
        "timings": result.timings,
    }
    return write_json(path, doc)


def infeasibility_to_json(
    err, path: str | os.PathLike, *, subject=None, inputs=None, step_path=None
) -> Path:
    """Write why no step exists (an :class:`~topp_human.errors.InfeasibleError`) as strict JSON.

    Parameters
    ----------
    err : InfeasibleError
        The error raised by :func:`~topp_human.solve` (with ``explain=True`` it carries the
        strength factor and friction coefficient searched for).
    path : path-like
        Output file (its folder is created if needed).
    subject : Subject, optional
        The subject that was solved for.
    inputs : mapping, optional
        The run configuration (e.g. :meth:`topp_human.config.RunConfig.as_dict`).
    step_path : StepPath, optional
        The path; its step length [m] and phases are recorded.

    Returns
    -------
    pathlib.Path
        The file written. Its keys: ``format`` (``"topp_human.no_step"``), ``format_version``,
        ``versions``, ``inputs`` (``subject``, ``config``), ``conventions``, ``message``,
        ``phase``, ``s`` [-],
        ``binding`` (constraint names), ``strength_scale`` [-] and ``strength_scale_reason``,
        ``friction_required`` [-] and ``friction_reason``, ``grid_too_coarse``, ``proven``
        (bool), ``relaxation``, ``lower_bound`` and ``upper_bound`` [m/s], ``step_length``
        [m] and ``phases``; null where the error does not say.
    """
    doc = {
        "format": "topp_human.no_step",
        "format_version": JSON_FORMAT_VERSION,
        "versions": package_versions(),
        "inputs": {"subject": subject_record(subject), "config": inputs},
        "conventions": CONVENTIONS,
        "message": str(err),
    }
    doc.update(
        phase=err.phase,
        s=err.s,
        binding=err.binding,
        strength_scale=err.strength_scale,
        strength_scale_reason=err.strength_scale_reason,
        friction_required=err.friction_required,
        friction_reason=err.friction_reason,
        grid_too_coarse=err.grid_too_coarse,
        proven=err.proven,
        relaxation=err.relaxation,
        lower_bound=err.lower_bound,
        upper_bound=err.upper_bound,
    )
    doc["step_length"] = None if step_path is None else float(step_path.step_length)
    doc["phases"] = (
        None
        if step_path is None
        else [{"name": n, "s_start": a, "s_end": b} for n, a, b in step_path.phases]
    )
    return write_json(path, doc)


# ---------------------------------------------------------------------------------------------
# OpenSim .mot
# ---------------------------------------------------------------------------------------------


def _mirror_step(result, columns: dict) -> dict:
    """The mirror of one step, after it: right and left swapped, time after the step's end,
    x one step length ahead (the path's step is the mirror of the next: docs/step-path.md)."""
    swap = {j: j[:-1] + ("l" if j.endswith("_r") else "r") for j in JOINTS}
    out = {}
    for key, col in columns.items():
        if key == "time":
            out[key] = col[1:] + col[-1]
        elif key == "x":
            out[key] = col[1:] + float(result.path.step_length)
        elif key in swap:
            out[key] = columns[swap[key]][1:]
        else:
            out[key] = col[1:]
    return out


def to_mot(
    result, path: str | os.PathLike, *, names: str = "opensim", stride: bool = True,
    pelvis_offset=None,
) -> Path:  # fmt: skip
    """Write the time-optimal motion as an OpenSim motion (``.mot``) file.

    The header is OpenSim's storage header (name, ``version=1``, ``nRows``, ``nColumns``,
    ``inDegrees=yes``, then free text with the units and sign conventions, ``endheader``), then
    a tab-separated table: ``time`` [s], the pelvis (trunk) tilt [deg], the pelvis position
    ``pelvis_tx``, ``pelvis_ty`` [m] and one column per joint angle [deg].

    Parameters
    ----------
    result : Result
    path : path-like
        Output file (its folder is created if needed).
    names : {"opensim", "topp_human"}
        Column names: OpenSim's gait-model coordinate names (:data:`MOT_COLUMNS`,
        ``pelvis_tilt``, ``pelvis_tx``, ``pelvis_ty``) or topp_human's own (``hip_r``, ...,
        ``trunk``, ``x_hip``, ``z_hip``).
    stride : bool, default True
        Write a stride, the step followed by its mirror (right and left swapped, time after
        the step's end, x one step length ahead; its first row, the step's last, is not
        repeated): 2 N - 1 rows for a step of N grid points, a motion OpenSim can loop. False:
        the step alone. A result that is already a stride (``result.steps == 2``) is written
        as it is.
    pelvis_offset : (float, float), optional
        The pelvis origin of the OpenSim model relative to its hip joint centre, in the pelvis
        frame (x forward, y up, for an upright pelvis) [m], e.g. ``(0.0707, 0.0661)`` for
        gait2392's unscaled pelvis (its hip joint sits at (-0.0707, -0.0661, 0.0835) m in the
        pelvis frame). ``pelvis_tx`` / ``pelvis_ty`` are then that origin's position (the
        offset rotated by the pelvis tilt); default: the hip joint centre itself.

    Returns
    -------
    pathlib.Path

    Notes
    -----
    ``pelvis_tilt`` is the trunk's angle from the vertical, positive when it leans backwards
    (OpenSim's rotation about the lateral axis, x forward, y up); the planar model has one
    trunk link, so pelvis and trunk tilt are the same. Without ``pelvis_offset``,
    ``pelvis_tx`` and ``pelvis_ty`` are the hip joint centre's position in topp_human's world
    frame (x from the right heel at s = 0, y the height above the ground), not the origin of an
    OpenSim pelvis body: give the model's offset to convert (the header says which). The joint
    angles keep topp_human's anatomical signs (see :data:`MOT_COLUMNS`).
    """

    if names not in ("opensim", "topp_human"):
        raise ConfigError(f"names = {names!r} is not one of ('opensim', 'topp_human').")
    if pelvis_offset is not None:
        offset = np.asarray(pelvis_offset, dtype=float)
        if offset.shape != (2,) or not np.all(np.isfinite(offset)):
            raise ConfigError(
                f"pelvis_offset = {pelvis_offset!r} must be two finite numbers (x forward, y "
                "up) [m]: the pelvis origin relative to the hip joint centre, e.g. (0.0707, "
                "0.0661) for gait2392."
            )
    opensim = names == "opensim"
    hip = np.asarray(result.landmarks["hip"])
    trunk = np.asarray(result.links["trunk"]["angle"])
    tilt = trunk - 0.5 * math.pi  # from the vertical, positive leaning back
    cols = {"time": np.asarray(result.t), "tilt": tilt, "x": hip[:, 0], "z": hip[:, 1]}
    cols.update({j: np.asarray(result.joint_angles[j]) for j in JOINTS})
    mirrored = bool(stride) and result.steps == 1
    if mirrored:
        second = _mirror_step(result, cols)
        cols = {k: np.concatenate([v, second[k]]) for k, v in cols.items()}
    if pelvis_offset is not None:
        c, sn = np.cos(cols["tilt"]), np.sin(cols["tilt"])
        # the pelvis frame turned by the tilt (counter-clockwise in the x-z plane: backwards)
        cols["x"] = cols["x"] + c * offset[0] - sn * offset[1]
        cols["z"] = cols["z"] + sn * offset[0] + c * offset[1]
    columns = ["time"]
    columns += ["pelvis_tilt", "pelvis_tx", "pelvis_ty"] if opensim else ["trunk", "x_hip", "z_hip"]
    data = [cols["time"], np.degrees(cols["tilt"]), cols["x"], cols["z"]]
    for joint in JOINTS:
        columns.append(MOT_COLUMNS[joint] if opensim else joint)
        data.append(np.degrees(cols[joint]))
    table = np.column_stack(data)
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    what = (
        "a stride: the step (right leg in stance) followed by its mirror (left in stance)"
        if mirrored or result.steps == 2
        else "one step (right leg in stance)"
    )
    origin = (
        "the hip joint centre (pelvis_tx, pelvis_ty), not an OpenSim pelvis origin: give "
        "to_mot(pelvis_offset=...) to convert"
        if pelvis_offset is None
        else f"the pelvis origin at {tuple(float(v) for v in offset)} m (x forward, y up, "
        "pelvis frame) from the hip joint centre"
    )
    header = [
        path.stem,
        "version=1",
        f"nRows={table.shape[0]}",
        f"nColumns={table.shape[1]}",
        "inDegrees=yes",
        "",
        "Units are S.I. units (second, meters, Newtons, ...)",
        "Angles are in degrees.",
        f"Time-optimal walking computed by topp_human {__version__}: "
        f"average speed {result.average_speed:.4f} m/s = {result.speed_text()}, "
        f"step time {result.step_time:.4f} s.",
        f"Motion: {what}.",
        f"Position: {origin}; x forward from the right heel at time 0, y up from the ground.",
        "Pelvis tilt: the trunk's angle from the vertical, positive leaning backwards (the "
        "planar model's one trunk link).",
        "Joint angles: hip and knee flexion positive, ankle and toe (mtp) dorsiflexion positive "
        "(Rajagopal 2016's signs; gait2392's knee_angle is negative in flexion).",
        "",
        "endheader",
    ]
    lines = header + ["\t".join(columns)]
    lines += ["\t".join(_fmt(x) for x in row) for row in table]
    path.write_text("\n".join(lines) + "\n", encoding="utf-8")
    logger.info("wrote %s", path)
    return path
