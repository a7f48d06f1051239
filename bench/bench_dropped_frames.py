"""Tracking across dropped frames: SLAM on every k-th frame of the simulated loops, with and without relocalisation.

    python -m bench.bench_dropped_frames [--scenes office,living,bedroom] [--strides 8,12] [--preset fast]
                                         [--depth-noise] [--dir DIR] [--jobs 3] [--no-write]

Keeping every k-th frame of a 300-frame loop is a log that dropped k - 1 frames in a row everywhere (at k = 8 about
13-23 cm and 5-14 degrees between frames). Only the SLAM runs (no segmentation or map writing). The logs are those of
`bench_build` (simulated when missing; --depth-noise: its Kinect-like noisy ones). Writes the `bench_dropped_frames`
(`bench_dropped_frames_noisy`) section of bench/RESULTS.md.
"""
from __future__ import annotations

import argparse
import os
import platform
import time
from concurrent.futures import ProcessPoolExecutor
from pathlib import Path

from bench._results import write_section
from bench.bench_build import default_dir, simulate_logs



def _track(log: str, stride: int, preset: str, relocalize: bool) -> dict:
    os.environ.setdefault("OMP_NUM_THREADS", "1")
    import numpy as np
    import torch

    torch.set_num_threads(1)
    from mapper.ingest import LogReader
    from mapper.slam import load_config
    from mapper.slam._metrics import ate_rmse_cm
    from mapper.slam._slam import SplatSlam

    cfg = load_config(preset).replace(tracking={"relocalize": relocalize})
    reader = LogReader(log)
    slam = SplatSlam(reader.intrinsics, cfg)
    truth, track_s = [], 0.0
    t0 = time.perf_counter()
    for f in reader.frames(stride=stride):
        stats = slam.process(index=f.index, stamp_ns=f.stamp_ns, rgb=f.rgb, depth_m=f.depth_m,
                             world_from_camera=f.world_from_camera)
        truth.append(f.world_from_camera)
        track_s += stats.tracking_s
    n = len(slam.poses)
    return dict(frames=n, ate_cm=ate_rmse_cm(np.stack(slam.poses), np.stack(truth)), relocalized=slam.relocalizations,
                fallbacks=slam.tracking_fallbacks, track_s=track_s / n, total_s=(time.perf_counter() - t0) / n)


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--scenes", default="office,living,bedroom")
    ap.add_argument("--strides", default="8,12")
    ap.add_argument("--preset", default="fast", choices=("fast", "accurate"))
    ap.add_argument("--depth-noise", action="store_true")
    ap.add_argument("--dir", type=Path, default=None, help="default /tmp/goslam-bench-build[-noisy]")
    ap.add_argument("--jobs", type=int, default=3, help="runs at a time (each single-threaded)")
    ap.add_argument("--no-write", action="store_true")
    args = ap.parse_args(argv)
    scenes, strides = args.scenes.split(","), [int(s) for s in args.strides.split(",")]
    args.dir = args.dir or default_dir(args.depth_noise)
    section = "bench_dropped_frames" + ("_noisy" if args.depth_noise else "")
    if not simulate_logs(args.dir, scenes, depth_noise=args.depth_noise):
        return 1
    cases = [(scene, stride, reloc) for stride in strides for scene in scenes for reloc in (False, True)]
    with ProcessPoolExecutor(max_workers=args.jobs) as pool:
        futures = {c: pool.submit(_track, str(args.dir / f"{c[0]}.mcap"), c[1], args.preset, c[2]) for c in cases}
        results = {c: f.result() for c, f in futures.items()}
    flags = f" --preset {args.preset} --scenes {args.scenes} --strides {args.strides}" + (
        " --depth-noise" if args.depth_noise else "")
    lines = [f"## Tracking across dropped frames (`python -m bench.bench_dropped_frames{flags}`)", "",
             f"Machine: {platform.machine()}, {os.cpu_count()} CPUs (shared), {args.jobs} runs at a time, single-threaded "
             f"each. SLAM only, preset `{args.preset}`, on every k-th frame of the simulated 300-frame loops "
             f"(`bench_build`'s logs{', with Kinect-like depth noise and holes' if args.depth_noise else ''}): k - 1 "
             "frames dropped between any two. Relocalisation: when the alignment from "
             "the constant-velocity guess is refused, FPFH + RANSAC motion guesses refined and vetted by the same "
             "alignment (`[tracking] relocalize`).", "",
             "| scene | every k-th frame | frames | relocalisation | ATE cm | relocalised frames | fallback frames "
             "| tracking s/frame |",
             "|---|---:|---:|---|---:|---:|---:|---:|"]
    for scene, stride, reloc in cases:
        r = results[(scene, stride, reloc)]
        line = (f"| {scene} | {stride} | {r['frames']} | {'on' if reloc else 'off'} | {r['ate_cm']:.2f} | "
                f"{r['relocalized']} | {r['fallbacks']} | {r['track_s']:.2f} |")
        print(line, flush=True)
        lines.append(line)
    if not args.no_write:
        write_section(section, "\n".join(lines))
        print(f"wrote section {section} of bench/RESULTS.md")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
