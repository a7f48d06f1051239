"""Loop closure on a long log without the map (issue 17): tracking + loop closure only (mapping rounds off, so a
1000-frame run costs about a minute, not twenty), for comparing loop-closure settings side by side. The full
SLAM figures come from bench_loop; this only ranks settings.

    python bench/_loop_probe.py LOG FRAMES DOWNSCALE '{"loop": {...}, "tracking": {...}}' OUT_PREFIX

Prints one JSON line (ATE cm off the log's truth, the ATE of the frames so far every 500 frames as the run goes,
ATE over each 300-frame lap, loops closed, refused, CPU s) and
writes OUT_PREFIX.npz (estimated and true frame poses (F, 4, 4), keyframe frame indices).
"""
from __future__ import annotations

import json
import pickle
import sys
import time
from pathlib import Path


def frames_of(log: Path, frames: int, downscale: int):
    """(intrinsics, [(index, stamp_ns, rgb, depth_m, world_from_camera)]) at 1/downscale, cached beside the log."""
    cache = Path(f"{log}.{frames}.{downscale}.frames.pkl")
    if cache.exists():
        with open(cache, "rb") as f:
            return pickle.load(f)
    from mapper.ingest import LogReader
    from mapper.slam import resize_nearest, resize_rgb

    reader = LogReader(log)
    intr = reader.intrinsics if downscale == 1 else reader.intrinsics.scaled(1.0 / downscale)
    out = []
    for fr in reader.frames(max_frames=frames):
        rgb, depth = fr.rgb, fr.depth_m
        if downscale != 1:
            rgb, depth = resize_rgb(rgb, intr.width, intr.height), resize_nearest(depth, intr.width, intr.height)
        out.append((fr.index, fr.stamp_ns, rgb, depth, fr.world_from_camera))
    tmp = cache.with_suffix(".tmp")
    with open(tmp, "wb") as f:
        pickle.dump((intr, out), f)
    tmp.rename(cache)
    return intr, out


def main(argv: list[str]) -> int:
    from mapper.slam import SplatSlam, ate_rmse_cm, load_config   # before torch: see mapper's OpenMP policy

    import numpy as np
    import torch

    log, frames, downscale, overrides, prefix = Path(argv[0]), int(argv[1]), int(argv[2]), json.loads(argv[3]), argv[4]
    finish = overrides.pop("_finish", True)   # false: leave out SplatSlam.finish_loops at the end
    torch.set_num_threads(1)
    intr, data = frames_of(log, frames, downscale)
    cfg = load_config("fast").replace(mapping={"every_n_frames": 10 ** 9, "first_frame_iterations": 5}, **overrides)
    slam = SplatSlam(intr, cfg)
    gt = np.stack([d[4] for d in data])
    ate_at = {}       # ATE of the frames so far, as the run goes (before the end-of-log solve)
    c0 = time.process_time()
    for i, (index, stamp, rgb, depth, pose) in enumerate(data):
        slam.process(index=index, stamp_ns=stamp, rgb=rgb, depth_m=depth, world_from_camera=pose)
        if (i + 1) % 500 == 0:
            ate_at[i + 1] = round(ate_rmse_cm(np.stack(slam.poses), gt[:i + 1]), 2)
    c1 = time.process_time()
    if finish:
        slam.finish_loops()
    cpu, finish_cpu = time.process_time() - c0, time.process_time() - c1
    est = np.stack(slam.poses)
    lc = slam.loop_closer
    out = {"overrides": overrides, "ate_cm": ate_rmse_cm(est, gt), "ate_cm_at": ate_at,
           "ate_by_300": [round(ate_rmse_cm(est[i:i + 300], gt[i:i + 300]), 2) for i in range(0, len(est), 300)],
           "loops": 0 if lc is None else len(lc.loops), "refused": 0 if lc is None else lc.refused,
           "cpu_s": cpu, "finish_cpu_s": finish_cpu, "fallbacks": slam.tracking_fallbacks}
    np.savez(prefix + ".npz", poses=est, gt=gt, keyframe_frames=np.asarray(slam.keyframes.frame_indices),
             pairs=np.asarray([(lp.slot, lp.match) for lp in lc.loops] if lc is not None and lc.loops else
                              np.zeros((0, 2), int)))
    print(json.dumps(out))
    Path(prefix + ".json").write_text(json.dumps(out) + "\n")
    slam.close()
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
