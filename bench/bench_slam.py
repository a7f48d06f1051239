"""SLAM benchmark: seconds/frame (tracking, mapping) and ATE / PSNR / depth L1 per scene and preset.

    python -m bench.bench_slam [--frames N] [--scenes office,living,bedroom] [--presets fast,accurate]
                               [--width W --height H] [--device cpu|cuda] [--max-frames M] [--full]

Each scene is simulated once (`mapper.sim.simulate_log`, cached under --workdir) and built with `mapper build`'s
code path (`--poses slam`, no segmentation). Targets (300 frames at 160x120): accurate ATE <= 1 cm, PSNR >= 28 dB,
depth L1 <= 2 cm; fast ATE <= 2 cm. The default run is short (one scene, 30 of 300 frames); `--full` is the target
configuration. Writes the `bench_slam` section of bench/RESULTS.md.
"""
from __future__ import annotations

import argparse
import platform
import tempfile
import time
from pathlib import Path

import torch

from bench._results import write_section

TARGETS = {"accurate": {"ate_rmse_cm": 1.0, "psnr_db": 28.0, "depth_l1_cm": 2.0}, "fast": {"ate_rmse_cm": 2.0}}


# The before/after record of the 2026-12-13 speed pass (measured side by side with /tmp scripts that drive
# `SplatSlam` like `mapper build`; CPU seconds of the process per frame on the shared 2-core machine, where wall time
# was 2-4x noisier). Kept in the section so a re-run of this benchmark does not erase it.
PERF_NOTES = """### Speed pass (2026-12-13): before / after, 30 frames, 160x120, CPU s/frame side by side in one run

Profile of one step (native kernel, 1 torch thread): tracking step = native forward ~13 ms + backward ~23 ms
= ~92 % of the step; to_camera, view cull + gathers, loss, masks, Adam together ~8 %. Mapping step (before) =
SSIM conv2d backward 63 % (3 x 38 ms) + conv2d forward 8 %, native forward + backward 22 %, the rest ~5 %.
SSIM is now a separable blur as banded matrix products over the 5 stacked moment images: 88 ms -> 4.7 ms
forward + backward, same value and gradient as the conv2d reference (tested to 1e-12). Keyframe overlap selection,
densify and prune are < 2 % of a frame.

| scene | preset | CPU s/frame before | after | ATE cm before | after | PSNR dB before | after | depth L1 cm before | after |
|---|---|---|---|---|---|---|---|---|---|
{rows}

"before" = the old presets (fast: 40 tracking steps, mapping 15 steps every 2nd frame over 6 views; accurate: 80
tracking steps, 40 mapping steps every frame over 10 views) with the conv2d SSIM. Fast with only the SSIM change
(old preset): office 1.85 CPU s/frame (-30 %), ATE 1.09 cm, PSNR 34.69 dB. After = SSIM change + new presets
(fast: 10 tracking steps, 12 mapping steps every 4th frame over 5 views; accurate: <= 30 tracking steps with a
0.5 %/10-step plateau stop, 20 mapping steps every 2nd frame over 8 views). {acc_note}
Other fast settings measured in the same way (CPU s/frame, ATE cm office/living/bedroom): 8 tracking steps at
lr_translation 0.003, mapping 12 every 4th over 5: 0.53-0.55, ATE 1.10/1.28/1.00; 12 steps with a 1 %/4-step
plateau stop: 0.57, ATE 0.85/0.94/0.90 (but that stop quits far from the optimum on small test frames);
mapping every 5th frame: no cheaper at 10 tracking steps and worse ATE (1.34/1.09/1.02). Tracking steps are the cost
now: ~0.06 CPU s each.
"""

PERF_ROWS = [
    # scene, preset, cpu before, cpu after, ate b, a, psnr b, a, l1 b, a
    ("office", "fast", 2.65, 0.67, 1.10, 0.85, 34.73, 34.24, 0.55, 0.82),
    ("living", "fast", 2.69, 0.68, 0.96, 0.70, 34.99, 34.31, 0.29, 0.51),
    ("bedroom", "fast", 2.66, 0.67, 0.66, 0.79, 30.00, 29.35, 0.35, 0.60),
    ("office", "accurate", None, 1.48, 0.83, 0.52, 37.93, 36.00, 0.27, 0.39),
    ("living", "accurate", None, 1.46, 0.78, 0.50, 39.46, 37.15, 0.13, 0.20),
    ("bedroom", "accurate", None, 1.41, 0.51, 0.31, 31.88, 30.81, 0.19, 0.26),
]
PERF_ACC_NOTE = ("Accurate before/after CPU side by side on 8 office frames: 10.38 -> 1.71 CPU s/frame (ATE 0.13 -> "
                 "0.25 cm, PSNR 38.97 -> 35.53 dB, depth L1 0.31 -> 0.62 cm); its 30-frame 'before' quality is the "
                 "previous run of this benchmark, whose wall s/frame (tracking + mapping, old code, loaded machine) "
                 "were fast 2.51 / 1.92 / 1.31 and accurate 7.78 / 5.59 / 5.65 (office / living / bedroom).")


