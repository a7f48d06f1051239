"""Amodal box completion (mapper/fuse/_amodal.py): the floor from raw depth, resting on it, thin wall objects."""
from __future__ import annotations

import numpy as np
import pytest

from mapper.fuse._amodal import View, complete_boxes, floor_height, observed_points
from mapstore import invert_pose

W, H, F = 64, 48, 50.0


def _view(world_from_camera: np.ndarray, depth: np.ndarray) -> View:
    return View(depth.astype(np.float32), F, F, (W - 1) / 2, (H - 1) / 2, invert_pose(world_from_camera))


def _looking_down(x: float, y: float, height_m: float, floor_z: float) -> View:
    pose = np.eye(4)
    pose[:3, :3] = np.array([[1.0, 0, 0], [0, -1.0, 0], [0, 0, -1.0]])   # optical z = world -z
    pose[:3, 3] = (x, y, height_m)
    return _view(pose, np.full((H, W), height_m - floor_z))


def _looking_at_wall(distance_m: float) -> View:
    """A camera at 1.2 m looking along +y at a wall: its points spread over heights, no floor among them."""
    pose = np.eye(4)
    pose[:3, :3] = np.array([[1.0, 0, 0], [0, 0, 1.0], [0, -1.0, 0]])    # x right, y down = world -z, z = world +y
    pose[:3, 3] = (0.0, 0.0, 1.2)
    return _view(pose, np.full((H, W), distance_m))


def test_floor_height_is_the_densest_low_level_of_the_raw_depth():
    views = [_looking_down(0.0, 0.0, 2.0, 0.37), _looking_down(1.0, 0.5, 1.6, 0.37), _looking_at_wall(1.5)]
    assert floor_height(observed_points(views)) == pytest.approx(0.37, abs=0.005)


def test_no_floor_seen_gives_none():
    assert floor_height(observed_points([_looking_at_wall(1.5)])) is None
    assert floor_height(observed_points([])) is None


def _room_splats(floor_gaussians_z: float):
    """Room Gaussians: a floor patch away from the object (nobody saw the floor under it), fitted too deep as a
    SLAM map does, plus a wall; object 1's own Gaussians are the box's top."""
    rng = np.random.default_rng(0)
    floor = np.column_stack([rng.uniform(2.0, 3.0, 400), rng.uniform(2.0, 3.0, 400), np.full(400, floor_gaussians_z)])
    wall = np.column_stack([rng.uniform(0, 3, 400), np.full(400, 3.5), rng.uniform(0, 2.5, 400)])
    top = np.column_stack([rng.uniform(1.0, 1.5, 200), rng.uniform(1.0, 1.4, 200), np.full(200, 0.6)])
    means = np.concatenate([floor, wall, top])
    ids = np.concatenate([np.zeros(800, np.int64), np.ones(200, np.int64)])
    return means, ids


def test_a_table_top_grows_down_to_the_floor_and_not_to_the_biased_floor_gaussians():
    means, ids = _room_splats(-0.04)
    box = (np.array([1.0, 1.0, 0.55]), np.array([1.5, 1.4, 0.62]))
    [(lo, hi)] = complete_boxes([box], [1], means, ids, [], floor_z=0.0)
    assert lo[2] == pytest.approx(0.0)
    # without a known floor, growth runs on to the room's bottom: the biased Gaussians (the old behaviour)
    [(lo_old, _)] = complete_boxes([box], [1], means, ids, [])
    assert lo_old[2] < -0.02


def test_a_box_reaching_below_the_floor_is_cut_at_it():
    means, ids = _room_splats(-0.04)
    box = (np.array([2.0, 2.0, -0.05]), np.array([2.4, 2.4, 0.5]))
    [(lo, hi)] = complete_boxes([box], [1], means, ids, [], floor_z=0.0)
    assert lo[2] == pytest.approx(0.0) and hi[2] == pytest.approx(0.5)


def test_a_thin_object_on_a_wall_does_not_grow_down():
    means, ids = _room_splats(0.0)
    mirror = (np.array([1.0, 3.47, 0.8]), np.array([1.6, 3.5, 1.9]))     # 3 cm deep, hanging on the y = 3.5 wall
    [(lo, hi)] = complete_boxes([mirror], [1], means, ids, [], floor_z=0.0)
    assert lo[2] == pytest.approx(0.8)


