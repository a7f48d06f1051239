"""The PRM planner on an inflated voxel occupancy built from a Gaussian-splat map.

Build (numpy/scipy): opacity-weighted centres -> occupied voxels; observed free space is carved from the map's
keyframe depth images (each valid pixel's ray is free up to its depth minus a margin, tested per voxel by projecting
it into every keyframe: `carve_depth`), or, for callers with camera positions only, by rays from the cameras to the
occupied voxels; unobserved counts as blocked by default. The floor height seen in the depth images frees the
space above floor pixels, and for ground robots a floor cell a pixel hit directly counts as seen for the robot's
column. Blocked space is inflated by the robot radius with a Euclidean distance transform, so a state check is one
array lookup and a motion check is one exact voxel traversal.

Query (OMPL 2.x nanobind): a PRM whose roadmap persists across queries on the same map (only the query is cleared),
a Python MotionValidator subclass that checks a whole segment in one numpy call, OMPL path simplification, then our
own re-check of every segment and a deterministic shortcut pass.
"""
from __future__ import annotations

import json
import math
import threading
import time
from dataclasses import dataclass

import numpy as np
from scipy import ndimage

from ._errors import PlannerError, PlannerInputError
from ._grid import (DepthCamera, VoxelGrid, carve_depth, carve_observed, clearance_m, depth_hit_counts, floor_from_depth,
                    floor_seen_cells, make_grid, opacity_sum, segment_voxels)
from ._robot import RobotModel

_SEEDED = False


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


@dataclass(frozen=True, eq=False)
class PlanResult:
    """The answer to one query. waypoints: (K, 3) float64 metres, world (K = 0 when not ok).

    start: (3,) the start actually used (after snapping); goal: (3,) the reached goal (or, when not ok, the best goal
    candidate, else the box centre). start_snapped / start_snap_m: whether and how far the start was moved out of an
    obstacle. reason: None when ok, else why there is no path. planning_ms: wall time of the query.
    """

    ok: bool
    waypoints: np.ndarray
    length_m: float
    start: np.ndarray
    goal: np.ndarray
    start_snapped: bool
    reason: str | None
    planning_ms: float
    planner: str = "PRM"
    start_snap_m: float = 0.0

    def to_json(self) -> dict | None:
        """The contract's `path` object ({"planner", "start", "goal", "waypoints", "length_m"}), None when not ok."""
        if not self.ok:
            return None
        return {"planner": self.planner, "start": [float(v) for v in self.start],
                "goal": [float(v) for v in self.goal],
                "waypoints": [[float(v) for v in w] for w in np.asarray(self.waypoints)],
                "length_m": float(self.length_m)}

    def to_json_str(self) -> str:
        return json.dumps(self.to_json())


def _as_points(name: str, a, cols: int = 3) -> np.ndarray:
    arr = np.asarray(a, dtype=np.float64)
    if arr.ndim != 2 or arr.shape[1] != cols:
        raise PlannerInputError(name, f"must have shape (N, {cols}), got {arr.shape}")
    if not np.all(np.isfinite(arr)):
        raise PlannerInputError(name, "holds NaN or infinite values")
    return arr


def _as_vec3(name: str, a) -> np.ndarray:
    arr = np.asarray(a, dtype=np.float64).reshape(-1)
    if arr.shape != (3,):
        raise PlannerInputError(name, f"must be 3 numbers (x, y, z), got shape {np.shape(a)}")
    if not np.all(np.isfinite(arr)):
        raise PlannerInputError(name, f"must be finite, got {arr.tolist()}")
    return arr


def _detect_floor_z(means: np.ndarray, opacities: np.ndarray, resolution_m: float) -> float:
    """World z of the floor: the median height of the centres in the lowest dense horizontal layer.

    A layer is dense when its summed opacity is at least half the densest layer's; falls back to the lowest centre.
    """
    z = means[:, 2]
    if len(z) == 0:
        raise PlannerInputError("means", "no Gaussians: cannot detect a floor (pass RobotModel.ground(floor_z_m=...))")
    z0 = float(z.min())
    layer = np.floor((z - z0) / resolution_m).astype(np.int64)
    sums = np.bincount(layer, weights=opacities.astype(np.float64))
    dense = np.flatnonzero(sums >= 0.5 * sums.max())
    k = int(dense[0])
    in_layer = layer == k
    return float(np.median(z[in_layer])) if np.any(in_layer) else z0


