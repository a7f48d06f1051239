"""The weight-free box-prompted segmenter (mapper.segment._boxseg) against its one-pixel-at-a-time twin and on a
small analytic room: a table (top + legs) on a floor, in front of a wall."""
from __future__ import annotations

import numpy as np
import pytest

from mapper.segment import BoxSegOptions, box_from_mask, box_mask, depth_box_mask, depth_box_mask_reference
from mapper.segment._boxseg import dominant_depth

H, W = 120, 160
FY, CY, CAM_HEIGHT_M = 120.0, 60.0, 1.0


def _room():
    """depth (H, W) metres, rgb, the table's true mask: wall at 4 m, floor below the horizon, a table 2 m away whose
    top spans rows 48-63 and whose two legs reach the floor at the bottom row (2.03 m there: no step)."""
    v = np.arange(H, dtype=np.float64)[:, None] * np.ones((1, W))
    with np.errstate(divide="ignore"):
        floor = np.where(v > CY, CAM_HEIGHT_M * FY / (v - CY), np.inf)
    depth = np.minimum(floor, 4.0)
    rgb = np.zeros((H, W, 3), np.uint8)
    rgb[:] = (200, 200, 190)                                  # wall
    rgb[np.isfinite(floor) & (floor < 4.0)] = (90, 90, 95)    # floor
    table = np.zeros((H, W), bool)
    table[48:64, 40:120] = True                               # top
    table[64:, 44:52] = True                                  # legs
    table[64:, 108:116] = True
    depth = np.where(table, 2.0, depth)
    rgb[table] = (140, 90, 40)
    return depth.astype(np.float32), rgb, table


def _iou(a, b):
    return np.count_nonzero(a & b) / max(np.count_nonzero(a | b), 1)


def test_fast_and_reference_agree_on_the_room_and_on_noise():
    depth, rgb, table = _room()
    box = box_from_mask(table)
    for opts in (BoxSegOptions(), BoxSegOptions(colour_gap=25.0), BoxSegOptions(gap_m=0.0, gap_rel=0.0)):
        np.testing.assert_array_equal(depth_box_mask(depth, box, rgb=rgb, options=opts),
                                      depth_box_mask_reference(depth, box, rgb=rgb, options=opts))
    rng = np.random.default_rng(3)
    for trial in range(12):
        d = (2.0 + rng.normal(0, 0.03, (30, 40))).astype(np.float32)
        d[rng.random((30, 40)) < 0.1] = 0.0                                  # holes
        d[:, 25:] += 1.0                                                     # a step
        c = rng.integers(0, 255, (30, 40, 3), dtype=np.uint8)
        x0, y0 = rng.uniform(-3, 20), rng.uniform(-3, 12)
        b = np.array([x0, y0, x0 + rng.uniform(3, 25), y0 + rng.uniform(3, 20)], np.float32)
        opts = BoxSegOptions(colour_gap=float(rng.choice([0.0, 120.0])))
        np.testing.assert_array_equal(depth_box_mask(d, b, rgb=c, options=opts),
                                      depth_box_mask_reference(d, b, rgb=c, options=opts), err_msg=f"trial {trial}")


def test_the_table_is_cut_from_the_wall_and_with_colour_from_the_floor():
    depth, rgb, table = _room()
    box = box_from_mask(table)
    depth_only = depth_box_mask(depth, box)
    # Everything of the table is found and the wall at 4 m behind it is not (a depth discontinuity) ...
    assert np.count_nonzero(depth_only & table) == np.count_nonzero(table)
    wall = box_mask(box, H, W) & (depth >= 3.99)
    assert wall.any() and not (depth_only & wall).any()
    # ... but the floor between the legs joins through them (no depth step where a leg meets the floor).
    assert _iou(depth_only, table) < 0.9
    with_colour = depth_box_mask(depth, box, rgb=rgb, options=BoxSegOptions(colour_gap=25.0))
    assert _iou(with_colour, table) == 1.0


def test_the_seed_is_the_dominant_surface_not_the_nearest_pixel():
    depth, rgb, table = _room()
    box = box_from_mask(table)
    depth = depth.copy()
    depth[54:57, 80:83] = 0.8                                     # a speck in front of the table top
    mask = depth_box_mask(depth, box)
    assert not mask[55, 81] and mask[55, 84]
    assert dominant_depth(np.array([2.0, 2.01, 2.02, 3.5]), 0.05) == pytest.approx(2.01)
    assert dominant_depth(np.array([]), 0.05) is None


def test_no_depth_in_the_box_gives_the_box_and_boxes_are_clipped():
    depth = np.zeros((H, W), np.float32)
    box = np.array([150.5, 110.5, 170.0, 130.0], np.float32)         # partly outside the image
    mask = depth_box_mask(depth, box)
    np.testing.assert_array_equal(mask, box_mask(box, H, W))
    assert mask[119, 159] and mask.sum() == 9 * 9
    depth[:] = 2.0
    assert depth_box_mask(depth, box).sum() == 81                     # a flat surface: the whole box
