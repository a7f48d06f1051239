"""Mapping behind tracking (mapper/slam/_pipeline.py): a run with the map work on the worker thread gives the same
poses and the same Gaussians, bit for bit, as the work done inline, also where the tracker reads the map (the
splat-loss fallback); the worker runs jobs in order, one in flight, and hands their errors back."""
from __future__ import annotations

import threading
import time

import numpy as np
import pytest
import torch

from mapper.slam._config import load_config
from mapper.slam._pipeline import MapWorker
from mapper.slam._slam import SplatSlam
from mapper.testing.slam_scene import default_intrinsics, render_frame, trajectory


pytestmark = pytest.mark.usefixtures("one_torch_thread")


def _run(cfg, *, concurrent: bool, frames: int = 5):
    intr = default_intrinsics(48, 36)
    poses = trajectory(frames, step_m=0.02)
    slam = SplatSlam(intr, cfg, concurrent_mapping=concurrent)
    stats = []
    for i, pose in enumerate(poses):
        rgb, depth = render_frame(pose, intr)
        stats.append(slam.process(index=i, stamp_ns=i * 33_000_000, rgb=rgb, depth_m=depth,
                                  world_from_camera=pose if i == 0 else None))
    waited = slam.finish_mapping()
    params = {k: v.detach().clone() for k, v in slam.gaussians.parameters().items()}
    out = (np.stack(slam.poses), params, stats, waited, slam.mapping_seconds, slam.tracking_fallbacks)
    slam.close()
    return out


def _cfg(**tracking):
    return load_config("fast").replace(
        tracking=tracking, mapping={"iterations": 3, "first_frame_iterations": 8, "every_n_frames": 2,
                                    "densify_between_rounds": True},     # map work every frame
        keyframes={"every_n_frames": 2, "cache_in_memory": 2})


@pytest.mark.parametrize("tracking", [{}, {"align": "none", "iterations": 3}], ids=["aligned", "splat-loss"])
def test_concurrent_mapping_gives_the_inline_result_bit_for_bit(tracking):
    """Same poses and Gaussians; 'splat-loss' tracks every frame against the map (the tracker waits for it)."""
    poses_a, params_a, stats_a, waited_a, total_a, fb_a = _run(_cfg(**tracking), concurrent=False)
    poses_b, params_b, stats_b, waited_b, total_b, fb_b = _run(_cfg(**tracking), concurrent=True)
    assert np.array_equal(poses_a, poses_b)
    assert params_a.keys() == params_b.keys()
    for k in params_a:
        assert torch.equal(params_a[k], params_b[k]), k
    assert params_a["means"].shape[0] > 100 and fb_a == fb_b
    # inline, each frame's stats describe its own map work; behind tracking, the latest finished one
    assert [s.mapped_index for s in stats_a] == list(range(len(stats_a))) and waited_a == 0.0
    assert all(b.mapped_index is None or b.mapped_index <= b.index for b in stats_b)
    by_index = {s.index: s for s in stats_a}
    for b in stats_b:
        if b.mapped_index is not None:
            assert b.gaussians == by_index[b.mapped_index].gaussians
    assert total_b == pytest.approx(sum(s.mapping_s for s in stats_b) + waited_b)
    assert total_a > 0 and total_b > 0


def test_the_map_is_complete_after_finish_mapping_and_render_keyframe_waits():
    intr = default_intrinsics(48, 36)
    poses = trajectory(3, step_m=0.02)
    slam = SplatSlam(intr, _cfg(), concurrent_mapping=True)
    for i, pose in enumerate(poses):
        rgb, depth = render_frame(pose, intr)
        slam.process(index=i, stamp_ns=i, rgb=rgb, depth_m=depth, world_from_camera=pose if i == 0 else None)
    r = slam.render_keyframe(slam.keyframes.get(1))        # waits for the frame-2 work in flight
    assert float(r.silhouette.mean()) > 0.5
    assert slam._last_map.index == 2
    slam.close()
    slam.close()   # idempotent


def test_worker_runs_jobs_in_order_one_in_flight_and_returns_errors():
    w = MapWorker()
    log, running = [], []

    def job(k):
        def run():
            running.append(threading.current_thread().name)
            assert len(running) - len(log) == 1          # never two at once
            time.sleep(0.01)
            log.append(k)
            return k
        return run

    assert w.submit(job(0)) is None
    assert w.submit(job(1)) == 0                          # submit waits for the previous job
    assert w.busy and w.wait() == 1 and not w.busy and w.wait() is None
    assert log == [0, 1] and all(name.startswith("goslam-mapping") for name in running)

    def boom():
        raise ValueError("bad frame")

    w.submit(boom)
    with pytest.raises(ValueError, match="bad frame"):
        w.wait()
    w.submit(boom)
    w.close()                                             # an error left in flight does not escape close
    with pytest.raises(RuntimeError, match="closed"):
        w.submit(job(2))