def test_an_object_inside_another_box_still_grows_and_a_neighbour_box_still_stops_it():
    """A pillow lies inside the bed's box: the bed is no obstacle to completing it. A laptop's unseen underside
    is the desk's box below it: growth stops there."""
    means, ids = _room_splats(0.0)
    bed = (np.array([0.0, 0.0, 0.0]), np.array([2.0, 1.6, 0.9]))
    pillow = (np.array([0.35, 0.5, 0.5]), np.array([0.6, 1.0, 0.65]))   # its far part (x < 0.35) unseen
    [_, (lo, hi)] = complete_boxes([bed, pillow], [2, 1], means, ids, [], floor_z=0.0)
    assert lo[0] < 0.3
    desk = (np.array([2.5, 0.0, 0.0]), np.array([3.0, 0.6, 0.75]))
    laptop = (np.array([2.6, 0.1, 0.8]), np.array([2.9, 0.4, 0.95]))
    [_, (lo, hi)] = complete_boxes([desk, laptop], [2, 1], means, ids, [], floor_z=0.0)
    assert lo[2] >= 0.74


def test_top_cut_share_tells_a_view_that_ended_from_an_object_that_ended():
    from mapper.fuse._geometry import top_cut_share

    depth = np.full((20, 10), 3.0, np.float32)        # the wall behind
    mask = np.zeros((20, 10), bool)
    mask[8:, 2:8] = True
    depth[mask] = 2.0
    edge = dict(edge_rel=0.04, edge_abs_m=0.03)
    assert top_cut_share(mask, depth, **edge) == 0.0            # the wall shows above: its top is there
    assert top_cut_share(np.roll(mask, -8, axis=0), depth, **edge) == 1.0   # at the image's top row
    holes = depth.copy()
    holes[8:12, 2:8] = 0.0                                       # dark doors: no depth at the top
    assert top_cut_share(mask, holes, **edge) == 1.0
    occluded = depth.copy()
    occluded[5:8, 2:8] = 1.0                                     # a nearer thing hides its top
    assert top_cut_share(mask, occluded, **edge) == 1.0
    assert top_cut_share(np.zeros_like(mask), depth, **edge) == 0.0


def test_an_open_top_grows_up_to_seen_free_space_and_a_closed_one_does_not():
    # A wardrobe's front, seen below 1.5 m; a camera looking along +y at the wall behind it saw over its 2 m top.
    rng = np.random.default_rng(1)
    front = np.column_stack([rng.uniform(0.0, 1.0, 600), np.full(600, 1.0), rng.uniform(0.0, 1.5, 600)])
    wall = np.column_stack([rng.uniform(-1, 2, 800), np.full(800, 1.62), rng.uniform(0.0, 2.6, 800)])
    means = np.concatenate([front, wall])
    ids = np.concatenate([np.ones(600, np.int64), np.zeros(800, np.int64)])
    pose = np.eye(4)
    pose[:3, :3] = np.array([[1.0, 0, 0], [0, 0, 1.0], [0, -1.0, 0]])
    pose[:3, 3] = (0.5, -1.5, 2.3)
    depth = np.full((H, W), 3.12, np.float32)                   # rays to the wall at y = 1.62 ...
    rows = (np.arange(H) - (H - 1) / 2) / F * 3.12                # ... their world z: 2.3 - row offset * depth
    depth[(2.3 - rows) < 2.0, :] = 0.0                           # below 2 m: the wardrobe, no depth (dark doors)
    view = _view(pose, depth)
    box = (np.array([0.0, 1.0, 0.0]), np.array([1.0, 1.06, 1.5]))
    [(lo, hi)] = complete_boxes([box], [1], means, ids, [view], floor_z=0.0, open_top=[True])
    assert hi[2] == pytest.approx(2.0, abs=0.06)
    [(lo, hi)] = complete_boxes([box], [1], means, ids, [view], floor_z=0.0, open_top=[False])
    assert hi[2] == pytest.approx(1.5)


