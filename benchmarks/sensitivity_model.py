"""How the default subject's speed depends on the model choices that the data leave open.

Run from the repository root::

    python benchmarks/sensitivity_model.py [--n-grid 100]

Prints Markdown tables (and writes them to ``docs/model-sensitivity.md``): the speed with
Anderson's limits (gait calibration, the default) and with constant limits when

* each foot position (ankle, toe joint, toe tip, ankle height) moves by +-1 cm, the others
  held (the foot length is fixed: moving the toe joint takes the length from the toe link);
* the toe (MTP) capacity changes: the net box per kg over 0.15-0.75 N·m/kg (measured net
  moments), the active cap with and without the passive spring, the previous +-14.2 N·m box;
* the strength calibration is Winter 1991's alone, or off (Anderson's published means);
* the contact model is the paper's flat rear toe, or the paper's point contacts (no loaded
  sole patch), or a patch at the heel or at the ball only.

Each line is one fitted step path and one solve; nothing here is used by the library.
"""

from __future__ import annotations

import argparse
import dataclasses
import datetime
import sys
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

import topp_human as th  # noqa: E402
from topp_human.subject.strength import ToeLimits  # noqa: E402

DOCS = Path(__file__).resolve().parents[1] / "docs" / "model-sensitivity.md"


def speeds(subject, n_grid, **kw):
    out = []
    for limits in ("anderson2007", "constant"):
        try:
            r = th.solve(subject, torque_limits=limits, n_grid=n_grid, explain=False, **kw)
            out.append(f"{3.6 * r.average_speed:.3f}")
        except th.InfeasibleError as err:
            out.append("none (proven)" if err.proven else "none found")
        except th.ToppHumanError as err:
            out.append(type(err).__name__)
    return out


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--n-grid", type=int, default=100)
    args = ap.parse_args(argv)
    n = args.n_grid
    t0 = time.perf_counter()
    base = th.Subject.default()
    L = base.foot.length
    g = base.foot_geometry
    lines = [
        "# Model sensitivity: the default subject's speed",
        "",
        f"Measured by `python benchmarks/sensitivity_model.py` ({datetime.date.today()}, "
        f"{n} stages). Speeds in km/h: Anderson's limits (gait calibration, the default) / "
        'the constant envelope of Anderson\'s limits (`torque_limits="constant"`); the '
        "pattern's own step length for each geometry.",
        "",
        "| change | Anderson [km/h] | constant envelope [km/h] | step length [m] |",
        "|---|---|---|---|",
    ]

    def row(label, subject, **kw):
        a, c = speeds(subject, n, **kw)
        try:
            length = th.step_path(subject, rear_toe=kw.get("rear_toe", "rolling")).step_length
            length = f"{length:.3f}"
        except th.ToppHumanError:
            length = "-"
        lines.append(f"| {label} | {a} | {c} | {length} |")
        print(lines[-1], flush=True)

    row("default", base)
    cm = 0.01 / L  # 1 cm in foot lengths
    for name, what in (
        ("heel_back", "ankle 1 cm further from the heel (heel_back)"),
        ("toe_forward", "toe joint 1 cm further forward (toe_forward, toe link shorter)"),
        ("toe_length", "toe tip 1 cm further forward (toe_length, longer foot)"),
        ("ankle_height", "ankle 1 cm higher (ankle_height)"),
    ):
        for sign in (+1, -1):
            fields = {
                f: getattr(g, f)
                for f in (
                    "heel_back",
                    "toe_forward",
                    "toe_length",
                    "ankle_height",
                    "toe_mass_fraction",
                )
            }
            fields[name] += sign * cm
            if name == "toe_forward":
                fields["toe_length"] -= sign * cm
            if name == "heel_back":
                fields["toe_forward"] -= sign * cm
            label = (
                what
                if sign > 0
                else what.replace("further", "less far")
                .replace("higher", "lower")
                .replace("longer", "shorter")
                .replace("shorter)", "longer)")
            )
            row(
                f"{'+' if sign > 0 else '-'}1 cm: {label}",
                base.replace(foot=th.FootGeometry(**fields)),
            )
    for k in (0.15, 0.30, 0.45, 0.75):
        row(
            f"toe: net box {k:.2f} N·m/kg, no spring",
            base.replace(toe_limits=ToeLimits.per_body_mass(k)),
        )
    row(
        "toe: active cap 0.20 N·m/kg, no spring",
        base.replace(toe_limits=ToeLimits.per_body_mass(0.20)),
    )
    row("toe: active cap 0.20 N·m/kg + 25 N·m/rad (default)", base)
    row("toe: previous default, box +-14.2 N·m", base.replace(toe_limits=ToeLimits(14.2, 14.2)))
    row("toe: locked (unbounded toe torque)", base, toe="locked")
    row(
        "strength: Winter 1991 alone (strength_calibration='winter1991', the previous default)",
        base.replace(strength_calibration="winter1991"),
    )
    row(
        "strength: Anderson's published means (strength_calibration='none')",
        base.replace(strength_calibration="none"),
    )
    for label, depths in (
        ("point contacts (heel_depth = ball_depth = 0, the paper's)", (0.0, 0.0)),
        ("heel patch only (ball_depth = 0)", (g.heel_depth, 0.0)),
        ("ball patch only (heel_depth = 0)", (0.0, g.ball_depth)),
    ):
        foot = dataclasses.replace(g, heel_depth=depths[0], ball_depth=depths[1])
        row(f"contact: {label}", base.replace(foot=foot))
    row("contact: the paper's flat rear toe (rear_toe='flat')", base, rear_toe="flat")
    lines.append("")
    lines.append(f"Total time {time.perf_counter() - t0:.0f} s.")
    DOCS.write_text("\n".join(lines) + "\n", encoding="utf-8")
    print(f"wrote {DOCS}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
