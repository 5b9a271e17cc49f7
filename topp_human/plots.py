"""Figures of a result, after the paper's Figs. 7-14 (matplotlib, an optional extra).

Every function draws from the :class:`~topp_human.Result`'s own arrays (nothing is re-solved)
and returns the matplotlib ``Figure`` (:func:`animation` and :func:`report` write files).
matplotlib is imported inside the functions: ``pip install "topp-human[plot]"``.

==========================  =============================================================
function                    figure
==========================  =============================================================
:func:`phase_plane`         ṡ(s), maximum velocity curve, switch points (Fig. 7)
:func:`joint_torques`       one joint of both legs against its limits (Figs. 8-11)
:func:`zmp`                 ZMP and the contact points (Fig. 12)
:func:`friction_use`        |F_x| / F_z of each foot against mu (Fig. 13)
:func:`saturation`          share of each phase each constraint binds (Fig. 14)
:func:`stick_figure`        a strip of stick figures of the step (Fig. 6)
:func:`no_step`             where a run without a step fails, on the path
:func:`torque_band`         the torques an ankle must give, against springs and solutions
:func:`animation`           animated GIF of the step in real time
:func:`report`              all of the above into a folder
:func:`sensitivity`         d speed / d ln capacity per capacity, split by phase
:func:`population`          speed per group and the constraints that limit the people
:func:`replay`              a :func:`topp_human.replay` against the trial and Winter 1991
==========================  =============================================================
"""

from __future__ import annotations

import logging
import pathlib
from types import MappingProxyType

import numpy as np

from .dynamics.model import STANDARD_GRAVITY
from .errors import ConfigError
from .glossary import describe
from .glossary import label as key_label
from .paper import PAPER
from .path import jet as J
from .pattern.reference import TRIAL_PATTERN, force_plate
from .solver.stride import STRIDE_SUFFIX

logger = logging.getLogger(__name__)

__all__ = [
    "CAMERAS",
    "FIGURE_FORMATS",
    "REPORT_FIGURES",
    "SATURATION_TOL",
    "TORQUE_SIGNS",
    "X_AXES",
    "animation",
    "animation_frames",
    "friction_ratio",
    "friction_use",
    "ground_reactions",
    "joint_torques",
    "no_step",
    "pattern",
    "pattern_reference",
    "phase_plane",
    "population",
    "replay",
    "report",
    "report_figures",
    "saturated_mask",
    "saturation",
    "sensitivity",
    "stick_figure",
    "stride_motion",
    "support_points",
    "torque_band",
    "x_values",
    "zmp",
]

_SIDES = (("r", "right (stance) leg"), ("l", "left leg"))

#: What the x axis of a figure over the step shows (``x_axis=``).
X_AXES = ("s", "percent", "time")

#: Sign convention of each joint's torque, as the y labels state it
#: (:mod:`topp_human.dynamics.conventions`: flexion and dorsiflexion positive).
TORQUE_SIGNS = MappingProxyType(
    {
        "hip": "+ flexion / − extension",
        "knee": "+ flexion / − extension",
        "ankle": "+ dorsiflexion / − plantarflexion",
        "toe": "+ toe extension (dorsiflexion) / − toe flexion",
    }
)

#: File formats :func:`report` writes (matplotlib's savefig formats).
FIGURE_FORMATS = ("png", "svg", "pdf")

#: What the x origin of every world-frame figure is (:class:`~topp_human.path.StepPath`).
X_ORIGIN = "x = 0: the stance (right) heel at its heel strike"


def _pyplot():
    try:
        import matplotlib

        matplotlib.use("Agg", force=False)
        import matplotlib.pyplot as plt
    except ImportError as exc:  # pragma: no cover - depends on the environment
        raise ConfigError('plotting needs matplotlib: pip install "topp-human[plot]"') from exc
    return plt


def _check_x_axis(x_axis) -> None:
    if x_axis not in X_AXES:
        raise ConfigError(
            f"x_axis = {x_axis!r} is not one of {X_AXES}: 's' (the path parameter), 'percent' "
            "(% of the step's or stride's duration) or 'time' (seconds)."
        )


def x_values(result, x_axis: str = "s") -> tuple[np.ndarray, str]:
    """The x coordinate of the result's grid points on a figure, and its axis label.

    Parameters
    ----------
    result : Result
    x_axis : {"s", "percent", "time"}
        ``"s"``: the path parameter ``result.s`` [-]; ``"percent"``: ``100 t / t[-1]``, the
        time in % of the step (of the stride for ``steps = 2``); ``"time"``: ``result.t`` [s].

    Returns
    -------
    x : ndarray, shape (N,)
    label : str
    """
    _check_x_axis(x_axis)
    unit = "stride" if getattr(result, "steps", 1) > 1 else "step"
    if x_axis == "s":
        return np.asarray(result.s), "path parameter s [-]"
    t = np.asarray(result.t)
    if x_axis == "percent":
        return 100.0 * t / t[-1], f"time [% of the {unit}]"
    return t, "time t [s]"


def _x_at(result, x_axis, s_values):
    x, _ = x_values(result, x_axis)
    return np.interp(np.asarray(s_values, dtype=float), result.s, x)


def _phase_marks(ax, result, x_axis="s", names=True):
    """Dotted phase boundaries (gid ``"phase:<name>"``, at each phase's start but the first)
    and the phase names at the top of the axes."""
    starts = _x_at(result, x_axis, [a for _, a, _ in result.phases])
    ends = _x_at(result, x_axis, [b for _, _, b in result.phases])
    for (name, _, _), x in zip(result.phases[1:], starts[1:], strict=True):
        ax.axvline(x, color="0.55", lw=0.8, ls=":", gid=f"phase:{name}", zorder=1)
    if names:
        for (name, _, _), a, b in zip(result.phases, starts, ends, strict=True):
            ax.text(0.5 * (a + b), 0.985, name, transform=ax.get_xaxis_transform(),
                    ha="center", va="top", fontsize=7, color="0.3", gid=f"phase-name:{name}",
                    zorder=6)  # fmt: skip


def _paper_marks(ax, result, x_axis="s"):
    """The paper's phase ends s_c1 and s_c2 (Fig. 7), on a one-step s axis only (gids
    ``"paper:s_c1"``, ``"paper:s_c2"``); returns whether they were drawn."""
    if x_axis != "s" or getattr(result, "steps", 1) != 1:
        return False

    for key in ("s_c1", "s_c2"):
        value = PAPER[f"{key} [-]"]
        ax.axvline(value, color="C4", lw=0.8, ls="--", alpha=0.7, gid=f"paper:{key}", zorder=1)
        ax.text(value, 0.02, f" paper {key}", transform=ax.get_xaxis_transform(), rotation=90,
                fontsize=6, color="C4", va="bottom")  # fmt: skip
    return True


def _paper_speed_text() -> str:
    return f"paper: {PAPER['speed, Anderson limits [km/h]']:g} km/h"


def _phase_lines(ax, result):
    _phase_marks(ax, result, "s", names=False)


def phase_plane(result, *, paper: bool = True):
    """ṡ(s) of the solution, the maximum velocity curve and the switch points (Fig. 7).

    Parameters
    ----------
    result : Result
    paper : bool, default True
        Draw the paper's phase ends s_c1 = 0.21 and s_c2 = 0.58 (one step) and state its speed.

    Returns
    -------
    matplotlib.figure.Figure
        One axes: ``lines[0]`` is ṡ against ``result.s``, ``lines[1]`` the maximum velocity
        curve.
    """
    plt = _pyplot()
    fig, ax = plt.subplots(figsize=(7, 4))
    ax.plot(result.s, result.sdot, color="C0", lw=1.6, label="time-optimal ṡ(s)")
    ax.plot(result.s, result.sdot_max, color="C3", lw=1.0, ls="--", label="maximum velocity curve")
    sw = np.asarray(result.switch_points)
    if sw.size:
        ax.plot(sw, np.interp(sw, result.s, result.sdot), "k^", ms=5, label="switch points")
    _phase_marks(ax, result, "s")
    top = float(np.max(result.sdot)) * 2.5
    ax.set_ylim(0.0, max(top, 1e-3))
    title = f"phase plane: {result.speed_text()}"
    if paper and _paper_marks(ax, result, "s"):
        title += f" ({_paper_speed_text()}, its phase ends dashed)"
    ax.set_title(title, fontsize=9)
    ax.set_xlabel("path parameter s [-]")
    ax.set_ylabel("ṡ [1/s]")
    ax.legend(loc="upper right", fontsize=8)
    fig.tight_layout()
    return fig


