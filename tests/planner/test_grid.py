"""Fast kernels of the planner's occupancy against their slow reference twins, and grid A* on known answers."""
import math

import numpy as np
import pytest

from planner import PlannerInputError, astar
from planner._grid import (carve_observed, carve_observed_reference, clearance_m, clearance_m_reference, make_grid, opacity_sum,
                           opacity_sum_reference, segment_is_free, segment_is_free_reference, segment_voxels)


def test_opacity_sum_matches_reference_and_ignores_outside_points():
    rng = np.random.default_rng(0)
    g = make_grid(np.zeros(3), np.array([1.0, 0.8, 0.6]), 0.1)
    pts = rng.uniform(-0.2, 1.2, (3000, 3))
    op = rng.uniform(0.0, 1.0, 3000)
    fast = opacity_sum(g, pts, op)
    np.testing.assert_allclose(fast, opacity_sum_reference(g, pts, op), rtol=1e-5, atol=1e-5)
    inside = np.all((pts >= 0) & (pts < g.bounds_max), axis=1)
    assert fast.sum() == pytest.approx(op[inside].sum(), rel=1e-4)


def test_carving_matches_reference_and_stops_at_walls():
    g = make_grid(np.zeros(3), np.array([1.2, 1.0, 0.5]), 0.1)
    occ = np.zeros(g.shape, bool)
    occ[6, :, :] = True          # a wall at x in [0.6, 0.7]
    occ[2, 7, 2] = True
    cams = np.array([[0.25, 0.5, 0.25], [0.15, 0.15, 0.35]])
    targets = g.centre_of(np.argwhere(occ))
    fast = carve_observed(g, occ, cams, targets, step_m=0.05, max_samples_per_chunk=500)
    ref = carve_observed_reference(g, occ, cams, targets, step_m=0.05)
    np.testing.assert_array_equal(fast, ref)
    assert not fast[7:].any(), "free space was carved behind the wall"
    assert fast[2:6, 5, 2].all(), "the line of sight from the camera to the wall was not carved"
    assert not fast[0, 9, 4], "a voxel no ray reaches was marked observed"
    assert not (fast & occ).any()


def test_clearance_matches_brute_force():
    rng = np.random.default_rng(1)
    g = make_grid(np.zeros(3), np.array([0.8, 0.7, 0.5]), 0.1)
    blocked = rng.random(g.shape) < 0.08
    np.testing.assert_allclose(clearance_m(g, blocked), clearance_m_reference(g, blocked), atol=1e-5)
    g2 = make_grid(np.zeros(2), np.array([1.0, 0.6]), 0.05)
    b2 = rng.random(g2.shape) < 0.1
    np.testing.assert_allclose(clearance_m(g2, b2), clearance_m_reference(g2, b2), atol=1e-5)


def test_exact_segment_traversal_covers_dense_sampling():
    rng = np.random.default_rng(2)
    g = make_grid(np.zeros(3), np.ones(3), 0.1)
    valid = rng.random(g.shape) > 0.03
    disagree = 0
    for _ in range(120):
        a, b = rng.uniform(0.0, 1.0, (2, 3))
        exact = {tuple(v) for v in segment_voxels(g, a, b)}
        t = np.linspace(0.0, 1.0, 3000)[:, None]
        dense = {tuple(v) for v in g.index_of(a + t * (b - a))}
        assert dense <= exact, "the exact traversal missed a voxel the segment passes through"
        assert len(exact - dense) <= 2          # only corner grazes shorter than a dense step
        fast = segment_is_free(g, valid, a, b)
        ref = segment_is_free_reference(g, valid, a, b, step_m=0.003)
        assert not (fast and not ref), "segment reported free though a sample lies in a blocked voxel"
        disagree += fast != ref
    assert disagree <= 3


def test_segment_leaving_the_grid_is_not_free():
    g = make_grid(np.zeros(2), np.ones(2), 0.1)
    valid = np.ones(g.shape, bool)
    assert segment_is_free(g, valid, np.array([0.5, 0.5]), np.array([0.9, 0.2]))
    assert not segment_is_free(g, valid, np.array([0.5, 0.5]), np.array([1.3, 0.5]))


