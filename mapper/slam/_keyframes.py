"""Keyframe store with bounded RAM: poses stay in memory, images spill to a temporary directory.

Mapping windows are chosen by overlap among the keyframes (poses + a depth sample suffice for that), then only the
chosen ones' images are loaded; at most `cache_in_memory` keyframes' images are held in RAM at a time.

Overlap is scored (projection of the sample into each keyframe) only for keyframes whose view cone can hold the
sample's bounding sphere (an exact test: the others score 0 either way), and of those at most `max_scored`, the
best by a coarse score on the first 64 sample points: without that cap the scoring grew with the log (1.1 s at 600 keyframes against 0.13 s at
60, loaded machine) and was what made a frame at 3000 frames dearer than one at 300.
"""
from __future__ import annotations

import functools
import shutil
import tempfile
from collections import OrderedDict
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
import torch


@dataclass(frozen=True)
class KeyframeData:
    """One keyframe: rgb (H, W, 3) uint8, depth_m (H, W) float32, world_from_camera (4, 4) float64."""

    slot: int                # position in the store (0, 1, ...)
    frame_index: int
    stamp_ns: int
    world_from_camera: np.ndarray
    rgb: np.ndarray
    depth_m: np.ndarray
    instances: np.ndarray | None = None   # (H, W) uint16 simulator ids, kept for segmentation at the end
    labels: dict = field(default_factory=dict)


COARSE_SAMPLES = 64    # points of the coarse score that picks which keyframes to score when too many may see the view


class KeyframeStore:
    def __init__(self, *, cache_in_memory: int = 16, max_scored: int = 60) -> None:
        self.cache_in_memory = max(1, int(cache_in_memory))
        self.max_scored = max(1, int(max_scored))
        self.poses: list[np.ndarray] = []       # world_from_camera of every keyframe
        self.frame_indices: list[int] = []
        self.stamps_ns: list[int] = []
        self._cache: OrderedDict[int, KeyframeData] = OrderedDict()
        self._dir: Path | None = None
        self._spilled: set[int] = set()
        self._labels: dict[int, dict] = {}

    def __len__(self) -> int:
        return len(self.poses)

    def add(self, *, frame_index: int, stamp_ns: int, world_from_camera: np.ndarray, rgb: np.ndarray,
            depth_m: np.ndarray, instances: np.ndarray | None = None, labels=None) -> KeyframeData:
        kf = KeyframeData(len(self.poses), int(frame_index), int(stamp_ns),
                          np.asarray(world_from_camera, np.float64).copy(), np.ascontiguousarray(rgb),
                          np.ascontiguousarray(depth_m, dtype=np.float32),
                          None if instances is None else np.ascontiguousarray(instances), dict(labels or {}))
        self.poses.append(kf.world_from_camera)
        self.frame_indices.append(kf.frame_index)
        self.stamps_ns.append(kf.stamp_ns)
        self._put(kf)
        return kf

    def _put(self, kf: KeyframeData) -> None:
        self._cache[kf.slot] = kf
        self._cache.move_to_end(kf.slot)
        while len(self._cache) > self.cache_in_memory:
            slot, old = self._cache.popitem(last=False)
            if slot not in self._spilled:
                if self._dir is None:
                    self._dir = Path(tempfile.mkdtemp(prefix="goslam-keyframes-"))
                extra = {} if old.instances is None else {"instances": old.instances}
                np.savez(self._dir / f"{slot:06d}.npz", rgb=old.rgb, depth_m=old.depth_m, **extra)
                self._labels[slot] = old.labels
                self._spilled.add(slot)

    def get(self, slot: int) -> KeyframeData:
        if slot in self._cache:
            self._cache.move_to_end(slot)
            return self._cache[slot]
        with np.load(self._dir / f"{slot:06d}.npz") as z:
            kf = KeyframeData(slot, self.frame_indices[slot], self.stamps_ns[slot], self.poses[slot],
                              z["rgb"], z["depth_m"], z["instances"] if "instances" in z.files else None,
                              self._labels.get(slot, {}))
        self._put(kf)
        return kf

    def __iter__(self):
        for slot in range(len(self)):
            yield self.get(slot)

    def close(self) -> None:
        if self._dir is not None:
            shutil.rmtree(self._dir, ignore_errors=True)
            self._dir = None
        self._cache.clear()

    def __del__(self):  # the temp dir must not outlive the build
        try:
            self.close()
        except Exception:
            pass

    def best_overlap(self, depth_m: torch.Tensor, world_from_camera: np.ndarray, intrinsics, *, k: int,
                     samples: int, exclude: set[int] = frozenset(), seed: int = 0) -> list[int]:
        """Slots of the k keyframes that see most of the current view (SplaTAM's overlap selection).

        Highest `overlap_scores` first; keyframes with no overlap are never chosen.
        """
        if k <= 0 or len(self) == 0:
            return []
        score = self.overlap_scores(depth_m, world_from_camera, intrinsics, samples=samples, seed=seed)
        order = np.argsort(-score, kind="stable")
        return [int(s) for s in order if score[s] > 0 and int(s) not in exclude][:k]

    def overlap_scores(self, depth_m: torch.Tensor | np.ndarray, world_from_camera: np.ndarray, intrinsics, *,
                       samples: int, seed: int = 0) -> np.ndarray:
        """(K,) float64: the fraction of the current view each keyframe sees.

        Back-projects `samples` valid pixels of the current depth (H, W) with its pose into the world, projects them
        into the keyframe cameras and scores the fraction landing inside that image in front of it (occlusion is
        ignored). Deterministic (seeded pixel sample). Scored: the keyframes passing the view-cone test, at most
        `max_scored` of them (best coarse scores); the rest score 0. `overlap_scores_reference` scores all.
        """
        if len(self) == 0:
            return np.zeros(0)
        pw = _sample_world(depth_m, world_from_camera, intrinsics, samples, seed)
        out = np.zeros(len(self))
        if pw is None:
            return out
        poses = np.stack(self.poses)                                   # (K, 4, 4) world_from_camera
        centre = pw.mean(0)
        radius = float(np.sqrt(((pw - centre) ** 2).sum(1).max()))
        to_centre = centre - poses[:, :3, 3]
        dist = np.linalg.norm(to_centre, axis=1)
        half_fov = _half_fov_rad(intrinsics.width, intrinsics.height, intrinsics.fx, intrinsics.fy, intrinsics.cx,
                                 intrinsics.cy)
        with np.errstate(divide="ignore", invalid="ignore"):
            off_axis = np.arccos(np.clip(np.einsum("ki,ki->k", poses[:, :3, 2], to_centre) / dist, -1.0, 1.0))
            sphere = np.arcsin(np.clip(radius / dist, 0.0, 1.0))
        may_see = (dist <= radius) | (off_axis - sphere <= half_fov + 1e-9)
        idx = np.nonzero(may_see)[0]
        if len(idx) > self.max_scored:    # rank by a coarse score on the first COARSE_SAMPLES points
            coarse = _scores(poses[idx], pw[:COARSE_SAMPLES], intrinsics)
            idx = np.sort(idx[np.argsort(-coarse, kind="stable")[:self.max_scored]])
        if len(idx):
            out[idx] = _scores(poses[idx], pw, intrinsics)
        return out

    def overlap_scores_reference(self, depth_m, world_from_camera: np.ndarray, intrinsics, *, samples: int,
                                 seed: int = 0) -> np.ndarray:
        """`overlap_scores` over every keyframe (no cone test, no cap): the twin it is tested against."""
        if len(self) == 0:
            return np.zeros(0)
        pw = _sample_world(depth_m, world_from_camera, intrinsics, samples, seed)
        return np.zeros(len(self)) if pw is None else _scores(np.stack(self.poses), pw, intrinsics)