def _runs(mask):
    """(start, end) index pairs of the runs of True in a boolean array (end inclusive)."""
    m = np.concatenate([[False], np.asarray(mask, dtype=bool), [False]])
    d = np.diff(m.astype(int))
    return list(zip(np.flatnonzero(d == 1), np.flatnonzero(d == -1) - 1, strict=True))


#: A binding row's torque counts as on its limit within this share of ``1 + |limit|`` [-]
#: (the LP's rows hold to about 1e-7 of that scale, the tangent limits of the converged fixed
#: point match the exact ones to the same order).
SATURATION_TOL = 1e-5


def saturated_mask(result, joint: str, direction: str) -> np.ndarray:
    """Where a joint's torque is on a limit: a row of that joint and direction binds and the
    torque at the point is on the limit.

    ``result.active`` at a grid point lists the rows binding in the stage after the point and
    at the end of the stage before it, while ``result.torques`` holds the torque just after the
    point; where s̈ jumps (a switch, a phase boundary) a row of the stage before may bind with
    a torque that the point's own does not equal. Such points are not marked.

    Parameters
    ----------
    result : Result
    joint : str
        A joint name (``"ankle_r"``, ...).
    direction : {"max", "min"}
        ``"max"``: the rows ``torque:<joint>:max``, ``prosthesis:<joint>:max`` and
        ``prosthesis:<joint>:power_max``; ``"min"`` the same with ``min``.

    Returns
    -------
    ndarray of bool, shape (N,)
        True where one of the rows binds and ``|tau - limit| <= SATURATION_TOL (1 + |limit|)``
        with ``limit`` the column of ``result.torque_limits``.
    """
    keys = {f"torque:{joint}:{direction}", f"prosthesis:{joint}:{direction}",
            f"prosthesis:{joint}:power_{direction}"}  # fmt: skip
    binds = np.array([bool(keys.intersection(a)) for a in result.active])
    tau = np.asarray(result.torques[joint])
    limit = np.asarray(result.torque_limits[joint])[:, 1 if direction == "max" else 0]
    with np.errstate(invalid="ignore"):
        on = np.abs(tau - limit) <= SATURATION_TOL * (1.0 + np.abs(limit))
    return binds & on


def joint_torques(result, joint: str = "ankle", *, x_axis: str = "s", paper: bool = True):
    """Torque of one joint of both legs against its available minimum and maximum (Figs. 8-11).

    The range beyond each limit is shaded, drawn above the torque, so that a torque on its
    limit runs along the shaded band's edge; the spans where a limit binds (the row is active)
    are marked on the torque. Where the joint is not actuated (the toe joint while it is
    locked) the torque is not drawn, and the title says where it is.

    Parameters
    ----------
    result : Result
    joint : {"hip", "knee", "ankle", "toe"}
    x_axis : {"s", "percent", "time"}, default "s"
        See :func:`x_values`.
    paper : bool, default True
        Draw the paper's s_c1 and s_c2 (on a one-step s axis).

    Returns
    -------
    matplotlib.figure.Figure
        Two axes (right, left leg). In each, the lines with gid ``"torque:<joint>_<side>"``
        (``result.torques``), ``"limit:<joint>_<side>:max"`` and ``":min"`` (the columns of
        ``result.torque_limits``, NaN where unbounded or where the torque is not drawn),
        ``"saturated:<joint>_<side>:max"`` and ``":min"`` (the torque where
        :func:`saturated_mask`, NaN elsewhere; only where a limit binds) and the shaded bands
        ``"band:<joint>_<side>:max"`` / ``":min"``.
    """
    if joint not in ("hip", "knee", "ankle", "toe"):
        raise ConfigError(f"joint = {joint!r} is not one of 'hip', 'knee', 'ankle', 'toe'.")
    _check_x_axis(x_axis)
    plt = _pyplot()
    fig, axes = plt.subplots(1, 2, figsize=(10.5, 3.9), sharey=True)
    x, xlabel = x_values(result, x_axis)
    names = [f"{joint}_{side}" for side, _ in _SIDES]
    values = [result.torques[n] for n in names]
    limits = [  # where the joint is actuated and bounded (NaN elsewhere)
        np.where(
            np.isfinite(result.torque_limits[n]) & np.isfinite(tau)[:, None],
            result.torque_limits[n],
            np.nan,
        )
        for n, tau in zip(names, values, strict=True)
    ]
    data = np.concatenate([np.ravel(v) for v in values + limits])
    data = data[np.isfinite(data)]
    lo, hi = (float(data.min()), float(data.max())) if data.size else (-1.0, 1.0)
    pad = 0.12 * max(hi - lo, 1.0)
    ymin, ymax = lo - pad, hi + pad
    stride = getattr(result, "steps", 1) > 1
    for ax, (side, label), name, tau, lim in zip(axes, _SIDES, names, values, limits,
                                                 strict=True):  # fmt: skip
        ax.plot(x, tau, color="C0", lw=1.5, label="torque", gid=f"torque:{name}", zorder=2)
        for col, direction, edge, color in ((1, "max", ymax, "C3"), (0, "min", ymin, "C2")):
            bound = lim[:, col]
            word = "maximum" if direction == "max" else "minimum"
            ax.plot(x, bound, color=color, lw=0.9, label=f"available {word}",
                    gid=f"limit:{name}:{direction}", zorder=4)  # fmt: skip
            ok = np.isfinite(bound)
            if np.any(ok):
                ax.fill_between(
                    x,
                    bound,
                    edge,
                    where=ok,
                    color="0.45",
                    alpha=0.28,
                    lw=0,
                    zorder=3,
                    gid=f"band:{name}:{direction}",
                    label="beyond the limits" if direction == "max" else None,
                )
            hit = saturated_mask(result, name, direction) & np.isfinite(tau)
            if np.any(hit):
                ax.plot(
                    x,
                    np.where(hit, tau, np.nan),
                    color=color,
                    lw=3.5,
                    marker="o",
                    ms=2.5,
                    alpha=0.85,
                    zorder=5,
                    gid=f"saturated:{name}:{direction}",
                    label=f"on the {word} ({_share_text(result, hit)} of the time)",
                )
        _phase_marks(ax, result, x_axis)
        if paper:
            _paper_marks(ax, result, x_axis)
        if stride:  # a stride: each leg in stance in one step
            label = label.replace(" (stance)", "") + (" (stance in step 1)" if side == "r"
                                                      else " (stance in step 2)")  # fmt: skip
        title = f"{joint}, {label}"
        free = np.isfinite(tau)
        if not np.all(free):
            spans = ", ".join(f"[{result.s[a]:.2f}, {result.s[b]:.2f}]" for a, b in _runs(free))
            what = "free (actuated)" if joint == "toe" else "actuated"
            title += f"\ndrawn where the joint is {what}: s in {spans or 'nowhere'}"
        ax.set_title(title, fontsize=9)
        ax.set_xlabel(xlabel)
        ax.set_ylim(ymin, ymax)
        ax.legend(fontsize=7, loc="lower left")
    axes[0].set_ylabel(f"{joint} torque [N·m]\n{TORQUE_SIGNS[joint]}")
    fig.tight_layout()
    return fig


def _share_text(result, mask) -> str:
    """The share of the duration (the stages starting at the masked points) as ``"12 %"``."""
    dt = np.diff(np.asarray(result.t))
    share = float(np.sum(dt[np.asarray(mask)[:-1]]) / result.t[-1])
    return f"{100 * share:.0f} %"


