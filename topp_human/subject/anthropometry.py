"""Segment masses, lengths and inertias of the nine-link planar human.

The proportions are those of the reference paper's Table 1, which takes them from Winter (2009),
*Biomechanics and Motor Control of Human Movement*, 4th ed., Table 4.1 (Dempster's data) and
Fig. 4.1 (segment lengths after Drillis & Contini):

=========  ============  =============  ======================  ===========================
segment    mass / M      length / H     CoM                     radius of gyration / length
=========  ============  =============  ======================  ===========================
trunk      0.678 (HAT)   0.470          0.626 l from the hip    0.496
thigh      0.100         0.245          0.433 l from the hip    0.323
shank      0.0465        0.246          0.433 l from the knee   0.302
foot       0.0145        0.158          0.5 l from the heel     0.475
=========  ============  =============  ======================  ===========================

The paper prints the thigh and shank CoM as ``d = 0.567 l``; that is Winter's distance from the
*distal* joint (Table 4.1: 0.433 from the proximal, 0.567 from the distal joint). The trunk's
``0.626 l`` is Winter's HAT value from the greater trochanter, i.e. from the hip.

The foot is split into a rear-foot link (ankle, heel, toe joint) and a toe link, whose geometry
the paper does not give. :class:`FootGeometry` documents the values used and their source.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, fields
from types import MappingProxyType

from ..errors import ConfigError

__all__ = [
    "Segment",
    "FootGeometry",
    "HEEL_DEPTH",
    "BALL_DEPTH",
    "TABLE1",
    "TRUNKS",
    "BODIES",
    "LINKS",
    "build_segments",
    "standing_com_height",
    "COM_HEIGHT_RANGE",
]

#: Link names of the model, trunk first, right leg then left leg, proximal to distal.
LINKS = (
    "trunk",
    "thigh_r",
    "shank_r",
    "foot_r",
    "toe_r",
    "thigh_l",
    "shank_l",
    "foot_l",
    "toe_l",
)

#: The paper's Table 1 as fractions: (mass / M, length / H, CoM / length, gyration / length).
#: CoM fractions are from the proximal joint for trunk, thigh and shank, from the heel for the
#: whole foot.
TABLE1 = MappingProxyType(
    {
        "trunk": (0.678, 0.470, 0.626, 0.496),
        "thigh": (0.100, 0.245, 0.433, 0.323),
        "shank": (0.0465, 0.246, 0.433, 0.302),
        "foot": (0.0145, 0.158, 0.5, 0.475),
    }
)


#: The trunk (HAT: head, arms and trunk) of each body model, as fractions like :data:`TABLE1`:
#: (mass / M, length / H, CoM / length from the hip, gyration / length).
#:
#: ``"winter"`` (default, the data): Winter (2009) Table 4.1's HAT row, whose CoM (0.626) and
#: radius of gyration (0.496) are fractions of the HAT segment, greater trochanter to
#: glenohumeral joint: 0.818 H - 0.530 H = 0.288 H (Winter Fig. 4.1, Drillis and Contini). The
#: HAT centre of mass is then 0.180 H above the hip (0.31 m at 1.70 m).
#:
#: ``"paper"``: the reference paper's Table 1, which puts the same fractions on a trunk of
#: 0.47 H (hip to head top): the HAT centre of mass 0.294 H (0.50 m) above the hip and the
#: whole-body CoM at 0.65 H, above every anthropometric estimate (:data:`COM_HEIGHT_RANGE`).
TRUNKS = MappingProxyType(
    {
        "winter": (0.678, 0.818 - 0.530, 0.626, 0.496),
        "paper": TABLE1["trunk"],
    }
)

#: The body models (``Subject(body=...)``), see :data:`TRUNKS`.
BODIES = tuple(TRUNKS)

#: The whole-body centre of mass of an adult standing upright, as a fraction of stature, from
#: the two segment tables the project ships (``shared/data/README.md``): de Leva (1996) Table 4
#: stacked along its segments' reference lengths (vertex, C7, hip, knee, malleolus; shoulder at
#: the suprasternale, hands 8 cm below the wrist, foot CoM at half the malleolus height) gives
#: 0.557 (male, 1741 mm) and 0.556 (female, 1735 mm); Winter (2009) Table 4.1 (Dempster) with
#: Fig. 4.1's lengths gives 0.583 (Dempster's HAT includes the pelvis, which de Leva shares
#: with the thighs). The range spans both, with 0.01 H either side for the tables' rounding.
COM_HEIGHT_RANGE = (0.545, 0.593)


@dataclass(frozen=True)
class Segment:
    """Inertial and geometric properties of one rigid link.

    Attributes
    ----------
    mass : float
        Mass [kg].
    length : float
        Length [m]: proximal to distal joint for trunk (hip to shoulder), thigh and shank; for the
        foot link the ankle to toe-joint distance; for the toe link toe joint to toe tip.
    com : float
        Distance of the centre of mass from the proximal joint [m] (``|com_local|``).
    com_local : tuple of float
        Centre of mass in the link frame [m]: first coordinate along the link axis from the
        proximal joint, second along the normal. For the foot the axis is the sole line and the
        origin the ankle.
    inertia : float
        Moment of inertia about the centre of mass, sagittal axis [kg·m²].
    """

    mass: float
    length: float
    com: float
    com_local: tuple[float, float]
    inertia: float


#: Default contact depths of the sole under the heel and under the ball of the foot [foot
#: lengths] (:class:`FootGeometry`): the smallest that admit every centre of pressure of
#: Winter's Appendix A trial from heel strike to foot flat, and while the heel rises.
HEEL_DEPTH = 0.048
BALL_DEPTH = 0.0062


@dataclass(frozen=True)
class FootGeometry:
    """Geometry of the foot and toe links, as fractions of the foot length ``l_f = 0.158 H``.

    The paper gives only the whole-foot mass, length, CoM and radius of gyration, not where the
    ankle, the toe (metatarsophalangeal) joint and the toe tip lie along the foot. The defaults
    are joint centres, in foot lengths from the back of the heel (0) to the toe tip (1); the
    sources and the arithmetic are in ``topp_human/data/PROVENANCE_foot.md``:

    * ankle joint at 0.24 (``heel_back``): OpenSim's gait2392 / Rajagopal 2015 foot, 0.237-0.243
      with the skin heel (0.22 with the bone heel); van den Bogert's 2D gait model 0.22; the
      joint centre of Winter's Appendix A trial about 0.26;
    * toe joint at 0.72 (``heel_back + toe_forward``, so 0.129 m ahead of the ankle for the
      default subject): the OpenSim MTP joint, 0.71-0.73 (the midpoint of the oblique
      metatarsal axis; the 5th-metatarsal head lies about 3.4 cm behind it); in Winter's trial
      the foot turns about a point at 0.78 while the heel rises (the rotation centre of its
      malleolus and 5th-metatarsal markers, frames 45 to 65), and the ankle-to-pivot vector
      (0.127 m forward, 0.058 m down) is the model's (0.129, 0.067) within 1 cm;
    * toe tip at 1 (``toe_length = 0.28``, closing the foot);
    * ankle height 0.25 foot lengths (0.0395 H): Drillis and Contini's 0.039 H (Winter Fig. 4.1),
      van den Bogert's 0.0389 H, the OpenSim foot's contact spheres 0.037-0.040 H;
    * contact depths 0.048 foot lengths under the heel (1.3 cm for the default subject) and
      0.0062 under the ball of the foot (1.7 mm): how far above the ground a point of the sole
      may be and still carry load, the heel pad and the sole's soft tissue being compressed.
      While the foot turns toes up about its heel (or heel up about its toe joint) the load
      then spreads over the part of the sole within this depth of the ground, from the pivot
      to ``depth / sin|alpha|`` along the sole; that is where the centre of pressure may be.
      Each value is the smallest that admits every centre of pressure of Winter's Appendix A
      trial: from heel strike to foot flat (frame 31, 11 deg toes up, the CoP 6.4 cm ahead of
      the heel: 0.0122 m on its 0.259 m foot) and while the heel rises (frame 47, 3.1 deg
      heel up, the CoP 3.0 cm behind the toe joint). 0 gives the point contacts of the paper
      (the heel, the toe joint).

    The previous defaults (0.287, 0.385, 0.328, 0.247) were the lateral-malleolus and
    5th-metatarsal skin markers of the same trial scaled on its centre-of-pressure span: marker
    positions, not joint centres. ``docs/step-path.md`` shows how much the speed changes when
    each position moves by 1 cm.

    The split of the foot mass between rear foot and toes is not in Winter's tables; the default
    ``toe_mass_fraction = 0.1`` is an assumption (the phalanges are a small part of the foot's
    volume). The split keeps the whole foot's CoM and moment of inertia (flat foot, toe joint at
    zero) equal to the paper's Table 1 values: the toe link is a uniform rod, the rear foot gets
    the remaining mass, with the CoM and inertia that restore the whole-foot values.

    Every field may be overridden: ``Subject(..., foot=FootGeometry(toe_mass_fraction=0.15))``.

    Attributes
    ----------
    heel_back : float
        Horizontal distance from the ankle back to the heel, in foot lengths [-].
    toe_forward : float
        Horizontal distance from the ankle forward to the toe joint, in foot lengths [-].
    toe_length : float
        Toe joint to toe tip, in foot lengths [-].
    ankle_height : float
        Height of the ankle joint above the sole, in foot lengths [-].
    toe_mass_fraction : float
        Share of the foot mass in the toe link [-].
    heel_depth, ball_depth : float
        Depth of the sole's loaded part, in foot lengths [-], in [0, 0.2], when the foot
        pivots on its heel (toes up) or on its toe joint (heel up): it carries load along its
        sole as far as the sole lies this close to the ground. 0: the paper's point contact.
    """

    heel_back: float = 0.24
    toe_forward: float = 0.48
    toe_length: float = 0.28
    ankle_height: float = 0.25
    toe_mass_fraction: float = 0.1
    heel_depth: float = HEEL_DEPTH
    ball_depth: float = BALL_DEPTH

    def __post_init__(self) -> None:
        for f in fields(self):
            value = getattr(self, f.name)
            if not (isinstance(value, (int, float)) and math.isfinite(value)):
                raise ConfigError(
                    f"FootGeometry.{f.name} = {value!r} is not a finite number; give a "
                    "fraction of the foot length (toe_mass_fraction: of the foot mass)."
                )
        for name in ("heel_back", "toe_forward", "toe_length", "ankle_height"):
            value = getattr(self, name)
            if not 0.0 < value < 1.0:
                raise ConfigError(
                    f"FootGeometry.{name} = {value} is outside the valid range (0, 1) foot "
                    "lengths; the defaults are heel_back=0.24, toe_forward=0.48, "
                    "toe_length=0.28, ankle_height=0.25."
                )
        total = self.heel_back + self.toe_forward + self.toe_length
        if not 0.8 <= total <= 1.2:
            raise ConfigError(
                f"heel_back + toe_forward + toe_length = {total:.3f} foot lengths; the heel to "
                "toe-tip distance must be close to one foot length (valid range 0.8 to 1.2)."
            )
        for name, default in (("heel_depth", HEEL_DEPTH), ("ball_depth", BALL_DEPTH)):
            value = getattr(self, name)
            if not 0.0 <= value <= 0.2:
                raise ConfigError(
                    f"FootGeometry.{name} = {value} is outside the valid range [0, 0.2] foot "
                    f"lengths; the default is {default} (Winter's trial), 0 gives the paper's "
                    "point contact."
                )
        if not 0.0 < self.toe_mass_fraction < 0.5:
            raise ConfigError(
                f"FootGeometry.toe_mass_fraction = {self.toe_mass_fraction} is outside the "
                "valid range (0, 0.5); the default is 0.1."
            )


@dataclass(frozen=True)
class FootDimensions:
    """Foot geometry of one subject in metres (see :class:`FootGeometry`).

    Attributes
    ----------
    length : float
        Foot length, heel to toe tip along the sole [m].
    heel_back, toe_forward, toe_length, ankle_height, heel_depth, ball_depth : float
        As in :class:`FootGeometry`, in metres.
    """

    length: float
    heel_back: float
    toe_forward: float
    toe_length: float
    ankle_height: float
    heel_depth: float = 0.0
    ball_depth: float = 0.0


def build_segments(mass: float, height: float, foot: FootGeometry, body: str = "winter"):
    """Segment records and foot dimensions of a subject.

    Parameters
    ----------
    mass : float
        Body mass M [kg].
    height : float
        Stature H [m].
    foot : FootGeometry
        Foot proportions.
    body : {"winter", "paper"}, default "winter"
        The trunk's proportions (:data:`TRUNKS`); thighs, shanks and feet are Table 1's in both.

    Returns
    -------
    segments : mapping of str to Segment
        One record per link of :data:`LINKS` (read-only mapping).
    dims : FootDimensions
        The foot geometry in metres.
    """
    if body not in TRUNKS:
        raise ConfigError(
            f"body = {body!r} is not one of {BODIES}: 'winter' (Winter's HAT on the segment it "
            "is defined for, the default) or 'paper' (the paper's Table 1 trunk)."
        )
    segments = {}
    for name in ("trunk", "thigh", "shank"):
        m_frac, l_frac, c_frac, r_frac = TRUNKS[body] if name == "trunk" else TABLE1[name]
        length = l_frac * height
        m = m_frac * mass
        seg = Segment(
            mass=m,
            length=length,
            com=c_frac * length,
            com_local=(c_frac * length, 0.0),
            inertia=m * (r_frac * length) ** 2,
        )
        if name == "trunk":
            segments["trunk"] = seg
        else:
            segments[f"{name}_r"] = seg
            segments[f"{name}_l"] = seg

    m_frac, l_frac, c_frac, r_frac = TABLE1["foot"]
    lf = l_frac * height
    dims = FootDimensions(
        length=lf,
        heel_back=foot.heel_back * lf,
        toe_forward=foot.toe_forward * lf,
        toe_length=foot.toe_length * lf,
        ankle_height=foot.ankle_height * lf,
        heel_depth=foot.heel_depth * lf,
        ball_depth=foot.ball_depth * lf,
    )
    m_whole = m_frac * mass
    inertia_whole = m_whole * (r_frac * lf) ** 2
    # Whole-foot CoM: c_frac of the foot length ahead of the heel, halfway up the ankle height,
    # in the foot frame (origin at the ankle, x along the sole, z normal to it).
    com_whole = (-dims.heel_back + c_frac * lf, -0.5 * dims.ankle_height)
    # Toe link: uniform rod from the toe joint to the tip.
    m_toe = foot.toe_mass_fraction * m_whole
    toe_com_local = (0.5 * dims.toe_length, 0.0)
    toe_com_in_foot = (dims.toe_forward + toe_com_local[0], -dims.ankle_height)
    inertia_toe = m_toe * dims.toe_length**2 / 12.0
    # Rear foot: the remainder, placed so that the combined CoM and inertia equal Table 1's.
    m_rear = m_whole - m_toe
    rear_com = tuple((m_whole * com_whole[k] - m_toe * toe_com_in_foot[k]) / m_rear for k in (0, 1))
    d_rear = math.dist(rear_com, com_whole)
    d_toe = math.dist(toe_com_in_foot, com_whole)
    inertia_rear = inertia_whole - m_toe * d_toe**2 - inertia_toe - m_rear * d_rear**2
    if inertia_rear <= 0.0:
        raise ConfigError(
            "The foot geometry leaves no positive moment of inertia for the rear foot "
            f"(toe_mass_fraction = {foot.toe_mass_fraction}); lower the toe mass fraction."
        )
    rear = Segment(
        mass=m_rear,
        length=math.hypot(dims.toe_forward, dims.ankle_height),
        com=math.hypot(*rear_com),
        com_local=rear_com,
        inertia=inertia_rear,
    )
    toe = Segment(
        mass=m_toe,
        length=dims.toe_length,
        com=toe_com_local[0],
        com_local=toe_com_local,
        inertia=inertia_toe,
    )
    for side in ("r", "l"):
        segments[f"foot_{side}"] = rear
        segments[f"toe_{side}"] = toe
    ordered = {name: segments[name] for name in LINKS}
    return MappingProxyType(ordered), dims


def standing_com_height(segments, dims) -> float:
    """Height of the whole-body centre of mass standing upright, legs straight and the feet
    flat [m]: the hip at ankle height plus shank and thigh lengths, the trunk upright.

    Parameters
    ----------
    segments : mapping of str to Segment
        As :func:`build_segments` returns them.
    dims : FootDimensions

    Returns
    -------
    float
        CoM height [m] (compare with :data:`COM_HEIGHT_RANGE` times the stature).
    """
    ankle = dims.ankle_height
    knee = ankle + segments["shank_r"].length
    hip = knee + segments["thigh_r"].length
    total, moment = 0.0, 0.0
    for side in ("r", "l"):
        shank, thigh = segments[f"shank_{side}"], segments[f"thigh_{side}"]
        foot, toe = segments[f"foot_{side}"], segments[f"toe_{side}"]
        # upright: a link's CoM lies com_local[0] below its proximal joint
        moment += thigh.mass * (hip - thigh.com_local[0])
        moment += shank.mass * (knee - shank.com_local[0])
        moment += foot.mass * (ankle + foot.com_local[1])  # foot frame: z normal to the sole
        moment += toe.mass * (ankle - dims.ankle_height + toe.com_local[1])
        total += thigh.mass + shank.mass + foot.mass + toe.mass
    trunk = segments["trunk"]
    moment += trunk.mass * (hip + trunk.com_local[0])
    total += trunk.mass
    return moment / total