def _floor_and_wall(rng, n: int = 1500):
    """Room Gaussians: a floor at z = 0 over [-1, 3] x [0, 3] and a wall at y = 0."""
    floor = np.column_stack([rng.uniform(-1, 3, n), rng.uniform(0, 3, n), np.zeros(n)])
    wall = np.column_stack([rng.uniform(-1, 3, n), np.zeros(n), rng.uniform(0, 2.5, n)])
    return np.concatenate([floor, wall])


def test_a_rug_on_the_floor_keeps_a_box_from_the_floor_to_its_top():
    # A 1 cm rug: its fused surface is one level, 1 cm over the floor; the room's percentile bottom is the floor.
    rng = np.random.default_rng(2)
    rug = np.column_stack([rng.uniform(1.0, 2.2, 800), rng.uniform(1.0, 2.4, 800), np.full(800, 0.0098)])
    means = np.concatenate([_floor_and_wall(rng), rug])
    ids = np.concatenate([np.zeros(3000, np.int64), np.ones(800, np.int64)])
    box = (np.array([1.0, 1.0, 0.0096]), np.array([2.2, 2.4, 0.0104]))
    [(lo, hi)] = complete_boxes([box], [1], means, ids, [], floor_z=0.0)
    assert lo[2] == pytest.approx(0.0) and hi[2] == pytest.approx(0.0104)
    from queryd._eval import box_iou

    assert box_iou(lo, hi, np.array([1.0, 1.0, 0.0]), np.array([2.2, 2.4, 0.01])) > 0.8


def test_a_cabinet_seen_from_the_front_under_its_countertop_reaches_the_wall_and_a_bin_does_not():
    rng = np.random.default_rng(3)
    room = _floor_and_wall(rng)
    top = np.column_stack([rng.uniform(0.0, 1.2, 800), rng.uniform(0.0, 0.64, 800), np.full(800, 0.88)])
    front = np.column_stack([rng.uniform(0.1, 0.7, 500), np.full(500, 0.6), rng.uniform(0.0, 0.84, 500)])
    means = np.concatenate([room, top, front])
    ids = np.concatenate([np.zeros(len(room), np.int64), np.full(800, 2), np.ones(500, np.int64)])
    cabinet = (np.array([0.1, 0.58, 0.0]), np.array([0.7, 0.6, 0.84]))    # its front face only
    [(lo, hi)] = complete_boxes([cabinet], [1], means, ids, [], floor_z=0.0)
    assert lo[1] <= 0.1                     # the depth behind the front, to the wall (was 0.48: the side limit)
    assert lo[0] == pytest.approx(0.0) and hi[0] == pytest.approx(0.8)    # along the row: the side limit only
    assert hi[2] == pytest.approx(0.84) and lo[2] == pytest.approx(0.0)
    # A trash bin 0.6 m in front of the same wall with nothing over it stays a near-front box: short things stand
    # free as often as against a wall.
    bin_front = np.column_stack([rng.uniform(2.0, 2.3, 300), np.full(300, 0.6), rng.uniform(0.0, 0.4, 300)])
    means = np.concatenate([room, bin_front])
    ids = np.concatenate([np.zeros(len(room), np.int64), np.ones(300, np.int64)])
    trash = (np.array([2.0, 0.58, 0.0]), np.array([2.3, 0.6, 0.4]))
    [(lo, hi)] = complete_boxes([trash], [1], means, ids, [], floor_z=0.0)
    assert lo[1] >= 0.58 - 0.10 - 1e-6


