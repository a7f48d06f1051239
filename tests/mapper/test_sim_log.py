"""simulate -> MCAP -> LogReader round trip: every contract topic comes back as rendered."""
from __future__ import annotations

import numpy as np
import pytest

from mapper.sim import ground_truth_objects, intrinsics_for, make_scene, render_frames, simulate_log

import mapper.ingest as ingest
if not hasattr(ingest, "LogReader") or not hasattr(ingest, "LogWriter"):
    pytest.skip("mapper.ingest has no LogReader/LogWriter yet", allow_module_level=True)

W, H, N = 48, 36, 5


@pytest.mark.parametrize("color_format", ["rgb8", "png", "bgr8"])
def test_round_trip_is_exact(tmp_path, color_format):
    out = simulate_log("bedroom", tmp_path / "sub" / "log.mcap", frames=N, width=W, height=H, seed=2,
                       color_format=color_format, depth_format="32FC1", progress=False)
    reader = ingest.LogReader(out)
    assert reader.intrinsics == intrinsics_for(width=W, height=H)
    scene = make_scene("bedroom", seed=2)
    ref = list(render_frames(scene, frames=N, width=W, height=H, seed=2))
    got = list(reader.frames())
    assert len(got) == N
    for a, b in zip(got, ref):
        assert a.stamp_ns == b.stamp_ns
        assert np.array_equal(a.rgb, b.rgb)
        assert np.array_equal(a.depth_m, b.depth_m)
        assert np.array_equal(a.instances, b.instances)
        assert np.allclose(a.world_from_camera, b.world_from_camera, atol=1e-12)
        assert dict(a.labels) == scene.labels
    gt = reader.ground_truth_objects()
    want = ground_truth_objects(scene)
    assert [(g.id, g.label) for g in gt] == [(g.id, g.label) for g in want]
    for g, w in zip(gt, want):
        assert np.array_equal(np.asarray(g.min), w.min) and np.array_equal(np.asarray(g.max), w.max)


def test_default_log_has_millimetre_depth_noise_holes_and_every_topic(tmp_path):
    from mapper.cli import main

    out = tmp_path / "office.mcap"
    out.write_bytes(b"old")                            # replaced, not appended to
    assert main(["simulate", "--scene", "office", "--out", str(out), "--frames", "4", "--width", str(W),
                 "--height", str(H), "--depth-noise", "--seed", "1"]) == 0
    reader = ingest.LogReader(out)
    info = reader.info()
    topics = {t.name for t in info.topics}
    t = ingest.Topics()
    assert {t.color, t.depth, t.camera_info, t.tf, t.instances, t.labels, t.groundtruth} <= topics
    ref = list(render_frames(make_scene("office", seed=1), frames=4, width=W, height=H, seed=1, depth_noise=True))
    for a, b in zip(reader.frames(), ref):
        assert np.array_equal(a.depth_m == 0, b.depth_m == 0)        # holes survive the 16UC1 encoding
        assert np.abs(a.depth_m - b.depth_m).max() <= 0.0005 + 1e-6   # millimetre quantisation
        assert (b.depth_m == 0).any()
