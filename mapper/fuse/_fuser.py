"""ObjectFuser: per-keyframe detections -> 3D objects with stable ids, and an object id per Gaussian."""
from __future__ import annotations

import sys
from collections import Counter
from dataclasses import dataclass, field
from typing import Iterable, Mapping, Sequence

import numpy as np
from scipy import ndimage
from scipy.spatial import cKDTree

from mapstore import invert_pose

from . import _geometry as geo
from ._types import FuseConfig, FusedObject, FusedObservation, FuseInputError, FusionResult, SplatVotes
from ._votes import IGNORE, VoteAccumulator, VoteImage, as_columns, decide, downsample, project_keyframe, vote_stride

_MAX_CANDIDATES = IGNORE - 1  # candidate ids live in uint16 label images, IGNORE is reserved


@dataclass
class _Candidate:
    """An object hypothesis while keyframes arrive (internal; numbered 1.. in creation order)."""

    cid: int
    keys: np.ndarray          # surface cells (surface_voxel_m), sorted int64
    sums: np.ndarray          # (M, 3) float64 sum of points per cell
    counts: np.ndarray        # (M,) int64 points per cell
    label_weight: Counter = field(default_factory=Counter)
    instance_ids: Counter = field(default_factory=Counter)
    keyframes: set = field(default_factory=set)
    score_sum: float = 0.0
    detections: int = 0
    max_pixels: int = 0
    voxels: np.ndarray = None  # association voxels (voxel_m), sorted int64
    bbox_min: np.ndarray = None
    bbox_max: np.ndarray = None
    cut_top_z: float = -np.inf     # highest world z of a detection whose top the view cut (mapper.fuse._geometry)
    closed_top_z: float = -np.inf  # ... and of one whose top the view showed ending

    @property
    def label(self) -> str:
        # Highest total score; ties by name so the result does not depend on dict order.
        return min(self.label_weight.items(), key=lambda kv: (-kv[1], kv[0]))[0]

    @property
    def dominant_instance(self) -> int:
        if not self.instance_ids:
            return 0
        return min(self.instance_ids.items(), key=lambda kv: (-kv[1], kv[0]))[0]

    def centroids(self) -> np.ndarray:
        return self.sums / self.counts[:, None]


@dataclass
class _DetectionGeometry:
    index: int
    label: str
    score: float
    instance_id: int
    box_xyxy: np.ndarray
    pixel_count: int
    cells: tuple | None       # (keys, sums, counts) at surface_voxel_m, None when no usable points
    voxels: np.ndarray | None
    bbox_min: np.ndarray | None
    bbox_max: np.ndarray | None
    depth_range: tuple | None = None   # camera depth span of the cleaned points, metres
    top_cut: bool = False              # the view, not the object, ended its upper outline (top_cut_share)


def _check_intrinsics(intrinsics) -> None:
    for name in ("fx", "fy", "cx", "cy", "width", "height"):
        if not hasattr(intrinsics, name):
            raise FuseInputError("intrinsics", f"has no attribute {name!r} (expected mapstore.Intrinsics)")
    if not (intrinsics.fx > 0 and intrinsics.fy > 0 and intrinsics.width > 0 and intrinsics.height > 0):
        raise FuseInputError("intrinsics", f"fx, fy, width and height must be > 0, got {intrinsics}")


