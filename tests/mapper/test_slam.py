"""SLAM core on in-memory frames: tracking accuracy, a short SLAM run, config loading, metrics, keyframe store."""
from __future__ import annotations

import math

import numpy as np
import pytest
import torch

from mapper import InputError
from mapper.slam._config import ConfigError, load_config
from mapper.slam._gaussians import GaussianMap, seed_gaussians
from mapper.slam._keyframes import KeyframeStore
from mapper.slam._mapping import frame_tensors
from mapper.slam._metrics import (align_rigid, ate_rmse_cm, depth_l1_cm, psnr_db, ssim, ssim_band_reference,
                                  ssim_conv_reference, ssim_target)
from mapper.slam._pose import rotation_angle_deg
from mapper.slam._slam import SplatSlam
from mapper.testing.slam_scene import default_intrinsics, render_frame, trajectory
from mapper.slam._tracking import constant_velocity_guess, track_frame, tracking_loss
from mapstore import invert_pose, pose_from_quat_trans


pytestmark = pytest.mark.usefixtures("one_torch_thread")


def _perturb(pose: np.ndarray, *, trans_m: float, rot_deg: float) -> np.ndarray:
    axis = np.array([0.3, -0.5, 0.8])
    axis /= np.linalg.norm(axis)
    half = math.radians(rot_deg) / 2
    d = pose_from_quat_trans(np.r_[math.cos(half), math.sin(half) * axis], trans_m * np.array([0.6, -0.5, 0.62]) / np.linalg.norm([0.6, -0.5, 0.62]))
    return pose @ d


def _tracking_scene():
    """A map seeded from frame 0 and the frame it renders from the true pose 4 (silhouette-normalised depth)."""
    intr = default_intrinsics(48, 36)
    poses = trajectory(6, step_m=0.02)
    rgb0, depth0 = render_frame(poses[0], intr)
    t_rgb, t_depth = frame_tensors(rgb0, depth0, device="cpu")
    gmap = GaussianMap(backend="torch")
    gmap.add(*seed_gaussians(t_rgb, t_depth, torch.tensor(poses[0], dtype=torch.float32), intr, t_depth > 0,
                             subsample_px=1, scale_factor=1.0, opacity_logit=3.0, max_depth_m=10.0))
    true_pose = poses[4]
    with torch.no_grad():
        r = gmap.render(torch.tensor(invert_pose(true_pose), dtype=torch.float32), intr)
    obs_rgb = r.color.clamp(0, 1)
    obs_depth = torch.where(r.silhouette > 0.5, r.depth / r.silhouette.clamp_min(1e-6), torch.zeros_like(r.depth))
    return intr, gmap, true_pose, obs_rgb, obs_depth


def test_tracking_recovers_perturbed_pose_on_rendered_scene():
    """A 2 cm / 1.5 deg error on a frame rendered from the map itself comes back to < 5 mm / 0.5 deg."""
    intr, gmap, true_pose, obs_rgb, obs_depth = _tracking_scene()
    guess = _perturb(true_pose, trans_m=0.02, rot_deg=1.5)
    assert np.linalg.norm(guess[:3, 3] - true_pose[:3, 3]) == pytest.approx(0.02, abs=1e-6)
    cfg = load_config("fast").replace(tracking={"iterations": 80, "lr_translation": 0.001}).tracking
    res = track_frame(gmap, obs_rgb, obs_depth, guess, intr, cfg)
    err_mm = 1000 * np.linalg.norm(res.world_from_camera[:3, 3] - true_pose[:3, 3])
    err_deg = rotation_angle_deg(res.world_from_camera[:3, :3], true_pose[:3, :3])
    assert err_mm < 5.0 and err_deg < 0.5, (err_mm, err_deg)
    assert res.loss < res.initial_loss


def test_constant_velocity_guess_extrapolates_motion():
    p = trajectory(3, step_m=0.03)
    motion = invert_pose(p[0]) @ p[1]
    g = constant_velocity_guess([p[0], p[1]])
    np.testing.assert_allclose(g, p[1] @ motion, atol=1e-9)
    np.testing.assert_allclose(constant_velocity_guess([p[0]]), p[0])


