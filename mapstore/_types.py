"""Value types of a map: splats, objects, observations, keyframes (frames and units in the field docs)."""
from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from ._camera import Intrinsics
from ._errors import MapInputError


@dataclass(frozen=True, eq=False)
class Splats:
    """N Gaussians in the world frame.

    means: (N, 3) float32, metres, world
    log_scales: (N, 1) isotropic or (N, 3) anisotropic, float32, log metres
    rotations: (N, 4) float32 unit quaternions (w, x, y, z)
    colors: (N, 3) float32 RGB in [0, 1]
    opacities: (N,) float32 in (0, 1)
    object_ids: (N,) int32, 0 = no object
    """

    means: np.ndarray
    log_scales: np.ndarray
    rotations: np.ndarray
    colors: np.ndarray
    opacities: np.ndarray
    object_ids: np.ndarray

    def __post_init__(self) -> None:
        n = np.shape(self.means)[0] if np.ndim(self.means) == 2 else -1
        checks = [
            ("means", self.means, (n, 3)),
            ("rotations", self.rotations, (n, 4)),
            ("colors", self.colors, (n, 3)),
            ("opacities", self.opacities, (n,)),
            ("object_ids", self.object_ids, (n,)),
        ]
        if n < 0:
            raise MapInputError(f"Splats.means must be (N, 3), got shape {np.shape(self.means)}")
        for name, arr, shape in checks:
            if np.shape(arr) != shape:
                raise MapInputError(f"Splats.{name} must have shape {shape}, got {np.shape(arr)}")
        if np.ndim(self.log_scales) != 2 or np.shape(self.log_scales)[0] != n or np.shape(self.log_scales)[1] not in (1, 3):
            raise MapInputError(f"Splats.log_scales must be (N, 1) or (N, 3) with N={n}, got {np.shape(self.log_scales)}")

    @property
    def count(self) -> int:
        return int(np.shape(self.means)[0])

    def __len__(self) -> int:
        return self.count

    @property
    def isotropic(self) -> bool:
        return np.shape(self.log_scales)[1] == 1

    def subset(self, idx: np.ndarray) -> "Splats":
        """The splats at `idx` (indices or a boolean mask), as a new in-memory Splats."""
        return Splats(
            means=np.asarray(self.means)[idx], log_scales=np.asarray(self.log_scales)[idx],
            rotations=np.asarray(self.rotations)[idx], colors=np.asarray(self.colors)[idx],
            opacities=np.asarray(self.opacities)[idx], object_ids=np.asarray(self.object_ids)[idx],
        )

    @staticmethod
    def empty(*, isotropic: bool = True) -> "Splats":
        return Splats(
            means=np.zeros((0, 3), np.float32), log_scales=np.zeros((0, 1 if isotropic else 3), np.float32),
            rotations=np.zeros((0, 4), np.float32), colors=np.zeros((0, 3), np.float32),
            opacities=np.zeros((0,), np.float32), object_ids=np.zeros((0,), np.int32),
        )


@dataclass(frozen=True, eq=False)
class MapObject:
    """One fused object. bbox_min/bbox_max: (3,) float64 metres, world, axis-aligned.

    centroid: (3,) metres, world; None lets the writer compute it (mean of the object's splats, else box centre).
    """

    id: int
    label: str
    bbox_min: np.ndarray
    bbox_max: np.ndarray
    splat_count: int
    centroid: np.ndarray | None = None

    def __post_init__(self) -> None:
        if int(self.id) <= 0:
            raise MapInputError(f"MapObject.id must be a positive int (0 means 'no object'), got {self.id}")
        if not isinstance(self.label, str) or not self.label:
            raise MapInputError(f"MapObject {self.id}: label must be a non-empty string")
        for name in ("bbox_min", "bbox_max"):
            if np.shape(getattr(self, name)) != (3,):
                raise MapInputError(f"MapObject {self.id}: {name} must be (3,), got {np.shape(getattr(self, name))}")
        if self.centroid is not None and np.shape(self.centroid) != (3,):
            raise MapInputError(f"MapObject {self.id}: centroid must be (3,) or None")
        for name in ("bbox_min", "bbox_max", "centroid"):
            v = getattr(self, name)
            if v is not None and not np.all(np.isfinite(np.asarray(v, dtype=np.float64))):
                raise MapInputError(f"MapObject {self.id}: {name} is not finite ({list(np.asarray(v))})")
        if np.any(np.asarray(self.bbox_min) > np.asarray(self.bbox_max)):
            raise MapInputError(f"MapObject {self.id}: bbox_min {list(self.bbox_min)} > bbox_max {list(self.bbox_max)}")

    def __eq__(self, other: object) -> bool:
        if not isinstance(other, MapObject):
            return NotImplemented
        same_c = (self.centroid is None and other.centroid is None) or (
            self.centroid is not None and other.centroid is not None
            and np.array_equal(self.centroid, other.centroid))
        return (self.id == other.id and self.label == other.label and self.splat_count == other.splat_count
                and np.array_equal(self.bbox_min, other.bbox_min) and np.array_equal(self.bbox_max, other.bbox_max)
                and same_c)


