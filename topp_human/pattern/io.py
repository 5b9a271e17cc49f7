"""Gait patterns at the file edge: built-in data sets and the user CSV schema.

Degrees are converted to radians here, once; everything past this module is SI.

User CSV schema
---------------
A UTF-8 text file. Lines starting with ``#`` are comments; a comment of the form
``# key = value`` sets a field (unknown keys are reported and ignored)::

    # right_toe_off_percent = 61.5      (required) right toe-off [% of the cycle]
    # right_heel_off_percent = 30       (optional) right heel-off [%]; detected if absent
    # cycle_duration_s = 1.14           (optional) gait-cycle duration [s]
    # speed_m_per_s = 1.3               (optional) walking speed [m/s]
    # name = my lab, subject 3          (optional)
    # source = where the data came from (optional)
    cycle_percent,hip_flexion_deg,knee_flexion_deg,ankle_dorsiflexion_deg,trunk_angle_deg
    0,19.3,4.0,0.0,90.0
    2,18.9,7.0,-2.1,90.2
    ...

Columns (one header row, names case-insensitive, then one row per sample):

=========================  ========  =====================================================
column                     required  meaning
=========================  ========  =====================================================
``cycle_percent``          yes       0..100, strictly increasing, 0 = right heel strike
``hip_flexion_deg``        yes       right hip flexion +
``knee_flexion_deg``       yes       right knee flexion +
``ankle_dorsiflexion_deg`` yes       right ankle dorsiflexion + (plantarflexion -)
``trunk_angle_deg``        no        absolute trunk angle, 90 = upright, > 90 leaning back;
                                     default: upright throughout
``foot_angle_deg``         no        right foot-to-ground angle, 0 = sole flat, + = toes up;
                                     default: derived, hip - knee + ankle + (trunk - 90),
                                     minus its mean over the flat-foot part of stance
``hip_height_m``           no        hip height above the ground [m]
``forward_speed_m_s``      no        forward (walking-direction) speed of the body [m/s],
                                     in (0, 5), positive forward: the pace of the pattern,
                                     used by the step path's timing map
=========================  ========  =====================================================

Any angle column may be given in radians instead, with the suffix ``_rad``. If both a 0 %
and a 100 % row are present, the cycle must close: every angle must agree within 5 deg, the
hip height within 1 cm and the forward speed within 0.1 m/s between the two rows (the 100 %
row is then used only for that check). Use :func:`write_pattern_csv` to produce a template.
"""

from __future__ import annotations

import csv
import dataclasses
import functools
import importlib.resources
import logging
import os
import re
from pathlib import Path

import numpy as np

from topp_human.errors import ConfigError, PatternError
from topp_human.pattern.fourier import DEFAULT_ORDER, FourierSeries
from topp_human.pattern.pattern import (
    HEEL_OFF_THRESHOLD,
    GaitPattern,
    build_pattern,
    percent_event,
    to_radians,
)

__all__ = [
    "load_pattern",
    "read_pattern_csv",
    "write_pattern_csv",
    "DEFAULT_PATTERN",
    "BUILTIN_PATTERNS",
    "data_text",
    "winter1991_table",
]

logger = logging.getLogger(__name__)

#: Name of the default built-in pattern. Winter (2009) Appendix A is the only source shipped
#: with trunk and foot segment angles, hip height and marked gait events.
DEFAULT_PATTERN = "winter2009"

WINTER2009_FILE = "winter2009_appendixA_walking_stride.csv"
WINTER1991_FILE = "winter1991_normal_cadence_Winter_normal.csv"
#: Film rate of the Winter (2009) Appendix A trial [frames/s].
WINTER2009_FRAME_RATE = 69.9
#: Stride length of the Winter (2009) Appendix A trial [m] (Winter 2009, Appendix A).
WINTER2009_STRIDE_LENGTH = 1.414
#: Standard gravity [m/s^2].
GRAVITY = 9.81
#: Toe-off in the Winter (1991) ensemble: where the mean vertical ground reaction falls
#: below 5 % of body weight (a common force-plate threshold) [N/kg].
WINTER1991_TOE_OFF_GRF = 0.05 * GRAVITY

