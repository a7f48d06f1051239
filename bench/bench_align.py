"""Tracking benchmark (issue 21): the dense RGB-D alignment, numpy reference vs native kernels, side by side in one run.

    python -m bench.bench_align [--frames N] [--build-frames M] [--scene office] [--sizes 160x120,320x240]
                                [--no-build] [--no-write]

1. Tracking only: a simulated loop (`mapper.sim.render_frames`, Kinect-like depth noise) through `SplatSlam` with the
   `fast` preset and mapping rounds off, so `FrameStats.tracking_s` is the tracking stage exactly as `mapper build`
   runs it (pyramid, alignment to the previous frame, keyframe overlap, re-alignment to a keyframe). Each step is
   timed by wrapping the functions `_slam` calls: the per-step profile table. Both backends on the same frames.
2. The whole `fast` build (`mapper build`'s code path, `--poses slam`, no segmentation) of one simulated scene's
   first --build-frames frames with each backend: s/frame (tracking, mapping), ATE.

Nothing is tuned here (no parameter was chosen on these frames), so there is no held-back split. The machine is
shared (2 cores, other engineers' jobs): the load average is printed with the figures. Writes the `bench_align`
section of bench/RESULTS.md.
"""
from __future__ import annotations

import argparse
import itertools
import os
import tempfile
import time
from collections import defaultdict
from pathlib import Path

import numpy as np

from bench._results import emit_section
from bench._results import load_average as _load

TARGET_TRACKING_MS = 20.0


def _tracking_run(frames, intr, backend: str) -> dict:
    """Tracking-only pass over frames with GOSLAM_ALIGN=backend; per-step seconds per frame."""
    import mapper.slam._slam as slam_mod
    from mapper.slam import load_config
    from mapper.slam._keyframes import KeyframeStore

    os.environ["GOSLAM_ALIGN"] = backend
    steps: dict[str, float] = defaultdict(float)

    def timed(name, fn):
        def wrapper(*a, **kw):
            t0 = time.perf_counter()
            try:
                return fn(*a, **kw)
            finally:
                steps[name] += time.perf_counter() - t0
        return wrapper

    saved = (slam_mod.RgbdPyramid, slam_mod.align, KeyframeStore.overlap_scores, slam_mod.track_frame)

    class _TimedPyramid(slam_mod.RgbdPyramid):
        build = classmethod(lambda cls, *a, **kw: timed("pyramid (smoothing + levels)", saved[0].build)(*a, **kw))

    slam_mod.RgbdPyramid = _TimedPyramid
    align_calls = [0]

    def align_timed(*a, **kw):
        align_calls[0] += 1
        # the first call of a frame aligns to the previous frame, a second one to a keyframe
        return timed("alignment (Gauss-Newton, all calls)", saved[1])(*a, **kw)

    slam_mod.align = align_timed
    KeyframeStore.overlap_scores = timed("keyframe overlap scores", saved[2])
    slam_mod.track_frame = timed("splat-loss fallback", saved[3])
    try:
        cfg = load_config("fast").replace(mapping={"every_n_frames": 10 ** 9, "first_frame_iterations": 5})
        slam = slam_mod.SplatSlam(intr, cfg)
        poses_true, tracking_s = [], []
        for k, f in enumerate(frames):
            st = slam.process(index=k, stamp_ns=f.stamp_ns, rgb=f.rgb, depth_m=f.depth_m,
                              world_from_camera=f.world_from_camera if k == 0 else None)
            poses_true.append(f.world_from_camera)
            if k:
                tracking_s.append(st.tracking_s)
        from mapper.slam import ate_rmse_cm

        ate = ate_rmse_cm(np.stack(slam.poses), np.stack(poses_true))
        fallbacks = slam.tracking_fallbacks
        slam.close()
    finally:
        slam_mod.RgbdPyramid, slam_mod.align, KeyframeStore.overlap_scores, slam_mod.track_frame = saved
        os.environ.pop("GOSLAM_ALIGN", None)
    n = max(1, len(tracking_s))
    per_step = {k: v / n for k, v in steps.items()}
    per_step["other (guess, poses, bookkeeping)"] = max(0.0, float(np.sum(tracking_s)) / n - sum(per_step.values()))
    return {"tracking_ms": 1000 * float(np.mean(tracking_s)), "tracking_ms_median": 1000 * float(np.median(tracking_s)),
            "steps_ms": {k: 1000 * v for k, v in per_step.items()}, "ate_cm": ate, "fallbacks": fallbacks,
            "align_calls_per_frame": align_calls[0] / n}


def _build_run(log: Path, out: Path, backend: str, max_frames: int) -> tuple[dict, float]:
    from mapper._build import BuildOptions, build_map

    os.environ["GOSLAM_ALIGN"] = backend
    try:
        t0 = time.perf_counter()
        m = build_map(BuildOptions(log=log, out=out, preset="fast", segmenter="none", max_frames=max_frames)).metrics
        return m, (time.perf_counter() - t0) / max(1, m["frames"])
    finally:
        os.environ.pop("GOSLAM_ALIGN", None)


