"""`mapper` command line: a thin argparse shell over typed functions (see CONTRACT.md section 2).

Each `_cmd_*` turns its arguments into one typed library call and prints what it returns (text, or `--json`).
Exit status (`schemas.report_error`): 0 ok, 2 bad usage or bad input (one-line reason on stderr), 1 internal failure.
"""
from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path


def _add_topic_flags(p: argparse.ArgumentParser) -> None:
    from .ingest import Topics

    defaults = Topics()
    for name in Topics.__dataclass_fields__:
        p.add_argument(f"--{name.replace('_', '-')}-topic", dest=f"topic_{name}", default=getattr(defaults, name),
                       metavar="TOPIC", help=f"(default {getattr(defaults, name)})")


def _topics(args: argparse.Namespace):
    from .ingest import Topics

    return Topics(**{name: getattr(args, f"topic_{name}") for name in Topics.__dataclass_fields__})


def _goslam_version() -> str:
    from importlib.metadata import PackageNotFoundError, version

    try:
        return version("goslam")
    except PackageNotFoundError:   # run from a source tree that was never installed
        return "unknown"


def _add_ingest_flags(p: argparse.ArgumentParser) -> None:
    """Choices about a real log (CONTRACT.md section 1); each default is automatic and printed by info / build."""
    p.add_argument("--world-frame", default=None, metavar="FRAME",
                   help="frame poses are expressed in (default: map, else odom, else the root of the camera's tf tree)")
    p.add_argument("--camera-frame", default=None, metavar="FRAME",
                   help="frame the poses are of (default: the colour image's frame_id)")
    p.add_argument("--max-depth", type=float, default=None, metavar="M", help="depth beyond M metres is invalid")
    p.add_argument("--tf-max-gap", type=float, default=None, metavar="S",
                   help="do not interpolate /tf across a gap longer than S seconds; those frames are dropped "
                        "(default 0.2)")


def _ingest_options(args: argparse.Namespace):
    from .ingest import IngestOptions

    gap = args.tf_max_gap
    return IngestOptions(world_frame=args.world_frame, camera_frame=args.camera_frame, max_depth_m=args.max_depth,
                         tf_max_gap_s=IngestOptions().tf_max_gap_s if gap is None else gap)


