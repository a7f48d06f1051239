"""Native dense RGB-D alignment kernels (native/align.cpp) against their numpy reference twins (mapper/slam/_align.py):
smoothing, pyramid levels, normal equations to float64 round-off, whole alignments to 1e-6 m / 1e-6 rad, the
GOSLAM_ALIGN switch and the numpy fallback without the extension."""
from __future__ import annotations

import dataclasses

import numpy as np
import pytest

from mapper.slam import _align
from mapper.slam._align import (AlignBackendError, AlignConfig, RgbdPyramid, align, align_backend, align_reference,
                                brightness_affine, brightness_affine_reference, build_level, build_level_reference, gray_from_rgb, normal_equations,
                                normal_equations_reference, photometric_error, pyramid_strides, rotation_from_vector,
                                smooth_depth, smooth_depth_reference)
from mapper.sim._render import kinect_noise
from mapper.testing.slam_scene import default_intrinsics, render_frame, trajectory
from mapstore import invert_pose

if not _align.native_align_available():
    pytest.skip("mapper.slam._align_native_ext not built (python setup.py build_ext --inplace)",
                allow_module_level=True)

INTR = default_intrinsics(160, 120)


def _frames(n=2, step_m=0.02, noisy=False, seed=1):
    poses = trajectory(n, step_m=step_m)
    rng = np.random.default_rng(seed)
    out = []
    for p in poses:
        rgb, depth = render_frame(p, INTR)
        if noisy:   # Kinect-like noise and holes, plus a rectangular dropout
            depth = kinect_noise(depth, np.ones_like(depth), rng)
            depth[40:55, 100:130] = 0.0
        out.append((rgb, depth.astype(np.float64)))
    return poses, out


def _pyr(frame, backend, smooth=1, strides=(4, 2, 1)):
    rgb, depth = frame
    return RgbdPyramid.build(depth, gray_from_rgb(rgb), INTR, strides, smooth_radius_px=smooth, backend=backend)


def _step(xi):
    t = np.eye(4)
    t[:3, :3] = rotation_from_vector(np.asarray(xi[:3], float))
    t[:3, 3] = xi[3:]
    return t


@pytest.mark.parametrize("radius", [1, 2])
def test_smooth_depth_native_matches_the_reference_with_holes_and_edges(radius):
    _, frames = _frames(1, noisy=True)
    d = frames[0][1]
    assert (d == 0).sum() > 400          # the holes are there
    ref = smooth_depth_reference(d, radius_px=radius)
    nat = smooth_depth(d, radius_px=radius, backend="native")
    np.testing.assert_array_equal(nat == 0, ref == 0)
    np.testing.assert_allclose(nat, ref, rtol=0, atol=1e-12)
    assert np.abs(nat - d).max() > 1e-3  # it did smooth


def test_pyramid_levels_native_match_the_reference():
    _, frames = _frames(1, noisy=True)
    nat, ref = _pyr(frames[0], "native"), _pyr(frames[0], "numpy")
    for s in (4, 2, 1):
        a, b = nat.levels[s], ref.levels[s]
        assert a.normal_ok.dtype == bool
        np.testing.assert_array_equal(a.normal_ok, b.normal_ok)
        assert 0.3 < a.normal_ok.mean() < 0.99          # holes and jumps removed some, not all
        for name in ("depth", "vertices", "normals", "points", "point_gray", "gray_grads"):
            x, y = getattr(a, name), getattr(b, name)
            assert x.shape == y.shape, name
            np.testing.assert_allclose(x, y, rtol=0, atol=1e-12, err_msg=name)


def test_build_level_on_a_strided_view_equals_a_copy():
    _, frames = _frames(1)
    rgb, d = frames[0]
    g = gray_from_rgb(rgb)
    view = build_level(np.ascontiguousarray(d[::2, ::2]), np.ascontiguousarray(g[::2, ::2]), 2, 50.0, 50.0, 40.0,
                       30.0)
    twin = build_level_reference(d[::2, ::2].copy(), g[::2, ::2].copy(), 2, 50.0, 50.0, 40.0, 30.0)
    np.testing.assert_allclose(view.normals, twin.normals, atol=1e-12)


