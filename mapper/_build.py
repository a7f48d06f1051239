"""`mapper build LOG --out MAP_DIR`: ingest -> SLAM -> segmentation + fusion -> metrics -> mapstore.MapWriter.

Streams the log frame by frame; keyframes are written into the map as they are made (their images are held only
in the SLAM keyframe store's bounded cache, older ones spill to a temporary directory). With /tf in the log the
first frame's pose anchors the map (map coordinates = the log's `map` frame); `--poses log` uses every log pose
as is and skips tracking. Quality metrics (ATE against /tf, PSNR and depth L1 of keyframes rendered from the final
map) go into the map's metrics and are printed.
"""
from __future__ import annotations

import json
import math
import sys
import time
import warnings
from dataclasses import dataclass, replace
from pathlib import Path

import numpy as np

from ._errors import InputError


class BuildOptionError(InputError):
    def __init__(self, flag: str, problem: str) -> None:
        super().__init__(f"{flag}: {problem}")


@dataclass(frozen=True)
class BuildOptions:
    log: Path
    out: Path
    preset: str = "fast"
    config_path: Path | None = None
    poses: str = "slam"                 # "slam" | "log"
    segmenter: str | None = None        # None: annotations when the log has instances, else none
    stride: int = 1
    max_frames: int | None = None
    downscale: float = 1.0
    device: str = "cpu"
    json: bool = False
    topics: object = None               # mapper.ingest.Topics


def options_from_args(args) -> BuildOptions:
    topics = None
    if any(k.startswith("topic_") for k in vars(args)):
        from .cli import topics_from_args

        topics = topics_from_args(args)
    return BuildOptions(log=Path(args.log), out=Path(args.out), preset=args.preset,
                        config_path=Path(args.config) if args.config else None, poses=args.poses,
                        segmenter=args.segmenter, stride=args.stride, max_frames=args.max_frames,
                        downscale=args.downscale, device=args.device, json=bool(getattr(args, "json", False)),
                        topics=topics)


def run_build(args) -> int:
    summary = build_map(options_from_args(args))
    if summary.get("json"):
        print(json.dumps(summary["report"], indent=2, sort_keys=True))
    else:
        r = summary["report"]
        m = r["metrics"]
        parts = [f"frames {m['frames']}", f"keyframes {m['keyframes']}", f"gaussians {m['gaussians']}",
                 f"objects {r['objects']}", f"{m['seconds_per_frame']:.2f} s/frame ({r['raster_backend']} rasterizer)"]
        q = []
        if m.get("ate_rmse_cm") is not None:
            q.append(f"ATE {m['ate_rmse_cm']:.2f} cm")
        if m.get("psnr_db") is not None:
            q.append(f"PSNR {m['psnr_db']:.2f} dB")
        if m.get("depth_l1_cm") is not None:
            q.append(f"depth L1 {m['depth_l1_cm']:.2f} cm")
        print(f"mapper build: wrote {r['map']}: " + ", ".join(parts))
        if q:
            print("quality: " + ", ".join(q))
    return 0


def _check(opts: BuildOptions) -> None:
    import torch

    if opts.stride < 1:
        raise BuildOptionError("--stride", f"must be >= 1, got {opts.stride}")
    if opts.max_frames is not None and opts.max_frames < 1:
        raise BuildOptionError("--max-frames", f"must be >= 1, got {opts.max_frames}")
    if not (opts.downscale >= 1.0 and math.isfinite(opts.downscale)):
        raise BuildOptionError("--downscale", f"must be a number >= 1 (1/F resolution), got {opts.downscale}")
    if opts.poses not in ("slam", "log"):
        raise BuildOptionError("--poses", f"must be slam or log, got {opts.poses!r}")
    if opts.device == "cuda" and not torch.cuda.is_available():
        raise BuildOptionError("--device", "cuda requested but torch sees no CUDA device")
    if opts.device not in ("cpu", "cuda"):
        raise BuildOptionError("--device", f"must be cpu or cuda, got {opts.device!r}")


def _stage_sections(config_path: Path | None) -> tuple[dict, dict]:
    """The [segment] and [fuse] tables of the build TOML (the SLAM preset loader skips them)."""
    if config_path is None:
        return {}, {}
    import tomllib

    try:
        with open(config_path, "rb") as f:
            data = tomllib.load(f)
    except (OSError, tomllib.TOMLDecodeError) as exc:
        raise BuildOptionError("--config", f"cannot read {config_path}: {exc}") from None
    seg, fuse = data.get("segment", {}), data.get("fuse", {})
    if not isinstance(seg, dict) or not isinstance(fuse, dict):
        raise BuildOptionError("--config", "[segment] and [fuse] must be tables")
    return seg, fuse


