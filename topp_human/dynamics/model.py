"""Rigid-body kinematics and dynamics of the nine-link planar human, vectorised over configurations.

Every body point ``p`` is the hip point plus a sum of rotated constant vectors,
``p(q) = hip + sum_k R(theta_k) r_k`` (``r_k`` is the point's "vector table": the local vector
from the proximal joint of link ``k`` to the next joint on the way to the point, or to the point
itself on its own link). Hence

* ``dp/d(x_hip, z_hip) = I``, ``dp/dtheta_k = R(theta_k) S r_k`` with ``S`` the 90 degree rotation;
* ``dJ/dt qd = -sum_k R(theta_k) r_k thetadot_k**2`` (only squared angular velocities);
* with per-link CoM tables ``r_ik``, the constant matrices ``A_jk = sum_i m_i r_ij . r_ik`` and
  ``B_jk = sum_i m_i r_ij x r_ik`` give the angular block of the mass matrix
  ``M_jk = A_jk cos(theta_k - theta_j) - B_jk sin(theta_k - theta_j) + delta_jk I_j`` and the
  velocity terms ``h_j = -sum_k (B_jk cos(theta_k - theta_j) + A_jk sin(theta_k - theta_j))
  thetadot_k**2``, obtained from ``h = sum_i m_i J_iᵀ (dJ_i/dt qd)``.

Equations of motion::

    M(q) qdd + h(q, qd) = G.T tau + sum_p J_p(q).T F_p ,   h = velocity_terms + gravity .

Batch convention: every function takes ``q`` (and ``qd``, ``qdd``) with shape ``(..., 11)`` and
returns arrays whose leading dimensions are the (broadcast) batch shape of the inputs. A single
configuration of shape ``(11,)`` therefore gives an unbatched result (e.g. ``(11, 11)`` for the
mass matrix), a stack ``(N, 11)`` gives ``(N, 11, 11)``. Inputs are not checked for finiteness
(NaN propagates).
"""

from __future__ import annotations

import logging
import math
from collections.abc import Mapping
from dataclasses import dataclass

import numpy as np

from ..errors import ConfigError
from .conventions import (
    JOINT_ANGLE_JACOBIAN,
    LANDMARKS,
    LINKS,
    N_Q,
    PARENT,
    PATCH_LANDMARKS,
    joint_angles,
    joint_torque_to_generalized,
)

__all__ = ["LinkParams", "FootPoints", "PlanarHumanModel", "STANDARD_GRAVITY"]

logger = logging.getLogger(__name__)

#: Default gravitational acceleration [m/s^2].
STANDARD_GRAVITY = 9.81

_N_LINKS = len(LINKS)
_LINK_INDEX = {name: i for i, name in enumerate(LINKS)}


def _branch_root(link: str) -> str:
    while PARENT[link] is not None:
        link = PARENT[link]
    return link


#: Pairs ``j < k`` of link indices on the same branch of the tree (trunk, right leg, left leg).
#: The mass-matrix constants ``A_jk``, ``B_jk`` vanish for links on different branches, since
#: no link's vector table has entries on two branches; only these pairs are evaluated.
_PAIRS = [
    (j, k)
    for j in range(_N_LINKS)
    for k in range(j + 1, _N_LINKS)
    if _branch_root(LINKS[j]) == _branch_root(LINKS[k])
]
_PAIR_J = np.array([j for j, _ in _PAIRS])
_PAIR_K = np.array([k for _, k in _PAIRS])
#: Links whose ``length`` (proximal to distal joint along the link axis) is used.
_LENGTH_LINKS = ("trunk", "thigh_r", "shank_r", "thigh_l", "shank_l")


@dataclass(frozen=True)
class LinkParams:
    """Inertial (and, for trunk/thigh/shank, geometric) parameters of one link.

    Attributes
    ----------
    mass : float
        Mass [kg], > 0.
    com_local : tuple of float
        Centre of mass in the link frame ``(a, b)`` [m]: ``a`` along the link axis from the
        proximal joint, ``b`` along the normal (counter-clockwise).
    inertia : float
        Moment of inertia about the CoM, about the sagittal axis [kg m^2], > 0.
    length : float or None
        Proximal to distal joint distance along the axis [m]. Required (> 0) for ``trunk``
        (hip to shoulder), ``thigh_*`` (hip to knee) and ``shank_*`` (knee to ankle); ignored for
        ``foot_*`` and ``toe_*`` (their points come from :class:`FootPoints`).
    """

    mass: float
    com_local: tuple[float, float]
    inertia: float
    length: float | None = None


@dataclass(frozen=True)
class FootPoints:
    """Foot geometry in the foot frame (origin ankle, axis along the sole), same for both feet.

    Attributes
    ----------
    ankle_height : float
        Height of the ankle above the sole line [m]; heel and toe joint are at local ``b = -h``.
    heel_back : float
        Heel is ``heel_back`` behind the ankle along the sole [m] (local ``a = -heel_back``).
    toe_forward : float
        Toe joint is ``toe_forward`` ahead of the ankle along the sole [m].
    toe_length : float
        Toe joint to toe tip, along the toe link axis [m].
    heel_depth, ball_depth : float, default 0
        How far above the ground a point of the sole may lie and still carry load [m], when
        the foot pivots on its heel or on its toe joint
        (:class:`~topp_human.subject.FootGeometry`): they place the patch edges
        :data:`~topp_human.dynamics.PATCH_LANDMARKS` (``fore``, ``hind``). 0: point contacts.
    """

    ankle_height: float
    heel_back: float
    toe_forward: float
    toe_length: float
    heel_depth: float = 0.0
    ball_depth: float = 0.0


