"""The PRM planner for one robot over a map's `Occupancy` (see _occupancy.py for how the occupancy is built).

Configuration space (numpy/scipy): blocked space is the occupancy's occupied voxels plus, by default, the unobserved
ones (for ground robots: any of them in the robot's column above the floor, except where a depth pixel hit the floor
itself); it is inflated by the robot radius with a Euclidean distance transform, so a state check is one array
lookup and a motion check is one exact voxel traversal.

Query (OMPL 2.x nanobind): a PRM whose roadmap persists across queries on the same map (only the query is cleared),
a Python MotionValidator subclass that checks a whole segment in one numpy call, OMPL path simplification, then our
own re-check of every segment and a deterministic shortcut pass; the grid A* path answers when the PRM misses.
"""
from __future__ import annotations

import json
import math
import threading
import time
from dataclasses import dataclass

import numpy as np
from scipy import ndimage

from ._config import PlannerConfig
from ._errors import PlannerError, PlannerInputError
from ._grid import VoxelGrid, clearance_m, segment_voxels
from ._occupancy import Occupancy, _as_vec3, _optional_z
from ._robot import RobotModel

__all__ = ["Planner", "PlannerConfig", "PlanResult"]

_SEEDED = False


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


class Planner:
    """Plans collision-free paths for one robot model over one map's `Occupancy`. Not thread-safe per instance
    (calls serialise).

    Build with `Planner(occupancy, robot=..., config=...)`, or from arrays / a map with `Planner.from_points` /
    `Planner.from_map` (which build the occupancy first); `with_robot` reuses this planner's occupancy for another
    robot. Picklable: pickling keeps the occupancy and drops the OMPL roadmap, which a worker rebuilds on its first
    query (`roadmap_time_s`).
    """

    def __init__(self, occupancy: Occupancy, *, robot: RobotModel, config: PlannerConfig | None = None,
                 floor_z_m: float | None = None) -> None:
        """occupancy: the map's voxel occupancy. robot: the robot planned for. config: how queries are answered
        (None = the occupancy's own; its resolution_m must be the occupancy's voxel size).
        floor_z_m: world z (metres) of the floor a ground robot stands on; None = robot.floor_z_m, else the
        occupancy's (the floor its carving used, else the one found in the splat centres).
        """
        if not isinstance(occupancy, Occupancy):
            raise PlannerInputError("occupancy", f"must be an Occupancy, got {type(occupancy).__name__}")
        if not isinstance(robot, RobotModel):
            raise PlannerInputError("robot", f"must be a RobotModel, got {type(robot).__name__}")
        config = occupancy.config if config is None else config
        if not isinstance(config, PlannerConfig):
            raise PlannerInputError("config", f"must be a PlannerConfig, got {type(config).__name__}")
        if config.resolution_m != occupancy.grid3.resolution_m:
            raise PlannerInputError("config.resolution_m", f"{config.resolution_m} m differs from the occupancy's "
                                    f"voxel size {occupancy.grid3.resolution_m} m")
        floor_z_m = _optional_z("floor_z_m", floor_z_m)
        self._occupancy = occupancy
        self.robot = robot
        self.config = config
        # Aerial robots keep it too (with_robot to a ground robot reuses it).
        floor = next((f for f in (floor_z_m, robot.floor_z_m, occupancy.floor_z_m) if f is not None), None)
        if robot.kind == "ground" and floor is None:
            floor = occupancy.centres_floor_z_m
            if floor is None:
                raise PlannerInputError("means", "no Gaussians: cannot detect a floor "
                                        "(pass RobotModel.ground(floor_z_m=...))")
        self.floor_z_m = None if floor is None else float(floor)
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
        """Build the occupancy from plain arrays (`Occupancy.from_points`, the arguments' shapes and frames are
        documented there), then the planner for `robot` (default aerial) over it.

        A ground robot's floor_z_m, when given, is the floor the carving uses; otherwise the floor height seen in
        the depth images is, and it is the ground robot's floor (without either, the centres' floor is).
        """
        robot = RobotModel.aerial() if robot is None else robot
        config = PlannerConfig() if config is None else config
        if not isinstance(robot, RobotModel):
            raise PlannerInputError("robot", f"must be a RobotModel, got {type(robot).__name__}")
        occupancy = Occupancy.from_points(means, opacities, bounds_min, bounds_max, first_camera_xyz,
                                          camera_xyz=camera_xyz, camera_poses=camera_poses,
                                          camera_fov_deg=camera_fov_deg, depth_images=depth_images,
                                          depth_world_from_camera=depth_world_from_camera, intrinsics=intrinsics,
                                          floor_z_m=robot.floor_z_m, config=config)
        return cls(occupancy, robot=robot, config=config)

    @classmethod
    def from_map(cls, m, *, robot: RobotModel | None = None, config: PlannerConfig | None = None) -> "Planner":
        """Build the occupancy from an open map (mapstore.open_map; `Occupancy.from_map`: splats, keyframe depth
        images or camera poses), then the planner for `robot` (default aerial) over it."""
        robot = RobotModel.aerial() if robot is None else robot
        config = PlannerConfig() if config is None else config
        if not isinstance(robot, RobotModel):
            raise PlannerInputError("robot", f"must be a RobotModel, got {type(robot).__name__}")
        return cls(Occupancy.from_map(m, config=config, floor_z_m=robot.floor_z_m), robot=robot, config=config)

    def with_robot(self, robot: RobotModel) -> "Planner":
        """The same occupancy for another robot model. A ground robot without its own floor_z_m stands on this
        planner's floor; where this planner has none, the same rule as the constructor's picks it."""
        floor = robot.floor_z_m if robot.kind == "ground" and robot.floor_z_m is not None else self.floor_z_m
        return Planner(self._occupancy, robot=robot, config=self.config, floor_z_m=floor)

    # ------------------------------------------------------------------------------------------ the occupancy

    @property
    def occupancy(self) -> Occupancy:
        """The robot-independent occupancy this planner plans over."""
        return self._occupancy

    @property
    def grid3(self) -> VoxelGrid:
        """The occupancy's 3D voxel grid (metres, world)."""
        return self._occupancy.grid3

    @property
    def occupied(self) -> np.ndarray:
        """grid3.shape bool (read-only): voxels holding matter."""
        return self._occupancy.occupied

    @property
    def observed(self) -> np.ndarray:
        """grid3.shape bool (read-only): voxels seen by a camera."""
        return self._occupancy.observed

    @property
    def floor_seen(self) -> np.ndarray | None:
        """(nx, ny) bool (read-only): cells whose floor a depth pixel hit directly; None without depth images."""
        return self._occupancy.floor_seen

    @property
    def first_camera_xyz(self) -> np.ndarray | None:
        """(3,) float64 metres, world: the default start; None without cameras."""
        return self._occupancy.first_camera_xyz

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

    bounds_min = property(lambda self: self.occupancy.bounds_min, doc="(3,) metres, world: the map's min corner")
    bounds_max = property(lambda self: self.occupancy.bounds_max, doc="(3,) metres, world: the map's max corner")
    resolution_m = property(lambda self: self.occupancy.resolution_m, doc="voxel edge, metres")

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
        return {"occupancy": self._occupancy, "robot": self.robot, "config": self.config, "floor_z_m": self.floor_z_m}

    def __setstate__(self, state: dict) -> None:
        occupancy = state.pop("occupancy")
        self.__init__(occupancy, **state)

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
