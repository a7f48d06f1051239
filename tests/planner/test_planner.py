"""The PRM planner on synthetic rooms: paths avoid obstacles, use doors, give clear failures, stay near-optimal."""
import json
import pickle
from types import SimpleNamespace

import numpy as np
import pytest
from PIL import Image

from planner import Occupancy, Planner, PlannerConfig, PlannerInputError, PlanResult, RobotModel, render_plan_png
from planner._grid import segment_is_free_reference
from planner.testing import door_room, pillar_room, sealed_room

FAST = PlannerConfig(resolution_m=0.1, roadmap_time_s=0.4, seed=3)


def build(scene, robot=None, config=FAST, cameras=True):
    return Planner.from_points(scene.means, scene.opacities, scene.bounds_min, scene.bounds_max,
                               camera_xyz=scene.cameras_xyz if cameras else None,
                               first_camera_xyz=scene.cameras_xyz[0], robot=robot or RobotModel.aerial(), config=config)


@pytest.fixture(scope="module")
def door():
    return door_room(spacing_m=0.05)


def _with_roadmap(scene):
    p = build(scene)
    p.build_roadmap()
    return p


@pytest.fixture(scope="module")
def door_planner(door):
    return _with_roadmap(door)


@pytest.fixture(scope="module")
def pillar():
    return pillar_room(spacing_m=0.05)


@pytest.fixture(scope="module")
def pillar_planner(pillar):
    return _with_roadmap(pillar)


def assert_collision_free(planner, result):
    """Every segment, sampled 10x finer than a voxel, lies in valid (inflated) cells only."""
    assert result.ok, result.reason
    w = planner.to_state(result.waypoints)
    for a, b in zip(w[:-1], w[1:]):
        assert segment_is_free_reference(planner.grid, planner.valid, a, b, step_m=planner.resolution_m / 10)


def test_path_goes_through_the_door_not_the_wall(door, door_planner):
    lo, hi = door.objects["crate"]
    r = door_planner.plan(door.cameras_xyz[0], lo, hi, time_limit_s=0.5)
    assert_collision_free(door_planner, r)
    w = r.waypoints
    # Where the path crosses the wall plane x = 3, it is inside the door opening (y in 1.5..2.5, z < 2).
    crossings = 0
    for a, b in zip(w[:-1], w[1:]):
        if (a[0] - 3.0) * (b[0] - 3.0) < 0:
            p = a + (b - a) * (3.0 - a[0]) / (b[0] - a[0])
            assert 1.5 + 0.15 <= p[1] <= 2.5 - 0.15 and p[2] <= 2.0 - 0.15, f"crossed the wall at {p}"
            crossings += 1
    assert crossings == 1
    # Ends within the stand-off of the crate, outside the inflated obstacle, and stays away from the true walls.
    d_box = np.linalg.norm(np.maximum(np.maximum(lo - r.goal, r.goal - hi), 0))
    assert d_box <= door_planner.config.standoff_m + 1e-9
    dense = np.concatenate([a + np.linspace(0, 1, 50)[:, None] * (b - a) for a, b in zip(w[:-1], w[1:])])
    assert door.distance_to_solids(dense).min() >= 0.15 - 0.05       # radius minus half a voxel
    assert r.to_json()["planner"] == "PRM" and not r.start_snapped and r.reason is None


@pytest.mark.parametrize("case", ["door", "pillar_stool", "pillar_across"])
def test_path_length_close_to_grid_astar(case, door, door_planner, pillar, pillar_planner):
    if case == "door":
        planner, start, (lo, hi) = door_planner, door.cameras_xyz[0], door.objects["crate"]
    elif case == "pillar_stool":
        planner, start, (lo, hi) = pillar_planner, np.array([0.8, 2.0, 0.6]), pillar.objects["stool"]
    else:
        planner, start, (lo, hi) = pillar_planner, np.array([1.0, 2.0, 1.5]), (np.array([4.2, 1.9, 1.4]), np.array([4.4, 2.1, 1.6]))
    r = planner.plan(start, lo, hi, time_limit_s=0.5)
    assert_collision_free(planner, r)
    ref = planner.astar_length_m(r.start, r.goal)
    assert np.isfinite(ref)
    assert r.length_m <= 1.2 * ref, f"PRM {r.length_m:.2f} m vs grid A* {ref:.2f} m"


