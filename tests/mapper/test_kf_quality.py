"""Per-keyframe map quality (issue 17): the footprint measure, the degenerate-view detector, the stored table and
`mapstore inspect`, and the mapping rules that keep views from going degenerate."""
from __future__ import annotations

import json

import numpy as np
import pytest
import torch

import mapstore
from mapper.slam import DEGENERATE_COVERAGE, view_quality
from mapper.slam._gaussians import GaussianMap, footprint_fractions, seed_gaussians
from mapper.slam._mapping import frame_tensors
from mapper.testing.slam_scene import default_intrinsics, render_frame, trajectory
from mapstore import invert_pose


pytestmark = pytest.mark.usefixtures("one_torch_thread")


def _seeded_map(intr, pose):
    rgb, depth = render_frame(pose, intr)
    t_rgb, t_depth = frame_tensors(rgb, depth, device="cpu")
    gmap = GaussianMap(backend="torch")
    gmap.add(*seed_gaussians(t_rgb, t_depth, torch.tensor(pose, dtype=torch.float32), intr,
                             torch.ones_like(t_depth, dtype=torch.bool), subsample_px=1, scale_factor=1.0,
                             opacity_logit=3.0, max_depth_m=10.0))
    return gmap, rgb, depth


def _plant(gmap, pose, *, depth_m, radius_m, opacity_logit=4.0):
    """One grey Gaussian on the optical axis, depth_m in front of the camera."""
    centre = (pose[:3, :3] @ np.array([0.0, 0.0, depth_m]) + pose[:3, 3]).astype(np.float32)
    gmap.add(torch.tensor(centre)[None], torch.full((1, 3), 0.8), torch.tensor([[np.log(radius_m)]]),
             torch.tensor([opacity_logit]))


def _quality(gmap, rgb, depth, pose, intr):
    cam = torch.tensor(invert_pose(pose), dtype=torch.float32)
    r = gmap.render(cam, intr)
    _, fr = gmap.footprints(cam, intr)
    return view_quality(r.color, r.depth, rgb.astype(np.float32) / 255, depth,
                        max_coverage=float(fr.max()) if fr.numel() else 0.0)


@pytest.mark.parametrize("depth_m,radius_m,opacity", [(0.5, 0.05, 0.9), (1.0, 0.3, 0.7), (0.3, 0.02, 0.99)])
def test_footprint_matches_the_rasterizers_alpha_of_a_lone_gaussian(depth_m, radius_m, opacity):
    intr = default_intrinsics(64, 48)
    pose = trajectory(1)[0]
    centre = pose[:3, :3] @ np.array([0.07, -0.04, depth_m]) + pose[:3, 3]
    means = torch.tensor(centre, dtype=torch.float32)[None]
    log_s = torch.tensor([[np.log(radius_m)]], dtype=torch.float32)
    op = torch.tensor([opacity], dtype=torch.float32)
    cam = torch.tensor(invert_pose(pose), dtype=torch.float32)
    from mapper.slam import rasterize

    r = rasterize(means, torch.ones(1, 3), op, log_s, cam, intr, backend="torch")
    want = float((r.silhouette >= 0.5).float().mean())        # one Gaussian: silhouette = its alpha
    idx, fr = footprint_fractions(means, log_s, op, cam, intr, min_fraction=0.0)
    assert want > 0.01
    assert idx.tolist() == [0] and abs(float(fr[0]) - want) <= 2 / (64 * 48), (float(fr[0]), want)


def test_detector_fires_on_a_planted_view_filling_gaussian_and_not_on_a_normal_map():
    intr = default_intrinsics(48, 36)
    pose = trajectory(1)[0]
    gmap, rgb, depth = _seeded_map(intr, pose)
    normal = _quality(gmap, rgb, depth, pose, intr)
    assert not normal.degenerate, normal
    assert normal.max_coverage < 0.05 and normal.render_std > 10
    _plant(gmap, pose, depth_m=0.3, radius_m=0.12)
    bad = _quality(gmap, rgb, depth, pose, intr)
    assert bad.degenerate and bad.max_coverage > DEGENERATE_COVERAGE, bad
    assert bad.psnr_db < normal.psnr_db - 3


def test_detector_fires_on_a_flat_render():
    intr = default_intrinsics(48, 36)
    flat = torch.full((36, 48, 3), 0.7)
    rgb = render_frame(trajectory(1)[0], intr)[0].astype(np.float32) / 255
    q = view_quality(flat, torch.ones(36, 48), rgb, np.ones((36, 48), np.float32), max_coverage=0.0)
    assert q.degenerate and q.render_std < 1          # the keyframe has texture, the render none
    wall = view_quality(flat, torch.ones(36, 48), flat.numpy(), np.ones((36, 48), np.float32), max_coverage=0.0)
    assert not wall.degenerate and wall.psnr_db == float("inf")   # a blank wall rightly renders blank


