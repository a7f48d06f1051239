"""Configuration, results and errors of object fusion (see mapper/fuse/__init__.py for the overview)."""
from __future__ import annotations

from dataclasses import dataclass, field, fields

import numpy as np

from .._errors import InputError, MapperError


class FuseError(MapperError):
    """Root of the errors raised by mapper.fuse."""


class FuseInputError(FuseError, InputError):
    """Bad input handed to the fuser (a shape, a dtype, a pose, a config value); the CLI maps it to exit 2."""

    def __init__(self, what: str, problem: str) -> None:
        self.what = what
        self.problem = problem
        super().__init__(f"fuse: {what}: {problem}")


@dataclass(frozen=True)
class FuseConfig:
    """Every knob of detection fusion; distances in metres, image sizes in pixels of the keyframe images.

    Back-projection of one detection mask (robustness to depth noise):
      edge_erosion_px: mask pixels within this many px of the mask border are not back-projected (mask bleed).
      depth_edge_rel / depth_edge_abs_m: a pixel whose depth differs from a 4-neighbour by more than
        abs + rel * depth sits on a depth discontinuity (flying pixels) and is not back-projected.
      min_depth_m / max_depth_m: depth range trusted.
      max_points_per_detection: the eroded mask is subsampled on a regular pixel grid down to about this many points.
      outlier_neighbors / outlier_std_ratio / outlier_min_distance_m: statistical outlier removal (a mean distance
        to the k neighbours above max(mean + ratio * std, outlier_min_distance_m) is dropped).
      component_min_share: after voxelising, 26-connected voxel components holding less than this share of the
        largest one are dropped (background the mask bled onto).
      min_detection_points: detections with fewer surviving points are ignored for geometry (still observed? no).
    Object state:
      voxel_m: association voxel size; surface_voxel_m: the per-object surface point grid (one centroid per cell).
    Association (detection -> existing object of a compatible label):
      score = max(voxel overlap of the smaller set (1-voxel tolerance), box_weight * AABB overlap of the smaller box);
      accepted when score >= assoc_min_score; instance_id_bonus is added when the detection's simulator id is the
      object's dominant id (a tie-breaker only: it cannot lift a pair over the threshold on its own).
      label_similarity_min: cosine similarity of label embeddings counted as the same label (embedder given).
    End merge: same-label objects with voxel overlap >= merge_overlap or box overlap >= merge_box_overlap merge,
      unless they were detected separately in the same keyframe more than merge_max_codetected_share of the time.
      Parts with boxes within merge_gap_m also merge when >= merge_mask_support of one part's fused points,
      where visible in the keyframes that detected the other part, fell on that part's mask (0 disables), and
      (merge_adjacent_unseen) when their fused points come within merge_unseen_gap_m and no keyframe saw both
      at once (sparse keyframes see a desk's two ends, never the middle).
    Pruning: objects with fewer than min_object_cells surface cells are dropped; objects detected in fewer than
      min_keyframes keyframes are dropped unless large (a mask covering >= one_off_min_image_fraction of the image,
      or >= one_off_min_cells surface cells) or rarely seen: detected keyframes / keyframes that saw the place
      (>= seen_min_point_share of its fused points visible and depth-consistent there) >= one_off_min_detection_rate
      (a camera that passed by once is not evidence against the detection; one that looked again and saw nothing is).
    Per-Gaussian votes:
      vote_max_width_px: the compact per-keyframe label/depth images are stored at most this wide (integer stride).
      depth_tolerance_abs_m / depth_tolerance_rel: a Gaussian at camera depth z votes in a keyframe only when
        |z - depth| < max(abs, rel * depth) at its pixel (occluded Gaussians do not vote).
      min_vote_share: the best object needs this share of the keyframes where the Gaussian was visible.
      background_share: a Gaussian visible in >= 2 keyframes with this share of background votes stays 0.
      depth_gate_m: a mask pixel paints its object into the label image only when its depth lies within the
        detection's point depths +- max(depth_gate_m, depth_tolerance_rel * depth) (bleed onto background votes 0).
      surface_radius_m: undecided Gaussians within this distance of an object's fused surface points take its ID
        (0 disables).
      max_vote_distance_m: a voted id is withdrawn from a Gaussian farther than this from that object's fused
        surface points (0 disables); guards against stray votes far from the object.
    Boxes: points with fewer than box_min_neighbors others within box_support_radius_m are dropped, then
      box_percentile trims each axis to [p, 100 - p] percent of the object's fused surface points (its masked
      pixels back-projected from raw depth, one per surface cell); an object with fewer than
      min_box_surface_cells cells also counts its Gaussians (when at least min_box_splats carry its ID).
    Open tops: a detection whose upper outline the view cut (>= top_cut_share of it at the image's top row, below
      invalid depth or below a nearer surface) says the object may go on above; the object is open_top when such a
      detection reached within top_cut_tolerance_m of its box's top and no detection that saw its top end did
      (amodal completion may then grow it up).
    """

    edge_erosion_px: int = 2
    depth_edge_rel: float = 0.04
    depth_edge_abs_m: float = 0.03
    min_depth_m: float = 0.1
    max_depth_m: float = 12.0
    max_points_per_detection: int = 3000
    outlier_neighbors: int = 8
    outlier_std_ratio: float = 2.5
    outlier_min_distance_m: float = 0.1
    component_min_share: float = 0.2
    min_detection_points: int = 12

    voxel_m: float = 0.05
    surface_voxel_m: float = 0.02

    assoc_min_score: float = 0.25
    box_weight: float = 0.8
    instance_id_bonus: float = 0.05
    label_similarity_min: float = 0.85

    merge_overlap: float = 0.5
    merge_box_overlap: float = 0.6
    merge_max_codetected_share: float = 0.2
    merge_gap_m: float = 0.1
    merge_mask_support: float = 0.5
    merge_adjacent_unseen: bool = True
    merge_unseen_gap_m: float = 0.25

    min_object_cells: int = 8
    min_keyframes: int = 2
    one_off_min_image_fraction: float = 0.05
    one_off_min_cells: int = 400
    one_off_min_detection_rate: float = 0.5
    seen_min_point_share: float = 0.3

    vote_max_width_px: int = 240
    depth_tolerance_abs_m: float = 0.05
    depth_tolerance_rel: float = 0.02
    min_vote_share: float = 0.5
    background_share: float = 0.5
    surface_radius_m: float = 0.04
    depth_gate_m: float = 0.1
    max_vote_distance_m: float = 0.3

    box_percentile: float = 0.2
    box_support_radius_m: float = 0.1
    box_min_neighbors: int = 3
    min_box_splats: int = 10
    min_box_surface_cells: int = 20

    top_cut_share: float = 0.5
    top_cut_tolerance_m: float = 0.1

    def __post_init__(self) -> None:
        for f in fields(self):
            v = getattr(self, f.name)
            if isinstance(f.default, bool):
                if not isinstance(v, bool):
                    raise FuseInputError(f"FuseConfig.{f.name}", f"must be true or false, got {v!r}")
                continue
            if isinstance(v, bool) or not isinstance(v, (int, float)) or not np.isfinite(v):
                raise FuseInputError(f"FuseConfig.{f.name}", f"must be a finite number, got {v!r}")
            if v < 0:
                raise FuseInputError(f"FuseConfig.{f.name}", f"must be >= 0, got {v!r}")
        for name in ("voxel_m", "surface_voxel_m", "max_points_per_detection", "vote_max_width_px"):
            if getattr(self, name) <= 0:
                raise FuseInputError(f"FuseConfig.{name}", f"must be > 0, got {getattr(self, name)!r}")
        for name in ("min_vote_share", "background_share", "component_min_share", "merge_max_codetected_share",
                     "top_cut_share",
                     "one_off_min_image_fraction", "one_off_min_detection_rate", "seen_min_point_share"):
            if getattr(self, name) > 1:
                raise FuseInputError(f"FuseConfig.{name}", f"is a share and must be <= 1, got {getattr(self, name)!r}")
        if self.box_percentile >= 50:
            raise FuseInputError("FuseConfig.box_percentile", f"must be < 50, got {self.box_percentile!r}")
        if self.max_depth_m <= self.min_depth_m:
            raise FuseInputError("FuseConfig.max_depth_m", "must be larger than min_depth_m")

    def to_dict(self) -> dict:
        return {f.name: getattr(self, f.name) for f in fields(self)}