def support_points(result, phase: str) -> tuple[str, ...]:
    """The contact landmarks of a phase of a result (its support's points).

    Parameters
    ----------
    result : Result
    phase : str
        A name of ``result.phases`` (``"DSP"``, ..., ``"SSP_FR_2"`` in a stride: step 2's
        contacts are step 1's mirrored).

    Returns
    -------
    tuple of str
        Landmark names, in the order of the phase's contact list.
    """

    base = phase[: -len(STRIDE_SUFFIX)] if phase.endswith(STRIDE_SUFFIX) else phase
    points = dict.fromkeys(p for p, _ in result.path.phase_spec(base).contacts)
    if base != phase:
        swap = {"r": "l", "l": "r"}
        return tuple(f"{p[:-1]}{swap[p[-1]]}" for p in points)
    return tuple(points)


_POINT_STYLE = {
    "heel": ("C1", "--"), "fore": ("C5", (0, (1, 2))), "hind": ("C6", (0, (1, 2))),
    "toepad": ("C7", (0, (1, 2))), "toe": ("C2", "-."), "tip": ("C4", ":"),
}  # fmt: skip


def zmp(result, *, x_axis: str = "s", paper: bool = True):
    """The zero-moment point inside the support region (Fig. 12).

    Over each whole phase the support region (between the phase's contact points: the front
    heel and the rear toe in double support, the stance heel and toe joint in SSP_FF, the
    stance toe joint and tip in SSP_FR) is shaded and its contact points drawn, whether or not
    they carry load at that instant.

    Parameters
    ----------
    result : Result
    x_axis : {"s", "percent", "time"}, default "s"
    paper : bool, default True
        Draw the paper's s_c1 and s_c2 (on a one-step s axis).

    Returns
    -------
    matplotlib.figure.Figure
        One axes: ``lines[0]`` (gid ``"zmp"``) is ``result.zmp``; per phase, the shaded region
        (gid ``"support@<phase>"``) and one line per contact point (gid
        ``"edge:<point>@<phase>"``, ``result.landmarks[point][:, 0]`` over the phase's grid
        points). The legend lists only what is drawn.
    """
    _check_x_axis(x_axis)
    plt = _pyplot()
    fig, ax = plt.subplots(figsize=(7.5, 4.8))
    x, xlabel = x_values(result, x_axis)
    ax.plot(x, result.zmp, color="C0", lw=1.6, label="ZMP", gid="zmp", zorder=4)
    labelled = set()

    stride = getattr(result, "steps", 1) > 1
    for name, a, b in result.phases:
        idx = np.flatnonzero((result.s >= a - 1e-12) & (result.s <= b + 1e-12))
        points = support_points(result, name)
        xs = np.stack([result.landmarks[p][idx, 0] for p in points])
        ax.fill_between(x[idx], xs.min(axis=0), xs.max(axis=0), color="C2", alpha=0.18, lw=0,
                        gid=f"support@{name}", zorder=1,
                        label=None if "support" in labelled else "support region")  # fmt: skip
        labelled.add("support")
        for p in points:
            kind = p.rsplit("_", 1)[0]
            color, ls = _POINT_STYLE.get(kind, ("0.4", "--"))
            leg = describe(f"zmp:{p}", stride).split(" unloaded")[0]
            key = f"{leg} ({p})"
            ax.plot(x[idx], result.landmarks[p][idx, 0], color=color, ls=ls, lw=0.9,
                    gid=f"edge:{p}@{name}", zorder=2,
                    label=None if key in labelled else key)  # fmt: skip
            labelled.add(key)
    _phase_marks(ax, result, x_axis)
    if paper:
        _paper_marks(ax, result, x_axis)
    ax.set_xlabel(xlabel)
    ax.set_ylabel(f"x [m]\n({X_ORIGIN})", fontsize=8)
    ax.set_title("ZMP and the support region (Fig. 12)", fontsize=9)
    ax.legend(fontsize=7, ncol=3, loc="upper center", bbox_to_anchor=(0.5, -0.2))
    fig.tight_layout()
    return fig


def replay(rep):
    """A replay against its references, over the gait phase (:func:`topp_human.replay`).

    Four panels against the right leg's gait phase [% of the cycle], the phase boundaries
    dotted: the horizontal and the vertical whole-body ground reaction [BW], model (solid)
    against the trial's force plate (dashed); the whole-body CoP [m] with the support shaded
    and the trial's right-foot CoP (measured from its heel strike point, the model's right heel
    at s = 0: its own foot, not scaled); the right leg's hip, knee and ankle torques [N·m/kg]
    against Winter 1991's moments (dashed; flexion and dorsiflexion positive).

    Parameters
    ----------
    rep : Replay

    Returns
    -------
    matplotlib.figure.Figure
    """
    plt = _pyplot()
    fig, axes = plt.subplots(4, 1, figsize=(7.5, 10), sharex=True)
    pct = 100.0 * rep.phi
    ref = rep.reference_grf_bw
    for ax, k, label in ((axes[0], 0, "horizontal"), (axes[1], 1, "vertical")):
        ax.plot(pct, rep.grf_bw[:, k], color="C0", lw=1.5, label="model (Newton-Euler)")
        ax.plot(pct, ref[:, k], color="k", lw=1.0, ls="--", label="trial (force plate)")
        ax.set_ylabel(f"{label} GRF [BW]")
        ax.legend(fontsize=7, loc="best")
    ax = axes[2]
    ax.fill_between(pct, rep.support[:, 0], rep.support[:, 1], color="C2", alpha=0.25,
                    label="support")  # fmt: skip
    ax.plot(pct, rep.cop, color="C0", lw=1.5, label="CoP, model")
    ax.plot(pct, rep.reference_cop_r, color="k", lw=1.0, ls="--", label="CoP, trial right foot")
    ax.set_ylabel("x [m]")
    ax.legend(fontsize=7, loc="best")
    ax = axes[3]
    for color, joint in zip(("C0", "C1", "C3"), rep.reference_moments, strict=True):
        name = joint.split("_")[0]
        ax.plot(pct, rep.torques_per_kg[joint], color=color, lw=1.5, label=f"{name}, model")
        ax.plot(pct, rep.reference_moments[joint], color=color, lw=1.0, ls="--",
                label=f"{name}, Winter 1991")  # fmt: skip
    ax.set_ylabel("right leg torque [N·m/kg]")
    ax.legend(fontsize=7, ncol=3, loc="best")
    ax.set_xlabel("right leg's gait phase [% of the cycle]")
    starts = rep.path.gait_phase(np.array([a for _, a, _ in rep.phases[1:]]))
    for ax in axes:
        for x in 100.0 * starts:
            ax.axvline(x, color="0.6", lw=0.8, ls=":")
        ax.axhline(0.0, color="0.85", lw=0.6)
    names = [n for n, _, _ in rep.phases]
    edges = np.concatenate([[0.0], 100.0 * starts, [100.0 * rep.phi[-1]]])
    for name, a, b in zip(names, edges[:-1], edges[1:], strict=True):
        axes[0].text(0.5 * (a + b), 1.02, name, transform=axes[0].get_xaxis_transform(),
                     ha="center", fontsize=8)  # fmt: skip
    law = "recorded law" if rep.time_law == "recorded" else "solution's law"
    scale = "" if rep.time_scale == 1.0 else f" slowed by {rep.time_scale:g}"
    fig.suptitle(f"replay at the {law}{scale}", fontsize=10)
    fig.tight_layout()
    return fig


