"""Same log, same seed, same result, bit for bit: the 10-frame loop log with loop closure and the map work behind
tracking (the build's defaults), where Open3D's threaded RANSAC / information matrices once made poses differ."""
from __future__ import annotations

import hashlib

import numpy as np
import pytest
import torch

from mapper.slam._config import load_config
from mapper.slam._slam import SplatSlam
from mapper.testing.slam_scene import default_intrinsics, render_frame, trajectory

from .test_slam_loop import LOOP_BUILD

def _build(cfg, frames, intr) -> tuple[np.ndarray, dict[str, np.ndarray], dict]:
    slam = SplatSlam(intr, cfg, concurrent_mapping=True)
    try:
        for i, (pose, rgb, depth) in enumerate(frames):
            slam.process(index=i, stamp_ns=i * 33_333_333, rgb=rgb, depth_m=depth,
                         world_from_camera=pose if i == 0 else None)
        slam.finish_mapping()
        params = {k: v.detach().numpy().copy() for k, v in slam.gaussians.parameters().items()}
        return np.stack(slam.poses), params, slam.loop_closer.record()
    finally:
        slam.close()


@pytest.fixture
def two_open3d_threads():
    # Open3D's results change from run to run only with several threads; the suite may run under OMP_NUM_THREADS=1.
    import open3d as o3d

    before = o3d.utility.get_max_threads()
    o3d.utility.set_max_threads(2)
    yield
    o3d.utility.set_max_threads(before)


def test_a_loop_build_twice_gives_the_same_poses_and_gaussians_bit_for_bit(tmp_path, two_open3d_threads):
    # No one_torch_thread: torch and Open3D share one OpenMP runtime, and its state between runs matters here.
    cfg_path = tmp_path / "loop.toml"
    cfg_path.write_text(LOOP_BUILD)
    cfg = load_config("fast", cfg_path)
    intr = default_intrinsics(48, 36)
    frames = [(pose, *render_frame(pose, intr)) for pose in trajectory(10, step_m=0.01)]
    first = _build(cfg, frames, intr)
    # Between the runs the OpenMP pool is in another state (woken by torch, threads idle), as in a longer process.
    torch.ones(64, 64).matmul(torch.ones(64, 64)).sum()
    second = _build(cfg, frames, intr)
    assert first[2]["loops"], "the log must close a loop, or the Open3D path is not exercised"
    assert first[2] == second[2]
    assert hashlib.sha1(first[0].tobytes()).hexdigest() == hashlib.sha1(second[0].tobytes()).hexdigest()
    assert first[1].keys() == second[1].keys()
    for k in first[1]:
        assert np.array_equal(first[1][k], second[1][k]), k
