"""Voxel occupancy from Gaussian centres, free-space carving along camera rays, obstacle inflation, segment checks.

Every fast (vectorised) kernel here has a slow reference twin (`*_reference`) that the tests compare it with.
Conventions: a grid has `origin` (D,) float64 metres, world = the min corner of voxel (0, ..., 0), cubic voxels of
`resolution_m`, and `shape` (D,). Point p lies in voxel floor((p - origin) / resolution_m).
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from scipy import ndimage

from ._errors import PlannerInputError


@dataclass(frozen=True, eq=False)
class VoxelGrid:
    """Geometry of a D-dimensional voxel grid (D = 2 or 3). origin: (D,) float64 metres, world."""

    origin: np.ndarray
    resolution_m: float
    shape: tuple[int, ...]

    @property
    def dim(self) -> int:
        return len(self.shape)

    @property
    def bounds_min(self) -> np.ndarray:
        return np.asarray(self.origin, np.float64)

    @property
    def bounds_max(self) -> np.ndarray:
        return np.asarray(self.origin, np.float64) + np.asarray(self.shape, np.float64) * self.resolution_m

    def index_of(self, points: np.ndarray) -> np.ndarray:
        """(M, D) world points -> (M, D) int64 voxel indices (may be out of range: check `in_range`)."""
        p = np.asarray(points, np.float64)
        return np.floor((p - self.origin) / self.resolution_m).astype(np.int64)

    def in_range(self, idx: np.ndarray) -> np.ndarray:
        """(M, D) int indices -> (M,) bool, True inside the grid."""
        idx = np.asarray(idx)
        return np.all((idx >= 0) & (idx < np.asarray(self.shape)), axis=-1)

    def centre_of(self, idx: np.ndarray) -> np.ndarray:
        """(M, D) int indices -> (M, D) float64 world voxel centres."""
        return self.origin + (np.asarray(idx, np.float64) + 0.5) * self.resolution_m

    def flat(self, idx: np.ndarray) -> np.ndarray:
        """(M, D) in-range indices -> (M,) flat C-order indices."""
        return np.ravel_multi_index(tuple(np.asarray(idx).T), self.shape)


def make_grid(bounds_min: np.ndarray, bounds_max: np.ndarray, resolution_m: float) -> VoxelGrid:
    """The grid covering [bounds_min, bounds_max] (D,) metres with cubic voxels (the max side rounds up)."""
    lo = np.asarray(bounds_min, np.float64)
    hi = np.asarray(bounds_max, np.float64)
    if lo.shape != hi.shape or lo.ndim != 1 or lo.shape[0] not in (2, 3):
        raise PlannerInputError("bounds", f"bounds_min/bounds_max must both be (3,) (or (2,)), got {lo.shape} and {hi.shape}")
    if not (np.all(np.isfinite(lo)) and np.all(np.isfinite(hi))):
        raise PlannerInputError("bounds", f"must be finite, got {lo.tolist()} .. {hi.tolist()}")
    if np.any(hi <= lo):
        raise PlannerInputError("bounds", f"bounds_max {hi.tolist()} must exceed bounds_min {lo.tolist()} on every axis")
    if not (np.isfinite(resolution_m) and resolution_m > 0):
        raise PlannerInputError("resolution_m", f"must be > 0, got {resolution_m!r}")
    shape = tuple(int(max(1, np.ceil((h - l) / resolution_m - 1e-9))) for l, h in zip(lo, hi))
    if int(np.prod(shape, dtype=np.int64)) > 400_000_000:
        raise PlannerInputError("resolution_m", f"{resolution_m} m over bounds {lo.tolist()}..{hi.tolist()} gives "
                                f"{shape} voxels, too many; use a coarser resolution")
    return VoxelGrid(origin=lo, resolution_m=float(resolution_m), shape=shape)


# ---------------------------------------------------------------------------------------------- occupancy


def opacity_sum(grid: VoxelGrid, means: np.ndarray, opacities: np.ndarray) -> np.ndarray:
    """Summed opacity of the Gaussian centres in each voxel. means: (N, 3) metres, world; -> grid.shape float32."""
    idx = grid.index_of(means)
    keep = grid.in_range(idx)
    flat = grid.flat(idx[keep])
    sums = np.bincount(flat, weights=np.asarray(opacities, np.float64)[keep], minlength=int(np.prod(grid.shape)))
    return sums.astype(np.float32).reshape(grid.shape)


def opacity_sum_reference(grid: VoxelGrid, means: np.ndarray, opacities: np.ndarray) -> np.ndarray:
    """Reference twin of `opacity_sum`: one Python step per Gaussian."""
    out = np.zeros(grid.shape, np.float64)
    for p, a in zip(np.asarray(means, np.float64), np.asarray(opacities, np.float64)):
        i = tuple(int(v) for v in np.floor((p - grid.origin) / grid.resolution_m))
        if all(0 <= v < n for v, n in zip(i, grid.shape)):
            out[i] += a
    return out.astype(np.float32)


# ---------------------------------------------------------------------------------------------- carving


def carve_observed(grid: VoxelGrid, occupied: np.ndarray, cameras_xyz: np.ndarray, targets_xyz: np.ndarray, *,
                   step_m: float, max_samples_per_chunk: int = 2_000_000) -> np.ndarray:
    """Voxels seen free: traversed by a ray from a camera towards a target before the ray meets an occupied voxel.

    occupied: grid.shape bool. cameras_xyz: (C, 3), targets_xyz: (M, 3) metres, world. Rays are sampled every
    `step_m` from the camera; a ray stops at its first occupied (or out-of-grid) sample, or at its target.
    Camera voxels count as observed. Returns grid.shape bool.
    """
    occ_flat = np.asarray(occupied, bool).reshape(-1)
    observed = np.zeros(occ_flat.shape, bool)
    cams = np.asarray(cameras_xyz, np.float64).reshape(-1, 3)
    targets = np.asarray(targets_xyz, np.float64).reshape(-1, 3)
    shape = np.asarray(grid.shape)
    strides = [grid.shape[1] * grid.shape[2], grid.shape[2], 1]
    cam_idx = grid.index_of(cams)
    ok = grid.in_range(cam_idx)
    observed[grid.flat(cam_idx[ok])] = True
    if len(targets) == 0:
        return observed.reshape(grid.shape)
    for cam in cams[ok]:
        d = targets - cam
        length = np.linalg.norm(d, axis=1)
        n_steps = np.ceil(length / step_m).astype(np.int64)
        order = np.argsort(n_steps)          # chunks of similar length keep the padded (R, S) block tight
        ns_sorted = np.maximum(n_steps[order], 1)
        start = 0
        while start < len(order):
            # Largest r with r * ns_sorted[start + r - 1] <= budget (nondecreasing in r: binary search).
            lo_r, hi_r = 1, len(order) - start
            while lo_r < hi_r:
                mid = (lo_r + hi_r + 1) // 2
                if mid * ns_sorted[start + mid - 1] <= max_samples_per_chunk:
                    lo_r = mid
                else:
                    hi_r = mid - 1
            sel = order[start:start + lo_r]
            start += lo_r
            s_max = max(1, int(n_steps[sel].max()))
            k = np.arange(s_max, dtype=np.float32)
            # Work in voxel units, float32: the (R, S) blocks dominate the build time.
            u0 = ((cam - grid.origin) / grid.resolution_m).astype(np.float32)
            du = (d[sel] / np.maximum(length[sel, None], 1e-12) * (step_m / grid.resolution_m)).astype(np.float32)
            inside_ray = k[None, :] < (length[sel, None] / step_m).astype(np.float32)
            stop = ~inside_ray
            flat = np.zeros(stop.shape, np.int64)
            for ax in range(3):
                c = np.floor(u0[ax] + k[None, :] * du[:, ax:ax + 1]).astype(np.int64)
                stop |= (c < 0) | (c >= shape[ax])
                flat += np.clip(c, 0, shape[ax] - 1) * strides[ax]
            stop |= occ_flat[flat]
            first_stop = np.where(stop.any(axis=1), stop.argmax(axis=1), s_max)
            seen = np.arange(s_max)[None, :] < first_stop[:, None]
            observed[flat[seen]] = True
    return observed.reshape(grid.shape)


def carve_observed_reference(grid: VoxelGrid, occupied: np.ndarray, cameras_xyz: np.ndarray, targets_xyz: np.ndarray, *,
                       step_m: float) -> np.ndarray:
    """Reference twin of `carve_observed`: one Python step per ray sample."""
    observed = np.zeros(grid.shape, bool)
    for cam in np.asarray(cameras_xyz, np.float64).reshape(-1, 3):
        ci = tuple(int(v) for v in np.floor((cam - grid.origin) / grid.resolution_m))
        if not all(0 <= v < n for v, n in zip(ci, grid.shape)):
            continue
        observed[ci] = True
        for tgt in np.asarray(targets_xyz, np.float64).reshape(-1, 3):
            d = tgt - cam
            length = float(np.linalg.norm(d))
            k = 0
            while k * step_m < length:
                p = cam + (k * step_m / length) * d
                i = tuple(int(v) for v in np.floor((p - grid.origin) / grid.resolution_m))
                if not all(0 <= v < n for v, n in zip(i, grid.shape)) or occupied[i]:
                    break
                observed[i] = True
                k += 1
    return observed


# ---------------------------------------------------------------------------------------------- inflation


def clearance_m(grid: VoxelGrid, blocked: np.ndarray) -> np.ndarray:
    """Distance (metres) from each voxel centre to the nearest blocked voxel centre; outside the grid is blocked.

    blocked: grid.shape bool -> grid.shape float32 (0 on blocked voxels).
    """
    free = np.pad(~np.asarray(blocked, bool), 1, constant_values=False)
    dist = ndimage.distance_transform_edt(free, sampling=grid.resolution_m)
    inner = tuple(slice(1, -1) for _ in range(free.ndim))
    return dist[inner].astype(np.float32)


def clearance_m_reference(grid: VoxelGrid, blocked: np.ndarray) -> np.ndarray:
    """Reference twin of `clearance_m`: brute force over every blocked voxel (tiny grids only)."""
    blocked = np.asarray(blocked, bool)
    shape = np.asarray(grid.shape)
    pts = np.argwhere(blocked).astype(np.float64)
    # The grid border counts as blocked: add the ring of voxels just outside.
    ring = np.argwhere(np.pad(np.ones(grid.shape, bool), 1, constant_values=False) == 0).astype(np.float64) - 1.0
    pts = np.concatenate([pts, ring]) if len(pts) else ring
    out = np.zeros(grid.shape, np.float64)
    for i in np.ndindex(*shape):
        if blocked[i]:
            continue
        out[i] = np.sqrt(((pts - np.asarray(i, np.float64)) ** 2).sum(axis=1)).min() * grid.resolution_m
    return out.astype(np.float32)


# ---------------------------------------------------------------------------------------------- segments


def segment_voxels(grid: VoxelGrid, a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Every voxel the straight segment a -> b (D,) passes through, exactly (grid-plane crossings), in order.

    Returns (M, D) int64 indices (may be out of range). The parameters where the segment crosses a voxel face are
    collected for every axis in one numpy call; the midpoint of each pair of consecutive crossings lies in one
    traversed voxel.
    """
    a = np.asarray(a, np.float64)
    b = np.asarray(b, np.float64)
    d = b - a
    res = grid.resolution_m
    ua = (a - grid.origin) / res
    ub = (b - grid.origin) / res
    ts = [np.array([0.0, 1.0])]
    for ax in range(a.shape[0]):
        if d[ax] == 0.0:
            continue
        lo, hi = (ua[ax], ub[ax]) if ua[ax] <= ub[ax] else (ub[ax], ua[ax])
        first, last = math.floor(lo) + 1.0, math.ceil(hi)
        if last > first:
            ts.append((np.arange(first, last) - ua[ax]) / (ub[ax] - ua[ax]))
    t = np.sort(np.concatenate(ts)) if len(ts) > 1 else ts[0]
    mids = np.empty(len(t) + 1)
    mids[0], mids[-1] = 0.0, 1.0
    mids[1:-1] = 0.5 * (t[:-1] + t[1:])
    pts = a + mids[:, None] * d
    return grid.index_of(pts)


