"""The weight-free box-prompted segmenter (mapper.segment._boxseg) against its one-pixel-at-a-time twin and on a
small analytic room: a table (top + legs) on a floor, in front of a wall."""
from __future__ import annotations

import numpy as np
import pytest

from mapper.segment import BoxSegOptions, box_from_mask, box_mask, depth_box_mask, depth_box_mask_reference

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


# At 160 x 120 the floor's depth steps by up to 0.1 m a row at 3.5 m; a wider relative gap keeps it one surface, as
# it is at a real camera's resolution.
ROOM = BoxSegOptions(gap_rel=0.05)


def _iou(a, b):
    return np.count_nonzero(a & b) / max(np.count_nonzero(a | b), 1)


def test_fast_and_reference_agree_on_the_room_and_on_noise():
    depth, rgb, table = _room()
    box = box_from_mask(table)
    for opts in (BoxSegOptions(), ROOM, BoxSegOptions(colour_gap=25.0), BoxSegOptions(gap_m=0.0, gap_rel=0.0)):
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


def test_depth_alone_cuts_an_object_from_the_wall_behind_it():
    depth, rgb, _ = _room()
    screen = np.zeros((H, W), bool)
    screen[10:40, 50:110] = True                              # a screen hanging 2 m away, clear of the floor
    depth = np.where(screen, 2.0, depth).astype(np.float32)
    box = box_from_mask(screen)
    # the box with a margin, as a detector draws it: it holds wall all round
    wide = box + np.array([-6, -6, 6, 6], np.float32)
    assert _iou(depth_box_mask(depth, wide, options=ROOM), screen) == 1.0


def test_colour_cuts_the_floor_the_legs_stand_on():
    depth, rgb, table = _room()
    box = box_from_mask(table)
    # By depth alone the floor between the legs joins them (no step where a leg meets it) and the wall joins the
    # floor: one surface, so the mask leaks ...
    depth_only = depth_box_mask(depth, box, options=ROOM)
    floor = box_mask(box, H, W) & ~table & (depth < 3.99)
    assert np.count_nonzero(depth_only & table) == np.count_nonzero(table)
    assert np.count_nonzero(depth_only & floor) > 0.5 * np.count_nonzero(floor)
    # ... and the colour step (brown table, grey floor) cuts it exactly.
    with_colour = depth_box_mask(depth, box, rgb=rgb, options=BoxSegOptions(gap_rel=0.05, colour_gap=25.0))
    assert _iou(with_colour, table) == 1.0


def test_a_small_speck_in_front_does_not_win_and_a_hole_does_not_split_the_object():
    depth, rgb, table = _room()
    box = box_from_mask(table)
    depth = depth.copy()
    depth[54:57, 80:83] = 0.8                                     # a speck in front of the table top
    mask = depth_box_mask(depth, box, options=ROOM)
    assert not mask[55, 81] and mask[55, 84] and mask[50, 45]
    # A column without depth through the top and a leg cuts the table in two; both halves stay.
    depth[:, 78:80] = 0.0
    mask = depth_box_mask(depth, box, rgb=rgb, options=BoxSegOptions(gap_rel=0.05, colour_gap=25.0))
    assert mask[50, 45] and mask[50, 110] and _iou(mask, table & (depth > 0)) > 0.95


def test_no_depth_in_the_box_gives_the_box_and_boxes_are_clipped():
    depth = np.zeros((H, W), np.float32)
    box = np.array([150.5, 110.5, 170.0, 130.0], np.float32)         # partly outside the image
    mask = depth_box_mask(depth, box)
    np.testing.assert_array_equal(mask, box_mask(box, H, W))
    assert mask[119, 159] and mask.sum() == 9 * 9
    depth[:] = 2.0
    assert depth_box_mask(depth, box).sum() == 81                     # a flat surface: the whole box