def build_parser() -> argparse.ArgumentParser:
    from .segment import segmenter_names

    parser = argparse.ArgumentParser(prog="mapper", description="Build goslam maps from ROS 2 MCAP RGB-D logs.")
    parser.add_argument("--version", action="version", version=f"%(prog)s (goslam) {_goslam_version()}")
    sub = parser.add_subparsers(dest="command", required=True)

    p = sub.add_parser("simulate", help="render a procedural indoor scene to a contract log")
    p.add_argument("--scene", required=True, help="office, living, bedroom (14-16 objects); kitchen, openoffice, "
                   "apartment (cluttered, 46-59 objects, rooms turned off the axes)")
    p.add_argument("--path", default=None, choices=["loop", "laps", "figure8", "outback", "person"],
                   help="camera path: the hand-held loop, a long path revisiting places (a lap / figure-eight / "
                        "round trip per 300 / 540 / 480 frames) or a person walking from stop to stop (default: loop "
                        "for office/living/bedroom, person for the cluttered rooms)")
    p.add_argument("--out", required=True, type=Path)
    p.add_argument("--frames", type=int, default=300)
    p.add_argument("--width", type=int, default=160)
    p.add_argument("--height", type=int, default=120)
    p.add_argument("--seed", type=int, default=0)
    p.add_argument("--depth-noise", action="store_true", help="Kinect-like depth noise and holes")
    g = p.add_argument_group("real-sensor traits (each off by default)")
    g.add_argument("--realistic", choices=["kinect", "realsense"], default=None,
                   help="every trait below at that sensor's settings (kinect: registered depth, 1/50 s exposure; "
                        "realsense: unregistered depth, 1/80 s); a trait flag given too overrides its part")
    g.add_argument("--depth-camera", choices=["registered", "unregistered"], default=None,
                   help="depth from an offset depth camera (the noise model's rig, else Kinect's), forward-projected "
                        "into colour with a z-buffer (registered) or written in its own optical frame with its "
                        "CameraInfo and /tf_static (unregistered)")
    g.add_argument("--noise-model", choices=["kinect", "realsense"], default=None,
                   help="Kinect v1 (disparity quantisation, Nguyen 2012 axial / lateral noise, projector shadow) "
                        "or RealSense D435 (z^2 stereo RMS, second-imager shadow) depth")
    g.add_argument("--exposure-drift", action="store_true", default=None,
                   help="exposure-gain and white-balance drift with auto-exposure steps (linear light, clipped)")
    g.add_argument("--motion-blur", type=float, default=None, metavar="S",
                   help="colour exposure time in seconds: mean of sub-frame renders along the motion")
    g.add_argument("--depth-edges", action="store_true", default=None,
                   help="flying pixels and missing returns at depth edges, grazing angles and dark surfaces")
    p.add_argument("--color-format", default="rgb8", choices=["rgb8", "bgr8", "jpeg", "png"])
    p.add_argument("--json", action="store_true", help="print what was written as JSON, no progress bar")

    p = sub.add_parser("import", help="convert a dataset folder to a contract log")
    p.add_argument("format", choices=["tum", "replica", "rosbag1"])
    p.add_argument("src_dir", type=Path, metavar="SRC", help="dataset folder (tum, replica) or FILE.bag (rosbag1)")
    p.add_argument("--out", required=True, type=Path)
    p.add_argument("--json", action="store_true", help="print the import summary as JSON")

    p = sub.add_parser("info", help="summarise a log")
    p.add_argument("log", type=Path)
    p.add_argument("--json", action="store_true")
    _add_topic_flags(p)
    _add_ingest_flags(p)

    p = sub.add_parser("build", help="build a map from a log")
    p.add_argument("log", type=Path)
    p.add_argument("--out", required=True, type=Path)
    p.add_argument("--preset", default="fast", choices=["fast", "accurate"])
    p.add_argument("--config", type=Path, help="TOML file overriding the preset")
    p.add_argument("--poses", default="slam", choices=["slam", "log"])
    p.add_argument("--segmenter", default=None, choices=segmenter_names(),
                   help="default: annotations when the log has instance topics, else none (backends: "
                        "docs/MODELS.md)")
    p.add_argument("--stride", type=int, default=1)
    p.add_argument("--max-frames", type=int, default=None)
    p.add_argument("--downscale", type=float, default=1.0, help="process frames at 1/F resolution")
    p.add_argument("--device", default="cpu", choices=["cpu", "cuda"])
    p.add_argument("--json", action="store_true", help="print the build summary as JSON, no progress bar")
    _add_topic_flags(p)
    _add_ingest_flags(p)
    return parser


def _sensor_traits(args: argparse.Namespace):
    from .sim import SensorTraits

    given = {k: v for k, v in (("depth_camera", args.depth_camera), ("noise_model", args.noise_model),
                                ("exposure_drift", args.exposure_drift), ("motion_blur_s", args.motion_blur),
                                ("depth_edges", args.depth_edges)) if v is not None}
    return SensorTraits.realistic(args.realistic, **given) if args.realistic else SensorTraits(**given)


def _cmd_simulate(args: argparse.Namespace) -> int:
    from .sim import simulate_log

    traits = _sensor_traits(args)
    out = simulate_log(args.scene, args.out, frames=args.frames, width=args.width, height=args.height,
                       seed=args.seed, depth_noise=args.depth_noise, color_format=args.color_format,
                       progress=False if args.json else None, path=args.path, traits=traits)
    if args.json:
        import dataclasses

        print(json.dumps({"out": str(out), "scene": args.scene, "frames": args.frames,
                          "width": args.width, "height": args.height, "seed": args.seed,
                          "sensor_traits": dataclasses.asdict(traits)}))
    elif sys.stderr.isatty():
        print(f"wrote {out}", file=sys.stderr)
    return 0


