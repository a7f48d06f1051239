"""Child of bench_map_step: one mapping step's CPU time for the checkout on PYTHONPATH (run by file path, so a
baseline checkout without this file is measured by the same code).

    python bench/_map_step_probe.py FRAMES_PKL ROUNDS STEPS

A map seeded from frame 0 (every valid pixel, `fast`'s init), three views (frames 0, 5, 10 at their true poses),
`optimise_map` rounds of STEPS Adam steps with `fast`'s mapping config. Prints one JSON line: the median and best
CPU ms per step over ROUNDS rounds (a warm-up round first), the SSIM term's forward + backward CPU ms alone, the
Gaussian count and the final round's mean loss (the two checkouts must agree on it).
"""
from __future__ import annotations

import json
import pickle
import statistics
import sys
import time


def main(path: str, rounds: int, steps: int) -> dict:
    import mapper  # noqa: F401  (before torch: mapper sets the OpenMP wait policy)
    import numpy as np
    import torch

    from mapper.slam import load_config
    from mapper.slam._gaussians import GaussianMap, seed_gaussians
    from mapper.slam._mapping import View, frame_tensors, optimise_map
    from mapper.slam._metrics import ssim, ssim_target

    torch.set_num_threads(1)
    with open(path, "rb") as f:
        intr, frames = pickle.load(f)
    cfg = load_config("fast")
    views = []
    for fr in (frames[0], frames[5], frames[10]):
        rgb, depth = frame_tensors(fr.rgb, fr.depth_m, device="cpu")
        views.append(View(rgb, depth, torch.tensor(np.linalg.inv(fr.world_from_camera), dtype=torch.float32)))
    gmap = GaussianMap()
    rgb, depth = frame_tensors(frames[0].rgb, frames[0].depth_m, device="cpu")
    gmap.add(*seed_gaussians(rgb, depth, torch.tensor(frames[0].world_from_camera, dtype=torch.float32), intr,
                             depth > 0, subsample_px=1, scale_factor=cfg.init.scale_factor,
                             opacity_logit=cfg.init.opacity_logit, max_depth_m=cfg.init.max_depth_m,
                             edge_rel=cfg.densify.edge_mask_rel))
    n = len(gmap)
    state = {k: v.clone() for k, v in gmap.parameters().items()}
    optimise_map(gmap, views, intr, cfg.mapping, iterations=steps)        # warm-up
    per_step, loss = [], float("nan")
    for _ in range(rounds):
        gmap.set_parameters({k: v.clone() for k, v in state.items()})    # the same start every round
        c0 = time.process_time()
        loss = optimise_map(gmap, views, intr, cfg.mapping, iterations=steps)
        per_step.append(1000 * (time.process_time() - c0) / steps)
    a = views[0].rgb.clone().mul_(0.9).add_(0.05).requires_grad_(True)
    tgt = ssim_target(views[1].rgb)
    ssim_ms = []
    for _ in range(rounds * 4):
        c0 = time.process_time()
        (1 - ssim(a, views[1].rgb, target=tgt)).backward()
        ssim_ms.append(1000 * (time.process_time() - c0))
    return {"step_cpu_ms": statistics.median(per_step), "step_cpu_ms_best": min(per_step),
            "ssim_cpu_ms": statistics.median(ssim_ms), "gaussians": n, "loss": loss}


if __name__ == "__main__":
    print(json.dumps(main(sys.argv[1], int(sys.argv[2]), int(sys.argv[3]))))
