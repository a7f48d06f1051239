"""Dense RGB-D alignment (mapper/slam/_align.py): Jacobians, accuracy, a flat wall, failure, and the SLAM loop."""
from __future__ import annotations

import dataclasses

import numpy as np
import pytest

from mapper.slam import load_config
from mapper.slam._align import (AlignConfig, RgbdPyramid, align, brightness_affine, gray_from_rgb, photometric_error,
                                residuals, rotation_from_vector)
from mapper.slam._metrics import ate_rmse_cm
from mapper.slam._pose import orthonormalized, rotation_angle_deg
from mapper.slam._slam import SplatSlam
from mapper.testing.slam_scene import default_intrinsics, look_at, render_frame, trajectory
from mapstore import invert_pose

INTR = default_intrinsics(160, 120)


def _pyramid(pose, intr=INTR):
    rgb, depth = render_frame(pose, intr)
    return RgbdPyramid.build(depth, gray_from_rgb(rgb), intr)


def _errors(est: np.ndarray, truth: np.ndarray) -> tuple[float, float]:
    """(translation mm, rotation degrees) of est relative to truth."""
    e = invert_pose(truth) @ est
    return float(np.linalg.norm(e[:3, 3]) * 1000), rotation_angle_deg(np.eye(3), e[:3, :3])


def _step(xi: np.ndarray) -> np.ndarray:
    out = np.eye(4)
    out[:3, :3] = rotation_from_vector(xi[:3])
    out[:3, 3] = xi[3:]
    return out


def test_jacobians_match_finite_differences_of_the_residuals():
    """The analytic d r / d xi (left perturbation) agrees with central differences, term by term."""
    a, b = trajectory(2, step_m=0.02)
    ref, src = _pyramid(a), _pyramid(b)
    cfg = AlignConfig(color_weight=1.0, max_pair_distance_m=1.0)
    pose = invert_pose(a) @ b
    lev_s, lev_r = src.levels[1], ref.levels[1]
    # The photometric Jacobian uses the image gradient (central differences) while the residual interpolates
    # bilinearly; they agree exactly on an intensity ramp, which isolates the chain rule through the projection.
    h, w = lev_r.depth.shape
    vv, uu = np.mgrid[0:h, 0:w].astype(np.float64)
    ramp = np.stack([0.003 * uu - 0.002 * vv + 0.2, np.full((h, w), 0.003), np.full((h, w), -0.002)], -1)
    lev_r = dataclasses.replace(lev_r, gray_grads=ramp.reshape(-1, 3))
    r_geo, j_geo, _, r_col, j_col, _ = residuals(lev_s, lev_r, pose, cfg)
    assert len(r_geo) > 1000 and len(r_col) > 1000
    eps = 1e-6
    compared = 0
    for k in range(6):
        d = np.zeros(6)
        d[k] = eps
        # Same correspondences on both sides: tiny steps keep every nearest-pixel association (checked below).
        rp = residuals(lev_s, lev_r, _step(d) @ pose, cfg)
        rm = residuals(lev_s, lev_r, _step(-d) @ pose, cfg)
        if len(rp[0]) == len(rm[0]) == len(r_geo):
            num = (rp[0] - rm[0]) / (2 * eps)
            # a few pixels switch their association under the step: compare the bulk
            close = np.abs(num - j_geo[:, k]) <= 1e-3 + 1e-3 * np.abs(j_geo[:, k])
            assert close.mean() > 0.98, f"geometric column {k}"
            compared += 1
        if len(rp[3]) == len(rm[3]) == len(r_col):
            num = (rp[3] - rm[3]) / (2 * eps)
            close = np.abs(num - j_col[:, k]) <= 1e-5 + 1e-3 * np.abs(j_col[:, k])
            assert close.mean() > 0.98, f"photometric column {k}"
            compared += 1
    assert compared == 12, "a step changed the correspondence sets: no comparison for some columns"


@pytest.mark.parametrize("step_m", [0.01, 0.04])
def test_alignment_recovers_a_known_motion_to_a_fraction_of_a_millimetre(step_m):
    """Two exact ray-cast frames a few cm apart: from the identity guess the motion comes back to < 0.5 mm."""
    a, b = trajectory(2, step_m=step_m)
    res = align(_pyramid(b), _pyramid(a), np.eye(4))
    mm, deg = _errors(res.ref_from_source, invert_pose(a) @ b)
    assert res.ok and res.inlier_fraction > 0.8
    assert mm < 0.5 and deg < 0.05, (mm, deg)


