"""Which torques must an ankle give for this pattern to be walked at all? The ankle torque band.

For one ankle, :func:`ankle_torque_band` bounds the torque it must give at every grid point of
the step (or stride), whatever the device, from a relaxation: the ankle's own limits are
dropped (a :class:`~topp_human.constraints.PoweredAnkle` far beyond any torque a step needs,
:data:`FREE_TORQUE`, with the prosthetic side's toe locked), every other constraint is kept,
and the velocity envelope (:func:`~topp_human.solver.relaxation.speed_bounds`) of that problem
bounds ṡ² at each point. At grid point i the band is the interval of ankle torques that the
rows of the stages meeting there admit with ṡ² in its window and the next state in its
window (two LPs per stage, widened by the envelope's margin, never narrowed), intersected
over the stage before and the stage after. Every step of every ankle device whose torques stay
within :data:`FREE_TORQUE` lies in these windows and meets these rows, so its ankle torque at
s_i lies in the band: the band is a necessary condition. (At a point where s̈ jumps, or
at a phase boundary where the contacts change, a device's torque may jump too: the stage
before and the stage after each bound their own torque there, kept apart as ``before`` and
``after``; a passive law fixes the torque by the state, so for it both bounds hold at once and
the band is their intersection.)

A passive spring without damping gives ``tau_i = -k (theta_i - theta_0)`` at the path's ankle
angles theta_i. :meth:`TorqueBand.spring_fit` finds the spring (k >= 0, theta_0) closest to
the band, by a linear program in (k, k theta_0, t): minimise t subject to
``lo_i - t <= -k theta_i + k theta_0 <= hi_i + t``. If the smallest t is positive, **no linear
spring of any stiffness and neutral angle has a step** (on this grid): the tutorial
``docs/tutorials/prosthesis.md`` shows the band and the closest spring.
"""

from __future__ import annotations

import logging
import math
from dataclasses import dataclass

import numpy as np
from scipy.optimize import linprog

from ..constraints import PoweredAnkle
from ..constraints.prosthesis import MASS_RANGES, PROSTHESIS_SIDES
from ..dynamics.conventions import JOINTS, joint_angles
from ..errors import ConfigError, InfeasibleError, NoStep
from ..subject import Subject
from .fixed_point import windows
from .options import SolveOptions
from .passes import X_CAP, stage_rows_to
from .problem import DEFAULT_N_GRID, build_problem
from .relaxation import interval, speed_bounds

logger = logging.getLogger(__name__)

__all__ = ["FREE_TORQUE", "SpringFit", "TorqueBand", "ankle_torque_band"]

#: The box [N·m] of the ankle whose torque is left free: far beyond any ankle torque of a step
#: (the intact ankle's peak isometric plantarflexion torque is 180 N·m at 70 kg).
FREE_TORQUE = 1000.0


@dataclass(frozen=True)
class SpringFit:
    """The linear spring closest to a torque band.

    Attributes
    ----------
    stiffness : float
        k [N·m/rad], >= 0.
    neutral : float
        theta_0 [rad] (nan when k = 0).
    gap : float
        The smallest t [N·m] with ``lo - t <= -k (theta - theta_0) <= hi + t`` at every grid
        point: 0 when some spring stays in the band, else how far the best one leaves it.
    worst_s : float
        Where it leaves it most [-].
    """

    stiffness: float
    neutral: float
    gap: float
    worst_s: float


@dataclass(frozen=True)
class TorqueBand:
    """The ankle torques a step can have at each grid point (see the module docstring).

    Attributes
    ----------
    joint : str
        ``"ankle_r"`` or ``"ankle_l"``.
    s : ndarray, shape (N + 1,)
        Grid points [-] ([0, 2] for a stride).
    theta : ndarray, shape (N + 1,)
        The path's ankle angle there [rad] (anatomical: dorsiflexion positive).
    lo, hi : ndarray, shape (N + 1,)
        The band [N·m] (anatomical: dorsiflexing torque positive) for a torque fixed by the
        state (both sides' bounds at once).
    before, after : ndarray, shape (N + 1, 2)
        ``[min, max]`` [N·m] of the torque the stage before a point ends with, and the one the
        stage after it starts with (inf where there is no such stage).
    phases : tuple of (str, float, float)
        The phases, as in :attr:`~topp_human.Result.phases`.
    """

    joint: str
    s: np.ndarray
    theta: np.ndarray
    lo: np.ndarray
    hi: np.ndarray
    before: np.ndarray
    after: np.ndarray
    phases: tuple

    def spring_fit(self) -> SpringFit:
        """The spring ``tau = -k (theta - theta_0)``, k >= 0, closest to the band (an LP)."""
        n = self.s.size
        # variables (k, b, t), tau = -k theta + b; rows: -k theta + b - t <= hi, k theta - b - t
        # <= -lo
        A = np.zeros((2 * n, 3))
        A[:n, 0], A[:n, 1], A[:n, 2] = -self.theta, 1.0, -1.0
        A[n:, 0], A[n:, 1], A[n:, 2] = self.theta, -1.0, -1.0
        rhs = np.concatenate([self.hi, -self.lo])
        res = linprog([0.0, 0.0, 1.0], A_ub=A, b_ub=rhs, method="highs",
                      bounds=[(0.0, 1e6), (-1e6, 1e6), (0.0, None)])  # fmt: skip
        if res.status != 0:  # pragma: no cover - the LP always has a solution (t large)
            raise InfeasibleError(f"spring fit failed: {res.message}")
        k, b, t = (float(v) for v in res.x)
        law = -k * self.theta + b
        excess = np.maximum(law - self.hi, self.lo - law)
        return SpringFit(
            stiffness=k,
            neutral=b / k if k > 0.0 else math.nan,
            gap=max(t, 0.0),
            worst_s=float(self.s[int(np.argmax(excess))]),
        )