def _quality(slam, gt_poses: list, progress: bool) -> dict:
    """ATE (cm) against the log poses when every frame has one; PSNR / depth L1 of keyframes from the final map."""
    from .slam._metrics import ate_rmse_cm, depth_l1_cm, psnr_db

    out: dict = {"ate_rmse_cm": None, "psnr_db": None, "depth_l1_cm": None}
    have = [i for i, p in enumerate(gt_poses) if p is not None]
    if have and len(have) == len(gt_poses):
        out["ate_rmse_cm"] = ate_rmse_cm(np.stack([slam.poses[i] for i in have]), np.stack([gt_poses[i] for i in have]))
    psnrs, l1s = [], []
    for kf in slam.keyframes:
        r = slam.render_keyframe(kf)
        psnrs.append(psnr_db(r.color.cpu(), kf.rgb.astype(np.float32) / 255.0))
        l1 = depth_l1_cm(r.depth.cpu(), kf.depth_m)
        if math.isfinite(l1):
            l1s.append(l1)
    if psnrs:
        out["psnr_db"] = float(np.mean(psnrs))
    if l1s:
        out["depth_l1_cm"] = float(np.mean(l1s))
    return out


def build_map(opts: BuildOptions) -> dict:
    """Build MAP_DIR from LOG; returns {"report": {...}, "json": bool}. Raises InputError on bad input."""
    import torch
    from tqdm import tqdm

    from mapstore import MapWriter

    from .ingest import LogReader, Topics
    from .slam._config import load_config
    from .slam._frames import resize_nearest, resize_rgb
    from .slam._raster import backend_name
    from .slam._slam import SplatSlam

    _check(opts)
    if opts.device == "cpu":
        # The SLAM's tensors are small (one 160x120 frame): torch's intra-op threads cost more than they give, and
        # they compete with the native rasterizer's own OpenMP threads (measured 10-25x slower with 2).
        import os

        torch.set_num_threads(int(os.environ.get("GOSLAM_TORCH_THREADS", "1")))
    cfg = load_config(opts.preset, opts.config_path)
    show = (not opts.json) and sys.stderr.isatty()

    def warn(msg: str) -> None:
        warnings.warn(msg, stacklevel=2)
        if not opts.json:
            print(f"mapper build: warning: {msg}", file=sys.stderr)

    reader = LogReader(opts.log, topics=opts.topics or Topics())
    info = reader.info()
    full = reader.intrinsics
    intr = full.scaled(1.0 / opts.downscale) if opts.downscale != 1.0 else full
    if opts.poses == "log" and not info.has_poses:
        raise BuildOptionError("--poses log", f"{opts.log} has no /tf poses")
    seg_name = opts.segmenter or ("annotations" if info.has_instances else "none")
    if seg_name == "annotations" and not info.has_instances:
        raise BuildOptionError("--segmenter annotations", f"{opts.log} has no instance topic; use grounded or none")
    seg_section, fuse_section = _stage_sections(opts.config_path)
    base_dir = opts.config_path.resolve().parent if opts.config_path else None
    embedder = None
    segmenter = None
    if seg_name != "none":
        from ._semantic import make_build_segmenter
        from .embed import make_embedder

        embedder = make_embedder(seg_section.get("embedder", "minilm"))
        # Model files, signatures and the VLM server are checked here, before the first frame.
        segmenter = make_build_segmenter(seg_name, {k: v for k, v in seg_section.items() if k != "embedder"},
                                         embedder=embedder, device=opts.device, base_dir=base_dir)
    backend = backend_name(opts.device)

    total = info.frame_count
    total = (total + opts.stride - 1) // opts.stride if total else None
    if total is not None and opts.max_frames is not None:
        total = min(total, opts.max_frames)

    t_start = time.perf_counter()
    with MapWriter.create(opts.out, intrinsics=intr, source_log=opts.log) as writer:
        keyframe_ids: list[int] = []
        current = {}

        def on_keyframe(kf):
            keyframe_ids.append(writer.add_keyframe(frame_index=kf.frame_index, stamp_ns=kf.stamp_ns,
                                                    world_from_camera=kf.world_from_camera, rgb=kf.rgb,
                                                    depth_m=kf.depth_m, instances=current.get("instances")))

        slam = SplatSlam(intr, cfg, device=opts.device, use_log_poses=opts.poses == "log", on_keyframe=on_keyframe)
        gt_poses: list = []
        track_s = map_s = 0.0
        try:
            bar = tqdm(reader.frames(stride=opts.stride, max_frames=opts.max_frames), total=total, unit="frame",
                       desc="build", disable=not show, dynamic_ncols=True)
            for frame in bar:
                t0 = time.perf_counter()
                rgb = resize_rgb(frame.rgb, intr.width, intr.height)
                depth = resize_nearest(frame.depth_m, intr.width, intr.height)
                inst = None if frame.instances is None else resize_nearest(frame.instances, intr.width, intr.height)
                current["instances"] = inst
                stats = slam.process(index=frame.index, stamp_ns=frame.stamp_ns, rgb=rgb, depth_m=depth,
                                     world_from_camera=frame.world_from_camera, instances=inst,
                                     labels=dict(frame.labels or {}))
                gt_poses.append(frame.world_from_camera)
                track_s += stats.tracking_s
                map_s += stats.mapping_s
                if show:
                    # align_mm: RMS point-to-plane residual of the RGB-D alignment; relocalized: frames it tracked
                    # only from a global guess; fallbacks: frames it refused;
                    # loss: the splat loss of tracking (fallback frames) or of the mapping round, when one ran
                    post = {"align_mm": f"{stats.align_rms_m * 1000:.2f}", "relocalized": slam.relocalizations,
                            "fallbacks": slam.tracking_fallbacks}
                    for loss in (stats.tracking_loss, stats.mapping_loss):
                        if math.isfinite(loss):
                            post["loss"] = f"{loss:.3g}"
                            break
                    bar.set_postfix(**post, gaussians=stats.gaussians, s_per_frame=f"{time.perf_counter() - t0:.2f}")
            bar.close()
            n_frames = len(slam.poses)
            if n_frames == 0:
                raise InputError(f"{opts.log}: no frames to build from (stride {opts.stride})")
            slam_s = time.perf_counter() - t_start

            splats = slam.gaussians.to_splats()
            n_objects = 0
            semantic_config: dict = {"segmenter": seg_name}
            if segmenter is not None and len(slam.keyframes):
                from ._semantic import semantic_pass

                sem = semantic_pass(slam.keyframes, keyframe_ids=keyframe_ids, splat_means=splats.means,
                                    intrinsics=intr, segmenter=segmenter, embedder=embedder,
                                    segmenter_name=seg_name, segmenter_section=seg_section,
                                    fuse_section=fuse_section, base_dir=base_dir, progress=show)
                splats = replace(splats, object_ids=sem.splat_object_ids)
                sem.write_to(writer)
                n_objects = len(sem.objects)
                semantic_config = sem.config
            writer.set_splats(splats)
            writer.set_frame_poses(np.asarray(slam.stamps_ns, np.int64), np.stack(slam.poses),
                                   frame_indices=np.asarray(slam.frame_indices, np.int64))
            quality = _quality(slam, gt_poses, show)
            metrics = {
                **quality,
                "frames": n_frames,
                "keyframes": len(slam.keyframes),
                "gaussians": len(splats.means),
                "seconds_per_frame": slam_s / n_frames,
                "tracking_s_per_frame": track_s / n_frames,
                "mapping_s_per_frame": map_s / n_frames,
                "raster_backend": backend,
                "tracking": "log" if opts.poses == "log" else cfg.tracking.align,
                "tracking_fallback_frames": slam.tracking_fallbacks,
                "relocalized_frames": slam.relocalizations,
                "device": opts.device,
                "poses": opts.poses,
                "preset": opts.preset,
            }
            writer.set_metrics(metrics)
            writer.set_config({"slam": cfg.to_dict(), "poses": opts.poses, "stride": opts.stride,
                               "max_frames": opts.max_frames, "downscale": opts.downscale, "device": opts.device,
                               "raster_backend": backend, **semantic_config})
        finally:
            slam.close()
    report = {"map": str(opts.out), "metrics": metrics, "objects": n_objects, "raster_backend": backend,
              "segmenter": seg_name, "intrinsics": intr.to_dict(), "seconds": time.perf_counter() - t_start}
    return {"report": report, "json": opts.json}