def test_a_flat_textured_wall_is_pinned_by_the_photometric_term():
    """Facing one wall, point-to-plane leaves sliding along it free; the texture term recovers the slide."""
    eye = np.array([0.0, 0.0, 1.2])
    a = look_at(eye, eye + np.array([0.0, -1.0, 0.0]))   # the y = -1.5 wall fills the view
    b = a.copy()
    b[:3, 3] += np.array([0.02, 0.0, 0.01])              # slide 2 cm along the wall, 1 cm up
    src, ref = _pyramid(b), _pyramid(a)
    truth = invert_pose(a) @ b
    geo_only = align(src, ref, np.eye(4), cfg=AlignConfig(color_weight=0.0))
    both = align(src, ref, np.eye(4))
    assert _errors(both.ref_from_source, truth)[0] < 1.0
    # Without colour the slide is not observable: either refused as ill-posed or left (mostly) unrecovered.
    assert (not geo_only.ok) or _errors(geo_only.ref_from_source, truth)[0] > 5.0


def _far_wall_pair(seed: int, intr):
    """(source, reference, ref_from_source truth): a fronto-parallel wall 2.5 m away filling an 80x60 view, the
    source camera slid 3 cm along it; Kinect-like depth noise (3 mm), lens vignetting (the corners 25 % darker,
    fixed in the image, so it pulls the photometric fit towards no motion) and sensor noise on the gray."""
    h, w, z = intr.height, intr.width, 2.5
    v, u = np.mgrid[0:h, 0:w].astype(np.float64)
    vignetting = 1 - 0.25 * (((u - intr.cx) / (w / 2)) ** 2 + ((v - intr.cy) / (h / 2)) ** 2)
    rng = np.random.default_rng(seed)

    def view(x_m):
        x, y = (u - intr.cx) / intr.fx * z + x_m, (v - intr.cy) / intr.fy * z
        texture = 0.5 + 0.1 * np.sin(7 * x + 1) * np.cos(9 * y) + 0.1 * np.sin(3 * x + 5 * y)
        depth = z + 0.003 * rng.standard_normal((h, w))
        return RgbdPyramid.build(depth, texture * vignetting + 0.005 * rng.standard_normal((h, w)), intr)

    truth = np.eye(4)
    truth[0, 3] = 0.03
    return view(0.03), view(0.0), truth


def test_a_far_wall_does_not_slide_the_fit_along_it():
    """One plane constrains only 3 of the 6 directions by geometry; along the wall only the texture pins the fit.
    With the presets' photometric weight the fit stays within 3 mm of the truth along the wall (measured 1.9-2.6 mm,
    from a guess that has the slide right and the distance 1 cm off); at the old weight (0.01) vignetting and noise
    dragged it 6-21 mm along the wall (the office figure8 far-wall frames 195-203 jumped 1-8 cm the same way)."""
    intr = default_intrinsics(80, 60)
    cfg = SplatSlam(intr, load_config("fast"))._align_config
    old = dataclasses.replace(cfg, color_weight=0.01)
    slides, old_slides = [], []
    for seed in range(3):
        src, ref, truth = _far_wall_pair(seed, intr)
        guess = truth.copy()
        guess[2, 3] += 0.01
        fit, old_fit = align(src, ref, guess, cfg=cfg), align(src, ref, guess, cfg=old)
        assert fit.ok
        assert abs(fit.ref_from_source[2, 3] - truth[2, 3]) < 1e-3      # the distance is fitted, not held
        slides.append(np.linalg.norm(fit.ref_from_source[:2, 3] - truth[:2, 3]) * 1000)
        old_slides.append(np.linalg.norm(old_fit.ref_from_source[:2, 3] - truth[:2, 3]) * 1000)
    assert max(slides) < 3.0, slides
    assert max(old_slides) > 5.0, old_slides


def _wall_pair(gain: float, offset: float):
    """(source, reference, ref_from_source truth): one textured wall, the source slid 2 cm along it and 1 cm up and
    seen under another exposure (gray x gain + offset, clipped)."""
    eye = np.array([0.0, 0.0, 1.2])
    a = look_at(eye, eye + np.array([0.0, -1.0, 0.0]))
    b = a.copy()
    b[:3, 3] += np.array([0.02, 0.0, 0.01])
    rgb, depth = render_frame(b, INTR)
    src = RgbdPyramid.build(depth, np.clip(gain * gray_from_rgb(rgb) + offset, 0.0, 1.0), INTR)
    return src, _pyramid(a), invert_pose(a) @ b


