"""Why long runs map worse than short ones (issue 17): SLAM over a long log with its own poses or the log's true
ones, and the keyframe PSNR of the final map by stretch of the log, raw and after a per-keyframe affine colour fit.

    python bench/_long_psnr_probe.py LOG FRAMES DOWNSCALE {slam,truth} [loop on|off] [OUT.json|-] [EXPOSURE]

`truth` maps with the log's poses (`use_log_poses`): what is left there is not pose error. The affine fit (a
least-squares rgb_keyframe ~ a * render + b per channel) takes out what one exposure / white balance per keyframe
explains. EXPOSURE (preset, on, off: `bench_loop.exposure_config`): the map's own per-keyframe exposure; "model"
is the render under it (what `mapper build` stores as the keyframe's PSNR). Prints (and writes) one JSON line: PSNR
raw / fitted (/ model) per 100-frame stretch of keyframes and the Gaussians.
"""
from __future__ import annotations

import json
import sys
from pathlib import Path


def _fitted(render, target):
    """render (H, W, 3) after the per-channel affine map that best fits target (H, W, 3), both in [0, 1]."""
    import numpy as np

    out = np.empty_like(render)
    for c in range(3):
        a = np.stack([render[..., c].ravel(), np.ones(render[..., c].size)], 1)
        coef, *_ = np.linalg.lstsq(a, target[..., c].ravel(), rcond=None)
        out[..., c] = (a @ coef).reshape(render.shape[:2])
    return np.clip(out, 0, 1)


def main(argv: list[str]) -> int:
    import numpy as np
    import torch

    from mapper.ingest import LogReader
    from mapper.slam import (SplatSlam, apply_exposure, ate_rmse_cm, load_config, psnr_db, resize_nearest,
                             resize_rgb)

    log, frames, downscale, poses = Path(argv[0]), int(argv[1]), int(argv[2]), argv[3]
    loop = len(argv) > 4 and argv[4] == "on"
    torch.set_num_threads(1)
    reader = LogReader(log)
    intr = reader.intrinsics if downscale == 1 else reader.intrinsics.scaled(1.0 / downscale)
    from bench.bench_loop import exposure_config

    cfg = exposure_config(load_config("fast").replace(loop={"enabled": loop}), argv[6] if len(argv) > 6 else "preset")
    slam = SplatSlam(intr, cfg, use_log_poses=poses == "truth")
    gt = []
    for frame in reader.frames(max_frames=frames):
        rgb, depth = frame.rgb, frame.depth_m
        if downscale != 1:
            rgb, depth = resize_rgb(rgb, intr.width, intr.height), resize_nearest(depth, intr.width, intr.height)
        slam.process(index=frame.index, stamp_ns=frame.stamp_ns, rgb=rgb, depth_m=depth,
                     world_from_camera=frame.world_from_camera)
        gt.append(frame.world_from_camera)
    slam.finish_loops()                # as `mapper build` does at the end of the log
    raw, fit, model, kf_frames = [], [], [], []
    for kf in slam.keyframes:
        color = slam.render_keyframe(kf).color
        r = color.cpu().numpy().astype(np.float64)
        target = kf.rgb.astype(np.float64) / 255.0
        raw.append(psnr_db(r, target))
        fit.append(psnr_db(_fitted(r, target), target))
        e = slam.keyframe_exposure(kf.slot)
        model.append(raw[-1] if e is None else psnr_db(apply_exposure(color, e).cpu().numpy().astype(np.float64),
                                                        target))
        kf_frames.append(kf.frame_index)
    kf_frames = np.asarray(kf_frames)
    stretches = {}
    for start in range(0, frames, 100):
        sel = (kf_frames >= start) & (kf_frames < start + 100)
        if sel.any():
            stretches[f"{start}-{start + 100}"] = (round(float(np.mean(np.asarray(raw)[sel])), 2),
                                                   round(float(np.mean(np.asarray(fit)[sel])), 2),
                                                   round(float(np.mean(np.asarray(model)[sel])), 2))
    out = {"log": str(log), "frames": frames, "poses": poses, "loop": loop,
           "ate_cm": ate_rmse_cm(np.stack(slam.poses), np.stack(gt)), "psnr_db": float(np.mean(raw)),
           "psnr_fitted_db": float(np.mean(fit)), "psnr_model_db": float(np.mean(model)),
           "lr_exposure": cfg.mapping.lr_exposure, "gaussians": len(slam.gaussians),
           "by_100_frames_raw_fitted": stretches}
    print(json.dumps(out))
    if len(argv) > 5 and argv[5] != "-":
        Path(argv[5]).write_text(json.dumps(out) + "\n")
    slam.close()
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
