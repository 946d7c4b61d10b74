"""Control: follow the chosen path with ORCA and velocity-guided responsibility.

Importing the package registers the built-in controllers in ``CONTROLLERS`` ("orca").
"""

from navcore.control.base import CONTROLLERS, Controller, ControlOutput, RobotState
from navcore.control.costmap_segments import obstacle_segments_from_costmap
from navcore.control.drive import DriveLimits, to_holonomic, to_unicycle
from navcore.control.obstacles import ObstacleSet
from navcore.control.orca import OrcaSolution, orca_velocity
from navcore.control.orca_controller import OrcaController, OrcaOptions
from navcore.control.recovery import BEHAVIOURS, ProgressMonitor, Recovery, RecoveryOptions
from navcore.control.responsibility import half_share, make_rule, velocity_guided_share
from navcore.control.subgoal import lookahead_point, preferred_velocity, project_onto_path

__all__ = [
    "BEHAVIOURS",
    "CONTROLLERS",
    "ControlOutput",
    "Controller",
    "DriveLimits",
    "ObstacleSet",
    "OrcaController",
    "OrcaOptions",
    "OrcaSolution",
    "ProgressMonitor",
    "Recovery",
    "RecoveryOptions",
    "RobotState",
    "half_share",
    "lookahead_point",
    "make_rule",
    "obstacle_segments_from_costmap",
    "orca_velocity",
    "preferred_velocity",
    "project_onto_path",
    "to_holonomic",
    "to_unicycle",
    "velocity_guided_share",
]
