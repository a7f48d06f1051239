"""planner: collision-free paths to objects on a Gaussian-splat map (OMPL PRM over an inflated voxel occupancy).

    planner = Planner.from_map(m, robot=RobotModel.aerial(radius_m=0.15))
    result = planner.plan(start_xyz, goal_box_min, goal_box_max, time_limit_s=0.2)   # -> PlanResult
    result.to_json()   # the contract's `path` object, None when there is no path
"""
from ._astar import astar
from ._errors import PlannerError, PlannerInputError
from ._planner import Planner, PlannerConfig, PlanResult
from ._render import render_plan_png
from ._robot import RobotModel

__all__ = ["Planner", "PlannerConfig", "PlanResult", "RobotModel", "PlannerError", "PlannerInputError", "astar",
           "render_plan_png"]
