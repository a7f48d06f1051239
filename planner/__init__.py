"""planner: collision-free paths to objects on a Gaussian-splat map (OMPL PRM over an inflated voxel occupancy).

    planner = Planner.from_map(m, robot=RobotModel.aerial(radius_m=0.15))
    result = planner.plan(start_xyz, goal_box_min, goal_box_max, time_limit_s=0.2)   # -> PlanResult
    result.to_json()   # the contract's `path` object, None when there is no path

One map's occupancy (robot-independent) serves several robots:

    occupancy = Occupancy.from_map(m, config=PlannerConfig())
    aerial = Planner(occupancy, robot=RobotModel.aerial())
    ground = Planner(occupancy, robot=RobotModel.ground(radius_m=0.2))
"""
from ._astar import astar
from ._config import PlannerConfig
from ._errors import PlannerError, PlannerInputError
from ._occupancy import Occupancy
from ._planner import Planner, PlanResult
from ._render import render_plan_png
from ._robot import RobotModel

__all__ = ["Occupancy", "Planner", "PlannerConfig", "PlanResult", "RobotModel", "PlannerError", "PlannerInputError",
           "astar", "render_plan_png"]