@dataclass(frozen=True)
class Observation:
    """Object `object_id` seen in keyframe `keyframe_id`: box_xyxy (4,) float pixels (x0, y0, x1, y1), pixel_count."""

    keyframe_id: int
    object_id: int
    box_xyxy: tuple[float, float, float, float]
    pixel_count: int

    def __post_init__(self) -> None:
        box = tuple(float(v) for v in np.asarray(self.box_xyxy, dtype=np.float64).reshape(-1))
        if len(box) != 4 or not all(np.isfinite(box)):
            raise MapInputError(f"Observation box_xyxy must be 4 finite numbers, got {box}")
        object.__setattr__(self, "box_xyxy", box)
        object.__setattr__(self, "keyframe_id", int(self.keyframe_id))
        object.__setattr__(self, "object_id", int(self.object_id))
        object.__setattr__(self, "pixel_count", int(self.pixel_count))


@dataclass(frozen=True, eq=False)
class Keyframe:
    """A stored keyframe. world_from_camera: (4, 4) float64. File names are relative to the map directory.

    segmentation_file: the same view's colour at a higher resolution (JPEG) for query-time re-segmentation, or
    None; segmentation_intrinsics: that image's intrinsics (the same camera, scaled), None with it."""

    id: int
    frame_index: int
    stamp_ns: int
    world_from_camera: np.ndarray
    rgb_file: str
    depth_file: str
    instances_file: str | None = None
    segmentation_file: str | None = None
    segmentation_intrinsics: "Intrinsics | None" = None


@dataclass(frozen=True)
class ClassEntry:
    """One row of the class table: `row` is the row of the faiss index holding this label's embedding."""

    row: int
    label: str
    object_count: int


@dataclass(frozen=True)
class FramePoses:
    """Estimated camera trajectory: frame_indices (F,) int64, stamps_ns (F,) int64, world_from_camera (F, 4, 4)."""

    frame_indices: np.ndarray
    stamps_ns: np.ndarray
    world_from_camera: np.ndarray = field(repr=False)

    def __len__(self) -> int:
        return int(self.stamps_ns.shape[0])


@dataclass(frozen=True)
class KeyframeQuality:
    """How well the final map reproduces one keyframe (table `keyframe_quality`, written by `mapper build`).

    psnr_db: colour PSNR of the map rendered from the keyframe's pose vs the stored keyframe (may be +inf);
    depth_l1_cm: mean |depth error| over the keyframe's valid depth, cm (nan when it has none);
    render_std: std of the rendered colour, 0-255 (a flat, blank-looking render is near 0);
    max_coverage: the largest fraction of the view a single Gaussian covers at alpha >= 0.5 (mapper build
        counts only Gaussians over 1% of the view: 0 means none is);
    degenerate: the builder's verdict (see mapper.slam.DEGENERATE_*);
    psnr_raw_db: the PSNR of the render as it is, when psnr_db is under the keyframe's exposure (nan: not recorded,
        maps written before it; equal to psnr_db for a keyframe without an exposure);
    exposure_gain, exposure_bias: the keyframe's exposure, observed ~ gain * rendered + bias per channel (R, G, B;
        colours in [0, 1]), which psnr_db is measured under; None: none (identity: exposure off, or the gauge).
    """

    keyframe_id: int
    psnr_db: float
    depth_l1_cm: float
    render_std: float
    max_coverage: float
    degenerate: bool
    psnr_raw_db: float = float("nan")
    exposure_gain: tuple[float, float, float] | None = None
    exposure_bias: tuple[float, float, float] | None = None

    def to_dict(self) -> dict:
        """JSON-safe: a non-finite PSNR (perfect render, or raw not recorded) or depth L1 (no valid depth) becomes
        None; the exposure as lists or None."""
        finite = lambda x: float(x) if np.isfinite(x) else None  # noqa: E731
        listed = lambda v: None if v is None else [float(x) for x in v]  # noqa: E731
        return {"keyframe": self.keyframe_id, "psnr_db": finite(self.psnr_db), "depth_l1_cm": finite(self.depth_l1_cm),
                "render_std": self.render_std, "max_coverage": self.max_coverage, "degenerate": self.degenerate,
                "psnr_raw_db": finite(self.psnr_raw_db), "exposure_gain": listed(self.exposure_gain),
                "exposure_bias": listed(self.exposure_bias)}


def keyframe_quality_summary(rows, *, worst: int = 5) -> dict | None:
    """Mean PSNR / depth L1, the `worst` keyframes by PSNR (lowest first) and the degenerate ones; None if no rows."""
    rows = list(rows)
    if not rows:
        return None
    finite = [r.psnr_db for r in rows if np.isfinite(r.psnr_db)]
    l1 = [r.depth_l1_cm for r in rows if np.isfinite(r.depth_l1_cm)]
    order = sorted(rows, key=lambda r: (r.psnr_db, r.keyframe_id))
    return {"keyframes": len(rows),
            "psnr_db_mean": float(np.mean(finite)) if finite else None,
            "depth_l1_cm_mean": float(np.mean(l1)) if l1 else None,
            "worst": [r.to_dict() for r in order[:worst]],
            "degenerate": [r.keyframe_id for r in rows if r.degenerate]}
