"""`mapper build` end to end on small contract logs written from the analytic test scene."""
from __future__ import annotations

import json

import numpy as np
import pytest
import torch

from mapper.cli import main
from mapper.testing.slam_scene import default_intrinsics, render_frame, trajectory

import mapper.ingest as ingest
import mapstore
if not hasattr(mapstore, "open_map") or not hasattr(ingest, "LogWriter"):
    pytest.skip("mapstore.open_map / mapper.ingest.LogWriter not landed yet", allow_module_level=True)

QUICK = """
[tracking]
iterations = 30
[mapping]
iterations = 10
first_frame_iterations = 60
every_n_frames = 2
[keyframes]
every_n_frames = 3
"""


@pytest.fixture(autouse=True, scope="module")
def _one_thread():
    old = torch.get_num_threads()
    torch.set_num_threads(1)   # shared test machine: avoid OpenMP oversubscription
    yield
    torch.set_num_threads(old)


def _write_log(path, *, frames: int, with_tf: bool, width=48, height=36, step_m=0.02):
    intr = default_intrinsics(width, height)
    poses = trajectory(frames, step_m=step_m)
    with ingest.LogWriter(path) as w:
        w.write_camera_info(intr, stamp_ns=0)
        for i, pose in enumerate(poses):
            rgb, depth = render_frame(pose, intr)
            w.write_frame(stamp_ns=(i + 1) * 33_333_333, rgb=rgb, depth_m=depth,
                          world_from_camera=pose if with_tf else None)
    return poses


@pytest.fixture(scope="module")
def logs(tmp_path_factory):
    d = tmp_path_factory.mktemp("logs")
    cfg = d / "quick.toml"
    cfg.write_text(QUICK)
    poses = _write_log(d / "tf.mcap", frames=7, with_tf=True)
    _write_log(d / "notf.mcap", frames=2, with_tf=False)
    return {"dir": d, "tf": d / "tf.mcap", "notf": d / "notf.mcap", "config": cfg, "poses": poses}


def _build(logs, out, *extra, capsys=None):
    rc = main(["build", str(logs["tf"]), "--out", str(out), "--config", str(logs["config"]), "--json", *extra])
    return rc


def test_poses_log_reproduces_log_poses_exactly(logs, tmp_path, capsys):
    out = tmp_path / "map_log"
    assert _build(logs, out, "--poses", "log") == 0
    report = json.loads(capsys.readouterr().out)
    m = mapstore.open_map(out)
    fp = m.frame_poses()
    log_poses = [f.world_from_camera for f in ingest.LogReader(logs["tf"]).frames()]
    assert len(fp) == len(log_poses) == 7
    for a, b in zip(fp.world_from_camera, log_poses):
        assert np.array_equal(a, b)              # bit-exact, not approximately
    assert report["metrics"]["ate_rmse_cm"] < 1e-9
    assert len(m.keyframes) == 3                 # frames 0, 3, 6
    assert m.splats.means.shape[0] == report["metrics"]["gaussians"] > 0
    assert m.metrics["psnr_db"] > 15 and m.metrics["depth_l1_cm"] < 20


def test_slam_build_tracks_within_ate_bound_and_anchors_first_pose(logs, tmp_path, capsys):
    out = tmp_path / "map_slam"
    assert _build(logs, out) == 0
    report = json.loads(capsys.readouterr().out)
    m = mapstore.open_map(out)
    fp = m.frame_poses()
    first = next(iter(ingest.LogReader(logs["tf"]).frames())).world_from_camera
    np.testing.assert_array_equal(fp.world_from_camera[0], first)   # /tf anchors the map
    # Stated bound for this 7-frame, 2 cm/frame, 48x36 log: ATE < 0.3 cm (measured 0.11 with the RGB-D alignment,
    # which tracked every frame; no tracking would give ~4 cm).
    assert m.metrics["ate_rmse_cm"] < 0.3, m.metrics
    assert m.metrics["tracking"] == "rgbd" and m.metrics["tracking_fallback_frames"] == 0
    assert report["metrics"]["raster_backend"] in ("torch", "native")
    assert m.metrics["frames"] == 7 and m.metrics["keyframes"] == 3
    # real-time factor: 7 frames at 30 fps are 0.233 s of log, over the wall time of tracking and mapping
    met = report["metrics"]
    assert met["log_seconds"] == pytest.approx(7 / 30, rel=1e-6)
    assert met["real_time_factor"] == pytest.approx(met["log_seconds"] / (met["seconds_per_frame"] * 7))


