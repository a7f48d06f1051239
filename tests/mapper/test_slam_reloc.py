"""Relocalisation (mapper/slam/_reloc.py): a jump the local alignment cannot bridge is found from a global guess."""
from __future__ import annotations

import numpy as np
import pytest

from mapper.slam import load_config
from mapper.slam._align import AlignResult, RgbdPyramid, align, gray_from_rgb, photometric_error
from mapper.slam._config import ConfigError
from mapper.slam._pose import rotation_angle_deg
from mapper.slam._reloc import RelocConfig, choose, motion_hypotheses
from mapper.testing.slam_scene import default_intrinsics, render_frame, trajectory
from mapstore import invert_pose
from tests.mapper.test_slam_align import _run_slam

INTR = default_intrinsics(160, 120)


def _pyramid(pose):
    rgb, depth = render_frame(pose, INTR)
    return RgbdPyramid.build(depth, gray_from_rgb(rgb), INTR)


def _track(relocalize: bool, *, step_m: float):
    cfg = load_config("fast").replace(mapping={"iterations": 3, "first_frame_iterations": 10},
                                      tracking={"relocalize": relocalize, "iterations": 5})
    slam, truth, stats = _run_slam(cfg, n=3, step_m=step_m)
    errors_mm = [float(np.linalg.norm(e[:3, 3] - t[:3, 3]) * 1000) for e, t in zip(slam.poses, truth)]
    return slam, stats, errors_mm


def test_a_gap_of_dropped_frames_is_relocalised():
    # 25 cm between frames and no velocity yet: the guess (the previous pose) is outside the alignment's basin.
    slam, stats, errors_mm = _track(False, step_m=0.25)
    assert stats[1].tracking_fallback and max(errors_mm) > 100      # lost without relocalisation
    slam, stats, errors_mm = _track(True, step_m=0.25)
    assert stats[1].relocalized and not stats[1].tracking_fallback
    assert slam.relocalizations == 1 and slam.tracking_fallbacks == 0
    assert max(errors_mm) < 2.0
    assert not stats[2].relocalized     # with the motion known, the next frame aligns from its guess again


def test_motion_hypotheses_contain_the_true_motion():
    poses = trajectory(2, step_m=0.25)
    truth = invert_pose(poses[0]) @ poses[1]        # reference (frame 0) from source (frame 1)
    hyps = motion_hypotheses(_pyramid(poses[1]), _pyramid(poses[0]), RelocConfig(tries=2))
    assert 1 <= len(hyps) <= 2
    errors = [(np.linalg.norm(h[:3, 3] - truth[:3, 3]), rotation_angle_deg(h[:3, :3], truth[:3, :3])) for h in hyps]
    assert min(t for t, _ in errors) < 0.05 and min(r for _, r in errors) < 5.0


def test_motion_hypotheses_of_an_empty_frame_are_none():
    pose = trajectory(1)[0]
    empty = RgbdPyramid.build(np.zeros((INTR.height, INTR.width), np.float32),
                              np.zeros((INTR.height, INTR.width)), INTR)
    assert motion_hypotheses(empty, _pyramid(pose)) == []


def test_config_refuses_a_zero_relocalisation_voxel(tmp_path):
    path = tmp_path / "c.toml"
    path.write_text("[tracking]\nreloc_voxel_m = 0.0\n")
    with pytest.raises(ConfigError, match="reloc_voxel_m"):
        load_config("fast", path)
    path.write_text("[tracking]\nrelocalize = false\nreloc_voxel_m = 0.0\n")
    assert not load_config("fast", path).tracking.relocalize


def _fit(converged: bool, x_m: float) -> AlignResult:
    pose = np.eye(4)
    pose[0, 3] = x_m
    return AlignResult(ref_from_source=pose, ok=False, converged=converged, inlier_fraction=0.9, rms_depth_m=0.001,
                       iterations=5)


def test_choose_keeps_the_converged_fit_that_matches_the_texture():
    # Three fits slid along a wall fit the geometry alike; the texture (photometric error) picks the right one, a
    # fit that did not converge never competes, and nothing is kept when no fit matches the texture.
    error_of = {0.0: 0.05, 0.3: 0.002, 0.7: 0.04, 0.5: 0.0}
    err = lambda r: error_of[float(r.ref_from_source[0, 3])]  # noqa: E731
    fits = [_fit(True, 0.0), _fit(True, 0.3), _fit(True, 0.7), _fit(False, 0.5)]
    assert choose(fits, err).ref_from_source[0, 3] == 0.3
    assert choose([fits[0], fits[2], fits[3]], err) is None
    assert choose([fits[0]], err, RelocConfig(max_photometric=0.06)) is fits[0]


def test_photometric_error_is_low_at_the_true_pose_and_high_slid_along_the_view():
    poses = trajectory(2, step_m=0.05)
    src, ref = _pyramid(poses[1]), _pyramid(poses[0])
    truth = invert_pose(poses[0]) @ poses[1]
    fit = align(src, ref, truth)
    assert fit.ok and fit.converged
    slid = truth.copy()
    slid[:3, 3] += truth[:3, :3] @ np.array([0.3, 0.0, 0.0])    # 30 cm sideways in the source camera
    assert photometric_error(src, ref, fit.ref_from_source) < 0.01 < photometric_error(src, ref, slid)