def test_path_around_the_pillar_never_enters_it(pillar, pillar_planner):
    r = pillar_planner.plan(np.array([1.0, 2.0, 1.0]), np.array([3.9, 1.9, 0.9]), np.array([4.1, 2.1, 1.1]), time_limit_s=0.5)
    assert_collision_free(pillar_planner, r)
    w = r.waypoints
    dense = np.concatenate([a + np.linspace(0, 1, 100)[:, None] * (b - a) for a, b in zip(w[:-1], w[1:])])
    inside = np.all((dense[:, :2] > [2.2 - 0.15, 1.7 - 0.15]) & (dense[:, :2] < [2.8 + 0.15, 2.3 + 0.15]), axis=1)
    assert not inside.any()


def test_sealed_room_is_unreachable_with_a_clear_reason():
    sc = sealed_room(spacing_m=0.05)
    lo, hi = sc.objects["safe"]
    # Everything observed: the closet's inside is free but not connected to the start.
    p = build(sc, cameras=False)
    r = p.plan(sc.cameras_xyz[0], lo, hi, time_limit_s=0.3)
    assert not r.ok and "unreachable" in r.reason and r.to_json() is None
    assert r.waypoints.shape == (0, 3)
    # Carved from the cameras: no camera saw inside, so there is no known free space near the safe.
    p2 = build(sc)
    r2 = p2.plan(sc.cameras_xyz[0], lo, hi, time_limit_s=0.3)
    assert not r2.ok and r2.reason.startswith("no free space near goal")


def test_blocked_start_is_snapped_and_reported(pillar, pillar_planner):
    inside_pillar = np.array([2.5, 2.0, 1.0])
    r = pillar_planner.plan(inside_pillar, *pillar.objects["stool"], time_limit_s=0.5)
    assert_collision_free(pillar_planner, r)
    assert r.start_snapped and 0.3 < r.start_snap_m <= pillar_planner.config.max_snap_m
    assert np.linalg.norm(r.start - inside_pillar) == pytest.approx(r.start_snap_m)
    assert pillar_planner.is_valid(r.start[None])[0]


def test_blocked_start_without_free_space_nearby_and_outside_start(pillar):
    p = build(pillar, config=PlannerConfig(resolution_m=0.1, roadmap_time_s=0.2, max_snap_m=0.2))
    r = p.plan(np.array([2.5, 2.0, 1.0]), *pillar.objects["stool"], time_limit_s=0.2)
    assert not r.ok and r.reason.startswith("no free space near start")
    r = p.plan(np.array([50.0, 2.0, 1.0]), *pillar.objects["stool"], time_limit_s=0.2)
    assert not r.ok and r.reason == "start outside map bounds"


def test_ground_robot_stays_on_the_floor_band(door):
    robot = RobotModel.ground(radius_m=0.2, z_min_m=0.05, z_max_m=1.5)
    p = build(door, robot=robot)
    assert abs(p.floor_z_m) < 0.05, p.floor_z_m          # the floor sheet is at z = 0
    lo, hi = door.objects["crate"]
    r = p.plan(np.array([1.0, 1.0, 1.2]), lo, hi, time_limit_s=0.8)
    assert_collision_free(p, r)
    z = r.waypoints[:, 2]
    assert np.all(z >= p.floor_z_m + robot.z_min_m - 1e-9) and np.all(z <= p.floor_z_m + robot.z_max_m)
    assert np.ptp(z) == 0.0
    # Through the door (a ground robot cannot go over the 2 m high door lintel anyway; make sure it used the door).
    w = r.waypoints
    for a, b in zip(w[:-1], w[1:]):
        if (a[0] - 3.0) * (b[0] - 3.0) < 0:
            y = a[1] + (b[1] - a[1]) * (3.0 - a[0]) / (b[0] - a[0])
            assert 1.5 + 0.2 <= y <= 2.5 - 0.2
    ref = p.astar_length_m(r.start, r.goal)
    assert r.length_m <= 1.2 * ref