def segment_is_free(grid: VoxelGrid, valid: np.ndarray, a: np.ndarray, b: np.ndarray) -> bool:
    """True when every voxel the segment a -> b passes through is inside the grid and `valid`."""
    idx = segment_voxels(grid, a, b)
    shape = valid.shape
    for ax in range(idx.shape[1]):
        col = idx[:, ax]
        if col.min() < 0 or col.max() >= shape[ax]:
            return False
    return bool(valid[tuple(idx.T)].all())


def segment_is_free_reference(grid: VoxelGrid, valid: np.ndarray, a: np.ndarray, b: np.ndarray, *, step_m: float) -> bool:
    """Reference twin: walk the segment in steps of `step_m` (much finer than a voxel), one lookup per step."""
    a = np.asarray(a, np.float64)
    b = np.asarray(b, np.float64)
    n = max(1, int(np.ceil(np.linalg.norm(b - a) / step_m)))
    for k in range(n + 1):
        p = a + (b - a) * (k / n)
        i = tuple(int(v) for v in np.floor((p - grid.origin) / grid.resolution_m))
        if not all(0 <= v < s for v, s in zip(i, grid.shape)) or not valid[i]:
            return False
    return True


# ---------------------------------------------------------------------------------------------- depth carving

# Half-widths (pixels) of the square windows a voxel's image footprint is rounded up to (its projected bounding
# sphere radius picks the smallest window that holds it; closer voxels than the largest window covers use it).
FOOTPRINT_HALF_PX = (0, 1, 2, 3, 5, 8, 12, 16)
_BRICK = 8