WINTER2009_SOURCE = (
    "Winter DA (2009) Biomechanics and Motor Control of Human Movement, 4th ed., Wiley, "
    "Appendix A, Tables A.2(a), A.3, A.4: one walking trial of one young adult (56.7 kg), right "
    "side, 69.9 frames/s; stride from right heel contact frame 28 to frame 97, toe-off frame "
    "70. Transcription from github.com/1755/migera (assets/anim/reference/"
    "winter_walking_stride.csv, commit d01d91aa). Frames 28..96 fitted (frame 97 used only "
    "to check closure); foot angle = foot segment angle minus its flat-foot mean; forward "
    "speed = horizontal velocity of the 1/2 HAT centre of mass (Table A.3(d), column hat_vx; "
    "the HAT is 68 % of body mass, the closest body-speed record of the trial)."
)
WINTER1991_SOURCE = (
    "Winter DA (1991) The Biomechanics and Motor Control of Human Gait, 2nd ed., University of "
    "Waterloo Press: ensemble-mean hip, knee, ankle angles and ground reactions, normal "
    "cadence, 0..100 % in 2 % steps. File Winter_normal.csv from github.com/mechmotum/"
    "gait-closed-loop-id (MIT). Trunk assumed upright; foot angle derived from the joint "
    "angles; toe-off where the mean vertical GRF falls below 5 % body weight; forward speed = "
    "header walking speed + the time integral of the symmetric horizontal GRF per unit mass, "
    "g_x(phi) + g_x(phi + 0.5), less its mean (Fourier fit, integrated term by term)."
)

_REQUIRED = {"hip": "hip_flexion", "knee": "knee_flexion", "ankle": "ankle_dorsiflexion"}
_OPTIONAL = {"trunk": "trunk_angle", "foot": "foot_angle"}
_HIP_HEIGHT = "hip_height_m"
_FORWARD_SPEED = "forward_speed_m_s"
_PERCENT = "cycle_percent"
_META_NUMERIC = {
    "right_toe_off_percent",
    "right_heel_off_percent",
    "cycle_duration_s",
    "speed_m_per_s",
}
_META_TEXT = {"name", "source"}
_META_RE = re.compile(r"^#\s*([A-Za-z_]\w*)\s*=\s*(.*?)\s*$")


