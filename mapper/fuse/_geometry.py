"""Geometry kernels of object fusion: mask back-projection with noise rejection, voxel keys, overlaps.

Voxel keys pack integer cell coordinates (ix, iy, iz) into one int64 (21 bits each, offset 2^20), so sets of cells
are sorted int64 arrays and set operations are numpy searches. The range is +-2^20 cells (+-20 km at 2 cm).
"""
from __future__ import annotations

import numpy as np
from scipy import ndimage
from scipy.spatial import cKDTree

_BITS = 21
_OFFSET = 1 << (_BITS - 1)
_MASK = (1 << _BITS) - 1

# The 27 offsets of a cell's 3x3x3 neighbourhood, as key deltas (keys are linear in each coordinate).
_NEIGHBOUR_DELTAS = np.array(
    [(dx << (2 * _BITS)) + (dy << _BITS) + dz for dx in (-1, 0, 1) for dy in (-1, 0, 1) for dz in (-1, 0, 1)],
    dtype=np.int64,
)


def cell_coords(points: np.ndarray, cell_m: float) -> np.ndarray:
    """(N, 3) metres -> (N, 3) int64 cell indices floor(p / cell)."""
    return np.floor(np.asarray(points, dtype=np.float64) / cell_m).astype(np.int64)


def pack(ijk: np.ndarray) -> np.ndarray:
    """(N, 3) int64 cell indices -> (N,) int64 keys."""
    c = ijk + _OFFSET
    return (c[:, 0] << (2 * _BITS)) | (c[:, 1] << _BITS) | c[:, 2]


def unpack(keys: np.ndarray) -> np.ndarray:
    """(N,) int64 keys -> (N, 3) int64 cell indices."""
    keys = np.asarray(keys, dtype=np.int64)
    return np.stack([(keys >> (2 * _BITS)) & _MASK, (keys >> _BITS) & _MASK, keys & _MASK], axis=1) - _OFFSET


def voxel_keys(points: np.ndarray, cell_m: float) -> np.ndarray:
    """Sorted unique keys of the cells the points fall in."""
    if len(points) == 0:
        return np.zeros(0, np.int64)
    return np.unique(pack(cell_coords(points, cell_m)))