def test_short_slam_run_tracks_within_bound():
    """SLAM on ray-cast frames of a textured room (not rendered by the map) moving 2 cm per frame.

    A tracker that did not move the pose would leave ATE ~3.4 cm; at this tiny resolution (pixels ~8 cm at 3 m)
    tracking gets ~0.6 cm.
    """
    intr = default_intrinsics(48, 36)
    poses = trajectory(6, step_m=0.02)
    cfg = load_config("fast").replace(
        tracking={"iterations": 30}, mapping={"iterations": 10, "first_frame_iterations": 60, "every_n_frames": 2},
        keyframes={"every_n_frames": 2, "cache_in_memory": 2})
    seen = []
    slam = SplatSlam(intr, cfg, on_keyframe=lambda kf: seen.append(kf.frame_index))
    for i, pose in enumerate(poses):
        rgb, depth = render_frame(pose, intr)
        st = slam.process(index=i, stamp_ns=i * 33_000_000, rgb=rgb, depth_m=depth,
                          world_from_camera=pose if i == 0 else None)
        assert st.gaussians > 0
    np.testing.assert_array_equal(slam.poses[0], poses[0])          # the first pose anchors the map
    ate = ate_rmse_cm(np.stack(slam.poses), np.stack(poses))
    assert ate < 1.2, ate
    assert seen == [0, 2, 4] and len(slam.keyframes) == 3
    # Keyframe images spilled beyond the cache come back intact.
    kf0 = slam.keyframes.get(0)
    np.testing.assert_array_equal(kf0.rgb, render_frame(poses[0], intr)[0])
    slam.close()


def test_log_poses_are_used_exactly_and_missing_ones_are_an_input_error():
    intr = default_intrinsics(32, 24)
    poses = trajectory(3, step_m=0.02)
    cfg = load_config("fast").replace(mapping={"iterations": 2, "first_frame_iterations": 2})
    slam = SplatSlam(intr, cfg, backend="torch", use_log_poses=True)
    for i, pose in enumerate(poses):
        rgb, depth = render_frame(pose, intr)
        slam.process(index=i, stamp_ns=i, rgb=rgb, depth_m=depth, world_from_camera=pose)
    for a, b in zip(slam.poses, poses):
        assert np.array_equal(a, b)
    rgb, depth = render_frame(poses[-1], intr)
    with pytest.raises(InputError, match="frame 3 has no /tf pose"):
        slam.process(index=3, stamp_ns=3, rgb=rgb, depth_m=depth, world_from_camera=None)
    with pytest.raises(InputError, match="do not match"):
        slam.process(index=4, stamp_ns=4, rgb=rgb[:, :5], depth_m=depth, world_from_camera=poses[0])


def test_densify_fills_unseen_pixels_and_prune_drops_transparent():
    from mapper.slam._mapping import densify, prune

    intr = default_intrinsics(32, 24)
    cfg = load_config("fast")
    pose = trajectory(1)[0]
    rgb, depth = render_frame(pose, intr)
    t_rgb, t_depth = frame_tensors(rgb, depth, device="cpu")
    gmap = GaussianMap(backend="torch")
    left = torch.zeros_like(t_depth, dtype=torch.bool)
    left[:, :16] = True
    gmap.add(*seed_gaussians(t_rgb, t_depth, torch.tensor(pose, dtype=torch.float32), intr, left, subsample_px=1,
                             scale_factor=1.0, opacity_logit=3.0, max_depth_m=10.0))
    n0 = len(gmap)
    added = densify(gmap, t_rgb, t_depth, torch.tensor(pose, dtype=torch.float32),
                    torch.tensor(invert_pose(pose), dtype=torch.float32), intr,
                    cfg.densify.__class__(subsample_px=1), cfg.init)
    assert 0.3 * n0 < added < 1.2 * n0          # about the right half of the image, not the covered left half
    gmap.opacity_logits[:10] = -8.0             # opacity 3e-4 < 0.005
    assert prune(gmap, cfg.prune, scene_radius_m=2.0) == 10


