"""The reference paper's reported results, for side-by-side comparisons.

"A mathematical framework to study fast walking of human" (the nine-link model, Winter-type
normal pattern, Anderson et al. 2007 limits; young male, 70 kg, 1.70 m): Section 4 and
Figs. 7-14. Used by the command line's main job, by ``docs/reproduction.md`` and by the tests
that check which of its qualitative findings hold.
"""

from __future__ import annotations

from dataclasses import replace
from types import MappingProxyType

import numpy as np

from .errors import InfeasibleError, ToppHumanError
from .glossary import label
from .solver.options import SolveOptions

__all__ = ["PAPER", "comparison_rows", "step_findings"]

#: The paper's numbers and findings (units in the keys).
PAPER = MappingProxyType(
    {
        "step_length [m]": 0.70,
        "friction [-]": 0.67,
        "speed, Anderson limits [km/h]": 2.22,
        # "constant joint torque limit, from non-angle specific isometric torque data":
        # topp_human's torque_limits="isometric"
        "speed, isometric limits [km/h]": 5.47,
        "s_c1 [-]": 0.21,
        "s_c2 [-]": 0.58,
        "most saturated actuator": "stance ankle",
        "ranked second": "ZMP",
        "most restrictive phase": "SSP_FR",
    }
)

#: Row families that are muscle-driven actuators with Anderson limits (not the toe box).
MUSCLE_JOINTS = ("hip", "knee", "ankle")


def step_findings(result) -> dict:
    """The paper's qualitative quantities measured on a solved step.

    Parameters
    ----------
    result : Result

    Returns
    -------
    dict
        ``most saturated actuator`` (the muscle-driven joint, side and direction that binds
        longest over the step, as a row name), its share of the step time, the constraint
        ``ranked second`` over all rows and its share, ``most restrictive phase`` (where the
        slowest ṡ is) and ``slowest sdot [1/s]`` with its ``s``.
    """
    shares = result.step_saturation()
    muscle = [
        (k, v) for k, v in shares.items()
        if k.startswith("torque:") and k.split(":")[1].rsplit("_", 1)[0] in MUSCLE_JOINTS
    ]  # fmt: skip
    ranked = list(shares.items())
    i = int(np.argmin(result.sdot))
    phase = next(n for n, a, b in result.phases if a <= result.s[i] <= b)
    return {
        "most saturated actuator": muscle[0][0] if muscle else None,
        "its share [-]": muscle[0][1] if muscle else 0.0,
        "ranked first": ranked[0][0] if ranked else None,
        "first share [-]": ranked[0][1] if ranked else 0.0,
        "ranked second": ranked[1][0] if len(ranked) > 1 else None,
        "second share [-]": ranked[1][1] if len(ranked) > 1 else 0.0,
        "most restrictive phase": phase,
        "slowest sdot [1/s]": float(result.sdot[i]),
        "at s [-]": float(result.s[i]),
    }


def comparison_rows(result, config=None) -> list:
    """A solved step beside the paper's reported results, row by row.

    With the run configuration, the step is also solved with Anderson's published means (the
    paper's strength model), the constant isometric limits (the paper's comparison case) and
    the constant envelope of Anderson's limits; without it those rows say so.

    Parameters
    ----------
    result : Result
    config : RunConfig, optional
        The configuration ``result`` was solved from (:mod:`topp_human.config`).

    Returns
    -------
    list of (str, str, str)
        (quantity, topp_human's value, the paper's value), as text with units.
    """

    def speed_of(calibration=None, **changes) -> str:
        """The speed with another strength calibration or solve options (the main result's
        own when they change nothing)."""
        if config is None:
            return "- (needs the run configuration)"
        cfg = config
        run = (
            cfg
            if calibration is None
            else replace(cfg, subject=cfg.subject.replace(strength_calibration=calibration))
        )
        same = calibration in (None, cfg.subject.strength_calibration) and all(
            cfg.solve_options.get(k, SolveOptions.__dataclass_fields__[k].default) == v
            for k, v in changes.items()
        )
        try:
            other = result if same else run.solve(**changes)
        except InfeasibleError as exc:
            what = "proven" if exc.proven else "none found"
            where = f"{exc.phase}, s = {exc.s:.2f}" if exc.phase is not None else ""
            return f"no step ({what}; {where})"
        except ToppHumanError as exc:
            return f"{type(exc).__name__}"
        return f"{3.6 * other.average_speed:.2f} km/h"

    sub = result.subject
    f = step_findings(result)
    stride = result.steps > 1
    top = label(f["most saturated actuator"] or "none", stride)
    (_, _, sc1), (_, _, sc2) = result.phases[0], result.phases[1]
    published = speed_of(calibration="none")
    return [
        ("step length [m]", f"{result.path.step_length:.3f}", f"{PAPER['step_length [m]']:.2f}"),
        ("speed, Anderson limits",
         f"{result.speed_text()} ({sub.strength_calibration} calibration)",
         f"{PAPER['speed, Anderson limits [km/h]']} km/h"),
        ("  with Anderson's published means", published, "-"),
        ("speed, isometric limits", speed_of(torque_limits="isometric"),
         f"{PAPER['speed, isometric limits [km/h]']} km/h"),
        ("speed, constant envelope", speed_of(torque_limits="constant"), "-"),
        ("s_c1 / s_c2", f"{sc1:.3f} / {sc2:.3f}", f"{PAPER['s_c1 [-]']} / {PAPER['s_c2 [-]']}"),
        ("most saturated muscle actuator", f"{top} "
         f"({100 * f['its share [-]']:.0f} % of the step)", PAPER["most saturated actuator"]),
        ("constraints ranked 1st-3rd", "; ".join(
            f"{label(k, stride)} {100 * v:.0f} %"
            for k, v in list(result.step_saturation().items())[:3]),
         f"stance ankle, {PAPER['ranked second']}"),
        ("most restrictive phase", f"{f['most restrictive phase']} (slowest ṡ "
         f"{f['slowest sdot [1/s]']:.2f} /s at s = {f['at s [-]']:.2f})",
         PAPER["most restrictive phase"]),
    ]  # fmt: skip
