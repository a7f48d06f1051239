"""Fast kernels of the planner's occupancy against their slow reference twins, and grid A* on known answers."""
import math

import numpy as np
import pytest

from planner import PlannerInputError, astar
from planner._grid import (carve_observed, carve_observed_ref, clearance_m, clearance_m_ref, make_grid, opacity_sum,
                           opacity_sum_ref, segment_is_free, segment_is_free_ref, segment_voxels)


def test_opacity_sum_matches_reference_and_ignores_outside_points():
    rng = np.random.default_rng(0)
    g = make_grid(np.zeros(3), np.array([1.0, 0.8, 0.6]), 0.1)
    pts = rng.uniform(-0.2, 1.2, (3000, 3))
    op = rng.uniform(0.0, 1.0, 3000)
    fast = opacity_sum(g, pts, op)
    np.testing.assert_allclose(fast, opacity_sum_ref(g, pts, op), rtol=1e-5, atol=1e-5)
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
    ref = carve_observed_ref(g, occ, cams, targets, step_m=0.05)
    np.testing.assert_array_equal(fast, ref)
    assert not fast[7:].any(), "free space was carved behind the wall"
    assert fast[2:6, 5, 2].all(), "the line of sight from the camera to the wall was not carved"
    assert not fast[0, 9, 4], "a voxel no ray reaches was marked observed"
    assert not (fast & occ).any()


def test_clearance_matches_brute_force():
    rng = np.random.default_rng(1)
    g = make_grid(np.zeros(3), np.array([0.8, 0.7, 0.5]), 0.1)
    blocked = rng.random(g.shape) < 0.08
    np.testing.assert_allclose(clearance_m(g, blocked), clearance_m_ref(g, blocked), atol=1e-5)
    g2 = make_grid(np.zeros(2), np.array([1.0, 0.6]), 0.05)
    b2 = rng.random(g2.shape) < 0.1
    np.testing.assert_allclose(clearance_m(g2, b2), clearance_m_ref(g2, b2), atol=1e-5)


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
        ref = segment_is_free_ref(g, valid, a, b, step_m=0.003)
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
