"""Write the inverse dynamics of Winter's Appendix A trial through the model (maintainers).

Run after changing the body, the contacts or the dynamically consistent path fit
(``tests/test_calibration.py`` says when the shipped table is stale)::

    python tools/write_trial_kinetics.py [TARGET]

The default subject's dynamically consistent path (:func:`topp_human.step_path`) is played at
the trial's own timing (:func:`topp_human.replay`, the recorded law: gait phase uniform in time
over the 0.987 s cycle); in single support the joint moments are fixed by the motion (the
stance foot carries the whole ground reaction), so they are the trial's inverse dynamics on
the model's body. Both legs of the step give the right leg's cycle: the stance leg at phase
phi, the swing leg at phi + 0.5. Double support (where the split of the ground reaction
between the feet is not fixed by the motion) and the swing leg's toe (locked, no torque) are
left out. Writes ``topp_human/data/winter2009_trial_inverse_dynamics.csv`` (or TARGET): the
angles in degrees and deg/s, the moments in N·m/kg, the package's sign convention (flexion /
dorsiflexion positive), with a header naming the command and the source.
"""

from __future__ import annotations

import math
import sys
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

import topp_human as th  # noqa: E402
from topp_human.subject.calibration import TRIAL_KINETICS_FILE  # noqa: E402

#: Points of the replay over the step.
N = 201
JOINTS = ("hip", "knee", "ankle", "toe")


def trial_table() -> list[list[float]]:
    """Rows (phi, then per joint angle [deg], velocity [deg/s], moment [N·m/kg]) by phi."""
    # the strength plays no part in single support's moments (nor in the path): Anderson's
    # means, so that the table does not depend on the calibration it feeds
    subject = th.Subject(strength_calibration="none")
    path = th.step_path(subject)
    rep = th.replay(path, n=N)
    ss = rep.single_support
    angles = path.joint_angles(rep.s)
    rates = path.joint_angles(rep.s, deriv=1)
    rows = []
    for side, shift in (("r", 0.0), ("l", 0.5)):
        for i in np.flatnonzero(ss):
            row = [float(rep.phi[i] + shift)]
            for j in JOINTS:
                name = f"{j}_{side}"
                moment = rep.torques_per_kg[name][i]
                if not math.isfinite(moment):
                    row += [math.nan] * 3
                    continue
                row += [
                    math.degrees(angles[name][i]),
                    math.degrees(rates[name][i] * rep.sdot[i]),
                    float(moment),
                ]
            rows.append(row)
    return sorted(rows)


def write_trial_kinetics(target=None) -> Path:
    default = Path(__file__).resolve().parents[1] / "topp_human" / "data" / TRIAL_KINETICS_FILE
    target = Path(target) if target is not None else default
    head = ["phi"] + [f"{j}_{q}" for j in JOINTS for q in ("deg", "deg_s", "Nm_kg")]
    lines = [
        "# Inverse dynamics of Winter (2009) Appendix A's trial through the topp_human model:",
        "# the default subject's dynamically consistent path replayed at the trial's timing,",
        "# single support only (both legs; phi = right-leg gait phase). Written by",
        "# python tools/write_trial_kinetics.py; provenance in PROVENANCE_gait.md.",
        ",".join(head),
    ]
    for row in trial_table():
        lines.append(",".join("" if not math.isfinite(v) else f"{v:.6g}" for v in row))
    target.write_text("\n".join(lines) + "\n", encoding="utf-8")
    return target


if __name__ == "__main__":
    write_trial_kinetics(sys.argv[1] if len(sys.argv) > 1 else None)