@pytest.mark.parametrize("gain, offset", [(1.35, 0.0), (0.7, 0.03)])
def test_an_exposure_step_on_a_flat_wall_is_tracked_with_affine_brightness(gain, offset):
    """An auto-exposure step between two views of one wall, where only the texture pins the slide along it. The
    presets' alignment fits the brightness change and recovers the slide to a millimetre, and the photometric test of
    relocalisation and loop closure accepts the true pose. Comparing raw intensities (the old alignment) drags the
    fit 20-30 cm off, and that test refuses the true pose."""
    src, ref, truth = _wall_pair(gain, offset)
    cfg = SplatSlam(INTR, load_config("fast"))._align_config
    assert cfg.affine_brightness
    fit = align(src, ref, np.eye(4), cfg=cfg)
    assert fit.ok and _errors(fit.ref_from_source, truth)[0] < 1.5
    max_photometric = load_config("fast").tracking.reloc_max_photometric
    assert photometric_error(src, ref, truth, cfg=cfg) < max_photometric
    raw = dataclasses.replace(cfg, affine_brightness=False)
    raw_fit = align(src, ref, np.eye(4), cfg=raw)
    assert not raw_fit.ok or _errors(raw_fit.ref_from_source, truth)[0] > 5.0
    assert photometric_error(src, ref, truth, cfg=raw) > max_photometric


def test_brightness_affine_inverts_a_known_exposure_change_and_ignores_a_bad_fit():
    src, ref, truth = _wall_pair(1.4, -0.05)
    a, b = brightness_affine(src.levels[1], ref.levels[1], truth, AlignConfig())
    assert a == pytest.approx(1 / 1.4, rel=0.03) and b == pytest.approx(0.05 / 1.4, abs=0.01)
    # far past any exposure step (a gain of 4): not trusted, the identity is returned
    dark = dataclasses.replace(src.levels[1], point_gray=0.25 * src.levels[1].point_gray)
    assert brightness_affine(dark, ref.levels[1], truth, AlignConfig()) == (1.0, 0.0)


def test_a_fit_far_from_the_guess_is_refused():
    """A 30 cm / 20 degree move from the guess is not a tracking correction but a wrong basin (or a relocalisation):
    it is reported not ok, so tracking falls back instead of trusting it."""
    a = look_at([0.0, 0.0, 1.2], [0.0, -1.0, 1.2])
    b = look_at([0.3, 0.0, 1.2], [0.7, -1.0, 1.2])
    res = align(_pyramid(b), _pyramid(a), np.eye(4))
    assert not res.ok
    near = align(_pyramid(b), _pyramid(a), invert_pose(a) @ b @ _step(np.array([0.01, 0, 0, 0.02, 0, 0])))
    assert near.ok and _errors(near.ref_from_source, invert_pose(a) @ b)[0] < 1.0


def test_empty_depth_is_not_ok_and_does_not_raise():
    a = trajectory(1)[0]
    rgb, depth = render_frame(a, INTR)
    empty = RgbdPyramid.build(np.zeros_like(depth), gray_from_rgb(rgb), INTR)
    assert not align(empty, _pyramid(a), np.eye(4)).ok
    assert not align(_pyramid(a), empty, np.eye(4)).ok


def test_orthonormalized_repairs_a_drifted_rotation():
    pose = np.eye(4)
    pose[:3, :3] = rotation_from_vector(np.array([0.1, -0.2, 0.3])) * 1.001
    pose[:3, :3] += 1e-4
    fixed = orthonormalized(pose)
    np.testing.assert_allclose(fixed[:3, :3] @ fixed[:3, :3].T, np.eye(3), atol=1e-12)
    assert np.linalg.det(fixed[:3, :3]) == pytest.approx(1.0)


def _run_slam(cfg, n=40, step_m=0.02):
    poses = trajectory(n, step_m=step_m)
    slam = SplatSlam(INTR, cfg)
    stats = []
    for i, pose in enumerate(poses):
        rgb, depth = render_frame(pose, INTR)
        stats.append(slam.process(index=i, stamp_ns=i * 33_000_000, rgb=rgb, depth_m=depth,
                                  world_from_camera=pose if i == 0 else None))
    return slam, np.stack(poses), stats


def test_slam_with_rgbd_alignment_tracks_a_short_log_to_a_millimetre():
    cfg = load_config("fast").replace(mapping={"iterations": 3, "first_frame_iterations": 10})
    slam, truth, stats = _run_slam(cfg)
    assert ate_rmse_cm(np.stack(slam.poses), truth) < 0.1
    assert slam.tracking_fallbacks == 0
    assert all(np.isfinite(s.align_rms_m) for s in stats[1:])
    assert all(not np.isfinite(s.tracking_loss) for s in stats[1:])   # the splat descent never had to run