def test_stride_max_frames_and_downscale(logs, tmp_path, capsys):
    out = tmp_path / "map_small"
    assert _build(logs, out, "--poses", "log", "--stride", "2", "--max-frames", "3", "--downscale", "2") == 0
    capsys.readouterr()
    m = mapstore.open_map(out)
    full = default_intrinsics(48, 36)
    assert (m.intrinsics.width, m.intrinsics.height) == (24, 18)
    assert m.intrinsics.fx == pytest.approx(full.scaled(0.5).fx)
    assert m.keyframe_rgb(0).shape == (18, 24, 3)
    fp = m.frame_poses()
    assert len(fp) == 3
    third = list(ingest.LogReader(logs["tf"]).frames())[2].world_from_camera
    np.testing.assert_array_equal(fp.world_from_camera[1], third)   # stride 2: frames 0, 2, 4
    assert m.metrics["log_seconds"] == pytest.approx(6 / 30, rel=1e-6)   # the log they span, not 3 frames' worth


def test_text_summary_names_the_real_time_factor(logs, tmp_path, capsys):
    out = tmp_path / "map_text"
    assert main(["build", str(logs["tf"]), "--out", str(out), "--config", str(logs["config"]), "--poses", "log"]) == 0
    line = [ln for ln in capsys.readouterr().out.splitlines() if ln.startswith("mapper build: wrote")][0]
    rtf = mapstore.open_map(out).metrics["real_time_factor"]
    assert f"real-time factor {rtf:.2f} (0.2 s of log)" in line


def test_real_time_factor_of_one_frame_is_unknown():
    from mapper._build import log_span_s, real_time_factor

    assert log_span_s([5]) == 0.0 and real_time_factor([5], 1.0) is None
    assert real_time_factor([0, 100_000_000, 200_000_000], 0.15) == pytest.approx(2.0)   # 0.3 s of log in 0.15 s


@pytest.mark.parametrize("flags, match", [
    (["--stride", "0"], "--stride"),
    (["--downscale", "0.5"], "--downscale"),
    (["--max-frames", "0"], "--max-frames"),
])
def test_bad_flags_exit_2_with_reason(logs, tmp_path, capsys, flags, match):
    assert _build(logs, tmp_path / "bad", *flags) == 2
    assert match in capsys.readouterr().err


def test_poses_log_without_tf_is_bad_input(logs, tmp_path, capsys):
    rc = main(["build", str(logs["notf"]), "--out", str(tmp_path / "m"), "--poses", "log", "--json"])
    assert rc == 2
    assert "no /tf" in capsys.readouterr().err


@pytest.mark.skipif(torch.cuda.is_available(), reason="this machine has CUDA")
def test_cuda_without_device_is_bad_input(logs, tmp_path, capsys):
    assert _build(logs, tmp_path / "m", "--device", "cuda") == 2
    assert "cuda" in capsys.readouterr().err


def test_progress_real_time_factor_agrees_with_the_metric_and_fixes_its_period_early():
    from mapper._build import ProgressRealTime, real_time_factor

    bar = ProgressRealTime(period_frames=5)
    stamps = [i * 33_333_333 for i in range(40)]
    for k, s in enumerate(stamps):
        bar.add(s)
        assert bar.factor(2.0) == (None if k == 0 else pytest.approx(real_time_factor(stamps[:k + 1], 2.0)))
    bar.add(stamps[-1] + 10 * 33_333_333)     # a gap of ten frames: the span grows, the period stays one frame
    assert bar.factor(1.0) == pytest.approx((50 * 33_333_333) / 1e9)


def test_only_keyframes_moved_after_they_were_written_are_rewritten():
    from types import SimpleNamespace

    from mapper._build import moved_keyframe_poses

    written = [np.eye(4) for _ in range(3)]
    moved = np.eye(4)
    moved[0, 3] = 0.01
    slam = SimpleNamespace(keyframes=SimpleNamespace(poses=[np.eye(4), moved, np.eye(4)]))
    tracked = SimpleNamespace(slam=slam, keyframe_ids=[7, 8, 9], written_poses=written)
    out = moved_keyframe_poses(tracked)
    assert [kid for kid, _ in out] == [8] and np.array_equal(out[0][1], moved)
