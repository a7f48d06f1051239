"""`mapper build LOG --out MAP_DIR` as a library call: open the source, track and map, semantics, write.

Streams the log frame by frame; keyframes are written into the map as they are made (their images are held only
in the SLAM keyframe store's bounded cache, older ones spill to a temporary directory). With /tf in the log the
first frame's pose anchors the map (map coordinates = the log's `map` frame); `--poses log` uses every log pose
as is and skips tracking. Quality metrics (ATE against /tf, PSNR and depth L1 of keyframes rendered from the final
map) go into the map's metrics and the returned `BuildResult`; printing is the CLI's.
"""
from __future__ import annotations

import logging
import math
import os
import time
from dataclasses import dataclass, field, replace
from pathlib import Path
from typing import Any, Literal

import numpy as np

from mapstore import Intrinsics, keyframe_quality_summary

from ._config import BuildConfig, load_build_config
from ._errors import InputError


class BuildOptionError(InputError):
    def __init__(self, flag: str, problem: str) -> None:
        super().__init__(f"{flag}: {problem}")


@dataclass(frozen=True)
class BuildOptions:
    """What `mapper build` was asked for (flags); the tunable settings are in the config tree (`--config`)."""

    log: Path
    out: Path
    preset: str = "fast"
    config_path: Path | None = None
    poses: Literal["slam", "log"] = "slam"
    segmenter: str | None = None        # None: annotations when the log has instances, else none
    stride: int = 1
    max_frames: int | None = None
    downscale: float = 1.0
    device: str = "cpu"
    topics: Any = None                  # mapper.ingest.Topics; None: the contract defaults
    ingest: Any = None                  # mapper.ingest.IngestOptions (--world-frame ...); None: all automatic
    concurrent_mapping: bool = True     # map work behind tracking on a worker thread (same map; False: inline)


@dataclass(frozen=True)
class BuildResult:
    """What a build wrote: the map directory, its metrics (as stored in the map) and how it was made."""

    map_dir: Path
    metrics: dict
    objects: int
    raster_backend: str
    segmenter: str
    intrinsics: Intrinsics
    seconds: float
    ingest: dict = field(default_factory=dict)    # what the ingest chose and dropped (topics, frames, damage)
    keyframes_without_masks: int = 0             # keyframes the annotations segmenter had to skip
    keyframe_quality: list = field(default_factory=list)   # mapstore.KeyframeQuality per keyframe, as stored

    def to_json(self) -> dict:
        return {"map": str(self.map_dir), "metrics": self.metrics, "objects": self.objects,
                "raster_backend": self.raster_backend, "segmenter": self.segmenter,
                "intrinsics": self.intrinsics.to_dict(), "seconds": self.seconds, "ingest": self.ingest,
                "keyframes_without_masks": self.keyframes_without_masks,
                "keyframe_quality": keyframe_quality_summary(self.keyframe_quality)}


def check_options(opts: BuildOptions) -> None:
    """Every flag checked before anything is read (each error names its flag)."""
    if opts.stride < 1:
        raise BuildOptionError("--stride", f"must be >= 1, got {opts.stride}")
    if opts.max_frames is not None and opts.max_frames < 1:
        raise BuildOptionError("--max-frames", f"must be >= 1, got {opts.max_frames}")
    if not (opts.downscale >= 1.0 and math.isfinite(opts.downscale)):
        raise BuildOptionError("--downscale", f"must be a number >= 1 (1/F resolution), got {opts.downscale}")
    if opts.poses not in ("slam", "log"):
        raise BuildOptionError("--poses", f"must be slam or log, got {opts.poses!r}")
    if opts.device not in ("cpu", "cuda"):
        raise BuildOptionError("--device", f"must be cpu or cuda, got {opts.device!r}")
    if opts.device == "cuda":
        import torch

        if not torch.cuda.is_available():
            raise BuildOptionError("--device", "cuda requested but torch sees no CUDA device")


@dataclass(frozen=True)
class _Source:
    """The opened log and what the build decided from it."""

    reader: Any                 # mapper.ingest.LogReader
    info: Any                   # mapper.ingest.LogInfo
    intrinsics: Intrinsics      # at the processing resolution (after --downscale)
    segmenter_name: str
    total_frames: int | None    # frames the build will read, when the log's summary says


