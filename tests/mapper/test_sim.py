"""The procedural RGB-D simulator: scenes, rendering, trajectory, textures, depth noise (small images only)."""
from __future__ import annotations

import json
from dataclasses import replace

import numpy as np
import pytest

from mapper import InputError
from mapper.sim import (SCENES, Renderer, SimulateOptionError, UnknownSceneError, camera_trajectory,
                        ground_truth_objects, intrinsics_for, kinect_noise, make_scene, render_frames)
from mapper.sim._texture import value_noise, value_noise_reference
from mapstore import look_at
from mapstore import backproject

from ._sim_views import best_pixel_counts

SPECIAL = {"guitar", "backpack", "whiteboard", "water bottle", "sports bag", "desktop monitor", "tablet",
           "office chair"}
W, H, N = 64, 48, 12


@pytest.fixture(scope="module")
def rendered():
    """Per scene: (scene, frames) for a 12-frame loop at 64x48."""
    out = {}
    for name in SCENES:
        scene = make_scene(name, seed=0)
        out[name] = (scene, list(render_frames(scene, frames=N, width=W, height=H, seed=0)))
    return out


def test_scenes_have_enough_labelled_objects_with_duplicates_and_hard_labels():
    seen = set()
    for name in SCENES:
        scene = make_scene(name, seed=0)
        labels = [o.label for o in scene.objects]
        ids = [o.id for o in scene.objects]
        assert len(labels) >= 12, name
        assert len(set(ids)) == len(ids) and min(ids) >= 1
        assert len(labels) > len(set(labels)), f"{name} has no label with two instances"
        gt = ground_truth_objects(scene)
        assert [g.id for g in gt] == sorted(ids)
        for g in gt:
            assert np.all(g.max > g.min)
            assert np.all(g.min >= -1e-6) and np.all(g.max <= np.array(scene.size) + 1e-6), (name, g.label)
        seen |= set(labels)
    assert SPECIAL <= seen
    assert {"sofa", "bed", "table", "desk", "lamp", "plant", "bookshelf", "tv", "cushion"} <= seen


def test_unknown_scene_is_an_input_error_listing_the_valid_ones():
    with pytest.raises(InputError) as err:
        make_scene("garage", seed=0)
    assert isinstance(err.value, UnknownSceneError)
    for name in SCENES:
        assert name in str(err.value)
    assert "garage" in str(err.value) and "kitchen" in str(err.value)


def test_unknown_camera_path_is_a_simulate_option_error_listing_the_paths():
    from mapper.sim._trajectory import LOOP_PATHS

    with pytest.raises(SimulateOptionError) as err:
        camera_trajectory(make_scene("office", seed=0), 10, "spiral")
    assert isinstance(err.value, InputError) and "spiral" in str(err.value)
    assert all(p in str(err.value) for p in LOOP_PATHS)


def test_cli_rejects_bad_scene_and_bad_sizes_with_exit_2(tmp_path, capsys):
    from mapper.cli import main

    assert main(["simulate", "--scene", "garage", "--out", str(tmp_path / "a.mcap")]) == 2
    err = capsys.readouterr().err
    assert "garage" in err and "office" in err and "bedroom" in err
    assert main(["simulate", "--scene", "office", "--out", str(tmp_path / "a.mcap"), "--width", "4"]) == 2
    assert "width" in capsys.readouterr().err
    assert not (tmp_path / "a.mcap").exists()
    from mapper.sim._log import check_options

    with pytest.raises(SimulateOptionError):
        check_options(frames=0, width=64, height=48)


def test_same_seed_gives_identical_images_and_other_seed_changes_them():
    scene = make_scene("bedroom", seed=3)
    a = list(render_frames(scene, frames=3, width=40, height=30, seed=5, depth_noise=True))
    b = list(render_frames(make_scene("bedroom", seed=3), frames=3, width=40, height=30, seed=5, depth_noise=True))
    for fa, fb in zip(a, b):
        assert fa.rgb.tobytes() == fb.rgb.tobytes()
        assert fa.depth_m.tobytes() == fb.depth_m.tobytes()
        assert fa.instances.tobytes() == fb.instances.tobytes()
        assert np.array_equal(fa.world_from_camera, fb.world_from_camera)
    c = list(render_frames(scene, frames=3, width=40, height=30, seed=6, depth_noise=True))
    assert not np.array_equal(a[1].depth_m, c[1].depth_m)
    assert np.array_equal(a[1].rgb, c[1].rgb)      # the render seed drives only the noise
    other = make_scene("bedroom", seed=4)
    assert any(not np.allclose(g.min, h.min) for g, h in zip(ground_truth_objects(scene), ground_truth_objects(other)))
    d = next(render_frames(other, frames=3, width=40, height=30))
    assert not np.array_equal(a[0].rgb, d.rgb)