def ankle_torque_band(subject=None, *, side: str = "r", **solve_options) -> TorqueBand:
    """The torque band of one ankle (see the module docstring).

    Parameters
    ----------
    subject : Subject, optional
        Default :meth:`~topp_human.Subject.default`; a prosthesis on ``side`` is replaced by
        the free ankle (its segment masses kept), one on the other side kept.
    side : {"r", "l"}
        The ankle (``"r"``: the step's stance leg).
    **solve_options
        Options of :func:`~topp_human.solve` (``step_length``, ``n_grid``, ``stride``,
        ``friction``, ...); ``stride`` defaults to a stride, the free ankle being a prosthesis.

    Returns
    -------
    TorqueBand

    Raises
    ------
    InfeasibleError
        Proven: no step exists even with the ankle free (then no device helps).
    """
    if side not in PROSTHESIS_SIDES:
        raise ConfigError(f"side = {side!r} is not one of {PROSTHESIS_SIDES}.")
    subject = Subject.default() if subject is None else subject
    others = [p for p in subject.prosthesis if p.side != side]
    masses = {  # a prosthesis on this side keeps its segments' masses
        k: getattr(p, k) for p in subject.prosthesis if p.side == side for k in MASS_RANGES
    }
    free = subject.intact().replace(
        prosthesis=[*others, PoweredAnkle(side, FREE_TORQUE, FREE_TORQUE, **masses)]
    )
    options = SolveOptions(**{"explain": False, **solve_options})
    n_grid = DEFAULT_N_GRID if options.n_grid is None else options.n_grid
    problem = build_problem(free, options, n_grid)
    try:
        bounds = speed_bounds(problem, options.periodic)
    except NoStep as exc:  # the edge of the public function: the caller's error
        raise InfeasibleError(exc.verdict) from exc
    stages = problem.stages(windows(problem.prepared, bounds.lb, bounds.ub, kind="outer"))
    joint = f"ankle_{side}"
    col = JOINTS.index(joint)
    n = stages.s.size
    sides = {end: np.tile([-math.inf, math.inf], (n, 1)) for end in (False, True)}
    theta = np.zeros(n)
    ub = np.minimum(bounds.ub, X_CAP)
    first = 0
    for ph in stages.phases:
        m = ph.s.size
        k_w = ph.dyn.spec.actuated.index(joint)  # the ankle's column in w
        e = ph.elim
        theta[first : first + m] = joint_angles(ph.dyn.q)[:, col]
        for j in range(m - 1):
            i = first + j  # the stage, and its start point
            G, h = stage_rows_to(stages, i, (bounds.lb[i + 1], ub[i + 1]))
            kk = int(stages.k[i])
            delta = stages.delta[i]
            for end in (False, True):
                c = np.zeros(G.shape[1])
                p = j + 1 if end else j
                wu, wx = e.Wu[p, k_w], e.Wx[p, k_w]
                c[0] = wu + (2.0 * delta * wx if end else 0.0)
                c[1] = wx
                c[-1] = wu if end else -wu
                if kk:
                    off = 2 + kk if end else 2
                    c[off : off + kk] = e.Nz[p, k_w]
                rng = interval(c, G, h, problem.backend)
                if rng is None:
                    raise InfeasibleError(
                        f"the free-ankle relaxation has an empty stage at s = {stages.s[i]:.4f}"
                    )
                point = i + 1 if end else i
                sides[end][point] = [rng[0] + e.Wc[p, k_w], rng[1] + e.Wc[p, k_w]]
        first += m - 1
    logger.info("ankle torque band of %s: %d points", joint, n)
    before, after = sides[True], sides[False]
    lo = np.maximum(before[:, 0], after[:, 0])
    hi = np.minimum(before[:, 1], after[:, 1])
    phases = tuple((ph.label, float(ph.s[0]), float(ph.s[-1])) for ph in stages.phases)
    return TorqueBand(joint, stages.s.copy(), theta, lo, hi, before, after, phases)