@dataclass
class _Tracked:
    """The SLAM state after the last frame, and what it measured on the way."""

    slam: Any                   # mapper.slam.SplatSlam (closed by build_map)
    keyframe_ids: list[int]
    log_poses: list             # (4, 4) world_from_camera from /tf per frame, or None
    written_poses: list = field(default_factory=list)   # (4, 4) world_from_camera per keyframe, as first written
    tracking_s: float = 0.0
    mapping_s: float = 0.0
    seconds: float = 0.0
    log_seconds: float = 0.0    # the span of the log the frames cover (stamps, one frame period included)
    detections: dict | None = None  # {keyframe slot: detections on the SLAM frame}, from full-resolution frames
    segmentation_intrinsics: Intrinsics | None = None   # of the segmentation images stored per keyframe, or None
    jpeg_quality: int = 90
    keyframe_quality: list = field(default_factory=list)   # mapstore.KeyframeQuality per keyframe (write_results)


@dataclass(frozen=True)
class _Semantics:
    objects: int
    splat_object_ids: np.ndarray | None
    config: dict = field(default_factory=dict)


def open_source(opts: BuildOptions) -> _Source:
    """Open the log, pick the segmenter and the processing resolution; bad combinations are refused here."""
    from .ingest import IngestOptions, LogReader, Topics

    reader = LogReader(opts.log, topics=opts.topics or Topics(), options=opts.ingest or IngestOptions())
    info = reader.info()
    full = reader.intrinsics
    intr = full.scaled(1.0 / opts.downscale) if opts.downscale != 1.0 else full
    if opts.poses == "log" and not info.has_poses:
        why = ("the log has no /tf" if "tf" not in info.used_topics else
               f"no tf chain from a world frame reaches {info.camera_frame} at the image stamps "
               f"(see mapper info; --world-frame, --camera-frame)")
        raise BuildOptionError("--poses log", f"{opts.log} has no /tf poses: {why}")
    seg_name = opts.segmenter or ("annotations" if info.has_instances else "none")
    from .segment import segmenter_backend

    if segmenter_backend(seg_name).needs_instances and not info.has_instances:
        raise BuildOptionError(f"--segmenter {seg_name}", f"{opts.log} has no instance topic; use detect, grounded "
                               "or none")
    total = info.frame_count
    total = (total + opts.stride - 1) // opts.stride if total else None
    if total is not None and opts.max_frames is not None:
        total = min(total, opts.max_frames)
    return _Source(reader=reader, info=info, intrinsics=intr, segmenter_name=seg_name, total_frames=total)


def segmentation_image_intrinsics(source: _Source, config: BuildConfig) -> Intrinsics | None:
    """The intrinsics of the colour stored with each keyframe for query-time re-segmentation, or None: the log's
    full-resolution camera scaled to `[segment] keyframe_width_px` (never up), only for a model segmenter (detect,
    grounded: queryd re-segments with it; an annotations map re-reads its instance masks, a `none` map has no
    objects to find) and only when that is wider than the SLAM frames."""
    from .segment import segmenter_backend

    width_px = config.keyframe_images.keyframe_width_px
    name = source.segmenter_name
    if width_px <= 0 or name == "none" or segmenter_backend(name).needs_instances:
        return None
    full = source.reader.intrinsics
    width = min(width_px, full.width)
    if width <= source.intrinsics.width:
        return None
    return full if width == full.width else full.scaled(width / full.width)


def _make_semantic_models(seg_name: str, config: BuildConfig, device: str):
    """(segmenter, embedder), both None for `none`; model files and services are checked before the first frame."""
    if seg_name == "none":
        return None, None
    from ._semantic import make_build_segmenter
    from .embed import make_embedder

    section = dict(config.segment)
    embedder = make_embedder(section.pop("embedder", "minilm"))
    segmenter = make_build_segmenter(seg_name, section, embedder=embedder, device=device, base_dir=config.base_dir)
    return segmenter, embedder


