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

import numpy as np

from .errors import ConfigError

logger = logging.getLogger(__name__)

__all__ = [
    "animation",
    "animation_frames",
    "friction_ratio",
    "friction_use",
    "joint_torques",
    "no_step",
    "phase_plane",
    "population",
    "replay",
    "sensitivity",
    "report",
    "saturation",
    "stick_figure",
    "torque_band",
    "zmp",
]

_SIDES = (("r", "right (stance) leg"), ("l", "left leg"))


def _pyplot():
    try:
        import matplotlib

        matplotlib.use("Agg", force=False)
        import matplotlib.pyplot as plt
    except ImportError as exc:  # pragma: no cover - depends on the environment
        raise ConfigError('plotting needs matplotlib: pip install "topp-human[plot]"') from exc
    return plt


def _phase_lines(ax, result):
    for _, a, _b in result.phases[1:]:
        ax.axvline(a, color="0.6", lw=0.8, ls=":")


def phase_plane(result):
    """ṡ(s) of the solution, the maximum velocity curve and the switch points (Fig. 7)."""
    plt = _pyplot()
    fig, ax = plt.subplots(figsize=(7, 4))
    ax.plot(result.s, result.sdot, color="C0", lw=1.6, label="time-optimal ṡ(s)")
    ax.plot(result.s, result.sdot_max, color="C3", lw=1.0, ls="--", label="maximum velocity curve")
    sw = np.asarray(result.switch_points)
    if sw.size:
        ax.plot(sw, np.interp(sw, result.s, result.sdot), "k^", ms=5, label="switch points")
    _phase_lines(ax, result)
    for name, a, b in result.phases:
        ax.text(0.5 * (a + b), 0.02, name, transform=ax.get_xaxis_transform(), ha="center")
    top = float(np.max(result.sdot)) * 2.5
    ax.set_ylim(0.0, max(top, 1e-3))
    ax.set_xlabel("path parameter s [-]")
    ax.set_ylabel("ṡ [1/s]")
    ax.legend(loc="upper right", fontsize=8)
    fig.tight_layout()
    return fig


def joint_torques(result, joint: str = "ankle"):
    """Torque of one joint of both legs against its available minimum and maximum (Figs. 8-11).

    Parameters
    ----------
    joint : {"hip", "knee", "ankle", "toe"}
    """
    if joint not in ("hip", "knee", "ankle", "toe"):
        raise ConfigError(f"joint = {joint!r} is not one of 'hip', 'knee', 'ankle', 'toe'.")
    plt = _pyplot()
    fig, axes = plt.subplots(1, 2, figsize=(10, 3.6), sharey=True)
    for ax, (side, label) in zip(axes, _SIDES, strict=True):
        name = f"{joint}_{side}"
        lim = result.torque_limits[name]
        ax.plot(result.s, result.torques[name], color="C0", lw=1.5, label="torque")
        ax.plot(result.s, lim[:, 0], color="C3", lw=0.9, ls=":", label="minimum")
        ax.plot(result.s, lim[:, 1], color="C2", lw=0.9, ls=":", label="maximum")
        _phase_lines(ax, result)
        if getattr(result, "steps", 1) > 1:  # a stride: each leg in stance in one step
            label = label.replace(" (stance)", "") + (" (stance in step 1)" if side == "r"
                                                      else " (stance in step 2)")  # fmt: skip
        ax.set_title(f"{joint}, {label}")
        ax.set_xlabel("s [-]")
    axes[0].set_ylabel("torque [N·m] (+ flexion / dorsiflexion)")
    axes[0].legend(fontsize=8)
    fig.tight_layout()
    return fig


def zmp(result):
    """The zero-moment point against the support's contact points (Fig. 12)."""
    plt = _pyplot()
    fig, ax = plt.subplots(figsize=(7, 3.6))
    ax.plot(result.s, result.zmp, color="C0", lw=1.5, label="ZMP")
    for point in ("heel_r", "toe_r", "tip_r", "toe_l", "tip_l"):
        touching = result.contact_forces[point][:, 1] > 1e-6
        x = np.where(touching, result.landmarks[point][:, 0], np.nan)
        ax.plot(result.s, x, lw=0.8, ls="--", label=point)
    _phase_lines(ax, result)
    ax.set_xlabel("s [-]")
    ax.set_ylabel("x [m]")
    ax.legend(fontsize=7, ncol=3)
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


def saturation(result):
    """Share of each phase's duration during which each constraint binds (Fig. 14)."""
    plt = _pyplot()
    names = sorted({k for shares in result.saturation.values() for k in shares})
    fig, ax = plt.subplots(figsize=(8, max(2.5, 0.25 * len(names) + 1)))
    width = 0.8 / max(len(result.saturation), 1)
    y = np.arange(len(names))
    for j, (phase, shares) in enumerate(result.saturation.items()):
        ax.barh(y + j * width, [100 * shares.get(n, 0.0) for n in names], height=width, label=phase)
    ax.set_yticks(y + 0.4 - width / 2, names, fontsize=7)
    ax.set_xlabel("share of the phase's duration [%]")
    ax.legend(fontsize=8)
    fig.tight_layout()
    return fig