def test_ground_robot_blocked_by_a_low_obstacle_an_aerial_robot_flies_over():
    # A 0.5 m high barrier across the whole room: the ground robot cannot pass, the aerial one flies over it.
    sc = door_room(spacing_m=0.05, door_y=(0.0, 4.0))
    lo, hi = sc.objects["crate"]
    bar = np.stack(np.meshgrid(np.arange(2.97, 3.05, 0.05), np.arange(0.0, 4.0, 0.05), np.arange(0.0, 0.5, 0.05),
                               indexing="ij"), -1).reshape(-1, 3)
    means = np.concatenate([sc.means, bar.astype(np.float32)])
    opac = np.concatenate([sc.opacities, np.full(len(bar), 0.9, np.float32)])
    ground = Planner.from_points(means, opac, sc.bounds_min, sc.bounds_max, camera_xyz=sc.cameras_xyz,
                                 robot=RobotModel.ground(), config=FAST)
    r = ground.plan(np.array([1.0, 1.0, 0.0]), lo, hi, time_limit_s=0.3)
    assert not r.ok and "unreachable" in r.reason
    aerial = ground.with_robot(RobotModel.aerial())
    r2 = aerial.plan(np.array([1.0, 1.0, 1.2]), lo, hi, time_limit_s=0.5)
    assert_collision_free(aerial, r2)


def test_roadmap_is_built_once_and_reused_by_later_queries(pillar, monkeypatch):
    # Reuse is asserted by what happens, not by wall-clock ratios (those flake on a loaded CI machine).
    p = build(pillar, config=PlannerConfig(resolution_m=0.1, roadmap_time_s=0.5, seed=5))
    lo, hi = pillar.objects["stool"]
    assert p.roadmap_size == (0, 0)
    r1 = p.plan(np.array([0.8, 2.0, 1.0]), lo, hi, time_limit_s=0.5)
    n1 = p.roadmap_size[0]
    assert r1.ok and n1 > 0 and p.roadmap_build_s is not None

    def no_rebuild(time_s):
        raise AssertionError("the roadmap was rebuilt for the second query")

    monkeypatch.setattr(p, "_build_roadmap", no_rebuild)
    r2 = p.plan(np.array([0.8, 1.0, 1.0]), lo, hi, time_limit_s=0.5)
    assert r2.ok
    assert p.roadmap_size[0] >= n1            # the roadmap was kept (start/goal milestones only add to it)


def test_to_json_matches_the_contract_path_schema(door_planner, door):
    import jsonschema

    schema = json.load(open(__import__("pathlib").Path(__file__).resolve().parents[2] / "schemas" / "query_reply.schema.json"))
    r = door_planner.plan(None, *door.objects["crate"], time_limit_s=0.5)   # default start: the first camera
    assert r.ok and np.allclose(r.start, door.cameras_xyz[0])
    path = json.loads(json.dumps(r.to_json()))
    jsonschema.validate(path, {"$defs": schema["$defs"], "$ref": "#/$defs/path"})
    assert path["length_m"] == pytest.approx(np.linalg.norm(np.diff(r.waypoints, axis=0), axis=1).sum())
    assert isinstance(r, PlanResult)
    with pytest.raises(Exception):
        r.ok = False                              # frozen