def test_alignment_failure_falls_back_to_splat_tracking():
    """A frame whose alignment is refused (here: every result is marked not ok) is tracked by the splat-loss
    gradient descent, and counted."""
    import mapper.slam._slam as slam_module

    cfg = load_config("fast").replace(mapping={"iterations": 3, "first_frame_iterations": 10},
                                      tracking={"iterations": 5, "reloc_tries": 1})
    real = slam_module.align

    def refuse(*args, **kw):
        res = real(*args, **kw)
        return dataclasses.replace(res, ok=False, converged=False)

    slam_module.align = refuse
    try:
        slam, truth, stats = _run_slam(cfg, n=4)
    finally:
        slam_module.align = real
    assert slam.tracking_fallbacks == 3 and slam.relocalizations == 0   # relocalising was refused too
    assert all(s.tracking_fallback and np.isfinite(s.tracking_loss) for s in stats[1:])


def test_align_none_is_splatam_tracking_alone():
    cfg = load_config("fast").replace(mapping={"iterations": 3, "first_frame_iterations": 10},
                                      tracking={"align": "none", "iterations": 5})
    slam, truth, stats = _run_slam(cfg, n=4)
    assert all(np.isfinite(s.tracking_loss) and not np.isfinite(s.align_rms_m) for s in stats[1:])
    assert slam.tracking_fallbacks == 0


def test_config_rejects_an_unknown_align_method(tmp_path):
    from schemas import UserInputError

    p = tmp_path / "c.toml"
    p.write_text('[tracking]\nalign = "orb"\n')
    with pytest.raises(UserInputError, match="c.toml: \\[tracking\\] align: expected one of 'rgbd', 'none', got 'orb'"):
        load_config("fast", p)


def test_smooth_depth_keeps_edges_and_holes_and_removes_noise():
    from mapper.slam._align import smooth_depth

    rng = np.random.default_rng(0)
    d = np.full((40, 40), 2.0)
    d[:, 20:] = 3.0                                   # a depth edge
    d[5, 5] = 0.0                                     # a hole
    noisy = np.where(d > 0, d + rng.normal(0, 0.005, d.shape), 0.0)
    out = smooth_depth(noisy, radius_px=1)
    assert out[5, 5] == 0.0
    # the edge stays a step: no pixel is blended across it
    assert np.all(np.abs(out[:, 19] - 2.0) < 0.02) and np.all(np.abs(out[:, 20] - 3.0) < 0.02)
    inner = (slice(8, 32), slice(8, 16))
    assert np.std(out[inner] - 2.0) < 0.6 * np.std(noisy[inner] - 2.0)


def test_alignment_on_noisy_depth_with_smoothing():
    """Kinect-like noise (the simulator's model): smoothing keeps the frame-to-frame error around a millimetre."""
    from mapper.sim._render import kinect_noise

    a, b = trajectory(2, step_m=0.02)
    rgb_a, d_a = render_frame(a, INTR)
    rgb_b, d_b = render_frame(b, INTR)
    rng = np.random.default_rng(1)
    cos = np.ones_like(d_a)
    d_a, d_b = kinect_noise(d_a, cos, rng), kinect_noise(d_b, cos, rng)
    errs = {}
    for r in (0, 1):
        res = align(RgbdPyramid.build(d_b, gray_from_rgb(rgb_b), INTR, smooth_radius_px=r),
                    RgbdPyramid.build(d_a, gray_from_rgb(rgb_a), INTR, smooth_radius_px=r), np.eye(4))
        assert res.ok
        errs[r] = _errors(res.ref_from_source, invert_pose(a) @ b)[0]
    assert errs[1] < 1.5 and errs[1] < errs[0], errs


def test_pyramid_strides_cap_the_finest_level_and_still_align_at_higher_resolution():
    from mapper.slam._align import pyramid_strides

    assert pyramid_strides(160, 120) == (4, 2, 1)
    assert pyramid_strides(640, 480) == (16, 8, 4)
    assert pyramid_strides(80, 60) == (4, 2, 1)
    intr = default_intrinsics(320, 240)
    strides = pyramid_strides(320, 240)
    assert strides == (8, 4, 2)
    a, b = trajectory(2, step_m=0.03)
    res = align(_pyramid_at(b, intr, strides), _pyramid_at(a, intr, strides), np.eye(4),
                cfg=AlignConfig(levels=strides))
    mm, deg = _errors(res.ref_from_source, invert_pose(a) @ b)
    assert res.ok and mm < 0.5 and deg < 0.05, (mm, deg)


def _pyramid_at(pose, intr, strides):
    rgb, depth = render_frame(pose, intr)
    return RgbdPyramid.build(depth, gray_from_rgb(rgb), intr, strides)


