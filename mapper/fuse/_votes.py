"""Per-Gaussian object votes from compact per-keyframe label images.

Memory: a keyframe keeps one (h, w) uint16 label image (object-candidate ids, 0 = none) and one (h, w) float16
depth image at the vote resolution (width <= FuseConfig.vote_max_width_px, integer stride s), i.e. 4 bytes per
low-resolution pixel: 240 x 180 -> 173 KB per keyframe, 26 MB for 150 keyframes. Full-resolution masks are never
kept. Votes are sparse (Gaussian, object) pairs reduced with np.unique every few million pairs, so vote memory is
O(N x objects-per-Gaussian), not O(N x objects).

A low-resolution pixel (u', v') covers the full-resolution pixels [u' s - 0.5, (u' + 1) s - 0.5) (centres at
integers), and stores the label and depth sampled at full-resolution pixel (u' s + s // 2, v' s + s // 2).
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

NEAR_M = 0.01
IGNORE = 0xFFFF   # label-image value of uncertain pixels (mask borders, depth edges): no vote either way
_REDUCE_EVERY = 2_000_000


@dataclass(frozen=True)
class VoteImage:
    """Compact per-keyframe record used for voting (see the module docstring for the memory cost)."""

    keyframe_id: int
    camera_from_world: np.ndarray   # (4, 4) float64
    labels: np.ndarray              # (h, w) uint16 candidate ids
    depth_m: np.ndarray             # (h, w) float16 metres, 0 = invalid
    stride: int

    @property
    def nbytes(self) -> int:
        return self.labels.nbytes + self.depth_m.nbytes


def vote_stride(width: int, max_width_px: int) -> int:
    return max(1, int(np.ceil(width / max_width_px)))


def downsample(img: np.ndarray, stride: int) -> np.ndarray:
    """Nearest sample at the centre-ish pixel of each stride x stride block (no blending: labels stay labels)."""
    if stride == 1:
        return img.copy()
    o = stride // 2
    h, w = img.shape[:2]
    hl, wl = (h - o + stride - 1) // stride, (w - o + stride - 1) // stride
    return np.ascontiguousarray(img[o::stride, o::stride][:hl, :wl])


def as_columns(means_world: np.ndarray) -> np.ndarray:
    """(N, 3) -> contiguous (3, N) float64: per-axis rows make the per-keyframe transform three fused mul-adds
    (numpy's (N, 3) @ (3, 3) matmul is ~30x slower than this for large N)."""
    return np.ascontiguousarray(np.asarray(means_world, dtype=np.float64).T)


def project_keyframe(means_world: np.ndarray, vi: VoteImage, intrinsics, tol_abs_m: float, tol_rel: float,
                     visibility: np.ndarray | None = None, *, columns: np.ndarray | None = None
                     ) -> tuple[np.ndarray, np.ndarray]:
    """Gaussians visible in one keyframe and the candidate label they land on.

    means_world: (N, 3) (or pass columns=as_columns(means_world), reused across keyframes).
    Returns (indices (n,) int64 of visible Gaussians, labels (n,) int64 candidate ids, 0 = none).
    Visible: inside the image, z > NEAR_M, valid depth at the pixel and |z - depth| < max(tol_abs, tol_rel * depth)
    (when `visibility` ((N,) bool from the renderer) is given it replaces the depth test), and the pixel is not IGNORE.
    """
    c = as_columns(means_world) if columns is None else columns
    r = vi.camera_from_world[:3, :3]
    t = vi.camera_from_world[:3, 3]
    x0, x1, x2 = c[0], c[1], c[2]
    z = r[2, 0] * x0 + r[2, 1] * x1 + r[2, 2] * x2 + t[2]
    idx = np.nonzero(z > NEAR_M)[0]
    if len(idx) < len(z):
        z, x0, x1, x2 = z[idx], x0[idx], x1[idx], x2[idx]
    x = r[0, 0] * x0 + r[0, 1] * x1 + r[0, 2] * x2 + t[0]
    y = r[1, 0] * x0 + r[1, 1] * x1 + r[1, 2] * x2 + t[1]
    s = vi.stride
    h, w = vi.labels.shape
    ul = np.floor((intrinsics.fx * x / z + intrinsics.cx + 0.5) / s)
    vl = np.floor((intrinsics.fy * y / z + intrinsics.cy + 0.5) / s)
    inside = np.nonzero((ul >= 0) & (ul < w) & (vl >= 0) & (vl < h))[0]
    idx, z = idx[inside], z[inside]
    flat = vl[inside].astype(np.int64) * w + ul[inside].astype(np.int64)
    if visibility is not None:
        ok = visibility[idx]
    else:
        d = vi.depth_m.reshape(-1)[flat].astype(np.float64)
        ok = (d > 0) & (np.abs(z - d) < np.maximum(tol_abs_m, tol_rel * d))
    idx, flat = idx[ok], flat[ok]
    lab = vi.labels.reshape(-1)[flat]
    sure = lab != IGNORE
    return idx[sure], lab[sure].astype(np.int64)


class VoteAccumulator:
    """Sparse (Gaussian, object) vote counts plus visible counts for N Gaussians and final objects 1..M."""

    def __init__(self, n: int, num_objects: int) -> None:
        self.n = n
        self.base = num_objects + 1
        self.visible = np.zeros(n, np.int32)
        self._keys = np.zeros(0, np.int64)
        self._counts = np.zeros(0, np.int64)
        self._pending: list[np.ndarray] = []
        self._pending_len = 0

    def add(self, idx: np.ndarray, object_ids: np.ndarray) -> None:
        """One keyframe: Gaussians `idx` (unique) were visible there, on final object ids (0 = background)."""
        self.visible[idx] += 1
        on = object_ids > 0
        if on.any():
            k = idx[on] * self.base + object_ids[on]
            self._pending.append(k)
            self._pending_len += len(k)
            if self._pending_len >= _REDUCE_EVERY:
                self._reduce()

    def _reduce(self) -> None:
        if not self._pending:
            return
        keys = np.concatenate([self._keys] + self._pending)
        weights = np.concatenate([self._counts, np.ones(self._pending_len, np.int64)])
        uk, inv = np.unique(keys, return_inverse=True)
        self._keys = uk
        self._counts = np.bincount(inv, weights=weights, minlength=len(uk)).astype(np.int64)
        self._pending, self._pending_len = [], 0

    def best(self) -> tuple[np.ndarray, np.ndarray]:
        """Per Gaussian the object with most votes (ties: the smaller id) and its votes; 0 / 0 when none."""
        self._reduce()
        best_obj = np.zeros(self.n, np.int32)
        best_votes = np.zeros(self.n, np.int32)
        if len(self._keys):
            g = self._keys // self.base
            o = self._keys % self.base
            order = np.lexsort((o, -self._counts, g))
            g, o, c = g[order], o[order], self._counts[order]
            first = np.ones(len(g), bool)
            first[1:] = g[1:] != g[:-1]
            best_obj[g[first]] = o[first]
            best_votes[g[first]] = c[first]
        return best_obj, best_votes


def decide(visible: np.ndarray, best_obj: np.ndarray, best_votes: np.ndarray, background_votes: np.ndarray,
           min_share: float, background_share: float) -> tuple[np.ndarray, np.ndarray]:
    """Vote decision: (ids (N,) int32 from votes, undecided (N,) bool for the surface fallback)."""
    vis = np.maximum(visible, 1)
    by_vote = (visible > 0) & (best_obj > 0) & (best_votes >= min_share * vis)
    confident_bg = (visible >= 2) & (background_votes >= background_share * vis)
    ids = np.where(by_vote, best_obj, 0).astype(np.int32)
    return ids, ~by_vote & ~confident_bg


def vote_reference(means_world: np.ndarray, images: list[VoteImage], candidate_to_object: np.ndarray, intrinsics,
                   tol_abs_m: float, tol_rel: float, min_share: float, background_share: float):
    """Slow twin of project_keyframe + VoteAccumulator + decide: explicit loops per Gaussian and keyframe.

    Returns (ids, undecided, visible, best_obj, best_votes) like the fast path.
    """
    n = len(means_world)
    ids = np.zeros(n, np.int32)
    undecided = np.zeros(n, bool)
    visible = np.zeros(n, np.int32)
    best_obj = np.zeros(n, np.int32)
    best_votes = np.zeros(n, np.int32)
    for gi in range(n):
        p = np.asarray(means_world[gi], dtype=np.float64)
        votes: dict[int, int] = {}
        nvis = 0
        bg = 0
        for vi in images:
            cam = vi.camera_from_world[:3, :3] @ p + vi.camera_from_world[:3, 3]
            x, y, z = cam
            if not z > NEAR_M:
                continue
            u = intrinsics.fx * x / z + intrinsics.cx
            v = intrinsics.fy * y / z + intrinsics.cy
            ul = int(np.floor((u + 0.5) / vi.stride))
            vl = int(np.floor((v + 0.5) / vi.stride))
            h, w = vi.labels.shape
            if not (0 <= ul < w and 0 <= vl < h):
                continue
            d = float(vi.depth_m[vl, ul])
            if not (d > 0 and abs(z - d) < max(tol_abs_m, tol_rel * d)):
                continue
            if int(vi.labels[vl, ul]) == IGNORE:
                continue
            nvis += 1
            obj = int(candidate_to_object[int(vi.labels[vl, ul])])
            if obj > 0:
                votes[obj] = votes.get(obj, 0) + 1
            else:
                bg += 1
        visible[gi] = nvis
        if votes:
            o, c = min(votes.items(), key=lambda kv: (-kv[1], kv[0]))
            best_obj[gi], best_votes[gi] = o, c
        if nvis > 0 and best_obj[gi] > 0 and best_votes[gi] >= min_share * nvis:
            ids[gi] = best_obj[gi]
        elif not (nvis >= 2 and bg >= background_share * nvis):
            undecided[gi] = True
    return ids, undecided, visible, best_obj, best_votes