def test_frame_format_intrinsics_and_stamps(rendered):
    intr = intrinsics_for(width=160, height=120)
    hfov = 2 * np.degrees(np.arctan(80 / intr.fx))
    assert 60 <= hfov <= 65 and intr.fx == intr.fy and (intr.cx, intr.cy) == (79.5, 59.5)
    scene, frames = rendered["office"]
    f = frames[0]
    assert f.rgb.shape == (H, W, 3) and f.rgb.dtype == np.uint8
    assert f.depth_m.shape == (H, W) and f.depth_m.dtype == np.float32
    assert f.instances.shape == (H, W) and f.instances.dtype == np.uint16
    assert f.world_from_camera.shape == (4, 4) and f.world_from_camera.dtype == np.float64
    assert dict(f.labels) == scene.labels
    gaps = np.diff([fr.stamp_ns for fr in frames])
    assert np.all(np.abs(gaps - 1e9 / 30) <= 1)
    assert np.all(f.depth_m > 0)                      # a closed room: every ray hits something
    assert f.rgb.std() > 10                           # textured, not flat


def test_ground_truth_boxes_contain_the_back_projected_instance_pixels(rendered):
    tol = 0.01
    for name, (scene, frames) in rendered.items():
        intr = intrinsics_for(width=W, height=H)
        boxes = {g.id: g for g in ground_truth_objects(scene)}
        lx, ly, lz = scene.size
        hits = 0
        for f in frames:
            cam = backproject(f.depth_m, intr).reshape(-1, 3).astype(np.float64)
            world = cam @ f.world_from_camera[:3, :3].T + f.world_from_camera[:3, 3]
            inst = f.instances.reshape(-1)
            for i in np.unique(inst):
                pts = world[inst == i]
                if i == 0:
                    # the shell: every point lies on a floor / wall / ceiling plane
                    d = np.min(np.abs(np.stack([pts[:, 0], pts[:, 0] - lx, pts[:, 1], pts[:, 1] - ly,
                                                pts[:, 2], pts[:, 2] - lz])), axis=0)
                    assert d.max() < tol, name
                    continue
                b = boxes[int(i)]
                assert np.all(pts >= b.min - tol) and np.all(pts <= b.max + tol), (name, b.label)
                hits += 1
        assert hits >= 12, name


def test_depth_is_optical_z_of_a_wall_at_known_distance():
    scene = replace(make_scene("office", seed=0), objects=())
    renderer = Renderer(scene)
    intr = intrinsics_for(width=W, height=H)
    # looking along -x at the west wall (x = 0) from x = 2: z = 2 everywhere, the ray length is larger off-axis
    pose = look_at(np.array([2.0, 2.5, 1.35]), np.array([0.0, 2.5, 1.35]))
    hits = renderer.cast(pose, intr)
    assert np.allclose(hits.depth_m, 2.0, atol=1e-4)
    assert np.all(hits.instances == 0)
    # a view turned towards the south-west corner: every pixel back-projects onto the plane x = 0 or y = 0
    pose = look_at(np.array([2.0, 2.5, 1.35]), np.array([0.0, 1.5, 1.35]))
    depth = renderer.cast(pose, intr).depth_m
    world = backproject(depth, intr).reshape(-1, 3) @ pose[:3, :3].T + pose[:3, 3]
    on_west, on_south = np.abs(world[:, 0]) < 1e-3, np.abs(world[:, 1]) < 1e-3
    assert np.all(on_west | on_south) and on_west.sum() > 100 and on_south.sum() > 100


def _bruteforce(vertices, triangles, origin, dirs):
    """Reference ray caster: Moller-Trumbore against every triangle, nearest positive hit."""
    v0, v1, v2 = (vertices[triangles[:, k]].astype(np.float64) for k in range(3))
    e1, e2 = v1 - v0, v2 - v0
    t_best = np.full(len(dirs), np.inf)
    idx = np.full(len(dirs), -1)
    for r, d in enumerate(dirs):
        p = np.cross(d, e2)
        det = np.einsum("ij,ij->i", e1, p)
        ok = np.abs(det) > 1e-12
        inv = np.where(ok, 1.0 / np.where(ok, det, 1.0), 0.0)
        s = origin - v0
        u = np.einsum("ij,ij->i", s, p) * inv
        q = np.cross(s, e1)
        v = (q @ d) * inv
        t = np.einsum("ij,ij->i", e2, q) * inv
        good = ok & (u >= 0) & (v >= 0) & (u + v <= 1) & (t > 1e-6)
        if good.any():
            k = np.argmin(np.where(good, t, np.inf))
            t_best[r], idx[r] = t[k], k
    return t_best, idx