def saturation(result, *, paper: bool = True):
    """Share of each phase's duration, and of the whole step's, during which each constraint
    binds (Fig. 14), sorted by the whole-step share.

    Parameters
    ----------
    result : Result
    paper : bool, default True
        State the paper's ranking (the stance ankle first, the ZMP second) in the title.

    Returns
    -------
    matplotlib.figure.Figure
        One axes of horizontal bars, one row per constraint key, the largest whole-step share
        on top; each bar's gid is ``"<phase>|<key>"`` (width: ``100 *
        result.saturation[phase][key]`` [%]) or ``"step|<key>"`` (width: ``100 *
        result.step_saturation()[key]``, the phases' shares weighted by their durations). The
        tick labels are :func:`topp_human.glossary.label` of the keys.
    """

    plt = _pyplot()
    step = result.step_saturation()
    names = list(step)  # largest whole-step share first
    phases = list(result.saturation)
    stride = getattr(result, "steps", 1) > 1
    groups = [*phases, "step"]
    fig, ax = plt.subplots(figsize=(12, max(2.8, 0.42 * len(names) * len(groups) / 4 + 1.4)))
    height = 0.8 / len(groups)
    y = np.arange(len(names), dtype=float)
    for j, group in enumerate(groups):
        if group == "step":
            widths = [100 * step[n] for n in names]
            style = {"color": "0.2", "label": "whole step" if not stride else "whole stride"}
        else:
            widths = [100 * result.saturation[group].get(n, 0.0) for n in names]
            style = {"color": f"C{j}", "label": group}
        bars = ax.barh(y + (j - (len(groups) - 1) / 2) * height, widths, height=height, **style)
        for bar, n in zip(bars, names, strict=True):
            bar.set_gid(f"{group}|{n}")
    ax.set_yticks(y, [key_label(n, stride) for n in names], fontsize=8)
    ax.invert_yaxis()
    ax.set_xlabel("share of the duration during which the constraint binds [%]")
    ax.set_xlim(0.0, 105.0)
    title = "binding constraints (Fig. 14), sorted by their share of the whole step"
    if paper:
        title += "\npaper: the stance ankle binds longest, the ZMP second"
    ax.set_title(title, fontsize=9)
    ax.legend(fontsize=8, loc="lower right")
    fig.tight_layout()
    return fig


# --------------------------------------------------------------------------------------------
# Friction use (Fig. 13)
# --------------------------------------------------------------------------------------------

#: Every contact point of each foot: heel, toe joint, toe tip and the sole patches' edges
#: (``fore``, ``hind``, ``toepad``; :data:`topp_human.result.CONTACT_POINTS`).
_FOOT_POINTS = {
    side: tuple(f"{p}_{side}" for p in ("heel", "fore", "hind", "toe", "toepad", "tip"))
    for side in ("r", "l")
}


def friction_ratio(result) -> dict:
    """Friction use ``|sum F_x| / sum F_z`` of each foot at every grid point.

    Parameters
    ----------
    result : Result

    Returns
    -------
    dict of {"r", "l"} to ndarray, shape (N,)
        Ratio [-] of the foot's tangential to normal ground force (sums over its heel, toe
        joint, toe tip and sole-patch edge contacts); NaN where the foot carries less than
        0.1 % of the largest total normal force (off the ground). The friction rows impose
        ratio <= mu.
    """
    forces = result.contact_forces
    fz = {side: sum(forces[p][:, 1] for p in pts) for side, pts in _FOOT_POINTS.items()}
    fx = {side: sum(forces[p][:, 0] for p in pts) for side, pts in _FOOT_POINTS.items()}
    total = np.max(np.abs(fz["r"] + fz["l"]))
    out = {}
    for side in ("r", "l"):
        on = fz[side] > 1e-3 * total
        out[side] = np.where(on, np.abs(fx[side]) / np.where(on, fz[side], 1.0), np.nan)
    return out


def friction_use(result, *, x_axis: str = "s", paper: bool = True):
    """Friction use ``|F_x| / F_z`` of each foot against the friction coefficient (Fig. 13).

    Parameters
    ----------
    result : Result
    x_axis : {"s", "percent", "time"}, default "s"
    paper : bool, default True
        Draw the paper's s_c1 and s_c2 (on a one-step s axis).

    Returns
    -------
    matplotlib.figure.Figure
        Two axes (right, left foot); in each, ``lines[0]`` is :func:`friction_ratio` against
        the x values (:func:`x_values`) and ``lines[1]`` the coefficient mu of
        ``result.settings`` (absent when the solve had no friction limit).
    """
    _check_x_axis(x_axis)
    plt = _pyplot()
    ratio = friction_ratio(result)
    mu = result.settings.get("friction")
    x, xlabel = x_values(result, x_axis)
    fig, axes = plt.subplots(1, 2, figsize=(10, 3.6), sharey=True)
    for ax, (side, label) in zip(axes, _SIDES, strict=True):
        ax.plot(x, ratio[side], color="C0", lw=1.5, label="|Fx| / Fz")
        if mu is not None:
            ax.plot(x, np.full(x.shape, float(mu)), color="C3", lw=0.9, ls=":")
            ax.lines[-1].set_label(f"μ = {mu:g}")
        _phase_marks(ax, result, x_axis)
        if paper:
            _paper_marks(ax, result, x_axis)
        ax.set_title(f"friction use, {label.replace('leg', 'foot')}", fontsize=9)
        ax.set_xlabel(xlabel)
    axes[0].set_ylabel("|Fx| / Fz [-]")
    axes[0].set_ylim(bottom=0.0)
    axes[0].legend(fontsize=8)
    fig.tight_layout()
    return fig


# --------------------------------------------------------------------------------------------
# Stick figures and animation
# --------------------------------------------------------------------------------------------

#: Polylines of the stick figure: name to landmark names.
CHAINS = {
    "trunk": ("hip", "shoulder"),
    "leg_r": ("hip", "knee_r", "ankle_r", "heel_r", "toe_r", "tip_r"),
    "foot_r": ("ankle_r", "toe_r"),
    "leg_l": ("hip", "knee_l", "ankle_l", "heel_l", "toe_l", "tip_l"),
    "foot_l": ("ankle_l", "toe_l"),
}
_CHAIN_STYLE = {
    "trunk": {"color": "k", "lw": 2.0},
    "leg_r": {"color": "C0", "lw": 1.5},
    "foot_r": {"color": "C0", "lw": 1.0},
    "leg_l": {"color": "C1", "lw": 1.5},
    "foot_l": {"color": "C1", "lw": 1.0},
}


def _chain_xy(landmarks, chain, i):
    pts = np.array([landmarks[p][i] for p in CHAINS[chain]])
    return pts[:, 0], pts[:, 1]


def _check_strip(n, spacing) -> None:
    if isinstance(n, bool) or not isinstance(n, (int, np.integer)) or not 2 <= n <= 100:
        raise ConfigError(f"n = {n!r} must be an integer in [2, 100] (number of figures).")
    if not np.isfinite(spacing) or spacing < 0:
        raise ConfigError(f"spacing = {spacing!r} must be a length >= 0 [m].")


def _strip(lm, frames, spacing, labels, gid, red=None, height_in=3.4, rotate=False):
    """Stick figures at the rows ``frames`` of the landmark arrays ``lm``, the k-th shifted by
    k × spacing and labelled ``labels[k]``, its lines' gids ``gid(chain, k)``; figure ``red``
    (an index into frames) drawn in red. Returns (fig, ax) with the ground line and axes set."""
    plt = _pyplot()
    xs = np.concatenate([lm[p][:, 0] for p in lm])
    shift = spacing * (len(frames) - 1)
    width = float(np.ptp(xs)) + shift + 0.2
    height = float(np.max(lm["shoulder"][:, 1])) + 0.15
    fig, ax = plt.subplots(figsize=(min(max(1.5 + 2.6 * width / height, 7.0), 30.0), height_in))
    for k, i in enumerate(frames):
        hot = k == red
        for chain, style in _CHAIN_STYLE.items():
            x, z = _chain_xy(lm, chain, i)
            (line,) = ax.plot(
                x + k * spacing,
                z,
                **(dict(style, color="C3", lw=style["lw"] + 0.8) if hot else style),
            )
            line.set_gid(gid(chain, k))
        ax.text(
            lm["shoulder"][i, 0] + k * spacing,
            lm["shoulder"][i, 1] + 0.05,
            labels[k],
            ha="center",
            va="bottom",
            fontsize=6 if rotate else 7,
            rotation=90 if rotate else 0,
            color="C3" if hot else "k",
        )
    (ground,) = ax.plot(
        [float(xs.min()) - 0.1, float(xs.max()) + shift + 0.1], [0.0, 0.0], color="0.5", lw=1.0
    )
    ground.set_gid("ground")
    ax.set_aspect("equal")
    ax.set_ylim(top=float(np.max(lm["shoulder"][:, 1])) + (0.42 if rotate else 0.15))
    if spacing > 0:
        ax.set_xlabel(f"x [m] ({X_ORIGIN}); figure k drawn k × {spacing:g} m further forward")
    else:
        ax.set_xlabel(f"x [m] ({X_ORIGIN})")
    ax.set_ylabel("z [m]")
    return fig, ax