def test_pickled_planner_plans_in_another_process_state(pillar, pillar_planner):
    clone = pickle.loads(pickle.dumps(pillar_planner))
    assert clone.roadmap_size == (0, 0)           # OMPL state is rebuilt, not pickled
    np.testing.assert_array_equal(clone.valid, pillar_planner.valid)
    r = clone.plan(np.array([0.8, 2.0, 1.0]), *pillar.objects["stool"], time_limit_s=0.5)
    assert_collision_free(clone, r)


def test_from_map_uses_splats_and_camera_poses(pillar):
    poses = np.tile(np.eye(4), (len(pillar.cameras_xyz), 1, 1))
    poses[:, :3, 3] = pillar.cameras_xyz
    fake = SimpleNamespace(
        splats=SimpleNamespace(means=pillar.means, opacities=pillar.opacities),
        keyframes=[SimpleNamespace(id=i, world_from_camera=poses[i]) for i in range(0, len(poses), 2)],
        frame_poses=lambda: (np.arange(len(poses)) * 10, poses))
    p = Planner.from_map(fake, robot=RobotModel.aerial(), config=FAST)
    np.testing.assert_allclose(p.first_camera_xyz, pillar.cameras_xyz[0])
    # Same as building from the arrays with bounds from the data and the same camera positions.
    ref = Planner.from_points(pillar.means, pillar.opacities, camera_xyz=pillar.cameras_xyz, config=FAST)
    np.testing.assert_array_equal(p.bounds_min, ref.bounds_min)
    np.testing.assert_array_equal(p.occupied, ref.occupied)
    np.testing.assert_array_equal(p.observed, ref.observed)
    assert p.bounds_min[0] == pytest.approx(pillar.means[:, 0].min() - FAST.padding_m, abs=1e-6)
    r = p.plan(None, *pillar.objects["stool"], time_limit_s=0.5)
    assert_collision_free(p, r)


def test_render_plan_png_draws_the_path(tmp_path, door_planner, door):
    r = door_planner.plan(door.cameras_xyz[0], *door.objects["crate"], time_limit_s=0.5)
    out = tmp_path / "plan.png"
    img = render_plan_png(door_planner, r, out, goal_box=door.objects["crate"])
    back = np.asarray(Image.open(out).convert("RGB"))
    assert back.shape == img.shape and back.shape[0] >= 200
    red = (back[..., 0] > 200) & (back[..., 1] < 40) & (back[..., 2] < 40)
    assert red.sum() > 50


def test_bad_input_raises_named_errors(door_planner, door):
    lo, hi = door.objects["crate"]
    with pytest.raises(PlannerInputError, match="goal box"):
        door_planner.plan(door.cameras_xyz[0], hi, lo)
    with pytest.raises(PlannerInputError, match="start_xyz"):
        door_planner.plan([1.0, float("nan"), 1.0], lo, hi)
    with pytest.raises(PlannerInputError, match="means"):
        Planner.from_points(np.zeros((5, 2)), np.ones(5))
    with pytest.raises(PlannerInputError, match="opacities"):
        Planner.from_points(np.zeros((5, 3)), np.ones(4))
    with pytest.raises(PlannerInputError, match="RobotModel"):
        RobotModel.ground(z_min_m=1.0, z_max_m=0.5)


def test_astar_fallback_when_the_roadmap_misses(door):
    """A PRM that finds nothing in time (stubbed to time out) on a connected map: the grid A* path answers."""
    from dataclasses import replace

    from ompl import base as ob

    lo, hi = door.objects["crate"]
    p = build(door)
    p.build_roadmap(0.05)
    real = p._ompl["prm"]

    class TimesOut:
        def clearQuery(self):
            real.clearQuery()

        def solve(self, ptc):
            return ob.PlannerStatus.TIMEOUT

    p._ompl["prm"] = TimesOut()
    p.config = replace(p.config, astar_fallback=False)
    r = p.plan(door.cameras_xyz[0], lo, hi, time_limit_s=0.05)
    assert not r.ok and "within time limit" in r.reason
    p.config = replace(p.config, astar_fallback=True)
    r = p.plan(door.cameras_xyz[0], lo, hi, time_limit_s=0.05)
    assert r.ok and r.planner == "A*" and r.to_json()["planner"] == "A*"
    assert_collision_free(p, r)
    assert r.length_m <= 1.2 * p.astar_length_m(r.start, r.goal)


