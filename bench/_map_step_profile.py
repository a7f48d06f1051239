"""Child of bench_map_step: where one mapping step's CPU time goes, stage by stage (issue 21).

    python bench/_map_step_profile.py FRAMES_PKL STEPS [after|before]

`after` (default): this checkout's step; `before`: its torch twins of the fused render and the native SSIM (the
mask + gathers + `to_camera` render, the torch SSIM). A baseline checkout without them runs its own step. One mode
per process: alternating both in one process doubled the working set each step and inflated both.

The map: seeded from frame 0 (every valid pixel, `fast`'s init), then densified from frames 5 and 10 at their true
poses (`densify`, timed: the once-per-round stage); three views (frames 0, 5, 10). A step is `optimise_map`'s step
(`_target_loss`, backward, Adam) taken apart at its seams, each stage timed on its own (process CPU time, so the
shared machine's load does not count), the same calls in the same order as `_target_loss` makes them:

  view culling + gathers  `view_mask`, the index_select of the in-view parameters, sigmoid (and their backward)
                          in torch; none where the checkout has `splatraster.rasterize_in_view` (the kernel's)
  projection / covariance `to_camera` in torch (and its backward) + the kernel's per-Gaussian projection (with
                          the fused render: world -> camera, cull, sigmoid and s^2 I in the kernel)
  binning / sort          the kernel's depth sort and tile lists
  forward raster          the kernel's per-tile compositing
  backward raster         the kernel's per-tile backward
  backward chain          the kernel's chain rule through the projection (2D -> camera-frame gradients)
  glue                    the autograd Function's tensor conversions and the kernel calls' remainder
  SSIM                    the SSIM term forward + backward
  loss (L1, depth)        the other loss terms forward + backward
  Adam                    zero_grad + the fused step over the whole map

Kernel stages are its own steady-clock timings (wall, on the kernel's threads; CPU time of the kernel call is
apportioned to them in those shares). The kernel runs on one thread here, so its wall time is its CPU time. Prints one JSON line: median CPU ms per stage over STEPS steps, the Gaussian
count and the in-view count.
"""
from __future__ import annotations

import json
import pickle
import statistics
import sys
import time