@dataclass(frozen=True)
class DepthCamera:
    """Pinhole intrinsics (pixels, OpenCV: pixel centres at integers) of the depth images used for carving."""

    fx: float
    fy: float
    cx: float
    cy: float

    @staticmethod
    def of(intr) -> "DepthCamera":
        """From anything with fx, fy, cx, cy (mapstore.Intrinsics, a mapping) or a (4,) sequence (fx, fy, cx, cy)."""
        if isinstance(intr, DepthCamera):
            return intr
        if all(hasattr(intr, a) for a in ("fx", "fy", "cx", "cy")):
            vals = (intr.fx, intr.fy, intr.cx, intr.cy)
        elif isinstance(intr, dict) and all(a in intr for a in ("fx", "fy", "cx", "cy")):
            vals = (intr["fx"], intr["fy"], intr["cx"], intr["cy"])
        else:
            vals = tuple(np.asarray(intr, np.float64).reshape(-1))
            if len(vals) != 4:
                raise PlannerInputError("intrinsics", f"must have fx, fy, cx, cy (or be 4 numbers), got {intr!r}")
        vals = tuple(float(v) for v in vals)
        if not all(math.isfinite(v) for v in vals) or vals[0] <= 0 or vals[1] <= 0:
            raise PlannerInputError("intrinsics", f"fx, fy must be > 0 and all finite, got {vals}")
        return DepthCamera(*vals)