def _positive(where: str, value, allow_zero: bool = False) -> float:
    try:
        v = float(value)
    except (TypeError, ValueError):
        raise ConfigError(f"{where} = {value!r} is not a number.") from None
    ok = math.isfinite(v) and (v >= 0.0 if allow_zero else v > 0.0)
    if not ok:
        bound = ">= 0" if allow_zero else "> 0"
        raise ConfigError(f"{where} = {value!r} must be a finite number {bound}.")
    return v


def _get(record, attr: str, where: str):
    try:
        return getattr(record, attr)
    except AttributeError:
        raise ConfigError(f"{where} has no attribute {attr!r}.") from None


def _link_params(name: str, record) -> LinkParams:
    where = f"link {name!r}"
    mass = _positive(f"{where} mass", _get(record, "mass", where))
    inertia = _positive(f"{where} inertia", _get(record, "inertia", where))
    com = _get(record, "com_local", where)
    try:
        com_arr = np.asarray(com, dtype=float)
    except (TypeError, ValueError):
        raise ConfigError(f"{where} com_local = {com!r} is not a pair of numbers.") from None
    if com_arr.shape != (2,) or not np.all(np.isfinite(com_arr)):
        raise ConfigError(f"{where} com_local = {com!r} must be 2 finite numbers (a, b) [m].")
    length = getattr(record, "length", None)
    if name in _LENGTH_LINKS:
        length = _positive(f"{where} length", length)
    elif length is not None:
        length = float(length)
    return LinkParams(mass, (float(com_arr[0]), float(com_arr[1])), inertia, length)


def _rotate(c, s, r):
    """``R(theta) r`` for arrays of cosines/sines (N, K) and vectors r (K, 2): returns x, z."""
    return c * r[:, 0] - s * r[:, 1], s * r[:, 0] + c * r[:, 1]