@pytest.mark.parametrize("noisy", [False, True])
@pytest.mark.parametrize("color_weight", [0.0, 0.01, 1.0])
def test_normal_equations_native_match_the_reference(noisy, color_weight):
    """Residuals (in the same order), A = J^T W J and g = J^T W r on fixed inputs, at every level, off the truth."""
    poses, frames = _frames(2, noisy=noisy)
    src, ref = _pyr(frames[1], "numpy"), _pyr(frames[0], "numpy")
    pose = _step([0.004, -0.006, 0.003, 0.01, -0.008, 0.005]) @ invert_pose(poses[0]) @ poses[1]
    cfg = AlignConfig(color_weight=color_weight)
    for s in (4, 2, 1):
        a = normal_equations(src.levels[s], ref.levels[s], pose, cfg, want_residuals=True, backend="native")
        b = normal_equations_reference(src.levels[s], ref.levels[s], pose, cfg)
        assert a.geo_count == b.geo_count > 50 and a.color_count == b.color_count and a.inliers == b.inliers
        assert (b.color_count > 50) == (color_weight > 0)
        np.testing.assert_allclose(a.r_geo, b.r_geo, rtol=0, atol=1e-13)
        np.testing.assert_allclose(a.r_col, b.r_col, rtol=0, atol=1e-13)
        scale = np.abs(b.jtj).max()
        np.testing.assert_allclose(a.jtj, b.jtj, rtol=0, atol=1e-11 * scale)
        np.testing.assert_allclose(a.jtr, b.jtr, rtol=0, atol=1e-11 * max(np.abs(b.jtr).max(), 1e-300) + 1e-15)
        assert a.inlier_sq_sum_m2 == pytest.approx(b.inlier_sq_sum_m2, rel=1e-10, abs=1e-18)
        # the system is not degenerate: the test compares something real
        assert np.linalg.matrix_rank(b.jtj) == 6 or color_weight == 0.0
    # and without residuals asked for, the same sums
    c = normal_equations(src.levels[1], ref.levels[1], pose, cfg, backend="native")
    assert c.r_geo is None and np.array_equal(c.jtj, a.jtj) and np.array_equal(c.jtr, a.jtr)


@pytest.mark.parametrize("noisy,step_m", [(False, 0.02), (True, 0.02), (True, 0.04)])
def test_whole_alignment_native_matches_the_numpy_reference(noisy, step_m):
    """Same pose within 1e-6 m / 1e-6 rad after the full coarse-to-fine alignment, same verdict and iterations."""
    poses, frames = _frames(2, step_m=step_m, noisy=noisy)
    truth = invert_pose(poses[0]) @ poses[1]
    guess = _step([0.01, 0.0, -0.01, 0.01, 0.005, 0.0])
    nat = align(_pyr(frames[1], "native"), _pyr(frames[0], "native"), guess, backend="native")
    ref = align_reference(_pyr(frames[1], "numpy"), _pyr(frames[0], "numpy"), guess)
    assert nat.ok and ref.ok and nat.iterations == ref.iterations
    d = invert_pose(ref.ref_from_source) @ nat.ref_from_source
    assert np.linalg.norm(d[:3, 3]) < 1e-6
    assert np.arccos(np.clip((np.trace(d[:3, :3]) - 1) / 2, -1, 1)) < 1e-6
    assert nat.inlier_fraction == ref.inlier_fraction
    assert nat.rms_depth_m == pytest.approx(ref.rms_depth_m, rel=1e-9)
    # and it is a real alignment: close to the truth
    e = invert_pose(truth) @ nat.ref_from_source
    assert np.linalg.norm(e[:3, 3]) < 0.002   # smoothing biases even clean depth by ~0.5 mm here


