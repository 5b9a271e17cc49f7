"""Named sets of modelling choices: ``solve(subject, preset="paper")``.

A preset fixes several choices of the model at once, on the subject (its strength calibration,
eccentric model and trunk) and on the solve (rear-foot contact, path fit, step length). The one
preset, ``"paper"``, is the reference paper's setup (``docs/reproduction.md`` shows its results
beside the default):

==========================  ===============  =============================================
choice                      ``"paper"``      library default
==========================  ===============  =============================================
``strength_calibration``    ``"none"``       ``"gait"`` (young adults' gait calibration)
``eccentric``               ``"anderson"``   ``"plateau"``
``body``                    ``"paper"``      ``"winter"`` (Winter's HAT)
``heel_depth``              0 (point heel)   0.048 foot lengths (the loaded sole patch)
``ball_depth``              0 (point toe)    0.0062 foot lengths (:class:`FootGeometry`)
``rear_toe``                ``"flat"``       ``"rolling"``
``path_fit``                ``"kinematic"``  ``"dynamic"``
``step_length``             0.70 m           the pattern's own (0.706 m by default)
==========================  ===============  =============================================

Precedence: a choice given with a value other than the library default wins over the preset
(``solve(subject, preset="paper", step_length=0.6)`` is the paper's model at 0.6 m); a choice
left at the library default takes the preset's value. In a configuration file
(``[run] preset = "paper"``) every key written in the file wins, whatever its value.
"""

from __future__ import annotations

import dataclasses
import logging
from collections.abc import Mapping
from types import MappingProxyType

from .errors import ConfigError
from .subject.anthropometry import BALL_DEPTH, HEEL_DEPTH

__all__ = ["PRESETS", "SUBJECT_DEFAULTS", "SOLVE_DEFAULTS", "preset_choices", "apply_preset"]

logger = logging.getLogger(__name__)

#: The subject fields a preset may set, with the library's defaults.
SUBJECT_DEFAULTS = MappingProxyType(
    {
        "strength_calibration": "gait",
        "eccentric": "plateau",
        "body": "winter",
        "heel_depth": HEEL_DEPTH,
        "ball_depth": BALL_DEPTH,
    }
)
#: Subject choices that are fields of its foot (:class:`~topp_human.subject.FootGeometry`).
_FOOT_FIELDS = ("heel_depth", "ball_depth")
#: The solve options a preset may set, with the library's defaults.
SOLVE_DEFAULTS = MappingProxyType(
    {"rear_toe": "rolling", "path_fit": "dynamic", "step_length": None}
)

#: Presets by name: ``{"subject": {...}, "solve": {...}}``.
PRESETS = MappingProxyType(
    {
        "paper": MappingProxyType(
            {
                "subject": MappingProxyType(
                    {
                        "strength_calibration": "none",
                        "eccentric": "anderson",
                        "body": "paper",
                        "heel_depth": 0.0,
                        "ball_depth": 0.0,
                    }
                ),
                "solve": MappingProxyType(
                    {"rear_toe": "flat", "path_fit": "kinematic", "step_length": 0.70}
                ),
            }
        ),
    }
)


def preset_choices(name: str) -> Mapping:
    """The choices of a preset.

    Parameters
    ----------
    name : str
        A key of :data:`PRESETS`.

    Returns
    -------
    mapping
        ``{"subject": {field: value}, "solve": {option: value}}`` (read-only).

    Raises
    ------
    ConfigError
        On an unknown name.
    """
    if not isinstance(name, str) or name not in PRESETS:
        raise ConfigError(
            f"preset = {name!r} is not one of {tuple(PRESETS)}: 'paper' sets every choice of "
            "the reference paper (flat rear toe, Anderson's means with their eccentric form, "
            "Table 1's body, the kinematic path fit, 0.70 m); None keeps the library defaults."
        )
    return PRESETS[name]


def apply_preset(name, subject, options: Mapping) -> tuple:
    """The subject and solve options with a preset's choices where they are at the defaults.

    Parameters
    ----------
    name : str or None
        A key of :data:`PRESETS`; None returns the inputs unchanged.
    subject : Subject
    options : mapping
        Keyword arguments of :func:`topp_human.solve` (those of :data:`SOLVE_DEFAULTS` that are
        missing count as at their default).

    Returns
    -------
    subject : Subject
    options : dict

    Raises
    ------
    ConfigError
        On an unknown preset.
    """
    options = dict(options)
    if name is None:
        return subject, options
    choices = preset_choices(name)
    changes, foot = {}, {}
    for key, value in choices["subject"].items():
        if key in _FOOT_FIELDS:
            current = getattr(subject.foot_geometry, key)
            if current == SUBJECT_DEFAULTS[key]:
                foot[key] = value
            elif current != value:
                logger.info("preset %r: subject foot %s = %r kept (the preset has %r)", name,
                            key, current, value)  # fmt: skip
            continue
        current = getattr(subject, key)
        if current == SUBJECT_DEFAULTS[key]:
            changes[key] = value
        elif current != value:
            logger.info("preset %r: subject %s = %r kept (the preset has %r)", name, key,
                        current, value)  # fmt: skip
    for key, value in choices["solve"].items():
        current = options.get(key, SOLVE_DEFAULTS[key])
        if current == SOLVE_DEFAULTS[key]:
            options[key] = value
        elif current != value:
            logger.info("preset %r: %s = %r kept (the preset has %r)", name, key, current, value)
    if foot:
        changes["foot"] = dataclasses.replace(subject.foot_geometry, **foot)
    if changes:
        subject = subject.replace(**changes)
    return subject, options