def test_an_open_top_in_a_turned_room_grows_up_over_what_it_fills_not_over_its_box():
    """A wall cabinet turned 45 deg off the axes: it fills the half of its axis-aligned box behind the diagonal
    x + y = 0.6; the other half is room in front of it, which a camera saw through (free) at every height. Only
    the filled columns decide how far its cut top goes up: to the ceiling over it at 2.2 m."""
    rng = np.random.default_rng(4)
    ceiling = np.column_stack([rng.uniform(-1, 2, 3000), rng.uniform(-1, 2, 3000), np.full(3000, 2.2)])
    floor = np.column_stack([rng.uniform(-1, 2, 1000), rng.uniform(-1, 2, 1000), np.zeros(1000)])
    u = rng.uniform(0, 0.6, 400)
    face = np.column_stack([u, 0.6 - u, rng.uniform(1.45, 1.8, 400)])       # its seen front, on the diagonal
    means = np.concatenate([ceiling, floor, face])
    ids = np.concatenate([np.zeros(4000, np.int64), np.ones(400, np.int64)])
    n, f, h = 20, 10.0, 3.0
    pose = np.eye(4)
    pose[:3, :3] = np.array([[1.0, 0, 0], [0, -1.0, 0], [0, 0, -1.0]])         # looking straight down
    pose[:3, 3] = (0.3, 0.3, h)
    px = (np.arange(n) - (n - 1) / 2) / f * h
    x, y = 0.3 + px[None, :], 0.3 - px[:, None]
    depth = np.where(x + y < 0.6, h, 0.0).astype(np.float32)                   # the floor in front; none behind
    view = View(depth, f, f, (n - 1) / 2, (n - 1) / 2, invert_pose(pose))
    box = (np.array([0.0, 0.0, 1.45]), np.array([0.6, 0.6, 1.8]))
    [(lo, hi)] = complete_boxes([box], [1], means, ids, [view], floor_z=0.0, open_top=[True])
    assert hi[2] == pytest.approx(2.2, abs=0.07)     # was 1.8: the seen-free half of its box stopped it
    [(lo, hi)] = complete_boxes([box], [1], means, ids, [view], floor_z=0.0, open_top=[False])
    assert hi[2] == pytest.approx(1.8)


def test_a_chair_pushed_under_a_desk_grows_down_to_the_floor_past_the_desk_box():
    """An office chair seen from above: its seat and back (the base in the seat's shadow). Its seat is pushed
    under the desk, whose box the slabs under the seat fall in; the desk is beside it, not what it stands on."""
    means, ids = _room_splats(0.0)
    desk = (np.array([0.0, 0.0, 0.0]), np.array([0.6, 0.6, 0.75]))
    chair = (np.array([0.3, 0.2, 0.45]), np.array([0.8, 0.5, 1.1]))
    [_, (lo, hi)] = complete_boxes([desk, chair], [2, 1], means, ids, [], floor_z=0.0)
    assert lo[2] == pytest.approx(0.0)      # was 0.45: stopped "inside" the desk's box


def test_the_floor_of_a_drifting_map_is_its_floor_and_not_a_rug_on_it():
    """SLAM drift spreads the floor's points over 4 cm; a large rug's top is one dense level 1.6 cm up."""
    rng = np.random.default_rng(5)
    floor = np.column_stack([rng.uniform(0, 6, (30000, 2)), rng.uniform(-0.02, 0.02, 30000)])
    rug = np.column_stack([rng.uniform(1, 3, (8000, 2)), rng.normal(0.016, 0.001, 8000)])
    rest = np.column_stack([rng.uniform(0, 6, (200000, 2)), rng.uniform(0.3, 2.5, 200000)])
    assert floor_height(np.concatenate([floor, rug, rest])) == pytest.approx(0.0, abs=0.009)   # was 0.016


def test_unlabelled_splats_just_behind_a_front_are_its_own_surface_not_a_wall():
    """A SLAM map's Gaussians settle a few cm behind the surface they show, and some carry no id: the cabinet
    front's unlabelled splats 3 cm behind it do not stop its depth there; the wall 60 cm behind does."""
    rng = np.random.default_rng(6)
    room = _floor_and_wall(rng)
    top = np.column_stack([rng.uniform(0.0, 1.2, 800), rng.uniform(0.0, 0.64, 800), np.full(800, 0.88)])
    front = np.column_stack([rng.uniform(0.1, 0.7, 500), np.full(500, 0.6), rng.uniform(0.0, 0.84, 500)])
    behind = np.column_stack([rng.uniform(0.1, 0.7, 150), np.full(150, 0.57), rng.uniform(0.0, 0.84, 150)])
    means = np.concatenate([room, top, front, behind])
    ids = np.concatenate([np.zeros(len(room), np.int64), np.full(800, 2), np.ones(500, np.int64),
                          np.zeros(150, np.int64)])
    cabinet = (np.array([0.1, 0.58, 0.0]), np.array([0.7, 0.6, 0.84]))
    [(lo, hi)] = complete_boxes([cabinet], [1], means, ids, [], floor_z=0.0)
    assert lo[1] <= 0.1                     # was 0.58: stopped at once by the splats behind its face


