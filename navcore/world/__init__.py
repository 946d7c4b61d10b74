"""The simulator: scenarios (YAML data files), people's behaviours, robot kinematics,
simulated LiDAR, camera renderer, odometry and ground-truth social zones.

Importing the package registers the built-in drivers in ``DRIVERS``.
"""

from navcore.world.base import DRIVERS, Driver
from navcore.world.drivers import StraightDriver, StraightOptions
from navcore.world.episode import EpisodeResult, run_episode
from navcore.world.loader import list_scenarios, load_scenario, parse_scenario, scenario_names
from navcore.world.schema import Scenario
from navcore.world.simulator import SimConfig, Simulator

__all__ = [
    "DRIVERS",
    "Driver",
    "EpisodeResult",
    "Scenario",
    "SimConfig",
    "Simulator",
    "StraightDriver",
    "StraightOptions",
    "list_scenarios",
    "load_scenario",
    "parse_scenario",
    "run_episode",
    "scenario_names",
]
