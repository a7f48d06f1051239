"""One robot-independent Occupancy serves several robots exactly as building each planner from scratch would."""
import pickle

import numpy as np
import pytest

from planner import Occupancy, Planner, PlannerConfig, PlannerInputError, RobotModel
from planner.testing import door_room, pillar_room

from .test_planner import FAST, _write_keyframe_map, assert_collision_free

GROUND = RobotModel.ground(radius_m=0.2, z_min_m=0.05, z_max_m=1.0)
AERIAL = RobotModel.aerial(radius_m=0.15)


def assert_same_planner(a: Planner, b: Planner) -> None:
    """The configuration space two planners plan in is the same, voxel for voxel."""
    assert a.floor_z_m == b.floor_z_m
    np.testing.assert_array_equal(a.grid.origin, b.grid.origin)
    assert a.grid.shape == b.grid.shape and a.inflation_m == b.inflation_m
    for name in ("occupied", "observed", "valid", "components"):
        np.testing.assert_array_equal(getattr(a, name), getattr(b, name), err_msg=name)
    assert (a.floor_seen is None) == (b.floor_seen is None)
    if a.floor_seen is not None:
        np.testing.assert_array_equal(a.floor_seen, b.floor_seen)
    if a.robot.kind == "ground":
        assert a.band_layers == b.band_layers and a.waypoint_z_m == b.waypoint_z_m


def test_one_occupancy_serves_an_aerial_and_a_ground_robot():
    # A 0.5 m high barrier across the whole room (door_y spans the wall): the ground robot cannot pass it, the
    # aerial one flies over it; both plan over one occupancy, as if each had been built from the points.
    sc = door_room(spacing_m=0.05, door_y=(0.0, 4.0))
    bar = np.stack(np.meshgrid(np.arange(2.97, 3.05, 0.05), np.arange(0.0, 4.0, 0.05), np.arange(0.0, 0.5, 0.05),
                               indexing="ij"), -1).reshape(-1, 3)
    means = np.concatenate([sc.means, bar.astype(np.float32)])
    opac = np.concatenate([sc.opacities, np.full(len(bar), 0.9, np.float32)])
    occ = Occupancy.from_points(means, opac, sc.bounds_min, sc.bounds_max, camera_xyz=sc.cameras_xyz, config=FAST)
    lo, hi = sc.objects["crate"]
    for robot, start in ((GROUND, np.array([1.0, 1.0, 0.0])), (AERIAL, np.array([1.0, 1.0, 1.2]))):
        shared = Planner(occ, robot=robot)
        alone = Planner.from_points(means, opac, sc.bounds_min, sc.bounds_max, camera_xyz=sc.cameras_xyz,
                                    robot=robot, config=FAST)
        assert shared.occupancy is occ and shared.config is FAST
        assert_same_planner(shared, alone)
        assert shared.astar_length_m(start, 0.5 * (lo + hi)) == alone.astar_length_m(start, 0.5 * (lo + hi))
        r = shared.plan(start, lo, hi, time_limit_s=0.5)
        if robot.kind == "ground":
            # The centres' floor (the sheet's lattice lies at z = 0.015), not the occupied layer's centre (0.05).
            assert shared.floor_z_m == pytest.approx(0.015, abs=1e-6)
            assert not r.ok and "unreachable" in r.reason
        else:
            assert_collision_free(shared, r)
            assert r.waypoints[:, 2].max() > 0.5 + AERIAL.radius_m   # over the barrier


def test_one_keyframe_map_occupancy_serves_both_robots(tmp_path):
    """From a mapstore map: the depth images' floor, their floor cells and their carving are shared."""
    import mapstore
    from ._depth import look_at

    sc = pillar_room(spacing_m=0.05)
    poses = np.stack([look_at(c, (2.5, 2.0, 0.0)) for c in sc.cameras_xyz])
    m = _write_keyframe_map(mapstore, tmp_path / "m", sc, poses, w=40, h=30, f=24.0)
    occ = Occupancy.from_map(m, config=FAST)
    assert occ.floor_z_m is not None and abs(occ.floor_z_m) < 0.02
    assert occ.floor_seen is not None and occ.floor_seen.sum() > 100
    assert Planner(occ, robot=GROUND).floor_z_m == occ.floor_z_m != occ.centres_floor_z_m   # the depth floor
    for robot in (AERIAL, GROUND):
        assert_same_planner(Planner(occ, robot=robot), Planner.from_map(m, robot=robot, config=FAST))
    # with_robot keeps the occupancy (and the aerial planner's depth floor for the ground robot).
    ground = Planner(occ, robot=AERIAL).with_robot(GROUND)
    assert ground.occupancy is occ
    assert_same_planner(ground, Planner.from_map(m, robot=GROUND, config=FAST))


