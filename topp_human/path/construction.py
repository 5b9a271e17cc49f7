"""The step path as a function of the gait phase, given its fitted parameters.

:class:`PathModel` turns a phase table (:mod:`topp_human.path.phases`), a subject's leg
geometry, a gait pattern and a step length into formulas: for a parameter vector (the timing
map, the hip's position at heel strike and the corrections' coefficients, see
:class:`ParameterLayout`) it evaluates every phase's configuration at any gait phases, as jets.
The contacts hold by construction (each contact leg's ankle is placed from its contact point,
the support leg sets the hip height, a closed leg reaches its ankle by inverse kinematics), the
boundary conditions between phases hold exactly (:meth:`PathModel.boundaries`), and the
derivatives are exact (jets).

Boundary conditions. At each phase boundary the legs' states must join with equal values and
slopes. With the modes A (ending) and B (starting) of one leg:

* each free variable of B starts at A's end value and slope;
* each quantity B pins (e.g. the foot angle of a flat foot) that is free in A ends there at the
  pinned value with zero slope (the front foot lands flat at left toe-off);
* at the end of the step the next step begins with the legs swapped (the mirror): there the
  rule runs backwards, so the first phase's start is free and the last phase's variables end
  at the first phase's start state of the other leg, and the quantities the last phase pins
  that the first phase frees start pinned (the rear toe link starts flat).

The first phase is evaluated first, then each phase from the end state of the one before, so
no condition waits on a later one.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from types import MappingProxyType

import numpy as np

from . import jet as J
from .corrections import DEFAULT_DEGREE, Boundary, CorrectionBasis, correction_from_basis
from .jet import Jet
from .legs import (
    QUANTITIES,
    LegGeometry,
    closed_closure,
    leg_quantities,
    support_closure,
    swing_segments,
)
from .phases import table_name
from .timing import TIMING_ORDER, timing_jet

__all__ = ["PathModel", "ParameterLayout", "PhaseState", "HIP_REFERENCES"]

#: What the hip flexion of the path follows (``step_path(..., hip_reference=...)``):
#: ``"thigh"``, the pattern's thigh angle measured from the model's trunk (the pattern's trunk
#: angle, half-cycle-periodic part); ``"recorded"``, the pattern's hip channel as recorded.
HIP_REFERENCES = ("thigh", "recorded")

SIDES = ("r", "l")

#: Smallest angle between the support leg's hip-ankle line and the ground [rad].
MIN_SUPPORT_ELEVATION = math.radians(30.0)


def _other(side: str) -> str:
    return "l" if side == "r" else "r"


@dataclass(frozen=True)
class ParameterLayout:
    """Where each parameter sits in the flat parameter vector.

    The vector is ``[a_1..a_K, b_1..b_K, x_start, c(phase 0, "r", var 0), ...]``: the timing
    map's sine and cosine coefficients (:mod:`topp_human.path.timing`), the hip's horizontal
    position at heel strike relative to the front heel [m], then for each phase, leg and free
    variable (in table order) the coefficients of its correction's polynomial
    (:mod:`topp_human.path.corrections`).

    Attributes
    ----------
    order : int
        K, the timing map's number of harmonics.
    blocks : tuple of ((int, str, str), slice)
        ((phase index, side, variable), slice in the vector).
    size : int
        Length of the vector.
    """

    order: int
    blocks: tuple
    size: int

    @property
    def timing(self) -> tuple[slice, slice]:
        """Slices of the sine and cosine coefficients."""
        k = self.order
        return slice(0, k), slice(k, 2 * k)

    @property
    def start(self) -> int:
        """Index of x_start."""
        return 2 * self.order

    def slice_of(self, key) -> slice:
        """The slice of one correction's coefficients."""
        for k, sl in self.blocks:
            if k == key:
                return sl
        raise KeyError(key)


@dataclass
class PhaseState:
    """A phase's configuration at some gait phases (jets).

    Attributes
    ----------
    q : list of Jet
        The 11 coordinates in the order of :data:`~topp_human.dynamics.COORDINATES`.
    legs : dict of str to dict of str to Jet
        Per side, the leg's quantities (:data:`~topp_human.path.legs.QUANTITIES`).
    values : dict
        Per side, the free variables.
    penalties : list of (str, ndarray)
        Quantities that must be >= 0 for a valid path, with what each means [rad or m].
    """

    q: list
    legs: dict
    values: dict
    penalties: list


