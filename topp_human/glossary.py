"""What the constraint keys mean: one anatomical phrase per row name a solve can produce.

Every inequality row of a solve has a key ``"<family>:<item>[:<direction>]"``
(:class:`~topp_human.constraints.base.Rows`); the result's :attr:`~topp_human.Result.active`,
:attr:`~topp_human.Result.saturation`, the command line, the figures and the docs name a
binding row by its key and by the phrase :func:`describe` gives it, for example
``"stance ankle, plantarflexion (torque:ankle_r:min)"``.

Legs. In one step the right leg is the stance leg throughout (heel strike to the opposite heel
strike) and the left leg is the rear leg in double support, then the swing leg: the phrases
say "stance" and "rear/swing". In a stride (``solve(stride=True)``) each leg is in stance in one
of the two steps and the keys keep their physical names, so the phrases say "right" and
"left" (``describe(key, stride=True)``).

Signs (:mod:`topp_human.dynamics.conventions`, Anderson et al. 2007): a joint torque is
positive in the flexion direction of the hip and the knee and in the dorsiflexion direction of
the ankle and the toe joint, so a torque row's ``max`` is the flexion (dorsiflexion) capacity
and its ``min`` the extension (plantarflexion) capacity. Ground forces act on the body, x
forward, z up.

The rows, by family (:data:`FAMILIES`):

* ``torque:<joint>:max|min``: the joint's torque at its available maximum or minimum (Anderson
  limits at the joint's angle and velocity; the toe joint's box).
* ``prosthesis:<ankle>:max|min|power_max|power_min``: a prosthetic ankle's law or capacities
  (:class:`~topp_human.constraints.PassiveAnkle`, :class:`~topp_human.constraints.PoweredAnkle`).
* ``zmp:<point>``: the normal force at that contact point is zero, so the point carries no load
  and the ZMP (the centre of pressure) lies at the opposite edge of the support.
* ``normal:<body>``: the body's total normal force is zero (``solve(zmp=False)``).
* ``friction:<body>:+|-``: the horizontal ground force at ``+mu`` or ``-mu`` times the normal
  force; ``+`` pushes the body forward (the foot would slip backward), ``-`` brakes it (the
  foot would slip forward). The body is the foot (heel and toe joint) or the toe link (toe joint
  and tip) that carries the load.
* ``window:min|max``: the velocity fixed point's window on ṡ², a device of the solver, not a
  physical limit.
"""

from __future__ import annotations

import re
from types import MappingProxyType

from .dynamics.conventions import JOINTS

__all__ = [
    "FAMILIES",
    "KEYS",
    "describe",
    "label",
    "is_known",
    "families_table",
    "markdown_table",
]

#: What a leg is called in one step (right = stance) and in a stride (physical names).
_ROLE = {"r": "stance", "l": "rear/swing"}
_PHYSICAL = {"r": "right", "l": "left"}

#: Directions of a joint torque row, per joint: (max, min).
_DIRECTIONS = {
    "hip": ("flexion", "extension"),
    "knee": ("flexion", "extension"),
    "ankle": ("dorsiflexion", "plantarflexion"),
    "toe": ("extension (dorsiflexion)", "flexion (plantarflexion)"),
}

#: Contact points (landmarks) of the support.
_POINTS = {
    "heel": "heel",
    "fore": "front edge of the heel's loaded sole patch (the foot turning toes up about the heel)",
    "hind": "back edge of the ball's loaded sole patch (the heel rising about the toe joint)",
    "toepad": "back edge of the toe link's loaded patch (the toe link turning about its tip)",
    "toe": "toe joint (ball of the foot)",
    "tip": "toe tip",
}

#: Supporting bodies of the friction and normal-force rows.
_BODIES = {"foot": "foot (heel and toe joint)", "toe": "toe link (toe joint and tip)"}

#: Row families, their key pattern and what they say (rendered in docs/glossary.md).
FAMILIES = MappingProxyType(
    {
        "torque": (
            "torque:<joint>_<side>:max / :min",
            "the joint's torque at its available maximum (flexion or dorsiflexion) or minimum "
            "(extension or plantarflexion)",
        ),
        "prosthesis": (
            "prosthesis:ankle_<side>:max / :min / :power_max / :power_min",
            "a prosthetic ankle's torque at the upper or lower edge of its law or capacity, or "
            "at its power limit (the torque times the joint's angular velocity at ±P)",
        ),
        "zmp": (
            "zmp:<point>_<side>",
            "the point carries no load (normal force zero): the ZMP is at the opposite edge of "
            "the support",
        ),
        "normal": (
            "normal:<body>_<side>",
            "the body's total normal force is zero: it is about to lift off (zmp=False)",
        ),
        "friction": (
            "friction:<body>_<side>:+ / :-",
            "the horizontal ground force at +μ (pushing forward: the foot would slip "
            "backward) or −μ (braking: it would slip forward) times the normal force",
        ),
        "window": (
            "window:min / window:max",
            "the velocity fixed point's window on ṡ² (a device of the solver, not a physical "
            "limit)",
        ),
    }
)