def _side_view(height_m: float) -> View:
    """A camera at (1.25, -1.0, height_m) looking along +y at the y = 3.5 wall: its rays cross the room beneath
    and beside the objects up to the wall."""
    pose = np.eye(4)
    pose[:3, :3] = np.array([[1.0, 0, 0], [0, 0, 1.0], [0, -1.0, 0]])    # x right, y down = world -z, z = world +y
    pose[:3, 3] = (1.25, -1.0, height_m)
    return _view(pose, np.full((H, W), 4.5))


def _legged(body_lo_z: float, body_hi_z: float, *, feet: bool):
    """Room splats plus object 1's body over x 1.0-1.5, y 1.0-1.4 between the given heights and, with feet,
    unlabelled Gaussians of four legs at its corners (a SLAM map's splats of legs the masks missed)."""
    rng = np.random.default_rng(7)
    means, ids = _room_splats(0.0)
    means, ids = means[ids == 0], ids[ids == 0]
    body = np.column_stack([rng.uniform(1.0, 1.5, 300), rng.uniform(1.0, 1.4, 300),
                            rng.uniform(body_lo_z, body_hi_z, 300)])
    parts, part_ids = [means, body], [ids, np.ones(300, np.int64)]
    if feet:
        legs = np.concatenate([np.column_stack([np.full(20, x), np.full(20, y), np.linspace(0.0, body_lo_z, 20)])
                               for x in (1.01, 1.49) for y in (1.01, 1.39)])
        parts.append(legs)
        part_ids.append(np.zeros(len(legs), np.int64))
    return np.concatenate(parts), np.concatenate(part_ids)


@pytest.mark.parametrize("what, body_lo_z, body_hi_z", [("a chair seen above its seat", 0.45, 0.93),
                                                        ("a filing cabinet on feet", 0.15, 1.3)])
def test_furniture_on_legs_the_masks_missed_reaches_the_floor(what, body_lo_z, body_hi_z):
    """Rays pass under the body between its legs (seen free), and nothing but its legs' unlabelled splats stands
    there: it stands on the floor, on legs."""
    means, ids = _legged(body_lo_z, body_hi_z, feet=True)
    box = (np.array([1.0, 1.0, body_lo_z]), np.array([1.5, 1.4, body_hi_z]))
    why = []
    [(lo, hi)] = complete_boxes([box], [1], means, ids, [_side_view(0.3)], floor_z=0.0, explain=why)
    assert lo[2] == pytest.approx(0.0), what          # was body_lo_z: stopped by the free space under it
    assert why[0]["-z"] == "legs"
    assert hi[2] == pytest.approx(body_hi_z)


def test_what_hangs_high_or_lies_on_another_object_does_not_grow_legs():
    """A wall cabinet 1.45 m up is mounted, not standing; a pillow over a couch seat (a seen gap between them)
    lies on the couch. Both keep their seen bottoms."""
    means, ids = _legged(1.45, 2.0, feet=False)
    cabinet = (np.array([1.0, 1.0, 1.45]), np.array([1.5, 1.4, 2.0]))
    [(lo, _)] = complete_boxes([cabinet], [1], means, ids, [_side_view(1.2)], floor_z=0.0)
    assert lo[2] == pytest.approx(1.45)
    means, ids = _legged(0.5, 0.8, feet=False)
    couch = (np.array([0.9, 0.9, 0.0]), np.array([1.6, 1.5, 0.42]))
    pillow = (np.array([1.0, 1.0, 0.5]), np.array([1.5, 1.4, 0.8]))
    [_, (lo, _)] = complete_boxes([couch, pillow], [2, 1], means, ids, [_side_view(0.46)], floor_z=0.0)
    assert lo[2] == pytest.approx(0.5)