# --------------------------------------------------------------------------------------------
# Friction use (Fig. 13)
# --------------------------------------------------------------------------------------------

_FOOT_POINTS = {side: (f"heel_{side}", f"toe_{side}", f"tip_{side}") for side in ("r", "l")}


def friction_ratio(result) -> dict:
    """Friction use ``|sum F_x| / sum F_z`` of each foot at every grid point.

    Parameters
    ----------
    result : Result

    Returns
    -------
    dict of {"r", "l"} to ndarray, shape (N,)
        Ratio [-] of the foot's tangential to normal ground force (sums over its heel, toe
        joint and toe tip contacts); NaN where the foot carries less than 0.1 % of the largest
        total normal force (off the ground). The friction rows impose ratio <= mu.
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


def friction_use(result):
    """Friction use ``|F_x| / F_z`` of each foot against the friction coefficient (Fig. 13).

    Parameters
    ----------
    result : Result

    Returns
    -------
    matplotlib.figure.Figure
        Two axes (right, left foot); in each, ``lines[0]`` is :func:`friction_ratio` against
        ``result.s`` and ``lines[1]`` the coefficient mu of ``result.settings`` (absent when
        the solve had no friction limit).
    """
    plt = _pyplot()
    ratio = friction_ratio(result)
    mu = result.settings.get("friction")
    fig, axes = plt.subplots(1, 2, figsize=(10, 3.6), sharey=True)
    for ax, (side, label) in zip(axes, _SIDES, strict=True):
        ax.plot(result.s, ratio[side], color="C0", lw=1.5, label="|Fx| / Fz")
        if mu is not None:
            ax.plot(result.s, np.full(result.s.shape, float(mu)), color="C3", lw=0.9, ls=":")
            ax.lines[-1].set_label(f"μ = {mu:g}")
        _phase_lines(ax, result)
        ax.set_title(f"friction use, {label.replace('leg', 'foot')}")
        ax.set_xlabel("s [-]")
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


def _strip(lm, frames, spacing, labels, gid, red=None, height_in=3.4):
    """Stick figures at the rows ``frames`` of the landmark arrays ``lm``, the k-th shifted by
    k × spacing and labelled ``labels[k]``, its lines' gids ``gid(chain, k)``; figure ``red``
    (an index into frames) drawn in red. Returns (fig, ax) with the ground line and axes set."""
    plt = _pyplot()
    xs = np.concatenate([lm[p][:, 0] for p in lm])
    shift = spacing * (len(frames) - 1)
    width = float(np.ptp(xs)) + shift + 0.2
    height = float(np.max(lm["shoulder"][:, 1])) + 0.15
    fig, ax = plt.subplots(figsize=(min(1.5 + 2.6 * width / height, 30.0), height_in))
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
            fontsize=7,
            color="C3" if hot else "k",
        )
    (ground,) = ax.plot(
        [float(xs.min()) - 0.1, float(xs.max()) + shift + 0.1], [0.0, 0.0], color="0.5", lw=1.0
    )
    ground.set_gid("ground")
    ax.set_aspect("equal")
    ax.set_xlabel("x [m] (figures shifted by k × spacing)")
    ax.set_ylabel("z [m]")
    return fig, ax


def stick_figure(result, n: int = 8, spacing: float = 0.5):
    """A strip of ``n`` stick figures of the step, equally spaced in time (cf. Fig. 6).

    Parameters
    ----------
    result : Result
    n : int, default 8
        Number of figures, in [2, 100]; each is drawn at the grid point closest to
        ``k * step_time / (n - 1)``.
    spacing : float, default 0.5
        Extra horizontal offset [m] between consecutive figures (0 draws them on top of each
        other in world coordinates).

    Returns
    -------
    matplotlib.figure.Figure
        One axes; every body line has the gid ``"<chain>@<i>"`` with chain a key of
        :data:`CHAINS` and i the grid index, and data
        ``result.landmarks[...][i] + (k * spacing, 0)``; the ground line has the gid
        ``"ground"``.
    """
    _check_strip(n, spacing)
    times = np.linspace(0.0, result.step_time, int(n))
    idx = np.abs(result.t[:, None] - times[None, :]).argmin(axis=0)
    fig, ax = _strip(
        result.landmarks,
        idx,
        spacing,
        [f"{result.t[i]:.2f} s" for i in idx],
        lambda chain, k: f"{chain}@{int(idx[k])}",
    )
    ax.set_title(
        f"the step: {result.average_speed:.3f} m/s, {result.step_time:.3f} s "
        "(blue: right / stance leg, orange: left leg)",
        fontsize=9,
    )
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
    s_b = getattr(err, "s", None)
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
    binding = list(getattr(err, "binding", ()) or ())
    where = "" if s_b is None else f" at s = {float(s_b):.4f}"
    phase = getattr(err, "phase", None)
    title = f"no step: bottleneck{where}" + (f" in {phase}" if phase else "")
    if binding:
        shown = ", ".join(binding[:4]) + (", ..." if len(binding) > 4 else "")
        title += f"\nbinding: {shown}"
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


def animation_frames(result, fps: float = 25.0) -> np.ndarray:
    """Times of the animation's frames: ``0, 1/fps, ...`` up to the step time [s], shape (F,)."""
    n = int(np.floor(result.step_time * fps + 1e-9)) + 1
    return np.arange(n) / fps