def track_and_map(source: _Source, opts: BuildOptions, config: BuildConfig, writer, *, progress: bool,
                  segmenter=None) -> _Tracked:
    """Every frame through the SLAM; keyframes go into `writer` as they are made. A segmenter that wants the log's
    own resolution (`full_resolution`, e.g. detect) segments each keyframe's full-resolution frame here."""
    from .slam import SplatSlam

    intr = source.intrinsics
    keyframe_ids: list[int] = []
    written_poses: list[np.ndarray] = []

    detections: dict | None = {} if getattr(segmenter, "full_resolution", False) else None

    def on_keyframe(kf):
        keyframe_ids.append(writer.add_keyframe(frame_index=kf.frame_index, stamp_ns=kf.stamp_ns,
                                                world_from_camera=kf.world_from_camera, rgb=kf.rgb,
                                                depth_m=kf.depth_m, instances=kf.instances))
        written_poses.append(np.array(kf.world_from_camera, copy=True))

    slam = SplatSlam(intr, config.slam, device=opts.device, use_log_poses=opts.poses == "log", on_keyframe=on_keyframe,
                     concurrent_mapping=opts.concurrent_mapping)
    out = _Tracked(slam=slam, keyframe_ids=keyframe_ids, log_poses=[], written_poses=written_poses,
                   detections=detections,
                   segmentation_intrinsics=segmentation_image_intrinsics(source, config),
                   jpeg_quality=config.keyframe_images.keyframe_jpeg_quality)
    try:
        _run_frames(out, source, opts, writer, progress=progress, segmenter=segmenter)
    except BaseException:
        slam.close()
        raise
    return out


def _run_frames(out: _Tracked, source: _Source, opts: BuildOptions, writer, *, progress: bool,
                segmenter=None) -> None:
    from tqdm import tqdm

    from .slam import resize_nearest, resize_rgb

    slam, intr = out.slam, source.intrinsics
    t_start = time.perf_counter()
    bar = tqdm(source.reader.frames(stride=opts.stride, max_frames=opts.max_frames), total=source.total_frames,
               unit="frame", desc="build", disable=not progress, dynamic_ncols=True)
    seg_intr = out.segmentation_intrinsics
    stamps: list[int] = []
    bar_rtf = ProgressRealTime()
    for frame in bar:
        t0 = time.perf_counter()
        keyframes_before = len(out.keyframe_ids)
        rgb = resize_rgb(frame.rgb, intr.width, intr.height)
        depth = resize_nearest(frame.depth_m, intr.width, intr.height)
        inst = None if frame.instances is None else resize_nearest(frame.instances, intr.width, intr.height)
        stats = slam.process(index=frame.index, stamp_ns=frame.stamp_ns, rgb=rgb, depth_m=depth,
                             world_from_camera=frame.world_from_camera, instances=inst,
                             labels=dict(frame.labels or {}))
        if out.detections is not None and stats.keyframe_slot is not None:
            from ._semantic import segment_keyframe_full_resolution

            out.detections[stats.keyframe_slot] = segment_keyframe_full_resolution(
                segmenter, frame.rgb, frame.depth_m, width=intr.width, height=intr.height)
        if seg_intr is not None and len(out.keyframe_ids) > keyframes_before:
            writer.add_segmentation_image(out.keyframe_ids[-1], resize_rgb(frame.rgb, seg_intr.width, seg_intr.height),
                                          intrinsics=seg_intr, jpeg_quality=out.jpeg_quality)
        out.log_poses.append(frame.world_from_camera)
        out.tracking_s += stats.tracking_s
        out.mapping_s += stats.mapping_s
        stamps.append(int(frame.stamp_ns))
        if progress:
            bar_rtf.add(int(frame.stamp_ns))
            # align_mm: RMS point-to-plane residual of the RGB-D alignment; relocalized: frames it tracked
            # only from a global guess; fallbacks: frames it refused;
            # loss: the splat loss of tracking (fallback frames) or of the mapping round, when one ran
            post = {"align_mm": f"{stats.align_rms_m * 1000:.2f}", "relocalized": slam.relocalizations,
                    "fallbacks": slam.tracking_fallbacks}
            for loss in (stats.tracking_loss, stats.mapping_loss):
                if math.isfinite(loss):
                    post["loss"] = f"{loss:.3g}"
                    break
            rtf = bar_rtf.factor(time.perf_counter() - t_start)
            bar.set_postfix(**post, gaussians=stats.gaussians, s_per_frame=f"{time.perf_counter() - t0:.2f}",
                            rtf="-" if rtf is None else f"{rtf:.2f}")
    out.mapping_s += slam.finish_mapping()     # the last frame's map work, still in flight
    out.mapping_s += slam.finish_loops()       # the whole keyframe graph once, when loops closed
    bar.close()
    out.seconds = time.perf_counter() - t_start
    out.log_seconds = log_span_s(stamps)
    if not slam.poses:
        raise InputError(f"{opts.log}: no frames to build from (stride {opts.stride})")