def cell_reduce(points: np.ndarray, cell_m: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Points -> (keys (M,) sorted int64, sums (M, 3) float64, counts (M,) int64) per occupied cell."""
    if len(points) == 0:
        return np.zeros(0, np.int64), np.zeros((0, 3)), np.zeros(0, np.int64)
    keys, inv = np.unique(pack(cell_coords(points, cell_m)), return_inverse=True)
    p = np.asarray(points, dtype=np.float64)
    sums = np.stack([np.bincount(inv, weights=p[:, i], minlength=len(keys)) for i in range(3)], axis=1)
    return keys, sums, np.bincount(inv, minlength=len(keys)).astype(np.int64)


def merge_cells(parts: list[tuple[np.ndarray, np.ndarray, np.ndarray]]) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Union of several (keys, sums, counts) cell sets, summing cells present in more than one."""
    parts = [p for p in parts if len(p[0])]
    if not parts:
        return np.zeros(0, np.int64), np.zeros((0, 3)), np.zeros(0, np.int64)
    if len(parts) == 1:
        return parts[0]
    keys = np.concatenate([p[0] for p in parts])
    sums = np.concatenate([p[1] for p in parts])
    counts = np.concatenate([p[2] for p in parts])
    uk, inv = np.unique(keys, return_inverse=True)
    s = np.stack([np.bincount(inv, weights=sums[:, i], minlength=len(uk)) for i in range(3)], axis=1)
    c = np.bincount(inv, weights=counts, minlength=len(uk)).astype(np.int64)
    return uk, s, c


def contains_sorted(sorted_keys: np.ndarray, queries: np.ndarray) -> np.ndarray:
    """(Q,) bool: which queries are in the sorted key array."""
    if len(sorted_keys) == 0:
        return np.zeros(len(queries), bool)
    idx = np.searchsorted(sorted_keys, queries)
    idx = np.minimum(idx, len(sorted_keys) - 1)
    return sorted_keys[idx] == queries


def tolerant_hits(a: np.ndarray, b: np.ndarray) -> int:
    """Number of cells of `a` with at least one cell of `b` in their 3x3x3 neighbourhood (sorted unique keys)."""
    if len(a) == 0 or len(b) == 0:
        return 0
    hit = np.zeros(len(a), bool)
    for d in _NEIGHBOUR_DELTAS:
        hit |= contains_sorted(b, a + d)
    return int(hit.sum())


def overlap_smaller(a: np.ndarray, b: np.ndarray) -> float:
    """Overlap of two voxel sets relative to the smaller one, with one voxel of tolerance (pose / depth noise).

    Returns hits(small, large) / |small| in [0, 1]; 0 when either is empty.
    """
    if len(a) == 0 or len(b) == 0:
        return 0.0
    small, large = (a, b) if len(a) <= len(b) else (b, a)
    return tolerant_hits(small, large) / len(small)


def overlap_smaller_reference(a: np.ndarray, b: np.ndarray) -> float:
    """Slow, obviously correct twin of overlap_smaller with Python sets of cell tuples."""
    if len(a) == 0 or len(b) == 0:
        return 0.0
    sa = {tuple(c) for c in unpack(a).tolist()}
    sb = {tuple(c) for c in unpack(b).tolist()}
    small, large = (sa, sb) if len(sa) <= len(sb) else (sb, sa)
    hits = 0
    for x, y, z in small:
        if any((x + i, y + j, z + k) in large for i in (-1, 0, 1) for j in (-1, 0, 1) for k in (-1, 0, 1)):
            hits += 1
    return hits / len(small)


def box_overlap_smaller(amin, amax, bmin, bmax, pad_m: float) -> float:
    """Intersection volume of two AABBs (each padded by pad_m) over the smaller padded volume."""
    amin = np.asarray(amin) - pad_m
    amax = np.asarray(amax) + pad_m
    bmin = np.asarray(bmin) - pad_m
    bmax = np.asarray(bmax) + pad_m
    inter = np.clip(np.minimum(amax, bmax) - np.maximum(amin, bmin), 0, None).prod()
    va = np.prod(amax - amin)
    vb = np.prod(bmax - bmin)
    small = min(va, vb)
    return float(inter / small) if small > 0 else 0.0


def boxes_touch(amin, amax, bmin, bmax, margin_m: float) -> bool:
    return bool(np.all(np.asarray(amin) - margin_m <= np.asarray(bmax)) and np.all(np.asarray(bmin) - margin_m <= np.asarray(amax)))


def erode_keep_thin(mask: np.ndarray, iterations: int) -> np.ndarray:
    """Erode the thick parts of a mask, keep its thin parts (poles, legs, cables) whole.

    Thick parts lose their border band (where segmentation bleeds); parts thinner than 2 * iterations + 1 px
    have no interior to fall back on and would vanish, so they are kept: pixels outside the opening of the mask.
    """
    if iterations <= 0 or not mask.any():
        return mask.copy()
    st = np.ones((3, 3), bool)
    eroded = ndimage.binary_erosion(mask, structure=st, iterations=iterations, border_value=0)
    opening = ndimage.binary_dilation(eroded, structure=st, iterations=iterations)
    return eroded | (mask & ~opening)


def clean_mask_pixels(mask: np.ndarray, depth_m: np.ndarray, *, erosion_px: int, edge_rel: float, edge_abs_m: float,
                      min_depth_m: float, max_depth_m: float) -> np.ndarray:
    """(H, W) bool: mask pixels trusted for back-projection.

    Drops the border band of thick mask parts (segmentation bleed), pixels with invalid / out-of-range depth, and
    pixels lying behind a neighbour across a depth discontinuity (background the mask bled onto, 'flying pixels'
    between foreground and background). The near side of a discontinuity is kept: it is the object's silhouette.
    """
    m = erode_keep_thin(mask, erosion_px)
    d = depth_m
    m &= (d > min_depth_m) & (d < max_depth_m) & np.isfinite(d)
    if not m.any():
        return m
    return m & ~depth_jumps(d, edge_rel, edge_abs_m, far_side_only=True)


def depth_jumps(depth_m: np.ndarray, edge_rel: float, edge_abs_m: float, *, far_side_only: bool = False) -> np.ndarray:
    """(H, W) bool: pixels whose depth differs from a 4-neighbour by more than abs + rel * depth.

    far_side_only: flag only the pixel that lies behind (the neighbour is nearer by more than the tolerance);
    invalid (0) neighbours never count as nearer.
    """
    d = depth_m.astype(np.float32, copy=False)
    tol = edge_abs_m + edge_rel * d
    jump = np.zeros(d.shape, bool)
    if far_side_only:
        n = np.where(d > 0, d, np.inf)
        jump[1:, :] |= d[1:, :] - n[:-1, :] > tol[1:, :]
        jump[:-1, :] |= d[:-1, :] - n[1:, :] > tol[:-1, :]
        jump[:, 1:] |= d[:, 1:] - n[:, :-1] > tol[:, 1:]
        jump[:, :-1] |= d[:, :-1] - n[:, 1:] > tol[:, :-1]
        return jump
    dv = np.abs(np.diff(d, axis=0))
    dh = np.abs(np.diff(d, axis=1))
    jump[1:, :] |= dv > tol[1:, :]
    jump[:-1, :] |= dv > tol[:-1, :]
    jump[:, 1:] |= dh > tol[:, 1:]
    jump[:, :-1] |= dh > tol[:, :-1]
    return jump


def subsample_pixels(keep: np.ndarray, max_points: int) -> tuple[np.ndarray, np.ndarray]:
    """Rows and columns of the kept pixels on a regular grid with about max_points samples (deterministic)."""
    v, u = np.nonzero(keep)
    n = len(v)
    if n > max_points:
        stride = int(np.ceil(np.sqrt(n / max_points)))
        sel = ((v % stride) == 0) & ((u % stride) == 0)
        if sel.sum() < max_points // 4:  # odd shapes (thin diagonal objects) can miss the grid: fall back to every k-th
            sel = np.zeros(n, bool)
            sel[:: int(np.ceil(n / max_points))] = True
        v, u = v[sel], u[sel]
    return v, u


def remove_statistical_outliers(points: np.ndarray, *, k: int, std_ratio: float, min_distance_m: float = 0.0) -> np.ndarray:
    """(N,) bool keep-mask: mean distance to the k nearest neighbours within max(mean + std_ratio * std, floor).

    The floor (min_distance_m) keeps sparse but real structure (a lamp pole is a line of points, whose
    neighbour distances are larger than a patch's) unless it is really far from everything else.
    """
    n = len(points)
    if k <= 0 or n <= k + 1:
        return np.ones(n, bool)
    dist, _ = cKDTree(points).query(points, k=k + 1)
    mean_d = dist[:, 1:].mean(axis=1)
    mu, sd = mean_d.mean(), mean_d.std()
    return mean_d <= max(mu + std_ratio * sd, min_distance_m) + 1e-9


def keep_main_components(points: np.ndarray, cell_m: float, min_share: float, max_cells: int = 8_000_000) -> np.ndarray:
    """(N,) bool keep-mask: points in voxel components (26-connected, one-cell gaps bridged) with >= min_share of
    the largest component's points."""
    n = len(points)
    if n == 0 or min_share <= 0:
        return np.ones(n, bool)
    ijk = cell_coords(points, cell_m)
    lo = ijk.min(axis=0)
    shape = ijk.max(axis=0) - lo + 1
    if np.prod(shape.astype(np.float64) + 2) > max_cells:
        return np.ones(n, bool)
    rel = ijk - lo
    grid = np.zeros(tuple(shape + 2), bool)
    rel = rel + 1
    grid[rel[:, 0], rel[:, 1], rel[:, 2]] = True
    # Dilating by one cell bridges one-cell gaps: thin structures whose depth has holes (lamp poles, legs)
    # stay one component; background the mask bled onto is usually much farther away.
    grid = ndimage.binary_dilation(grid, structure=np.ones((3, 3, 3), bool))
    labels, count = ndimage.label(grid, structure=np.ones((3, 3, 3), bool))
    if count <= 1:
        return np.ones(n, bool)
    lab = labels[rel[:, 0], rel[:, 1], rel[:, 2]]
    sizes = np.bincount(lab, minlength=count + 1)
    sizes[0] = 0
    good = sizes >= min_share * sizes.max()
    return good[lab]


def backproject_pixels(v: np.ndarray, u: np.ndarray, depth_m: np.ndarray, intrinsics, world_from_camera: np.ndarray) -> np.ndarray:
    """Pixels (rows v, cols u) with depth -> (n, 3) float64 world points (pixel centres at integers)."""
    z = depth_m[v, u].astype(np.float64)
    x = (u - intrinsics.cx) * z / intrinsics.fx
    y = (v - intrinsics.cy) * z / intrinsics.fy
    cam = np.stack([x, y, z], axis=1)
    return cam @ world_from_camera[:3, :3].T + world_from_camera[:3, 3]


def robust_box(points: np.ndarray, percentile: float) -> tuple[np.ndarray, np.ndarray]:
    """Axis-aligned [p, 100 - p] percentile box of (n, 3) points."""
    if percentile <= 0:
        return points.min(axis=0), points.max(axis=0)
    lo, hi = np.percentile(points, [percentile, 100.0 - percentile], axis=0)
    return lo, hi


def top_cut_share(mask: np.ndarray, depth_m: np.ndarray, *, edge_rel: float, edge_abs_m: float) -> float:
    """Share of a detection's upper outline (the mask pixels with valid depth whose pixel above is not one) where
    the object does not end but the view of it does: the image's top row, no depth above (a dark or glossy door,
    out of range), or a nearer surface above (an occluder). Where the pixel above holds valid depth at least as far
    (the wall behind a wardrobe's top) the object ends. Image rows stand for up: cameras on robots and people are
    held about level. 0.0 for an empty mask."""
    d = depth_m
    valid = np.asarray(mask, bool) & (d > 0)
    above_valid = np.zeros_like(valid)
    above_valid[1:] = valid[:-1]
    top = valid & ~above_valid
    n = int(top.sum())
    if n == 0:
        return 0.0
    v, u = np.nonzero(top)
    at_border = v == 0
    va = np.maximum(v - 1, 0)
    da = d[va, u]
    z = d[v, u]
    nearer = da < z - (edge_abs_m + edge_rel * z)
    cut = at_border | (~at_border & ((da <= 0) | nearer))
    return float(cut.mean())
