"""A box-prompted segmenter without weights: the depth-connected surface an object box is centred on.

Definition (`depth_box_mask`; `depth_box_mask_reference` is the same thing one pixel at a time):

1. The box's pixels (centres inside it, `box_mask`) with a valid depth (finite, > 0) are the candidates.
2. The dominant surface: candidate depths are binned on a log scale (bins `seed_bin_rel` wide, i.e. relative
   depth); the surface is the nearest bin holding at least `seed_min_share` of the candidates (the fullest bin when
   none does), and d0 the median depth in it. A box is drawn around its object, but a table's or a chair's box
   mostly shows what is behind it; the object is the nearest surface that fills a good share of the box, while a
   floor, seen at every depth, spreads thinly over many bins.
3. Nodes: candidates with |d - d0| <= band_m + band_rel * d0 (an object's depth extent is bounded; the far wall is
   not part of it). Seeds: nodes with |d - d0| <= gap(d0).
4. Two 4-neighbouring nodes are joined when |d_p - d_q| <= gap(min(d_p, d_q)), gap(d) = gap_m + gap_rel * d (depth
   noise grows with depth), and, with colour_gap > 0, when their colours differ by at most colour_gap (mean absolute
   difference over R, G, B, 0..255): a chair leg meets the floor without a depth step, but usually with a colour one.
5. The mask: the connected component holding the most seeds, and every other component holding at least
   KEEP_SHARE (a quarter) as many (an object cut in two by a hole in the depth keeps both halves; a stray patch at
   the same depth does not join).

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
    """Depths in metres; colour_gap in 0..255 units (0 = depth only)."""

    gap_m: float = 0.02
    gap_rel: float = 0.02
    band_m: float = 0.3
    band_rel: float = 0.5
    seed_min_share: float = 0.1
    seed_bin_rel: float = 0.05
    colour_gap: float = 0.0


def _crop_bounds(box_xyxy: np.ndarray, height: int, width: int) -> tuple[int, int, int, int]:
    """Rows v0..v1-1, columns u0..u1-1 whose centres lie inside the box (box_mask's rule), clipped to the image."""
    x0, y0, x1, y1 = (float(c) for c in box_xyxy)
    u0 = max(int(np.ceil(x0)), 0)
    v0 = max(int(np.ceil(y0)), 0)
    u1 = min(int(np.floor(x1)) + 1, width)
    v1 = min(int(np.floor(y1)) + 1, height)
    return v0, max(v1, v0), u0, max(u1, u0)


def dominant_depth(depths: np.ndarray, bin_rel: float, min_share: float = 0.0) -> float | None:
    """depths: (K,) valid metres -> d0, the median of the nearest log-depth bin holding >= min_share of them (the
    fullest bin, ties nearer, when none does); None when K = 0."""
    depths = np.asarray(depths, np.float64)
    if depths.size == 0:
        return None
    step = np.log1p(bin_rel)
    bins = np.floor(np.log(depths) / step).astype(np.int64)
    uniq, counts = np.unique(bins, return_counts=True)          # sorted: nearest bin first
    big = np.flatnonzero(counts >= min_share * depths.size) if min_share > 0 else np.zeros(0, np.int64)
    best = uniq[big[0]] if big.size else uniq[np.flatnonzero(counts == counts.max())[0]]
    return float(np.median(depths[bins == best]))


def _setup(depth_m: np.ndarray, box_xyxy: np.ndarray, opts: BoxSegOptions):
    """(crop bounds, crop depth, node mask, seed mask, d0) or None when the box has no valid depth."""
    height, width = depth_m.shape
    v0, v1, u0, u1 = _crop_bounds(box_xyxy, height, width)
    d = np.asarray(depth_m[v0:v1, u0:u1], np.float64)
    valid = np.isfinite(d) & (d > 0)
    if not valid.any():
        return None
    d0 = dominant_depth(d[valid], opts.seed_bin_rel, opts.seed_min_share)
    dd = np.where(valid, d, 0.0)
    nodes = valid & (np.abs(dd - d0) <= opts.band_m + opts.band_rel * d0)
    seeds = nodes & (np.abs(dd - d0) <= opts.gap_m + opts.gap_rel * d0)
    return (v0, v1, u0, u1), dd, nodes, seeds, d0


def _kept(labels: np.ndarray, seeds: np.ndarray, count: int) -> np.ndarray:
    """(count,) bool: the components (labels 0..count-1) kept by rule 5."""
    per = np.bincount(labels[seeds], minlength=count)
    return (per > 0) & (per >= KEEP_SHARE * per.max())


def _joined(dp, dq, cp, cq, opts: BoxSegOptions):
    ok = np.abs(dp - dq) <= opts.gap_m + opts.gap_rel * np.minimum(dp, dq)
    if opts.colour_gap > 0:
        ok &= np.abs(cp - cq).mean(axis=-1) <= opts.colour_gap
    return ok


def depth_box_mask(depth_m: np.ndarray, box_xyxy: np.ndarray, *, rgb: np.ndarray | None = None,
                   options: BoxSegOptions = BoxSegOptions()) -> np.ndarray:
    """depth_m: (H, W) float32 metres (0 / NaN = none); box_xyxy: (4,) px, pixel-centre convention; rgb: (H, W, 3)
    uint8, needed when options.colour_gap > 0 -> (H, W) bool mask (module doc)."""
    from scipy.sparse import coo_matrix
    from scipy.sparse.csgraph import connected_components

    depth_m = np.asarray(depth_m)
    height, width = depth_m.shape
    out = np.zeros((height, width), bool)
    setup = _setup(depth_m, box_xyxy, options)
    if setup is None:
        return box_mask(box_xyxy, height, width)
    (v0, v1, u0, u1), d, nodes, seeds, _ = setup
    if not seeds.any():
        return out
    h, w = d.shape
    col = (np.asarray(rgb[v0:v1, u0:u1], np.float32) if options.colour_gap > 0 and rgb is not None
           else np.zeros((h, w, 1), np.float32))
    idx = np.arange(h * w).reshape(h, w)
    rows, cols = [], []
    # right neighbours, then down neighbours
    for sl_p, sl_q in (((slice(None), slice(0, w - 1)), (slice(None), slice(1, w))),
                       ((slice(0, h - 1), slice(None)), (slice(1, h), slice(None)))):
        both = nodes[sl_p] & nodes[sl_q]
        ok = both & _joined(d[sl_p], d[sl_q], col[sl_p], col[sl_q], options)
        rows.append(idx[sl_p][ok])
        cols.append(idx[sl_q][ok])
    r = np.concatenate(rows)
    c = np.concatenate(cols)
    graph = coo_matrix((np.ones(r.size, np.int8), (r, c)), shape=(h * w, h * w))
    count, comp = connected_components(graph, directed=False)
    comp = comp.reshape(h, w)
    out[v0:v1, u0:u1] = _kept(comp, seeds, count)[comp] & nodes
    return out


def depth_box_mask_reference(depth_m: np.ndarray, box_xyxy: np.ndarray, *, rgb: np.ndarray | None = None,
                             options: BoxSegOptions = BoxSegOptions()) -> np.ndarray:
    """The module doc's definition by breadth-first search from every seed, one neighbour pair at a time."""
    depth_m = np.asarray(depth_m)
    height, width = depth_m.shape
    out = np.zeros((height, width), bool)
    setup = _setup(depth_m, box_xyxy, options)
    if setup is None:
        return box_mask(box_xyxy, height, width)
    (v0, v1, u0, u1), d, nodes, seeds, _ = setup
    h, w = d.shape
    use_colour = options.colour_gap > 0 and rgb is not None
    col = np.asarray(rgb[v0:v1, u0:u1], np.float64) if use_colour else None
    # Label the components one flood at a time, then apply rule 5.
    labels = np.full((h, w), -1, np.int64)
    count = 0
    for sv, su in zip(*np.nonzero(nodes)):
        if labels[sv, su] >= 0:
            continue
        labels[sv, su] = count
        queue = deque([(int(sv), int(su))])
        while queue:
            v, u = queue.popleft()
            for dv, du in ((0, 1), (0, -1), (1, 0), (-1, 0)):
                y, x = v + dv, u + du
                if not (0 <= y < h and 0 <= x < w) or labels[y, x] >= 0 or not nodes[y, x]:
                    continue
                a, b = float(d[v, u]), float(d[y, x])
                if abs(a - b) > options.gap_m + options.gap_rel * min(a, b):
                    continue
                if use_colour and float(np.abs(col[v, u] - col[y, x]).mean()) > options.colour_gap:
                    continue
                labels[y, x] = count
                queue.append((y, x))
        count += 1
    if not seeds.any():
        return out
    seed_counts = {}
    for v, u in zip(*np.nonzero(seeds)):
        seed_counts[labels[v, u]] = seed_counts.get(labels[v, u], 0) + 1
    most = max(seed_counts.values())
    keep = {c for c, n in seed_counts.items() if n >= KEEP_SHARE * most}
    for v, u in zip(*np.nonzero(nodes)):
        out[v0 + v, u0 + u] = labels[v, u] in keep
    return out
