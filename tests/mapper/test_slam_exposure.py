"""Per-keyframe exposure in the map (issue 17, `mapping.lr_exposure`): a keyframe seen under another gain / bias gets
that gain / bias as its exposure while the Gaussians keep the gauge keyframe's colours; the gauge stays identity;
the per-keyframe PSNR under the fitted exposure beats the raw one on an exposure-drifted log."""
from __future__ import annotations

import numpy as np
import pytest
import torch

from mapper.slam._config import load_config
from mapper.slam._mapping import View, fit_exposure, frame_tensors, identity_exposure, optimise_map
from mapper.slam._slam import SplatSlam
from mapper.testing.slam_scene import default_intrinsics, render_frame, trajectory
from mapstore import invert_pose

pytestmark = pytest.mark.usefixtures("one_torch_thread")

GAIN = np.array([0.75, 0.85, 0.95])
BIAS = np.array([0.04, 0.02, 0.0])      # gain + bias < 1: no channel clips, the change is exactly affine


def _relit(rgb: np.ndarray) -> np.ndarray:
    return np.round((rgb / 255.0 * GAIN + BIAS) * 255.0).clip(0, 255).astype(np.uint8)


def _cfg(lr_exposure: float):
    return load_config("fast").replace(
        mapping={"iterations": 20, "first_frame_iterations": 30, "every_n_frames": 2, "lr_exposure": lr_exposure},
        keyframes={"every_n_frames": 2, "cache_in_memory": 8})


def _slam(lr_exposure: float, *, frames: int = 9, relit_from: int = 4):
    """SLAM on the log's poses over a short arc whose frames from `relit_from` on are under GAIN / BIAS."""
    intr = default_intrinsics(48, 36)
    slam = SplatSlam(intr, _cfg(lr_exposure), use_log_poses=True, backend="torch")
    for i, pose in enumerate(trajectory(frames, step_m=0.01)):
        rgb, depth = render_frame(pose, intr)
        slam.process(index=i, stamp_ns=i * 33_000_000, rgb=_relit(rgb) if i >= relit_from else rgb, depth_m=depth,
                     world_from_camera=pose)
    slam.finish_mapping()
    return slam


def test_starting_fit_recovers_a_per_channel_gain_unbiased_by_blur_and_refuses_an_uncovered_view():
    g = torch.Generator().manual_seed(0)
    observed = torch.rand(20, 30, 3, generator=g) * 0.8
    # the render as the map gives it: a blurred copy of the frame under the gauge's exposure
    unexposed = observed / torch.tensor(GAIN, dtype=torch.float32)
    rendered = torch.nn.functional.avg_pool2d(unexposed.permute(2, 0, 1)[None], 3, stride=1, padding=1,
                                              count_include_pad=False)[0].permute(1, 2, 0)
    covered = torch.ones(20, 30, dtype=torch.bool)
    prior = identity_exposure()
    e = fit_exposure(rendered, observed, covered, prior=prior)
    np.testing.assert_allclose(e[0].numpy(), GAIN, rtol=0.01)
    assert torch.equal(e[1], torch.zeros(3))
    # a least-squares slope on the same pair is biased low by the blur: what the ratio of means avoids
    r, o = rendered[..., 0].flatten(), observed[..., 0].flatten()
    slope = float(((r - r.mean()) * (o - o.mean())).sum() / ((r - r.mean()) ** 2).sum())
    assert slope < 0.97 * GAIN[0]                   # measured 0.72 against 0.75
    covered[:] = False
    covered[0, :5] = True                           # under 10% of the view: the prior, not a fit
    assert torch.equal(fit_exposure(rendered, observed, covered, prior=prior), prior)


