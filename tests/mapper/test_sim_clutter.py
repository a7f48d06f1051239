"""The cluttered rooms (kitchen, openoffice, apartment) and the person's walking path; the Replica-like rooms are
unchanged byte for byte."""
from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from mapper import InputError
from mapper.sim import (ALL_SCENES, CLUTTERED_SCENES, SCENES, SimulateOptionError, camera_trajectory,
                        ground_truth_objects, intrinsics_for, make_scene, person_trajectory, render_frames,
                        scene_trajectory)
from mapper.sim._scene import part_vertices, rotation_rpy, world_from_object

from ._sim_views import best_pixel_counts

SMALL_M = 0.15
THIN_OR_DRAPED = {"towel", "curtain", "rug"}


def _room_boxes(scene):
    """id -> (min, max) of each object's vertices in the room frame (walls along the axes)."""
    room_from_world = scene.world_from_room()[:3, :3].T
    out = {}
    for o in scene.objects:
        pts = np.concatenate([part_vertices(p, world_from_object(o))[0] for p in o.parts]) @ room_from_world.T
        out[o.id] = (pts.min(axis=0), pts.max(axis=0))
    return out


def _gap(a, b) -> float:
    """Largest separation along an axis between two boxes (negative: they overlap on every axis)."""
    return float(np.max(np.maximum(a[0] - b[1], b[0] - a[1])))


@pytest.mark.parametrize("name", CLUTTERED_SCENES)
def test_cluttered_room_has_the_hard_kinds_of_object(name):
    scene = make_scene(name, seed=0)
    gt = ground_truth_objects(scene)
    assert len(gt) >= 40 and len({o.id for o in scene.objects}) == len(gt)
    boxes = _room_boxes(scene)
    extent = {i: float(np.max(b[1] - b[0])) for i, b in boxes.items()}
    labels = {o.id: o.label for o in scene.objects}
    assert sum(e < SMALL_M for e in extent.values()) >= 5, name
    # rows of one class: at least two same-label pairs that touch (within 1 cm) and a label with >= 3 objects
    touching = [(i, j) for i in boxes for j in boxes if i < j and labels[i] == labels[j]
                and _gap(boxes[i], boxes[j]) <= 0.01]
    assert len(touching) >= 2, name
    counts = {lab: list(labels.values()).count(lab) for lab in set(labels.values())}
    assert max(counts.values()) >= 3
    # tall furniture: taller than 1.9 m and standing on the floor (the walking camera never sees it whole)
    tall = [i for i, b in boxes.items() if b[1][2] - b[0][2] > 1.9 and b[0][2] < 0.01]
    assert tall, name
    assert THIN_OR_DRAPED & set(labels.values()), name
    # every object inside the room; the room is turned off the world axes
    for i, (lo, hi) in boxes.items():
        assert np.all(lo >= -1e-6) and np.all(hi <= np.array(scene.size) + 1e-6), (name, labels[i])
    assert abs(np.sin(2 * scene.room_yaw_rad)) > 0.3


def test_near_neighbour_classes_stand_side_by_side():
    scene = make_scene("kitchen", seed=0)
    boxes = _room_boxes(scene)
    where = {o.label: boxes[o.id] for o in scene.objects}
    for a, b in (("toaster", "toaster oven"), ("toaster oven", "microwave"), ("coffee table", "rug")):
        assert _gap(where[a], where[b]) < 0.12, (a, b)


def _part_frames(obj):
    pose = world_from_object(obj)
    return [(p.shape, np.asarray(p.size), pose[:3, :3] @ rotation_rpy(p.rpy),
             pose[:3, :3] @ np.asarray(p.center) + pose[:3, 3]) for p in obj.parts]


def _inside(pts, frame, margin):
    shape, size, rot, centre = frame
    loc = (pts - centre) @ rot / np.maximum(size - 2 * margin, 1e-9)
    if shape == "box":
        return np.all(np.abs(loc) < 0.5, axis=1)
    if shape == "cylinder":
        return (loc[:, 0] ** 2 + loc[:, 1] ** 2 < 0.25) & (np.abs(loc[:, 2]) < 0.5)
    return np.sum(loc ** 2, axis=1) < 0.25