def test_keyframe_overlap_selection_prefers_overlapping_views():
    intr = default_intrinsics(32, 24)
    poses = trajectory(40, step_m=0.04)
    store = KeyframeStore(cache_in_memory=2)
    for i in (0, 10, 20, 30, 39):
        rgb, depth = render_frame(poses[i], intr)
        store.add(frame_index=i, stamp_ns=i, world_from_camera=poses[i], rgb=rgb, depth_m=depth)
    _, depth = render_frame(poses[38], intr)
    best = store.best_overlap(torch.from_numpy(depth), poses[38], intr, k=2, samples=500)
    assert best[0] == 4 and len(best) == 2      # the keyframe at frame 39 overlaps most with frame 38
    assert store.best_overlap(torch.from_numpy(depth), poses[38], intr, k=2, samples=500, exclude={4})[0] != 4
    store.close()


def test_config_presets_and_overrides(tmp_path):
    fast, acc = load_config("fast"), load_config("accurate")
    assert acc.tracking.iterations > fast.tracking.iterations and acc.mapping.iterations > fast.mapping.iterations
    f = tmp_path / "o.toml"
    f.write_text("[tracking]\niterations = 7\n[mapping]\nssim_weight = 0.5\n")
    cfg = load_config("accurate", f)
    assert cfg.tracking.iterations == 7 and cfg.mapping.ssim_weight == 0.5 and cfg.mapping.iterations == acc.mapping.iterations
    with pytest.raises(AttributeError):
        cfg.tracking.iterations = 3  # frozen
    for text, match in (("[tracking]\niterashuns = 3\n", "iterashuns"), ("[nope]\na = 1\n", "nope"),
                        ("[tracking]\niterations = 'x'\n", "integer"), ("[tracking\n", "TOML")):
        f.write_text(text)
        with pytest.raises(ConfigError, match=match):
            load_config("fast", f)
    with pytest.raises(ConfigError, match="medium"):
        load_config("medium")
    with pytest.raises(ConfigError, match="not found"):
        load_config("fast", tmp_path / "missing.toml")


def test_metrics():
    rng = np.random.default_rng(0)
    gt = np.tile(np.eye(4), (20, 1, 1))
    gt[:, :3, 3] = rng.normal(size=(20, 3))
    # A rigidly moved copy has zero ATE; noise of 1 cm per axis gives about sqrt(3) cm.
    t = pose_from_quat_trans(np.array([0.9, 0.1, 0.3, -0.2]), np.array([1.0, -2.0, 0.5]))
    est = np.einsum("ij,njk->nik", t, gt)
    assert ate_rmse_cm(est, gt) < 1e-9
    est[:, :3, 3] += rng.normal(scale=0.01, size=(20, 3))
    assert 1.0 < ate_rmse_cm(est, gt) < 2.5
    r, tr = align_rigid(gt[:, :3, 3], gt[:, :3, 3] @ t[:3, :3].T + t[:3, 3])
    np.testing.assert_allclose(r, t[:3, :3], atol=1e-9)
    img = rng.random((12, 16, 3))
    assert psnr_db(img, img) == float("inf")
    assert psnr_db(np.clip(img + 0.1, 0, 1), img) < 21
    d = np.ones((4, 4), np.float32)
    d[0, 0] = 0
    assert depth_l1_cm(d + 0.02, d) == pytest.approx(2.0, abs=1e-4)
    a = torch.rand(20, 20, 3, dtype=torch.float64)
    assert float(ssim(a, a)) == pytest.approx(1.0)
    assert float(ssim(a, torch.rand(20, 20, 3, dtype=torch.float64))) < 0.5