def _leg(side: str, stride: bool) -> str:
    return (_PHYSICAL if stride else _ROLE)[side]


def _phrase(key: str, stride: bool) -> str | None:
    parts = key.split(":")
    family = parts[0]
    if family == "torque" and len(parts) == 3 and parts[1] in JOINTS:
        joint, side = parts[1].split("_")
        if parts[2] not in ("max", "min"):
            return None
        direction = _DIRECTIONS[joint][0 if parts[2] == "max" else 1]
        name = "toe joint" if joint == "toe" else joint
        return f"{_leg(side, stride)} {name}, {direction}"
    if family == "prosthesis" and len(parts) == 3 and re.fullmatch(r"ankle_[rl]", parts[1]):
        side = parts[1][-1]
        what = {
            "max": "upper edge of its law or capacity (dorsiflexion)",
            "min": "lower edge of its law or capacity (plantarflexion)",
            "power_max": "power limit, dorsiflexion",
            "power_min": "power limit, plantarflexion",
        }.get(parts[2])
        return None if what is None else f"{_leg(side, stride)} prosthetic ankle, {what}"
    if family == "zmp" and len(parts) == 2:
        m = re.fullmatch(r"(heel|fore|hind|toepad|toe|tip)_([rl])", parts[1])
        if m is None:
            return None
        point, side = m.groups()
        return f"{_leg(side, stride)} {_POINTS[point]} unloaded (ZMP at the support's other edge)"
    if family == "normal" and len(parts) == 2:
        m = re.fullmatch(r"(foot|toe)_([rl])", parts[1])
        if m is None:
            return None
        body, side = m.groups()
        return f"{_leg(side, stride)} {_BODIES[body]} lifting off (no normal force)"
    if family == "friction" and len(parts) == 3:
        m = re.fullmatch(r"(foot|toe)_([rl])", parts[1])
        if m is None or parts[2] not in ("+", "-"):
            return None
        body, side = m.groups()
        where = "foot" if body == "foot" else "toe link"
        if parts[2] == "+":
            return f"{_leg(side, stride)} {where} at the friction limit, pushing (would slip back)"
        return f"{_leg(side, stride)} {where} at the friction limit, braking (would slip forward)"
    if family == "window" and len(parts) == 2 and parts[1] in ("min", "max"):
        return f"solver's speed window ({'lower' if parts[1] == 'min' else 'upper'} end)"
    return None


def _all_keys() -> tuple[str, ...]:
    keys = [f"torque:{j}:{d}" for j in JOINTS for d in ("max", "min")]
    keys += [
        f"prosthesis:ankle_{s}:{d}" for s in "rl" for d in ("max", "min", "power_max", "power_min")
    ]
    keys += [f"zmp:{p}_{s}" for s in "rl" for p in _POINTS]
    keys += [f"normal:{b}_{s}" for s in "rl" for b in _BODIES]
    keys += [f"friction:{b}_{s}:{d}" for s in "rl" for b in _BODIES for d in "+-"]
    keys += ["window:min", "window:max"]
    return tuple(keys)


#: Every key the constraint families can produce, family by family.
KEYS = _all_keys()


def is_known(key: str) -> bool:
    """Whether ``key`` is a row name of the library (one with a phrase)."""
    return _phrase(key, False) is not None


def describe(key: str, stride: bool = False) -> str:
    """The anatomical phrase of a constraint key, e.g. ``"stance ankle, plantarflexion"``.

    Parameters
    ----------
    key : str
        A row name (:data:`KEYS`), e.g. ``"torque:ankle_r:min"``.
    stride : bool, default False
        Name the legs right and left (a stride) instead of stance and rear/swing (one step,
        the right leg in stance).

    Returns
    -------
    str
        The phrase; a key that is not a row name of the library is returned unchanged.
    """
    phrase = _phrase(key, stride)
    return key if phrase is None else phrase


def label(key: str, stride: bool = False) -> str:
    """The phrase with its key: ``"stance ankle, plantarflexion (torque:ankle_r:min)"``."""
    phrase = _phrase(key, stride)
    return key if phrase is None else f"{phrase} ({key})"


def markdown_table(stride: bool = False) -> str:
    """Every key with its phrase, as a Markdown table (``docs/glossary.md``)."""
    lines = ["| key | meaning |", "|---|---|"]
    for key in KEYS:
        lines.append(f"| `{key}` | {describe(key, stride)} |")
    return "\n".join(lines)


def families_table() -> str:
    """The families with their key pattern and meaning, as a Markdown table."""
    lines = ["| family | key | meaning |", "|---|---|---|"]
    for family, (pattern, text) in FAMILIES.items():
        lines.append(f"| {family} | `{pattern}` | {text} |")
    return "\n".join(lines)