def _samples(frame, n, rng):
    shape, size, rot, centre = frame
    u = rng.uniform(-0.5, 0.5, (n, 3))
    if shape == "cylinder":
        u = u[u[:, 0] ** 2 + u[:, 1] ** 2 < 0.25]
    elif shape == "sphere":
        u = u[np.sum(u ** 2, axis=1) < 0.25]
    return (u * size) @ rot.T + centre


def test_inside_and_samples_agree_on_a_known_overlap():
    # the checker itself: two unit boxes 0.5 apart overlap in a quarter of each one's volume
    from mapper.sim import Part, SceneObject
    from mapper.sim._furniture import WOOD

    a = SceneObject(1, "a", (Part("box", (1.0, 1.0, 1.0), (0.0, 0.0, 0.5)),), (0.0, 0.0, 0.0), 0.0, WOOD)
    b = SceneObject(2, "b", (Part("box", (1.0, 1.0, 1.0), (0.0, 0.0, 0.5)),), (0.5, 0.5, 0.0), 0.0, WOOD)
    pts = _samples(_part_frames(a)[0], 20000, np.random.default_rng(0))
    frac = _inside(pts, _part_frames(b)[0], 0.0).mean()
    assert 0.23 < frac < 0.27
    c = SceneObject(3, "c", a.parts, (0.0, 0.0, 0.0), 0.7, WOOD)
    assert _inside(np.array([[0.0, 0.0, 0.5]]), _part_frames(c)[0], 0.0).all()


@pytest.mark.parametrize("name", CLUTTERED_SCENES)
def test_objects_touch_but_do_not_interpenetrate(name):
    """Points sampled inside each object's parts lie in no part of another object (3 mm grace: touching is fine)."""
    scene = make_scene(name, seed=0)
    rng = np.random.default_rng(0)
    frames = {o.id: _part_frames(o) for o in scene.objects}
    gt = {g.id: g for g in ground_truth_objects(scene)}
    labels = scene.labels
    for a in scene.objects:
        pts = np.concatenate([_samples(f, 200, rng) for f in frames[a.id]])
        for b in scene.objects:
            ga, gb = gt[a.id], gt[b.id]
            if a.id == b.id or np.any(ga.min > gb.max) or np.any(gb.min > ga.max):
                continue
            hit = np.zeros(len(pts), bool)
            for f in frames[b.id]:
                hit |= _inside(pts, f, 0.003)
            assert not hit.any(), (name, labels[a.id], labels[b.id], int(hit.sum()))


@pytest.mark.parametrize("name", ALL_SCENES)
def test_person_path_walks_inside_the_room_above_the_floor_pausing_and_looking_down(name):
    scene = make_scene(name, seed=0)
    poses = scene_trajectory(scene, 300, "person")
    # the cluttered rooms' default path is the person's, the Replica-like rooms keep their loop
    default = scene_trajectory(scene, 300)
    assert np.array_equal(default, poses if name in CLUTTERED_SCENES else camera_trajectory(scene, 300))
    assert np.array_equal(poses, person_trajectory(scene, 300))
    rot, pos = poses[:, :3, :3], poses[:, :3, 3]
    assert np.allclose(np.einsum("nji,njk->nik", rot, rot), np.eye(3), atol=1e-9)
    room = pos @ scene.world_from_room()[:3, :3]           # rows: room_from_world @ p
    assert np.all(room[:, :2] > 0.4) and np.all(room[:, :2] < np.array(scene.size[:2]) - 0.4), name
    assert 1.2 <= pos[:, 2].min() and pos[:, 2].max() <= 1.7, name
    for b in ground_truth_objects(scene):                  # never inside (or brushing) furniture
        gap = np.linalg.norm(np.maximum(0, np.maximum(b.min - pos, pos - b.max)), axis=1)
        assert gap.min() > 0.15, (name, b.label, gap.min())
    step = np.linalg.norm(np.diff(pos, axis=0), axis=1)
    cos = (np.einsum("nij,nij->n", rot[:-1], rot[1:]) - 1) / 2
    turn_deg = np.degrees(np.arccos(np.clip(cos, -1, 1)))
    assert step.max() <= 0.05 and turn_deg.max() <= 4.5, (name, step.max(), turn_deg.max())
    # it walks (covers metres, not an ellipse round the centre) and pauses (frames standing still)
    assert step.sum() > 3.0
    assert (step < 0.004).sum() >= 20, name
    # it looks down at counters and tables (optical axis 25+ degrees below the horizon) and around (>= 150 deg)
    fwd = rot[:, :, 2]
    assert (np.degrees(np.arcsin(-fwd[:, 2])) > 25).sum() >= (30 if name in CLUTTERED_SCENES else 10), name
    heading = np.unwrap(np.arctan2(fwd[:, 1], fwd[:, 0]))
    assert np.degrees(heading.max() - heading.min()) >= 150, name