class Planner:
    """Plans collision-free paths on one map for one robot model. Not thread-safe per instance (calls serialise).

    Picklable: pickling keeps the occupancy arrays and drops the OMPL roadmap, which a worker rebuilds on its first
    query (`roadmap_time_s`).
    """

    def __init__(self, *, grid3: VoxelGrid, occupied: np.ndarray, observed: np.ndarray, robot: RobotModel,
                 config: PlannerConfig, first_camera_xyz: np.ndarray | None, floor_z_m: float | None,
                 floor_seen: np.ndarray | None = None) -> None:
        self.robot = robot
        self.config = config
        self.grid3 = grid3
        self.occupied = np.asarray(occupied, bool)        # grid3.shape
        self.observed = np.asarray(observed, bool)        # grid3.shape
        self.first_camera_xyz = None if first_camera_xyz is None else np.asarray(first_camera_xyz, np.float64)
        self.floor_z_m = floor_z_m
        # (nx, ny) bool: cells whose floor a depth pixel hit directly (None without depth images).
        self.floor_seen = None if floor_seen is None else np.asarray(floor_seen, bool)
        self._derive()
        self._ompl = None
        self._lock = threading.Lock()
        self.roadmap_build_s: float | None = None

    # ------------------------------------------------------------------------------------------ construction

    @classmethod
    def from_points(cls, means, opacities, bounds_min=None, bounds_max=None, first_camera_xyz=None, *,
                    camera_xyz=None, camera_poses=None, camera_fov_deg: tuple[float, float] | None = None,
                    depth_images=None, depth_world_from_camera=None, intrinsics=None,
                    robot: RobotModel | None = None, config: PlannerConfig | None = None) -> "Planner":
        """Build from plain arrays.

        means: (N, 3) float32 metres, world (Gaussian centres). opacities: (N,) in (0, 1].
        bounds_min/bounds_max: (3,) metres, world; None = the centres' (and cameras') extents padded by padding_m.
        first_camera_xyz: (3,) the default start. camera_xyz: (C, 3) camera positions; without depth images they
        carve observed free space by rays to the occupied voxels; None (and no depth) = everything inside the bounds
        counts as observed.
        camera_poses: (C, 4, 4) world_from_camera (optical frame) instead of camera_xyz; with camera_fov_deg
        (horizontal, vertical full angles, degrees) a camera only carves towards what was in its view frustum.
        depth_images: (K, H, W) float32 metres, 0 = invalid (or a sequence of (H, W)), seen from
        depth_world_from_camera (K, 4, 4) with intrinsics (fx, fy, cx, cy; e.g. mapstore.Intrinsics): observed free
        space is then what these rays saw (`carve_depth`), plus the cameras' own voxels; the floor height seen in
        them frees the space above floor pixels and is the ground robot's floor unless the robot names one.
        """
        robot = RobotModel.aerial() if robot is None else robot
        config = PlannerConfig() if config is None else config
        if not isinstance(robot, RobotModel):
            raise PlannerInputError("robot", f"must be a RobotModel, got {type(robot).__name__}")
        means = _as_points("means", means)
        opac = np.asarray(opacities, np.float64).reshape(-1)
        if opac.shape != (len(means),):
            raise PlannerInputError("opacities", f"must have shape ({len(means)},), got {np.shape(opacities)}")
        if not np.all(np.isfinite(opac)) or np.any(opac < 0):
            raise PlannerInputError("opacities", "must be finite and >= 0")
        poses = None
        if camera_poses is not None:
            poses = np.asarray(camera_poses, np.float64)
            if poses.ndim != 3 or poses.shape[1:] != (4, 4) or not np.all(np.isfinite(poses)):
                raise PlannerInputError("camera_poses", f"must be finite (C, 4, 4) world_from_camera, got {poses.shape}")
            if camera_xyz is None:
                camera_xyz = poses[:, :3, 3]
        if camera_fov_deg is not None:
            fov = tuple(float(v) for v in camera_fov_deg)
            if len(fov) != 2 or not all(0 < v < 180 for v in fov):
                raise PlannerInputError("camera_fov_deg", f"must be (horizontal, vertical) in (0, 180), got {camera_fov_deg}")
        depth_poses = None
        if depth_images is not None:
            if depth_world_from_camera is None or intrinsics is None:
                raise PlannerInputError("depth_images", "need depth_world_from_camera (K, 4, 4) and intrinsics")
            depth_poses = np.asarray(depth_world_from_camera, np.float64)
            if depth_poses.ndim != 3 or depth_poses.shape[1:] != (4, 4) or not np.all(np.isfinite(depth_poses)):
                raise PlannerInputError("depth_world_from_camera",
                                        f"must be finite (K, 4, 4) world_from_camera, got {depth_poses.shape}")
            if len(depth_images) != len(depth_poses):
                raise PlannerInputError("depth_images", f"{len(depth_images)} images but {len(depth_poses)} poses")
            DepthCamera.of(intrinsics)     # validates
            if camera_xyz is None:
                camera_xyz = depth_poses[:, :3, 3]
        cams = None if camera_xyz is None else _as_points("camera_xyz", np.asarray(camera_xyz).reshape(-1, 3))
        first = None if first_camera_xyz is None else _as_vec3("first_camera_xyz", first_camera_xyz)
        if first is None and cams is not None and len(cams):
            first = cams[0]
        extent_pts = [means] + ([cams] if cams is not None and len(cams) else []) + ([first[None]] if first is not None else [])
        allp = np.concatenate(extent_pts) if extent_pts else np.zeros((0, 3))
        if bounds_min is None or bounds_max is None:
            if len(allp) == 0:
                raise PlannerInputError("means", "no points and no bounds: cannot size the map")
        lo = allp.min(axis=0) - config.padding_m if bounds_min is None else _as_vec3("bounds_min", bounds_min)
        hi = allp.max(axis=0) + config.padding_m if bounds_max is None else _as_vec3("bounds_max", bounds_max)
        grid3 = make_grid(lo, hi, config.resolution_m)
        occupied = opacity_sum(grid3, means, opac) >= config.occupancy_threshold
        seen_floor = robot.floor_z_m
        floor_seen = None
        if depth_poses is not None and len(depth_poses):
            if seen_floor is None:
                seen_floor = floor_from_depth(depth_images, depth_poses, intrinsics)
            if seen_floor is not None and config.unobserved_blocked and config.floor_seen_frees_column:
                grid2 = VoxelGrid(origin=grid3.origin[:2].copy(), resolution_m=grid3.resolution_m, shape=grid3.shape[:2])
                hits = floor_seen_cells(grid2, depth_images, depth_poses, intrinsics, floor_z_m=seen_floor,
                                        floor_tol_m=config.floor_tol_m) > 0
                # Far floor pixels land a few centimetres apart: close one-cell gaps between hit cells.
                floor_seen = hits | ndimage.binary_closing(hits, structure=np.ones((3, 3), bool))
            if config.occupancy_from_depth:
                occupied |= depth_hit_counts(grid3, depth_images, depth_poses, intrinsics, floor_z_m=seen_floor,
                                             floor_tol_m=config.floor_tol_m) > 0
            if config.unobserved_blocked:
                observed = carve_depth(grid3, depth_images, depth_poses, intrinsics, margin_m=config.carve_margin_m,
                                       floor_z_m=seen_floor, floor_tol_m=config.floor_tol_m, skip=occupied)
                cidx = grid3.index_of(cams)
                observed[tuple(cidx[grid3.in_range(cidx)].T)] = True
                observed |= Planner._carried_column(grid3, cams, config.carried_column_m)
            else:
                observed = np.ones(grid3.shape, bool)
        elif cams is not None and len(cams) and config.unobserved_blocked:
            observed = cls._carve(grid3, occupied, cams, config,
                                  poses=poses if camera_fov_deg is not None else None, fov_deg=camera_fov_deg)
        else:
            observed = np.ones(grid3.shape, bool)
        # Kept for aerial robots too (with_robot to a ground robot reuses the floor the depth images saw).
        floor = seen_floor
        if robot.kind == "ground" and floor is None:
            floor = _detect_floor_z(means, opac, config.resolution_m)
        return cls(grid3=grid3, occupied=occupied, observed=observed, robot=robot, config=config,
                   first_camera_xyz=first, floor_z_m=floor, floor_seen=floor_seen)

    @classmethod
    def from_map(cls, m, *, robot: RobotModel | None = None, config: PlannerConfig | None = None) -> "Planner":
        """Build from an open map (mapstore.open_map): splat centres/opacities, keyframe and frame camera poses.

        When the map has keyframes with depth images (`m.keyframe_depth`) and intrinsics, observed free space is
        carved from those depth images (at most config.max_carve_keyframes of them, evenly spread; images wider
        than 320 px are min-pooled down first). Otherwise, with `m.intrinsics` (fx, fy, width, height) each camera
        position carves by rays inside its view frustum.
        """
        config = PlannerConfig() if config is None else config
        splats = m.splats
        poses = _camera_poses_of(m)
        first = poses[0, :3, 3] if len(poses) else None
        intr = getattr(m, "intrinsics", None)
        depth = _keyframe_depths_of(m, intr, config.max_carve_keyframes) if config.unobserved_blocked else None
        if depth is not None:
            images, kf_poses, cam = depth
            return cls.from_points(np.asarray(splats.means), np.asarray(splats.opacities), first_camera_xyz=first,
                                   camera_xyz=poses[:, :3, 3], depth_images=images, depth_world_from_camera=kf_poses,
                                   intrinsics=cam, robot=robot, config=config)
        fov = None
        if intr is not None and all(hasattr(intr, a) for a in ("fx", "fy", "width", "height")):
            fov = (float(np.degrees(2 * np.arctan(intr.width / (2.0 * intr.fx)))),
                   float(np.degrees(2 * np.arctan(intr.height / (2.0 * intr.fy)))))
        return cls.from_points(np.asarray(splats.means), np.asarray(splats.opacities),
                               first_camera_xyz=first,
                               camera_poses=poses if len(poses) else None, camera_fov_deg=fov,
                               robot=robot, config=config)

    def with_robot(self, robot: RobotModel) -> "Planner":
        """The same occupancy for another robot model (floor detection reuses the stored occupancy)."""
        floor = self.floor_z_m
        if robot.kind == "ground":
            floor = robot.floor_z_m if robot.floor_z_m is not None else (floor if floor is not None else self._floor_from_grid())
        return Planner(grid3=self.grid3, occupied=self.occupied, observed=self.observed, robot=robot,
                       config=self.config, first_camera_xyz=self.first_camera_xyz, floor_z_m=floor,
                       floor_seen=self.floor_seen)

    @staticmethod
    def _carve(grid3: VoxelGrid, occupied: np.ndarray, cams: np.ndarray, config: PlannerConfig, *,
               poses: np.ndarray | None = None, fov_deg: tuple[float, float] | None = None) -> np.ndarray:
        chosen = np.arange(len(cams))
        if len(cams) > config.max_carve_cameras:
            # Farthest-point selection spreads the carving viewpoints over the trajectory.
            chosen = [0]
            d = np.linalg.norm(cams - cams[0], axis=1)
            for _ in range(config.max_carve_cameras - 1):
                chosen.append(int(np.argmax(d)))
                d = np.minimum(d, np.linalg.norm(cams - cams[chosen[-1]], axis=1))
            cams = cams[chosen]
        targets = grid3.centre_of(np.argwhere(occupied))
        if len(targets) > config.max_carve_targets:
            rng = np.random.default_rng(config.seed)
            targets = targets[rng.choice(len(targets), config.max_carve_targets, replace=False)]
        step = config.carve_step_m if config.carve_step_m is not None else 0.5 * config.resolution_m
        column = Planner._carried_column(grid3, cams, config.carried_column_m)
        if poses is None or fov_deg is None:
            # Positions only: every direction counts as seen (a 360-degree sensor; over-carves what no camera faced).
            return carve_observed(grid3, occupied, cams, targets, step_m=step) | column
        tan_h, tan_v = (np.tan(np.radians(v) / 2.0) for v in fov_deg)
        observed = np.zeros(grid3.shape, bool)
        for pose in np.asarray(poses)[chosen]:
            # Only targets inside this camera's frustum (optical frame: z forward, x right, y down).
            pc = (targets - pose[:3, 3]) @ pose[:3, :3]
            z = pc[:, 2]
            seen = (z > 0.05) & (np.abs(pc[:, 0]) <= z * tan_h) & (np.abs(pc[:, 1]) <= z * tan_v)
            observed |= carve_observed(grid3, occupied, pose[None, :3, 3], targets[seen], step_m=step)
        return observed | column

    @staticmethod
    def _carried_column(grid3: VoxelGrid, cams: np.ndarray, radius_m: float) -> np.ndarray:
        """grid3.shape bool: voxels within radius_m (horizontally) of a camera, from the bottom to radius_m above it."""
        out = np.zeros(grid3.shape, bool)
        if radius_m <= 0:
            return out
        r = int(np.ceil(radius_m / grid3.resolution_m))
        cx = grid3.centre_of(np.stack([np.arange(grid3.shape[0])] * 3, axis=1))[:, 0]
        cy = grid3.centre_of(np.stack([np.arange(grid3.shape[1])] * 3, axis=1))[:, 1]
        for c in cams:
            i, j, k = grid3.index_of(c[None])[0]
            if not grid3.in_range(np.array([[i, j, k]]))[0]:
                continue
            i0, i1 = max(0, i - r), min(grid3.shape[0], i + r + 1)
            j0, j1 = max(0, j - r), min(grid3.shape[1], j + r + 1)
            disc = (cx[i0:i1, None] - c[0]) ** 2 + (cy[None, j0:j1] - c[1]) ** 2 <= radius_m ** 2
            # Down to the map's bottom and up by the carrier's head room (the column's radius; the camera rarely
            # looks straight up either).
            out[i0:i1, j0:j1, :k + r + 1] |= disc[:, :, None]
        return out

    def _floor_from_grid(self) -> float:
        counts = self.occupied.sum(axis=(0, 1))
        if counts.max() == 0:
            raise PlannerInputError("map", "no occupied voxels: cannot detect a floor")
        k = int(np.flatnonzero(counts >= 0.5 * counts.max())[0])
        return float(self.grid3.origin[2] + (k + 0.5) * self.grid3.resolution_m)

    def _derive(self) -> None:
        """Blocked space, its inflation by the robot, the valid configuration grid and its connected components."""
        cfg, robot, g3 = self.config, self.robot, self.grid3
        blocked = self.occupied | (~self.observed if cfg.unobserved_blocked else False)
        self.blocked = blocked
        margin = cfg.resolution_m if cfg.inflation_margin_m is None else cfg.inflation_margin_m
        self.inflation_m = float(robot.radius_m + margin)
        if robot.kind == "aerial":
            self.grid = g3
            cspace_blocked = blocked
        else:
            z_lo = self.floor_z_m + robot.z_min_m
            z_hi = self.floor_z_m + robot.z_max_m
            # Bottom: the first layer whose centre is at or above z_lo (so the floor's own layer is not in the band
            # even when a voxel is thicker than z_min_m); top: the layer holding z_hi (conservative).
            k_lo = int(np.ceil((z_lo - g3.origin[2]) / g3.resolution_m - 0.5))
            k_hi = int(np.floor((z_hi - g3.origin[2]) / g3.resolution_m))
            nz = g3.shape[2]
            if k_hi < 0 or k_lo >= nz:
                raise PlannerInputError("RobotModel.ground", f"floor band z {z_lo:.2f}..{z_hi:.2f} m lies outside the "
                                        f"map's z range {g3.bounds_min[2]:.2f}..{g3.bounds_max[2]:.2f} m")
            self.band_layers = (max(0, k_lo), min(nz - 1, k_hi))
            band = slice(self.band_layers[0], self.band_layers[1] + 1)
            unseen = (~self.observed[:, :, band]).any(axis=2) if cfg.unobserved_blocked else np.zeros(g3.shape[:2], bool)
            if self.floor_seen is not None:
                # A column whose floor a depth pixel hit directly is known: whatever stood on it in front of the
                # camera would have hidden that floor, and the camera (looking down at it) sees what hangs over it.
                unseen &= ~self.floor_seen
            cspace_blocked = self.occupied[:, :, band].any(axis=2) | unseen
            if k_lo < 0 or k_hi >= nz:
                # Part of the robot's column lies outside the map, i.e. in unknown space.
                if cfg.unobserved_blocked:
                    cspace_blocked = np.ones_like(cspace_blocked)
            self.grid = VoxelGrid(origin=g3.origin[:2].copy(), resolution_m=g3.resolution_m, shape=g3.shape[:2])
            self.waypoint_z_m = float(self.floor_z_m + robot.height_m)
        self.cspace_blocked = cspace_blocked
        self.clearance_m = clearance_m(self.grid, cspace_blocked)
        self.valid = (~cspace_blocked) & (self.clearance_m >= self.inflation_m)
        # Face connectivity only: two face-adjacent valid voxels are joined by a segment that stays inside them, so a
        # component is truly connected for the segment check (diagonal pinches are not).
        self.components, self.n_components = ndimage.label(self.valid)
        self._component_voxels = np.bincount(self.components.ravel(), minlength=self.n_components + 1)
        self._valid_flat = np.flatnonzero(self.valid)
        self._origin_t = tuple(float(v) for v in self.grid.origin)
        self._diag_m = float(self.grid.resolution_m * np.sqrt(self.grid.dim)) * 1.0001

    # ------------------------------------------------------------------------------------------ lookups

    @property
    def bounds_min(self) -> np.ndarray:
        return self.grid3.bounds_min

    @property
    def bounds_max(self) -> np.ndarray:
        return self.grid3.bounds_max

    @property
    def resolution_m(self) -> float:
        return self.grid3.resolution_m

    def to_state(self, xyz: np.ndarray) -> np.ndarray:
        """(..., 3) world points -> (..., D) planning states (ground robots drop z)."""
        xyz = np.asarray(xyz, np.float64)
        return xyz if self.robot.dim == 3 else xyz[..., :2]

    def to_xyz(self, states: np.ndarray) -> np.ndarray:
        """(..., D) planning states -> (..., 3) world waypoints (ground robots at floor + height_m)."""
        s = np.asarray(states, np.float64)
        if self.robot.dim == 3:
            return s.copy()
        return np.concatenate([s, np.full(s.shape[:-1] + (1,), self.waypoint_z_m)], axis=-1)

    def is_valid(self, xyz: np.ndarray) -> np.ndarray:
        """(M, 3) world points -> (M,) bool: the robot may stand there (one lookup in the inflated grid)."""
        st = self.to_state(np.asarray(xyz, np.float64).reshape(-1, 3))
        idx = self.grid.index_of(st)
        ok = self.grid.in_range(idx)
        out = np.zeros(len(st), bool)
        out[ok] = self.valid[tuple(idx[ok].T)]
        return out

    def segment_is_free(self, a_xyz: np.ndarray, b_xyz: np.ndarray) -> bool:
        """True when the robot can move straight from a to b (3,): every voxel the segment crosses is valid."""
        return self._segment_free(self.to_state(np.asarray(a_xyz, np.float64)), self.to_state(np.asarray(b_xyz, np.float64)))

    def path_is_free(self, waypoints_xyz: np.ndarray) -> bool:
        """True when every segment of the (K, 3) path is free (and K >= 1 points are valid)."""
        w = np.asarray(waypoints_xyz, np.float64).reshape(-1, 3)
        if len(w) == 0 or not self.is_valid(w).all():
            return False
        return all(self.segment_is_free(w[i], w[i + 1]) for i in range(len(w) - 1))

    def _segment_free(self, a: np.ndarray, b: np.ndarray) -> bool:
        """Exact segment check with an O(1) shortcut: the clearance (distance transform) is 1-Lipschitz over voxel
        centres, so when both endpoints' clearance exceeds the inflation by half the length plus a voxel diagonal,
        every voxel the segment crosses is valid without walking it."""
        g = self.grid
        # Python scalars: this runs once per PRM edge, where numpy's per-call overhead dominates.
        o, r, shape = self._origin_t, g.resolution_m, g.shape
        ia = tuple(math.floor((float(a[k]) - o[k]) / r) for k in range(len(shape)))
        ib = tuple(math.floor((float(b[k]) - o[k]) / r) for k in range(len(shape)))
        for k, n in enumerate(shape):
            if not (0 <= ia[k] < n and 0 <= ib[k] < n):
                return False
        slack = min(float(self.clearance_m[ia]), float(self.clearance_m[ib])) - self.inflation_m
        if slack >= 0.5 * math.dist(a, b) + self._diag_m:
            return True
        # Both endpoints are inside the (convex) grid box, so every traversed voxel is too: no range check needed.
        idx = segment_voxels(g, a, b)
        return bool(self.valid[tuple(idx.T)].all())

    def _state_free(self, s: np.ndarray) -> bool:
        i = np.floor((s - self.grid.origin) / self.grid.resolution_m).astype(np.int64)
        if np.any(i < 0) or np.any(i >= self.grid.shape):
            return False
        return bool(self.valid[tuple(i)])

    def _component_of(self, s: np.ndarray) -> int:
        i = self.grid.index_of(s[None])[0]
        return int(self.components[tuple(i)]) if self.grid.in_range(i[None])[0] else 0

    # ------------------------------------------------------------------------------------------ OMPL

    def _ensure_ompl(self) -> dict:
        if self._ompl is not None:
            return self._ompl
        from ompl import base as ob, geometric as og, util as ou

        global _SEEDED
        ou.setLogLevel(ou.LOG_WARN)
        if not _SEEDED:
            # OMPL's seed is per process and only settable before its first random number.
            ou.RNG.setSeed(int(self.config.seed) + 1)
            _SEEDED = True
        dim = self.robot.dim
        space = ob.RealVectorStateSpace(dim)
        bounds = ob.RealVectorBounds(dim)
        for a in range(dim):
            bounds.setLow(a, float(self.grid.bounds_min[a]))
            bounds.setHigh(a, float(self.grid.bounds_max[a]))
        space.setBounds(bounds)
        si = ob.SpaceInformation(space)
        planner = self

        def read(s) -> np.ndarray:
            return np.array([s[i] for i in range(dim)], np.float64)

        def state_valid(s) -> bool:
            return planner._state_free(read(s))

        class _SegmentValidator(ob.MotionValidator):
            """Whole-segment check: one exact voxel traversal over the inflated grid per call."""

            def checkMotion(self, s1, s2):  # noqa: N802 (OMPL's name)
                return planner._segment_free(read(s1), read(s2))

        class _VoxelSampler(ob.ValidStateSampler):
            """Uniform over valid voxels (then uniform inside the voxel): every sample is valid, no rejection."""

            def __init__(self, si_):
                super().__init__(si_)
                self._rng = np.random.default_rng(planner.config.seed)
                self._buf = np.zeros((0, dim))

            def _refill(self):
                flat = self._rng.choice(planner._valid_flat, 4096)
                idx = np.stack(np.unravel_index(flat, planner.grid.shape), axis=1)
                self._buf = planner.grid.origin + (idx + self._rng.random(idx.shape)) * planner.grid.resolution_m

            def sample(self, state):
                if len(self._buf) == 0:
                    self._refill()
                p, self._buf = self._buf[-1], self._buf[:-1]
                for i in range(dim):
                    state[i] = float(p[i])
                return True

            def sampleNear(self, state, near, distance):  # noqa: N802
                c = read(near)
                for _ in range(20):
                    p = c + self._rng.uniform(-distance, distance, dim)
                    if planner._state_free(p):
                        for i in range(dim):
                            state[i] = float(p[i])
                        return True
                return False

        samplers = []

        def alloc_sampler(si_):
            s = _VoxelSampler(si_)
            samplers.append(s)      # OMPL holds a shared_ptr; keep the Python side alive as well
            return s

        si.setStateValidityChecker(state_valid)
        mv = _SegmentValidator(si)
        si.setMotionValidator(mv)
        if len(self._valid_flat):
            si.setValidStateSamplerAllocator(alloc_sampler)
        si.setup()
        prm = og.PRM(si)
        prm.setMaxNearestNeighbors(int(self.config.max_nearest_neighbors))
        pdef = ob.ProblemDefinition(si)
        prm.setProblemDefinition(pdef)
        prm.setup()
        self._ompl = {"ob": ob, "og": og, "space": space, "si": si, "mv": mv, "samplers": samplers,
                      "state_valid": state_valid, "prm": prm, "pdef": pdef, "built": False}
        return self._ompl

    def build_roadmap(self, time_s: float | None = None) -> int:
        """Grow the PRM roadmap for `time_s` (default config.roadmap_time_s); returns the milestone count."""
        with self._lock:
            return self._build_roadmap(time_s)

    def _build_roadmap(self, time_s: float | None) -> int:
        o = self._ensure_ompl()
        t = self.config.roadmap_time_s if time_s is None else float(time_s)
        t0 = time.perf_counter()
        if len(self._valid_flat):
            o["prm"].constructRoadmap(o["ob"].timedPlannerTerminationCondition(t))
        self.roadmap_build_s = time.perf_counter() - t0
        o["built"] = True
        return int(o["prm"].milestoneCount())

    @property
    def roadmap_size(self) -> tuple[int, int]:
        """(milestones, edges) of the current roadmap (0, 0) before it is built."""
        if self._ompl is None:
            return (0, 0)
        return int(self._ompl["prm"].milestoneCount()), int(self._ompl["prm"].edgeCount())

    def __getstate__(self) -> dict:
        return {"grid3": self.grid3, "occupied": self.occupied, "observed": self.observed, "robot": self.robot,
                "config": self.config, "first_camera_xyz": self.first_camera_xyz, "floor_z_m": self.floor_z_m,
                "floor_seen": self.floor_seen}

    def __setstate__(self, state: dict) -> None:
        self.__init__(**state)

    # ------------------------------------------------------------------------------------------ planning

    # A free component smaller than a 3-voxel cube (square for ground robots) is a pocket between obstacles, not space
    # to move in: snapping a start into one (the nearest valid voxel of a built office map was such a single voxel)
    # leaves every goal unreachable.
    _MIN_SNAP_COMPONENT_SIDE = 3

    def _snap(self, s: np.ndarray) -> np.ndarray | None:
        """The centre of the nearest valid voxel within max_snap_m of state s that is not in a pocket (a component
        of fewer than 3^dim voxels), None if there is none."""
        g = self.grid
        r = int(np.ceil(self.config.max_snap_m / g.resolution_m)) + 1
        c = g.index_of(s[None])[0]
        lo = np.maximum(c - r, 0)
        hi = np.minimum(c + r + 1, g.shape)
        if np.any(hi <= lo):
            return None
        window = self.valid[tuple(slice(a, b) for a, b in zip(lo, hi))]
        cand = np.argwhere(window) + lo
        pocket = self._component_voxels[self.components[tuple(cand.T)]] < self._MIN_SNAP_COMPONENT_SIDE ** g.dim
        cand = cand[~pocket]
        if len(cand) == 0:
            return None
        centres = g.centre_of(cand)
        d = np.linalg.norm(centres - s, axis=1)
        i = int(np.argmin(d))
        return centres[i] if d[i] <= self.config.max_snap_m else None

    def _goal_candidates(self, box_lo: np.ndarray, box_hi: np.ndarray, start_state: np.ndarray,
                         component: int) -> tuple[np.ndarray, str | None]:
        """Valid voxel centres within standoff_m of the box and in the start's component, nearest to the box first."""
        g = self.grid
        lo_s, hi_s = self.to_state(box_lo), self.to_state(box_hi)
        pad = self.config.standoff_m + g.resolution_m
        ilo = np.maximum(g.index_of((lo_s - pad)[None])[0], 0)
        ihi = np.minimum(g.index_of((hi_s + pad)[None])[0] + 1, g.shape)
        if np.any(ihi <= ilo):
            return np.zeros((0, g.dim)), "no free space near goal (the object's box lies outside the map)"
        sl = tuple(slice(a, b) for a, b in zip(ilo, ihi))
        idx = np.argwhere(np.ones(tuple(ihi - ilo), bool)) + ilo
        centres = g.centre_of(idx)
        dist_box = np.linalg.norm(np.maximum(np.maximum(lo_s - centres, centres - hi_s), 0.0), axis=1)
        near = (dist_box <= self.config.standoff_m) & self.valid[sl].reshape(-1)
        if not np.any(near):
            return np.zeros((0, g.dim)), (f"no free space near goal (no free state within {self.config.standoff_m:.2f} m "
                                          f"of the object's box for a robot of radius {self.robot.radius_m:.2f} m)")
        reach = near & (self.components[sl].reshape(-1) == component)
        if not np.any(reach):
            return np.zeros((0, g.dim)), ("goal unreachable: the free space near the object is not connected to the "
                                          "start's free space")
        c = centres[reach]
        order = np.lexsort((np.linalg.norm(c - start_state, axis=1), dist_box[reach]))
        return c[order[: self.config.goal_candidates]], None

    def plan(self, start_xyz=None, goal_box_min=None, goal_box_max=None, *, time_limit_s: float = 0.2) -> PlanResult:
        """Plan from `start_xyz` (3,) (None = the first camera position) to near the box [goal_box_min, goal_box_max].

        The goal is the nearest valid state within standoff_m of the box that is connected to the start; a start inside
        an obstacle is moved to the nearest valid state within max_snap_m (start_snapped). No path is a PlanResult with
        ok=False and a reason; malformed input raises PlannerInputError.
        """
        t0 = time.perf_counter()
        if goal_box_min is None or goal_box_max is None:
            raise PlannerInputError("goal box", "goal_box_min and goal_box_max are required")
        box_lo = _as_vec3("goal_box_min", goal_box_min)
        box_hi = _as_vec3("goal_box_max", goal_box_max)
        if np.any(box_lo > box_hi):
            raise PlannerInputError("goal box", f"goal_box_min {box_lo.tolist()} > goal_box_max {box_hi.tolist()}")
        if not (math.isfinite(time_limit_s) and time_limit_s > 0):
            raise PlannerInputError("time_limit_s", f"must be > 0, got {time_limit_s!r}")
        if start_xyz is None:
            if self.first_camera_xyz is None:
                raise PlannerInputError("start_xyz", "no start given and the map has no camera position to default to")
            start_xyz = self.first_camera_xyz
        start = _as_vec3("start_xyz", start_xyz)
        with self._lock:
            return self._plan(start, box_lo, box_hi, time_limit_s, t0)

    def _nearest_free_note(self, s: np.ndarray) -> str:
        """'; the nearest free state is X m away' (or that there is none), for the no-free-start reason."""
        if len(self._valid_flat) == 0:
            return "; nothing in the map is free for this robot"
        i = self.grid.index_of(s[None])[0]
        # One distance transform of the non-valid space, computed the first time a start is stuck.
        if getattr(self, "_dist_to_valid", None) is None:
            self._dist_to_valid = ndimage.distance_transform_edt(~self.valid, sampling=self.grid.resolution_m)
        d = float(self._dist_to_valid[tuple(i)])
        if self.robot.kind == "ground":
            occ = bool(self.occupied[i[0], i[1], self.band_layers[0]:self.band_layers[1] + 1].any())
        else:
            occ = bool(self.occupied[tuple(i)])
        unseen = "" if occ or not self.config.unobserved_blocked else " (no camera saw the start's surroundings)"
        return f"; the nearest free state is {d:.2f} m away{unseen}"

    def _fail(self, reason: str, start_s: np.ndarray, goal_xyz: np.ndarray, t0: float, snapped: bool = False,
              snap_m: float = 0.0) -> PlanResult:
        return PlanResult(ok=False, waypoints=np.zeros((0, 3)), length_m=0.0, start=self.to_xyz(start_s),
                          goal=np.asarray(goal_xyz, np.float64), start_snapped=snapped, reason=reason,
                          planning_ms=(time.perf_counter() - t0) * 1e3, start_snap_m=snap_m)

    def _plan(self, start: np.ndarray, box_lo, box_hi, time_limit_s: float, t0: float) -> PlanResult:
        box_centre = 0.5 * (box_lo + box_hi)
        s = self.to_state(start)
        gidx = self.grid.index_of(s[None])
        if not self.grid.in_range(gidx)[0]:
            return self._fail("start outside map bounds", s, box_centre, t0)
        snapped, snap_m = False, 0.0
        if not self._state_free(s):
            new = self._snap(s)
            if new is None:
                return self._fail(f"no free space near start (nothing free within {self.config.max_snap_m:.2f} m"
                                  f"{self._nearest_free_note(s)})", s, box_centre, t0)
            snapped, snap_m, s = True, float(np.linalg.norm(new - s)), new
        goals, why = self._goal_candidates(box_lo, box_hi, s, self._component_of(s))
        if why is not None:
            return self._fail(why, s, box_centre, t0, snapped, snap_m)

        o = self._ensure_ompl()
        if not o["built"]:
            self._build_roadmap(None)
        # The time limit is the query's own budget; a first-query roadmap build counts in planning_ms only.
        tq = time.perf_counter()
        ob, si, prm, pdef = o["ob"], o["si"], o["prm"], o["pdef"]
        st = si.allocState()
        for i, v in enumerate(s):
            st[i] = float(v)
        # One goal state per solve: PRM adds any further goal states from its solution-checking std::thread, which
        # would call our Python validators without the GIL (solve() holds it) and deadlock. Try candidates in turn.
        status = None
        for n_try, gp in enumerate(goals):
            remaining = time_limit_s - (time.perf_counter() - tq)
            if n_try and remaining <= 0:
                break
            prm.clearQuery()
            pdef.clearSolutionPaths()
            pdef.clearStartStates()
            pdef.clearGoal()
            gs = si.allocState()
            for i, v in enumerate(gp):
                gs[i] = float(v)
            pdef.setStartAndGoalStates(st, gs)
            # The first candidate gets most of the budget; later ones (rarely needed) what is left.
            share = remaining if n_try or len(goals) == 1 else 0.7 * remaining
            status = prm.solve(ob.timedPlannerTerminationCondition(max(share, 1e-3)))
            if status == ob.PlannerStatus.EXACT_SOLUTION and pdef.hasExactSolution():
                break
        if status != ob.PlannerStatus.EXACT_SOLUTION or not pdef.hasExactSolution():
            if self.config.astar_fallback:
                # The grid says start and goal are connected (same component), the roadmap just missed a narrow
                # passage: answer with the grid A* path, shortcut on the same occupancy.
                from ._astar import astar

                a = tuple(self.grid.index_of(s[None])[0])
                b = tuple(self.grid.index_of(goals[0][None])[0])
                length, cells = astar(self.valid, a, b, return_path=True, face_only=True)
                if np.isfinite(length) and len(cells) >= 1:
                    states = np.concatenate([s[None], self.grid.centre_of(cells)])
                    if self._states_free(states):
                        return self._ok(self._shortcut(states), snapped, snap_m, t0, planner="A*")
            return self._fail(f"goal unreachable within time limit ({time_limit_s:.3g} s)", s, self.to_xyz(goals[0]),
                              t0, snapped, snap_m)
        path = pdef.getSolutionPath()
        raw = np.array([[p[i] for i in range(self.robot.dim)] for p in path.getStates()], np.float64)
        states = raw
        budget = min(self.config.simplify_time_s, max(0.0, time_limit_s - (time.perf_counter() - tq)))
        if budget > 0 and len(raw) > 2:
            o["og"].PathSimplifier(si).simplify(path, budget)
            simp = np.array([[p[i] for i in range(self.robot.dim)] for p in path.getStates()], np.float64)
            if self._states_free(simp) and np.allclose(simp[0], raw[0]) and np.allclose(simp[-1], raw[-1]):
                states = simp
        if not self._states_free(states):
            # OMPL's raw solution is built from edges our own validator accepted; reaching this means a bug.
            raise PlannerError("internal: the PRM solution failed the planner's own collision re-check")
        return self._ok(self._shortcut(states), snapped, snap_m, t0)

    def _ok(self, states: np.ndarray, snapped: bool, snap_m: float, t0: float, planner: str = "PRM") -> PlanResult:
        waypoints = self.to_xyz(states)
        length = float(np.linalg.norm(np.diff(waypoints, axis=0), axis=1).sum())
        return PlanResult(ok=True, waypoints=waypoints, length_m=length, start=waypoints[0].copy(),
                          goal=waypoints[-1].copy(), start_snapped=snapped, reason=None,
                          planning_ms=(time.perf_counter() - t0) * 1e3, planner=planner, start_snap_m=snap_m)

    def _states_free(self, states: np.ndarray) -> bool:
        if len(states) < 2 or not all(self._state_free(p) for p in states):
            return False
        return all(self._segment_free(states[i], states[i + 1]) for i in range(len(states) - 1))

    def _shortcut(self, states: np.ndarray) -> np.ndarray:
        """Deterministic shortcutting: from each kept vertex jump to the farthest later vertex it sees directly."""
        out = [states[0]]
        i = 0
        while i < len(states) - 1:
            j = len(states) - 1
            while j > i + 1 and not self._segment_free(states[i], states[j]):
                j -= 1
            out.append(states[j])
            i = j
        return np.asarray(out)

    # ------------------------------------------------------------------------------------------ reference

    def astar_length_m(self, start_xyz, goal_xyz) -> float:
        """Grid A* length (metres) between the voxels of two points on this planner's inflated grid (inf if none)."""
        from ._astar import astar

        a = self.grid.index_of(self.to_state(_as_vec3("start_xyz", start_xyz))[None])[0]
        b = self.grid.index_of(self.to_state(_as_vec3("goal_xyz", goal_xyz))[None])[0]
        return astar(self.valid, tuple(a), tuple(b)) * self.grid.resolution_m