def test_raycaster_matches_bruteforce_reference():
    scene = make_scene("living", seed=0)
    renderer = Renderer(scene)
    intr = intrinsics_for(width=16, height=12)
    pose = camera_trajectory(scene, 8)[3]
    hits = renderer.cast(pose, intr)
    u, v = np.meshgrid(np.arange(16.0), np.arange(12.0))
    d_cam = np.stack([(u - intr.cx) / intr.fx, (v - intr.cy) / intr.fy, np.ones_like(u)], -1).reshape(-1, 3)
    t, tri = _bruteforce(renderer.mesh.vertices, renderer.mesh.triangles, pose[:3, 3], d_cam @ pose[:3, :3].T)
    assert np.all(tri >= 0)
    ref_inst = renderer.mesh.tri_instance[tri]
    same = ref_inst == hits.instances.reshape(-1)
    assert same.mean() >= 0.98
    assert np.allclose(hits.depth_m.reshape(-1)[same], t[same], atol=2e-4)


def test_trajectory_is_smooth_collision_free_and_covers_the_room():
    for name in SCENES:
        scene = make_scene(name, seed=0)
        poses = camera_trajectory(scene, 300)
        rot = poses[:, :3, :3]
        assert np.allclose(np.einsum("nji,njk->nik", rot, rot), np.eye(3), atol=1e-9)
        assert np.allclose(np.linalg.det(rot), 1.0)
        pos = poses[:, :3, 3]
        closed = np.concatenate([pos, pos[:1]])
        assert np.linalg.norm(np.diff(closed, axis=0), axis=1).max() <= 0.031, name
        rclosed = np.concatenate([rot, rot[:1]])
        cos = (np.einsum("nij,nij->n", rclosed[:-1], rclosed[1:]) - 1) / 2
        assert np.degrees(np.arccos(np.clip(cos, -1, 1))).max() <= 2.0, name
        # clear of the shell and of every object's box by > 0.3 m
        assert (pos.min() > 0.3) and np.all(np.array(scene.size) - pos > 0.3), name
        for b in ground_truth_objects(scene):
            gap = np.linalg.norm(np.maximum(0, np.maximum(b.min - pos, pos - b.max)), axis=1)
            assert gap.min() > 0.3, (name, b.label, gap.min())
        # the viewing direction turns all the way round the room
        fwd = rot[:, :, 2]
        heading = np.degrees(np.arctan2(fwd[:, 1], fwd[:, 0]))
        assert len(np.unique(np.floor((heading + 180) / 30))) == 12, name


def test_every_object_is_seen_big_enough_along_the_loop():
    # 60 of the 300 loop poses at 80x60: 50 px here is 200 px at 160x120
    for name in SCENES:
        scene = make_scene(name, seed=0)
        best = best_pixel_counts(scene, camera_trajectory(scene, 300)[::5], intrinsics_for(width=80, height=60))
        small = {scene.labels[i]: c for i, c in best.items() if c < 50}
        assert not small, (name, small)


def test_texture_is_view_consistent():
    scene = make_scene("office", seed=0)
    renderer = Renderer(scene)
    intr = intrinsics_for(width=W, height=H)
    a = look_at(np.array([3.0, 2.0, 1.4]), np.array([2.2, 4.6, 0.8]))
    b = look_at(np.array([3.4, 2.3, 1.25]), np.array([2.3, 4.5, 0.9]))
    hits_a = renderer.cast(a, intr)
    rgb_a = renderer.shade(hits_a)
    # look at A's surface points from B: where B's first hit is the same point, the colour must match
    pts = hits_a.points.reshape(-1, 3)
    hits_b = renderer.cast_rays(b[:3, 3], pts - b[:3, 3])
    visible = np.abs(hits_b.depth_m - 1.0) < 1e-3
    assert visible.mean() > 0.6
    rgb_b = renderer.shade(hits_b)
    diff = np.abs(rgb_a.reshape(-1, 3).astype(int) - rgb_b.astype(int))[visible]
    assert np.percentile(diff, 99) <= 2
    # ...while the image itself is far from flat (high-frequency texture for photometric tracking)
    grad = np.abs(np.diff(rgb_a.astype(float), axis=1)).mean()
    assert grad > 2.0