def test_alignment_at_320x240_native_matches_the_reference():
    intr = default_intrinsics(320, 240)
    strides = pyramid_strides(320, 240)
    a, b = trajectory(2, step_m=0.03)
    pyr = {}
    for backend in ("native", "numpy"):
        pyr[backend] = [RgbdPyramid.build(d, gray_from_rgb(rgb), intr, strides, smooth_radius_px=1, backend=backend)
                        for rgb, d in (render_frame(a, intr), render_frame(b, intr))]
    cfg = AlignConfig(levels=strides)
    nat = align(pyr["native"][1], pyr["native"][0], np.eye(4), cfg=cfg, backend="native")
    ref = align_reference(pyr["numpy"][1], pyr["numpy"][0], np.eye(4), cfg=cfg)
    assert nat.ok and np.abs(nat.ref_from_source - ref.ref_from_source).max() < 1e-6


def test_photometric_error_native_matches_the_reference():
    poses, frames = _frames(2, noisy=True)
    src, ref = _pyr(frames[1], "numpy"), _pyr(frames[0], "numpy")
    for pose in (invert_pose(poses[0]) @ poses[1], _step([0, 0, 0, 0.05, 0, 0]) @ invert_pose(poses[0]) @ poses[1]):
        for cw in (0.0, 0.01):
            cfg = AlignConfig(color_weight=cw)
            assert photometric_error(src, ref, pose, cfg=cfg, backend="native") == pytest.approx(
                photometric_error(src, ref, pose, cfg=cfg, backend="numpy"), abs=1e-14)
    # the right pose matches the texture better than one slid 5 cm
    right = photometric_error(src, ref, invert_pose(poses[0]) @ poses[1])
    assert right < photometric_error(src, ref, _step([0, 0, 0, 0.05, 0, 0]) @ invert_pose(poses[0]) @ poses[1])


def test_goslam_align_env_var_picks_and_refuses(monkeypatch):
    monkeypatch.delenv("GOSLAM_ALIGN", raising=False)
    assert align_backend() == "native"
    monkeypatch.setenv("GOSLAM_ALIGN", "numpy")
    assert align_backend() == "numpy"
    monkeypatch.setenv("GOSLAM_ALIGN", "cuda")
    with pytest.raises(AlignBackendError, match="GOSLAM_ALIGN='cuda': expected one of native, numpy"):
        align_backend()


def test_without_the_extension_numpy_runs_and_forcing_native_names_the_module(monkeypatch):
    monkeypatch.setattr(_align, "_ext", None)
    monkeypatch.setattr(_align, "_NATIVE_IMPORT_ERROR", "ImportError: no module")
    monkeypatch.delenv("GOSLAM_ALIGN", raising=False)
    assert align_backend() == "numpy" and not _align.native_align_available()
    poses, frames = _frames(2)
    res = align(_pyr(frames[1], None), _pyr(frames[0], None), np.eye(4))
    assert res.ok
    monkeypatch.setenv("GOSLAM_ALIGN", "native")
    with pytest.raises(AlignBackendError, match="_align_native_ext does not import .*GOSLAM_ALIGN=numpy"):
        align_backend()


def test_empty_frames_are_refused_by_both_backends():
    _, frames = _frames(1)
    rgb, d = frames[0]
    for backend in ("native", "numpy"):
        empty = RgbdPyramid.build(np.zeros_like(d), gray_from_rgb(rgb), INTR, backend=backend)
        full = RgbdPyramid.build(d, gray_from_rgb(rgb), INTR, backend=backend)
        assert not align(empty, full, np.eye(4), backend=backend).ok
        assert not align(full, empty, np.eye(4), backend=backend).ok
        assert photometric_error(full, empty, np.eye(4), backend=backend) == float("inf")


def test_cfg_replace_keeps_levels():   # the keyframe re-alignment drops the coarsest level
    cfg = AlignConfig()
    c2 = dataclasses.replace(cfg, levels=cfg.levels[1:], iterations=cfg.iterations[1:])
    poses, frames = _frames(2)
    nat = align(_pyr(frames[1], "native"), _pyr(frames[0], "native"), invert_pose(poses[0]) @ poses[1], cfg=c2,
                backend="native")
    ref = align_reference(_pyr(frames[1], "numpy"), _pyr(frames[0], "numpy"), invert_pose(poses[0]) @ poses[1],
                          cfg=c2)
    assert np.abs(nat.ref_from_source - ref.ref_from_source).max() < 1e-9


