"""A box-prompted segmenter without weights: the depth-connected surface in a box that stands in front of the rest.

Definition (`depth_box_mask`; `depth_box_mask_reference` is the same thing one pixel at a time):

1. Candidates: the box's pixels (centres inside it, `box_mask`) with a valid depth (finite, > 0).
2. Two 4-neighbouring candidates are joined when |d_p - d_q| <= gap(min(d_p, d_q)), gap(d) = gap_m + gap_rel * d
   (depth noise grows with depth), and, with colour_gap > 0, when their colours differ by at most colour_gap (mean
   absolute difference over R, G, B, 0..255): a chair leg meets the floor without a depth step, but usually with a
   colour one. The joined candidates fall into connected components.
3. Each component c is scored by how much it is in front: over the neighbour pairs that straddle a depth step
   (|d_p - d_q| > gap, p in c, q in another component), F_c counts those where c is the nearer side and B_c those
   where it is the farther one; score_c = A_c (F_c + 1) / (F_c + B_c + 2), A_c its pixel count. A detector box is
   drawn around an object, and what else it holds (the wall, the floor behind a chair's legs) is behind the object
   wherever the two meet at a step; an object larger in the box than its background still loses to nothing.
4. The mask: the best-scoring component and every other one that is in front at least as often as behind
   (F_c >= B_c) and scores at least KEEP_SHARE (a quarter) of the best (an object cut in two by a hole in the depth
   keeps both halves; a stray patch, or the floor seen between its legs, does not join).

Without any valid depth in the box the box itself is the mask (there is nothing to cut with).
"""
from __future__ import annotations

from collections import deque
from dataclasses import dataclass

import numpy as np

from ._types import box_mask

KEEP_SHARE = 0.25


@dataclass(frozen=True)
class BoxSegOptions:
    """Depth gaps in metres; colour_gap in 0..255 units (0 = depth only)."""

    gap_m: float = 0.02
    gap_rel: float = 0.02
    colour_gap: float = 0.0


def _crop_bounds(box_xyxy: np.ndarray, height: int, width: int) -> tuple[int, int, int, int]:
    """Rows v0..v1-1, columns u0..u1-1 whose centres lie inside the box (box_mask's rule), clipped to the image."""
    x0, y0, x1, y1 = (float(c) for c in box_xyxy)
    u0 = max(int(np.ceil(x0)), 0)
    v0 = max(int(np.ceil(y0)), 0)
    u1 = min(int(np.floor(x1)) + 1, width)
    v1 = min(int(np.floor(y1)) + 1, height)
    return v0, max(v1, v0), u0, max(u1, u0)


def _crop(depth_m: np.ndarray, rgb: np.ndarray | None, box_xyxy: np.ndarray, opts: BoxSegOptions):
    """(bounds, crop depth with 0 for invalid, valid mask, crop colour (h, w, 3) float or None)."""
    height, width = depth_m.shape
    v0, v1, u0, u1 = _crop_bounds(box_xyxy, height, width)
    d = np.asarray(depth_m[v0:v1, u0:u1], np.float64)
    valid = np.isfinite(d) & (d > 0)
    col = (np.asarray(rgb[v0:v1, u0:u1], np.float64) if opts.colour_gap > 0 and rgb is not None else None)
    return (v0, v1, u0, u1), np.where(valid, d, 0.0), valid, col


def _scores(area: np.ndarray, front: np.ndarray, behind: np.ndarray) -> np.ndarray:
    return area * (front + 1.0) / (front + behind + 2.0)