def stick_figure(result, n: int = 8, spacing: float = 0.0, *, paper: bool = True):
    """``n`` stick figures of the step (of the stride), equally spaced in time, in the world's
    x (cf. Fig. 6), each labelled with its time and phase; below the ground, the hip's travel
    over each phase.

    Parameters
    ----------
    result : Result
    n : int, default 8
        Number of figures, in [2, 100]; each is drawn at the grid point closest to
        ``k * t[-1] / (n - 1)``.
    spacing : float, default 0
        Extra horizontal offset [m] between consecutive figures: 0 draws every figure where
        the body is (physical x); a positive spacing pulls them apart, and the x label says
        by how much.
    paper : bool, default True
        State the paper's speed in the title.

    Returns
    -------
    matplotlib.figure.Figure
        One axes; every body line has the gid ``"<chain>@<i>"`` with chain a key of
        :data:`CHAINS` and i the grid index, and data
        ``result.landmarks[...][i] + (k * spacing, 0)``; the ground line has the gid
        ``"ground"``; with ``spacing = 0`` each phase's hip travel is a bar under the ground
        (gid ``"phase-bar:<phase>"``, from the hip's x at the phase's start to its end).
    """
    _check_strip(n, spacing)
    times = np.linspace(0.0, float(result.t[-1]), int(n))
    idx = np.abs(result.t[:, None] - times[None, :]).argmin(axis=0)
    starts = np.array([a for _, a, _ in result.phases])
    phase_of = [result.phases[int(np.searchsorted(starts, result.s[i], side="right")) - 1][0]
                for i in idx]  # fmt: skip
    fig, ax = _strip(
        result.landmarks,
        idx,
        spacing,
        [f"{result.t[i]:.2f} s {ph}" for i, ph in zip(idx, phase_of, strict=True)],
        lambda chain, k: f"{chain}@{int(idx[k])}",
        height_in=4.2,
        rotate=spacing == 0,
    )
    if spacing == 0:
        hip = result.landmarks["hip"][:, 0]
        for j, (name, a, b) in enumerate(result.phases):
            xa, xb = np.interp([a, b], result.s, hip)
            ax.fill_between([xa, xb], -0.06, -0.02, color=f"C{j % 3 + 2}", alpha=0.5, lw=0,
                            gid=f"phase-bar:{name}")  # fmt: skip
            ax.text(0.5 * (xa + xb), -0.04, name, ha="center", va="center", fontsize=7)
        ax.text(float(hip.min()), -0.09, "hip's travel per phase", fontsize=6, va="top")
        ax.set_ylim(bottom=-0.14)
    unit = "stride" if getattr(result, "steps", 1) > 1 else "step"
    title = (
        f"the {unit}: {result.speed_text()}, step time {result.step_time:.3f} s\n"
        "(blue: right / stance leg, orange: left leg)"
    )
    if paper:
        title += f"; {_paper_speed_text()}"
    ax.set_title(title, fontsize=9)
    fig.tight_layout()
    return fig


def no_step(path, err, n: int = 9, spacing: float = 0.5):
    """Where a step fails: stick figures of the prescribed path, the bottleneck in red.

    For a run without a step (an :class:`~topp_human.errors.InfeasibleError`) there is no
    motion in time, only the path: ``n`` configurations equally spaced in s, and the one at
    the bottleneck ``err.s`` drawn in red, with the phase and the binding constraints in the
    title.

    Parameters
    ----------
    path : StepPath
    err : InfeasibleError
    n : int, default 9
        Number of figures along the path, in [2, 100].
    spacing : float, default 0.5
        Extra horizontal offset [m] between consecutive figures.

    Returns
    -------
    matplotlib.figure.Figure
        One axes; body lines have the gid ``"<chain>@s=<s>"`` (``"bottleneck:<chain>"`` for
        the red one), the ground line ``"ground"``.
    """
    _check_strip(n, spacing)
    s_b = err.s
    s = np.linspace(0.0, 1.0, int(n))
    if s_b is not None and not np.any(s == float(s_b)):
        s = np.sort(np.append(s, float(s_b)))
    red = None if s_b is None else int(np.flatnonzero(s == float(s_b))[0])
    fig, ax = _strip(
        path.landmarks(s),
        range(s.size),
        spacing,
        [f"s = {sk:.3f}" for sk in s],
        lambda chain, k: f"bottleneck:{chain}" if k == red else f"{chain}@s={s[k]:.4f}",
        red=red,
        height_in=3.6,
    )
    binding = list(err.binding)
    where = "" if s_b is None else f" at s = {float(s_b):.4f}"
    phase = err.phase
    title = f"no step: bottleneck{where}" + (f" in {phase}" if phase else "")
    if binding:
        title += "\nbinding: " + "\n".join(key_label(str(b)) for b in binding[:3])
        if len(binding) > 3:
            title += f"\nand {len(binding) - 3} more"
    ax.set_title(title, fontsize=9)
    fig.tight_layout()
    return fig


def torque_band(band, results=(), springs=()):
    """An ankle's torque band (:func:`~topp_human.solver.band.ankle_torque_band`) against
    solutions' torques and passive springs' laws.

    Parameters
    ----------
    band : TorqueBand
    results : sequence of (str, Result)
        Labelled solutions whose torque of ``band.joint`` is drawn (on the band's grid: same
        options).
    springs : sequence of (str, float, float)
        ``(label, stiffness [N·m/rad], neutral [rad])``: the law ``-k (theta - theta_0)`` at the
        path's ankle angles.

    Returns
    -------
    matplotlib.figure.Figure
        One axes: the band for a torque fixed by the state (gid ``"band"``, ``lo`` to ``hi``),
        the hull of the stages' own bounds on either side of each point (gid ``"hull"``: a
        device's torque may jump at a point where s̈ jumps), each result
        (``"result:<label>"``), each spring (``"spring:<label>"``).
    """
    plt = _pyplot()
    fig, ax = plt.subplots(figsize=(7.5, 3.8))
    with np.errstate(invalid="ignore"):
        sides = np.stack([band.before, band.after])
        sides = np.where(np.isfinite(sides), sides, np.nan)
        hull_lo, hull_hi = np.nanmin(sides[:, :, 0], axis=0), np.nanmax(sides[:, :, 1], axis=0)
    lo = np.where(np.isfinite(band.lo), band.lo, np.nan)
    hi = np.where(np.isfinite(band.hi), band.hi, np.nan)
    empty = lo > hi
    ax.fill_between(band.s, hull_lo, hull_hi, color="0.9", gid="hull",
                    label="any device (the stage before or after a point)")  # fmt: skip
    ax.fill_between(band.s, lo, np.maximum(hi, lo), color="0.72", gid="band",
                    label="a torque fixed by the state (a passive ankle)")  # fmt: skip
    if np.any(empty):
        ax.plot(band.s[empty], 0.5 * (lo + hi)[empty], "rx", label="band empty", gid="empty")
    for label, res in results:
        ax.plot(res.s, res.torques[band.joint], lw=1.5, label=label, gid=f"result:{label}")
    for label, k, neutral in springs:
        ax.plot(band.s, -k * (band.theta - neutral), "--", lw=1.2, label=label,
                gid=f"spring:{label}")  # fmt: skip
    for _, a, _b in band.phases[1:]:
        ax.axvline(a, color="0.6", lw=0.6, ls=":")
    ax.set_xlabel("s [-]")
    ax.set_ylabel(f"{band.joint} torque [N·m] (dorsiflexion +)")
    ax.legend(fontsize=7, loc="lower left")
    fig.tight_layout()
    return fig