def test_astar_known_lengths_detour_and_unreachable():
    free = np.ones((20, 20), bool)
    assert astar(free, (0, 0), (10, 0)) == pytest.approx(10.0)
    assert astar(free, (0, 0), (5, 5)) == pytest.approx(5 * math.sqrt(2))
    free[10, :15] = False                       # a wall with a gap at the top
    length, path = astar(free, (5, 2), (15, 2), return_path=True)
    assert length > 20.0 and all(free[tuple(p)] for p in path)
    assert np.abs(np.diff(path, axis=0)).max() == 1
    free[10, :] = False
    assert math.isinf(astar(free, (5, 2), (15, 2)))
    assert astar(np.ones((20, 20), bool), (0, 0), (5, 5), face_only=True) == pytest.approx(10.0)
    cube = np.ones((6, 6, 6), bool)
    assert astar(cube, (0, 0, 0), (5, 5, 5)) == pytest.approx(5 * math.sqrt(3))


def test_bad_grid_input_is_named():
    with pytest.raises(PlannerInputError, match="bounds"):
        make_grid(np.zeros(3), np.array([1.0, -1.0, 1.0]), 0.1)
    with pytest.raises(PlannerInputError, match="resolution"):
        make_grid(np.zeros(3), np.ones(3), 0.0)


# ---------------------------------------------------------------------------------------------- depth carving

from planner._grid import (FOOTPRINT_HALF_PX, carve_depth, carve_depth_reference, depth_hit_counts,  # noqa: E402
                           depth_hit_counts_reference, floor_from_depth, floor_seen_cells, footprint_min_depth)
from planner.testing import pillar_room  # noqa: E402

from ._depth import look_at, render_depth  # noqa: E402

CAM = dict(fx=14.0, fy=14.0, cx=9.5, cy=7.5)      # 20 x 16 px, ~71 degrees horizontal


def _views(solids, poses):
    return np.stack([render_depth(solids, p, CAM["fx"], CAM["fy"], CAM["cx"], CAM["cy"], 20, 16) for p in poses])


def test_footprint_min_depth_matches_brute_force():
    rng = np.random.default_rng(5)
    d = rng.uniform(0.5, 4.0, (12, 15)).astype(np.float32)
    d[rng.random(d.shape) < 0.05] = 0.0
    floor = rng.random(d.shape) < 0.3
    pyr = footprint_min_depth(d, floor_mask=floor)
    eff = np.where(floor & (d > 0), np.inf, d)
    for i, w in enumerate(FOOTPRINT_HALF_PX):
        for v in range(d.shape[0]):
            for u in range(d.shape[1]):
                win = [eff[vv, uu] if 0 <= vv < d.shape[0] and 0 <= uu < d.shape[1] else 0.0
                       for vv in range(v - w, v + w + 1) for uu in range(u - w, u + w + 1)]
                assert pyr[i, v, u] == np.float32(min(win))


def test_depth_carving_matches_reference_with_and_without_floor():
    # A small room: floor slab top at z = 0, a wall at x = 1.6, a box on the floor; two cameras looking at it.
    solids = [((-1.0, -1.0, -0.1), (3.0, 3.0, 0.0)), ((1.6, -1.0, 0.0), (1.7, 3.0, 1.5)), ((0.9, 0.4, 0.0), (1.1, 0.6, 0.3))]
    poses = np.stack([look_at((0.1, 0.5, 0.9), (1.6, 0.5, 0.2)), look_at((0.2, 1.0, 1.0), (1.6, 0.2, 0.0))])
    depths = _views(solids, poses)
    assert (depths > 0).mean() > 0.8          # the few misses (over the wall) are invalid pixels
    g = make_grid(np.array([-0.05, -0.05, -0.15]), np.array([1.85, 1.25, 1.2]), 0.1)
    occ = np.zeros(g.shape, bool)
    occ[3, 3, 3] = True
    for floor in (None, 0.0):
        kw = dict(margin_m=0.05, floor_z_m=floor, floor_tol_m=0.03, skip=occ)
        fast = carve_depth(g, depths, poses, CAM, **kw)
        ref = carve_depth_reference(g, depths, poses, CAM, **kw)
        assert fast.sum() > 40
        np.testing.assert_array_equal(fast, ref)
        assert not fast[occ].any()
    # Floor pixels free their rays above the floor: more is carved near the floor with the floor known.
    near_floor = g.centre_of(np.argwhere(np.ones(g.shape, bool)))[:, 2].reshape(g.shape) < 0.3
    no_floor = carve_depth(g, depths, poses, CAM, margin_m=0.05)
    with_floor = carve_depth(g, depths, poses, CAM, margin_m=0.05, floor_z_m=0.0)
    assert (with_floor & near_floor).sum() > (no_floor & near_floor).sum()