def depth_box_mask(depth_m: np.ndarray, box_xyxy: np.ndarray, *, rgb: np.ndarray | None = None,
                   options: BoxSegOptions = BoxSegOptions()) -> np.ndarray:
    """depth_m: (H, W) float32 metres (0 / NaN = none); box_xyxy: (4,) px, pixel-centre convention; rgb: (H, W, 3)
    uint8, used when options.colour_gap > 0 -> (H, W) bool mask (module doc)."""
    from scipy.sparse import coo_matrix
    from scipy.sparse.csgraph import connected_components

    depth_m = np.asarray(depth_m)
    height, width = depth_m.shape
    out = np.zeros((height, width), bool)
    (v0, v1, u0, u1), d, valid, col = _crop(depth_m, rgb, box_xyxy, options)
    if not valid.any():
        return box_mask(box_xyxy, height, width)
    h, w = d.shape
    idx = np.arange(h * w).reshape(h, w)
    pairs = []
    for sl_p, sl_q in (((slice(None), slice(0, w - 1)), (slice(None), slice(1, w))),
                       ((slice(0, h - 1), slice(None)), (slice(1, h), slice(None)))):
        both = valid[sl_p] & valid[sl_q]
        dp, dq = d[sl_p][both], d[sl_q][both]
        near = np.abs(dp - dq) <= options.gap_m + options.gap_rel * np.minimum(dp, dq)
        joined = near.copy()
        if col is not None:
            joined &= np.abs(col[sl_p][both] - col[sl_q][both]).mean(axis=-1) <= options.colour_gap
        pairs.append((idx[sl_p][both], idx[sl_q][both], dp, dq, near, joined))
    r = np.concatenate([p[0][p[5]] for p in pairs])
    c = np.concatenate([p[1][p[5]] for p in pairs])
    graph = coo_matrix((np.ones(r.size, np.int8), (r, c)), shape=(h * w, h * w))
    count, comp = connected_components(graph, directed=False)
    area = np.bincount(comp[valid.ravel()], minlength=count).astype(np.float64)
    front = np.zeros(count)
    behind = np.zeros(count)
    for ip, iq, dp, dq, near, _ in pairs:
        step = ~near
        cp, cq = comp[ip[step]], comp[iq[step]]
        other = cp != cq
        cp, cq, p_nearer = cp[other], cq[other], (dp[step] < dq[step])[other]
        front += np.bincount(cp[p_nearer], minlength=count) + np.bincount(cq[~p_nearer], minlength=count)
        behind += np.bincount(cp[~p_nearer], minlength=count) + np.bincount(cq[p_nearer], minlength=count)
    score = np.where(area > 0, _scores(area, front, behind), 0.0)
    best = int(np.argmax(score))
    keep = (score >= KEEP_SHARE * score[best]) & (front >= behind)
    keep[best] = True
    out[v0:v1, u0:u1] = keep[comp.reshape(h, w)] & valid
    return out


def depth_box_mask_reference(depth_m: np.ndarray, box_xyxy: np.ndarray, *, rgb: np.ndarray | None = None,
                             options: BoxSegOptions = BoxSegOptions()) -> np.ndarray:
    """The module doc's definition: components by breadth-first search, then every neighbour pair counted."""
    depth_m = np.asarray(depth_m)
    height, width = depth_m.shape
    out = np.zeros((height, width), bool)
    (v0, v1, u0, u1), d, valid, col = _crop(depth_m, rgb, box_xyxy, options)
    if not valid.any():
        return box_mask(box_xyxy, height, width)
    h, w = d.shape

    def near(a: float, b: float) -> bool:
        return abs(a - b) <= options.gap_m + options.gap_rel * min(a, b)

    def joined(p, q) -> bool:
        if not near(float(d[p]), float(d[q])):
            return False
        return col is None or float(np.abs(col[p] - col[q]).mean()) <= options.colour_gap

    labels = np.full((h, w), -1, np.int64)
    count = 0
    for sv, su in zip(*np.nonzero(valid)):
        if labels[sv, su] >= 0:
            continue
        labels[sv, su] = count
        queue = deque([(int(sv), int(su))])
        while queue:
            p = queue.popleft()
            for dv, du in ((0, 1), (0, -1), (1, 0), (-1, 0)):
                q = (p[0] + dv, p[1] + du)
                if 0 <= q[0] < h and 0 <= q[1] < w and labels[q] < 0 and valid[q] and joined(p, q):
                    labels[q] = count
                    queue.append(q)
        count += 1
    area = [0.0] * count
    front = [0.0] * count
    behind = [0.0] * count
    for v, u in zip(*np.nonzero(valid)):
        area[labels[v, u]] += 1
        for q in ((v, u + 1), (v + 1, u)):
            if q[0] >= h or q[1] >= w or not valid[q] or near(float(d[v, u]), float(d[q])):
                continue
            a, b = labels[v, u], labels[q]
            if a == b:
                continue
            nearer, farther = (a, b) if d[v, u] < d[q] else (b, a)
            front[nearer] += 1
            behind[farther] += 1
    score = [area[k] * (front[k] + 1.0) / (front[k] + behind[k] + 2.0) for k in range(count)]
    best = max(range(count), key=lambda k: (score[k], -k))
    keep = {k for k in range(count) if k == best or (score[k] >= KEEP_SHARE * score[best] and front[k] >= behind[k])}
    for v, u in zip(*np.nonzero(valid)):
        out[v0 + v, u0 + u] = labels[v, u] in keep
    return out