def stride_motion(result) -> tuple[np.ndarray, dict]:
    """The landmarks over a stride: the step, then its mirror advanced by the step length.

    A one-step result's step 2 is step 1 with the legs exchanged (its left leg does what the
    right did) and every point moved forward by the step length D_s,
    ``lm_2[p](t) = lm[mirror(p)](t) + (D_s, 0)`` at time ``T + t``; a stride result
    (``steps = 2``) is returned as it is. The legs keep their physical names.

    Parameters
    ----------
    result : Result

    Returns
    -------
    t : ndarray, shape (M,)
        Time over the stride [s], from 0 to the stride's duration.
    landmarks : dict of str to ndarray, shape (M, 2)
        World (x, z) of every landmark [m].
    """
    t = np.asarray(result.t)
    lm = {p: np.asarray(v) for p, v in result.landmarks.items()}
    if getattr(result, "steps", 1) > 1:
        return t, lm
    shift = np.array([result.path.step_length, 0.0])

    def mirror(p):
        return p[:-1] + {"r": "l", "l": "r"}[p[-1]] if p.endswith(("_r", "_l")) else p

    t2 = np.concatenate([t, t[-1] + t[1:]])
    out = {p: np.concatenate([v, lm[mirror(p)][1:] + shift]) for p, v in lm.items()}
    return t2, out


def animation_frames(result, fps: float = 25.0, *, stride: bool = True) -> np.ndarray:
    """Times of the animation's frames [s], shape (F,): ``0, 1/fps, ...`` while ``t < T_u``,
    with T_u the stride's duration (``stride=True``; :func:`stride_motion`) or the step's
    (``stride=False``). The unit's end is not a frame: it is the next loop's first frame."""
    duration = float(stride_motion(result)[0][-1]) if stride else float(result.t[-1])
    n = int(np.ceil(duration * fps - 1e-9))
    return np.arange(max(n, 1)) / fps


#: Camera modes of :func:`animation`.
CAMERAS = ("follow", "fixed")


def animation(
    result,
    path,
    *,
    fps: float = 25.0,
    dpi: int = 80,
    stride: bool = True,
    camera: str = "follow",
):
    """Animated GIF of the walk in real time (matplotlib's PillowWriter).

    Frame k shows the body at ``t = k / fps`` [s] (:func:`animation_frames`), the landmarks
    interpolated linearly in time; each frame lasts ``1 / fps`` s, so the GIF plays at the
    walk's own speed. Over a stride (the default) the motion is periodic: the right leg is
    blue and the left orange in both steps, and the loop closes without a jump.

    Parameters
    ----------
    result : Result
    path : str or path-like
        Output file (``.gif``).
    fps : float, default 25
        Frames per second, in [1, 100].
    dpi : int, default 80
    stride : bool, default True
        Animate the stride (:func:`stride_motion`); False: the step alone (it loops with a
        jump back and the legs exchanged).
    camera : {"follow", "fixed"}, default "follow"
        ``"follow"``: the view moves forward at the average speed v, so x on the figure is
        ``x - v t`` and the ground's marks (every eighth of the unit's travel) move backward;
        ``"fixed"``: the world's x (the figure walks across the view and jumps back at the
        loop).

    Returns
    -------
    pathlib.Path
        The file written; it has ``len(animation_frames(result, fps, stride=stride))`` frames.
    """
    if isinstance(fps, bool) or not isinstance(fps, (int, float)) or not 1 <= fps <= 100:
        raise ConfigError(f"fps = {fps!r} must be a number in [1, 100] [frames/s].")
    if camera not in CAMERAS:
        raise ConfigError(f"camera = {camera!r} is not one of {CAMERAS}.")
    plt = _pyplot()
    from matplotlib.animation import FuncAnimation, PillowWriter

    path = pathlib.Path(path)
    times = animation_frames(result, fps, stride=stride)
    t_all, lm_all = stride_motion(result) if stride else (result.t, result.landmarks)
    t_all = np.asarray(t_all)
    travel = float(lm_all["hip"][-1, 0] - lm_all["hip"][0, 0])
    speed = travel / float(t_all[-1])
    offset = speed * times if camera == "follow" else np.zeros_like(times)
    lm = {
        p: np.stack(
            [np.interp(times, t_all, v[:, 0]) - offset, np.interp(times, t_all, v[:, 1])], 1
        )  # fmt: skip
        for p, v in lm_all.items()
    }
    xs = np.concatenate([v[:, 0] for v in lm.values()])
    zs = np.concatenate([v[:, 1] for v in lm_all.values()])
    x0, x1 = float(xs.min()) - 0.1, float(xs.max()) + 0.1
    fig, ax = plt.subplots(figsize=(6, 4))
    ax.plot([x0, x1], [0.0, 0.0], color="0.5", lw=1.0)
    spacing = travel / 8.0 if travel > 0 else 0.1
    marks = np.arange(np.floor((x0 - travel) / spacing), np.ceil((x1 + travel) / spacing) + 1)
    (ticks,) = ax.plot([], [], "|", color="0.5", ms=6)
    lines = {c: ax.plot([], [], **style)[0] for c, style in _CHAIN_STYLE.items()}
    label = ax.text(0.02, 0.95, "", transform=ax.transAxes, fontsize=9, va="top")
    ax.set_xlim(x0, x1)
    ax.set_ylim(min(zs.min(), 0.0) - 0.05, zs.max() + 0.1)
    ax.set_aspect("equal")
    ax.set_xlabel(f"x - v t [m] (view moving at v = {speed:.3f} m/s)" if camera == "follow"
                  else f"x [m] ({X_ORIGIN})")  # fmt: skip
    ax.set_ylabel("z [m]")
    ax.set_title(f"{result.speed_text()}, step time {result.step_time:.3f} s "
                 "(blue: right leg, orange: left leg)", fontsize=8)  # fmt: skip

    def draw(k):
        for chain, line in lines.items():
            line.set_data(*_chain_xy(lm, chain, k))
        xm = marks * spacing - offset[k]
        shown = xm[(xm >= x0) & (xm <= x1)]
        ticks.set_data(shown, np.zeros_like(shown))
        label.set_text(f"t = {times[k]:.3f} s")
        return [*lines.values(), ticks, label]

    anim = FuncAnimation(fig, draw, frames=len(times), blit=False)
    anim.save(str(path), writer=PillowWriter(fps=fps), dpi=dpi)
    plt.close(fig)
    logger.info("wrote %s (%d frames at %g fps)", path, len(times), fps)
    return path


# --------------------------------------------------------------------------------------------
# All figures
# --------------------------------------------------------------------------------------------


def _gait_phase(result) -> np.ndarray:
    """The right leg's gait phase at every grid point [cycle fraction], step 2 of a stride
    half a cycle on."""
    s = np.asarray(result.s)
    first = s <= 1.0
    phi = np.empty(s.size)
    phi[first] = result.path.gait_phase(s[first])
    if not np.all(first):
        phi[~first] = result.path.gait_phase(s[~first] - 1.0) + 0.5
    return phi


