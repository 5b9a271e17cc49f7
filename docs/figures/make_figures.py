"""Regenerate the figures of docs/reproduction.md: ``python docs/figures/make_figures.py``."""

from pathlib import Path

import topp_human as th
from topp_human import plots

HERE = Path(__file__).resolve().parent


def main() -> None:
    result = th.solve(step_length=0.55)  # default subject, Anderson limits, periodic step
    plots.phase_plane(result).savefig(HERE / "phase_plane.png", dpi=90)
    for joint in ("hip", "knee", "ankle", "toe"):
        plots.joint_torques(result, joint).savefig(HERE / f"torques_{joint}.png", dpi=80)
    plots.zmp(result).savefig(HERE / "zmp.png", dpi=80)
    plots.saturation(result).savefig(HERE / "saturation.png", dpi=80)
    # the paper's step length (0.703 m), rear toe rolling about its tip, toe torque unbounded
    paper = th.solve(rear_toe="rolling", toe="locked")
    plots.phase_plane(paper).savefig(HERE / "rolling_phase_plane.png", dpi=90)
    plots.joint_torques(paper, "ankle").savefig(HERE / "rolling_torques_ankle.png", dpi=80)
    plots.stick_figure(paper).savefig(HERE / "rolling_stick_figure.png", dpi=80)
    plots.saturation(paper).savefig(HERE / "rolling_saturation.png", dpi=80)


if __name__ == "__main__":
    main()
