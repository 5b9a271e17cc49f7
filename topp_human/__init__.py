"""topp_human: how fast can this person walk, and what stops them from walking faster?

Minimum-time walking of a nine-link planar human along a normal pattern of motion, after
"A mathematical framework to study fast walking of human" (the reference paper): the step is a
geometric path q(s) in three phases (DSP, SSP_FF, SSP_FR), and its time-optimal
parameterization under muscle-torque limits (Anderson et al. 2007), friction and ZMP conditions
gives the highest achievable walking speed.

Quick start::

    import topp_human
    path = topp_human.step_path(topp_human.Subject.default())
    print(path.summary())
"""

import copyreg
from types import MappingProxyType

from . import errors
from .api import solve
from .constraints import PassiveAnkle, PoweredAnkle
from .errors import (
    ConfigError,
    ConvergenceError,
    InfeasibleError,
    PathError,
    PatternError,
    SolverError,
    ToppHumanError,
    VerificationError,
)
from .fastest import FastestResult, fastest  # the function shadows its module's name
from .path import StepPath, step_path
from .pattern import GaitPattern, load_pattern
from .replay import Replay, replay  # the function shadows its module's name
from .required import minimum_friction, minimum_strength_scale
from .result import Result
from .sensitivities import Sensitivity, sensitivity
from .solver.options import SolveOptions
from .solver.relaxation import velocity_envelope
from .subject import FootGeometry, Subject
from .version import __version__ as __version__


def _read_only(contents: dict) -> MappingProxyType:
    """A read-only view of ``contents`` (what an unpickled read-only mapping is rebuilt by)."""
    return MappingProxyType(contents)


def _reduce_mapping_proxy(proxy):
    """A read-only mapping pickles as its contents and comes back read-only."""
    return _read_only, (dict(proxy),)


# The frozen objects (Subject, Strength, Result, RunConfig, ...) keep their tables as
# read-only MappingProxyType views, which pickle cannot serialise by itself; registering their
# reduction lets them cross process boundaries (Dask workers, multiprocessing, caches).
copyreg.pickle(MappingProxyType, _reduce_mapping_proxy)

__all__ = [
    "ConfigError",
    "ConvergenceError",
    "FastestResult",
    "FootGeometry",
    "GaitPattern",
    "InfeasibleError",
    "PassiveAnkle",
    "PathError",
    "PatternError",
    "PoweredAnkle",
    "Replay",
    "Result",
    "Sensitivity",
    "SolveOptions",
    "SolverError",
    "StepPath",
    "Subject",
    "ToppHumanError",
    "VerificationError",
    "errors",
    "fastest",
    "load_pattern",
    "minimum_friction",
    "minimum_strength_scale",
    "replay",
    "sensitivity",
    "solve",
    "step_path",
    "velocity_envelope",
]