def test_value_noise_matches_reference_twin():
    rng = np.random.default_rng(0)
    pts = rng.uniform(-3, 6, size=(40, 3))
    fast = value_noise(pts, 0.13, seed=17)
    ref = np.array([value_noise_reference(p, 0.13, 17) for p in pts])
    assert np.allclose(fast, ref, atol=1e-12)
    assert 0.0 <= fast.min() and fast.max() <= 1.0 and fast.std() > 0.05


def test_kinect_noise_statistics_holes_and_range():
    rng = np.random.default_rng(1)
    depth = np.full((60, 80), 2.0, np.float32)
    depth[:, 40:] = 3.0                               # a depth edge at column 40
    cos = np.ones((60, 80))
    noisy = kinect_noise(depth, cos, rng)
    valid = noisy > 0
    left = noisy[:, :38][valid[:, :38]] - 2.0
    sigma = 0.0012 + 0.0019 * (2.0 - 0.4) ** 2
    assert abs(left.mean()) < 0.002
    assert sigma * 0.8 < left.std() < 0.012          # Gaussian plus disparity quantisation
    assert len(np.unique(noisy[:, :38][valid[:, :38]])) < 12   # quantised to a few disparity levels
    assert 0.002 < 1 - valid[:, :38].mean() < 0.06    # random holes
    assert 1 - valid[:, 39:41].mean() > 0.3           # dropouts along the edge
    far = kinect_noise(np.full((10, 10), 6.0, np.float32), cos[:10, :10], rng)
    assert np.all(far == 0)
    grazing = kinect_noise(np.full((10, 10), 2.0, np.float32), np.full((10, 10), 0.05), rng)
    assert np.all(grazing == 0)


def test_labels_json_serialisable(rendered):
    scene, frames = rendered["living"]
    payload = json.dumps({str(k): v for k, v in frames[0].labels.items()})
    assert json.loads(payload)["1"] == scene.objects[0].label


def test_long_paths_are_smooth_clear_and_revisit_places():
    from mapper.sim._trajectory import LOOP_PATHS

    assert LOOP_PATHS[0] == "loop"
    for name in SCENES:
        scene = make_scene(name, seed=0)
        for path in LOOP_PATHS[1:]:
            poses = camera_trajectory(scene, 1200, path)
            pos, rot = poses[:, :3, 3], poses[:, :3, :3]
            assert np.allclose(np.einsum("nji,njk->nik", rot, rot), np.eye(3), atol=1e-9)
            assert np.linalg.norm(np.diff(pos, axis=0), axis=1).max() <= 0.031, (name, path)
            cos = (np.einsum("nij,nij->n", rot[:-1], rot[1:]) - 1) / 2
            assert np.degrees(np.arccos(np.clip(cos, -1, 1))).max() <= 2.6, (name, path)
            assert (pos.min() > 0.3) and np.all(np.array(scene.size) - pos > 0.3), (name, path)
            for b in ground_truth_objects(scene):
                gap = np.linalg.norm(np.maximum(0, np.maximum(b.min - pos, pos - b.max)), axis=1)
                assert gap.min() > 0.3, (name, path, b.label, gap.min())
            # frames 600+ come back within 35 cm and 25 degrees of a pose of the first 300 (a revisit after >= 300
            # frames), for most of the second half of the log
            d = np.linalg.norm(pos[600:, None] - pos[None, :300], axis=2)
            ang = np.degrees(np.arccos(np.clip(np.einsum("ai,bi->ab", rot[600:, :, 2], rot[:300, :, 2]), -1, 1)))
            assert ((d < 0.35) & (ang < 25)).any(axis=1).mean() > 0.5, (name, path)
    assert np.array_equal(camera_trajectory(make_scene("office", seed=0), 300),
                          camera_trajectory(make_scene("office", seed=0), 300, "loop"))
    with pytest.raises(SimulateOptionError, match="path"):
        from mapper.sim import simulate_log

        simulate_log("office", "/nonexistent/never.mcap", frames=2, path="spiral")


def test_simulate_cli_offers_exactly_the_simulators_paths():
    # The CLI lists them by hand (importing mapper.sim there would load open3d for every command).
    from mapper.cli import build_parser
    from mapper.sim import PATHS

    simulate = build_parser()._subparsers._group_actions[0].choices["simulate"]
    [path] = [a for a in simulate._actions if "--path" in a.option_strings]
    assert sorted(path.choices) == sorted(PATHS)