def main(path: str, steps: int, mode: str = "after") -> dict:
    import mapper  # noqa: F401  (before torch: mapper sets the OpenMP wait policy)
    import numpy as np
    import torch

    from mapper.slam import load_config
    from mapper.slam import _mapping
    from mapper.slam._gaussians import FRUSTUM_GUARD, VIEW_NEAR_M, GaussianMap, seed_gaussians, view_mask
    from mapper.slam._mapping import View, _Target, densify, frame_tensors
    from splatraster import _native
    from splatraster._project import to_camera

    import splatraster
    from mapper.slam import _metrics

    # `after` (this checkout): the fused render and the native SSIM; `before`: the torch gathers, covariances and
    # SSIM twin, which a baseline checkout (without the two) has alone.
    modes = [mode] if hasattr(splatraster, "rasterize_in_view") else ["before"]
    view_cone_limits = getattr(splatraster, "view_cone_limits", None)
    ssim_native = getattr(_metrics, "ssim_to_target_native", None)
    ssim_torch = getattr(_metrics, "ssim_to_target_torch", None) or (lambda a, b, tg: _metrics.ssim(a, b, target=tg))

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
    rec: dict = {mode: {} for mode in modes}
    in_view = []

    def leaf(t):
        return t.detach().requires_grad_(True)

    class Timed:    # CPU and wall seconds of a block
        def __enter__(self):
            self.c, self.w = time.process_time(), time.perf_counter()
            return self

        def __exit__(self, *exc):
            self.cpu, self.wall = time.process_time() - self.c, time.perf_counter() - self.w

    camera = dict(fx=float(intr.fx), fy=float(intr.fy), cx=float(intr.cx), cy=float(intr.cy),
                  width=int(intr.width), height=int(intr.height), num_threads=1)
    for it in range(steps + 3):                                   # 3 warm-up steps
        t = targets[it % len(targets)]
        s: dict = {}
        in_view.append(int(view_mask(params["means"], t.camera_from_world, intr).sum()))
        if mode == "after":     # one native call from the map's own tensors
            lim_x, lim_y = view_cone_limits(intr, FRUSTUM_GUARD)
            with Timed() as fwd:
                color, depth, sil = _native.rasterize_world_isotropic_native(
                    params["means"], params["colors"], params["opacity_logits"], params["log_scales"],
                    t.camera_from_world, lim_x=lim_x, lim_y=lim_y, near_m=VIEW_NEAR_M, **camera)
            s["cull"] = s["to_camera"] = 0.0
        else:                   # the mask, gathers and covariances in torch, then the camera-frame kernel
            with Timed() as tm:
                idx = torch.nonzero(view_mask(params["means"], t.camera_from_world, intr)).flatten()
                sel = {k: v.index_select(0, idx) for k, v in params.items()}
                op = torch.sigmoid(sel["opacity_logits"])
            s["cull"] = tm.cpu
            with Timed() as tm:
                means_cam, cov_cam = to_camera(sel["means"], sel["log_scales"], t.camera_from_world)
            s["to_camera"] = tm.cpu
            mc, cc, col, opl = leaf(means_cam), leaf(cov_cam), leaf(sel["colors"]), leaf(op)
            with Timed() as fwd:
                color, depth, sil = _native.rasterize_camera_native(mc, cc, col, opl, **camera)
        state = color.grad_fn.state          # the autograd ctx keeps the kernel's ForwardState
        rc, rd = leaf(color), leaf(depth)
        ssim_fn = ssim_native if mode == "after" else ssim_torch
        with Timed() as tm:
            (m.color_weight * m.ssim_weight * (1 - ssim_fn(rc, t.rgb, t.moments))).backward()
        s["ssim"] = tm.cpu
        with Timed() as tm:
            depth_l1 = ((rd - t.depth_m).abs() * t.valid).sum() / t.n_valid
            l1 = m.color_weight * (1 - m.ssim_weight) * (rc - t.rgb).abs().mean()
            (depth_l1 + l1).backward()
        s["loss"] = tm.cpu
        with Timed() as bwd:
            torch.autograd.backward([color, depth], [rc.grad, rd.grad])
        if mode == "before":
            with Timed() as tm:
                torch.autograd.backward([means_cam, cov_cam, sel["colors"], op],
                                        [mc.grad, cc.grad, col.grad, opl.grad])
            s["to_camera_cull_bwd"] = tm.cpu
        else:
            s["to_camera_cull_bwd"] = 0.0
        with Timed() as tm:
            opt.step()
            opt.zero_grad(set_to_none=True)
        s["adam"] = tm.cpu
        k = state.timings_ms
        # the kernel's own phase times (wall, one thread) apportion each call's CPU time; the rest is glue
        for call, phases in ((fwd, ("project", "sort_bin", "composite")), (bwd, ("backward_tiles", "chain"))):
            share = call.cpu / max(call.wall, 1e-9) / 1000
            for ph in phases:
                s["k_" + ph] = k[ph] * share
        s["glue"] = fwd.cpu + bwd.cpu - sum(v for key, v in s.items() if key.startswith("k_"))
        if it >= 3:
            for key, v in s.items():
                rec[mode].setdefault(key, []).append(1000 * v)
    out = {"gaussians": len(gmap), "in_view": int(statistics.median(in_view)),
           "densify_ms": statistics.median(densify_ms), "size": f"{intr.width}x{intr.height}", "modes": modes}
    for mode in modes:
        r = rec[mode]
        out[mode] = {"stages_ms": {k: statistics.median(v) for k, v in r.items()},
                     "total_ms": statistics.median([sum(r[k][i] for k in r) for i in range(len(r["adam"]))])}
    return out


if __name__ == "__main__":
    print(json.dumps(main(*sys.argv[1:2], int(sys.argv[2]), *sys.argv[3:4])))