def test_tracking_with_nothing_in_view_keeps_the_guess():
    intr = default_intrinsics(32, 24)
    pose = trajectory(1)[0]
    rgb, depth = render_frame(pose, intr)
    t_rgb, t_depth = frame_tensors(rgb, depth, device="cpu")
    gmap = GaussianMap(backend="torch")
    behind = torch.tensor(pose[:3, 3] - 1.0 * pose[:3, 2], dtype=torch.float32)[None]   # 1 m behind the camera
    gmap.add(behind, torch.ones(1, 3), torch.full((1, 1), -3.0), torch.zeros(1))
    res = track_frame(gmap, t_rgb, t_depth, pose, intr, load_config("fast").tracking)
    np.testing.assert_allclose(res.world_from_camera, pose, atol=1e-12)
    assert res.used_pixels == 0 and math.isnan(res.loss)


@pytest.mark.parametrize("shape", [(24, 32, 3), (7, 5, 3), (13, 40, 3), (70, 100, 3)])
def test_separable_ssim_matches_conv2d_reference_value_and_gradient(shape):
    # The fast SSIM (banded-matrix separable blur) must be the same function as the 2D-conv reference, borders
    # (zero padding) included, and give the same gradients the mapping step follows.
    g = torch.Generator().manual_seed(1)
    a = torch.rand(*shape, generator=g, dtype=torch.float64, requires_grad=True)
    b = (a.detach() * 0.7 + 0.3 * torch.rand(*shape, generator=g, dtype=torch.float64)).clamp(0, 1)
    fast = ssim(a, b)
    (g_fast,) = torch.autograd.grad(fast, a)
    ref = ssim_conv_reference(a, b)
    (g_ref,) = torch.autograd.grad(ref, a)
    assert fast.item() == pytest.approx(ref.item(), abs=1e-12)
    torch.testing.assert_close(g_fast, g_ref, atol=1e-12, rtol=1e-9)
    # the mapping round's form: the target's moments blurred once, beforehand
    pre = ssim(a, b, target=ssim_target(b))
    (g_pre,) = torch.autograd.grad(pre, a)
    assert pre.item() == pytest.approx(ref.item(), abs=1e-12)
    torch.testing.assert_close(g_pre, g_ref, atol=1e-12, rtol=1e-9)
    # the blocked blur + hand-written gradient against the unblocked band products through autograd
    band = ssim_band_reference(a, b)
    (g_band,) = torch.autograd.grad(band, a)
    assert pre.item() == pytest.approx(band.item(), abs=1e-12)
    torch.testing.assert_close(g_pre, g_band, atol=1e-12, rtol=1e-9)


def test_ssim_to_target_float32_at_mapping_size_matches_band_reference():
    # The mapping step's case: float32 renders at 160x120 (several blur blocks per axis), a target unlike the render.
    g = torch.Generator().manual_seed(2)
    a = torch.rand(120, 160, 3, generator=g, requires_grad=True)
    b = torch.rand(120, 160, 3, generator=g)
    fast = ssim(a, b, target=ssim_target(b))
    (g_fast,) = torch.autograd.grad(fast * 3.0, a)
    ref = ssim_band_reference(a.double(), b.double())
    (g_ref,) = torch.autograd.grad(ref * 3.0, a)
    assert fast.item() == pytest.approx(ref.item(), abs=1e-6)
    torch.testing.assert_close(g_fast.double(), g_ref.double(), atol=1e-9, rtol=1e-4)
    assert float(g_fast.abs().max()) > 1e-7          # a real gradient, not zeros


def test_tracking_early_stop_on_plateau_uses_fewer_steps_and_stays_accurate():
    """Same recovery as above, but with a large step budget and plateau stopping: it stops early, still < 5 mm."""
    intr, gmap, true_pose, obs_rgb, obs_depth = _tracking_scene()
    guess = _perturb(true_pose, trans_m=0.02, rot_deg=1.5)
    cfg = load_config("fast").replace(tracking={"iterations": 400, "lr_translation": 0.001,
                                                "early_stop_loss_rel": 0.01, "early_stop_window": 10}).tracking
    res = track_frame(gmap, obs_rgb, obs_depth, guess, intr, cfg)
    err_mm = 1000 * np.linalg.norm(res.world_from_camera[:3, 3] - true_pose[:3, 3])
    assert res.iterations < 400, res.iterations
    assert err_mm < 5.0, (err_mm, res.iterations)
    assert res.loss < res.initial_loss