class PathModel:
    """Formulas of the step path for a phase table, a subject, a pattern and a step length.

    Parameters
    ----------
    geometry : LegGeometry
    pattern : GaitPattern
    step_length : float
        D_s [m].
    phases : tuple of Phase
        The phase table (:data:`~topp_human.path.phases.CONTACT_MODELS`).
    hip_reference : {"thigh", "recorded"}
        See :data:`HIP_REFERENCES`.
    degree : int
        Degree of each correction's free polynomial.
    continuity : {1, 2}, default 2
        Smoothness across the phase joins: 2 matches value, slope and curvature of every
        variable (the accelerations do not jump), 1 value and slope only.
    trunk_order : int, default 0
        Harmonics K_t of the trunk's correction (0: the trunk follows the pattern's, see
        :meth:`trunk`).
    heel_off : float, optional
        The right heel-off event [cycle fraction], the end of SSP_FF; default the pattern's
        (``pattern.right_heel_off``, from its foot angle).
    """

    def __init__(
        self, geometry: LegGeometry, pattern, step_length: float, phases, hip_reference="thigh",
        degree: int = DEFAULT_DEGREE, continuity: int = 2, trunk_order: int = 0,
        heel_off: float | None = None,
    ):  # fmt: skip
        self.geometry = geometry
        self.pattern = pattern
        self.step_length = float(step_length)
        self.phases = tuple(phases)
        self.contact_model = table_name(self.phases)
        self.hip_reference = hip_reference
        self.degree = int(degree)
        if continuity not in (1, 2):
            raise ValueError(f"continuity = {continuity!r} must be 1 or 2")
        self.c2 = continuity == 2
        self.trunk_order = int(trunk_order)
        ch = pattern.channels
        self._ch = ch
        self._trunk = ch["trunk"].even()
        events = {
            "left_toe_off": float(pattern.left_toe_off),
            "right_heel_off": float(pattern.right_heel_off if heel_off is None else heel_off),
            "left_heel_strike": 0.5,
        }
        self.events = MappingProxyType(events)
        bounds = [0.0] + [events[p.end_event] for p in self.phases]
        self.intervals = tuple(zip(bounds[:-1], bounds[1:], strict=True))
        self.contact_x = tuple(
            {
                s: p.leg(s).contact_x(geometry, self.step_length)
                for s in SIDES
                if p.leg(s).contact is not None
            }
            for p in self.phases
        )
        blocks, i = [], 2 * TIMING_ORDER + 1
        for k, p in enumerate(self.phases):
            for s in SIDES:
                for v in p.leg(s).variables:
                    blocks.append(((k, s, v), slice(i, i + self.degree + 1)))
                    i += self.degree + 1
        if self.trunk_order > 0:
            n_trunk = 2 * self.trunk_order + 1
            blocks.append((("trunk",), slice(i, i + n_trunk)))
            i += n_trunk
        self.layout = ParameterLayout(TIMING_ORDER, tuple(blocks), i)
        self._ref_cache: dict = {}
        self._ends_cache: dict = {}
        self._memo: dict = {}

    # ------------------------------------------------------------------------ references
    def reference(self, name: str, side: str, phi: Jet) -> Jet:
        """The pattern's value of a leg quantity (or ``"trunk"``) at gait phase phi.

        The left leg reads the pattern half a cycle later. ``alpha`` is the pattern's foot
        angle; ``gamma`` and ``toe`` have no pattern channel (0).
        """
        ch = self._ch
        if name == "trunk":
            return J.compose(self._trunk, phi)
        p = phi + (0.0 if side == "r" else 0.5)
        if name == "hip":
            hip = J.compose(ch["hip"], p)
            if self.hip_reference == "thigh":
                hip = hip + J.compose(ch["trunk"], p) - J.compose(self._trunk, p)
            return hip
        if name in ("knee", "ankle"):
            return J.compose(ch[name], p)
        if name == "alpha":
            return J.compose(ch["foot"], p)
        return J.const(np.zeros_like(phi.v))

    def _memoised(self, key, phi: Jet, build):
        """``build()`` memoised on the identity of the jet ``phi`` (the fit reuses its jets)."""
        hit = self._memo.get((key, id(phi)))
        if hit is not None and hit[0] is phi:
            return hit[1]
        value = build()
        if len(self._memo) > 4096:
            self._memo.clear()
        self._memo[(key, id(phi))] = (phi, value)
        return value

    def reference_ends(self, name: str, side: str, k: int):
        """The pattern's (value, d/dphi, d²/dphi²) of a quantity at both ends of phase k."""
        key = (name, side, k)
        hit = self._ends_cache.get(key)
        if hit is None:
            a, b = self.intervals[k]
            r = self.reference(name, side, J.variable(np.array([a, b])))
            hit = tuple((float(r.v[i]), float(r.d1[i]), float(r.d2[i])) for i in (0, 1))
            self._ends_cache[key] = hit
        return hit

    def reference_at(self, name: str, side: str, phi: np.ndarray) -> Jet:
        """:meth:`reference` at fixed gait phases (d/dphi), memoised (the fit asks often)."""
        key = (name, side, phi.tobytes())
        hit = self._ref_cache.get(key)
        if hit is None:
            hit = self.reference(name, side, J.variable(phi))
            if len(self._ref_cache) > 512:
                self._ref_cache.clear()
            self._ref_cache[key] = hit
        return hit

    # ------------------------------------------------------------------------ parameters
    def timing(self, params: np.ndarray):
        """The timing coefficients (a, b) of a parameter array (shape (P,) or (B, P))."""
        sa, sb = self.layout.timing
        return params[..., sa], params[..., sb]

    def x_hip(self, params: np.ndarray, phi: Jet) -> Jet:
        """x_hip = x_start + D_s s(phi) as a jet in phi."""
        a, b = self.timing(params)
        start = params[..., self.layout.start]
        if params.ndim == 2:
            start = start[:, None]
        return start + self.step_length * timing_jet(phi, a, b)

    def coefficients(self, params: np.ndarray, key) -> np.ndarray:
        return params[..., self.layout.slice_of(key)]

    def trunk(self, params: np.ndarray, phi: Jet) -> Jet:
        """The trunk's absolute angle at gait phases phi [rad].

        The pattern's trunk angle, its half-cycle-periodic part (the model's trunk is the same
        in both steps of a stride, so the step is periodic by the mirror), plus, when
        ``trunk_order`` K_t > 0, a correction of the same period,
        ``c_0 + sum_k c_k sin(4 pi k phi) + d_k cos(4 pi k phi)`` (k = 1..K_t), fitted with
        the rest of the path: the trunk carries two thirds of the mass, and its lean and
        sway place the centre of pressure.
        """
        trunk = self._memoised(
            ("ref", "trunk", "r"), phi, lambda: self.reference("trunk", "r", phi)
        )
        if self.trunk_order == 0:
            return trunk
        c = self.coefficients(params, ("trunk",))
        k_t = self.trunk_order
        w = 4.0 * math.pi * np.arange(1, k_t + 1)
        arg = np.asarray(phi.v, dtype=float)[..., None] * w
        sn, cs = np.sin(arg), np.cos(arg)
        a, b = c[..., 1 : k_t + 1], c[..., k_t + 1 :]
        if c.ndim == 1:
            f0 = c[0] + sn @ a + cs @ b
            f1 = (cs * w) @ a - (sn * w) @ b
            f2 = -(sn * w**2) @ a - (cs * w**2) @ b
        else:
            f0 = c[:, :1] + a @ sn.T + b @ cs.T
            f1 = a @ (cs * w).T - b @ (sn * w).T
            f2 = -(a @ (sn * w**2).T) - b @ (cs * w**2).T
        return trunk + phi.chain(f0, f1, f2)

    # ------------------------------------------------------------------------ evaluation
    def evaluate(self, k: int, params, phi: Jet, x_hip: Jet, bcs) -> PhaseState:
        """The configuration of phase k at the gait phases of the jet ``phi``.

        Parameters
        ----------
        k : int
            Phase index.
        params : ndarray, shape (P,) or (B, P)
            Parameter vector(s).
        phi : Jet
            Gait phases (values shape (N,)); the derivatives are with respect to whatever
            ``phi`` is a function of.
        x_hip : Jet
            Hip forward position at those points [m], same differentiation variable.
        bcs : list
            Boundary conditions from :meth:`boundaries`.
        """
        phase = self.phases[k]
        g = self.geometry
        a, b = self.intervals[k]
        trunk = self.trunk(params, phi)
        zero = J.const(np.zeros_like(phi.v))
        values = {}
        for s in SIDES:
            values[s] = {}
            for v in phase.leg(s).variables:
                start, end = bcs[k][s][v]
                basis = self._memoised(
                    ("basis", k, start is not None, end is not None), phi,
                    lambda s0=start, e0=end: CorrectionBasis(
                        phi, a, b, s0 is not None, e0 is not None, self.degree, c2=self.c2
                    ),
                )  # fmt: skip
                ref = self._memoised(("ref", v, s), phi, lambda v=v, s=s: self.reference(v, s, phi))
                values[s][v] = correction_from_basis(
                    basis, self.coefficients(params, (k, s, v)), ref,
                    self.reference_ends(v, s, k), start, end,
                )  # fmt: skip
        penalties = []
        segments = {}
        sup = phase.support
        mode = phase.leg(sup)
        contact = mode.place(values[sup], g, self.contact_x[k][sup], zero)
        z_hip, thigh, shank, reach = support_closure(
            g, x_hip, contact.ankle_x, contact.ankle_z, values[sup]["knee"]
        )
        lift = math.sin(MIN_SUPPORT_ELEVATION) * (g.thigh + g.shank)
        penalties.append(
            (f"the {sup} support leg stays {math.degrees(MIN_SUPPORT_ELEVATION):.0f} deg or more "
             "above the ground", (reach.v - lift**2) / (g.thigh + g.shank))
        )  # fmt: skip
        penalties += _labelled(mode, sup, values[sup])
        segments[sup] = (thigh, shank, contact.foot, contact.toe)
        other = _other(sup)
        mode_o = phase.leg(other)
        if mode_o.role == "closed":
            contact_o = mode_o.place(values[other], g, self.contact_x[k][other], zero)
            thigh, shank, _, excess = closed_closure(
                g, x_hip, z_hip, contact_o.ankle_x, contact_o.ankle_z
            )
            penalties.append((f"the {other} leg reaches its contact with the knee flexed", -excess))
            penalties += _labelled(mode_o, other, values[other])
            segments[other] = (thigh, shank, contact_o.foot, contact_o.toe)
        else:
            vo = values[other]
            segments[other] = swing_segments(trunk, vo["hip"], vo["knee"], vo["ankle"], vo["toe"])
            heights = self._clearance(x_hip, z_hip, segments[other])
            for point, h in zip(("heel", "toe joint", "toe tip"), heights, strict=True):
                penalties.append((f"the {other} swing foot's {point} stays above the ground", h))
        legs = {s: leg_quantities(trunk, *segments[s]) for s in SIDES}
        q = [x_hip, z_hip, trunk, *segments["r"], *segments["l"]]
        return PhaseState(q, legs, values, penalties)

    def _clearance(self, x_hip, z_hip, segments) -> list:
        """Heights of the swing foot's heel, toe joint and toe tip [m] (must be >= 0)."""
        g = self.geometry
        thigh, shank, foot, toe = (np.asarray(j.v) for j in segments)
        ankle_z = np.asarray(z_hip.v) + g.thigh * np.sin(thigh) + g.shank * np.sin(shank)
        c, s = np.cos(foot), np.sin(foot)
        heel = ankle_z - g.heel_back * s - g.ankle_height * c
        joint = ankle_z + g.toe_forward * s - g.ankle_height * c
        tip = joint + g.toe_length * np.sin(toe)
        return [heel, joint, tip]

    def _point(self, phi_value: float) -> Jet:
        key = ("point", float(phi_value))
        hit = self._memo.get(key)
        if hit is None:
            hit = self._memo[key] = J.variable(np.array([float(phi_value)]))
        return hit

    def state_at(self, k: int, params, phi_value: float, bcs) -> dict:
        """Leg quantities of phase k at one gait phase: per side, name -> (value, d/dphi)."""
        phi = self._point(phi_value)
        st = self.evaluate(k, params, phi, self.x_hip(params, phi), bcs)
        return {s: {n: _boundary(st.legs[s][n], self.c2) for n in QUANTITIES} for s in SIDES}

    def _empty_boundaries(self) -> list:
        """Boundary conditions with only the pins filled in (see the module docstring)."""
        phases = self.phases
        bcs = [{s: {v: [None, None] for v in p.leg(s).variables} for s in SIDES} for p in phases]
        zero = Boundary(0.0, 0.0, 0.0 if self.c2 else None)
        for k in range(1, len(phases)):  # pins of B on the variables of A, at A's end
            for s in SIDES:
                for quantity in phases[k].leg(s).pins:
                    if quantity in bcs[k - 1][s]:
                        bcs[k - 1][s][quantity][1] = zero
        for s in SIDES:  # the mirror: the last phase's pins start the first phase
            for quantity in phases[-1].leg(s).pins:
                if quantity in bcs[0][_other(s)]:
                    bcs[0][_other(s)][quantity][0] = zero
        return bcs

    def _chain(self, bcs, k: int, previous: dict, first: dict) -> None:
        """Fill phase k's conditions from the end state of phase k - 1 (and, for the last
        phase, from the first phase's start state)."""
        for s in SIDES:
            for v in bcs[k][s]:
                bcs[k][s][v][0] = previous[s][v]
        if k == len(self.phases) - 1:
            for s in SIDES:
                for v in bcs[k][s]:
                    bcs[k][s][v][1] = first[_other(s)][v]

    def boundaries(self, params) -> list:
        """The boundary conditions of every free variable (see the module docstring).

        Returns
        -------
        list of dict
            ``bcs[k][side][variable] = [start, end]``, each a
            :class:`~topp_human.path.corrections.Boundary` or None.
        """
        bcs = self._empty_boundaries()
        first = self.state_at(0, params, self.intervals[0][0], bcs)
        for k in range(1, len(self.phases)):
            previous = self.state_at(k - 1, params, self.intervals[k - 1][1], bcs)
            self._chain(bcs, k, previous, first)
        return bcs

    def evaluate_all(self, params, phis: list) -> list:
        """Every phase at gait phases that include both ends of each phase, in one pass.

        ``phis[k]`` is a jet in phi (``J.variable``) whose first and last points are phase
        k's ends; the boundary conditions are taken from those end points as the phases are
        evaluated in order, which costs no extra evaluation (the fit's objective).

        Returns
        -------
        list of PhaseState
        """
        bcs = self._empty_boundaries()
        states = []
        first = None
        for k, phi in enumerate(phis):
            st = self.evaluate(k, params, phi, self.x_hip(params, phi), bcs)
            states.append(st)
            if k == 0:
                first = {s: {n: _boundary(st.legs[s][n][..., :1], self.c2) for n in QUANTITIES}
                         for s in SIDES}  # fmt: skip
            if k + 1 < len(phis):
                end = {s: {n: _boundary(st.legs[s][n][..., -1:], self.c2) for n in QUANTITIES}
                       for s in SIDES}  # fmt: skip
                self._chain(bcs, k + 1, end, first)
        return states


def _labelled(mode, side, values) -> list:
    return [(f"{side} {mode.kind}: {text}", j.v) for text, j in mode.inequalities(values)]


def _boundary(j: Jet, c2: bool = False) -> Boundary:
    v, d, c = np.asarray(j.v), np.asarray(j.d1), np.asarray(j.d2)
    v, d, c = (
        np.broadcast_to(x, np.broadcast_shapes(v.shape, d.shape, c.shape)) for x in (v, d, c)
    )
    if v.ndim >= 1 and v.shape[-1] == 1:
        v, d, c = v[..., 0], d[..., 0], c[..., 0]
    if v.ndim == 1:  # batch (B,) -> (B, 1) to broadcast against (B, N)
        v, d, c = v[:, None], d[:, None], c[:, None]
    else:
        v, d, c = float(v), float(d), float(c)
    return Boundary(v, d, c if c2 else None)