def test_round_fits_the_relit_view_exposure_and_keeps_the_gaussian_colours_gauge_held():
    intr = default_intrinsics(48, 36)
    pose = trajectory(1)[0]
    rgb, depth = render_frame(pose, intr)
    t_rgb, t_depth = frame_tensors(rgb, depth, device="cpu")
    t_relit, _ = frame_tensors(_relit(rgb), depth, device="cpu")
    cam = torch.tensor(invert_pose(pose), dtype=torch.float32)

    def fitted(lr_exposure):
        from mapper.slam._gaussians import GaussianMap, seed_gaussians

        gmap = GaussianMap(backend="torch")
        gmap.add(*seed_gaussians(t_rgb, t_depth, torch.tensor(pose, dtype=torch.float32), intr,
                                 torch.ones_like(t_depth, dtype=torch.bool), subsample_px=1, scale_factor=1.0,
                                 opacity_logit=3.0, max_depth_m=10.0))
        cfg = _cfg(lr_exposure).mapping
        # the gauge view (exposure None) and the relit copy at the same pose, its exposure from identity: Adam
        # alone has to find it
        views = [View(t_rgb, t_depth, cam), View(t_relit, t_depth, cam, identity_exposure(), 1)]
        _, exposures = optimise_map(gmap, views, intr, cfg, iterations=300)
        with torch.no_grad():       # how far the map's own colours (no exposure) are from the unchanged view
            return exposures, (gmap.render(cam, intr).color - t_rgb).abs().mean().item()

    exposures, drift = fitted(0.01)
    assert exposures[0] is None                     # the gauge: held at identity, never a parameter
    np.testing.assert_allclose(exposures[1][0].numpy(), GAIN, atol=0.03)
    np.testing.assert_allclose(exposures[1][1].numpy(), BIAS, atol=0.03)
    # without the exposure the colours go half way to the relit copy; with it they stay the gauge view's
    exposures_off, drift_off = fitted(0.0)
    assert torch.equal(exposures_off[1], identity_exposure())
    assert drift < 0.01 < 0.02 < drift_off      # measured 0.006 / 0.029


def test_slam_keyframes_after_the_change_get_its_exposure_the_gauge_none_and_colours_stay():
    on, off = _slam(0.0025), _slam(0.0)
    try:
        assert on.keyframe_exposure(0) is None
        assert off.keyframe_exposure(1) is None and not off._exposures
        e1 = on.keyframe_exposure(1)                # frame 2: before the change
        np.testing.assert_allclose(e1[0].numpy(), 1.0, atol=0.03)
        np.testing.assert_allclose(e1[1].numpy(), 0.0, atol=0.03)
        for slot in (2, 3, 4):                      # frames 4, 6, 8: relit
            # gain and bias trade off over the colours a frame has (the starting fit is a pure gain): what must
            # hold is that the exposure maps the scene's own colours onto the relit ones
            e = on.keyframe_exposure(slot).numpy()
            kf = on.keyframes.get(slot)
            truth = render_frame(kf.world_from_camera, on.intrinsics)[0].astype(np.float32) / 255.0
            assert np.abs(truth * e[0] + e[1] - (truth * GAIN + BIAS)).mean() < 0.01
            assert np.abs(truth - (truth * GAIN + BIAS)).mean() > 0.05      # what identity would leave
        # the map rendered from the last keyframe's pose without any exposure is the unchanged scene's colours
        kf = on.keyframes.get(4)
        truth = render_frame(kf.world_from_camera, on.intrinsics)[0].astype(np.float32) / 255.0
        err_on = np.abs(on.render_keyframe(kf).color.numpy() - truth).mean()
        err_off = np.abs(off.render_keyframe(off.keyframes.get(4)).color.numpy() - truth).mean()
        assert err_on < 0.5 * err_off
    finally:
        on.close()
        off.close()


def test_keyframe_quality_psnr_under_the_exposure_beats_the_raw_one_on_a_drifted_pair():
    from mapper._build import keyframe_quality

    slam = _slam(0.0025)
    try:
        rows = keyframe_quality(slam, list(range(len(slam.keyframes))))
        for r in rows[2:]:                          # the relit keyframes
            assert r.psnr_db > r.psnr_raw_db + 3.0
        assert rows[0].psnr_db == rows[0].psnr_raw_db   # the gauge: no exposure, one figure
    finally:
        slam.close()