def _depth_world_z(depth_m: np.ndarray, world_from_camera: np.ndarray, cam: DepthCamera) -> np.ndarray:
    """(H, W) world z of every pixel's back-projected depth (meaningless where depth is 0)."""
    h, w = depth_m.shape
    rz = np.asarray(world_from_camera, np.float64)[2]
    # z_world = t_z + r20 * x + r21 * y + r22 * z with x = (u - cx) d / fx, y = (v - cy) d / fy, z = d.
    au = (rz[0] / cam.fx) * (np.arange(w, dtype=np.float64) - cam.cx)
    av = (rz[1] / cam.fy) * (np.arange(h, dtype=np.float64) - cam.cy)
    return (rz[3] + depth_m.astype(np.float64) * (au[None, :] + av[:, None] + rz[2])).astype(np.float32)


def floor_from_depth(depths, world_from_camera: np.ndarray, intrinsics, *, bin_m: float = 0.02,
                     pixel_stride: int = 4) -> float | None:
    """World z (metres) of the floor seen in depth images, None when no horizontal plane dominates the bottom.

    depths: (K, H, W) float32 metres (or a sequence of (H, W)), 0 = invalid; world_from_camera: (K, 4, 4).
    The floor is the lowest `bin_m` height bin holding at least 30% of the fullest bin's pixels, 3% of all valid
    pixels (every `pixel_stride`-th pixel) and 3x the median non-empty bin (a peak), refined to the median height of the pixels within one bin of it.
    """
    cam = DepthCamera.of(intrinsics)
    zs = []
    for d, pose in zip(depths, np.asarray(world_from_camera, np.float64)):
        d = np.asarray(d, np.float32)
        zw = _depth_world_z(d, pose, cam)[::pixel_stride, ::pixel_stride]
        zs.append(zw[d[::pixel_stride, ::pixel_stride] > 0])
    z = np.concatenate(zs) if zs else np.zeros(0, np.float32)
    z = z[np.isfinite(z)]
    if len(z) < 100:
        return None
    z0 = float(z.min())
    bins = np.floor((z - z0) / bin_m).astype(np.int64)
    counts = np.bincount(bins)
    # A horizontal plane is a peak of the height histogram (a wall seen face on spreads evenly over its height).
    peak = counts >= 3.0 * np.median(counts[counts > 0])
    ok = np.flatnonzero((counts >= 0.3 * counts.max()) & (counts >= 0.03 * len(z)) & peak)
    if len(ok) == 0:
        return None
    centre = z0 + (ok[0] + 0.5) * bin_m
    near = np.abs(z - centre) <= bin_m
    return float(np.median(z[near]))