# ---------------------------------------------------------------------------------- entry
def load_pattern(
    source: str | os.PathLike | GaitPattern | None = None,
    *,
    order: int = DEFAULT_ORDER,
    heel_off_threshold: float = HEEL_OFF_THRESHOLD,
) -> GaitPattern:
    """Load a built-in gait pattern or a user CSV file.

    Built-in patterns:

    ``"winter2009"`` (default)
        Winter (2009) Appendix A, one stride of one subject at 1.43 m/s: hip, knee, ankle,
        trunk (HAT) and foot angles, hip (greater-trochanter) height and forward speed (of
        the half-HAT centre of mass, 1.18 to 1.66 m/s), with right heel contact and toe-off
        marked. It is the default because it is the only source shipped with trunk and foot
        segment angles and gait events, which the nine-link model needs (paper, Sect. 3.1:
        trunk angle, foot angle and hip height as functions of s).
    ``"winter1991"``
        Winter (1991) normal-cadence ensemble means at 1.325 m/s: hip, knee and ankle only.
        The trunk is taken as upright (pi/2) throughout, the foot-to-ground angle is derived
        from the joint angles (``hip - knee + ankle``, minus its flat-foot mean), toe-off is
        where the vertical ground reaction falls below 5 % body weight, and there is no hip
        height. The forward speed is derived from the horizontal ground reaction of the right
        foot, under the symmetric-gait assumption: 1.22 to 1.50 m/s around the 1.325 m/s
        mean (see ``topp_human/data/PROVENANCE_gait.md``).

    Parameters
    ----------
    source : str, path-like, GaitPattern or None, optional
        A built-in name (case-insensitive), the path of a CSV file in the schema of
        :mod:`topp_human.pattern.io`, or a pattern (returned unchanged). None selects
        :data:`DEFAULT_PATTERN`.
    order : int, optional
        Order of the Fourier fits (default 8, the paper's choice).
    heel_off_threshold : float, optional
        Heel-off threshold [rad] (default 2 deg): heel-off is the first phase after foot-flat
        at which the fitted foot-to-ground angle falls below ``-heel_off_threshold``.

    Returns
    -------
    GaitPattern

    Raises
    ------
    ConfigError
        If `source` is neither a built-in name nor an existing file, `order` is not an integer
        in [1, 30] (:data:`ORDER_RANGE`), or `heel_off_threshold` is not in (0, 0.5] rad
        (:data:`HEEL_OFF_THRESHOLD_RANGE`; a larger value looks like degrees).
    PatternError
        If the data are malformed (see :func:`read_pattern_csv`).
    """
    if isinstance(source, GaitPattern):
        return source
    if source is None:
        source = DEFAULT_PATTERN
    order, heel_off_threshold = _check_fit_options(order, heel_off_threshold)
    if not isinstance(source, (str, os.PathLike)):
        raise ConfigError(
            f"gait pattern source = {source!r} must be a built-in pattern name "
            f"({', '.join(BUILTIN_PATTERNS)}), the path of a CSV pattern file, or a GaitPattern."
        )
    if isinstance(source, str) and source.strip().lower() in BUILTIN_PATTERNS:
        return _load_builtin(source.strip().lower(), order, heel_off_threshold)
    path = Path(source)
    if not path.is_file():
        raise ConfigError(
            f"unknown gait pattern {str(source)!r}: not a built-in pattern "
            f"({', '.join(BUILTIN_PATTERNS)}) and no file at {str(path.absolute())!r}."
        )
    return read_pattern_csv(path, order=order, heel_off_threshold=heel_off_threshold)


#: Accepted orders of the Fourier fits (the paper uses 8).
ORDER_RANGE = (1, 30)
#: Accepted heel-off thresholds [rad] (default 2 deg = 0.035 rad; 0.5 rad = 28.6 deg).
HEEL_OFF_THRESHOLD_RANGE = (0.0, 0.5)


def _check_fit_options(order, heel_off_threshold) -> tuple[int, float]:
    """Validate the fit order and the heel-off threshold of the pattern loaders."""
    lo, hi = ORDER_RANGE
    if isinstance(order, bool) or not isinstance(order, (int, np.integer)) or not lo <= order <= hi:
        raise ConfigError(
            f"order = {order!r} is not an integer in [{lo}, {hi}]; it is the order of the "
            f"Fourier fits of the pattern (the paper uses {DEFAULT_ORDER})."
        )
    t_lo, t_hi = HEEL_OFF_THRESHOLD_RANGE
    ok = not isinstance(heel_off_threshold, bool) and isinstance(
        heel_off_threshold, (int, float, np.integer, np.floating)
    )
    if not ok or not (np.isfinite(heel_off_threshold) and t_lo < heel_off_threshold <= t_hi):
        hint = ""
        if ok and np.isfinite(heel_off_threshold) and heel_off_threshold > t_hi:
            hint = (
                f" It looks like degrees: {heel_off_threshold:g} deg is "
                f"{np.radians(heel_off_threshold):.4f} rad."
            )
        raise ConfigError(
            f"heel_off_threshold = {heel_off_threshold!r} is outside the valid range "
            f"({t_lo:g}, {t_hi:g}] rad; it is the foot-to-ground angle below which the heel is "
            f"off, in radians (default {HEEL_OFF_THRESHOLD:.4f} rad = 2 deg).{hint}"
        )
    return int(order), float(heel_off_threshold)


@functools.lru_cache(maxsize=8)
def _load_builtin(name: str, order: int, heel_off_threshold: float) -> GaitPattern:
    return BUILTIN_PATTERNS[name](order, heel_off_threshold)