def main(argv=None) -> int:
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--frames", type=int, default=40, help="tracking-only frames per size (default 40)")
    p.add_argument("--loop-frames", type=int, default=300, help="frames of the simulated loop (sets the motion)")
    p.add_argument("--build-frames", type=int, default=100, help="frames of the whole fast build (default 100)")
    p.add_argument("--scene", default="office")
    p.add_argument("--sizes", default="160x120,320x240")
    p.add_argument("--no-build", action="store_true", help="skip the whole-build comparison")
    p.add_argument("--workdir", type=Path, default=Path(tempfile.gettempdir()) / "goslam-bench-align")
    p.add_argument("--no-write", action="store_true")
    args = p.parse_args(argv)

    from mapper.sim import intrinsics_for, make_scene, render_frames, simulate_log
    from mapper.slam._align import native_align_available

    if not native_align_available():
        print("mapper.slam._align_native_ext is not built: nothing to compare (python setup.py build_ext --inplace)")
        return 1
    load_before = _load()
    lines = [f"Machine: {os.cpu_count()} cores shared with other jobs; load average (1/5/15 min) at the start "
             f"{load_before}. Scene `{args.scene}`, a {args.loop_frames}-frame loop with Kinect-like depth noise, "
             f"`fast` preset. Times are wall clock per frame.", ""]
    track_rows = []
    profiles = {}
    for size in [s for s in args.sizes.split(",") if s]:
        w, h = (int(x) for x in size.split("x"))
        scene = make_scene(args.scene)
        frames = list(itertools.islice(render_frames(scene, frames=args.loop_frames, width=w, height=h,
                                                     depth_noise=True), args.frames))
        intr = intrinsics_for(width=w, height=h)
        res = {b: _tracking_run(frames, intr, b) for b in ("numpy", "native")}
        profiles[size] = res
        for b in ("numpy", "native"):
            r = res[b]
            print(f"{size} {b:6s} tracking {r['tracking_ms']:.1f} ms/frame (median {r['tracking_ms_median']:.1f})  "
                  f"ATE {r['ate_cm']:.3f} cm  fallbacks {r['fallbacks']}  load {_load()}", flush=True)
        track_rows.append((size, res))
    lines += ["### Tracking only (ms/frame, mean over frames 1..N; the profile per step)", ""]
    lines.append("| size | frames | numpy ms/frame | native ms/frame | speed-up | ATE cm numpy | ATE cm native | "
                 f"<= {TARGET_TRACKING_MS:.0f} ms |")
    lines.append("|---|---|---|---|---|---|---|---|")
    for size, res in track_rows:
        a, b = res["numpy"], res["native"]
        lines.append(f"| {size} | {args.frames} | {a['tracking_ms']:.1f} | {b['tracking_ms']:.1f} | "
                     f"{a['tracking_ms'] / max(b['tracking_ms'], 1e-9):.1f}x | {a['ate_cm']:.3f} | {b['ate_cm']:.3f} | "
                     f"{'yes' if b['tracking_ms'] <= TARGET_TRACKING_MS else 'no'} |")
    lines.append("")
    for size, res in track_rows:
        lines.append(f"Profile at {size} (ms/frame; {res['native']['align_calls_per_frame']:.2f} alignment calls "
                     "per frame: to the previous frame, then to a keyframe):")
        lines.append("")
        lines.append("| step | numpy | native |")
        lines.append("|---|---|---|")
        for step in res["numpy"]["steps_ms"]:
            lines.append(f"| {step} | {res['numpy']['steps_ms'][step]:.1f} | "
                         f"{res['native']['steps_ms'].get(step, 0.0):.1f} |")
        lines.append("")

    if not args.no_build:
        args.workdir.mkdir(parents=True, exist_ok=True)
        log = args.workdir / f"{args.scene}_{args.loop_frames}_160x120.mcap"
        if not log.exists():
            simulate_log(args.scene, log, frames=args.loop_frames, width=160, height=120, progress=False)
        lines += [f"### Whole `fast` build, {args.scene}, first {args.build_frames} of {args.loop_frames} frames, "
                  "160x120 (`mapper build` code path, `--poses slam`)", "",
                  "| alignment | s/frame | tracking s/frame | mapping s/frame | ATE cm | load after |",
                  "|---|---|---|---|---|---|"]
        built = {}
        for b in ("numpy", "native"):
            m, wall = _build_run(log, args.workdir / f"map_{b}", b, args.build_frames)
            built[b] = m
            print(f"build {b:6s} {wall:.3f} s/frame  tracking {m['tracking_s_per_frame']:.3f}  mapping "
                  f"{m['mapping_s_per_frame']:.3f}  ATE {m['ate_rmse_cm']:.3f} cm  load {_load()}", flush=True)
            lines.append(f"| {b} | {wall:.3f} | {m['tracking_s_per_frame']:.3f} | {m['mapping_s_per_frame']:.3f} | "
                         f"{m['ate_rmse_cm']:.3f} | {_load()} |")
        a, n = built["numpy"]["ate_rmse_cm"], built["native"]["ate_rmse_cm"]
        lines += ["", f"ATE native / numpy: {n / max(a, 1e-12):.3f} (bound: within 10 %: "
                      f"{'met' if abs(n - a) <= 0.1 * a else 'NOT met'})."]
    lines += ["", f"Load average at the end: {_load()}."]
    emit_section("bench_align", lines, write=not args.no_write)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
