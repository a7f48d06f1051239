"""Child of bench_map_step: one mapping step's CPU time, before and after issue 21's torch-side changes, in one
process (the shared machine's load swings CPU ms/step by +-30 % between processes: only an interleaved comparison
resolves a few ms).

    python bench/_map_step_probe.py FRAMES_PKL ROUNDS STEPS

`before` swaps main@7ebb8de's code back in for the two changes: the SSIM term through autograd over unblocked
banded products (`ssim` / `ssim_target` as they were) and the unfused Adam; `after` is the checkout's code. Rounds
alternate before / after.

A map seeded from frame 0 (every valid pixel, `fast`'s init), three views (frames 0, 5, 10 at their true poses),
`optimise_map` rounds of STEPS Adam steps with `fast`'s mapping config. Prints one JSON line: the median and best
CPU ms per step over ROUNDS rounds (a warm-up round first), the SSIM term's forward + backward CPU ms alone, the
Gaussian count and the final round's mean loss (before and after must agree on it), per side.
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
    from mapper.slam import _metrics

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
    sides = {"before": _before(), "after": {}}
    per_step: dict = {k: [] for k in sides}
    loss: dict = {}
    for r in range(rounds + 1):                                          # round 0: warm-up
        for side, patch in sides.items():
            with _patched(patch):
                gmap.set_parameters({k: v.clone() for k, v in state.items()})    # the same start every round
                c0 = time.process_time()
                loss[side] = optimise_map(gmap, views, intr, cfg.mapping, iterations=steps)
                if r:
                    per_step[side].append(1000 * (time.process_time() - c0) / steps)
    a = views[0].rgb.clone().mul_(0.9).add_(0.05).requires_grad_(True)
    ssim_ms: dict = {k: [] for k in sides}
    fns = {"before": sides["before"]["ssim"], "after": _metrics.ssim}
    tgts = {"before": sides["before"]["ssim_target"](views[1].rgb), "after": _metrics.ssim_target(views[1].rgb)}
    for _ in range(rounds * 4):
        for side, fn in fns.items():
            c0 = time.process_time()
            (1 - fn(a, views[1].rgb, target=tgts[side])).backward()
            ssim_ms[side].append(1000 * (time.process_time() - c0))
    out = {"gaussians": n}
    for side in sides:
        out[side] = {"step_cpu_ms": statistics.median(per_step[side]), "step_cpu_ms_best": min(per_step[side]),
                     "ssim_cpu_ms": statistics.median(ssim_ms[side]), "loss": loss[side]}
    return out


def _before() -> dict:
    """main@7ebb8de's SSIM-with-target and Adam, to swap into `mapper.slam._mapping`."""
    import torch

    from mapper.slam._metrics import _band, _ssim_map

    def ssim_target(b):
        y = b.permute(2, 0, 1)
        blurred = _band(b.shape[0], b.dtype, b.device) @ torch.cat([y, y * y]) @ _band(b.shape[1], b.dtype, b.device).T
        mu_y, eyy = blurred.split(3)
        return mu_y, eyy

    def ssim(a, b, *, target):
        x = a.permute(2, 0, 1)
        bh, bw = _band(a.shape[0], a.dtype, a.device), _band(a.shape[1], a.dtype, a.device)
        mu_y, eyy = target
        mu_x, exx, exy = (bh @ torch.cat([x, x * x, x * y_of(b)]) @ bw.T).split(3)
        return _ssim_map(mu_x, mu_y, exx - mu_x ** 2, eyy - mu_y ** 2, exy - mu_x * mu_y).mean()

    def y_of(b):
        return b.permute(2, 0, 1)

    class Adam(torch.optim.Adam):
        def __init__(self, params, **kw):
            kw.pop("fused", None)
            super().__init__(params, **kw)

    return {"ssim": ssim, "ssim_target": ssim_target, "Adam": Adam}


class _patched:
    def __init__(self, patch: dict):
        self.patch, self.saved = patch, {}

    def __enter__(self):
        import torch

        from mapper.slam import _mapping
        for name, fn in self.patch.items():
            owner = torch.optim if name == "Adam" else _mapping
            self.saved[name] = (owner, getattr(owner, name))
            setattr(owner, name, fn)

    def __exit__(self, *exc):
        for name, (owner, fn) in self.saved.items():
            setattr(owner, name, fn)


if __name__ == "__main__":
    print(json.dumps(main(sys.argv[1], int(sys.argv[2]), int(sys.argv[3]))))