@pytest.mark.parametrize("name", CLUTTERED_SCENES)
def test_most_objects_are_seen_along_the_walk_and_small_ones_need_pixels(name):
    scene = make_scene(name, seed=0)
    best = best_pixel_counts(scene, person_trajectory(scene, 300)[::6], intrinsics_for(width=80, height=60))
    seen = [i for i, c in best.items() if c >= 50]         # 50 px at 80x60 = 200 px at 160x120
    assert len(seen) >= 25, (name, len(seen))
    extent = {g.id: float(np.max(g.max - g.min)) for g in ground_truth_objects(scene)}
    small = [i for i in best if extent[i] < SMALL_M]
    assert any(best[i] > 0 for i in small), name          # some small object is in view at all


def test_simulate_writes_a_turned_cluttered_log(tmp_path):
    from mapper.cli import main
    from mapper.ingest import LogReader
    from mapstore import backproject

    out = tmp_path / "k.mcap"
    assert main(["simulate", "--scene", "kitchen", "--frames", "4", "--width", "40", "--height", "30",
                 "--out", str(out)]) == 0
    reader = LogReader(out)
    gt = reader.ground_truth_objects()
    scene = make_scene("kitchen", seed=0)
    assert len(gt) == len(scene.objects) and {o.label for o in gt} == set(scene.labels.values())
    room_from_world = scene.world_from_room()[:3, :3].T
    lx, ly, lz = scene.size
    for f in reader.frames():
        cam = backproject(f.depth_m, reader.intrinsics).reshape(-1, 3).astype(np.float64)
        world = cam @ f.world_from_camera[:3, :3].T + f.world_from_camera[:3, 3]
        shell = (world @ room_from_world.T)[f.instances.reshape(-1) == 0]
        d = np.min(np.abs(np.stack([shell[:, 0], shell[:, 0] - lx, shell[:, 1], shell[:, 1] - ly,
                                    shell[:, 2], shell[:, 2] - lz])), axis=0)
        assert d.max() < 0.01                              # the shell is on the turned room's planes
    loop = tmp_path / "l.mcap"
    assert main(["simulate", "--scene", "kitchen", "--path", "loop", "--frames", "2", "--width", "16",
                 "--height", "12", "--out", str(loop)]) == 0


def test_a_missing_or_unknown_path_is_a_clear_input_error(tmp_path, capsys):
    from dataclasses import replace

    from mapper.cli import main

    with pytest.raises(InputError) as err:
        scene_trajectory(replace(make_scene("office", seed=0), walk=None), 3, "person")
    assert isinstance(err.value, SimulateOptionError) and "loop" in str(err.value)
    with pytest.raises(SimulateOptionError):
        scene_trajectory(make_scene("kitchen", seed=0), 3, "spiral")
    with pytest.raises(SystemExit) as exit_:
        main(["simulate", "--scene", "office", "--path", "spiral", "--out", str(tmp_path / "o.mcap")])
    assert exit_.value.code == 2
    assert "spiral" in capsys.readouterr().err and not (tmp_path / "o.mcap").exists()
    assert main(["simulate", "--scene", "office", "--path", "person", "--frames", "2", "--width", "16",
                 "--height", "12", "--out", str(tmp_path / "p.mcap")]) == 0