def _tiny_map(path, rows):
    """A one-keyframe map: one big grey (0.5) Gaussian filling the view 1 m ahead, and keyframe quality `rows`."""
    import mapstore

    intr = default_intrinsics(8, 6)
    with mapstore.MapWriter.create(path, intrinsics=intr) as w:
        w.add_keyframe(frame_index=0, stamp_ns=0, world_from_camera=np.eye(4), rgb=np.zeros((6, 8, 3), np.uint8),
                       depth_m=np.ones((6, 8), np.float32))
        w.set_splats(mapstore.Splats(means=np.array([[0, 0, 1]], np.float32), log_scales=np.zeros((1, 1), np.float32),
                                     rotations=np.array([[1, 0, 0, 0]], np.float32),
                                     colors=np.full((1, 3), 0.5, np.float32), opacities=np.array([0.999], np.float32),
                                     object_ids=np.zeros(1, np.int32)))
        w.set_keyframe_quality(rows)


def test_the_map_stores_the_exposure_and_render_keyframe_applies_it(tmp_path):
    import mapstore
    from mapstore._render import render_keyframe

    row = mapstore.KeyframeQuality(0, 30.0, 1.0, 40.0, 0.0, False, psnr_raw_db=21.5,
                                   exposure_gain=(0.5, 1.0, 1.5), exposure_bias=(0.1, 0.0, -0.1))
    _tiny_map(tmp_path / "m", [row])
    m = mapstore.open_map(tmp_path / "m")
    assert m.keyframe_quality == [row] and mapstore.verify(tmp_path / "m").ok
    assert m.keyframe_quality[0].to_dict()["exposure_gain"] == [0.5, 1.0, 1.5]
    img = np.asarray(render_keyframe(m, 0, min_width_px=8))          # stored | render, 8 px each
    np.testing.assert_allclose(img[3, 12], np.round(255 * np.array([0.35, 0.5, 0.65])), atol=3)
    _tiny_map(tmp_path / "raw", [mapstore.KeyframeQuality(0, 30.0, 1.0, 40.0, 0.0, False)])
    raw = np.asarray(render_keyframe(mapstore.open_map(tmp_path / "raw"), 0, min_width_px=8))
    np.testing.assert_allclose(raw[3, 12], [128, 128, 128], atol=3)
    with pytest.raises(mapstore.MapInputError, match="exposure"):
        _tiny_map(tmp_path / "bad", [mapstore.KeyframeQuality(0, 30.0, 1.0, 40.0, 0.0, False,
                                                              exposure_gain=(1.0, 1.0, 1.0))])


def _rehash(path):
    """The manifest's record of map.sqlite (size, sha256) and its own checksum brought up to date after an edit."""
    import json

    from mapstore import _manifest as mf

    manifest = json.loads((path / "manifest.json").read_text())
    entry = manifest["files"]["map.sqlite"]
    entry["size"] = (path / "map.sqlite").stat().st_size
    entry["sha256"] = mf.sha256_file(path / "map.sqlite")
    manifest[mf.CHECKSUM_KEY] = mf.manifest_checksum(manifest)
    (path / "manifest.json").write_text(json.dumps(manifest))


def test_a_keyframe_quality_table_written_before_the_exposure_columns_reads_and_verifies(tmp_path):
    import sqlite3

    import mapstore

    _tiny_map(tmp_path / "old", [mapstore.KeyframeQuality(0, 30.0, 1.0, 40.0, 0.0, False, psnr_raw_db=25.0,
                                                          exposure_gain=(1.0, 1.0, 1.0),
                                                          exposure_bias=(0.0, 0.0, 0.0))])
    conn = sqlite3.connect(tmp_path / "old" / "map.sqlite")   # back to the layout before: the first six columns
    conn.executescript(
        "CREATE TABLE kq (keyframe_id INTEGER PRIMARY KEY, psnr_db REAL NOT NULL, depth_l1_cm REAL, "
        "render_std REAL NOT NULL, max_coverage REAL NOT NULL, degenerate INTEGER NOT NULL);"
        "INSERT INTO kq SELECT keyframe_id, psnr_db, depth_l1_cm, render_std, max_coverage, degenerate "
        "FROM keyframe_quality; DROP TABLE keyframe_quality; ALTER TABLE kq RENAME TO keyframe_quality;")
    conn.close()
    _rehash(tmp_path / "old")
    assert mapstore.verify(tmp_path / "old").ok
    (q,) = mapstore.open_map(tmp_path / "old").keyframe_quality
    assert q.psnr_db == 30.0 and np.isnan(q.psnr_raw_db) and q.exposure_gain is None and q.exposure_bias is None
    assert q.to_dict()["psnr_raw_db"] is None
