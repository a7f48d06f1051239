"""The planner's one configuration: how the occupancy is built (`Occupancy`) and how queries are answered (`Planner`)."""
from __future__ import annotations

import math
from dataclasses import dataclass

from ._errors import PlannerInputError


@dataclass(frozen=True)
class PlannerConfig:
    """How the occupancy is built and how queries are answered (metres, seconds).

    resolution_m: voxel edge. occupancy_threshold: summed opacity of the centres in a voxel that makes it occupied.
    padding_m: margin added around the splat (and camera) extents for the map bounds.
    unobserved_blocked: voxels no camera ray traversed are obstacles (needs cameras; without any, all is observed).
    inflation_margin_m: added to the robot radius when inflating (None = one voxel, which covers the voxel
    half-widths of both the robot's voxel and the obstacle's).
    standoff_m: goals lie within this distance of the object's box. max_snap_m: how far a blocked start may be moved.
    roadmap_time_s: PRM roadmap construction time, spent once per map (on the first query or `build_roadmap`).
    simplify_time_s: OMPL path simplification budget per query.
    carve_step_m: ray sampling step (None = half a voxel). max_carve_cameras / max_carve_targets: subsampling caps
    (ray carving from camera positions, used only without depth images).
    carve_margin_m: with depth images (a map's keyframes), each valid pixel's ray is free up to its depth minus
    this (and minus half a voxel diagonal for the voxel's own extent). floor_tol_m: a depth pixel whose hit lies
    within this of the floor height saw the floor (its whole ray above the floor is free).
    max_carve_keyframes: at most this many depth images carve (evenly spread over the keyframes).
    floor_seen_frees_column: ground robots: a floor cell a depth pixel hit directly counts as observed for the
    robot's whole column (occupied voxels in it still block).
    occupancy_from_depth: with depth images, a voxel holding a back-projected (non-floor) depth pixel is occupied
    too: a sparse splat map misses surfaces (a desk top) that its keyframes saw.
    carried_column_m: radius of the vertical column under each camera (from the map's bottom to this much above
    the camera) that counts as
    observed: a hand-held or robot-mounted camera was carried through it, though it rarely looks straight down
    (0 = off, the default: a hand-held camera is also held over furniture, e.g. the simulated bedroom's loop passes
    over the foot of the bed, whose unseen lower part the column would wrongly free). Occupied voxels in it stay
    occupied.
    goal_candidates: how many of the nearest goal voxels the PRM may try (one solve each, in turn).
    astar_fallback: when the PRM misses within the time limit although the grid shows start and goal connected,
    answer with the shortcut grid A* path (planner="A*") instead of "goal unreachable within time limit".
    seed: OMPL's and our sampler's random seed (per process).
    """

    resolution_m: float = 0.05
    occupancy_threshold: float = 0.5
    padding_m: float = 0.3
    unobserved_blocked: bool = True
    inflation_margin_m: float | None = None
    standoff_m: float = 0.5
    max_snap_m: float = 1.0
    roadmap_time_s: float = 1.0
    simplify_time_s: float = 0.05
    carve_step_m: float | None = None
    max_carve_cameras: int = 16
    max_carve_targets: int = 60_000
    goal_candidates: int = 4
    carried_column_m: float = 0.0
    carve_margin_m: float = 0.05
    floor_tol_m: float = 0.03
    max_carve_keyframes: int = 200
    floor_seen_frees_column: bool = True
    occupancy_from_depth: bool = True
    astar_fallback: bool = True
    max_nearest_neighbors: int = 10
    seed: int = 0

    def __post_init__(self) -> None:
        for name in ("resolution_m", "occupancy_threshold", "roadmap_time_s"):
            v = getattr(self, name)
            if not (isinstance(v, (int, float)) and math.isfinite(v) and v > 0):
                raise PlannerInputError(f"PlannerConfig.{name}", f"must be > 0, got {v!r}")
        for name in ("padding_m", "standoff_m", "max_snap_m", "simplify_time_s"):
            v = getattr(self, name)
            if not (isinstance(v, (int, float)) and math.isfinite(v) and v >= 0):
                raise PlannerInputError(f"PlannerConfig.{name}", f"must be >= 0, got {v!r}")
        for name in ("carve_margin_m", "floor_tol_m"):
            v = getattr(self, name)
            if not (isinstance(v, (int, float)) and math.isfinite(v) and v >= 0):
                raise PlannerInputError(f"PlannerConfig.{name}", f"must be >= 0, got {v!r}")
        for name in ("max_carve_cameras", "max_carve_targets", "goal_candidates", "max_nearest_neighbors",
                     "max_carve_keyframes"):
            if int(getattr(self, name)) < 1:
                raise PlannerInputError(f"PlannerConfig.{name}", f"must be >= 1, got {getattr(self, name)!r}")