def test_a_large_keyframe_correction_must_match_the_keyframes_texture():
    """A re-alignment to a keyframe that moves the pose more than 5 cm (a revisit taking back a lap's drift) is kept
    only if it matches the keyframe's texture better than the uncorrected pose: the right correction passes, one
    slid 6 cm along the wall the wrong way does not."""
    eye = np.array([0.0, 0.0, 1.2])
    a = look_at(eye, eye + np.array([0.0, -1.0, 0.0]))
    b = a.copy()
    b[:3, 3] += np.array([0.02, 0.0, 0.01])
    slam = SplatSlam(INTR, load_config("fast").replace(mapping={"first_frame_iterations": 1}))
    rgb, depth = render_frame(a, INTR)
    slam.process(index=0, stamp_ns=0, rgb=rgb, depth_m=depth, world_from_camera=a)
    frame = _pyramid(b)
    drifted = b.copy()
    drifted[:3, 3] += np.array([0.06, 0.0, 0.0])
    assert slam._texture_confirms(frame, 0, a, invert_pose(a) @ b, drifted)
    assert not slam._texture_confirms(frame, 0, a, invert_pose(a) @ drifted, b)
    slam.close()


def _whiteboard_view(intr, roll_rad: float, period_m: float) -> RgbdPyramid:
    """A fronto-parallel wall 1.5 m away with writing on it: thin horizontal strokes every period_m (2-3 px at
    160x120), point-sampled per pixel as the simulator renders; the camera rolled about its optical axis, the one
    rotation point-to-plane cannot see on a plane facing it."""
    h, w, z = intr.height, intr.width, 1.5
    v, u = np.mgrid[0:h, 0:w].astype(np.float64)
    rays = np.stack([(u - intr.cx) / intr.fx, (v - intr.cy) / intr.fy, np.ones_like(u)], -1)
    rays = rays @ rotation_from_vector(np.array([0.0, 0.0, roll_rad])).T
    x, y = (rays[..., 0] / rays[..., 2]) * z, (rays[..., 1] / rays[..., 2]) * z
    strokes = (np.mod(y, period_m) < 0.3 * period_m) & (np.sin(23 * x) > -0.3)
    return RgbdPyramid.build(np.full((h, w), z), 0.8 - 0.5 * strokes + 0.05 * np.sin(2 * x + 1) * np.cos(3 * y), intr)


def test_writing_finer_than_the_coarse_stride_does_not_roll_the_fit(monkeypatch):
    """The coarse levels low-pass gray before taking every s-th pixel: sampled raw, the strokes alias into a moire
    that moves unlike the view and the fit follows it (the open office's whiteboard glance tilted the whole map by
    1-3 degrees). Measured: 0.05-0.53 deg off with the low-pass, 0.56-3.9 deg without."""
    import mapper.slam._align as align_mod

    cfg = SplatSlam(INTR, load_config("accurate"))._align_config
    errors = {}
    for name, sample in (("low-pass", align_mod.sampled_gray),
                         ("raw", lambda g, s: np.ascontiguousarray(np.asarray(g, np.float64)[::s, ::s]))):
        monkeypatch.setattr(align_mod, "sampled_gray", sample)
        errors[name] = []
        for period_m in (0.012, 0.018):
            for roll in (0.01, 0.02):
                fit = align(_whiteboard_view(INTR, roll, period_m), _whiteboard_view(INTR, 0.0, period_m), np.eye(4),
                            cfg=cfg)
                assert fit.ok
                errors[name].append(_errors(fit.ref_from_source, _step(np.array([0, 0, roll, 0, 0, 0])))[1])
    assert np.mean(errors["low-pass"]) < 0.3 and max(errors["low-pass"]) < 0.7, errors
    assert np.mean(errors["raw"]) > 1.0, errors      # the old sampling (guards the scene: it must alias)


def test_sampled_gray_is_scipys_gaussian_low_pass_then_every_s_th_pixel():
    from mapper.slam._align import sampled_gray, sampled_gray_reference

    rng = np.random.default_rng(3)
    for shape in ((120, 160), (61, 83)):
        g = rng.random(shape)
        for s in (1, 2, 4, 8):
            a, b = sampled_gray(g, s), sampled_gray_reference(g, s)
            assert a.shape == b.shape == (-(-shape[0] // s), -(-shape[1] // s))
            np.testing.assert_allclose(a, b, atol=1e-12)
    flat = np.full((40, 40), 0.3)
    np.testing.assert_allclose(sampled_gray(flat, 4), 0.3)     # a low-pass keeps a flat image (edges replicated)