@functools.lru_cache(maxsize=16)
def _half_fov_rad(width: int, height: int, fx: float, fy: float, cx: float, cy: float) -> float:
    """Half the field of view (rad) of a camera, to its farthest image corner: one per intrinsics (a SLAM run
    has one), so it is cached rather than recomputed per `overlap_scores` call."""
    corners = [((u - cx) / fx, (v - cy) / fy) for u in (-0.5, width - 0.5) for v in (-0.5, height - 0.5)]
    return max(np.arctan(np.hypot(x, y)) for x, y in corners)


def _sample_world(depth_m, world_from_camera: np.ndarray, intrinsics, samples: int, seed: int) -> np.ndarray | None:
    """(n, 3) world points of `samples` seeded valid pixels of depth (H, W), or None when it has none."""
    d = depth_m.detach().cpu().numpy() if isinstance(depth_m, torch.Tensor) else np.asarray(depth_m)
    v, u = np.nonzero(d > 0)
    if len(v) == 0:
        return None
    rng = np.random.default_rng(seed)
    pick = rng.choice(len(v), size=min(samples, len(v)), replace=False)
    v, u = v[pick], u[pick]
    z = d[v, u].astype(np.float64)
    pts = np.stack([(u - intrinsics.cx) * z / intrinsics.fx, (v - intrinsics.cy) * z / intrinsics.fy, z], 1)
    return pts @ world_from_camera[:3, :3].T + world_from_camera[:3, 3]


def _scores(poses: np.ndarray, pw: np.ndarray, intrinsics) -> np.ndarray:
    """(K,) fraction of world points pw (n, 3) inside each camera world_from_camera (K, 4, 4), in front of it."""
    r_cw = poses[:, :3, :3].transpose(0, 2, 1)
    t_cw = -np.einsum("kij,kj->ki", r_cw, poses[:, :3, 3])
    pc = np.einsum("kij,nj->kni", r_cw, pw) + t_cw[:, None, :]    # (K, n, 3)
    zc = pc[..., 2]
    with np.errstate(divide="ignore", invalid="ignore"):
        uc = intrinsics.fx * pc[..., 0] / zc + intrinsics.cx
        vc = intrinsics.fy * pc[..., 1] / zc + intrinsics.cy
    inside = (zc > 0) & (uc >= -0.5) & (uc < intrinsics.width - 0.5) & (vc >= -0.5) & (vc < intrinsics.height - 0.5)
    return inside.mean(1)