def log_span_s(stamps_ns: list[int]) -> float:
    """Seconds of log the frames cover: first to last stamp plus one median frame period (so 300 frames at 30 fps
    are 10 s); 0 for fewer than two frames."""
    if len(stamps_ns) < 2:
        return 0.0
    s = np.asarray(stamps_ns, np.float64)
    return (float(s.max() - s.min()) + _median_period_ns(s)) / 1e9


def _median_period_ns(stamps_ns) -> float:
    return float(np.median(np.abs(np.diff(np.asarray(stamps_ns, np.float64)))))


def real_time_factor(stamps_ns: list[int], wall_s: float) -> float | None:
    """Log seconds processed per wall-clock second (>= 1: the build keeps up with the log); None when unknown."""
    return _per_wall_s(log_span_s(stamps_ns), wall_s)


class ProgressRealTime:
    """The progress bar's real-time factor in O(1) per frame: like `real_time_factor`, but the frame period is the
    median over the first `period_frames` frames only (over every stamp on every frame it is O(N) per frame; the
    build's metric still takes it over all of them, once, at the end)."""

    def __init__(self, period_frames: int = 30) -> None:
        self._first: list[int] = []         # stamps (ns) until the period is fixed
        self._period_frames = period_frames
        self._period_ns: float | None = None
        self._lo: int | None = None
        self._hi: int | None = None

    def add(self, stamp_ns: int) -> None:
        self._lo = stamp_ns if self._lo is None else min(self._lo, stamp_ns)
        self._hi = stamp_ns if self._hi is None else max(self._hi, stamp_ns)
        if self._period_ns is None:
            self._first.append(stamp_ns)
            if len(self._first) >= self._period_frames:
                self._period_ns = _median_period_ns(self._first)

    def factor(self, wall_s: float) -> float | None:
        """Log seconds seen so far per wall second; None when unknown (fewer than two frames)."""
        if self._period_ns is None:
            return real_time_factor(self._first, wall_s)
        return _per_wall_s((self._hi - self._lo + self._period_ns) / 1e9, wall_s)


def _per_wall_s(log_s: float, wall_s: float) -> float | None:
    return log_s / wall_s if log_s > 0 and wall_s > 0 else None


def semantics(tracked: _Tracked, source: _Source, config: BuildConfig, splat_means: np.ndarray, writer, *,
              segmenter, embedder, progress: bool, map_dir: Path | None = None) -> _Semantics:
    """Segment the keyframes, fuse objects, vote per Gaussian; objects, observations and classes go into `writer`."""
    if segmenter is None or not len(tracked.slam.keyframes):
        return _Semantics(objects=0, splat_object_ids=None, config={"segmenter": source.segmenter_name})
    from ._semantic import semantic_pass

    sem = semantic_pass(tracked.slam.keyframes, keyframe_ids=tracked.keyframe_ids, splat_means=splat_means,
                        intrinsics=source.intrinsics, segmenter=segmenter, embedder=embedder,
                        segmenter_name=source.segmenter_name, segmenter_section=dict(config.segment),
                        fuse_config=config.fuse, base_dir=config.base_dir, map_dir=map_dir,
                        detections=tracked.detections, progress=progress,
                        warn=logging.getLogger("mapper.build").warning)
    sem.write_to(writer)
    return _Semantics(objects=len(sem.objects), splat_object_ids=sem.splat_object_ids, config=sem.config)


