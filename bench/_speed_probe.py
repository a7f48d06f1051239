"""One measurement of bench_speed, run as a script in a child process whose PYTHONPATH picks the code under test
(this checkout, or a baseline checkout), so both are timed by the same lines in one benchmark run.

    python bench/_speed_probe.py tracking FRAMES_PICKLE [--keep-mapping-off]
    python bench/_speed_probe.py build LOG OUT PRESET MAX_FRAMES

Prints one JSON line. Uses only interfaces the baseline has too (SplatSlam, build_map, BuildOptions).
"""
from __future__ import annotations

import json
import os
import pickle
import sys
import time
from collections import defaultdict


def tracking(frames_path: str) -> dict:
    """Tracking only (mapping rounds off) over pickled (intrinsics, frames): wall ms/frame from FrameStats, process
    CPU ms/frame of the tracking calls, the wall profile per step, ATE."""
    import numpy as np

    import mapper.slam._slam as slam_mod
    from mapper.slam import ate_rmse_cm, load_config
    from mapper.slam._keyframes import KeyframeStore

    with open(frames_path, "rb") as f:
        intr, frames = pickle.load(f)
    steps: dict[str, float] = defaultdict(float)
    cpu = [0.0]

    def timed(name, fn, count_cpu=False):
        def wrapper(*a, **kw):
            t0, c0 = time.perf_counter(), time.process_time()
            try:
                return fn(*a, **kw)
            finally:
                steps[name] += time.perf_counter() - t0
                if count_cpu:
                    cpu[0] += time.process_time() - c0
        return wrapper

    build0, align0, overlap0, track0 = (slam_mod.RgbdPyramid.build, slam_mod.align, KeyframeStore.overlap_scores,
                                        slam_mod.SplatSlam._align)

    class _TimedPyramid(slam_mod.RgbdPyramid):
        build = classmethod(lambda cls, *a, **kw: timed("pyramid (smoothing + levels)", build0, True)(*a, **kw))

    slam_mod.RgbdPyramid = _TimedPyramid
    slam_mod.align = timed("alignment (Gauss-Newton, all calls)", align0)
    KeyframeStore.overlap_scores = timed("keyframe overlap scores", overlap0)
    slam_mod.SplatSlam._align = timed("_align", track0, True)
    cfg = load_config("fast").replace(mapping={"every_n_frames": 10 ** 9, "first_frame_iterations": 5})
    slam = slam_mod.SplatSlam(intr, cfg)
    tracking_s = []
    for k, fr in enumerate(frames):
        if k == 1:
            steps.clear()
            cpu[0] = 0.0
        st = slam.process(index=k, stamp_ns=fr.stamp_ns, rgb=fr.rgb, depth_m=fr.depth_m,
                          world_from_camera=fr.world_from_camera if k == 0 else None)
        if k:
            tracking_s.append(st.tracking_s)
    ate = ate_rmse_cm(np.stack(slam.poses), np.stack([fr.world_from_camera for fr in frames]))
    n = max(1, len(tracking_s))
    per = {k: 1000 * v / n for k, v in steps.items() if k != "_align"}
    per["other (guess, poses, bookkeeping)"] = max(0.0, 1000 * float(np.sum(tracking_s)) / n - sum(per.values()))
    out = {"tracking_ms": 1000 * float(np.mean(tracking_s)), "tracking_cpu_ms": 1000 * cpu[0] / n, "steps_ms": per,
           "ate_cm": float(ate), "fallbacks": slam.tracking_fallbacks}
    slam.close()
    return out


def build(log: str, out: str, preset: str, max_frames: str) -> dict:
    """The `mapper build` code path (`--poses slam`, no segmentation): wall and process CPU s/frame, the stages'
    s/frame, real-time factor (log seconds / wall seconds of the whole call), ATE."""
    import dataclasses

    import numpy as np

    from mapper._build import BuildOptions, build_map
    from mapper.ingest import LogReader

    # the log span the frames cover (the baseline's metrics lack it)
    stamps = [f.stamp_ns for f in LogReader(log).frames(max_frames=int(max_frames))]
    span_s = (stamps[-1] - stamps[0] + float(np.median(np.diff(stamps)))) / 1e9
    opts = BuildOptions(log=log, out=out, preset=preset, segmenter="none", max_frames=int(max_frames))
    t0, c0 = time.perf_counter(), time.process_time()
    m = build_map(opts).metrics
    wall, cpu = time.perf_counter() - t0, time.process_time() - c0
    n = m["frames"]
    return {"s_per_frame": wall / n, "cpu_s_per_frame": cpu / n, "tracking_s_per_frame": m["tracking_s_per_frame"],
            "mapping_s_per_frame": m["mapping_s_per_frame"], "loop_s_per_frame": m["seconds_per_frame"],
            "rtf": span_s / wall, "ate_cm": m["ate_rmse_cm"], "psnr_db": m["psnr_db"], "frames": n,
            "concurrent": "concurrent_mapping" in {f.name for f in dataclasses.fields(BuildOptions)}}


if __name__ == "__main__":
    os.environ.setdefault("OMP_NUM_THREADS", "1")
    kind, *args = sys.argv[1:]
    print(json.dumps({"tracking": tracking, "build": build}[kind](*args)))