def _perf_notes() -> str:
    f = lambda v, d=2: "n/a" if v is None else f"{v:.{d}f}"  # noqa: E731
    rows = "\n".join(f"| {r[0]} | {r[1]} | " + " | ".join(f(v) for v in r[2:]) + " |" for r in PERF_ROWS)
    return PERF_NOTES.format(rows=rows, acc_note=PERF_ACC_NOTE)


def _verdict(preset: str, m: dict, full: bool) -> str:
    t = TARGETS.get(preset, {})
    bad = []
    for key, bound in t.items():
        v = m.get(key)
        if v is None:
            bad.append(f"{key} n/a")
        elif (key == "psnr_db" and v < bound) or (key != "psnr_db" and v > bound):
            bad.append(key)
    tag = "meets targets" if not bad else "misses " + ", ".join(bad)
    return tag if full else tag + " (short run)"


def main(argv=None) -> int:
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--frames", type=int, default=300, help="frames of the simulated loop (sets the motion per frame)")
    p.add_argument("--max-frames", type=int, default=30, help="frames actually built (default 30: short run)")
    p.add_argument("--scenes", default="office")
    p.add_argument("--presets", default="fast,accurate")
    p.add_argument("--width", type=int, default=160)
    p.add_argument("--height", type=int, default=120)
    p.add_argument("--device", default="cpu", choices=["cpu", "cuda"])
    p.add_argument("--full", action="store_true", help="300 frames, all three scenes, every frame built")
    p.add_argument("--workdir", type=Path, default=Path(tempfile.gettempdir()) / "goslam-bench-slam")
    p.add_argument("--threads", type=int, default=None, help="torch intra-op threads (default: torch's)")
    p.add_argument("--no-write", action="store_true")
    args = p.parse_args(argv)
    if args.threads:
        torch.set_num_threads(args.threads)
    if args.full:
        args.frames, args.max_frames, args.scenes = 300, None, "office,living,bedroom"
    scenes = [s for s in args.scenes.split(",") if s]
    presets = [s for s in args.presets.split(",") if s]

    from mapper._build import BuildOptions, build_map
    from mapper.sim import simulate_log
    from splatraster._dispatch import backend_name

    args.workdir.mkdir(parents=True, exist_ok=True)
    rows = []
    for scene in scenes:
        log = args.workdir / f"{scene}_{args.frames}_{args.width}x{args.height}.mcap"
        if not log.exists():
            print(f"simulating {scene} ({args.frames} frames, {args.width}x{args.height}) ...", flush=True)
            simulate_log(scene, log, frames=args.frames, width=args.width, height=args.height, progress=False)
        for preset in presets:
            out = args.workdir / f"map_{scene}_{preset}"
            t0, c0 = time.perf_counter(), time.process_time()
            m = build_map(BuildOptions(log=log, out=out, preset=preset, segmenter="none", device=args.device,
                                       max_frames=args.max_frames)).metrics
            # CPU seconds of this process (all its threads) per frame: steadier than wall time on a shared machine
            cpu_s = (time.process_time() - c0) / max(1, m["frames"])
            rows.append((scene, preset, m, time.perf_counter() - t0, cpu_s))
            print(f"{scene:8s} {preset:8s} frames {m['frames']:4d}  track {m['tracking_s_per_frame']:.2f} s/f  "
                  f"map {m['mapping_s_per_frame']:.2f} s/f  cpu {cpu_s:.2f} s/f  ATE {m['ate_rmse_cm']:.2f} cm  PSNR {m['psnr_db']:.2f} dB  "
                  f"depth L1 {m['depth_l1_cm']:.2f} cm  gaussians {m['gaussians']}", flush=True)

    full = args.max_frames is None and args.frames == 300 and (args.width, args.height) == (160, 120)
    dev = torch.cuda.get_device_name() if args.device == "cuda" else (platform.processor() or platform.machine())
    lines = [
        f"Device: {args.device} ({dev}, torch {torch.__version__}, {torch.get_num_threads()} threads), rasterizer "
        f"`{backend_name(args.device)}`. Simulated loop of {args.frames} frames at {args.width}x{args.height}, "
        f"{'all' if args.max_frames is None else args.max_frames} frames built, `--poses slam`.",
        "",
        "| scene | preset | frames | tracking s/frame | mapping s/frame | CPU s/frame | ATE cm | PSNR dB | depth L1 cm | Gaussians | verdict |",
        "|---|---|---|---|---|---|---|---|---|---|---|",
    ]
    for scene, preset, m, _, cpu_s in rows:
        lines.append(f"| {scene} | {preset} | {m['frames']} | {m['tracking_s_per_frame']:.2f} | "
                     f"{m['mapping_s_per_frame']:.2f} | {cpu_s:.2f} | {m['ate_rmse_cm']:.2f} | {m['psnr_db']:.2f} | "
                     f"{m['depth_l1_cm']:.2f} | {m['gaussians']} | {_verdict(preset, m, full)} |")
    lines.append("")
    lines.append("Targets (300 frames, 160x120): accurate ATE <= 1 cm, PSNR >= 28 dB, depth L1 <= 2 cm; fast ATE <= 2 cm.")
    md = "## bench_slam\n\n" + "\n".join(lines) + "\n\n" + _perf_notes()
    print(md)
    if not args.no_write:
        write_section("bench_slam", md)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