def _cmd_import(args: argparse.Namespace) -> int:
    from .importers import import_replica, import_rosbag1, import_tum

    if args.format == "rosbag1":
        res = import_rosbag1(args.src_dir, args.out, progress=not args.json)
        info = res.info
        summary = {"out": str(res.out), "written": res.written,
                   "skipped": {k: {"type": t, "count": n} for k, (t, n) in res.skipped.items()},
                   "frames": info.frame_count, "posed_frames": info.posed_frame_count,
                   "buildable": not info.lacks, "lacks": list(info.lacks)}
        if args.json:
            print(json.dumps(summary))
        else:
            print(f"wrote {res.out}: {sum(res.written.values())} messages on {len(res.written)} topics "
                  f"({sum(n for _, n in res.skipped.values())} of other types skipped); {info.frame_count} frames, "
                  f"{info.posed_frame_count} with poses" + (f"; a build would fail: {info.lacks[0]}"
                                                            if info.lacks else ""), file=sys.stderr)
        return 0

    res = {"tum": import_tum, "replica": import_replica}[args.format](args.src_dir, args.out)
    summary = {"out": str(res.out), "frames": res.frame_count, "posed_frames": res.posed_frame_count,
               "skipped": res.skipped, "intrinsics": res.intrinsics.to_dict(),
               "intrinsics_source": res.intrinsics_source}
    if args.json:
        print(json.dumps(summary))
    else:
        print(f"wrote {res.out}: {res.frame_count} frames ({res.posed_frame_count} with poses, {res.skipped} skipped), "
              f"intrinsics from {res.intrinsics_source}", file=sys.stderr)
    return 0


def _cmd_info(args: argparse.Namespace) -> int:
    from .ingest import format_info, summarise_log

    # any MCAP: a log a build could not use is still summarised (exit 0), with what the build would lack
    info = summarise_log(args.log, topics=_topics(args), options=_ingest_options(args))
    print(json.dumps(info.to_dict()) if args.json else format_info(info))
    return 0


def _cmd_build(args: argparse.Namespace) -> int:
    from ._build import BuildOptions, build_map

    opts = BuildOptions(log=args.log, out=args.out, preset=args.preset, config_path=args.config, poses=args.poses,
                        segmenter=args.segmenter, stride=args.stride, max_frames=args.max_frames,
                        downscale=args.downscale, device=args.device, topics=_topics(args),
                        ingest=_ingest_options(args))
    result = build_map(opts, progress=not args.json and sys.stderr.isatty())
    if args.json:
        print(json.dumps(result.to_json(), indent=2, sort_keys=True))
        return 0
    m = result.metrics
    parts = [f"frames {m['frames']}", f"keyframes {m['keyframes']}", f"gaussians {m['gaussians']}",
             f"objects {result.objects}", f"{m['seconds_per_frame']:.2f} s/frame ({result.raster_backend} rasterizer)"]
    if m.get("real_time_factor") is not None:   # log seconds per wall second of tracking and mapping
        parts.append(f"real-time factor {m['real_time_factor']:.2f} ({m['log_seconds']:.1f} s of log)")
    quality = [f"{name} {m[key]:.2f} {unit}" for name, key, unit in
               (("ATE", "ate_rmse_cm", "cm"), ("PSNR", "psnr_db", "dB"), ("depth L1", "depth_l1_cm", "cm"))
               if m.get(key) is not None]
    # every choice the ingest made on its own (a topic found by type, the world frame ...) is shown
    for line in result.ingest.get("choices", ()):
        print(f"mapper build: {line}", file=sys.stderr)
    if result.ingest.get("dropped_frames"):
        print(f"mapper build: frames dropped: {result.ingest['dropped_frames']}", file=sys.stderr)
    print(f"mapper build: wrote {result.map_dir}: " + ", ".join(parts))
    if quality:
        print("quality: " + ", ".join(quality))
    q = result.to_json()["keyframe_quality"]
    if q:
        worst = ", ".join(f"{r['keyframe']} ({'inf' if r['psnr_db'] is None else format(r['psnr_db'], '.1f')} dB)"
                          for r in q["worst"])
        print(f"keyframes: {len(q['degenerate'])} degenerate of {q['keyframes']}"
              + (f" ({', '.join(map(str, q['degenerate'][:20]))}{', ...' if len(q['degenerate']) > 20 else ''})"
                 if q["degenerate"] else "") + f"; worst PSNR: {worst}")
    return 0


_COMMANDS = {"simulate": _cmd_simulate, "import": _cmd_import, "info": _cmd_info, "build": _cmd_build}


def main(argv: list[str] | None = None) -> int:
    from schemas import report_error

    args = build_parser().parse_args(argv)
    import logging

    # Library warnings (log damage, dropped frames, keyframes without masks) go through `logging`: one line each on
    # stderr, never a Python source line.
    logging.basicConfig(level=logging.WARNING, format=f"mapper {args.command}: warning: %(message)s")
    try:
        return _COMMANDS[args.command](args)
    except BaseException as exc:   # noqa: BLE001  (the one error rule: schemas.report_error)
        return report_error(exc, prog=f"mapper {args.command}")


if __name__ == "__main__":
    sys.exit(main())
