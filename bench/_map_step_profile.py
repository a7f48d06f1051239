"""Child of bench_map_step: where one mapping step's CPU time goes, stage by stage (issue 21).

    python bench/_map_step_profile.py FRAMES_PKL STEPS

The map: seeded from frame 0 (every valid pixel, `fast`'s init), then densified from frames 5 and 10 at their true
poses (`densify`, timed: the once-per-round stage); three views (frames 0, 5, 10). A step is `optimise_map`'s step
(`_target_loss`, backward, Adam) taken apart at its seams, each stage timed on its own (process CPU time, so the
shared machine's load does not count), the same calls in the same order as `_target_loss` makes them:

  view culling + gathers  `view_mask`, the index_select of the in-view parameters, sigmoid (and their backward)
  projection / covariance `to_camera` in torch (and its backward) + the kernel's per-Gaussian projection
  binning / sort          the kernel's depth sort and tile lists
  forward raster          the kernel's per-tile compositing
  backward raster         the kernel's per-tile backward
  backward chain          the kernel's chain rule through the projection (2D -> camera-frame gradients)
  glue                    the autograd Function's tensor conversions and the kernel calls' remainder
  SSIM                    the SSIM term forward + backward
  loss (L1, depth)        the other loss terms forward + backward
  Adam                    zero_grad + the fused step over the whole map

Kernel stages are its own steady-clock timings (wall, on the kernel's threads; CPU time of the kernel call is
apportioned to them in those shares). Prints one JSON line: median CPU ms per stage over STEPS steps, the Gaussian
count and the in-view count.
"""
from __future__ import annotations

import json
import pickle
import statistics
import sys
import time


def main(path: str, steps: int) -> dict:
    import mapper  # noqa: F401  (before torch: mapper sets the OpenMP wait policy)
    import numpy as np
    import torch

    from mapper.slam import load_config
    from mapper.slam import _mapping
    from mapper.slam._gaussians import GaussianMap, seed_gaussians, view_mask
    from mapper.slam._mapping import View, _Target, densify, frame_tensors
    from splatraster import _native
    from splatraster._project import to_camera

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
    densify_ms = []
    for k, fr in ((1, frames[5]), (2, frames[10])):
        c0 = time.process_time()
        densify(gmap, views[k].rgb, views[k].depth_m, torch.tensor(fr.world_from_camera, dtype=torch.float32),
                views[k].camera_from_world, intr, cfg.densify, cfg.init)
        densify_ms.append(1000 * (time.process_time() - c0))
    _mapping.optimise_map(gmap, views, intr, cfg.mapping, iterations=8)     # warm-up, and a map after a round
    m = cfg.mapping
    params = {k: v.detach().clone().requires_grad_(True) for k, v in gmap.parameters().items()}
    lrs = {"means": m.lr_means, "colors": m.lr_colors, "opacity_logits": m.lr_opacity_logits,
           "log_scales": m.lr_log_scales}
    opt = torch.optim.Adam([{"params": [params[k]], "lr": lrs[k]} for k in params], fused=True)
    targets = [_Target.of(v.rgb, v.depth_m, v.camera_from_world, intr) for v in views]
    rec: dict = {}
    clock = time.process_time
    in_view = []

    def leaf(t):
        return t.detach().requires_grad_(True)

    for it in range(steps + 3):                                   # 3 warm-up steps
        t = targets[it % len(targets)]
        s: dict = {}
        c = clock()
        idx = torch.nonzero(view_mask(params["means"], t.camera_from_world, intr)).flatten()
        sel = {k: v.index_select(0, idx) for k, v in params.items()}
        op = torch.sigmoid(sel["opacity_logits"])
        s["cull"] = clock() - c
        in_view.append(int(idx.numel()))
        c = clock()
        means_cam, cov_cam = to_camera(sel["means"], sel["log_scales"], t.camera_from_world)
        s["to_camera"] = clock() - c
        mc, cc, col, opl = leaf(means_cam), leaf(cov_cam), leaf(sel["colors"]), leaf(op)
        c = clock()
        color, depth, sil = _native.rasterize_camera_native(
            mc, cc, col, opl, fx=float(intr.fx), fy=float(intr.fy), cx=float(intr.cx), cy=float(intr.cy),
            width=int(intr.width), height=int(intr.height))
        fwd = clock() - c
        state = getattr(color.grad_fn, "state", None)      # the autograd ctx keeps the kernel's ForwardState
        rc, rd = leaf(color), leaf(depth)
        c = clock()
        ssim_term = m.color_weight * m.ssim_weight * (1 - _mapping.ssim(rc, t.rgb, target=t.moments))
        ssim_term.backward()
        s["ssim"] = clock() - c
        c = clock()
        depth_l1 = ((rd - t.depth_m).abs() * t.valid).sum() / t.n_valid
        l1 = m.color_weight * (1 - m.ssim_weight) * (rc - t.rgb).abs().mean()
        (depth_l1 + l1).backward()
        s["loss"] = clock() - c
        c = clock()
        torch.autograd.backward([color, depth], [rc.grad, rd.grad])
        bwd = clock() - c
        c = clock()
        torch.autograd.backward([means_cam, cov_cam, sel["colors"], op], [mc.grad, cc.grad, col.grad, opl.grad])
        s["to_camera_cull_bwd"] = clock() - c
        c = clock()
        opt.step()
        opt.zero_grad(set_to_none=True)
        s["adam"] = clock() - c
        tm = state.timings_ms if state is not None else None
        if tm is not None:
            kf = tm["project"] + tm["sort_bin"] + tm["composite"]
            kb = tm["backward_tiles"] + tm["chain"]
            # the kernel's wall shares apportion the call's CPU time; what is left over is glue
            s["k_project"] = fwd * min(1.0, tm["project"] / max(kf, 1e-9)) * min(1.0, kf / 1000 / max(fwd, 1e-9))
            s["k_sort_bin"] = fwd * min(1.0, tm["sort_bin"] / max(kf, 1e-9)) * min(1.0, kf / 1000 / max(fwd, 1e-9))
            s["k_forward"] = fwd * min(1.0, tm["composite"] / max(kf, 1e-9)) * min(1.0, kf / 1000 / max(fwd, 1e-9))
            s["k_backward"] = bwd * min(1.0, tm["backward_tiles"] / max(kb, 1e-9)) * min(1.0, kb / 1000 / max(bwd, 1e-9))
            s["k_chain"] = bwd * min(1.0, tm["chain"] / max(kb, 1e-9)) * min(1.0, kb / 1000 / max(bwd, 1e-9))
            s["glue"] = fwd + bwd - s["k_project"] - s["k_sort_bin"] - s["k_forward"] - s["k_backward"] - s["k_chain"]
        else:
            s["k_forward"], s["k_backward"] = fwd, bwd
        if it >= 3:
            for k, v in s.items():
                rec.setdefault(k, []).append(1000 * v)
    out = {"gaussians": len(gmap), "in_view": int(statistics.median(in_view)),
           "densify_ms": statistics.median(densify_ms), "size": f"{intr.width}x{intr.height}",
           "stages_ms": {k: statistics.median(v) for k, v in rec.items()},
           "total_ms": statistics.median([sum(rec[k][i] for k in rec) for i in range(steps)])}
    return out


if __name__ == "__main__":
    print(json.dumps(main(sys.argv[1], int(sys.argv[2]))))