def data_text(filename: str) -> str:
    """The text of a package data file (``topp_human/data/<filename>``, UTF-8, BOM dropped)."""
    resource = importlib.resources.files("topp_human") / "data" / filename
    return resource.read_text(encoding="utf-8-sig")


# ---------------------------------------------------------------------------------- Winter 2009
def _load_winter2009(order: int, heel_off_threshold: float) -> GaitPattern:
    rows = list(csv.DictReader(data_text(WINTER2009_FILE).splitlines()))
    frame = np.array([int(r["frame"]) for r in rows])
    events = [r["event"].strip() for r in rows]
    heel_strikes = [int(f) for f, e in zip(frame, events, strict=True) if e == "HCR"]
    toe_offs = [int(f) for f, e in zip(frame, events, strict=True) if e == "TOR"]
    start, end = heel_strikes[0], heel_strikes[1]
    toe_off = next(f for f in toe_offs if start < f < end)
    sel = (frame >= start) & (frame <= end)

    def column(key: str) -> np.ndarray:
        return np.array([float(r[key]) for r in rows])[sel]

    n_frames = end - start
    percent = 100.0 * (frame[sel] - start) / n_frames
    return build_pattern(
        percent,
        np.radians(column("hip_deg")),
        np.radians(column("knee_deg")),
        np.radians(column("ankle_deg")),
        trunk=np.radians(column("hat_deg")),
        foot=np.radians(column("foot_deg")),
        hip_height=column("hip_marker_y"),
        forward_speed=column("hat_vx"),
        right_toe_off=(toe_off - start) / n_frames,
        right_heel_off=None,
        foot_is_relative=False,
        order=order,
        heel_off_threshold=heel_off_threshold,
        name="winter2009",
        source=WINTER2009_SOURCE,
        cycle_duration=n_frames / WINTER2009_FRAME_RATE,
        speed=WINTER2009_STRIDE_LENGTH * WINTER2009_FRAME_RATE / n_frames,
        labels={
            "hip": "hip_deg",
            "knee": "knee_deg",
            "ankle": "ankle_deg",
            "trunk": "hat_deg",
            "foot": "foot_deg",
            "hip_height": "hip_marker_y",
            "forward_speed": "hat_vx",
        },
        rows=[f"frame {f}" for f in frame[sel]],
    )


# ---------------------------------------------------------------------------------- Winter 1991
def winter1991_table():
    """The shipped Winter (1991) normal-cadence ensemble: ``(meta, column)``, with ``meta`` its
    header values by lower-case name (``"gait cycle duration"``, ``"walking speed"``) and
    ``column(name)`` a column as an array (``"%gait cycle"``, ``"hip angle"`` [deg],
    ``"ankle moment"`` [N·m/kg], ...), in the file's units and signs."""
    table = list(csv.reader(data_text(WINTER1991_FILE).splitlines()))
    meta = {r[0].strip().rstrip(":").lower(): r[2] for r in table[1:3]}
    header_row = next(i for i, r in enumerate(table) if r and r[0].strip() == "sample")
    names = [c.strip() for c in table[header_row]]
    data = [r for r in table[header_row + 2 :] if r and r[0].strip()]

    def column(key: str) -> np.ndarray:
        j = names.index(key)
        return np.array([float(r[j]) for r in data])

    return meta, column


def _load_winter1991(order: int, heel_off_threshold: float) -> GaitPattern:
    meta, column = winter1991_table()
    percent = column("%gait cycle")
    grf = column("vertical GRF")
    cycle_duration = float(meta["gait cycle duration"])
    speed = float(meta["walking speed"])  # labelled "s." in the file, but in m/s
    pattern = build_pattern(
        percent,
        np.radians(column("hip angle")),
        np.radians(column("knee angle")),
        np.radians(column("ankle angle")),
        trunk=None,
        foot=None,
        hip_height=None,
        right_toe_off=_grf_toe_off(percent, grf, WINTER1991_TOE_OFF_GRF) / 100.0,
        right_heel_off=None,
        foot_is_relative=False,
        order=order,
        heel_off_threshold=heel_off_threshold,
        name="winter1991",
        source=WINTER1991_SOURCE,
        cycle_duration=cycle_duration,
        speed=speed,
        labels={"hip": "hip angle", "knee": "knee angle", "ankle": "ankle angle"},
        rows=[f"{p:g} %" for p in percent],
    )
    forward_speed, rms = _speed_from_horizontal_grf(
        percent, column("horizontal GRF"), cycle_duration, speed, order
    )
    return dataclasses.replace(
        pattern,
        forward_speed=forward_speed,
        fit_rms={**pattern.fit_rms, "forward_speed": rms},
    )