@dataclass(frozen=True)
class FusedObject:
    """One fused 3D object. Boxes are axis-aligned in the world frame, metres.

    id: >= 1, stable for a given input (objects are numbered by first detection, keyframe order).
    keyframe_ids: keyframes with a detection fused into the object, ascending.
    point_count: fused surface points (one per surface_voxel_m cell) the object holds.
    splat_count: Gaussians that carry the id. score: mean detection score.
    instance_id: the most frequent non-zero simulator instance id of its detections (0: none; diagnostics only).
    open_top: a view cut the object at the top of its box (the image border, no depth, an occluder above) and none
      saw it end there: where it ends above was never seen.
    """

    id: int
    label: str
    bbox_min: np.ndarray
    bbox_max: np.ndarray
    splat_count: int
    keyframe_ids: tuple[int, ...]
    point_count: int
    score: float = 1.0
    detection_count: int = 0
    instance_id: int = 0
    open_top: bool = False

    @property
    def center(self) -> np.ndarray:
        return (np.asarray(self.bbox_min) + np.asarray(self.bbox_max)) / 2.0


@dataclass(frozen=True)
class FusedObservation:
    """A fused object seen in a keyframe: its detection box (x0, y0, x1, y1) px and mask pixel count."""

    keyframe_id: int
    object_id: int
    box_xyxy: np.ndarray
    pixel_count: int

    def __iter__(self):  # unpacks as the (keyframe_id, object_id, box_xyxy, pixel_count) tuple the brief names
        return iter((self.keyframe_id, self.object_id, self.box_xyxy, self.pixel_count))


@dataclass(frozen=True)
class SplatVotes:
    """Why each Gaussian got its id (all (N,)).

    visible_count: keyframes where the Gaussian projected inside the image and passed the depth test.
    best_object: the object with most votes (0: none); best_votes: its votes; background_votes: visible but on no
      kept object's mask. source: 0 = no id, 1 = id from votes, 2 = id from the nearest fused surface point (votes undecided or
      withdrawn by max_vote_distance_m).
    """

    visible_count: np.ndarray
    best_object: np.ndarray
    best_votes: np.ndarray
    background_votes: np.ndarray
    source: np.ndarray

    @property
    def best_share(self) -> np.ndarray:
        return self.best_votes / np.maximum(self.visible_count, 1).astype(np.float32)


@dataclass(frozen=True)
class FusionResult:
    """Output of ObjectFuser.finalize: objects (ids 1..M), their observations and one id per Gaussian (0 = none)."""

    objects: list[FusedObject]
    observations: list[FusedObservation]
    splat_object_ids: np.ndarray
    votes: SplatVotes
    stats: dict = field(default_factory=dict)

    def object(self, object_id: int) -> FusedObject:
        for o in self.objects:
            if o.id == object_id:
                return o
        raise KeyError(object_id)