def _camera_poses_of(m) -> np.ndarray:
    """(C, 4, 4) world_from_camera of the map's keyframes, then its frames (duck-typed over mapstore's map)."""
    poses = []
    for kf in list(getattr(m, "keyframes", None) or []):
        pose = getattr(kf, "world_from_camera", None)
        if pose is None and hasattr(m, "keyframe_pose"):
            pose = m.keyframe_pose(getattr(kf, "id", kf))
        if pose is not None and np.shape(pose) == (4, 4):
            poses.append(np.asarray(pose, np.float64))
    fp = m.frame_poses() if hasattr(m, "frame_poses") else None
    items = fp if isinstance(fp, (tuple, list)) else [fp]
    for it in items:
        if it is None:
            continue
        it = getattr(it, "world_from_camera", it)
        arr = np.asarray(it)
        if arr.ndim == 3 and arr.shape[1:] == (4, 4):
            poses.extend(np.asarray(arr, np.float64))
    poses = [p for p in poses if np.all(np.isfinite(p))]
    return np.stack(poses) if poses else np.zeros((0, 4, 4))


def _keyframe_depths_of(m, intr, max_keyframes: int):
    """(images (K, H, W) float32, world_from_camera (K, 4, 4), DepthCamera) of the map's keyframes, None without.

    At most max_keyframes, evenly spread; images wider than 320 px are min-pooled by an integer factor (a block's
    smallest depth, 0 when any pixel of it is invalid: never frees more than the full image would), intrinsics
    scaled to match.
    """
    kfs = list(getattr(m, "keyframes", None) or [])
    if not kfs or intr is None or not hasattr(m, "keyframe_depth"):
        return None
    if not all(hasattr(intr, a) for a in ("fx", "fy", "cx", "cy")):
        return None
    if len(kfs) > max_keyframes:
        kfs = [kfs[int(i)] for i in np.linspace(0, len(kfs) - 1, max_keyframes).round().astype(int)]
    try:
        from mapstore import MapstoreError
        read_errors = (OSError, KeyError, ValueError, MapstoreError)
    except ImportError:
        read_errors = (OSError, KeyError, ValueError)
    images, poses = [], []
    cam = None
    for kf in kfs:
        k = getattr(kf, "id", kf)
        pose = getattr(kf, "world_from_camera", None)
        pose = m.keyframe_pose(k) if pose is None else pose
        try:
            d = np.asarray(m.keyframe_depth(k), np.float32)
        except read_errors:
            continue            # a damaged keyframe image carves nothing (less observed, never more)
        if d.ndim != 2 or pose is None or np.shape(pose) != (4, 4) or not np.all(np.isfinite(pose)):
            continue
        h, w = d.shape
        sx = w / float(getattr(intr, "width", w) or w)
        sy = h / float(getattr(intr, "height", h) or h)
        c = DepthCamera(fx=intr.fx * sx, fy=intr.fy * sy, cx=(intr.cx + 0.5) * sx - 0.5, cy=(intr.cy + 0.5) * sy - 0.5)
        f = int(np.ceil(w / 320.0))
        if f > 1:
            hh, ww = (h // f) * f, (w // f) * f
            blk = d[:hh, :ww].reshape(hh // f, f, ww // f, f)
            d = np.where((blk > 0).all(axis=(1, 3)), blk.min(axis=(1, 3)), 0.0).astype(np.float32)
            c = DepthCamera(fx=c.fx / f, fy=c.fy / f, cx=(c.cx - (f - 1) / 2.0) / f, cy=(c.cy - (f - 1) / 2.0) / f)
        if cam is None:
            cam = c
        elif (c.fx, c.fy, c.cx, c.cy) != (cam.fx, cam.fy, cam.cx, cam.cy) or d.shape != images[0].shape:
            continue          # one camera per map; a stray keyframe of another size is skipped
        images.append(d)
        poses.append(np.asarray(pose, np.float64))
    if not images:
        return None
    return np.stack(images), np.stack(poses), cam
