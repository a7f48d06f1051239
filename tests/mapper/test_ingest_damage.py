"""Builds from damaged logs (issue 18, items 12-14): frames without instance masks are skipped by the
annotations segmenter and counted, a cut log still builds from what was read."""
from __future__ import annotations

import json

import numpy as np

from mapper.cli import main
from mapper.ingest import LogReader, LogWriter
from mapper.testing.slam_scene import default_intrinsics, render_frame, trajectory

QUICK = """
[tracking]
iterations = 20
[mapping]
iterations = 8
first_frame_iterations = 40
every_n_frames = 2
[keyframes]
every_n_frames = 3
"""


def test_keyframes_without_masks_are_skipped_and_counted(tmp_path, capsys):
    intr = default_intrinsics(48, 36)
    log = tmp_path / "cut.mcap"
    with LogWriter(log) as w:
        w.write_camera_info(intr, stamp_ns=0)
        for i, pose in enumerate(trajectory(7, step_m=0.02)):
            rgb, depth = render_frame(pose, intr)
            inst = np.where(depth > 0, 1 + (np.arange(48)[None, :] >= 24), 0).astype(np.uint16)
            # the last frames lost their instance image (a log cut or damaged there)
            w.write_frame(stamp_ns=(i + 1) * 33_333_333, rgb=rgb, depth_m=depth, world_from_camera=pose,
                          instances=inst if i < 3 else None, labels={1: "box", 2: "wall"} if i < 3 else None)
    assert LogReader(log).info().instance_frame_count == 3
    cfg = tmp_path / "quick.toml"
    cfg.write_text(QUICK)
    assert main(["build", str(log), "--out", str(tmp_path / "m.map"), "--config", str(cfg), "--json"]) == 0
    report = json.loads(capsys.readouterr().out)
    assert report["segmenter"] == "annotations"
    assert report["keyframes_without_masks"] >= 1
    assert report["metrics"]["keyframes"] > report["keyframes_without_masks"]
    assert report["objects"] >= 1        # the masked keyframes still give objects
