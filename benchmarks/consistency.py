"""Dynamic consistency, side by side: does each model reproduce the walk its pattern was
recorded from? ``python benchmarks/consistency.py [--n-grid 100]``.

For the default subject at the pattern's own step length, per model (the dynamically
consistent default; its previous calibration; point contacts; the kinematic-only fit; the
paper's body; the force-plate heel-off), it
replays the path at the trial's own timing (:func:`topp_human.replay`) and prints the ground
reaction's error against the trial's force plate, the centre of pressure against the support,
the moments against Winter (1991), the fidelity to the pattern's angles, whether every
constraint row holds along the recorded walk (and the worst row of each phase), and the
minimum-time step's speed. Writes the tables to ``docs/dynamic-consistency.md`` between the
page's markers.
"""

from __future__ import annotations

import argparse
import datetime
import math
import sys
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

import topp_human as th  # noqa: E402
from topp_human.path.fit import FitOptions  # noqa: E402
from topp_human.path.step_path import path_fit_arguments  # noqa: E402
from topp_human.subject import FootGeometry  # noqa: E402

DOCS = Path(__file__).resolve().parents[1] / "docs" / "dynamic-consistency.md"
BEGIN, END = "<!-- consistency:begin -->", "<!-- consistency:end -->"

KINEMATIC = path_fit_arguments("kinematic")

#: Point contacts (the paper's heel and toe joint) and the previous gait calibration.
POINT = {"foot": FootGeometry(heel_depth=0.0, ball_depth=0.0)}
WINTER = {"strength_calibration": "winter1991"}

#: (label, Subject kwargs, step_path kwargs, solve kwargs or None when solve has no option
#: for that path)
MODELS = (
    ("dynamically consistent, sole patches, gait calibration with the trial (default)", {}, {},
     {}),
    ("the same, calibrated on Winter 1991 alone", WINTER, {}, {}),
    ("dynamically consistent, point contacts, Winter 1991 (the previous default)",
     {**POINT, **WINTER}, {}, {}),
    ("kinematic fit, point contacts, Winter 1991", {**POINT, **WINTER}, KINEMATIC,
     {"path_fit": "kinematic"}),
    ("kinematic fit, paper's body, point contacts, Winter 1991",
     {"body": "paper", **POINT, **WINTER}, KINEMATIC, {"path_fit": "kinematic"}),
    ("dynamically consistent, paper's body", {"body": "paper"}, {}, {}),
    ("dynamically consistent, heel-off from the CoP", {},
     {"fit_options": FitOptions(heel_off="pressure")}, None),
)  # fmt: skip


def row(label, subject_kw, path_kw, solve_kw, n_grid):
    subject = th.Subject(**subject_kw)
    path = th.step_path(subject, **path_kw)
    rep = th.replay(path)
    m = rep.metrics()
    fid = {r.name: r for r in path.fidelity().rows}
    deg = math.degrees
    angles = " ".join(
        f"{j} {deg(fid[j].rms):.1f}/{deg(fid[j].max):.1f}"
        for j in ("hip_r (recorded)", "hip_l (recorded)", "knee_r", "knee_l", "ankle_r", "ankle_l")
    )
    ss = rep.single_support
    mom = []
    for j in ("hip", "knee", "ankle"):
        d = rep.torques_per_kg[f"{j}_r"][ss] - rep.reference_moments[f"{j}_r"][ss]
        mom.append(f"{np.sqrt(np.mean(d**2)):.2f}")
    whole = th.replay(path, split="trial").metrics()
    step = " / ".join(f"{whole[f'moment_rms_{j}']:.2f}" for j in ("hip", "knee", "ankle"))
    worst = "; ".join(f"{w.phase} {w.violation:.2g} `{w.row}`" for w in rep.per_phase.values())
    speed = "- (no solve option)"
    if solve_kw is not None:
        try:
            res = th.solve(subject, n_grid=n_grid, explain=False, grid_tolerance=None,
                           **solve_kw)  # fmt: skip
            speed = f"{3.6 * res.average_speed:.3f}"
        except th.InfeasibleError as err:
            speed = "none (proven)" if err.proven else "none"
    return (
        f"| {label} | {m['grf_x_rms']:.3f} / {m['grf_x_max']:.3f} | "
        f"{m['grf_z_rms']:.3f} / {m['grf_z_max']:.3f} | "
        f"{100 * m['cop_outside_share']:.0f} % / {m['cop_excursion_max']:.3f} | "
        f"{' / '.join(mom)} | {step} | {angles} | {subject.com_height:.3f} | "
        f"{'yes' if rep.feasible else 'no'}: {worst} | {speed} |"
    )


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--n-grid", type=int, default=100)
    n = ap.parse_args(argv).n_grid
    head = (
        f"Measured by `python benchmarks/consistency.py` ({datetime.date.today()}, {n} stages), "
        "default subject (70 kg, 1.70 m, young male), the pattern's own step length, the "
        "recorded law (gait phase uniform in time; 5.15 km/h).\n\n"
        "| model | GRF x RMS / max [BW] | GRF z RMS / max [BW] | CoP outside support "
        "(single support): share / max [m] | stance hip / knee / ankle moment RMS vs Winter "
        "1991, single support [N·m/kg] | the same over the whole step, double support split as "
        "in the trial [N·m/kg] | angles RMS/max [deg] | CoM / H | recorded walk "
        "feasible: worst row per phase (relative) | fastest step [km/h] |\n"
        "|---|---|---|---|---|---|---|---|---|---|"
    )
    lines = [head] + [row(*m, n) for m in MODELS]
    table = "\n".join(lines)
    print(table)
    text = DOCS.read_text(encoding="utf-8")
    a, b = text.index(BEGIN) + len(BEGIN), text.index(END)
    DOCS.write_text(text[:a] + "\n" + table + "\n" + text[b:], encoding="utf-8")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