def footprint_min_depth(depth_m: np.ndarray, *, floor_mask: np.ndarray | None = None,
                        half_px=FOOTPRINT_HALF_PX) -> np.ndarray:
    """(L, H, W) float32: for each window half-width w in `half_px`, the smallest depth within (2w+1)^2 pixels.

    Invalid pixels (depth 0) and pixels outside the image count as depth 0 (nothing behind them is known free);
    floor pixels (floor_mask) count as +inf: their ray is free everywhere above the floor plane, checked separately.
    """
    d = np.asarray(depth_m, np.float32).copy()
    d[~(d > 0) | ~np.isfinite(d)] = 0.0
    if floor_mask is not None:
        d[floor_mask & (d > 0)] = np.inf
    out = np.empty((len(half_px),) + d.shape, np.float32)
    for i, w in enumerate(half_px):
        out[i] = d if w == 0 else ndimage.minimum_filter(d, size=2 * w + 1, mode="constant", cval=0.0)
    return out


def _floor_mask(depth_m, pose, cam, floor_z_m, floor_tol_m):
    if floor_z_m is None:
        return None
    return (depth_m > 0) & (np.abs(_depth_world_z(depth_m, pose, cam) - floor_z_m) <= floor_tol_m)


def carve_depth(grid: VoxelGrid, depths, world_from_camera: np.ndarray, intrinsics, *, margin_m: float,
                floor_z_m: float | None = None, floor_tol_m: float = 0.03, skip: np.ndarray | None = None,
                near_m: float = 0.05) -> np.ndarray:
    """Voxels seen free in depth images: each valid pixel's ray is free up to (its depth - margin_m).

    grid: a 3D grid; depths: (K, H, W) float32 metres (or a sequence of (H, W)), 0 = invalid; world_from_camera:
    (K, 4, 4) float64 (optical frame); intrinsics: fx, fy, cx, cy (pixels). A voxel is free in a keyframe when its
    centre projects into the image at camera depth z > near_m and z + h <= D - margin_m, h = half its diagonal and D
    the smallest depth in the square window holding its projected bounding sphere (`footprint_min_depth`), so
    the whole voxel lies in front of every surface its footprint saw. With floor_z_m: pixels whose hit lies within
    floor_tol_m of that height saw the floor, which frees their whole ray above it; then only voxels whose centre is
    at least floor_tol_m above the floor are carved. skip: grid.shape bool voxels not to test (e.g. occupied; they
    stay False). Vectorised over voxels, one pass per keyframe over the voxels not yet seen free.
    Returns grid.shape bool.
    """
    if grid.dim != 3:
        raise PlannerInputError("grid", "depth carving needs a 3D grid")
    cam = DepthCamera.of(intrinsics)
    poses = np.asarray(world_from_camera, np.float64).reshape(-1, 4, 4)
    n = int(np.prod(grid.shape))
    observed = np.zeros(n, bool)
    flat = np.arange(n, dtype=np.int64) if skip is None else np.flatnonzero(~np.asarray(skip, bool).reshape(-1))
    res = grid.resolution_m
    half_diag = 0.5 * math.sqrt(3.0) * res
    if floor_z_m is not None:
        # Voxels too close to (or under) the floor plane are never carved: drop them from the candidates up front.
        kz = flat % grid.shape[2]
        flat = flat[grid.origin[2] + (kz + 0.5) * res >= floor_z_m + floor_tol_m]
    idx = np.stack(np.unravel_index(flat, grid.shape), axis=1)
    # (3, M) rows x, y, z: each keyframe's transform is nine elementwise multiply-adds over contiguous rows.
    centres = np.ascontiguousarray((grid.origin + (idx + 0.5) * res).T.astype(np.float32))
    # Bricks of BRICK^3 voxels: a keyframe only tests the candidates of the bricks its frustum can reach (a
    # conservative sphere-frustum test), so space no camera faces costs one gather per keyframe, not a projection.
    nb = [int(math.ceil(size / _BRICK)) for size in grid.shape]
    brick_of = np.ravel_multi_index(tuple((idx // _BRICK).T), nb)
    bidx = np.stack(np.unravel_index(np.arange(int(np.prod(nb))), nb), axis=1)
    brick_centres = grid.origin + (bidx * _BRICK + 0.5 * _BRICK) * res
    brick_r = 0.5 * math.sqrt(3.0) * _BRICK * res
    del idx, bidx
    levels = np.asarray(FOOTPRINT_HALF_PX, np.float32)
    f = float(max(cam.fx, cam.fy))
    for d, pose in zip(depths, poses):
        if len(flat) == 0:
            break
        d = np.asarray(d, np.float32)
        if d.ndim != 2:
            raise PlannerInputError("depth images", f"each must be (H, W), got {d.shape}")
        h, w = d.shape
        valid = d > 0
        if not valid.any():
            continue
        z_far = float(d[valid].max())
        bc = (brick_centres - pose[:3, 3]) @ pose[:3, :3]
        reach = (bc[:, 2] > near_m - brick_r) & (bc[:, 2] < z_far + brick_r)
        # Side planes through the optical centre, x = a z at the image's edges (pixel centres at integers, so the
        # edges are at -0.5 and W - 0.5): inside is x - a z >= 0 for the low edge, <= 0 for the high edge.
        for a, axis, sign in (((-0.5 - cam.cx) / cam.fx, 0, 1.0), ((w - 0.5 - cam.cx) / cam.fx, 0, -1.0),
                              ((-0.5 - cam.cy) / cam.fy, 1, 1.0), ((h - 0.5 - cam.cy) / cam.fy, 1, -1.0)):
            reach &= sign * (bc[:, axis] - a * bc[:, 2]) / math.sqrt(1.0 + a * a) > -brick_r
        cand = np.flatnonzero(reach[brick_of])
        if len(cand) == 0:
            continue
        pyr = footprint_min_depth(d, floor_mask=_floor_mask(d, pose, cam, floor_z_m, floor_tol_m))
        # camera_from_world applied row by row with elementwise ops: a BLAS 3x3 product spawns threads, which on a
        # busy machine cost far more than they save.
        rot_t = pose[:3, :3].T
        off = -(rot_t @ pose[:3, 3])
        cx_, cy_, cz_ = centres[0, cand], centres[1, cand], centres[2, cand]
        pc = [np.float32(rot_t[k, 0]) * cx_ + np.float32(rot_t[k, 1]) * cy_ + np.float32(rot_t[k, 2]) * cz_
              + np.float32(off[k]) for k in range(3)]
        z = pc[2]
        front = z > near_m
        zs = np.where(front, z, np.float32(1.0))
        u = np.floor(cam.fx * pc[0] / zs + (cam.cx + 0.5)).astype(np.int64)
        v = np.floor(cam.fy * pc[1] / zs + (cam.cy + 0.5)).astype(np.int64)
        ok = front & (u >= 0) & (u <= w - 1) & (v >= 0) & (v <= h - 1)
        sel = np.flatnonzero(ok)
        if len(sel) == 0:
            continue
        zsel = z[sel]
        lvl = np.minimum(np.searchsorted(levels, f * half_diag / zsel, side="left"), len(levels) - 1)
        dmin = pyr.reshape(-1)[(lvl * h + v[sel]) * w + u[sel]]
        free = cand[sel[zsel + half_diag <= dmin - margin_m]]
        if len(free) == 0:
            continue
        observed[flat[free]] = True
        keep = np.ones(len(flat), bool)
        keep[free] = False
        flat, centres, brick_of = flat[keep], centres[:, keep], brick_of[keep]
    return observed.reshape(grid.shape)


def carve_depth_reference(grid: VoxelGrid, depths, world_from_camera: np.ndarray, intrinsics, *, margin_m: float,
                    floor_z_m: float | None = None, floor_tol_m: float = 0.03, skip: np.ndarray | None = None,
                    near_m: float = 0.05) -> np.ndarray:
    """Reference twin of `carve_depth`: one Python step per voxel, keyframe and window pixel (tiny grids only)."""
    cam = DepthCamera.of(intrinsics)
    res = grid.resolution_m
    hd = 0.5 * math.sqrt(3.0) * res
    f = max(cam.fx, cam.fy)
    out = np.zeros(grid.shape, bool)
    views = []
    for d, pose in zip(depths, np.asarray(world_from_camera, np.float64).reshape(-1, 4, 4)):
        d = np.asarray(d, np.float64)
        hgt, wid = d.shape
        floor = np.zeros(d.shape, bool)
        if floor_z_m is not None:
            for vv in range(hgt):
                for uu in range(wid):
                    if d[vv, uu] > 0:
                        p = pose[:3, :3] @ np.array([(uu - cam.cx) * d[vv, uu] / cam.fx,
                                                     (vv - cam.cy) * d[vv, uu] / cam.fy, d[vv, uu]]) + pose[:3, 3]
                        floor[vv, uu] = abs(p[2] - floor_z_m) <= floor_tol_m
        views.append((d, floor, pose))
    for i in np.ndindex(*grid.shape):
        if skip is not None and skip[i]:
            continue
        c = grid.origin + (np.asarray(i, np.float64) + 0.5) * res
        if floor_z_m is not None and c[2] < floor_z_m + floor_tol_m:
            continue
        for d, floor, pose in views:
            hgt, wid = d.shape
            pc = pose[:3, :3].T @ (c - pose[:3, 3])
            if pc[2] <= near_m:
                continue
            u = math.floor(cam.fx * pc[0] / pc[2] + cam.cx + 0.5)
            v = math.floor(cam.fy * pc[1] / pc[2] + cam.cy + 0.5)
            if not (0 <= u <= wid - 1 and 0 <= v <= hgt - 1):
                continue
            r = f * hd / pc[2]
            w = next((x for x in FOOTPRINT_HALF_PX if x >= r), FOOTPRINT_HALF_PX[-1])
            dmin = math.inf
            for vv in range(v - w, v + w + 1):
                for uu in range(u - w, u + w + 1):
                    if not (0 <= uu < wid and 0 <= vv < hgt) or not d[vv, uu] > 0:
                        dmin = 0.0
                    elif not floor[vv, uu]:
                        dmin = min(dmin, d[vv, uu])
            if pc[2] + hd <= dmin - margin_m:
                out[i] = True
                break
    return out


def floor_seen_cells(grid2: VoxelGrid, depths, world_from_camera: np.ndarray, intrinsics, *, floor_z_m: float,
                     floor_tol_m: float = 0.03) -> np.ndarray:
    """(nx, ny) int32: how many depth pixels hit the floor (within floor_tol_m of floor_z_m) in each 2D cell.

    grid2: the 2D (x, y) grid; depths (K, H, W) float32 metres, world_from_camera (K, 4, 4), intrinsics fx, fy,
    cx, cy. A cell whose floor was seen directly had nothing standing on it in front of those pixels.
    """
    cam = DepthCamera.of(intrinsics)
    counts = np.zeros(int(np.prod(grid2.shape)), np.int64)
    for d, pose in zip(depths, np.asarray(world_from_camera, np.float64).reshape(-1, 4, 4)):
        d = np.asarray(d, np.float32)
        floor = _floor_mask(d, pose, cam, floor_z_m, floor_tol_m)
        v, u = np.nonzero(floor)
        if len(v) == 0:
            continue
        z = d[v, u].astype(np.float64)
        pc = np.stack([(u - cam.cx) * z / cam.fx, (v - cam.cy) * z / cam.fy, z], axis=1)
        xy = pc @ pose[:2, :3].T + pose[:2, 3]
        idx = grid2.index_of(xy)
        ok = grid2.in_range(idx)
        counts += np.bincount(grid2.flat(idx[ok]), minlength=len(counts))
    return counts.reshape(grid2.shape).astype(np.int32)


def depth_hit_counts(grid: VoxelGrid, depths, world_from_camera: np.ndarray, intrinsics, *,
                     floor_z_m: float | None = None, floor_tol_m: float = 0.03) -> np.ndarray:
    """grid.shape int32: how many valid depth pixels back-project into each voxel (the surfaces the camera saw).

    depths (K, H, W) float32 metres, 0 = invalid; world_from_camera (K, 4, 4); intrinsics fx, fy, cx, cy. Pixels on
    the floor (within floor_tol_m of floor_z_m) are left out: the floor is the ground robot's support, not an
    obstacle (and its layer is below every robot's free band anyway).
    """
    cam = DepthCamera.of(intrinsics)
    n = int(np.prod(grid.shape))
    counts = np.zeros(n, np.int64)
    for d, pose in zip(depths, np.asarray(world_from_camera, np.float64).reshape(-1, 4, 4)):
        d = np.asarray(d, np.float32)
        keep = d > 0
        floor = _floor_mask(d, pose, cam, floor_z_m, floor_tol_m)
        if floor is not None:
            keep &= ~floor
        v, u = np.nonzero(keep)
        if len(v) == 0:
            continue
        z = d[v, u].astype(np.float64)
        x = (u - cam.cx) * z / cam.fx
        y = (v - cam.cy) * z / cam.fy
        # Elementwise (no BLAS threads): world = R p + t, row by row.
        pts = np.stack([pose[k, 0] * x + pose[k, 1] * y + pose[k, 2] * z + pose[k, 3] for k in range(3)], axis=1)
        idx = grid.index_of(pts)
        ok = grid.in_range(idx)
        counts += np.bincount(grid.flat(idx[ok]), minlength=n)
    return counts.reshape(grid.shape).astype(np.int32)


def depth_hit_counts_reference(grid: VoxelGrid, depths, world_from_camera: np.ndarray, intrinsics, *,
                         floor_z_m: float | None = None, floor_tol_m: float = 0.03) -> np.ndarray:
    """Reference twin of `depth_hit_counts`: one Python step per pixel."""
    cam = DepthCamera.of(intrinsics)
    out = np.zeros(grid.shape, np.int32)
    for d, pose in zip(depths, np.asarray(world_from_camera, np.float64).reshape(-1, 4, 4)):
        for v in range(d.shape[0]):
            for u in range(d.shape[1]):
                z = float(d[v, u])
                if not z > 0:
                    continue
                p = pose[:3, :3] @ np.array([(u - cam.cx) * z / cam.fx, (v - cam.cy) * z / cam.fy, z]) + pose[:3, 3]
                if floor_z_m is not None and abs(p[2] - floor_z_m) <= floor_tol_m:
                    continue
                i = tuple(int(c) for c in np.floor((p - grid.origin) / grid.resolution_m))
                if all(0 <= c < s for c, s in zip(i, grid.shape)):
                    out[i] += 1
    return out