def keyframe_quality(slam, keyframe_ids: list[int]) -> list:
    """mapstore.KeyframeQuality of every keyframe: the final map rendered from its pose vs the stored keyframe,
    under the keyframe's exposure when it has one (`SplatSlam.keyframe_exposure`: what the map was fitted to; the
    raw render's PSNR is kept as psnr_raw_db)."""
    from .slam import apply_exposure, psnr_db, view_quality

    rows = []
    for kf, kid in zip(slam.keyframes, keyframe_ids):
        r = slam.render_keyframe(kf)
        _, fractions = slam.keyframe_footprints(kf)
        e = slam.keyframe_exposure(kf.slot)
        color = apply_exposure(r.color, e)
        target = kf.rgb.astype(np.float32) / 255.0
        q = view_quality(color.cpu(), r.depth.cpu(), target, kf.depth_m,
                         max_coverage=float(fractions.max()) if fractions.numel() else 0.0)
        exposure = {} if e is None else {"exposure_gain": tuple(float(x) for x in e[0]),
                                         "exposure_bias": tuple(float(x) for x in e[1])}
        rows.append(replace(q, keyframe_id=int(kid), psnr_raw_db=q.psnr_db if e is None else psnr_db(r.color.cpu(), target),
                            **exposure))
    return rows


def moved_keyframe_poses(tracked: _Tracked) -> list[tuple[int, np.ndarray]]:
    """(keyframe id, (4, 4) world_from_camera) of the keyframes whose pose changed after it was written (loop
    closure moves some); the others are stored as they are."""
    poses = tracked.slam.keyframes.poses
    return [(kid, poses[slot]) for slot, (kid, written) in enumerate(zip(tracked.keyframe_ids, tracked.written_poses))
            if not np.array_equal(poses[slot], written)]


def _quality(slam, log_poses: list, rows: list) -> dict:
    """ATE (cm) against the log poses when every frame has one; PSNR (under the keyframes' exposures, and raw) /
    depth L1 of keyframes from the final map (the means of `rows`, `keyframe_quality`), its lowest PSNR and how
    many keyframes are degenerate."""
    from .slam import ate_rmse_cm

    out: dict = {"ate_rmse_cm": None, "psnr_db": None, "depth_l1_cm": None}
    have = [i for i, p in enumerate(log_poses) if p is not None]
    if have and len(have) == len(log_poses):
        out["ate_rmse_cm"] = ate_rmse_cm(np.stack([slam.poses[i] for i in have]), np.stack([log_poses[i] for i in have]))
    psnrs = [r.psnr_db for r in rows]
    l1s = [r.depth_l1_cm for r in rows if math.isfinite(r.depth_l1_cm)]
    if psnrs:
        out["psnr_db"] = float(np.mean(psnrs))      # under each keyframe's exposure where it has one
        out["psnr_raw_db"] = float(np.mean([r.psnr_raw_db for r in rows]))
        out["psnr_db_min"] = float(np.min(psnrs))
        out["degenerate_keyframes"] = sum(r.degenerate for r in rows)
    if l1s:
        out["depth_l1_cm"] = float(np.mean(l1s))
    return out