def test_occupancy_is_read_only_and_pickles(tmp_path):
    sc = pillar_room(spacing_m=0.05)
    occ = Occupancy.from_points(sc.means, sc.opacities, camera_xyz=sc.cameras_xyz, config=FAST)
    p = Planner(occ, robot=AERIAL)
    with pytest.raises(ValueError):
        p.occupied[0, 0, 0] = True                  # shared by every planner over it: not writable
    clone = pickle.loads(pickle.dumps(p))
    assert clone.occupancy is not occ
    with pytest.raises(ValueError):
        clone.observed[0, 0, 0] = False
    assert_same_planner(clone, p)
    back = pickle.loads(pickle.dumps(occ))
    assert back.centres_floor_z_m == occ.centres_floor_z_m and back.config == occ.config
    np.testing.assert_array_equal(back.first_camera_xyz, sc.cameras_xyz[0])


def test_bad_occupancy_and_planner_arguments_are_named():
    sc = pillar_room(spacing_m=0.05)
    occ = Occupancy.from_points(sc.means, sc.opacities, camera_xyz=sc.cameras_xyz, config=FAST)
    g = occ.grid3
    with pytest.raises(PlannerInputError, match=r"Occupancy.occupied: must have shape"):
        Occupancy(grid3=g, occupied=np.zeros((2, 2, 2), bool), observed=occ.observed)
    with pytest.raises(PlannerInputError, match=r"Occupancy.observed: must be a bool array"):
        Occupancy(grid3=g, occupied=occ.occupied, observed=occ.observed.astype(np.uint8))
    with pytest.raises(PlannerInputError, match=r"Occupancy.floor_seen"):
        Occupancy(grid3=g, occupied=occ.occupied, observed=occ.observed, floor_seen=occ.observed)
    with pytest.raises(PlannerInputError, match="floor_z_m"):
        Occupancy.from_points(sc.means, sc.opacities, floor_z_m=float("nan"))
    with pytest.raises(PlannerInputError, match=r"config.resolution_m: 0.05 m differs"):
        Planner(occ, robot=AERIAL, config=PlannerConfig(resolution_m=0.05))
    with pytest.raises(PlannerInputError, match="robot"):
        Planner(occ, robot="aerial")
    with pytest.raises(PlannerInputError, match="floor_z_m: must be a finite height"):
        Planner(occ, robot=GROUND, floor_z_m=float("inf"))
    # No centres and no floor: a ground robot is refused as from_points refuses it, an aerial one plans.
    empty = Occupancy.from_points(np.zeros((0, 3)), np.zeros(0), sc.bounds_min, sc.bounds_max, config=FAST)
    assert empty.centres_floor_z_m is None
    with pytest.raises(PlannerInputError, match="no Gaussians: cannot detect a floor"):
        Planner(empty, robot=GROUND)
    with pytest.raises(PlannerInputError, match="no Gaussians: cannot detect a floor"):
        Planner.from_points(np.zeros((0, 3)), np.zeros(0), sc.bounds_min, sc.bounds_max, robot=GROUND, config=FAST)
    assert Planner(empty, robot=AERIAL).valid.any()                       # nothing occupied, all observed
    assert Planner(empty, robot=RobotModel.ground(floor_z_m=0.0)).floor_z_m == 0.0


def test_ground_floor_is_one_rule_with_or_without_with_robot():
    """Without depth images the occupancy has no depth floor: a ground robot stands on the splat centres' floor
    whether its planner is built directly or derived from an aerial one."""
    sc = pillar_room(spacing_m=0.05)
    occ = Occupancy.from_points(sc.means, sc.opacities, camera_xyz=sc.cameras_xyz, config=FAST)
    assert occ.floor_z_m is None and occ.centres_floor_z_m is not None
    direct = Planner(occ, robot=GROUND)
    derived = Planner(occ, robot=AERIAL).with_robot(GROUND)
    assert direct.floor_z_m == derived.floor_z_m == occ.centres_floor_z_m
    assert_same_planner(direct, derived)