def test_affine_brightness_alignment_native_matches_the_reference():
    """With the brightness fit on (native and numpy twins, `test_brightness_fit_native_matches_the_reference`),
    the two backends still give the same pose and photometric error on a pair whose exposure differs."""
    intr = default_intrinsics(160, 120)
    a, b = trajectory(2, step_m=0.03)
    cfg = AlignConfig(affine_brightness=True)
    out = {}
    for backend in ("native", "numpy"):
        (rgb_a, d_a), (rgb_b, d_b) = render_frame(a, intr), render_frame(b, intr)
        ref = RgbdPyramid.build(d_a, gray_from_rgb(rgb_a), intr, backend=backend)
        src = RgbdPyramid.build(d_b, np.clip(1.3 * gray_from_rgb(rgb_b) + 0.02, 0, 1), intr, backend=backend)
        res = align(src, ref, np.eye(4), cfg=cfg, backend=backend)
        out[backend] = (res, photometric_error(src, ref, res.ref_from_source, cfg=cfg, backend=backend))
    (nat, nat_err), (num, num_err) = out["native"], out["numpy"]
    assert nat.ok and num.ok
    assert np.abs(nat.ref_from_source - num.ref_from_source).max() < 1e-6
    assert nat_err == pytest.approx(num_err, abs=1e-9)
    e = invert_pose(invert_pose(a) @ b) @ nat.ref_from_source
    assert np.linalg.norm(e[:3, 3]) < 0.001


@pytest.mark.parametrize("noisy", [False, True])
def test_brightness_fit_native_matches_the_reference(noisy):
    """The affine brightness fit (pairs by nearest-pixel projection, Huber IRLS) on fixed inputs at every level and
    at poses on and off the truth: the same (a, b) to round-off, the fit is a real one (it undoes the exposure
    change), and the refusals (too few pairs, a gain out of range, one intensity only) agree."""
    poses, frames = _frames(2, noisy=noisy)
    (rgb1, d1), (rgb0, d0) = frames[1], frames[0]
    src = RgbdPyramid.build(d1, np.clip(1.25 * gray_from_rgb(rgb1) - 0.03, 0, 1), INTR, (4, 2, 1), smooth_radius_px=1,
                            backend="numpy")
    ref = _pyr(frames[0], "numpy")
    truth = invert_pose(poses[0]) @ poses[1]
    cfg = AlignConfig()
    for pose in (truth, _step([0.01, -0.01, 0.005, 0.02, 0.01, -0.01]) @ truth):
        for s in (4, 2, 1):
            nat = brightness_affine(src.levels[s], ref.levels[s], pose, cfg, backend="native")
            num = brightness_affine_reference(src.levels[s], ref.levels[s], pose, cfg)
            assert nat != (1.0, 0.0)
            np.testing.assert_allclose(nat, num, rtol=0, atol=1e-12)
    a, b = brightness_affine(src.levels[1], ref.levels[1], truth, cfg, backend="native")
    assert a == pytest.approx(1 / 1.25, rel=0.03) and b == pytest.approx(0.03 / 1.25, abs=0.01)
    # refusals: a gain of 5 is out of range; a flat gray has no separable gain; a pose looking away has no pairs
    dark = dataclasses.replace(src.levels[1], point_gray=0.2 * src.levels[1].point_gray)
    flat = dataclasses.replace(src.levels[1], point_gray=np.full_like(src.levels[1].point_gray, 0.5))
    away = _step([0.0, np.pi, 0.0, 0.0, 0.0, 0.0]) @ truth
    for level, pose in ((dark, truth), (flat, truth), (src.levels[1], away)):
        assert brightness_affine(level, ref.levels[1], pose, cfg, backend="native") == (1.0, 0.0)
        assert brightness_affine_reference(level, ref.levels[1], pose, cfg) == (1.0, 0.0)
