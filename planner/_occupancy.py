"""The robot-independent occupancy of a map: which voxels hold matter and which were seen free.

Build (numpy/scipy): opacity-weighted centres -> occupied voxels; observed free space is carved from the map's
keyframe depth images (each valid pixel's ray is free up to its depth minus a margin, tested per voxel by projecting
it into every keyframe: `carve_depth`), or, for callers with camera positions only, by rays from the cameras to the
occupied voxels. The floor height seen in the depth images frees the space above floor pixels, and the floor cells
a pixel hit directly are recorded (`floor_seen`) for ground robots' columns. Nothing here depends on a robot: one
`Occupancy` serves every `Planner` (aerial, ground, any radius) built over it.
"""
from __future__ import annotations

import math
from dataclasses import dataclass, fields

import numpy as np
from scipy import ndimage

from ._config import PlannerConfig
from ._errors import PlannerInputError
from ._grid import (DepthCamera, VoxelGrid, carve_depth, carve_observed, depth_hit_counts, floor_from_depth,
                    floor_seen_cells, make_grid, opacity_sum)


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


def _read_only(a: np.ndarray) -> np.ndarray:
    """A read-only view (no copy): an Occupancy is shared by every Planner built over it."""
    v = a.view()
    v.flags.writeable = False
    return v


def _optional_z(name: str, v) -> float | None:
    if v is None:
        return None
    if isinstance(v, bool) or not isinstance(v, (int, float, np.floating, np.integer)) or not math.isfinite(v):
        raise PlannerInputError(name, f"must be a finite height in metres or None, got {v!r}")
    return float(v)