@pytest.mark.parametrize("shape", [(120, 160, 3), (7, 5, 3), (30, 13, 3)])
def test_native_ssim_matches_torch_twin_and_band_reference(shape):
    # The mapping step's SSIM runs in native/ssim.cpp when built: same value and gradient as the torch twin and the
    # autograd band reference (float32 render, a target unlike it), borders included (small and odd sizes).
    from mapper.slam._metrics import native_ssim_available, ssim_target_torch, ssim_to_target_native, ssim_to_target_torch

    if not native_ssim_available():
        pytest.skip("mapper.slam._ssim_native_ext not built")
    g = torch.Generator().manual_seed(3)
    a = torch.rand(*shape, generator=g, requires_grad=True)
    b = (a.detach() * 0.5 + 0.5 * torch.rand(*shape, generator=g)).clamp(0, 1)
    tgt = ssim_target(b)
    nat = ssim_to_target_native(a, b, tgt)
    (g_nat,) = torch.autograd.grad(nat * 3.0, a)
    tw = ssim_to_target_torch(a, b, ssim_target_torch(b))
    (g_tw,) = torch.autograd.grad(tw * 3.0, a)
    ref = ssim_band_reference(a.double(), b.double())
    (g_ref,) = torch.autograd.grad(ref * 3.0, a)
    assert nat.item() == pytest.approx(tw.item(), abs=1e-6) and nat.item() == pytest.approx(ref.item(), abs=1e-6)
    tol = 1e-5 * float(g_ref.abs().max())            # float32 sums in another order: rounding, nothing more
    torch.testing.assert_close(g_nat, g_tw, atol=tol, rtol=1e-4)
    torch.testing.assert_close(g_nat, g_ref, atol=tol, rtol=1e-4)
    assert float(g_nat.abs().max()) > 1e-7
    # the target's half: the native blur against the torch twin's
    from mapper.slam._metrics import ssim_target_torch
    for got, want in zip(tgt, ssim_target_torch(b)):
        torch.testing.assert_close(got, want, atol=1e-6, rtol=1e-5)
    # `ssim` takes the native kernel for float32 CPU images; without a gradient it returns the same value
    assert ssim(a, b, target=tgt).item() == pytest.approx(nat.item(), abs=1e-7)
    with torch.no_grad():
        assert float(ssim(a.detach(), b, target=tgt)) == pytest.approx(nat.item(), abs=1e-7)


def test_native_ssim_avx2_and_sse2_copies_agree_bit_for_bit():
    # Users without AVX2 get the SSE2 copy: the same numbers, not just close ones (no FMA in either).
    from mapper.slam import _metrics
    from mapper.slam._metrics import native_ssim_available, ssim_to_target_native

    if not native_ssim_available() or _metrics._ssim_ext.isa() != "avx2":
        pytest.skip("needs the native SSIM and an AVX2 CPU")
    g = torch.Generator().manual_seed(4)
    a = torch.rand(37, 53, 3, generator=g, requires_grad=True)
    b = torch.rand(37, 53, 3, generator=g)
    out = {}
    try:
        for isa in ("avx2", "generic"):
            _metrics._ssim_ext.set_isa(isa)
            v = ssim_to_target_native(a, b, ssim_target(b))
            out[isa] = (v.item(), torch.autograd.grad(v, a)[0])
    finally:
        _metrics._ssim_ext.set_isa("auto")
    assert out["avx2"][0] == out["generic"][0]
    assert torch.equal(out["avx2"][1], out["generic"][1])


def test_native_ssim_refuses_mismatched_shapes():
    from mapper.slam._metrics import native_ssim_available, ssim_to_target_native

    if not native_ssim_available():
        pytest.skip("mapper.slam._ssim_native_ext not built")
    b = torch.rand(12, 10, 3)
    with pytest.raises(ValueError, match="mu_y must be"):
        ssim_to_target_native(torch.rand(12, 10, 3), b, (torch.rand(3, 12, 9), torch.rand(3, 12, 10)))