def pattern_reference(result) -> dict:
    """The pattern's angles at the gait phase the result's path shows at each grid point.

    Parameters
    ----------
    result : Result

    Returns
    -------
    dict of str to ndarray, shape (N,)
        ``"hip_r"``, ``"knee_r"``, ``"ankle_r"`` and the left leg's (half a cycle later), the
        anatomical angles the path follows (the hip: the pattern's thigh angle from the
        model's trunk, or the recorded hip, as the path's ``hip_reference``), and ``"trunk"``,
        the pattern's absolute trunk angle [rad], and ``"trunk (half-cycle part)"``, its
        half-cycle-periodic part (what a step that is the mirror of the next can follow).
    """

    phi = _gait_phase(result)
    model = result.path.model
    pj = J.variable(phi)
    out = {f"{j}_{side}": np.asarray(model.reference(j, side, pj).v, dtype=float)
           for j in ("hip", "knee", "ankle") for side in "rl"}  # fmt: skip
    trunk = result.path.pattern.channels["trunk"]
    out["trunk"] = np.asarray(trunk(phi), dtype=float)
    out["trunk (half-cycle part)"] = np.asarray(trunk.even()(phi), dtype=float)
    return out


def pattern(result, *, x_axis: str = "s", paper: bool = True):
    """The joint angles of the path against its gait pattern (the paper's Figs. 2 and 6).

    Four axes, hip, knee and ankle of both legs (path solid, pattern dashed; right leg blue,
    left orange) and the trunk's absolute angle, in degrees (flexion and dorsiflexion
    positive; the trunk counter-clockwise from the forward horizontal).

    Parameters
    ----------
    result : Result
    x_axis : {"s", "percent", "time"}, default "s"
    paper : bool, default True
        Draw the paper's s_c1 and s_c2 (on a one-step s axis).

    Returns
    -------
    matplotlib.figure.Figure
        Lines with gids ``"path:<joint>_<side>"`` (``degrees(result.joint_angles[...])``),
        ``"pattern:<joint>_<side>"`` (:func:`pattern_reference`), ``"path:trunk"`` and
        ``"pattern:trunk"``.
    """
    _check_x_axis(x_axis)
    plt = _pyplot()
    x, xlabel = x_values(result, x_axis)
    ref = pattern_reference(result)
    fig, axes = plt.subplots(4, 1, figsize=(7.5, 9), sharex=True)
    for ax, joint in zip(axes[:3], ("hip", "knee", "ankle"), strict=True):
        for side, color in (("r", "C0"), ("l", "C1")):
            name = f"{joint}_{side}"
            leg = "right" if side == "r" else "left"
            ax.plot(x, np.degrees(result.joint_angles[name]), color=color, lw=1.5,
                    label=f"{leg}, path", gid=f"path:{name}")  # fmt: skip
            ax.plot(x, np.degrees(ref[name]), color=color, lw=1.0, ls="--",
                    label=f"{leg}, pattern", gid=f"pattern:{name}")  # fmt: skip
        sign = TORQUE_SIGNS[joint].replace("+ ", "+ ").replace("− ", "− ")
        ax.set_ylabel(f"{joint} [deg]\n{sign}", fontsize=8)
    ax = axes[3]
    ax.plot(x, np.degrees(result.links["trunk"]["angle"]), color="k", lw=1.5, label="path",
            gid="path:trunk")  # fmt: skip
    ax.plot(x, np.degrees(ref["trunk"]), color="k", lw=1.0, ls="--", label="pattern",
            gid="pattern:trunk")  # fmt: skip
    ax.plot(x, np.degrees(ref["trunk (half-cycle part)"]), color="0.4", lw=1.0, ls=":",
            label="pattern's half-cycle part (what mirrored steps can follow)",
            gid="pattern:trunk (half-cycle part)")  # fmt: skip
    ax.set_ylabel("trunk [deg]\n(from the forward horizontal)", fontsize=8)
    for ax in axes:
        _phase_marks(ax, result, x_axis)
        if paper:
            _paper_marks(ax, result, x_axis)
        ax.legend(fontsize=7, ncol=2, loc="best")
    axes[-1].set_xlabel(xlabel)
    name = getattr(result.path.pattern, "name", "the pattern")
    fig.suptitle(f"the path's joint angles against its pattern ({name}; Figs. 2 and 6)",
                 fontsize=10)  # fmt: skip
    fig.tight_layout()
    return fig


def ground_reactions(result, *, x_axis: str = "s", paper: bool = True, reference=None):
    """The ground reactions of each foot and of the whole body over the step [body weights].

    Two axes, the horizontal (forward) and the vertical reaction on the body: the right foot
    (its heel, toe joint, toe tip and sole-patch edges), the left foot and their sum, each
    divided by the body weight m g; with the trial's force plate (dashed: its right foot, and
    its whole body as the right foot plus the right foot half a cycle later) at the gait phase
    the path shows.

    Parameters
    ----------
    result : Result
    x_axis : {"s", "percent", "time"}, default "s"
    paper : bool, default True
        Draw the paper's s_c1 and s_c2 (on a one-step s axis).
    reference : bool or None, default None
        Draw the force plate (:func:`topp_human.pattern.reference.force_plate`); None: when
        the path follows the default pattern (the trial's), which is the only one it belongs
        to.

    Returns
    -------
    matplotlib.figure.Figure
        Lines with gids ``"model:<foot>:<axis>"`` (foot ``right``, ``left``, ``body``; axis
        ``x`` or ``z``: the sums of ``result.contact_forces`` / (m g)) and
        ``"plate:<foot>:<axis>"`` (foot ``right`` or ``body``) [-].
    """
    _check_x_axis(x_axis)
    plt = _pyplot()
    x, xlabel = x_values(result, x_axis)
    weight = float(sum(link["mass"] for link in result.links.values())) * STANDARD_GRAVITY
    f = result.contact_forces
    feet = {side: sum(f[p] for p in pts) / weight for side, pts in _FOOT_POINTS.items()}
    feet["body"] = feet["r"] + feet["l"]
    if reference is None:
        reference = getattr(result.path.pattern, "name", None) == TRIAL_PATTERN
    plate = None
    if reference:
        fp = force_plate()
        phi = _gait_phase(result)
        plate = {"right": fp.right_foot(phi) / STANDARD_GRAVITY,
                 "body": fp.whole_body(phi) / STANDARD_GRAVITY}  # fmt: skip
    fig, axes = plt.subplots(2, 1, figsize=(7.5, 6), sharex=True)
    styles = {"r": ("right", "C0", 1.3), "l": ("left", "C1", 1.3), "body": ("body", "k", 1.8)}
    for ax, k, axis in ((axes[0], 0, "x"), (axes[1], 1, "z")):
        for key, (name, color, lw) in styles.items():
            label = "whole body" if key == "body" else f"{name} foot"
            ax.plot(x, feet[key][:, k], color=color, lw=lw, label=f"{label}, model",
                    gid=f"model:{name}:{axis}")  # fmt: skip
        if plate is not None:
            ax.plot(x, plate["right"][:, k], color="C0", lw=1.0, ls="--",
                    label="right foot, force plate", gid=f"plate:right:{axis}")  # fmt: skip
            ax.plot(x, plate["body"][:, k], color="k", lw=1.0, ls="--",
                    label="whole body, force plate", gid=f"plate:body:{axis}")  # fmt: skip
        ax.axhline(0.0, color="0.85", lw=0.6)
        _phase_marks(ax, result, x_axis)
        if paper:
            _paper_marks(ax, result, x_axis)
        word = "horizontal (+ forward)" if axis == "x" else "vertical (+ up)"
        ax.set_ylabel(f"{word} ground reaction\n[body weights]", fontsize=8)
        ax.legend(fontsize=7, ncol=2, loc="best")
    axes[-1].set_xlabel(xlabel)
    title = "ground reactions on the body"
    if plate is not None:
        title += " (dashed: the trial's force plate at the same gait phase)"
    fig.suptitle(title, fontsize=10)
    fig.tight_layout()
    return fig


#: The figures of :func:`report`, in order: file stem to the function drawing it.
REPORT_FIGURES = (
    "phase_plane",
    "torques_hip",
    "torques_knee",
    "torques_ankle",
    "torques_toe",
    "zmp",
    "friction_use",
    "saturation",
    "stick_figure",
    "pattern",
    "ground_reactions",
)