def write_results(writer, tracked: _Tracked, sem: _Semantics, splats, opts: BuildOptions, config: BuildConfig,
                  backend: str) -> dict:
    """Splats, trajectory, metrics and the resolved config into `writer`; returns the metrics."""
    slam = tracked.slam
    if sem.splat_object_ids is not None:
        splats = replace(splats, object_ids=sem.splat_object_ids)
    writer.set_splats(splats)
    for kid, pose in moved_keyframe_poses(tracked):
        writer.set_keyframe_pose(kid, pose)
    writer.set_frame_poses(np.asarray(slam.stamps_ns, np.int64), np.stack(slam.poses),
                           frame_indices=np.asarray(slam.frame_indices, np.int64))
    n_frames = len(slam.poses)
    rows = keyframe_quality(slam, tracked.keyframe_ids)
    writer.set_keyframe_quality(rows)
    tracked.keyframe_quality = rows
    metrics = {
        **_quality(slam, tracked.log_poses, rows),
        "frames": n_frames,
        "keyframes": len(slam.keyframes),
        "gaussians": len(splats.means),
        "seconds_per_frame": tracked.seconds / n_frames,
        "log_seconds": tracked.log_seconds,
        # log seconds per second of tracking and mapping (the semantic pass after it is not counted)
        "real_time_factor": _per_wall_s(tracked.log_seconds, tracked.seconds),
        "tracking_s_per_frame": tracked.tracking_s / n_frames,
        "mapping_s_per_frame": tracked.mapping_s / n_frames,
        "raster_backend": backend,
        "tracking": "log" if opts.poses == "log" else config.slam.tracking.align,
        "tracking_fallback_frames": slam.tracking_fallbacks,
        "relocalized_frames": slam.relocalizations,
        **({} if slam.loop_closer is None else {"loop_closure": slam.loop_closer.record()}),
        "device": opts.device,
        "poses": opts.poses,
        "preset": opts.preset,
    }
    writer.set_metrics(metrics)
    writer.set_config({"slam": config.slam.to_dict(), "build": config.to_table(), "poses": opts.poses,
                       "stride": opts.stride, "max_frames": opts.max_frames, "downscale": opts.downscale,
                       "device": opts.device, "raster_backend": backend,
                       "segmentation_images": None if tracked.segmentation_intrinsics is None else {
                           "width": tracked.segmentation_intrinsics.width,
                           "height": tracked.segmentation_intrinsics.height,
                           "jpeg_quality": tracked.jpeg_quality}, **sem.config})
    return metrics


def build_map(opts: BuildOptions, *, config: BuildConfig | None = None, progress: bool = False) -> BuildResult:
    """Build MAP_DIR from LOG (atomically: nothing is left at `opts.out` unless the build succeeds).

    config: the resolved tree; default `load_build_config(opts.preset, opts.config_path)`. progress: a tqdm bar
    on stderr. Raises `InputError` subclasses (and `ConfigError`) on bad input.
    """
    import torch

    from mapstore import MapWriter
    from splatraster import backend_name

    check_options(opts)
    config = config or load_build_config(opts.preset, opts.config_path)
    if opts.device == "cpu":
        # The SLAM's tensors are small (one 160x120 frame): torch's intra-op threads cost more than they give, and
        # they compete with the native rasterizer's own OpenMP threads (measured 10-25x slower with 2).
        torch.set_num_threads(int(os.environ.get("GOSLAM_TORCH_THREADS", "1")))
    t_start = time.perf_counter()
    source = open_source(opts)
    segmenter, embedder = _make_semantic_models(source.segmenter_name, config, opts.device)
    backend = backend_name(opts.device)
    with MapWriter.create(opts.out, intrinsics=source.intrinsics, source_log=opts.log) as writer:
        tracked = None
        try:
            tracked = track_and_map(source, opts, config, writer, progress=progress, segmenter=segmenter)
            splats = tracked.slam.gaussians.to_splats()
            sem = semantics(tracked, source, config, splats.means, writer, segmenter=segmenter, embedder=embedder,
                            progress=progress, map_dir=opts.out)
            metrics = write_results(writer, tracked, sem, splats, opts, config, backend)
        finally:
            if tracked is not None:
                tracked.slam.close()
    info = source.info
    ingest = {"choices": list(info.choices), "dropped_frames": dict(info.dropped_frames),
              "world_frame": info.world_frame, "camera_frame": info.camera_frame,
              "used_topics": dict(info.used_topics), "lost": list(info.lost), "undistorted": list(info.undistorted),
              "depth_registered": info.depth_registered}
    return BuildResult(map_dir=Path(opts.out), metrics=metrics, objects=sem.objects, raster_backend=backend,
                       segmenter=source.segmenter_name, intrinsics=source.intrinsics,
                       seconds=time.perf_counter() - t_start, ingest=ingest,
                       keyframes_without_masks=int(sem.config.get("keyframes_without_masks", 0)),
                       keyframe_quality=list(tracked.keyframe_quality))