@dataclass(frozen=True, eq=False)
class Occupancy:
    """The voxel occupancy of one map, independent of any robot. Arrays are read-only views.

    grid3: the 3D voxel grid (origin = min corner, metres, world; cubic voxels of grid3.resolution_m).
    occupied: grid3.shape bool, a voxel holds matter (splat centres' summed opacity >= config.occupancy_threshold,
    or, with depth images and config.occupancy_from_depth, a back-projected non-floor depth pixel).
    observed: grid3.shape bool, a voxel was seen (carved free by a camera ray, a camera's own voxel, or an
    occupied voxel's surface); all True when config.unobserved_blocked is off or nothing could carve.
    floor_seen: (nx, ny) bool over grid3's x/y cells, a depth pixel hit the floor there directly; None without
    depth images, without a floor height, or with config.floor_seen_frees_column off.
    first_camera_xyz: (3,) float64 metres, world, the default start of a plan; None without cameras.
    floor_z_m: world z (metres) of the floor the carving used: the one given to `from_points` / `from_map`, else
    the one the depth images saw; None without either.
    centres_floor_z_m: world z (metres) of the floor found in the splat centres (median height of their lowest
    dense layer): a ground robot's floor when neither it nor the depth images give one; None without centres.
    config: the PlannerConfig the occupancy was built with (a Planner over it defaults to it).
    Build with `Occupancy.from_points(...)` or `Occupancy.from_map(m, ...)`.
    """

    grid3: VoxelGrid
    occupied: np.ndarray
    observed: np.ndarray
    floor_seen: np.ndarray | None = None
    first_camera_xyz: np.ndarray | None = None
    floor_z_m: float | None = None
    centres_floor_z_m: float | None = None
    config: PlannerConfig = PlannerConfig()

    def __post_init__(self) -> None:
        g = self.grid3
        if not isinstance(g, VoxelGrid) or g.dim != 3:
            raise PlannerInputError("Occupancy.grid3", f"must be a 3D VoxelGrid, got {g!r}")
        if not isinstance(self.config, PlannerConfig):
            raise PlannerInputError("Occupancy.config", f"must be a PlannerConfig, got {type(self.config).__name__}")
        for name, shape in (("occupied", g.shape), ("observed", g.shape), ("floor_seen", g.shape[:2])):
            a = getattr(self, name)
            if a is None and name == "floor_seen":
                continue
            a = np.asarray(a)
            if a.shape != tuple(shape):
                raise PlannerInputError(f"Occupancy.{name}", f"must have shape {tuple(shape)} (the grid's), got {a.shape}")
            if a.dtype != np.bool_:
                raise PlannerInputError(f"Occupancy.{name}", f"must be a bool array, got dtype {a.dtype}")
            object.__setattr__(self, name, _read_only(a))
        if self.first_camera_xyz is not None:
            object.__setattr__(self, "first_camera_xyz",
                               _read_only(_as_vec3("Occupancy.first_camera_xyz", self.first_camera_xyz)))
        for name in ("floor_z_m", "centres_floor_z_m"):
            object.__setattr__(self, name, _optional_z(f"Occupancy.{name}", getattr(self, name)))

    def __reduce__(self):
        # Rebuilt through the constructor, so an unpickled occupancy (a planner worker's) is read-only and checked too.
        return (_rebuild, (tuple(getattr(self, f.name) for f in fields(self)),))

    # ------------------------------------------------------------------------------------------ geometry

    @property
    def bounds_min(self) -> np.ndarray:
        """(3,) metres, world: the grid's min corner."""
        return self.grid3.bounds_min

    @property
    def bounds_max(self) -> np.ndarray:
        """(3,) metres, world: the grid's max corner."""
        return self.grid3.bounds_max

    @property
    def resolution_m(self) -> float:
        return self.grid3.resolution_m

    # ------------------------------------------------------------------------------------------ construction

    @classmethod
    def from_points(cls, means, opacities, bounds_min=None, bounds_max=None, first_camera_xyz=None, *,
                    camera_xyz=None, camera_poses=None, camera_fov_deg: tuple[float, float] | None = None,
                    depth_images=None, depth_world_from_camera=None, intrinsics=None, floor_z_m: float | None = None,
                    config: PlannerConfig | None = None) -> "Occupancy":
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
        them frees the space above floor pixels.
        floor_z_m: world z (metres) of the floor, when known (a ground robot's given floor): it replaces the floor
        the depth images would show for the carving above.
        """
        config = PlannerConfig() if config is None else config
        if not isinstance(config, PlannerConfig):
            raise PlannerInputError("config", f"must be a PlannerConfig, got {type(config).__name__}")
        floor_z_m = _optional_z("floor_z_m", floor_z_m)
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
        seen_floor = floor_z_m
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
                observed |= _carried_column(grid3, cams, config.carried_column_m)
            else:
                observed = np.ones(grid3.shape, bool)
        elif cams is not None and len(cams) and config.unobserved_blocked:
            observed = _carve(grid3, occupied, cams, config,
                              poses=poses if camera_fov_deg is not None else None, fov_deg=camera_fov_deg)
        else:
            observed = np.ones(grid3.shape, bool)
        centres_floor = _detect_floor_z(means, opac, config.resolution_m) if len(means) else None
        return cls(grid3=grid3, occupied=occupied, observed=observed, floor_seen=floor_seen, first_camera_xyz=first,
                   floor_z_m=seen_floor, centres_floor_z_m=centres_floor, config=config)

    @classmethod
    def from_map(cls, m, *, config: PlannerConfig | None = None, floor_z_m: float | None = None) -> "Occupancy":
        """Build from an open map (mapstore.open_map): splat centres/opacities, keyframe and frame camera poses.

        When the map has keyframes with depth images (`m.keyframe_depth`) and intrinsics, observed free space is
        carved from those depth images (at most config.max_carve_keyframes of them, evenly spread; images wider
        than 320 px are min-pooled down first). Otherwise, with `m.intrinsics` (fx, fy, width, height) each camera
        position carves by rays inside its view frustum. floor_z_m: as in `from_points`.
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
                                   intrinsics=cam, floor_z_m=floor_z_m, config=config)
        fov = None
        if intr is not None and all(hasattr(intr, a) for a in ("fx", "fy", "width", "height")):
            fov = (float(np.degrees(2 * np.arctan(intr.width / (2.0 * intr.fx)))),
                   float(np.degrees(2 * np.arctan(intr.height / (2.0 * intr.fy)))))
        return cls.from_points(np.asarray(splats.means), np.asarray(splats.opacities),
                               first_camera_xyz=first,
                               camera_poses=poses if len(poses) else None, camera_fov_deg=fov,
                               floor_z_m=floor_z_m, config=config)


def _rebuild(values: tuple) -> Occupancy:
    return Occupancy(*values)


# ---------------------------------------------------------------------------------------------- carving


def _carve(grid3: VoxelGrid, occupied: np.ndarray, cams: np.ndarray, config: PlannerConfig, *,
           poses: np.ndarray | None = None, fov_deg: tuple[float, float] | None = None) -> np.ndarray:
    """grid3.shape bool: voxels seen free by rays from camera positions (cams (C, 3) metres, world) to the occupied
    voxels, inside each camera's view frustum when poses (C, 4, 4) world_from_camera and fov_deg are given."""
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
    column = _carried_column(grid3, cams, config.carried_column_m)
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


# ---------------------------------------------------------------------------------------------- reading a map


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