# -- storage and inspect ----------------------------------------------------------------------------------------

from .test_build import QUICK  # noqa: E402  (the same quick build settings)


@pytest.fixture(scope="module")
def built(tmp_path_factory):
    import mapper.ingest as ingest
    from mapper.cli import main

    d = tmp_path_factory.mktemp("kfq")
    intr = default_intrinsics(48, 36)
    with ingest.LogWriter(d / "tf.mcap") as w:
        w.write_camera_info(intr, stamp_ns=0)
        for i, pose in enumerate(trajectory(7, step_m=0.02)):
            rgb, depth = render_frame(pose, intr)
            w.write_frame(stamp_ns=(i + 1) * 33_333_333, rgb=rgb, depth_m=depth, world_from_camera=pose)
    (d / "quick.toml").write_text(QUICK)
    out = d / "map"
    import contextlib
    import io

    buf = io.StringIO()
    with contextlib.redirect_stdout(buf):
        assert main(["build", str(d / "tf.mcap"), "--out", str(out), "--config", str(d / "quick.toml"),
                     "--poses", "log", "--json"]) == 0
    return out, json.loads(buf.getvalue())


def test_build_stores_per_keyframe_quality_and_reports_it(built):
    out, report = built
    m = mapstore.open_map(out)
    rows = m.keyframe_quality
    assert [r.keyframe_id for r in rows] == [k.id for k in m.keyframes] and len(rows) == 3
    assert all(r.psnr_db > 15 and r.depth_l1_cm < 20 and not r.degenerate for r in rows), rows
    np.testing.assert_allclose(m.metrics["psnr_db"], np.mean([r.psnr_db for r in rows]))
    assert m.metrics["degenerate_keyframes"] == 0
    q = report["keyframe_quality"]
    assert q["keyframes"] == 3 and q["degenerate"] == [] and len(q["worst"]) == 3
    assert q["worst"][0]["psnr_db"] == pytest.approx(min(r.psnr_db for r in rows))
    assert mapstore.verify(out).ok


def test_inspect_shows_keyframe_quality(built, capsys):
    from mapstore.cli import main

    out, _ = built
    assert main(["inspect", str(out), "--json"]) == 0
    info = json.loads(capsys.readouterr().out)
    assert len(info["keyframe_quality_rows"]) == 3 and info["keyframe_quality"]["degenerate"] == []
    assert main(["inspect", str(out)]) == 0
    text = capsys.readouterr().out
    assert "kf quality   3 keyframes: mean PSNR" in text and text.count("kf worst") == 3


def test_writer_refuses_quality_of_an_unknown_keyframe(tmp_path):
    intr = default_intrinsics(8, 6)
    with pytest.raises(mapstore.MapInputError, match="keyframe 5, which was never added"):
        with mapstore.MapWriter.create(tmp_path / "m", intrinsics=intr) as w:
            w.set_keyframe_quality([mapstore.KeyframeQuality(5, 20.0, 1.0, 30.0, 0.0, False)])


# -- the mapping rules ------------------------------------------------------------------------------------------

def test_depth_edge_mask_matches_its_reference():
    from mapper.slam._gaussians import depth_edge_mask, depth_edge_mask_reference

    rng = np.random.default_rng(3)
    d = rng.choice([1.0, 2.0, 3.0], size=(20, 26)).astype(np.float32) + rng.normal(0, 0.01, (20, 26)).astype(
        np.float32)
    d[rng.random(d.shape) < 0.1] = 0.0
    for rel in (0.0, 0.06, 0.3):
        got = depth_edge_mask(torch.tensor(d), rel).numpy()
        assert np.array_equal(got, depth_edge_mask_reference(d, rel)), rel