class ObjectFuser:
    """Fuses 2D detections of successive keyframes into 3D objects, then labels Gaussians with object ids.

    intrinsics: of the keyframe images handed to add_keyframe (depth and masks are (height, width)).
    embedder: optional TextEmbedder; labels whose embeddings have cosine >= config.label_similarity_min associate.
    Memory: per keyframe only a compact VoteImage (see mapper.fuse._votes) plus each object's surface cells.
    """

    def __init__(self, intrinsics, *, config: FuseConfig | None = None, embedder=None) -> None:
        _check_intrinsics(intrinsics)
        if config is None:
            config = FuseConfig()
        if not isinstance(config, FuseConfig):
            raise FuseInputError("config", f"must be a FuseConfig, got {type(config).__name__}")
        self.intrinsics = intrinsics
        self.config = config
        self.embedder = embedder
        self._candidates: list[_Candidate] = []          # index cid - 1
        self._observations: list[tuple[int, int, np.ndarray, int]] = []
        self._images: list[VoteImage] = []
        self._image_of: dict[int, VoteImage] = {}
        self._keyframe_ids: set[int] = set()
        self._embeddings: dict[str, np.ndarray] = {}
        self._stride = vote_stride(int(intrinsics.width), config.vote_max_width_px)
        self.stats = Counter()

    # ------------------------------------------------------------------ keyframes
    @property
    def num_keyframes(self) -> int:
        return len(self._images)

    @property
    def memory_bytes(self) -> int:
        """Bytes held for voting and object geometry (the dominant terms)."""
        imgs = sum(vi.nbytes for vi in self._images)
        cells = sum(c.keys.nbytes + c.sums.nbytes + c.counts.nbytes for c in self._candidates)
        return imgs + cells

    def add_keyframe(self, keyframe_id: int, detections: Sequence, depth_m: np.ndarray, world_from_camera: np.ndarray) -> list[int]:
        """Fuse one keyframe's detections.

        detections: Detection-like objects (label, score, box_xyxy (4,) px, mask (H, W) bool, optional instance_id).
        depth_m: (H, W) float32 metres, 0 = invalid. world_from_camera: (4, 4) camera pose.
        Returns the candidate id each detection was fused into (0 when it had no usable 3D points).
        """
        if isinstance(keyframe_id, bool) or not isinstance(keyframe_id, (int, np.integer)):
            raise FuseInputError("keyframe_id", f"must be an int, got {keyframe_id!r}")
        keyframe_id = int(keyframe_id)
        if keyframe_id in self._keyframe_ids:
            raise FuseInputError("keyframe_id", f"{keyframe_id} was already added")
        h, w = int(self.intrinsics.height), int(self.intrinsics.width)
        depth = np.asarray(depth_m)
        if depth.shape != (h, w):
            raise FuseInputError(f"keyframe {keyframe_id} depth_m", f"shape {depth.shape} != intrinsics (height, width) {(h, w)}")
        depth = np.nan_to_num(depth.astype(np.float32, copy=False), nan=0.0, posinf=0.0, neginf=0.0)
        pose = np.asarray(world_from_camera, dtype=np.float64)
        if pose.shape != (4, 4) or not np.all(np.isfinite(pose)):
            raise FuseInputError(f"keyframe {keyframe_id} world_from_camera", f"must be a finite (4, 4) matrix, got shape {pose.shape}")
        r = pose[:3, :3]
        if not np.allclose(r.T @ r, np.eye(3), atol=1e-4):
            raise FuseInputError(f"keyframe {keyframe_id} world_from_camera", "rotation block is not orthonormal")
        detections = list(detections)
        # Validates every detection before any state changes, so a bad keyframe leaves the fuser as it was.
        geoms = [self._detection_geometry(keyframe_id, i, d, depth, pose) for i, d in enumerate(detections)]
        assigned = self._associate(geoms, keyframe_id)

        self._images.append(self._vote_image(keyframe_id, pose, depth, detections, geoms, assigned))
        self._image_of[keyframe_id] = self._images[-1]
        self._keyframe_ids.add(keyframe_id)
        self.stats["keyframes"] += 1
        return assigned

    def _vote_image(self, keyframe_id, pose, depth, detections, geoms, assigned) -> VoteImage:
        """Compact label image: candidate ids on mask pixels whose depth fits the detection's 3D points.

        Mask pixels at another depth (the mask bled onto the background) vote background; the 1-pixel band around
        each mask (inside only where the mask is thick) and the far side of depth discontinuities are IGNORE
        (no vote either way), so silhouette errors cost little.
        Large masks are painted first so small objects lying on large ones stay visible.
        """
        cfg = self.config
        s = self._stride
        dl = downsample(depth, s)
        labels = np.zeros(dl.shape, np.uint16)
        ignore = geo.depth_jumps(dl, cfg.depth_edge_rel, cfg.depth_edge_abs_m, far_side_only=True)
        order = sorted(range(len(geoms)), key=lambda i: (-geoms[i].pixel_count, i))
        for i in order:
            ml = downsample(np.asarray(detections[i].mask, bool), s)
            if not ml.any():
                continue
            # Uncertain band: one pixel outside the mask, and the inner border of its thick parts (thin parts
            # are all border and would never vote otherwise).
            ignore |= (ndimage.binary_dilation(ml) & ~ml) | (ml & ~geo.erode_keep_thin(ml, 1))
            cid, g = assigned[i], geoms[i]
            if cid > 0:
                zlo, zhi = g.depth_range
                margin = max(cfg.depth_gate_m, cfg.depth_tolerance_rel * zhi)
                labels[ml & (dl >= zlo - margin) & (dl <= zhi + margin)] = cid
        labels[ignore] = IGNORE
        return VoteImage(keyframe_id, invert_pose(pose), labels, dl.astype(np.float16), s)

    def _detection_geometry(self, keyframe_id: int, index: int, det, depth: np.ndarray, pose: np.ndarray) -> _DetectionGeometry:
        cfg = self.config
        what = f"keyframe {keyframe_id} detection {index}"
        for name in ("label", "score", "box_xyxy", "mask"):
            if not hasattr(det, name):
                raise FuseInputError(what, f"has no attribute {name!r} (expected a mapper.segment.Detection)")
        label = det.label
        if not isinstance(label, str) or not label.strip():
            raise FuseInputError(what, f"label must be a non-empty string, got {label!r}")
        mask = np.asarray(det.mask)
        if mask.shape != depth.shape:
            raise FuseInputError(what, f"mask shape {mask.shape} != depth shape {depth.shape}")
        mask = mask.astype(bool, copy=False)
        box = np.asarray(det.box_xyxy, dtype=np.float32).reshape(-1)
        if box.shape != (4,):
            raise FuseInputError(what, f"box_xyxy must have 4 values, got {box.shape}")
        score = float(det.score)
        if not np.isfinite(score):
            raise FuseInputError(what, f"score must be finite, got {det.score!r}")
        inst = int(getattr(det, "instance_id", 0) or 0)
        pixels = int(mask.sum())
        g = _DetectionGeometry(index, label.strip(), score, inst, box, pixels, None, None, None, None)
        self.stats["detections"] += 1
        if pixels == 0:
            return g
        keep = geo.clean_mask_pixels(mask, depth, erosion_px=cfg.edge_erosion_px, edge_rel=cfg.depth_edge_rel,
                                     edge_abs_m=cfg.depth_edge_abs_m, min_depth_m=cfg.min_depth_m,
                                     max_depth_m=cfg.max_depth_m)
        v, u = geo.subsample_pixels(keep, cfg.max_points_per_detection)
        if len(v) < cfg.min_detection_points:
            self.stats["detections_without_geometry"] += 1
            return g
        pts = geo.backproject_pixels(v, u, depth, self.intrinsics, pose)
        z = depth[v, u].astype(np.float64)
        keep_pts = geo.remove_statistical_outliers(pts, k=cfg.outlier_neighbors, std_ratio=cfg.outlier_std_ratio,
                                                   min_distance_m=cfg.outlier_min_distance_m)
        pts, z = pts[keep_pts], z[keep_pts]
        keep_pts = geo.keep_main_components(pts, cfg.voxel_m, cfg.component_min_share)
        pts, z = pts[keep_pts], z[keep_pts]
        if len(pts) < cfg.min_detection_points:
            self.stats["detections_without_geometry"] += 1
            return g
        g.cells = geo.cell_reduce(pts, cfg.surface_voxel_m)
        g.voxels = geo.voxel_keys(pts, cfg.voxel_m)
        g.bbox_min, g.bbox_max = pts.min(axis=0), pts.max(axis=0)
        g.depth_range = (float(z.min()), float(z.max()))
        g.top_cut = geo.top_cut_share(mask, depth, edge_rel=cfg.depth_edge_rel,
                                      edge_abs_m=cfg.depth_edge_abs_m) >= cfg.top_cut_share
        return g

    # ------------------------------------------------------------------ association
    def _labels_compatible(self, a: str, b: str) -> bool:
        if a == b:
            return True
        if self.embedder is None:
            return False
        ea, eb = self._embed(a), self._embed(b)
        return float(ea @ eb) >= self.config.label_similarity_min

    def _embed(self, label: str) -> np.ndarray:
        e = self._embeddings.get(label)
        if e is None:
            e = np.asarray(self.embedder.embed([label]), dtype=np.float32).reshape(-1)
            e = e / max(float(np.linalg.norm(e)), 1e-12)
            self._embeddings[label] = e
        return e

    def _pair_score(self, g: _DetectionGeometry, c: _Candidate) -> float:
        cfg = self.config
        ov = geo.overlap_smaller(g.voxels, c.voxels)
        box = geo.box_overlap_smaller(g.bbox_min, g.bbox_max, c.bbox_min, c.bbox_max, cfg.voxel_m / 2)
        return max(ov, cfg.box_weight * box)

    def _associate(self, geoms: list[_DetectionGeometry], keyframe_id: int) -> list[int]:
        """Greedy one-to-one matching of this keyframe's detections to candidates, best score first."""
        cfg = self.config
        pairs = []
        live = self._candidates
        if live:
            # Vectorised AABB pre-filter: only candidates whose boxes come within a voxel are scored.
            cmin = np.stack([c.bbox_min for c in live]) - cfg.voxel_m
            cmax = np.stack([c.bbox_max for c in live]) + cfg.voxel_m
        for g in geoms:
            if g.cells is None or not live:
                continue
            near = np.nonzero(np.all(cmin <= g.bbox_max, axis=1) & np.all(g.bbox_min <= cmax, axis=1))[0]
            for j in near:
                c = live[j]
                if not self._labels_compatible(g.label, c.label):
                    continue
                s = self._pair_score(g, c)
                if s < cfg.assoc_min_score:
                    continue
                if g.instance_id and g.instance_id == c.dominant_instance:
                    s += cfg.instance_id_bonus
                pairs.append((-s, g.index, c.cid))
        pairs.sort()
        assigned = [0] * len(geoms)
        used = set()
        for _, di, cid in pairs:
            if assigned[di] or cid in used:
                continue
            assigned[di] = cid
            used.add(cid)
        for g in geoms:
            if g.cells is None:
                continue
            if assigned[g.index]:
                self._update(self._candidates[assigned[g.index] - 1], g, keyframe_id)
                self.stats["detections_associated"] += 1
            else:
                if len(self._candidates) >= _MAX_CANDIDATES:
                    raise FuseInputError("detections", f"more than {_MAX_CANDIDATES} object candidates; raise min score or stride")
                c = _Candidate(len(self._candidates) + 1, np.zeros(0, np.int64), np.zeros((0, 3)), np.zeros(0, np.int64))
                self._candidates.append(c)
                self._update(c, g, keyframe_id)
                assigned[g.index] = c.cid
                self.stats["candidates_created"] += 1
        return assigned

    def _update(self, c: _Candidate, g: _DetectionGeometry, keyframe_id: int) -> None:
        c.keys, c.sums, c.counts = geo.merge_cells([(c.keys, c.sums, c.counts), g.cells])
        c.label_weight[g.label] += max(g.score, 1e-3)
        if g.instance_id:
            c.instance_ids[g.instance_id] += 1
        c.score_sum += g.score
        c.detections += 1
        c.max_pixels = max(c.max_pixels, g.pixel_count)
        if g.top_cut:
            c.cut_top_z = max(c.cut_top_z, float(g.bbox_max[2]))
        else:
            c.closed_top_z = max(c.closed_top_z, float(g.bbox_max[2]))
        self._refresh(c)
        self._observations.append((keyframe_id, c.cid, g.box_xyxy, g.pixel_count))
        c.keyframes.add(keyframe_id)

    def _refresh(self, c: _Candidate) -> None:
        cfg = self.config
        cen = c.centroids()
        c.voxels = geo.voxel_keys(cen, cfg.voxel_m)
        # Robust extent: cells carry equal weight, the outermost 1% per side are ignored once there are enough.
        if len(cen) >= 50:
            c.bbox_min, c.bbox_max = geo.robust_box(cen, 1.0)
        else:
            c.bbox_min, c.bbox_max = cen.min(axis=0), cen.max(axis=0)

    # ------------------------------------------------------------------ finalize
    def _merge_duplicates(self) -> dict[int, "_Group"]:
        """Union same-label candidates that are one object; returns root cid -> merged group (root = smallest cid).

        Passes repeat until nothing merges (a merge grows a group, which can make it meet another). Pairs found
        distinct are cached by their member sets, so each pair is tested once per composition.
        """
        cfg = self.config
        groups = {c.cid: _Group.of(c) for c in self._candidates}
        margin = max(cfg.voxel_m, cfg.merge_gap_m, cfg.merge_unseen_gap_m if cfg.merge_adjacent_unseen else 0.0)
        distinct: set = set()
        changed = True
        while changed and len(groups) > 1:
            changed = False
            roots = sorted(groups)
            lo = np.stack([groups[r].bbox_min for r in roots]) - margin
            hi = np.stack([groups[r].bbox_max for r in roots]) + margin
            alive = np.ones(len(roots), bool)
            for i, a in enumerate(roots):
                if not alive[i]:
                    continue
                near = np.nonzero(alive & np.all(lo <= hi[i], axis=1) & np.all(lo[i] <= hi, axis=1))[0]
                for j in near[near > i]:
                    if not alive[j]:
                        continue
                    ga, gb = groups[a], groups[roots[j]]
                    key = (tuple(ga.members), tuple(gb.members))
                    if key in distinct:
                        continue
                    if self._same_object(ga, gb):
                        groups[a] = ga.merged(gb, cfg)
                        del groups[roots[j]]
                        alive[j] = False
                        changed = True
                        self.stats["merges"] += 1
                    else:
                        distinct.add(key)
        return groups

    def _same_object(self, ga: "_Group", gb: "_Group") -> bool:
        cfg = self.config
        if not self._labels_compatible(ga.label, gb.label):
            return False
        # Detected side by side in the same keyframes: two objects, however close (two chairs at a table).
        shared = len(ga.keyframes & gb.keyframes)
        if shared > cfg.merge_max_codetected_share * min(len(ga.keyframes), len(gb.keyframes)):
            return False
        if geo.overlap_smaller(ga.voxels, gb.voxels) >= cfg.merge_overlap:
            return True
        if geo.box_overlap_smaller(ga.bbox_min, ga.bbox_max, gb.bbox_min, gb.bbox_max, cfg.voxel_m / 2) >= cfg.merge_box_overlap:
            return True
        near = geo.boxes_touch(ga.bbox_min, ga.bbox_max, gb.bbox_min, gb.bbox_max, cfg.merge_gap_m)
        if cfg.merge_mask_support > 0 and near:
            # Parts seen in different keyframes (a desk's two ends): merge when the keyframes that detected one
            # part painted the other part's visible points with the same mask.
            if max(self._mask_support(ga, gb), self._mask_support(gb, ga)) >= cfg.merge_mask_support:
                return True
        if cfg.merge_adjacent_unseen:
            # Touching parts that no keyframe ever saw together: nothing says they are two objects.
            gap, _ = cKDTree(ga.centroids()).query(gb.centroids(), k=1, distance_upper_bound=cfg.merge_unseen_gap_m)
            if np.isfinite(gap).any() and not self._seen_together(ga, gb):
                return True
        return False

    def _seen_together(self, ga: "_Group", gb: "_Group", max_points: int = 500) -> bool:
        """Did some keyframe see (>= seen_min_point_share of the fused points visible) both groups at once?"""
        cfg = self.config

        def thin(p):
            return p[:: int(np.ceil(len(p) / max_points))] if len(p) > max_points else p

        pa, pb = thin(ga.centroids()), thin(gb.centroids())
        for vi in self._images:
            ia, _ = project_keyframe(pa, vi, self.intrinsics, cfg.depth_tolerance_abs_m, cfg.depth_tolerance_rel)
            if len(ia) < cfg.seen_min_point_share * len(pa):
                continue
            ib, _ = project_keyframe(pb, vi, self.intrinsics, cfg.depth_tolerance_abs_m, cfg.depth_tolerance_rel)
            if len(ib) >= cfg.seen_min_point_share * len(pb):
                return True
        return False

    def _detection_rate(self, gr: "_Group", max_points: int = 500) -> float:
        """Keyframes that detected the object / keyframes that saw its place (>= seen_min_point_share of its
        fused points visible and depth-consistent). A one-off seen again without a detection is spurious; one
        that no other keyframe saw (the camera passed by once) is not."""
        cfg = self.config
        pts = gr.centroids()
        if len(pts) > max_points:
            pts = pts[:: int(np.ceil(len(pts) / max_points))]
        seen = 0
        for vi in self._images:
            if vi.keyframe_id in gr.keyframes:
                continue
            idx, _ = project_keyframe(pts, vi, self.intrinsics, cfg.depth_tolerance_abs_m, cfg.depth_tolerance_rel)
            seen += len(idx) >= cfg.seen_min_point_share * len(pts)
        detected = len(gr.keyframes)
        return detected / (detected + seen)

    def _mask_support(self, ga: "_Group", gb: "_Group", max_points: int = 1500, min_visible: int = 30) -> float:
        """Share of gb's fused points, visible in the keyframes that detected ga, that land on ga's mask there."""
        cfg = self.config
        pts = gb.centroids()
        if len(pts) > max_points:
            pts = pts[:: int(np.ceil(len(pts) / max_points))]
        members = np.asarray(ga.members, np.int64)
        on = seen = 0
        for kf in sorted(ga.keyframes):
            vi = self._image_of[kf]
            _, labs = project_keyframe(pts, vi, self.intrinsics, cfg.depth_tolerance_abs_m, cfg.depth_tolerance_rel)
            seen += len(labs)
            on += int(np.isin(labs, members).sum())
        return on / seen if seen >= min_visible else 0.0

    def finalize(self, splat_means: np.ndarray, *, splat_keyframe_visibility=None, progress: bool = False) -> FusionResult:
        """Close fusion: merge duplicates, prune, vote Gaussian ids and compute boxes.

        splat_means: (N, 3) float32 metres, world. splat_keyframe_visibility: optional renderer visibility, either a
        mapping keyframe_id -> (N,) bool or a (K, N) bool array in add order; where given it replaces the depth test.
        """
        cfg = self.config
        means = np.asarray(splat_means)
        if means.ndim != 2 or means.shape[1] != 3:
            raise FuseInputError("splat_means", f"must be (N, 3), got shape {means.shape}")
        if not np.all(np.isfinite(means)):
            raise FuseInputError("splat_means", "holds non-finite values")
        means = means.astype(np.float64)
        n = len(means)
        vis_lookup = self._visibility_lookup(splat_keyframe_visibility, n)

        for key in ("merges", "dropped_tiny", "dropped_one_off", "splats_votes_withdrawn"):
            self.stats[key] = 0   # finalize may run more than once (e.g. with other Gaussians); count this run
        groups = self._merge_duplicates()
        image_px = int(self.intrinsics.width) * int(self.intrinsics.height)
        kept = []
        for root in sorted(groups):
            gr = groups[root]
            cells = len(gr.keys)
            if cells < cfg.min_object_cells:
                self.stats["dropped_tiny"] += 1
                continue
            large = (gr.max_pixels >= cfg.one_off_min_image_fraction * image_px) or cells >= cfg.one_off_min_cells
            if len(gr.keyframes) < cfg.min_keyframes and not large and \
                    self._detection_rate(gr) < cfg.one_off_min_detection_rate:
                self.stats["dropped_one_off"] += 1
                continue
            kept.append(gr)
        cand_to_obj = np.zeros(len(self._candidates) + 1, np.int64)
        for oid, gr in enumerate(kept, start=1):
            cand_to_obj[gr.members] = oid
        m = len(kept)

        # Votes, one keyframe at a time (memory: O(N) arrays plus sparse pairs).
        acc = VoteAccumulator(n, m)
        background = np.zeros(n, np.int32)
        images = self._images
        it = images
        if progress and sys.stderr.isatty():
            from tqdm import tqdm

            it = tqdm(images, desc="fuse: voting", unit="kf", leave=False)
        columns = as_columns(means)
        for k, vi in enumerate(it):
            vis = vis_lookup(k, vi.keyframe_id)
            idx, cands = project_keyframe(means, vi, self.intrinsics, cfg.depth_tolerance_abs_m, cfg.depth_tolerance_rel,
                                          vis, columns=columns)
            obj = cand_to_obj[cands]
            acc.add(idx, obj)
            background[idx[obj == 0]] += 1
        best_obj, best_votes = acc.best()
        ids, undecided = decide(acc.visible, best_obj, best_votes, background, cfg.min_vote_share, cfg.background_share)
        source = np.where(ids > 0, 1, 0).astype(np.uint8)

        # Stray votes: a voted id far from every fused surface point of its object is withdrawn.
        if cfg.max_vote_distance_m > 0 and m:
            for oid, gr in enumerate(kept, start=1):
                members = np.nonzero(ids == oid)[0]
                if not len(members):
                    continue
                dist, _ = cKDTree(gr.centroids()).query(means[members], k=1, distance_upper_bound=cfg.max_vote_distance_m)
                far = members[~np.isfinite(dist)]
                ids[far] = 0
                source[far] = 3
                undecided[far] = True
            self.stats["splats_votes_withdrawn"] = int((source == 3).sum())

        # Surface fallback: Gaussians the votes cannot decide take the id of a fused surface point close by.
        if cfg.surface_radius_m > 0 and m and undecided.any():
            pts = np.concatenate([gr.centroids() for gr in kept])
            owner = np.concatenate([np.full(len(gr.keys), i + 1, np.int32) for i, gr in enumerate(kept)])
            q = np.nonzero(undecided)[0]
            dist, nn = cKDTree(pts).query(means[q], k=1, distance_upper_bound=cfg.surface_radius_m)
            hit = np.isfinite(dist)
            ids[q[hit]] = owner[nn[hit]]
            source[q[hit]] = 2
        source[(source == 3) & (ids == 0)] = 0
        self.stats["splats_by_votes"] = int((source == 1).sum())
        self.stats["splats_by_surface"] = int((source == 2).sum())

        objects = []
        counts = np.bincount(ids, minlength=m + 1)
        order = np.argsort(ids, kind="stable")
        starts = np.searchsorted(ids[order], np.arange(m + 2))
        for oid, gr in enumerate(kept, start=1):
            members = order[starts[oid]:starts[oid + 1]]
            # The box is the fused surface: every masked pixel's cell, back-projected from raw depth. The Gaussians
            # are no better guide: isotropic splats settle 3-5 cm behind a surface seen at a slant (floor Gaussians
            # sit under the floor), and adding them measured worse (office query IoU 0.75 -> 0.82 without them,
            # living and bedroom unchanged). Only a surface too small to bound (a handful of cells) borrows them.
            surface = gr.centroids()
            if len(surface) >= cfg.min_box_surface_cells or len(members) < cfg.min_box_splats:
                pts = surface
            else:
                pts = np.concatenate([means[members], surface])
            lo, hi = self._object_box(pts)
            objects.append(FusedObject(
                id=oid, label=gr.label, bbox_min=lo.astype(np.float32), bbox_max=hi.astype(np.float32),
                splat_count=int(counts[oid]), keyframe_ids=tuple(sorted(gr.keyframes)), point_count=int(len(gr.keys)),
                score=float(gr.score_sum / max(gr.detections, 1)), detection_count=int(gr.detections),
                instance_id=int(gr.dominant_instance),
                # Cut at the top of its box by a view, and no view saw it end there: nobody saw where it ends
                # above (amodal growth goes up).
                open_top=bool(gr.cut_top_z >= hi[2] - cfg.top_cut_tolerance_m
                              and gr.closed_top_z < hi[2] - cfg.top_cut_tolerance_m),
            ))

        observations = self._final_observations(cand_to_obj)
        votes = SplatVotes(visible_count=acc.visible, best_object=best_obj, best_votes=best_votes,
                           background_votes=background, source=source)
        stats = dict(self.stats)
        stats.update(objects=m, candidates=len(self._candidates), vote_memory_bytes=sum(v.nbytes for v in images))
        return FusionResult(objects=objects, observations=observations, splat_object_ids=ids.astype(np.int32),
                            votes=votes, stats=stats)

    def _object_box(self, points: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Outlier-robust AABB of (n, 3) points, world metres.

        The points are thinned to one per surface_voxel_m cell (so dense and sparse parts weigh by area, and the
        cost is bounded by surface area, not Gaussian count); cells with fewer than box_min_neighbors other cells
        within box_support_radius_m are dropped as isolated strays; then the [p, 100 - p] percentile box.
        A neighbour count, not statistical outlier removal: SOR also strips the sparse points of surfaces seen at
        grazing angles, which are real extent.
        """
        cfg = self.config
        _, first = np.unique(geo.pack(geo.cell_coords(points, cfg.surface_voxel_m)), return_index=True)
        points = points[np.sort(first)]
        if cfg.box_min_neighbors > 0 and len(points) > cfg.box_min_neighbors:
            n = cKDTree(points).query_ball_point(points, r=cfg.box_support_radius_m, return_length=True)
            keep = n > cfg.box_min_neighbors   # the count includes the point itself
            if keep.sum() >= 4:
                points = points[keep]
        return geo.robust_box(points, cfg.box_percentile)

    def _final_observations(self, cand_to_obj: np.ndarray) -> list[FusedObservation]:
        """One observation per (keyframe, final object); merged duplicates get the union box and summed pixels."""
        merged: dict[tuple[int, int], list] = {}
        for kf, cid, box, px in self._observations:
            oid = int(cand_to_obj[cid])
            if oid == 0:
                continue
            key = (kf, oid)
            if key in merged:
                b, p = merged[key]
                merged[key] = [np.concatenate([np.minimum(b[:2], box[:2]), np.maximum(b[2:], box[2:])]), p + px]
            else:
                merged[key] = [box.copy(), px]
        return [FusedObservation(kf, oid, b.astype(np.float32), int(p)) for (kf, oid), (b, p) in sorted(merged.items())]

    def _visibility_lookup(self, vis, n: int):
        if vis is None:
            return lambda k, kf: None
        if isinstance(vis, Mapping):
            def look(k, kf):
                v = vis.get(kf)
                if v is None:
                    return None
                v = np.asarray(v, bool).reshape(-1)
                if v.shape != (n,):
                    raise FuseInputError(f"splat_keyframe_visibility[{kf}]", f"must be ({n},) bool, got {v.shape}")
                return v
            return look
        arr = np.asarray(vis, bool)
        if arr.shape != (len(self._images), n):
            raise FuseInputError("splat_keyframe_visibility", f"must be (keyframes={len(self._images)}, N={n}) bool, got {arr.shape}")
        return lambda k, kf: arr[k]


class _Group:
    """A merged set of candidates during finalize (same fields the association uses)."""

    __slots__ = ("members", "keys", "sums", "counts", "label_weight", "instance_ids", "keyframes", "score_sum",
                 "detections", "max_pixels", "voxels", "bbox_min", "bbox_max", "cut_top_z", "closed_top_z")

    @classmethod
    def of(cls, c: _Candidate) -> "_Group":
        g = cls()
        g.members = [c.cid]
        g.keys, g.sums, g.counts = c.keys, c.sums, c.counts
        g.label_weight = Counter(c.label_weight)
        g.instance_ids = Counter(c.instance_ids)
        g.keyframes = set(c.keyframes)
        g.score_sum, g.detections, g.max_pixels = c.score_sum, c.detections, c.max_pixels
        g.voxels, g.bbox_min, g.bbox_max = c.voxels, c.bbox_min, c.bbox_max
        g.cut_top_z, g.closed_top_z = c.cut_top_z, c.closed_top_z
        return g

    def merged(self, other: "_Group", cfg: FuseConfig) -> "_Group":
        g = _Group()
        g.members = sorted(self.members + other.members)
        g.keys, g.sums, g.counts = geo.merge_cells([(self.keys, self.sums, self.counts), (other.keys, other.sums, other.counts)])
        g.label_weight = self.label_weight + other.label_weight
        g.instance_ids = self.instance_ids + other.instance_ids
        g.keyframes = self.keyframes | other.keyframes
        g.score_sum = self.score_sum + other.score_sum
        g.detections = self.detections + other.detections
        g.max_pixels = max(self.max_pixels, other.max_pixels)
        g.cut_top_z = max(self.cut_top_z, other.cut_top_z)
        g.closed_top_z = max(self.closed_top_z, other.closed_top_z)
        cen = g.centroids()
        g.voxels = geo.voxel_keys(cen, cfg.voxel_m)
        g.bbox_min, g.bbox_max = geo.robust_box(cen, 1.0) if len(cen) >= 50 else (cen.min(axis=0), cen.max(axis=0))
        return g

    label = _Candidate.label
    dominant_instance = _Candidate.dominant_instance

    def centroids(self) -> np.ndarray:
        return self.sums / self.counts[:, None]




def fuse_objects(keyframes: Iterable, splat_means: np.ndarray, intrinsics, config: FuseConfig | None = None, *,
                 splat_keyframe_visibility=None, embedder=None, progress: bool = True) -> FusionResult:
    """One-call fusion: keyframes is an iterable of (keyframe_id, detections, depth_m, world_from_camera).

    Streams: each keyframe's masks are reduced as it arrives, so the iterable may be a generator.
    splat_means: (N, 3) float32 metres, world. Returns the FusionResult of ObjectFuser.finalize.
    """
    fuser = ObjectFuser(intrinsics, config=config, embedder=embedder)
    it = keyframes
    if progress and sys.stderr.isatty():
        from tqdm import tqdm

        it = tqdm(keyframes, desc="fuse: keyframes", unit="kf", leave=False)
    for item in it:
        try:
            keyframe_id, detections, depth_m, world_from_camera = item
        except (TypeError, ValueError):
            raise FuseInputError("keyframes", "each item must be (keyframe_id, detections, depth_m, world_from_camera)") from None
        fuser.add_keyframe(keyframe_id, detections, depth_m, world_from_camera)
    return fuser.finalize(splat_means, splat_keyframe_visibility=splat_keyframe_visibility, progress=progress)