def test_segment_shortcut_agrees_with_the_exact_traversal(pillar_planner):
    """The O(1) clearance shortcut never calls a segment free that the exact voxel walk rejects."""
    from planner._grid import segment_is_free

    p = pillar_planner
    rng = np.random.default_rng(4)
    pts = p.grid.centre_of(np.argwhere(p.valid))
    a = pts[rng.integers(0, len(pts), 400)] + rng.uniform(-0.05, 0.05, (400, 3))
    b = a + rng.normal(0.0, 0.6, (400, 3))
    agree = [p.segment_is_free(x, y) == segment_is_free(p.grid, p.valid, x, y) for x, y in zip(a, b)]
    assert all(agree)


def _write_keyframe_map(mapstore, path, scene, poses, *, solids=None, w=32, h=24, f=18.0):
    """A mapstore map whose keyframes see `solids` (default the scene's) by exact ray casting; splats = the scene's."""
    from ._depth import render_depth

    n = len(scene.means)
    splats = mapstore.Splats(means=scene.means, log_scales=np.full((n, 1), np.log(0.02), np.float32),
                             rotations=np.tile(np.array([1, 0, 0, 0], np.float32), (n, 1)),
                             colors=np.full((n, 3), 0.5, np.float32), opacities=scene.opacities,
                             object_ids=np.zeros(n, np.int32))
    intr = mapstore.Intrinsics(fx=f, fy=f, cx=(w - 1) / 2, cy=(h - 1) / 2, width=w, height=h)
    with mapstore.MapWriter.create(path, intrinsics=intr) as wr:
        for i, pose in enumerate(poses):
            d = render_depth(scene.solids if solids is None else solids, pose, f, f, (w - 1) / 2, (h - 1) / 2, w, h)
            wr.add_keyframe(frame_index=i, stamp_ns=i * 10, world_from_camera=pose,
                            rgb=np.zeros((h, w, 3), np.uint8), depth_m=d)
        wr.set_frame_poses(np.arange(len(poses)) * 10, np.asarray(poses))
        wr.set_splats(splats)
    return mapstore.open_map(path)


def test_from_real_mapstore_map_carves_from_keyframe_depth(tmp_path, pillar):
    """A map written with mapstore.MapWriter: observed space comes from its keyframes' depth images."""
    import mapstore
    if not hasattr(mapstore, "MapWriter"):
        pytest.skip("mapstore.MapWriter not available yet")
    from ._depth import look_at

    cams = pillar.cameras_xyz
    poses = np.stack([look_at(c, (2.5, 2.0, 0.6)) for c in cams])
    m = _write_keyframe_map(mapstore, tmp_path / "m", pillar, poses)
    p = Planner.from_map(m, robot=RobotModel.aerial(), config=FAST)
    np.testing.assert_allclose(p.first_camera_xyz, cams[0])
    omni = Planner.from_points(pillar.means, pillar.opacities, camera_xyz=cams, config=FAST)
    # Splat occupancy is kept; the keyframes' depth hits (surfaces they saw) add to it, never inside free space.
    assert not (omni.occupied & ~p.occupied).any()
    assert (p.occupied & ~omni.occupied).sum() < 0.2 * omni.occupied.sum()
    # Depth carving sees less than omnidirectional rays to every occupied voxel (the cameras face the pillar).
    assert 0 < p.observed.sum() < omni.observed.sum()
    r = p.plan(None, *pillar.objects["stool"], time_limit_s=0.5)
    assert_collision_free(p, r)
    w = r.waypoints
    dense = np.concatenate([a + np.linspace(0, 1, 50)[:, None] * (b - a) for a, b in zip(w[:-1], w[1:])])
    assert pillar.distance_to_solids(dense).min() >= 0.15 - 0.05
    # Without keyframe depth images (the old form), from_map still builds by ray carving.
    fake = SimpleNamespace(splats=m.splats, keyframes=m.keyframes, frame_poses=m.frame_poses)
    assert Planner.from_map(fake, config=FAST).observed.sum() > 0
    if hasattr(mapstore, "render_top_down"):
        try:
            mapstore.render_top_down(m, path_xyz=r.waypoints, out=tmp_path / "top.png")
        except getattr(mapstore, "RenderUnavailableError", ()) as e:
            pytest.skip(f"mapstore renderer unavailable: {e}")
        assert (tmp_path / "top.png").stat().st_size > 0


