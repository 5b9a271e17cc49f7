"""Regenerate the figures of docs/reproduction.md: ``python docs/figures/make_figures.py``.

The paper's Figs. 2, 6 and 7-14 and the ground reactions for the default subject at the
pattern's own step length (Anderson's limits with the gait calibration, the default), and the
step of the paper's literal contact model (flat rear toe) beside them.
"""

from pathlib import Path

import topp_human as th
from topp_human import plots

HERE = Path(__file__).resolve().parent


def main() -> None:
    result = th.solve()  # default subject, Anderson limits, periodic step, D_s = 0.706 m
    plots.phase_plane(result).savefig(HERE / "phase_plane.png", dpi=90)  # Fig. 7
    for joint in ("hip", "knee", "ankle", "toe"):  # Figs. 8-11
        plots.joint_torques(result, joint).savefig(HERE / f"torques_{joint}.png", dpi=80)
    # the legend names every contact point, the sole patch's edges too: keep it in the figure
    plots.zmp(result).savefig(HERE / "zmp.png", dpi=80, bbox_inches="tight")  # Fig. 12
    plots.friction_use(result).savefig(HERE / "friction_use.png", dpi=80)  # Fig. 13
    plots.saturation(result).savefig(HERE / "saturation.png", dpi=80, bbox_inches="tight")
    plots.stick_figure(result).savefig(HERE / "stick_figure.png", dpi=80)  # Fig. 6
    plots.pattern(result).savefig(HERE / "pattern.png", dpi=80)  # Figs. 2 and 6
    plots.ground_reactions(result).savefig(HERE / "ground_reactions.png", dpi=80)
    isometric = th.solve(torque_limits="isometric")  # the paper's comparison case
    plots.phase_plane(isometric).savefig(HERE / "isometric_phase_plane.png", dpi=90)
    flat = th.solve(rear_toe="flat")  # the paper's literal contact model
    plots.phase_plane(flat).savefig(HERE / "flat_phase_plane.png", dpi=90)
    plots.stick_figure(flat).savefig(HERE / "flat_stick_figure.png", dpi=80)


if __name__ == "__main__":
    main()