class PlanarHumanModel:
    """Nine-link planar human: kinematics, mass matrix, bias forces, energies.

    Parameters
    ----------
    links : mapping of str to LinkParams-like
        One record per link of :data:`~topp_human.dynamics.LINKS` with attributes ``mass``
        [kg], ``com_local`` [m], ``inertia`` [kg m^2] and, for trunk, thighs and shanks,
        ``length`` [m]. Any object with these attributes works (e.g. the Subject's segments).
    foot : FootPoints-like
        Object with attributes ``ankle_height``, ``heel_back``, ``toe_forward`` and
        ``toe_length`` [m] (both feet).
    gravity : float, default 9.81
        Gravitational acceleration [m/s^2] along ``-z``.

    Raises
    ------
    ConfigError
        If a link is missing or unknown, or a parameter is not a finite positive number.

    Notes
    -----
    All methods are vectorised; see the module docstring for the batch convention. Points are
    given either as a landmark name (:data:`~topp_human.dynamics.LANDMARKS`) or as a body point
    ``(link, (a, b))`` with local coordinates ``(a, b)`` [m] in that link's frame.
    """

    def __init__(self, links: Mapping[str, object], foot, gravity: float = STANDARD_GRAVITY):
        if not isinstance(links, Mapping):
            raise ConfigError(f"links must be a mapping of link name to parameters, got {links!r}.")
        missing = [n for n in LINKS if n not in links]
        unknown = [n for n in links if n not in _LINK_INDEX]
        if missing or unknown:
            raise ConfigError(
                f"links: missing {missing}, unknown {unknown}; exactly these links are needed: "
                f"{', '.join(LINKS)}."
            )
        self._links = {n: _link_params(n, links[n]) for n in LINKS}
        fp = {
            a: _positive(f"foot {a}", _get(foot, a, "foot"))
            for a in ("ankle_height", "heel_back", "toe_forward", "toe_length")
        }
        for name in ("heel_depth", "ball_depth"):
            fp[name] = _positive(f"foot {name}", getattr(foot, name, 0.0), allow_zero=True)
        self._foot = FootPoints(**fp)
        self._g = _positive("gravity", gravity, allow_zero=True)

        # Origin of each link's frame in its parent's frame (unused for hip-attached links).
        h = self._foot.ankle_height
        self._child_offset = {}
        for side in ("r", "l"):
            self._child_offset[f"shank_{side}"] = (self._links[f"thigh_{side}"].length, 0.0)
            self._child_offset[f"foot_{side}"] = (self._links[f"shank_{side}"].length, 0.0)
            self._child_offset[f"toe_{side}"] = (self._foot.toe_forward, -h)

        # Landmarks as body points.
        self._landmark_def = {
            "hip": ("trunk", (0.0, 0.0)),
            "shoulder": ("trunk", (self._links["trunk"].length, 0.0)),
        }
        for side in ("r", "l"):
            self._landmark_def[f"knee_{side}"] = self._body_of(f"shank_{side}")
            self._landmark_def[f"ankle_{side}"] = self._body_of(f"foot_{side}")
            self._landmark_def[f"heel_{side}"] = (f"foot_{side}", (-self._foot.heel_back, -h))
            self._landmark_def[f"toe_{side}"] = self._body_of(f"toe_{side}")
            self._landmark_def[f"tip_{side}"] = (f"toe_{side}", (self._foot.toe_length, 0.0))
        self._landmark_r = {
            name: self._vector_table(*self._landmark_def[name]) for name in LANDMARKS
        }
        self._landmark_stack = np.stack([self._landmark_r[n] for n in LANDMARKS])

        # Per-link CoM tables (link i, link k, 2) and the derived constants.
        self._mass = np.array([self._links[n].mass for n in LINKS])
        self._inertia = np.array([self._links[n].inertia for n in LINKS])
        self._com_r = np.stack([self._vector_table(n, self._links[n].com_local) for n in LINKS])
        r = self._com_r
        self._A = np.einsum("i,ija,ika->jk", self._mass, r, r)
        self._A = 0.5 * (self._A + self._A.T)  # exactly symmetric, so is M
        self._B = np.einsum("i,ij,ik->jk", self._mass, r[..., 0], r[..., 1])
        self._B = self._B - self._B.T
        self._S = np.einsum("i,ika->ka", self._mass, r)  # first mass moments (9, 2)
        self._total_mass = float(self._mass.sum())
        off_pairs = np.ones((_N_LINKS, _N_LINKS), dtype=bool)
        off_pairs[_PAIR_J, _PAIR_K] = off_pairs[_PAIR_K, _PAIR_J] = False
        np.fill_diagonal(off_pairs, False)
        if np.any(self._A[off_pairs]) or np.any(self._B[off_pairs]):  # pragma: no cover
            raise AssertionError("internal error: A, B nonzero between different branches")
        self._A_pair = self._A[_PAIR_J, _PAIR_K]
        self._B_pair = self._B[_PAIR_J, _PAIR_K]
        # Constant part of M (flattened): hip-translation masses and the angular diagonal.
        const = np.zeros((N_Q, N_Q))
        const[0, 0] = const[1, 1] = self._total_mass
        const[2:, 2:] = np.diag(np.diag(self._A) + self._inertia)
        self._m_const = const.ravel()
        # Flat indices of the pair entries (upper then lower triangle) in M.
        self._m_pair_index = np.concatenate(
            [(2 + _PAIR_J) * N_Q + 2 + _PAIR_K, (2 + _PAIR_K) * N_Q + 2 + _PAIR_J]
        )
        # Incidence matrices scattering pair values onto rows j and k of h.
        self._pair_to_j = np.zeros((len(_PAIR_J), _N_LINKS))
        self._pair_to_j[np.arange(len(_PAIR_J)), _PAIR_J] = 1.0
        self._pair_to_k = np.zeros((len(_PAIR_K), _N_LINKS))
        self._pair_to_k[np.arange(len(_PAIR_K)), _PAIR_K] = 1.0
        logger.debug(
            "PlanarHumanModel: total mass %.3f kg, gravity %.3f m/s^2", self._total_mass, self._g
        )

    # ------------------------------------------------------------------ construction helpers
    @classmethod
    def from_subject(cls, subject, gravity: float = STANDARD_GRAVITY) -> PlanarHumanModel:
        """Model of a :class:`~topp_human.subject.Subject`.

        Parameters
        ----------
        subject : Subject-like
            Object with ``segments`` (mapping link name to a record with ``mass`` [kg],
            ``length`` [m], ``com_local`` [m] and ``inertia`` [kg m^2]) and ``foot`` (attributes
            ``ankle_height``, ``heel_back``, ``toe_forward``, ``toe_length`` [m]).
        gravity : float, default 9.81
            Gravitational acceleration [m/s^2].

        Returns
        -------
        PlanarHumanModel
        """
        segments = _get(subject, "segments", "subject")
        foot = _get(subject, "foot", "subject")
        return cls(segments, foot, gravity=gravity)

    def parameters_key(self) -> tuple:
        """The model's parameters as a hashable tuple: the links' (in :data:`LINKS` order),
        the foot's and gravity. Two models with equal keys compute the same numbers."""
        return (tuple(self._links[n] for n in LINKS), self._foot, self._g)

    def _body_of(self, link: str) -> tuple[str, tuple[float, float]]:
        """Origin of ``link`` expressed as a body point of its parent."""
        return PARENT[link], self._child_offset[link]

    def _vector_table(self, link: str, local) -> np.ndarray:
        """Vector table (9, 2) of the body point ``local`` [m] of ``link``."""
        r = np.zeros((_N_LINKS, 2))
        r[_LINK_INDEX[link]] = local
        child = link
        while PARENT[child] is not None:
            parent = PARENT[child]
            r[_LINK_INDEX[parent]] += self._child_offset[child]
            child = parent
        return r

    def _point_table(self, point) -> np.ndarray:
        if isinstance(point, str):
            try:
                return self._landmark_r[point]
            except KeyError:
                raise ConfigError(
                    f"Unknown landmark {point!r}; valid landmarks are: {', '.join(LANDMARKS)} "
                    "(or give a body point as (link, (a, b)))."
                ) from None
        try:
            link, local = point
            local = np.asarray(local, dtype=float)
        except (TypeError, ValueError):
            raise ConfigError(
                f"Point {point!r} must be a landmark name or (link, (a, b)) with local "
                "coordinates in metres."
            ) from None
        if not isinstance(link, str) or link not in _LINK_INDEX:
            raise ConfigError(f"Unknown link {link!r}; valid links are: {', '.join(LINKS)}.")
        if local.shape != (2,):
            raise ConfigError(f"Body point local coordinates {local!r} must have shape (2,).")
        return self._vector_table(link, local)

    def _link_table(self, link: str) -> np.ndarray:
        try:
            return self._com_r[_LINK_INDEX[link]]
        except KeyError:
            raise ConfigError(
                f"Unknown link {link!r}; valid links are: {', '.join(LINKS)}."
            ) from None

    # ------------------------------------------------------------------ batching helpers
    @staticmethod
    def _batch(*arrays, names=("q", "qd", "qdd")):
        """Broadcast (..., 11) inputs; return 2-D (N, 11) float arrays and the batch shape."""
        arrs = []
        for name, a in zip(names[: len(arrays)], arrays, strict=True):
            a = np.asarray(a, dtype=float)
            if a.ndim == 0 or a.shape[-1] != N_Q:
                raise ConfigError(
                    f"{name} has shape {a.shape}; expected ({N_Q},) or (N, {N_Q}) "
                    "(any leading batch dimensions are allowed)."
                )
            arrs.append(a)
        try:
            shape = np.broadcast_shapes(*(a.shape[:-1] for a in arrs))
        except ValueError:
            raise ConfigError(
                f"Batch shapes {[a.shape for a in arrs]} of the inputs do not broadcast."
            ) from None
        flat = [np.broadcast_to(a, shape + (N_Q,)).reshape(-1, N_Q) for a in arrs]
        return flat, shape

    # ------------------------------------------------------------------ properties
    @property
    def total_mass(self) -> float:
        """Total body mass [kg]."""
        return self._total_mass

    @property
    def gravity_acceleration(self) -> float:
        """Gravitational acceleration ``g`` [m/s^2] (acting along ``-z``)."""
        return self._g

    @property
    def links(self) -> Mapping[str, LinkParams]:
        """Link parameters by name (copy of the normalised records)."""
        return dict(self._links)

    @property
    def foot(self) -> FootPoints:
        """Foot geometry [m]."""
        return self._foot

    @property
    def landmark_names(self) -> tuple[str, ...]:
        """Names accepted by the point functions."""
        return LANDMARKS

    def landmark_definition(self, name: str) -> tuple[str, tuple[float, float]]:
        """Landmark as a body point.

        Parameters
        ----------
        name : str
            Landmark name.

        Returns
        -------
        link : str
            Link the landmark is fixed to.
        local : tuple of float
            Local coordinates ``(a, b)`` [m] in the link frame.
        """
        self._point_table(name)
        return self._landmark_def[name]

    # ------------------------------------------------------------------ joint map
    @staticmethod
    def joint_angle_jacobian() -> np.ndarray:
        """Constant ``G = d(joint angles)/dq``.

        Returns
        -------
        numpy.ndarray, shape (8, 11)
            Read-only; see :func:`topp_human.dynamics.joint_angle_jacobian`.
        """
        return JOINT_ANGLE_JACOBIAN

    @staticmethod
    def joint_angles(q) -> np.ndarray:
        """Anatomical joint angles.

        Parameters
        ----------
        q : array_like, shape (..., 11)
            Generalized coordinates [m, rad].

        Returns
        -------
        numpy.ndarray, shape (..., 8)
            Joint angles [rad], order :data:`~topp_human.dynamics.JOINTS`.
        """
        return joint_angles(q)

    @staticmethod
    def joint_torque_to_generalized(tau) -> np.ndarray:
        """Generalized force ``G.T @ tau`` of joint torques.

        Parameters
        ----------
        tau : array_like, shape (..., 8)
            Joint torques [N m].

        Returns
        -------
        numpy.ndarray, shape (..., 11)
            Generalized force [N, N m].
        """
        return joint_torque_to_generalized(tau)

    # ------------------------------------------------------------------ kinematics
    def point_position(self, point, q) -> np.ndarray:
        """Position of a landmark or body point.

        Parameters
        ----------
        point : str or tuple
            Landmark name or ``(link, (a, b))`` body point [m].
        q : array_like, shape (..., 11)
            Generalized coordinates [m, rad].

        Returns
        -------
        numpy.ndarray, shape (..., 2)
            World position ``(x, z)`` [m].
        """
        if isinstance(point, str) and point in PATCH_LANDMARKS:
            (q2,), shape = self._batch(q)
            return self._patch(point, q2).reshape(shape + (2,))
        r = self._point_table(point)
        (q2,), shape = self._batch(q)
        th = q2[:, 2:]
        px, pz = _rotate(np.cos(th), np.sin(th), r)
        out = q2[:, :2] + np.stack([px.sum(1), pz.sum(1)], axis=-1)
        return out.reshape(shape + (2,))

    def point_jacobian(self, point, q) -> np.ndarray:
        """Jacobian ``J_p = dp/dq`` of a landmark or body point.

        Parameters
        ----------
        point : str or tuple
            Landmark name or ``(link, (a, b))`` body point [m].
        q : array_like, shape (..., 11)
            Generalized coordinates [m, rad].

        Returns
        -------
        numpy.ndarray, shape (..., 2, 11)
            Rows ``x, z``; columns as ``q`` [m/m, m/rad].

        Notes
        -----
        For a patch edge (:data:`~topp_human.dynamics.PATCH_LANDMARKS`) this is the Jacobian of
        the material point of the foot that lies at the edge for this ``q``, the map through
        which a force there does work; it is not the derivative of the edge's position, which
        also slides along the sole as the foot turns.
        """
        if isinstance(point, str) and point in PATCH_LANDMARKS:
            (q2,), shape = self._batch(q)
            return self._patch(point, q2, jacobian=True)[1].reshape(shape + (2, N_Q))
        r = self._point_table(point)
        (q2,), shape = self._batch(q)
        return self._jacobian(q2, r).reshape(shape + (2, N_Q))

    def patch_reach(self, point: str, q) -> np.ndarray:
        """How far a patch edge lies along the sole from its pivot [m].

        ``fore_k``: ahead of the heel, while the foot turns toes up (foot angle ``alpha > 0``);
        ``hind_k``: behind the toe joint, while the heel is up (``alpha < 0``); ``toepad_k``:
        behind the toe tip along the toe link, while the toe link turns about its tip (the
        tip below the toe joint). The reach is ``min(L, d / sin(beta))``, ``beta`` the angle by
        which the sole rises from the pivot, where the sole lies within the contact depth ``d``
        of the ground when the pivot is on it (``heel_depth`` for ``fore``, ``ball_depth`` for
        ``hind`` and ``toepad``), capped at the length ``L`` of that sole (heel to toe joint;
        the toe link); where the sole does not rise (``beta <= 0``) it is ``L``, and with
        ``d = 0`` it is 0.

        Parameters
        ----------
        point : str
            A name of :data:`~topp_human.dynamics.PATCH_LANDMARKS`.
        q : array_like, shape (..., 11)
            Generalized coordinates [m, rad].

        Returns
        -------
        numpy.ndarray, shape (...)
            Reach along the sole [m].
        """
        (q2,), shape = self._batch(q)
        return self._reach(point, q2).reshape(shape)

    def _patch_kind(self, point: str) -> tuple[str, str, str, float, float]:
        """(pivot landmark, link, kind, sign along the link, depth) of a patch edge."""
        if point not in PATCH_LANDMARKS:
            raise ConfigError(
                f"{point!r} is not a patch edge; the patch edges are {', '.join(PATCH_LANDMARKS)}."
            )
        f, side = self._foot, point[-1]
        kind = point[:-2]
        if kind == "fore":
            return f"heel_{side}", f"foot_{side}", kind, 1.0, f.heel_depth
        if kind == "hind":
            return f"toe_{side}", f"foot_{side}", kind, -1.0, f.ball_depth
        return f"tip_{side}", f"toe_{side}", kind, -1.0, f.ball_depth

    def _reach(self, point: str, q2) -> np.ndarray:
        _, link, kind, sign, depth = self._patch_kind(point)
        f = self._foot
        length = f.toe_length if kind == "toepad" else f.heel_back + f.toe_forward
        if depth == 0.0:
            return np.zeros(q2.shape[0])
        angle = q2[:, 2 + _LINK_INDEX[link]]
        lift = sign * np.sin(angle)  # the sole's rise per metre from the pivot along it
        reach = np.where(lift > 0.0, depth / np.where(lift > 0.0, lift, 1.0), length)
        return np.minimum(reach, length)

    def _patch(self, point: str, q2, jacobian: bool = False):
        """Position (N, 2) of a patch edge, and with ``jacobian`` its material-point Jacobian
        (N, 2, 11) as well."""
        pivot, link, _, sign, _ = self._patch_kind(point)
        reach = self._reach(point, q2)
        r = self._landmark_r[pivot]
        th = q2[:, 2:]
        c, s = np.cos(th), np.sin(th)
        px, pz = _rotate(c, s, r)
        k = _LINK_INDEX[link]
        along = sign * reach
        pos = q2[:, :2] + np.stack([px.sum(1), pz.sum(1)], axis=-1)
        pos = pos + along[:, None] * np.stack([c[:, k], s[:, k]], axis=-1)
        if not jacobian:
            return pos
        jac = self._jacobian(q2, r)
        jac[:, 0, 2 + k] -= along * s[:, k]
        jac[:, 1, 2 + k] += along * c[:, k]
        return pos, jac

    @staticmethod
    def _jacobian(q2, r) -> np.ndarray:
        th = q2[:, 2:]
        c, s = np.cos(th), np.sin(th)
        jac = np.zeros((q2.shape[0], 2, N_Q))
        jac[:, 0, 0] = 1.0
        jac[:, 1, 1] = 1.0
        # d/dtheta R(theta) r = R(theta + pi/2) r
        jac[:, 0, 2:] = -s * r[:, 0] - c * r[:, 1]
        jac[:, 1, 2:] = c * r[:, 0] - s * r[:, 1]
        return jac

    def point_velocity(self, point, q, qd) -> np.ndarray:
        """Velocity ``J_p qd`` of a landmark or body point.

        Parameters
        ----------
        point : str or tuple
            Landmark name or ``(link, (a, b))`` body point [m].
        q, qd : array_like, shape (..., 11)
            Generalized coordinates [m, rad] and velocities [m/s, rad/s].

        Returns
        -------
        numpy.ndarray, shape (..., 2)
            World velocity [m/s].
        """
        r = self._point_table(point)
        (q2, qd2), shape = self._batch(q, qd)
        jac = self._jacobian(q2, r)
        return np.einsum("nij,nj->ni", jac, qd2).reshape(shape + (2,))

    def point_bias_acceleration(self, point, q, qd) -> np.ndarray:
        """Velocity-product acceleration ``dJ_p/dt qd = -sum_k R(theta_k) r_k thetadot_k^2``.

        Parameters
        ----------
        point : str or tuple
            Landmark name or ``(link, (a, b))`` body point [m].
        q, qd : array_like, shape (..., 11)
            Generalized coordinates [m, rad] and velocities [m/s, rad/s].

        Returns
        -------
        numpy.ndarray, shape (..., 2)
            Acceleration of the point at ``qdd = 0`` [m/s^2].
        """
        r = self._point_table(point)
        (q2, qd2), shape = self._batch(q, qd)
        return self._bias_acc(q2, qd2, r).reshape(shape + (2,))

    @staticmethod
    def _bias_acc(q2, qd2, r) -> np.ndarray:
        th = q2[:, 2:]
        w = qd2[:, 2:] ** 2
        px, pz = _rotate(np.cos(th), np.sin(th), r)
        return -np.stack([(px * w).sum(1), (pz * w).sum(1)], axis=-1)

    def point_acceleration(self, point, q, qd, qdd) -> np.ndarray:
        """Acceleration ``J_p qdd + dJ_p/dt qd`` of a landmark or body point.

        Parameters
        ----------
        point : str or tuple
            Landmark name or ``(link, (a, b))`` body point [m].
        q, qd, qdd : array_like, shape (..., 11)
            Generalized coordinates [m, rad], velocities [m/s, rad/s] and accelerations
            [m/s^2, rad/s^2].

        Returns
        -------
        numpy.ndarray, shape (..., 2)
            World acceleration [m/s^2].
        """
        r = self._point_table(point)
        (q2, qd2, qdd2), shape = self._batch(q, qd, qdd)
        jac = self._jacobian(q2, r)
        acc = np.einsum("nij,nj->ni", jac, qdd2) + self._bias_acc(q2, qd2, r)
        return acc.reshape(shape + (2,))

    def point_force_to_generalized(self, point, q, force) -> np.ndarray:
        """Generalized force ``J_p.T F`` of a force applied at a point.

        Parameters
        ----------
        point : str or tuple
            Landmark name or ``(link, (a, b))`` body point [m].
        q : array_like, shape (..., 11)
            Generalized coordinates [m, rad].
        force : array_like, shape (..., 2)
            World force ``(F_x, F_z)`` [N]; its batch shape must broadcast with that of ``q``.

        Returns
        -------
        numpy.ndarray, shape (..., 11)
            Generalized force [N, N m].
        """
        jac = self.point_jacobian(point, q)
        force = np.asarray(force, dtype=float)
        if force.ndim == 0 or force.shape[-1] != 2:
            raise ConfigError(f"force has shape {force.shape}; expected (..., 2) [N].")
        return np.einsum("...ij,...i->...j", jac, force)

    def landmarks(self, q) -> dict[str, np.ndarray]:
        """Positions of all landmarks.

        Parameters
        ----------
        q : array_like, shape (..., 11)
            Generalized coordinates [m, rad].

        Returns
        -------
        dict of str to numpy.ndarray, shape (..., 2)
            Landmark name (:data:`~topp_human.dynamics.LANDMARKS`, then the patch edges
            :data:`~topp_human.dynamics.PATCH_LANDMARKS`) to world position [m].
        """
        (q2,), shape = self._batch(q)
        th = q2[:, 2:]
        c, s = np.cos(th), np.sin(th)
        rs = self._landmark_stack  # (P, 9, 2)
        px = c @ rs[:, :, 0].T - s @ rs[:, :, 1].T  # (N, P)
        pz = s @ rs[:, :, 0].T + c @ rs[:, :, 1].T
        pos = np.stack([px, pz], axis=-1) + q2[:, None, :2]  # (N, P, 2)
        out = {name: pos[:, i].reshape(shape + (2,)) for i, name in enumerate(LANDMARKS)}
        for name in PATCH_LANDMARKS:
            out[name] = self._patch(name, q2).reshape(shape + (2,))
        return out

    def link_com(self, link: str, q) -> np.ndarray:
        """Centre of mass of one link.

        Parameters
        ----------
        link : str
            Link name.
        q : array_like, shape (..., 11)
            Generalized coordinates [m, rad].

        Returns
        -------
        numpy.ndarray, shape (..., 2)
            World position [m].
        """
        r = self._link_table(link)
        (q2,), shape = self._batch(q)
        th = q2[:, 2:]
        px, pz = _rotate(np.cos(th), np.sin(th), r)
        out = q2[:, :2] + np.stack([px.sum(1), pz.sum(1)], axis=-1)
        return out.reshape(shape + (2,))

    def link_com_jacobian(self, link: str, q) -> np.ndarray:
        """Jacobian of the centre of mass of one link.

        Parameters
        ----------
        link : str
            Link name.
        q : array_like, shape (..., 11)
            Generalized coordinates [m, rad].

        Returns
        -------
        numpy.ndarray, shape (..., 2, 11)
            ``d(com)/dq`` [m/m, m/rad].
        """
        r = self._link_table(link)
        (q2,), shape = self._batch(q)
        return self._jacobian(q2, r).reshape(shape + (2, N_Q))

    def center_of_mass(self, q) -> np.ndarray:
        """Whole-body centre of mass.

        Parameters
        ----------
        q : array_like, shape (..., 11)
            Generalized coordinates [m, rad].

        Returns
        -------
        numpy.ndarray, shape (..., 2)
            World position [m].
        """
        (q2,), shape = self._batch(q)
        th = q2[:, 2:]
        px, pz = _rotate(np.cos(th), np.sin(th), self._S)
        out = q2[:, :2] + np.stack([px.sum(1), pz.sum(1)], axis=-1) / self._total_mass
        return out.reshape(shape + (2,))

    def center_of_mass_jacobian(self, q) -> np.ndarray:
        """Jacobian of the whole-body centre of mass.

        Parameters
        ----------
        q : array_like, shape (..., 11)
            Generalized coordinates [m, rad].

        Returns
        -------
        numpy.ndarray, shape (..., 2, 11)
            ``d(com)/dq`` [m/m, m/rad].
        """
        (q2,), shape = self._batch(q)
        return self._jacobian(q2, self._S / self._total_mass).reshape(shape + (2, N_Q))

    def center_of_mass_acceleration(self, q, qd, qdd) -> np.ndarray:
        """Acceleration of the whole-body centre of mass.

        The net external force is ``total_mass * (acc + (0, g))``.

        Parameters
        ----------
        q, qd, qdd : array_like, shape (..., 11)
            Generalized coordinates, velocities and accelerations [SI].

        Returns
        -------
        numpy.ndarray, shape (..., 2)
            World acceleration [m/s^2].
        """
        (q2, qd2, qdd2), shape = self._batch(q, qd, qdd)
        r = self._S / self._total_mass
        jac = self._jacobian(q2, r)
        acc = np.einsum("nij,nj->ni", jac, qdd2) + self._bias_acc(q2, qd2, r)
        return acc.reshape(shape + (2,))

    # ------------------------------------------------------------------ dynamics
    @staticmethod
    def _trig(q2):
        """Cosines, sines (N, 9) and cos, sin of ``th_k - th_j`` for the coupled pairs (N, P)."""
        th = q2[:, 2:]
        c, s = np.cos(th), np.sin(th)
        cj, ck, sj, sk = c[:, _PAIR_J], c[:, _PAIR_K], s[:, _PAIR_J], s[:, _PAIR_K]
        return c, s, cj * ck + sj * sk, sk * cj - ck * sj

    def _mass_from_trig(self, c, s, cd, sd) -> np.ndarray:
        n = c.shape[0]
        m = np.empty((n, N_Q * N_Q))
        m[:] = self._m_const
        val = self._A_pair * cd - self._B_pair * sd  # M_jk = A cos(th_k - th_j) - B sin(...)
        m[:, self._m_pair_index] = np.concatenate([val, val], axis=1)
        m = m.reshape(n, N_Q, N_Q)
        cross_x = -s * self._S[:, 0] - c * self._S[:, 1]
        cross_z = c * self._S[:, 0] - s * self._S[:, 1]
        m[:, 0, 2:] = cross_x
        m[:, 1, 2:] = cross_z
        m[:, 2:, 0] = cross_x
        m[:, 2:, 1] = cross_z
        return m

    def _gravity_from_trig(self, c, s) -> np.ndarray:
        out = np.zeros((c.shape[0], N_Q))
        out[:, 1] = self._g * self._total_mass
        # V = g * sum_k z(R(th_k) S_k);  dV/dth_k = g * (cos th_k S_kx - sin th_k S_ky)
        out[:, 2:] = self._g * (c * self._S[:, 0] - s * self._S[:, 1])
        return out

    def _velocity_from_trig(self, c, s, cd, sd, qd2) -> np.ndarray:
        n = c.shape[0]
        w = qd2[:, 2:] ** 2
        # h_j = -sum_k C_jk w_k with C_jk = B_jk cos(th_k - th_j) + A_jk sin(th_k - th_j);
        # C_jj = 0 and C_kj = -C_jk, so each pair j < k adds -C w_k to row j and +C w_j to row k.
        coef = self._B_pair * cd + self._A_pair * sd
        out = np.empty((n, N_Q))
        to_rows_k = (coef * w[:, _PAIR_J]) @ self._pair_to_k
        to_rows_j = (coef * w[:, _PAIR_K]) @ self._pair_to_j
        out[:, 2:] = to_rows_k - to_rows_j
        px, pz = _rotate(c, s, self._S)
        out[:, 0] = -(px * w).sum(1)
        out[:, 1] = -(pz * w).sum(1)
        return out

    def _mass_matrix_2d(self, q2) -> np.ndarray:
        return self._mass_from_trig(*self._trig(q2))

    def _gravity_2d(self, q2) -> np.ndarray:
        th = q2[:, 2:]
        return self._gravity_from_trig(np.cos(th), np.sin(th))

    def _velocity_terms_2d(self, q2, qd2) -> np.ndarray:
        return self._velocity_from_trig(*self._trig(q2), qd2)

    def mass_matrix(self, q) -> np.ndarray:
        """Joint-space mass matrix ``M(q)`` (symmetric positive definite).

        Parameters
        ----------
        q : array_like, shape (..., 11)
            Generalized coordinates [m, rad].

        Returns
        -------
        numpy.ndarray, shape (..., 11, 11)
            Mass matrix [kg, kg m, kg m^2].
        """
        (q2,), shape = self._batch(q)
        return self._mass_matrix_2d(q2).reshape(shape + (N_Q, N_Q))

    def gravity(self, q) -> np.ndarray:
        """Gravity term of ``h`` (left-hand side), ``dV/dq``.

        Parameters
        ----------
        q : array_like, shape (..., 11)
            Generalized coordinates [m, rad].

        Returns
        -------
        numpy.ndarray, shape (..., 11)
            Generalized gravity force on the left-hand side [N, N m].
        """
        (q2,), shape = self._batch(q)
        return self._gravity_2d(q2).reshape(shape + (N_Q,))

    def velocity_terms(self, q, qd) -> np.ndarray:
        """Velocity-product (Coriolis and centrifugal) terms of ``h``; quadratic in ``qd``.

        Parameters
        ----------
        q, qd : array_like, shape (..., 11)
            Generalized coordinates [m, rad] and velocities [m/s, rad/s].

        Returns
        -------
        numpy.ndarray, shape (..., 11)
            ``h(q, qd) - gravity(q)`` [N, N m].
        """
        (q2, qd2), shape = self._batch(q, qd)
        return self._velocity_terms_2d(q2, qd2).reshape(shape + (N_Q,))

    def bias(self, q, qd) -> np.ndarray:
        """Bias force ``h(q, qd) = velocity_terms + gravity`` (left-hand side).

        Parameters
        ----------
        q, qd : array_like, shape (..., 11)
            Generalized coordinates [m, rad] and velocities [m/s, rad/s].

        Returns
        -------
        numpy.ndarray, shape (..., 11)
            ``h`` [N, N m].
        """
        (q2, qd2), shape = self._batch(q, qd)
        trig = self._trig(q2)
        h = self._velocity_from_trig(*trig, qd2) + self._gravity_from_trig(*trig[:2])
        return h.reshape(shape + (N_Q,))

    def inverse_dynamics(self, q, qd, qdd) -> np.ndarray:
        """Generalized force needed for an acceleration, ``M(q) qdd + h(q, qd)``.

        Parameters
        ----------
        q, qd, qdd : array_like, shape (..., 11)
            Generalized coordinates [m, rad], velocities [m/s, rad/s] and accelerations
            [m/s^2, rad/s^2].

        Returns
        -------
        numpy.ndarray, shape (..., 11)
            ``G.T tau + sum J_p.T F_p`` that produces ``qdd`` [N, N m].
        """
        (q2, qd2, qdd2), shape = self._batch(q, qd, qdd)
        trig = self._trig(q2)
        out = np.einsum("nij,nj->ni", self._mass_from_trig(*trig), qdd2)
        out += self._velocity_from_trig(*trig, qd2) + self._gravity_from_trig(*trig[:2])
        return out.reshape(shape + (N_Q,))

    def forward_dynamics(self, q, qd, generalized_force=None) -> np.ndarray:
        """Acceleration under a generalized force, ``M^-1 (Q - h)``.

        Parameters
        ----------
        q, qd : array_like, shape (..., 11)
            Generalized coordinates [m, rad] and velocities [m/s, rad/s].
        generalized_force : array_like, shape (..., 11), optional
            Applied generalized force ``Q`` [N, N m] (default zero: passive free flight).

        Returns
        -------
        numpy.ndarray, shape (..., 11)
            ``qdd`` [m/s^2, rad/s^2].
        """
        if generalized_force is None:
            (q2, qd2), shape = self._batch(q, qd)
            f2 = 0.0
        else:
            (q2, qd2, f2), shape = self._batch(
                q, qd, generalized_force, names=("q", "qd", "generalized_force")
            )
        trig = self._trig(q2)
        rhs = f2 - (self._velocity_from_trig(*trig, qd2) + self._gravity_from_trig(*trig[:2]))
        qdd = np.linalg.solve(self._mass_from_trig(*trig), rhs[..., None])[..., 0]
        return qdd.reshape(shape + (N_Q,))

    def kinetic_energy(self, q, qd) -> np.ndarray:
        """Kinetic energy ``qd.T M qd / 2``.

        Parameters
        ----------
        q, qd : array_like, shape (..., 11)
            Generalized coordinates [m, rad] and velocities [m/s, rad/s].

        Returns
        -------
        numpy.ndarray, shape (...)
            Kinetic energy [J].
        """
        (q2, qd2), shape = self._batch(q, qd)
        m = self._mass_matrix_2d(q2)
        return (0.5 * np.einsum("ni,nij,nj->n", qd2, m, qd2)).reshape(shape)

    def potential_energy(self, q) -> np.ndarray:
        """Gravitational potential energy ``g sum_i m_i z_i`` (zero at ``z = 0``).

        Parameters
        ----------
        q : array_like, shape (..., 11)
            Generalized coordinates [m, rad].

        Returns
        -------
        numpy.ndarray, shape (...)
            Potential energy [J].
        """
        (q2,), shape = self._batch(q)
        th = q2[:, 2:]
        _, pz = _rotate(np.cos(th), np.sin(th), self._S)
        v = self._g * (self._total_mass * q2[:, 1] + pz.sum(1))
        return v.reshape(shape)

    def total_energy(self, q, qd) -> np.ndarray:
        """Kinetic plus potential energy.

        Parameters
        ----------
        q, qd : array_like, shape (..., 11)
            Generalized coordinates [m, rad] and velocities [m/s, rad/s].

        Returns
        -------
        numpy.ndarray, shape (...)
            Total mechanical energy [J].
        """
        (q2, qd2), shape = self._batch(q, qd)
        return (self.kinetic_energy(q2, qd2) + self.potential_energy(q2)).reshape(shape)
