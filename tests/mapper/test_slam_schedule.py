"""The mapping schedule (issue 21): rounds at every n-th frame with no map work between them
(`mapping.densify_between_rounds = false`), the first steps of a round at half resolution (`half_res_fraction`).
Deterministic: the same run twice, and inline or behind tracking, gives the same Gaussians bit for bit."""
from __future__ import annotations

import numpy as np
import pytest
import torch

from mapper.slam._config import load_config
from mapper.slam._mapping import View, _Target, mapping_loss, optimise_map
from mapper.slam._slam import SplatSlam
from mapper.testing.slam_scene import default_intrinsics, render_frame, trajectory

pytestmark = pytest.mark.usefixtures("one_torch_thread")


def _cfg(**mapping):
    return load_config("fast").replace(
        mapping={"iterations": 3, "first_frame_iterations": 8, "every_n_frames": 3, **mapping},
        keyframes={"every_n_frames": 3, "cache_in_memory": 2})


def _run(cfg, *, concurrent: bool, frames: int = 7, step_m: float = 0.02):
    intr = default_intrinsics(48, 36)
    slam = SplatSlam(intr, cfg, concurrent_mapping=concurrent)
    stats = []
    for i, pose in enumerate(trajectory(frames, step_m=step_m)):
        rgb, depth = render_frame(pose, intr)
        stats.append(slam.process(index=i, stamp_ns=i * 33_000_000, rgb=rgb, depth_m=depth,
                                  world_from_camera=pose if i == 0 else None))
    slam.finish_mapping()
    params = {k: v.detach().clone() for k, v in slam.gaussians.parameters().items()}
    out = (np.stack(slam.poses), params, stats)
    slam.close()
    return out


def test_no_map_work_between_rounds_and_the_same_map_inline_behind_tracking_and_twice():
    cfg = _cfg(densify_between_rounds=False, half_res_fraction=0.5)
    poses_a, params_a, stats_a = _run(cfg, concurrent=False)
    # inline: the map changes only at the first frame and the round frames (0, 3, 6)
    assert [s.mapped_index for s in stats_a] == [0, 0, 0, 3, 3, 3, 6]
    assert [s.index for s in stats_a if np.isfinite(s.mapping_loss) and s.mapped_index == s.index] == [0, 3, 6]
    for run in (_run(cfg, concurrent=True), _run(cfg, concurrent=False)):
        assert np.array_equal(poses_a, run[0])
        for k in params_a:
            assert torch.equal(params_a[k], run[1][k]), k
    # a frame with no map work does not wait for the round in flight: behind tracking, the round of frame 3 may
    # still run while frames 4 and 5 are tracked, and never more than one round trails
    _, _, stats_b = _run(cfg, concurrent=True)
    assert all(s.mapped_index is None or s.index - s.mapped_index < 3 + 3 for s in stats_b)


def test_densify_between_rounds_adds_the_frames_between_rounds():
    _, params_off, _ = _run(_cfg(densify_between_rounds=False), concurrent=False, step_m=0.08)
    _, params_on, stats_on = _run(_cfg(densify_between_rounds=True), concurrent=False, step_m=0.08)
    assert [s.mapped_index for s in stats_on] == list(range(7))
    assert any(s.added > 0 for s in stats_on if s.index % 3)        # frames between rounds densify
    assert params_off["means"].shape[0] != params_on["means"].shape[0]


def test_half_resolution_target_box_averages_colour_and_samples_depth():
    intr = default_intrinsics(48, 36)
    rgb = torch.rand(36, 48, 3, dtype=torch.float64)
    depth = torch.rand(36, 48, dtype=torch.float64) + 1.0
    depth[1, 1] = 0.0                                   # a hole at a sampled pixel stays a hole, never blended
    t = _Target.of(rgb, depth, torch.eye(4, dtype=torch.float64), intr).half()
    assert (t.intrinsics.width, t.intrinsics.height) == (24, 18)
    assert t.intrinsics.fx == pytest.approx(intr.fx / 2)
    assert t.intrinsics.cx == pytest.approx((intr.cx + 0.5) / 2 - 0.5)
    torch.testing.assert_close(t.rgb[2, 3], rgb[4:6, 6:8].mean(dim=(0, 1)))
    assert t.depth_m[2, 3] == depth[5, 7] and t.depth_m[0, 0] == 0 and not t.valid[0, 0]
    assert t.n_valid == int((t.depth_m > 0).sum())


def test_half_resolution_steps_render_a_quarter_of_the_pixels_and_the_round_still_fits_the_view():
    intr = default_intrinsics(48, 36)
    pose = trajectory(1)[0]
    rgb, depth = render_frame(pose, intr)
    slam = SplatSlam(intr, _cfg(first_frame_iterations=0))
    slam.process(index=0, stamp_ns=0, rgb=rgb, depth_m=depth, world_from_camera=pose)   # seeds, no steps
    gmap = slam.gaussians
    view = slam._view(rgb, depth, pose)
    sizes = []
    render = gmap.render

    def spy(cam, intrinsics, **kw):
        sizes.append((intrinsics.width, intrinsics.height))
        return render(cam, intrinsics, **kw)

    gmap.render = spy
    cfg = _cfg(half_res_fraction=0.75).mapping
    params = gmap.parameters()
    before = float(mapping_loss(gmap, params, view, intr, cfg))
    optimise_map(gmap, [view], intr, cfg, iterations=8)
    assert sizes[1:] == [(24, 18)] * 6 + [(48, 36)] * 2
    assert float(mapping_loss(gmap, gmap.parameters(), view, intr, cfg)) < before
    slam.close()


def test_half_res_fraction_out_of_range_is_refused():
    from mapper.slam._config import MappingConfig

    with pytest.raises(ValueError, match="half_res_fraction"):
        MappingConfig(half_res_fraction=1.5)
