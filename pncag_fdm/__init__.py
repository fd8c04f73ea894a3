"""pncag_fdm: PN-based collision avoidance guidance (PNCAG) on a point-mass model and on JSBSim.

The few names most users need::

    from pncag_fdm import load_scenario, run, summarize
    summary = summarize(run(load_scenario("paper-2d-case1"), model="jsbsim"))

Importing the package loads neither jsbsim nor matplotlib: the flight model is loaded
by a JSBSim run, the plotting library by :mod:`pncag_fdm.outputs.plotting`. Importing it checks
numba's cache of the compiled functions against their sources (:mod:`pncag_fdm.core.jitcache`).
"""

from .core.errors import EnvelopeExit, PncagError, ProfileError, ScenarioError, TrimError
from .core.version import __version__
from .evaluation.metrics import summarize
from .scenarios.loader import Scenario, load_scenario, shipped_scenarios
from .sim.loop import SimulationResult, run

__all__ = [
    "EnvelopeExit",
    "PncagError",
    "ProfileError",
    "Scenario",
    "ScenarioError",
    "SimulationResult",
    "TrimError",
    "load_scenario",
    "run",
    "shipped_scenarios",
    "summarize",
    "__version__",
]