def test_ground_robot_on_a_keyframe_map_avoids_furniture_no_camera_saw(tmp_path):
    """Cameras at 1.2 m looking down along both halves of the door room: the ground robot plans over the floor they
    saw, through the door, to the crate, and never over a box none of them saw (it has no splats either)."""
    import mapstore
    if not hasattr(mapstore, "MapWriter"):
        pytest.skip("mapstore.MapWriter not available yet")
    from ._depth import look_at

    sc = door_room(spacing_m=0.05)
    hidden = ((0.3, 3.2), (1.0, 3.9))          # xy box in the near corner, behind every camera
    unseen_box = (np.array([*hidden[0], 0.0]), np.array([*hidden[1], 0.5]))
    solids = sc.solids + [unseen_box]
    cams = [((0.8, 1.0, 1.2), (2.5, 1.0, 0.0)), ((1.0, 2.0, 1.2), (3.0, 2.0, 0.0)), ((1.5, 2.8, 1.2), (2.5, 0.5, 0.0)),
            ((2.5, 2.0, 1.2), (4.5, 2.0, 0.0)), ((3.5, 2.0, 1.2), (5.0, 1.0, 0.0)), ((3.5, 3.0, 1.2), (5.0, 1.5, 0.0)),
            ((4.0, 3.2, 1.2), (5.5, 0.5, 0.0)), ((2.5, 3.2, 1.2), (1.0, 0.5, 0.0)), ((1.5, 0.5, 1.2), (2.5, 2.5, 0.0))]
    poses = np.stack([look_at(c, t) for c, t in cams])
    m = _write_keyframe_map(mapstore, tmp_path / "m", sc, poses, solids=solids, w=40, h=30, f=24.0)
    for pose in poses:        # the box really is out of every view
        pc = (np.array([[0.65, 3.55, 0.25]]) - pose[:3, 3]) @ pose[:3, :3]
        assert pc[0, 2] < 0 or abs(pc[0, 0] * 24.0 / pc[0, 2]) > 20 or abs(pc[0, 1] * 24.0 / pc[0, 2]) > 15
    robot = RobotModel.ground(radius_m=0.2, z_min_m=0.05, z_max_m=1.0)
    p = Planner.from_map(m, robot=robot, config=FAST)
    assert abs(p.floor_z_m) < 0.02
    assert p.floor_seen is not None and p.floor_seen.sum() > 200
    box_cells = p.grid.index_of(np.array([[0.65, 3.55]]))
    assert not p.valid[tuple(box_cells[0])]
    lo, hi = sc.objects["crate"]
    r = p.plan(np.array([1.2, 1.5, 0.0]), lo, hi, time_limit_s=0.8)
    assert_collision_free(p, r)
    w = r.waypoints
    dense = np.concatenate([a + np.linspace(0, 1, 100)[:, None] * (b - a) for a, b in zip(w[:-1], w[1:])])
    col = np.concatenate([np.c_[dense[:, :2], np.full(len(dense), z)] for z in np.linspace(0.05, 1.0, 5)])
    from planner.testing import Scene

    gt = Scene("gt", sc.means, sc.opacities, sc.cameras_xyz, sc.bounds_min, sc.bounds_max, solids=solids)
    assert gt.distance_to_solids(col, skip_floor=True).min() >= 0.2 - 0.05
    # A path into the unseen corner is refused: nothing there was seen free.
    r2 = p.plan(np.array([1.2, 1.5, 0.0]), np.array([0.3, 3.4, 0.0]), np.array([0.5, 3.6, 0.3]), time_limit_s=0.3)
    assert not r2.ok


