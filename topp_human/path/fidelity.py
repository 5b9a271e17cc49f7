"""How faithfully a step path follows its pattern: :meth:`StepPath.fidelity`.

For every joint (hip, knee, ankle, toe, both sides) the path's anatomical joint angle at path
position s is compared with the pattern's at the gait phase the path shows there,
:meth:`StepPath.gait_phase` (the left leg reads the pattern half a cycle later). The hip is
compared twice: with the hip angle the path follows by default (the pattern's thigh angle
measured from the model's trunk, ``hip_reference="thigh"``) and with the pattern's hip channel
as recorded; their difference is the once-per-stride swing of the pattern's trunk line, which a
single trunk shared by two mirror-symmetric legs cannot follow (``docs/step-path.md``). The toe
has no pattern channel; its rows report its range only. The hip height is compared with the
pattern's ``hip_height`` channel where the pattern has one, both as it is and after removing the
mean offset (the pattern was measured on another body).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ..errors import ConfigError
from . import jet as J

__all__ = ["JointFidelity", "Fidelity", "fidelity_of"]

#: Points over the step at which :meth:`StepPath.fidelity` compares the path with the pattern.
FIDELITY_POINTS = 2001


@dataclass(frozen=True)
class JointFidelity:
    """Deviation of one joint angle (or the hip height) from the pattern over the step.

    Attributes
    ----------
    name : str
        ``"hip_r"``, ..., ``"hip_height"``; ``"hip_r (recorded)"`` compares with the pattern's
        hip channel as recorded (the anatomical hip, thigh relative to trunk); ``"trunk"`` the
        trunk's absolute angle with the pattern's, ``"trunk (half-cycle part)"`` with its
        half-cycle-periodic part.
    rms, max : float or None
        Root-mean-square and largest absolute deviation over the step (uniform in s) [rad, or
        m for the hip height]; None where the pattern has no such channel.
    s_at_max : float or None
        Path position of the largest deviation [-].
    low, high : float
        Range of the path's value over the step [rad or m].
    """

    name: str
    rms: float | None
    max: float | None
    s_at_max: float | None
    low: float
    high: float


@dataclass(frozen=True)
class Fidelity:
    """The fidelity table of a step path (frozen).

    Attributes
    ----------
    rows : tuple of JointFidelity
        One row per joint and side (hip, knee, ankle, toe), then the recorded-hip rows and the
        hip height rows.
    hip_reference : str
        What the path's hip follows (``"thigh"`` or ``"recorded"``).
    """

    rows: tuple[JointFidelity, ...]
    hip_reference: str

    def __getitem__(self, name: str) -> JointFidelity:
        for row in self.rows:
            if row.name == name:
                return row
        raise ConfigError(
            f"no fidelity row {name!r}; the rows are: " + ", ".join(r.name for r in self.rows)
        )

    def worst(self, joints=("hip", "knee", "ankle")) -> tuple[float, float]:
        """Largest RMS and largest max deviation [rad] over the given joints (both sides)."""
        rows = [self[f"{j}_{s}"] for j in joints for s in "rl"]
        return max(r.rms for r in rows), max(r.max for r in rows)

    def to_text(self) -> str:
        """The table in degrees (angles) and centimetres (hip height)."""
        lines = [
            f"fidelity to the pattern (hip follows: {self.hip_reference}); deviation over the "
            "step, path range",
            f"  {'joint':24s} {'rms':>7s} {'max':>7s} {'at s':>6s}   {'range':>17s}",
        ]
        for r in self.rows:
            k = 100.0 if r.name.startswith("hip_height") else math.degrees(1.0)
            unit = "cm" if r.name.startswith("hip_height") else "deg"
            if r.rms is None:
                dev = f"{'-':>7s} {'-':>7s} {'-':>6s}"
            else:
                dev = f"{k * r.rms:7.2f} {k * r.max:7.2f} {r.s_at_max:6.3f}"
            lines.append(f"  {r.name:24s} {dev}   {k * r.low:7.2f} .. {k * r.high:7.2f} {unit}")
        return "\n".join(lines)


def _row(name, s, value, ref) -> JointFidelity:
    low, high = float(np.min(value)), float(np.max(value))
    if ref is None:
        return JointFidelity(name, None, None, None, low, high)
    dev = value - ref
    i = int(np.argmax(np.abs(dev)))
    sq = dev**2
    mean_sq = np.sum(0.5 * (sq[1:] + sq[:-1]) * np.diff(s)) / (s[-1] - s[0])
    rms = float(np.sqrt(mean_sq))
    return JointFidelity(name, rms, float(abs(dev[i])), float(s[i]), low, high)


def fidelity_of(path) -> Fidelity:
    """The :class:`Fidelity` of a :class:`~topp_human.path.StepPath`."""
    s = np.linspace(0.0, 1.0, FIDELITY_POINTS)
    phi = path.gait_phase(s)
    angles = path.joint_angles(s)
    model = path.model
    pj = J.variable(phi)
    rows = []
    for joint in ("hip", "knee", "ankle", "toe"):
        for side in "rl":
            ref = None if joint == "toe" else model.reference(joint, side, pj).v
            rows.append(_row(f"{joint}_{side}", s, angles[f"{joint}_{side}"], ref))
    ch = path.pattern.channels
    for side in "rl":
        recorded = ch["hip"](phi + (0.0 if side == "r" else 0.5))
        rows.append(_row(f"hip_{side} (recorded)", s, angles[f"hip_{side}"], recorded))
    q = path.q(s)
    # the trunk's absolute angle against the pattern's, and against its half-cycle-periodic
    # part (all a step that is the mirror of the next can follow)
    rows.append(_row("trunk", s, q[:, 2], ch["trunk"](phi)))
    rows.append(_row("trunk (half-cycle part)", s, q[:, 2], ch["trunk"].even()(phi)))
    z = q[:, 1]
    height = ch.get("hip_height") if hasattr(ch, "get") else None
    if height is not None:
        ref = height(phi)
        rows.append(_row("hip_height", s, z, ref))
        rows.append(_row("hip_height (shape)", s, z - np.mean(z), ref - np.mean(ref)))
    else:
        rows.append(_row("hip_height", s, z, None))
    return Fidelity(tuple(rows), path.hip_reference)
