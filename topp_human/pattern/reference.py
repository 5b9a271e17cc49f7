"""The measured dynamics the path is held to: the trial's force plate and normative moments.

The default pattern is one recorded trial (Winter 2009, Appendix A: 56.7 kg, stride 0.987 s,
right heel contact at frames 28 and 97). Its force plate saw the right foot's stance (frames
28-69, Table A.5(a): ground reaction and centre of pressure), shipped as
``topp_human/data/winter2009_appendixA_force_plate.csv`` (provenance in
``PROVENANCE_gait.md``). With the right leg's gait phase ``phi = (frame - 28) / 69``:

* the whole-body ground reaction at phi is the right foot's at phi plus, by the symmetry of
  the stride, the right foot's at phi + 0.5 (the left foot);
* forces are per kg of the trial subject's mass, so that any subject compares;
* the right foot's centre of pressure is given relative to its lateral-malleolus marker and
  per metre of the trial's centre-of-pressure span (heel strike to the last loaded frame,
  0.259 m, the loaded length of the foot), so that it can be placed under a model's foot of
  any size.

Winter (1991)'s normal-cadence ensemble moments (hip, knee, ankle, N·m/kg) are given in this
library's sign convention (flexion and dorsiflexion positive; Winter's are extensor and
plantarflexor positive).
"""

from __future__ import annotations

import csv
from dataclasses import dataclass
from functools import cache

import numpy as np

from .io import data_text, winter1991_table

__all__ = ["ForcePlate", "force_plate", "winter1991_moments", "TRIAL_MASS", "TRIAL_PATTERN"]

#: The built-in pattern recorded in the same trial as the force plate.
TRIAL_PATTERN = "winter2009"

#: The Appendix A trial subject's mass [kg].
TRIAL_MASS = 56.7

#: Frames of the stride (right heel contact to the next) and the loaded frames of the plate.
HEEL_STRIKE_FRAME, NEXT_HEEL_STRIKE_FRAME, LAST_LOADED_FRAME = 28, 97, 69

FORCE_PLATE_FILE = "winter2009_appendixA_force_plate.csv"


@dataclass(frozen=True)
class ForcePlate:
    """The trial's right-foot force plate over one stride (see the module docstring).

    Attributes
    ----------
    phi : ndarray, shape (70,)
        Right-leg gait phase of the frames 28..97 [cycle fraction].
    force : ndarray, shape (70, 2)
        Right-foot ground reaction per kg (x forward, z up) [N/kg]; zero off the foot.
    cop : ndarray, shape (70,)
        Right-foot centre of pressure minus the lateral-malleolus marker, per metre of the
        loaded foot length [-]; nan where the foot is unloaded.
    cop_heel : ndarray, shape (70,)
        Right-foot centre of pressure from its position at heel strike, per loaded foot length
        (0 at the heel, 1 at the last loaded frame) [-]; nan where unloaded.
    foot_span : float
        The trial's centre-of-pressure span, heel strike to the last loaded frame [m].
    stance_end : float
        Gait phase of the last loaded frame [cycle fraction].
    """

    phi: np.ndarray
    force: np.ndarray
    cop: np.ndarray
    cop_heel: np.ndarray
    foot_span: float
    stance_end: float

    def pressure_heel_off(self, fraction: float) -> float:
        """The gait phase at which the centre of pressure passes ``fraction`` of the foot
        length from the heel (linear between frames) [cycle fraction]: where a foot whose toe
        joint lies there starts to turn about it (:mod:`topp_human.path.consistency`)."""
        c, phi = self.cop_heel, self.phi
        loaded = np.flatnonzero(np.isfinite(c))
        ahead = loaded[c[loaded] >= fraction]
        if ahead.size == 0 or ahead[0] == loaded[0]:
            raise ValueError(f"the trial's CoP never passes {fraction:.3f} foot lengths")
        i = int(ahead[0])
        t = (fraction - c[i - 1]) / (c[i] - c[i - 1])
        return float(phi[i - 1] + t * (phi[i] - phi[i - 1]))

    def right_foot(self, phi) -> np.ndarray:
        """Right-foot ground reaction per kg at gait phases phi (periodic) [N/kg], (N, 2)."""
        p = np.mod(np.asarray(phi, dtype=float), 1.0)
        return np.stack([np.interp(p, self.phi, self.force[:, k]) for k in (0, 1)], axis=-1)

    def whole_body(self, phi) -> np.ndarray:
        """Whole-body ground reaction per kg at right-leg gait phases phi [N/kg], (N, 2): the
        right foot at phi plus the left (the right at phi + 0.5)."""
        p = np.asarray(phi, dtype=float)
        return self.right_foot(p) + self.right_foot(p + 0.5)

    def right_cop(self, phi) -> np.ndarray:
        """Right-foot CoP relative to the ankle marker per loaded foot length at phi [-]; nan
        off the foot."""
        p = np.mod(np.asarray(phi, dtype=float), 1.0)
        loaded = np.isfinite(self.cop)
        out = np.interp(p, self.phi[loaded], self.cop[loaded])
        return np.where(p <= self.stance_end, out, np.nan)


@cache
def force_plate() -> ForcePlate:
    """The shipped force plate of the default pattern's trial (:class:`ForcePlate`)."""
    rows = list(csv.DictReader(data_text(FORCE_PLATE_FILE).splitlines()))
    frame = np.array([int(r["frame"]) for r in rows])
    sel = (frame >= HEEL_STRIKE_FRAME) & (frame <= NEXT_HEEL_STRIKE_FRAME)
    col = {k: np.array([float(r[k]) for r in rows])[sel] for k in rows[0] if k != "frame"}
    frame = frame[sel]
    phi = (frame - HEEL_STRIKE_FRAME) / (NEXT_HEEL_STRIKE_FRAME - HEEL_STRIKE_FRAME)
    force = np.stack([col["grf_x_N"], col["grf_z_N"]], axis=1) / TRIAL_MASS
    loaded = (frame <= LAST_LOADED_FRAME) & (col["grf_z_N"] > 0.0)
    cop_x = col["cop_x_m"]
    span = float(cop_x[loaded].max() - cop_x[loaded][0])
    cop = np.where(loaded, (cop_x - col["ankle_marker_x_m"]) / span, np.nan)
    cop_heel = np.where(loaded, (cop_x - cop_x[loaded][0]) / span, np.nan)
    end = float(phi[loaded].max())
    for a in (phi, force, cop, cop_heel):
        a.setflags(write=False)
    return ForcePlate(phi, force, cop, cop_heel, span, end)


@cache
def _winter1991():
    _, column = winter1991_table()
    phi = column("%gait cycle") / 100.0
    # Winter: hip and knee extensor +, ankle plantarflexor +; here flexion/dorsiflexion +
    return phi, {j: -column(f"{j} moment") for j in ("hip", "knee", "ankle")}


def winter1991_moments(phi) -> dict:
    """Winter (1991) normal-cadence joint moments of the right leg at gait phases phi
    (periodic), in this library's signs (flexion, dorsiflexion +) [N·m/kg].

    Returns
    -------
    dict of str to ndarray
        ``"hip"``, ``"knee"``, ``"ankle"``.
    """
    grid, table = _winter1991()
    p = np.mod(np.asarray(phi, dtype=float), 1.0)
    return {j: np.interp(p, grid, v, period=1.0) for j, v in table.items()}