def _speed_from_horizontal_grf(
    percent: np.ndarray,
    grf_x: np.ndarray,
    cycle_duration: float,
    mean_speed: float,
    order: int,
) -> tuple[FourierSeries, float]:
    r"""Forward speed of the body from one foot's horizontal ground reaction per unit mass.

    Under the symmetric-gait assumption the left foot's reaction is the right foot's half a
    cycle later, so the body's forward acceleration is

    .. math::

        a_x(\varphi) = g_x(\varphi) + g_x(\varphi + 1/2) \quad [\mathrm{m/s^2}],

    with :math:`g_x` the right foot's horizontal reaction per unit body mass [N/kg],
    positive forward (braking negative). The samples of :math:`a_x` are fitted by an
    order-`order` Fourier series, its mean (the net impulse of the data over the cycle,
    which steady walking would not have) is removed, and the rest is integrated term by
    term (:meth:`FourierSeries.antiderivative`, exact for the fitted series):

    .. math::

        v(\varphi) = \bar v + T \int (a_x - \bar a_x)\, d\varphi,

    whose mean is exactly :math:`\bar v` and whose time derivative
    :math:`v'(\varphi) / T` is the fitted zero-mean acceleration.

    Parameters
    ----------
    percent : ndarray, shape (N,)
        Gait-cycle percent of the samples, evenly spaced from 0 with an even number of
        samples in [0, 100) (so that ``phi + 0.5`` is a sample); a 100 % row is ignored.
    grf_x : ndarray, shape (N,)
        Horizontal ground reaction of the right foot per unit body mass [N/kg], + forward.
    cycle_duration : float
        Gait-cycle duration T [s].
    mean_speed : float
        Mean walking speed :math:`\bar v` [m/s].
    order : int
        Order of the Fourier fit.

    Returns
    -------
    speed : FourierSeries
        Forward speed [m/s] as a function of the cycle fraction.
    rms : float
        RMS difference [m/s], at the samples, from the same speed integrated from the
        samples by the trapezoid rule (zero-mean acceleration, same mean speed).
    """
    keep = percent < 100.0
    phi = percent[keep] / 100.0
    n = phi.size
    if n % 2 or not np.allclose(phi, np.arange(n) / n, atol=1e-9):
        raise PatternError(
            f"horizontal GRF: the samples must be evenly spaced from 0 % with an even number "
            f"in [0, 100) % so that phi + 0.5 is a sample; got {n} samples from "
            f"{percent[0]:g} % to {percent[keep][-1]:g} %."
        )
    accel = grf_x[keep] + np.roll(grf_x[keep], -(n // 2))  # [m/s^2], symmetric gait
    fit = FourierSeries.fit(phi, accel, order)
    logger.debug(
        "horizontal GRF: net mean forward acceleration %.4f m/s^2 over the cycle removed.",
        fit.a0,
    )
    speed = (fit - fit.a0).antiderivative() * cycle_duration + mean_speed
    # Independent sample-wise integral: trapezoid rule around the closed cycle.
    closed = np.append(accel - accel.mean(), accel[0] - accel.mean())
    steps = 0.5 * (closed[1:] + closed[:-1]) / n * cycle_duration
    trapezoid = np.concatenate(([0.0], np.cumsum(steps[:-1])))
    trapezoid += mean_speed - trapezoid.mean()
    rms = float(np.sqrt(np.mean((speed(phi) - trapezoid) ** 2)))
    return speed, rms


def _grf_toe_off(percent: np.ndarray, grf: np.ndarray, threshold: float) -> float:
    """Percent at which the vertical GRF first falls below `threshold` after its peak.

    Parameters
    ----------
    percent : ndarray, shape (N,)
        Gait-cycle percent of the samples.
    grf : ndarray, shape (N,)
        Vertical ground reaction [N/kg].
    threshold : float
        Threshold [N/kg].

    Returns
    -------
    float
        Crossing [%], linearly interpolated between the two bracketing samples.
    """
    peak = int(np.argmax(grf))
    below = np.flatnonzero(grf[peak:] < threshold)
    if below.size == 0:
        raise PatternError(f"vertical GRF never falls below {threshold:.3f} N/kg after its peak.")
    j = peak + int(below[0])
    frac = (grf[j - 1] - threshold) / (grf[j - 1] - grf[j])
    return float(percent[j - 1] + frac * (percent[j] - percent[j - 1]))


BUILTIN_PATTERNS = {"winter2009": _load_winter2009, "winter1991": _load_winter1991}


# ---------------------------------------------------------------------------------- user CSV
def read_pattern_csv(
    path: str | os.PathLike,
    *,
    order: int = DEFAULT_ORDER,
    heel_off_threshold: float = HEEL_OFF_THRESHOLD,
) -> GaitPattern:
    """Read a gait pattern from a CSV file in the user schema (see the module docstring).

    Parameters
    ----------
    path : str or path-like
        CSV file.
    order : int, optional
        Order of the Fourier fits (default 8).
    heel_off_threshold : float, optional
        Heel-off threshold [rad] used when the file gives no ``right_heel_off_percent``.

    Returns
    -------
    GaitPattern

    Raises
    ------
    PatternError
        If a required column or the toe-off line is missing, a cell is empty, not a number
        or NaN, ``cycle_percent`` is out of range or not increasing, there are too few rows,
        an angle column seems to be in the other unit, the cycle does not close, or the
        events are out of order. The message names the file, row and column.
    """
    order, heel_off_threshold = _check_fit_options(order, heel_off_threshold)
    path = Path(path)
    where = f"{path.name}: "
    try:
        text = path.read_text(encoding="utf-8-sig")
    except OSError as exc:
        raise PatternError(f"{where}cannot read the pattern file {str(path)!r}: {exc}") from exc
    except UnicodeDecodeError as exc:
        raise PatternError(
            f"{where}the pattern file {str(path)!r} is not UTF-8 text ({exc.reason} at byte "
            f"{exc.start}); save it as a UTF-8 CSV file (schema: topp_human.pattern.io)."
        ) from None
    meta: dict[str, str] = {}
    header: list[str] | None = None
    body: list[tuple[int, list[str]]] = []
    for lineno, line in enumerate(text.splitlines(), start=1):
        stripped = line.strip()
        if not stripped:
            continue
        if stripped.startswith("#"):
            _parse_meta(stripped, lineno, meta, where)
            continue
        cells = next(csv.reader([line]))
        if header is None:
            header = [c.strip().lower() for c in cells]
        else:
            body.append((lineno, cells))
    if header is None:
        raise PatternError(f"{where}no header row found; the file has only comments.")
    columns = _resolve_columns(header, where)
    if not body:
        raise PatternError(f"{where}the file has a header but no data rows.")

    rows = [f"row {i + 1} (line {lineno})" for i, (lineno, _) in enumerate(body)]
    values = np.empty((len(body), len(header)))
    for i, (row, (_, cells)) in enumerate(zip(rows, body, strict=True)):
        if len(cells) != len(header):
            raise PatternError(
                f"{where}{row} has {len(cells)} cells but the header has {len(header)} "
                f"columns ({', '.join(header)}); every row needs one value per column."
            )
        for j, cell in enumerate(cells):
            values[i, j] = _parse_cell(cell, f"{where}{row}, column {header[j]!r}")

    if "right_toe_off_percent" not in meta:
        raise PatternError(
            f"{where}missing the required comment line '# right_toe_off_percent = <value>' "
            "(right toe-off in % of the gait cycle from right heel strike, about 60 in normal "
            "walking) above the header."
        )
    numbers = {key: float(meta[key]) for key in _META_NUMERIC if key in meta}
    toe_off = percent_event(numbers["right_toe_off_percent"], f"{where}right_toe_off_percent")
    heel_off = None
    if "right_heel_off_percent" in numbers:
        heel_off = percent_event(
            numbers["right_heel_off_percent"], f"{where}right_heel_off_percent"
        )

    si: dict[str, np.ndarray | None] = {key: None for key in (*_REQUIRED, *_OPTIONAL)}
    labels: dict[str, str] = {}
    for key, (col, unit) in columns.items():
        labels[key] = header[col]
        if key in ("hip_height", "forward_speed"):  # SI columns [m], [m/s]
            si[key] = values[:, col]
        elif unit is not None:
            si[key] = to_radians(values[:, col], unit, header[col], where)
    return build_pattern(
        values[:, columns["percent"][0]],
        si["hip"],
        si["knee"],
        si["ankle"],
        trunk=si["trunk"],
        foot=si["foot"],
        hip_height=si.get("hip_height"),
        forward_speed=si.get("forward_speed"),
        right_toe_off=toe_off,
        right_heel_off=heel_off,
        foot_is_relative=True,
        order=order,
        heel_off_threshold=heel_off_threshold,
        name=meta.get("name", path.stem),
        source=meta.get("source", f"user file {path}"),
        cycle_duration=numbers.get("cycle_duration_s"),
        speed=numbers.get("speed_m_per_s"),
        labels=labels,
        rows=rows,
        where=where,
    )


def _parse_meta(line: str, lineno: int, meta: dict[str, str], where: str) -> None:
    match = _META_RE.match(line)
    if match is None:
        return  # free comment
    key, value = match.group(1).lower(), match.group(2)
    if key not in _META_NUMERIC | _META_TEXT:
        logger.warning(
            "%sline %d: unknown field %r ignored (known: %s).",
            where,
            lineno,
            key,
            ", ".join(sorted(_META_NUMERIC | _META_TEXT)),
        )
        return
    if key in meta:
        raise PatternError(f"{where}line {lineno}: field {key!r} is given twice; keep one.")
    if key in _META_NUMERIC:
        try:
            number = float(value)
        except ValueError:
            number = float("nan")
        if not np.isfinite(number):
            raise PatternError(
                f"{where}line {lineno}: field {key!r} = {value!r} is not a finite number."
            )
    meta[key] = value


def _parse_cell(cell: str, where: str) -> float:
    text = cell.strip()
    if not text:
        raise PatternError(f"{where}: empty cell; every row needs a value in every column.")
    try:
        value = float(text)
    except ValueError:
        raise PatternError(f"{where}: {text!r} is not a number.") from None
    if not np.isfinite(value):
        raise PatternError(
            f"{where}: value {text!r} is not finite; fill the gap (e.g. by interpolation) or "
            "drop the row."
        )
    return value


def _resolve_columns(header: list[str], where: str) -> dict[str, tuple[int, str | None]]:
    """Map channel key -> (column index, angle unit or None) from the header names."""
    index: dict[str, int] = {}
    for j, name in enumerate(header):
        if name in index:
            raise PatternError(f"{where}column {name!r} appears twice in the header.")
        index[name] = j
    known = {_PERCENT, _HIP_HEIGHT, _FORWARD_SPEED}
    out: dict[str, tuple[int, str | None]] = {}
    missing = []
    if _PERCENT in index:
        out["percent"] = (index[_PERCENT], None)
    else:
        missing.append(_PERCENT)
    for key, base in (*_REQUIRED.items(), *_OPTIONAL.items()):
        names = {unit: f"{base}_{unit}" for unit in ("deg", "rad")}
        known.update(names.values())
        present = [unit for unit, n in names.items() if n in index]
        if len(present) == 2:
            raise PatternError(
                f"{where}both {names['deg']!r} and {names['rad']!r} are given; keep one."
            )
        if present:
            out[key] = (index[names[present[0]]], present[0])
        elif key in _REQUIRED:
            missing.append(f"{names['deg']} (or {names['rad']})")
    if _HIP_HEIGHT in index:
        out["hip_height"] = (index[_HIP_HEIGHT], None)
    if _FORWARD_SPEED in index:
        out["forward_speed"] = (index[_FORWARD_SPEED], None)
    unknown = [n for n in header if n not in known]
    if missing or unknown:
        parts = []
        if missing:
            parts.append(f"missing required column(s): {', '.join(missing)}")
        if unknown:
            parts.append(f"unknown column(s): {', '.join(repr(n) for n in unknown)}")
        raise PatternError(
            f"{where}{'; '.join(parts)}. The header has: {', '.join(header)}. Accepted columns: "
            f"{_PERCENT}, hip_flexion_deg, knee_flexion_deg, ankle_dorsiflexion_deg (required), "
            f"trunk_angle_deg, foot_angle_deg, {_HIP_HEIGHT}, {_FORWARD_SPEED} (optional); _rad "
            "instead of _deg for radians. Rename or remove the columns."
        )
    return out


def write_pattern_csv(pattern: GaitPattern, path: str | os.PathLike, n: int = 101) -> Path:
    """Write a pattern in the user CSV schema (a template for user patterns).

    The optional columns ``hip_height_m`` and ``forward_speed_m_s`` are written when the
    pattern has the channel.

    Parameters
    ----------
    pattern : GaitPattern
        Pattern to write.
    path : str or path-like
        Output file.
    n : int, optional
        Number of rows, evenly spaced from 0 % to 100 % inclusive (default 101, every 1 %).
        Must be at least ``2 * order + 2`` so that the file can be read back.

    Returns
    -------
    Path
        The path written.
    """
    order = max(s.order for s in pattern.channels.values())
    if isinstance(n, bool) or not isinstance(n, (int, np.integer)) or n < 2 * order + 2:
        raise ConfigError(
            f"write_pattern_csv: n must be an integer >= {2 * order + 2} (rows from 0 % to "
            f"100 % for an order-{order} pattern), got {n!r}."
        )
    percent = np.linspace(0.0, 100.0, int(n))
    phi = percent / 100.0
    columns = {
        "cycle_percent": percent,
        "hip_flexion_deg": np.degrees(pattern.hip(phi)),
        "knee_flexion_deg": np.degrees(pattern.knee(phi)),
        "ankle_dorsiflexion_deg": np.degrees(pattern.ankle(phi)),
        "trunk_angle_deg": np.degrees(pattern.trunk(phi)),
        "foot_angle_deg": np.degrees(pattern.foot(phi)),
    }
    if pattern.hip_height is not None:
        columns[_HIP_HEIGHT] = pattern.hip_height(phi)
    if pattern.forward_speed is not None:
        columns[_FORWARD_SPEED] = pattern.forward_speed(phi)

    def one_line(text: str) -> str:
        return " ".join(str(text).split())

    lines = [
        "# topp_human gait pattern (schema: see topp_human.pattern.io)",
        f"# name = {one_line(pattern.name)}",
        f"# source = {one_line(pattern.source)}",
        f"# right_toe_off_percent = {100.0 * pattern.right_toe_off:.10g}",
        f"# right_heel_off_percent = {100.0 * pattern.right_heel_off:.10g}",
    ]
    if pattern.cycle_duration is not None:
        lines.append(f"# cycle_duration_s = {pattern.cycle_duration:.10g}")
    if pattern.speed is not None:
        lines.append(f"# speed_m_per_s = {pattern.speed:.10g}")
    lines.append(",".join(columns))
    table = np.column_stack(list(columns.values()))
    lines.extend(",".join(f"{v:.10g}" for v in row) for row in table)
    path = Path(path)
    path.write_text("\n".join(lines) + "\n", encoding="utf-8")
    return path