def test_seeds_vary_colours_but_never_push_cluttered_neighbours_together():
    a, b = make_scene("openoffice", seed=0), make_scene("openoffice", seed=5)
    assert [o.position for o in a.objects] == [o.position for o in b.objects]
    assert any(o.material != p.material for o, p in zip(a.objects, b.objects))


# The loop, the ground truth and 6 rendered 40x30 frames of each Replica-like room at seeds 0 (clean) and 2 (depth
# noise), computed on main before the cluttered rooms and the person path existed (tests/mapper/_make_replica_golden.py
# says how). Compared with tolerances, not hashed: the renders' last bits follow the CPU's SIMD paths (sha256s taken on
# one machine failed on an AVX-512 one with the simulator unchanged), while a moved object, a changed colour or a
# different noise draw changes far more than the tolerances allow.
GOLDEN_NPZ = Path(__file__).parent / "data" / "replica_rooms_golden.npz"
MAX_CHANGED_PIXELS = 0.005


@pytest.fixture(scope="module")
def golden():
    with np.load(GOLDEN_NPZ) as d:
        return {k: d[k] for k in d.files}


def _changed_share(a: np.ndarray, b: np.ndarray, tol: float) -> float:
    return float(np.mean(np.abs(a.astype(np.float64) - b.astype(np.float64)) > tol))


@pytest.mark.parametrize("name,seed", [(n, s) for n in ("office", "living", "bedroom") for s in (0, 2)])
def test_replica_like_rooms_render_as_before(golden, name, seed):
    assert name in SCENES
    scene = make_scene(name, seed=seed)
    assert scene.default_path == "loop" and scene.room_yaw_rad == 0.0
    np.testing.assert_allclose(camera_trajectory(scene, 300)[::5], golden[f"{name}_trajectory"], rtol=0, atol=1e-9)
    k = f"{name}_{seed}"
    gts = ground_truth_objects(scene)
    assert [g.label for g in gts] == golden[f"{k}_labels"].tolist()
    np.testing.assert_allclose([[g.min, g.max] for g in gts], golden[f"{k}_boxes"], rtol=0, atol=1e-9)
    frames = list(render_frames(scene, frames=6, width=40, height=30, seed=seed, depth_noise=bool(seed)))
    rgb = np.stack([f.rgb for f in frames])
    depth_m = np.stack([f.depth_m for f in frames])
    instances = np.stack([f.instances for f in frames])
    assert rgb.shape == golden[f"{k}_rgb"].shape and depth_m.shape == golden[f"{k}_depth_m"].shape
    # Rounding may flip a colour level or a sub-millimetre depth step, and an edge pixel may fall to the neighbour.
    assert _changed_share(rgb, golden[f"{k}_rgb"], 2) <= MAX_CHANGED_PIXELS
    assert _changed_share(depth_m, golden[f"{k}_depth_m"], 1e-3) <= MAX_CHANGED_PIXELS
    assert np.mean(instances != golden[f"{k}_instances"]) <= MAX_CHANGED_PIXELS


def test_the_replica_golden_comparison_fails_on_a_moved_object(golden):
    """The tolerances above are not so wide that a changed room passes: one object moved by 10 cm fails them."""
    from dataclasses import replace

    scene = make_scene("office", seed=0)
    o = scene.objects[0]
    moved = replace(scene, objects=(replace(o, position=tuple(np.asarray(o.position) + [0.1, 0.0, 0.0])),
                                    *scene.objects[1:]))
    gts = ground_truth_objects(moved)
    assert not np.allclose([[g.min, g.max] for g in gts], golden["office_0_boxes"], rtol=0, atol=1e-9)
    frames = list(render_frames(moved, frames=6, width=40, height=30, seed=0, depth_noise=False))
    depth_m = np.stack([f.depth_m for f in frames])
    instances = np.stack([f.instances for f in frames])
    assert (_changed_share(depth_m, golden["office_0_depth_m"], 1e-3) > MAX_CHANGED_PIXELS
            or np.mean(instances != golden["office_0_instances"]) > MAX_CHANGED_PIXELS)
