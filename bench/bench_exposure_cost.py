"""What the per-keyframe exposure (issue 17, `[mapping] lr_exposure`) costs a mapping round: one `fast` round
(`optimise_map`, the preset's 8 steps over the current frame and 4 keyframes) with the exposure off and on,
alternating in one process, CPU ms per step (median of ROUNDS rounds); and the once-per-round closed-form fit
(`fit_exposure`, a ratio of means, on the render densify makes anyway).

    python -m bench.bench_exposure_cost [--log LOG] [--sizes 80x60,160x120] [--rounds 12] [--no-write]

The map: seeded from frame 0 of the log at its true pose, densified from frames 5..20 (every 5th); the views:
frames 0, 5, .., 20, the exposures of frames 5.. from the fit. Writes the `bench_exposure_cost` section.
"""
from __future__ import annotations

import argparse
import dataclasses
import statistics
import time
from pathlib import Path

import mapper  # noqa: F401  (before torch: the OpenMP wait policy)


def measure(log: Path, width: int, height: int, rounds: int) -> dict:
    import numpy as np
    import torch

    from mapper.ingest import LogReader
    from mapper.slam import load_config, resize_nearest, resize_rgb
    from mapper.slam._gaussians import GaussianMap, seed_gaussians
    from mapper.slam import _mapping
    from mapper.slam._mapping import View, densify, fit_exposure, frame_tensors, identity_exposure

    torch.set_num_threads(1)
    reader = LogReader(log)
    intr = reader.intrinsics.scaled(width / reader.intrinsics.width)
    frames = [f for f in reader.frames(max_frames=21)][::5]
    cfg = load_config("fast")
    views, gmap = [], GaussianMap()
    fit_ms = []
    for i, fr in enumerate(frames):
        rgb, depth = frame_tensors(resize_rgb(fr.rgb, width, height), resize_nearest(fr.depth_m, width, height),
                                   device="cpu")
        pose = torch.tensor(fr.world_from_camera, dtype=torch.float32)
        cam = torch.linalg.inv(pose)
        exposure = None
        if i == 0:
            gmap.add(*seed_gaussians(rgb, depth, pose, intr, depth > 0, subsample_px=1,
                                     scale_factor=cfg.init.scale_factor, opacity_logit=cfg.init.opacity_logit,
                                     max_depth_m=cfg.init.max_depth_m, edge_rel=cfg.densify.edge_mask_rel))
        else:
            with torch.no_grad():
                r = gmap.render(cam, intr)
            c0 = time.process_time()
            exposure = fit_exposure(r.color, rgb, (r.silhouette > 0.99) & (depth > 0), prior=identity_exposure())
            fit_ms.append(1000 * (time.process_time() - c0))
            densify(gmap, rgb, depth, pose, cam, intr, cfg.densify, cfg.init, rendered=r, exposure=exposure)
        views.append(View(rgb, depth, cam, exposure, i))
    steps = cfg.mapping.iterations
    per_step = {"off": [], "on": []}
    for k in range(rounds + 1):                                   # round 0 of each: warm-up
        for mode in ("off", "on") if k % 2 else ("on", "off"):
            mc = dataclasses.replace(cfg.mapping, lr_exposure=0.0 if mode == "off" else cfg.mapping.lr_exposure)
            vs = views if mode == "on" else [View(v.rgb, v.depth_m, v.camera_from_world) for v in views]
            saved = {n: t.clone() for n, t in gmap.parameters().items()}
            c0 = time.process_time()
            _mapping.optimise_map(gmap, vs, intr, mc, iterations=steps)
            if k:
                per_step[mode].append(1000 * (time.process_time() - c0) / steps)
            gmap.set_parameters(saved)                            # every round from the same map
    off, on = statistics.median(per_step["off"]), statistics.median(per_step["on"])
    return {"size": f"{width}x{height}", "gaussians": len(gmap), "off_ms": off, "on_ms": on,
            "fit_ms": statistics.median(fit_ms), "ratio": on / off}


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--log", type=Path, default=Path("/tmp/goslam-bench-loop/office_laps_1000_kinect.mcap"))
    ap.add_argument("--sizes", default="80x60,160x120")
    ap.add_argument("--rounds", type=int, default=12)
    ap.add_argument("--no-write", action="store_true")
    args = ap.parse_args(argv)
    from bench._results import load_average

    rows = [measure(args.log, *map(int, s.split("x")), args.rounds) for s in args.sizes.split(",")]
    lines = [f"## Per-keyframe exposure: the mapping round's cost (`python -m bench.bench_exposure_cost --sizes "
             f"{args.sizes} --rounds {args.rounds}`)", "",
             f"Log {args.log.name}, load average {load_average()}; one `fast` round (8 steps, 5 views: frames 0, 5, "
             "10, 15, 20 at their true poses), exposure off (`lr_exposure` 0) and on alternating, every round from "
             "the same map; CPU ms per step, median of the rounds, one thread. fit: the closed-form exposure fit of "
             "one frame against the render densify makes anyway (once per round).", "",
             "| size | Gaussians | step off ms | step on ms | on / off | fit ms |", "|---|---:|---:|---:|---:|---:|"]
    for r in rows:
        lines.append(f"| {r['size']} | {r['gaussians']} | {r['off_ms']:.2f} | {r['on_ms']:.2f} | {r['ratio']:.3f} | "
                     f"{r['fit_ms']:.2f} |")
    from bench._results import publish

    publish("bench_exposure_cost", "\n".join(lines), write=not args.no_write)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
