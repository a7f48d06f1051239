"""Voxel occupancy from Gaussian centres, free-space carving along camera rays, obstacle inflation, segment checks.

Every fast (vectorised) kernel here has a slow reference twin (`*_ref`) that the tests compare it with.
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


def opacity_sum_ref(grid: VoxelGrid, means: np.ndarray, opacities: np.ndarray) -> np.ndarray:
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


def carve_observed_ref(grid: VoxelGrid, occupied: np.ndarray, cameras_xyz: np.ndarray, targets_xyz: np.ndarray, *,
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


def clearance_m_ref(grid: VoxelGrid, blocked: np.ndarray) -> np.ndarray:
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


def segment_is_free_ref(grid: VoxelGrid, valid: np.ndarray, a: np.ndarray, b: np.ndarray, *, step_m: float) -> bool:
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