def test_depth_carving_never_frees_space_behind_surfaces_and_frees_the_line_of_sight():
    sc = pillar_room(spacing_m=0.05)
    poses = np.stack([look_at((0.8, 2.0, 1.2), (4.0, 2.0, 0.6)), look_at((0.8, 1.0, 1.2), (4.0, 3.0, 0.8)),
                      look_at((4.5, 3.5, 1.3), (1.0, 1.0, 0.5))])
    depths = _views(sc.solids, poses)
    g = make_grid(sc.bounds_min, sc.bounds_max, 0.1)
    seen = carve_depth(g, depths, poses, CAM, margin_m=0.05, floor_z_m=0.0)
    centres = g.centre_of(np.argwhere(np.ones(g.shape, bool)))
    # No carved voxel overlaps a solid (walls, pillar, stool); above the floor, only from floor_tol_m up.
    assert seen.sum() > 500
    c = centres[seen.reshape(-1)]
    for lo, hi in sc.solids[1:]:
        overlap = np.all((c - 0.05 < np.asarray(hi) - 1e-9) & (c + 0.05 > np.asarray(lo) + 1e-9), axis=1)
        assert not overlap.any(), (lo, hi, c[overlap][:3])
    assert c[:, 2].min() >= 0.03
    # Behind the pillar as seen from the first two cameras: unobserved by them (the third sees it).
    hidden = tuple(g.index_of(np.array([[3.3, 2.1, 0.3]]))[0])
    assert not carve_depth(g, depths[:2], poses[:2], CAM, margin_m=0.05, floor_z_m=0.0)[hidden]
    assert seen[hidden]
    # The line of sight from the first camera towards the pillar face is free.
    for x in (1.2, 1.6, 2.0):
        assert seen[tuple(g.index_of(np.array([[x, 2.0, 1.0]]))[0])], x
    # Outside the room: never.
    assert not seen[g.index_of(np.array([[-0.25, 2.0, 1.0]]))[0][0]].any()


def test_floor_from_depth_and_floor_seen_cells():
    sc = pillar_room(spacing_m=0.05)
    poses = np.stack([look_at((0.8, 2.0, 1.2), (3.0, 2.0, 0.0)), look_at((4.5, 3.5, 1.3), (1.0, 1.0, 0.0))])
    depths = _views(sc.solids, poses)
    z = floor_from_depth(depths, poses, CAM, pixel_stride=1)
    assert z is not None and abs(z) < 0.01
    # Looking at a wall only: no floor.
    wall = np.stack([look_at((2.5, 2.0, 1.2), (2.5, 5.0, 1.2))])
    assert floor_from_depth(_views(sc.solids, wall), wall, CAM, pixel_stride=1) is None
    g2 = make_grid(sc.bounds_min[:2], sc.bounds_max[:2], 0.1)
    hits = floor_seen_cells(g2, depths, poses, CAM, floor_z_m=0.0)
    assert hits.sum() > 100
    # No floor hit under the pillar or outside the room.
    assert hits[tuple(g2.index_of(np.array([[2.5, 2.0]]))[0])] == 0
    assert hits[: g2.index_of(np.array([[-0.1, 0.0]]))[0][0]].sum() == 0     # (a wall's foot may count)


def test_depth_hit_counts_match_reference_and_skip_the_floor():
    sc = pillar_room(spacing_m=0.05)
    poses = np.stack([look_at((0.8, 2.0, 1.2), (3.0, 2.0, 0.0)), look_at((4.5, 3.5, 1.3), (1.0, 1.0, 0.0))])
    depths = _views(sc.solids, poses)
    g = make_grid(sc.bounds_min, sc.bounds_max, 0.1)
    for floor in (None, 0.0):
        fast = depth_hit_counts(g, depths, poses, CAM, floor_z_m=floor)
        np.testing.assert_array_equal(fast, depth_hit_counts_reference(g, depths, poses, CAM, floor_z_m=floor))
    assert fast.sum() > 100
    # Every hit voxel touches a solid; with the floor known, none lies in the floor's layer.
    hit_centres = g.centre_of(np.argwhere(fast > 0))
    assert sc.distance_to_solids(hit_centres, skip_floor=True).max() <= 0.5 * np.sqrt(3) * 0.1 + 1e-6
    assert hit_centres[:, 2].min() > 0.0
    assert depth_hit_counts(g, depths, poses, CAM).sum() > fast.sum()