def test_wide_keyframes_are_min_pooled_with_matching_intrinsics(pillar):
    """Keyframes wider than 320 px are min-pooled (a block's nearest depth, 0 if any pixel is invalid) and the
    intrinsics follow: a pooled pixel back-projects onto the same surface the full-resolution image saw."""
    from planner._occupancy import _keyframe_depths_of

    from ._depth import look_at, render_depth

    w, h, f = 656, 40, 300.0
    intr = SimpleNamespace(fx=f, fy=f, cx=(w - 1) / 2, cy=(h - 1) / 2, width=w, height=h)
    pose = look_at((0.8, 2.0, 1.2), (2.5, 2.0, 1.0))
    full = render_depth(pillar.solids, pose, f, f, intr.cx, intr.cy, w, h)
    full[5, 7] = 0.0
    fake = SimpleNamespace(keyframes=[SimpleNamespace(id=0, world_from_camera=pose)],
                           keyframe_depth=lambda k: full)
    images, poses, cam = _keyframe_depths_of(fake, intr, 10)
    assert images.shape == (1, h // 3, w // 3) and cam.fx == pytest.approx(f / 3)
    d = images[0]
    assert d[5 // 3, 7 // 3] == 0.0
    assert d[3, 100] == full[9:12, 300:303].min()
    # The pooled pixel centre (u', v') back-projected with the pooled intrinsics is the full-res block centre.
    u, v = 100, 3
    x_cam = (u - cam.cx) / cam.fx
    assert x_cam == pytest.approx((3 * u + 1 - intr.cx) / f)
    assert (v - cam.cy) / cam.fy == pytest.approx((3 * v + 1 - intr.cy) / f)


def test_a_blocked_start_is_not_snapped_into_a_pocket(pillar, pillar_planner):
    # A solid 1 m cube in the room with a sealed cavity at its centre just big enough for one valid voxel; the start
    # is blocked, one voxel beside it. The nearest valid voxel is the pocket, from which no goal is reachable: the
    # start must snap out of the cube into the room instead.
    p = pillar_planner
    g = p.grid3
    c = g.index_of(np.array([[1.2, 3.3, 1.4]]))[0]
    k = int(np.ceil(p.inflation_m / g.resolution_m)) - 1   # cavity half-width: only its centre clears the robot
    half = k + 3                                            # walls 3 voxels thick
    occupied, observed = p.occupied.copy(), p.observed.copy()
    assert p.valid[tuple(c)]                                # free room space before the cube goes in
    occupied[tuple(slice(i - half, i + half + 1) for i in c)] = True
    cavity = tuple(slice(i - k, i + k + 1) for i in c)
    occupied[cavity], observed[cavity] = False, True
    pocketed = Planner(Occupancy(grid3=g, occupied=occupied, observed=observed, first_camera_xyz=p.first_camera_xyz,
                                 config=p.config), robot=p.robot)
    assert pocketed.is_valid(g.centre_of(c[None]))[0]       # the pocket is there, one voxel from the start
    start = g.centre_of(c[None])[0] + np.array([g.resolution_m, 0.0, 0.0])
    assert not pocketed.is_valid(start[None])[0]
    r = pocketed.plan(start, *pillar.objects["stool"], time_limit_s=0.5)
    assert r.ok, r.reason
    assert r.start_snapped and r.start_snap_m > half * g.resolution_m    # out of the cube, not into the pocket
    assert_collision_free(pocketed, r)