def _step_scene(h=24, w=32):
    """A foreground plane at 1 m (left half), a background at 3 m (right), and one column of flying pixels at the
    jump, half-way between them (what a real sensor returns there)."""
    intr = default_intrinsics(w, h)
    depth = np.full((h, w), 3.0, np.float32)
    depth[:, : w // 2] = 1.0
    depth[:, w // 2] = 2.0
    rgb = np.full((h, w, 3), 128, np.uint8)
    return intr, *frame_tensors(rgb, depth, device="cpu")


def test_a_flying_pixel_between_foreground_and_background_spawns_no_gaussian():
    intr, t_rgb, t_depth = _step_scene()
    pose = torch.eye(4)
    everywhere = torch.ones_like(t_depth, dtype=torch.bool)
    kw = dict(subsample_px=1, scale_factor=1.0, opacity_logit=0.0, max_depth_m=10.0)
    plain = seed_gaussians(t_rgb, t_depth, pose, intr, everywhere, **kw)[0]
    masked = seed_gaussians(t_rgb, t_depth, pose, intr, everywhere, edge_rel=0.06, **kw)[0]
    in_between = lambda m: int(((m[:, 2] > 1.1) & (m[:, 2] < 2.9)).sum())  # noqa: E731
    assert in_between(plain) == 24             # the flying column, one Gaussian per row
    assert in_between(masked) == 0
    assert len(masked) == len(plain) - 24      # the surfaces, their edge pixels included, keep every seed


def test_a_planted_near_camera_gaussian_is_removed_and_nothing_else():
    from mapper.slam._config import PruneConfig
    from mapper.slam._mapping import clear_view

    intr = default_intrinsics(48, 36)
    pose = trajectory(1)[0]
    gmap, _, depth = _seeded_map(intr, pose)
    n = len(gmap)
    _plant(gmap, pose, depth_m=0.3, radius_m=0.12)
    cam = torch.tensor(invert_pose(pose), dtype=torch.float32)
    no_depth = torch.zeros(36, 48)      # closer than the sensor's range: only the footprint rule can see it
    assert clear_view(gmap, no_depth, cam, intr, PruneConfig(max_view_fraction=0.1)) == 1
    planted = pose[:3, :3] @ np.array([0.0, 0.0, 0.3]) + pose[:3, 3]
    assert len(gmap) == n and float((gmap.means - torch.tensor(planted, dtype=torch.float32)).norm(dim=1).min()) > 0.05


def test_a_gaussian_the_depth_sees_through_is_carved_and_surfaces_are_kept():
    from mapper.slam._config import PruneConfig
    from mapper.slam._mapping import clear_view

    intr = default_intrinsics(48, 36)
    pose = trajectory(1)[0]
    gmap, _, depth = _seeded_map(intr, pose)
    n = len(gmap)
    _plant(gmap, pose, depth_m=0.6 * float(depth[18, 24]), radius_m=0.01)    # a small floater in free space
    cam = torch.tensor(invert_pose(pose), dtype=torch.float32)
    t_depth = torch.tensor(depth)
    assert clear_view(gmap, t_depth, cam, intr, PruneConfig(carve_rel=0.1)) == 1
    assert len(gmap) == n
    # from a second view the surface Gaussians are still not "seen through"
    pose2 = trajectory(8)[7]
    _, depth2 = render_frame(pose2, intr)
    assert clear_view(gmap, torch.tensor(depth2), torch.tensor(invert_pose(pose2), dtype=torch.float32), intr,
                      PruneConfig(carve_rel=0.1)) <= 0.01 * n


def test_a_map_written_before_the_table_opens_verifies_and_inspects(tmp_path, monkeypatch, capsys):
    from mapstore import _db
    from mapstore.cli import main

    # the writer as it was before keyframe_quality existed: the same layout without that table
    monkeypatch.setattr(_db, "SCHEMA_V2", [q for q in _db.SCHEMA_V2 if q != _db.KEYFRAME_QUALITY_DDL])
    intr = default_intrinsics(8, 6)
    with mapstore.MapWriter.create(tmp_path / "old", intrinsics=intr) as w:
        w.add_keyframe(frame_index=0, stamp_ns=0, world_from_camera=np.eye(4), rgb=np.zeros((6, 8, 3), np.uint8),
                       depth_m=np.ones((6, 8), np.float32))
    monkeypatch.undo()
    import sqlite3

    conn = sqlite3.connect(tmp_path / "old" / "map.sqlite")
    assert not _db.has_table(conn, "keyframe_quality")
    conn.close()
    m = mapstore.open_map(tmp_path / "old")
    assert m.keyframe_quality == [] and mapstore.verify(tmp_path / "old").ok
    assert main(["inspect", str(tmp_path / "old"), "--json"]) == 0
    info = json.loads(capsys.readouterr().out)
    assert info["keyframe_quality"] is None and info["keyframe_quality_rows"] == []


def test_the_builds_keyframe_report_flags_a_planted_view_filling_gaussian():
    from mapper._build import keyframe_quality
    from mapper.slam import SplatSlam, load_config

    intr = default_intrinsics(48, 36)
    pose = trajectory(1)[0]
    rgb, depth = render_frame(pose, intr)
    slam = SplatSlam(intr, load_config("fast").replace(mapping={"first_frame_iterations": 10}), backend="torch")
    try:
        slam.process(index=0, stamp_ns=0, rgb=rgb, depth_m=depth, world_from_camera=pose)
        assert not keyframe_quality(slam, [7])[0].degenerate
        _plant(slam.gaussians, pose, depth_m=0.3, radius_m=0.12)
        (row,) = keyframe_quality(slam, [7])
        assert row.keyframe_id == 7 and row.degenerate and row.max_coverage > DEGENERATE_COVERAGE
    finally:
        slam.close()
