"""The reference values of ``tests/test_perf_equivalence.py`` (issue 20): speeds, step times,
phase boundaries and ṡ profiles of the issue's reference cases, from the code *before* the
speed-up, so that the faster solver can be checked to give the same results to 1e-6.

Produced by (from the repository root, on main after the sole patches and the trial's
calibration moved every result, before the second speed-up was merged; previously at 8e52f8c
and first at 98e9039)::

    PYTHONPATH=. python tests/data/make_perf_reference.py

which writes ``tests/data/perf_reference.json``. Do not re-run it after a change to the solver
unless the change is meant to move the results (the file is an oracle of the old code).
"""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]
sys.path.insert(0, str(ROOT))

import topp_human as th  # noqa: E402
from topp_human.constraints import PoweredAnkle  # noqa: E402

OUT = Path(__file__).with_name("perf_reference.json")


def cases() -> dict:
    """Case name -> (subject, solve keywords): the issue's reference cases."""
    device = PoweredAnkle("r", 150.0, 60.0, power=150.0, shank_mass=2.0, foot_mass=0.8)
    return {
        "default": (None, {}),
        "default one grid": (None, {"grid_tolerance": None}),
        "flat toe": (None, {"rear_toe": "flat"}),
        "isometric": (None, {"torque_limits": "isometric"}),
        "constant": (None, {"torque_limits": "constant"}),
        "static": (None, {"velocity_dependent": False}),
        "tangent fixed point": (None, {"fixed_point": "tangent", "grid_tolerance": None}),
        "socp": (None, {"engine": "socp", "grid_tolerance": None}),
        "prosthesis": (th.Subject(prosthesis=device), {"stride": False, "step_length": 0.6}),
        "male >65": (
            th.Subject(mass=70.0, height=1.70, sex="male", age_group=">65"),
            {"step_length": 0.6},
        ),
        "female 18-25 isometric": (
            th.Subject(mass=70.0, height=1.70, sex="female", age_group="18-25"),
            {"step_length": 0.6, "torque_limits": "isometric"},
        ),
        "male 55-65": (
            th.Subject(mass=70.0, height=1.70, sex="male", age_group="55-65"),
            {"step_length": 0.6, "grid_tolerance": None},
        ),
        "Anderson's means (no step)": (
            th.Subject(strength_calibration="none"),
            {"grid_tolerance": None},
        ),
    }


def record(subject, kw) -> dict:
    """What the equivalence test compares, for one case."""
    try:
        r = th.solve(subject, explain=False, **kw)
    except th.InfeasibleError as exc:
        return {"status": "infeasible", "proven": bool(exc.proven), "phase": exc.phase}
    return {
        "status": "ok",
        "average_speed": r.average_speed,
        "step_time": r.step_time,
        "phases": [[n, a, b] for n, a, b in r.phases],
        "grid_speeds": [[n, v] for n, v in r.grid_speeds],
        "n_grid": r.settings["n_grid"],
        "s": r.s.tolist(),
        "sdot": r.sdot.tolist(),
    }


def main() -> int:
    commit = subprocess.run(
        ["git", "-C", str(ROOT), "rev-parse", "HEAD"], capture_output=True, text=True
    ).stdout.strip()
    out = {
        "command": "PYTHONPATH=. python tests/data/make_perf_reference.py",
        "commit": commit,
        "cases": {},
    }
    for name, (subject, kw) in cases().items():
        out["cases"][name] = {"options": kw, **record(subject, kw)}
        print(name, out["cases"][name].get("average_speed"), file=sys.stderr, flush=True)
    OUT.write_text(json.dumps(out, indent=1) + "\n")
    print(f"wrote {OUT}", file=sys.stderr)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
