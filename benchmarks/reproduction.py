"""The paper's experiment on the default subject, side by side with its reported results:
``python benchmarks/reproduction.py [--n-grid 100]``.

Prints the Markdown tables that ``docs/reproduction.md`` quotes: the speeds of every strength
and torque-limit model with both contact models, the per-phase saturation (the paper's
Fig. 14), and the qualitative findings of its Figs. 8-13 measured on the solved step (how
close each joint works to its limits and where, the ZMP's margin in its support, the friction
in use). Everything is computed here from ``topp_human.solve``; nothing is typed in but the
paper's own numbers (``topp_human.paper.PAPER``).
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

import numpy as np  # noqa: E402

import topp_human as th  # noqa: E402
from topp_human import plots  # noqa: E402
from topp_human.paper import PAPER, step_findings  # noqa: E402

#: A joint "works at its limit" where its torque is at least this share of the limit in the
#: direction it acts (the paper's "maximum available torque or near maximum value").
NEAR = 0.90


def weights(r) -> np.ndarray:
    """Time carried by each grid point [s] (half of each neighbouring stage)."""
    dt = np.diff(r.t)
    w = np.zeros_like(r.t)
    w[:-1] += dt / 2
    w[1:] += dt / 2
    return w


def use(r, joint) -> np.ndarray:
    """Torque as a share of the limit it acts towards (NaN where not actuated)."""
    tau = r.torques[joint]
    lo, hi = r.torque_limits[joint][:, 0], r.torque_limits[joint][:, 1]
    with np.errstate(invalid="ignore", divide="ignore"):
        u = np.where(
            tau >= 0, tau / np.where(hi > 0, hi, np.inf), tau / np.where(lo < 0, lo, -np.inf)
        )
    return u


def share(r, mask, where) -> float:
    """Share of the time in ``where`` (bool mask) during which ``mask`` holds."""
    w = weights(r)
    total = w[where].sum()
    return float(w[where & mask].sum() / total) if total > 0 else float("nan")


def phase_mask(r, name, part=None) -> np.ndarray:
    a, b = next((a, b) for n, a, b in r.phases if n == name)
    # interior points only: a phase's end points carry the neighbouring phase's forces
    if part is None:
        return (r.s > a) & (r.s < b)
    if part == "first half":
        b = (a + b) / 2
    elif part == "second half":
        a = (a + b) / 2
    return (r.s > a) & (r.s < b)


def share_row(r, label, value, threshold, parts) -> str:
    """A table row: per part of the step, the share of time with ``value >= threshold`` (where
    ``value`` is finite), then the largest value and where it is."""
    ok = np.isfinite(value)
    cells = []
    for p, h in parts:
        where = phase_mask(r, p, h) & ok
        cells.append("-" if not where.any() else f"{share(r, value >= threshold, where):.0%}")
    j = int(np.nanargmax(np.where(ok, value, -np.inf)))
    return f"| {label} | " + " | ".join(cells) + f" | {value[j]:.2f} ({r.s[j]:.3f}) |"


def speed_cell(subject, n, **kw) -> tuple[str, object]:
    try:
        r = th.solve(subject, n_grid=n, explain=False, **kw)
    except th.InfeasibleError as err:
        tag = "no step, proven" if err.proven else "no step found (not proven)"
        where = f": {err.phase}, s = {err.s:.3f}" if err.s is not None else ""
        ub = f"; relaxation's bound {3.6 * err.upper_bound:.3f} km/h" if err.upper_bound else ""
        return f"{tag}{where}{ub}", None
    except th.ToppHumanError as err:
        return type(err).__name__, None
    n = r.settings["n_grid"]
    total = sum(n.values()) if isinstance(n, dict) else n  # a refined grid: stages per phase
    grid = f", {total} stages" if n != 100 else ""
    return f"{3.6 * r.average_speed:.3f} km/h ({r.iterations} it.{grid})", r


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument(
        "--n-grid",
        type=int,
        default=None,
        help="stages (default: the solver's, 100, doubled while the re-check between grid "
        "points fails)",
    )
    n = ap.parse_args(argv).n_grid

    gait = th.Subject()
    means = th.Subject(strength_calibration="none")
    point = th.Subject(foot=th.FootGeometry(heel_depth=0.0, ball_depth=0.0))
    previous = th.Subject(
        strength_calibration="winter1991", foot=th.FootGeometry(heel_depth=0.0, ball_depth=0.0)
    )
    models = (
        ("Anderson (angle and velocity)", {}),
        ("static Anderson (velocity_dependent=False)", {"velocity_dependent": False}),
        ("isometric (constant peak active isometric torques)", {"torque_limits": "isometric"}),
        ("constant envelope of Anderson's limits", {"torque_limits": "constant"}),
    )
    paper = {
        "Anderson (angle and velocity)": f"{PAPER['speed, Anderson limits [km/h]']} km/h",
        "isometric (constant peak active isometric torques)": (
            f"{PAPER['speed, isometric limits [km/h]']} km/h"
        ),
    }
    print(f"## Speeds ({n or 'default'} stages)\n")
    print("| limits | rolling rear toe (default), gait calibration (default) | rolling, "
          "Anderson's means | flat rear toe (paper), gait calibration | flat, Anderson's means "
          "| point contacts (heel_depth = ball_depth = 0), gait calibration | point contacts, "
          "winter1991 calibration (the previous default) | paper |")  # fmt: skip
    print("|---|---|---|---|---|---|---|---|")
    default = None
    for label, kw in models:
        a, ra = speed_cell(gait, n, **kw)
        b, _ = speed_cell(means, n, **kw)
        c, _ = speed_cell(gait, n, rear_toe="flat", **kw)
        d, _ = speed_cell(means, n, rear_toe="flat", **kw)
        e, _ = speed_cell(point, n, **kw)
        g, _ = speed_cell(previous, n, **kw)
        if default is None:
            default = ra
        print(f"| {label} | {a} | {b} | {c} | {d} | {e} | {g} | {paper.get(label, '-')} |")
    r = default
    path = r.path
    print(f"\nstep length {path.step_length:.4f} m; s_c1 = {r.phases[0][2]:.3f}, "
          f"s_c2 = {r.phases[1][2]:.3f} (paper {PAPER['s_c1 [-]']}, {PAPER['s_c2 [-]']}); "
          "phase durations "
          + ", ".join(f"{k} {v:.3f} s" for k, v in r.phase_durations.items()))  # fmt: skip

    f = step_findings(r)
    print("\n## Findings (default)\n")
    for k, v in f.items():
        print(f"- {k}: {v:.4g}" if isinstance(v, float) else f"- {k}: {v}")
    touches = r.s[np.abs(r.sdot_max - r.sdot) <= 1e-6 * np.maximum(r.sdot_max, 1)]
    print(f"- sdot(0) = {r.sdot[0]:.3f} /s; profile touches the maximum velocity curve at "
          f"s = {', '.join(f'{x:.3f}' for x in touches[:8])}; switch points "
          f"{', '.join(f'{x:.3f}' for x in r.switch_points[:12])}")  # fmt: skip

    print("\n## Saturation per phase (paper's Fig. 14), share of each phase's duration\n")
    print("| phase | constraints binding (share) |\n|---|---|")
    for phase, rows in r.saturation.items():
        top = sorted(rows.items(), key=lambda kv: -kv[1])[:6]
        print(f"| {phase} | " + ", ".join(f"{k} {v:.0%}" for k, v in top) + " |")
    print("\nover the step: " + ", ".join(
        f"{k} {v:.1%}" for k, v in list(r.step_saturation().items())[:8]))  # fmt: skip

    print(f"\n## Joints at >= {NEAR:.0%} of their limit (paper's Figs. 8-11), share of time\n")
    parts = [("DSP", "first half"), ("DSP", "second half"), ("SSP_FF", None), ("SSP_FR", None)]
    head = " | ".join(f"{p}{' ' + h if h else ''}" for p, h in parts)
    print(f"| joint | {head} | largest share of its limit (at s) |")
    print("|---" * (len(parts) + 2) + "|")
    for joint in ("ankle_r", "ankle_l", "knee_r", "knee_l", "hip_r", "hip_l", "toe_r", "toe_l"):
        print(share_row(r, joint, use(r, joint), NEAR, parts))

    print("\n## ZMP margin (paper's Fig. 12): distance to the nearer edge of the support\n")
    lm = r.landmarks
    # the support: the phase's contact points (with a loaded sole patch, its edges)
    edges = {}
    for phase in ("DSP", "SSP_FF", "SSP_FR"):
        xs = np.array([lm[p][:, 0] for p in plots.support_points(r, phase)])
        edges[phase] = (xs.min(axis=0), xs.max(axis=0))
    print(
        "| phase | min margin [cm] | share of time within 1 cm of an edge "
        "| at the rear / front edge |"
    )
    print("|---|---|---|---|")
    for phase, (a, b) in edges.items():
        m = phase_mask(r, phase)
        lo, hi = np.minimum(a, b), np.maximum(a, b)
        d_lo, d_hi = r.zmp - lo, hi - r.zmp
        margin = np.minimum(d_lo, d_hi)
        near = margin <= 0.01
        rear, front = share(r, near & (d_lo <= d_hi), m), share(r, near & (d_hi < d_lo), m)
        print(f"| {phase} | {100 * margin[m].min():.2f} | {share(r, near, m):.0%} | "
              f"{rear:.0%} / {front:.0%} |")  # fmt: skip

    print("\n## Friction in use (paper's Fig. 13): |Fx| / (mu Fz), share of time >= 0.9\n")
    mu = r.settings.get("friction")
    print("| foot | DSP first half | DSP second half | SSP_FF | SSP_FR | largest (at s) |")
    print("|---|---|---|---|---|---|")
    ratios = plots.friction_ratio(r)  # the same ratio as figures/friction_use.png
    for side in ("r", "l"):
        print(share_row(r, side, ratios[side] / mu, 0.9, parts))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
