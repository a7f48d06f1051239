"""Simulator speed: seconds to simulate N frames (default 300 at 160x120) of each scene.

    python -m bench.bench_sim [--frames N] [--width W] [--height H] [--scenes office,living] [--no-write]

Reports the render-only time (ray cast + shading) and the full `simulate_log` time (render + encode + MCAP),
side by side in one run, and replaces the `sim` section of bench/RESULTS.md.
"""
from __future__ import annotations

import argparse
import os
import platform
import tempfile
import time
from pathlib import Path

from mapper.sim import SCENES, make_scene, render_frames, simulate_log


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(prog="python -m bench.bench_sim", description=__doc__.splitlines()[0])
    ap.add_argument("--frames", type=int, default=300)
    ap.add_argument("--width", type=int, default=160)
    ap.add_argument("--height", type=int, default=120)
    ap.add_argument("--scenes", default=",".join(SCENES))
    ap.add_argument("--no-write", action="store_true", help="do not update bench/RESULTS.md")
    args = ap.parse_args(argv)
    scenes = [s for s in args.scenes.split(",") if s]
    rows = []
    with tempfile.TemporaryDirectory() as tmp:
        for name in scenes:
            scene = make_scene(name, seed=0)
            t0 = time.perf_counter()
            for _ in render_frames(scene, frames=args.frames, width=args.width, height=args.height):
                pass
            render_s = time.perf_counter() - t0
            t0, c0 = time.perf_counter(), time.process_time()
            out = simulate_log(name, Path(tmp) / f"{name}.mcap", frames=args.frames, width=args.width,
                               height=args.height, progress=False)
            log_s, log_cpu = time.perf_counter() - t0, time.process_time() - c0
            size_mib = out.stat().st_size / 2**20
            t0 = time.perf_counter()
            simulate_log(name, Path(tmp) / f"{name}_noise.mcap", frames=args.frames, width=args.width,
                         height=args.height, depth_noise=True, progress=False)
            noise_s = time.perf_counter() - t0
            rows.append((name, len(scene.objects), render_s, log_s, log_cpu, noise_s, size_mib))
            print(f"{name:8s} objects={len(scene.objects):2d} render={render_s:6.2f}s simulate_log={log_s:6.2f}s (cpu {log_cpu:5.2f}s) "
                  f"with --depth-noise={noise_s:6.2f}s  log={size_mib:.1f} MiB  "
                  f"({args.frames / log_s:.0f} frames/s)")
    md = [f"## sim: `mapper simulate`, {args.frames} frames at {args.width}x{args.height}",
          "",
          f"Machine: {platform.processor() or platform.machine()}, {os.cpu_count()} CPUs "
          f"(shared by several engineers: wall-clock seconds of one run, plus the process CPU seconds, which load"
          f" from others inflates less; open3d RaycastingScene on the CPU).",
          "",
          "| scene | objects | render only (s) | simulate_log (s) | simulate_log CPU (s) | with --depth-noise (s) | log (MiB) |",
          "|---|---|---|---|---|---|---|"]
    for name, n, r, s, c, z, mib in rows:
        md.append(f"| {name} | {n} | {r:.2f} | {s:.2f} | {c:.2f} | {z:.2f} | {mib:.1f} |")
    if not args.no_write:
        from bench._results import write_section

        write_section("sim", "\n".join(md))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