def report_figures(result, *, x_axis: str = "s", paper: bool = True):
    """Every figure of :func:`report`, drawn: (file stem, Figure) pairs in its order.

    The caller closes the figures (``matplotlib.pyplot.close(fig)``).
    """
    _check_x_axis(x_axis)
    kw = {"x_axis": x_axis, "paper": paper}
    draw = {
        "phase_plane": lambda: phase_plane(result, paper=paper),
        "zmp": lambda: zmp(result, **kw),
        "friction_use": lambda: friction_use(result, **kw),
        "saturation": lambda: saturation(result, paper=paper),
        "stick_figure": lambda: stick_figure(result, paper=paper),
        "pattern": lambda: pattern(result, **kw),
        "ground_reactions": lambda: ground_reactions(result, **kw),
    }
    for j in ("hip", "knee", "ankle", "toe"):
        draw[f"torques_{j}"] = lambda j=j: joint_torques(result, j, **kw)
    for name in REPORT_FIGURES:
        yield name, draw[name]()


def _check_formats(formats) -> tuple:
    if isinstance(formats, str):
        formats = tuple(f.strip() for f in formats.split(",") if f.strip())
    formats = tuple(formats)
    bad = [f for f in formats if f not in FIGURE_FORMATS]
    if bad or not formats:
        raise ConfigError(
            f"formats = {formats!r}: {', '.join(map(repr, bad)) or 'none given'} not among "
            f"{FIGURE_FORMATS}; give one or more, e.g. ('png', 'svg')."
        )
    return tuple(dict.fromkeys(formats))


def report(
    result,
    out_dir,
    *,
    dpi: int = 100,
    fps: float = 25.0,
    formats=("png",),
    x_axis: str = "s",
    paper: bool = True,
    gif: bool = True,
) -> list:
    """Draw every figure of a result into a folder.

    Files, each in every format of ``formats``: ``phase_plane``, ``torques_{hip,knee,ankle,
    toe}``, ``zmp``, ``friction_use``, ``saturation``, ``stick_figure``, ``pattern``,
    ``ground_reactions`` (:data:`REPORT_FIGURES`), then ``stride.gif`` (:func:`animation`).
    Everything is drawn from the result's arrays.

    Parameters
    ----------
    result : Result
    out_dir : str or path-like
        Created if missing; existing files of the same name are overwritten.
    dpi : int, default 100
        Resolution of the raster files (PNG; the fonts of SVG and PDF are vectors).
    fps : float, default 25
        Frame rate of the GIF.
    formats : sequence of {"png", "svg", "pdf"} or str, default ("png",)
        File formats (a comma-separated string is accepted: ``"png,svg"``).
    x_axis : {"s", "percent", "time"}, default "s"
        The x axis of the figures over the step (:func:`x_values`).
    paper : bool, default True
        Draw the paper's values where they apply.
    gif : bool, default True
        Also write the animation.

    Returns
    -------
    list of pathlib.Path
        The files written, figure by figure (each in the order of ``formats``), the GIF last.
    """
    formats = _check_formats(formats)
    if isinstance(dpi, bool) or not isinstance(dpi, (int, float)) or not 10 <= dpi <= 1200:
        raise ConfigError(f"dpi = {dpi!r} must be a number in [10, 1200] [dots per inch].")
    plt = _pyplot()
    out = pathlib.Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    paths = []
    for name, fig in report_figures(result, x_axis=x_axis, paper=paper):
        for fmt in formats:
            path = out / f"{name}.{fmt}"
            fig.savefig(path, dpi=dpi, format=fmt)
            paths.append(path)
        plt.close(fig)
    if gif:
        paths.append(animation(result, out / "stride.gif", fps=fps))
    logger.info("wrote %d figures to %s", len(paths), out)
    return paths


def sensitivity(sens):
    """Bar chart of :class:`~topp_human.Sensitivity`: dv/d ln k per capacity, stacked by phase.

    The bars use the central multipliers (:attr:`~topp_human.Sensitivity.by_phase`); a capacity
    where the speed has a kink gets its one-sided values as black ticks (increase, decrease).
    """
    plt = _pyplot()
    names = sens.ranked()
    fig, ax = plt.subplots(figsize=(8, 4))
    y = np.arange(len(names))
    left_pos = np.zeros(len(names))
    left_neg = np.zeros(len(names))
    for k, phase in enumerate(("DSP", "SSP_FF", "SSP_FR")):
        vals = np.array([sens.by_phase[n][phase] for n in names])
        start = np.where(vals >= 0.0, left_pos, left_neg)
        ax.barh(y, vals, left=start, color=f"C{k}", label=phase)
        left_pos += np.maximum(vals, 0.0)
        left_neg += np.minimum(vals, 0.0)
    for i, n in enumerate(names):
        if not sens.differentiable[n]:
            ax.plot([sens.increase[n], sens.decrease[n]], [i, i], "k|", ms=12)
            ax.text(sens.decrease[n], i, " kink", va="center", fontsize=8)
    ax.set_yticks(y, names)
    ax.invert_yaxis()
    ax.axvline(0.0, color="0.3", lw=0.8)
    ax.set_xlabel("d(average speed) / d(ln capacity) [m/s]")
    ax.set_title(f"Sensitivities at {3.6 * sens.average_speed:.3f} km/h")
    ax.legend(loc="lower right", fontsize=8)
    fig.tight_layout()
    return fig


def population(table, top: int = 6):
    """Speed per group (box plots of the people with a step) and, per group, the share of its
    people limited by each constraint (the one binding longest, or at the bottleneck of those
    without a step) and without a step.

    Parameters
    ----------
    table : StudyTable
        Of :func:`topp_human.studies.population`.
    top : int, default 6
        Constraints shown (the others are summed as "other").
    """

    plt = _pyplot()
    recs = table.records
    groups = list(dict.fromkeys((r["sex"], r["age group"]) for r in recs))
    labels = [f"{s}\n{a}" for s, a in groups]
    fig, (ax1, ax2) = plt.subplots(1, 2, figsize=(11, 4))
    data = [
        [3.6 * r["speed [m/s]"] for r in recs if (r["sex"], r["age group"]) == g
         and r["speed [m/s]"] is not None]
        for g in groups
    ]  # fmt: skip
    ax1.boxplot([d if d else [np.nan] for d in data])
    ax1.set_xticks(np.arange(1, len(labels) + 1), labels)
    for i, d in enumerate(data):
        ax1.plot(np.full(len(d), i + 1.0), d, ".", color="C0", alpha=0.3, ms=3)
    ax1.set_ylabel("average speed [km/h]")
    ax1.set_title("speed of the people with a step")

    def limiter(r):
        if r["status"] != "ok":
            return "no step" if r["status"] in ("infeasible", "no step found") else "error"
        text = r["binding"] or ""
        return text.split(",")[0].rsplit(" ", 1)[0] if text else "none"

    counts = {}
    for r in recs:
        counts[limiter(r)] = counts.get(limiter(r), 0) + 1
    kinds = [k for k in sorted(counts, key=lambda k: -counts[k]) if k not in ("no step", "error")]
    shown = kinds[:top]
    cats = shown + ["other", "no step", "error"]
    bottom = np.zeros(len(groups))
    for k, cat in enumerate(cats):
        share = []
        for g in groups:
            rows = [r for r in recs if (r["sex"], r["age group"]) == g]
            lim = [limiter(r) for r in rows]
            hit = (
                sum(1 for x in lim if x not in shown and x not in ("no step", "error"))
                if cat == "other"
                else lim.count(cat)
            )
            share.append(hit / max(len(rows), 1))
        share = np.asarray(share)
        if np.any(share > 0):
            ax2.bar(labels, share, bottom=bottom, label=key_label(cat), color=f"C{k % 10}")
        bottom += share
    ax2.set_ylabel("share of the people [-]")
    ax2.set_title("limited by (binding longest)")
    ax2.legend(fontsize=7, loc="upper left", bbox_to_anchor=(1.0, 1.0))
    fig.tight_layout()
    return fig