def animation(result, path, *, fps: float = 25.0, dpi: int = 80):
    """Animated GIF of the step in real time (matplotlib's PillowWriter).

    Frame k shows the body at ``t = k / fps`` [s], the landmarks interpolated linearly in time
    between the grid points of ``result.t``; each frame lasts ``1 / fps`` s, so the GIF plays
    the step at its own speed (and loops).

    Parameters
    ----------
    result : Result
    path : str or path-like
        Output file (``.gif``).
    fps : float, default 25
        Frames per second, in [1, 100].
    dpi : int, default 80

    Returns
    -------
    pathlib.Path
        The file written; it has ``len(animation_frames(result, fps))`` frames.
    """
    if isinstance(fps, bool) or not isinstance(fps, (int, float)) or not 1 <= fps <= 100:
        raise ConfigError(f"fps = {fps!r} must be a number in [1, 100] [frames/s].")
    plt = _pyplot()
    from matplotlib.animation import FuncAnimation, PillowWriter

    path = pathlib.Path(path)
    times = animation_frames(result, fps)
    lm = {
        p: np.stack([np.interp(times, result.t, v[:, 0]), np.interp(times, result.t, v[:, 1])], 1)
        for p, v in result.landmarks.items()
    }
    xs = np.concatenate([v[:, 0] for v in result.landmarks.values()])
    zs = np.concatenate([v[:, 1] for v in result.landmarks.values()])
    fig, ax = plt.subplots(figsize=(6, 4))
    ax.plot([xs.min() - 0.1, xs.max() + 0.1], [0.0, 0.0], color="0.5", lw=1.0)
    lines = {c: ax.plot([], [], **style)[0] for c, style in _CHAIN_STYLE.items()}
    label = ax.text(0.02, 0.95, "", transform=ax.transAxes, fontsize=9, va="top")
    ax.set_xlim(xs.min() - 0.1, xs.max() + 0.1)
    ax.set_ylim(min(zs.min(), 0.0) - 0.05, zs.max() + 0.1)
    ax.set_aspect("equal")
    ax.set_xlabel("x [m]")
    ax.set_ylabel("z [m]")
    ax.set_title(f"{result.speed_text()}, step time {result.step_time:.3f} s")

    def draw(k):
        for chain, line in lines.items():
            line.set_data(*_chain_xy(lm, chain, k))
        label.set_text(f"t = {times[k]:.3f} s")
        return [*lines.values(), label]

    anim = FuncAnimation(fig, draw, frames=len(times), blit=False)
    anim.save(str(path), writer=PillowWriter(fps=fps), dpi=dpi)
    plt.close(fig)
    logger.info("wrote %s (%d frames at %g fps)", path, len(times), fps)
    return path


# --------------------------------------------------------------------------------------------
# All figures
# --------------------------------------------------------------------------------------------


def report(result, out_dir, *, dpi: int = 100, fps: float = 25.0) -> list:
    """Draw every figure of a result into a folder.

    Files: ``phase_plane.png``, ``torques_{hip,knee,ankle,toe}.png``, ``zmp.png``,
    ``friction_use.png``, ``saturation.png``, ``stick_figure.png`` and ``step.gif``
    (:func:`animation`). Everything is drawn from the result's arrays.

    Parameters
    ----------
    result : Result
    out_dir : str or path-like
        Created if missing; existing files of the same name are overwritten.
    dpi : int, default 100
        Resolution of the PNG files.
    fps : float, default 25
        Frame rate of the GIF.

    Returns
    -------
    list of pathlib.Path
        The files written, in the order above.
    """
    plt = _pyplot()
    out = pathlib.Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    figures = [("phase_plane", lambda: phase_plane(result))]
    figures += [
        (f"torques_{j}", lambda j=j: joint_torques(result, j))
        for j in ("hip", "knee", "ankle", "toe")
    ]
    figures += [
        ("zmp", lambda: zmp(result)),
        ("friction_use", lambda: friction_use(result)),
        ("saturation", lambda: saturation(result)),
        ("stick_figure", lambda: stick_figure(result)),
    ]
    paths = []
    for name, draw in figures:
        fig = draw()
        path = out / f"{name}.png"
        fig.savefig(path, dpi=dpi)
        plt.close(fig)
        paths.append(path)
    paths.append(animation(result, out / "step.gif", fps=fps))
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
            ax2.bar(labels, share, bottom=bottom, label=cat, color=f"C{k % 10}")
        bottom += share
    ax2.set_ylabel("share of the people [-]")
    ax2.set_title("limited by (binding longest)")
    ax2.legend(fontsize=7, loc="upper left", bbox_to_anchor=(1.0, 1.0))
    fig.tight_layout()
    return fig
