"""Numpy kernels of the grounded backend against their reference twins, and the box / pixel conventions."""
from __future__ import annotations

import numpy as np
import pytest

from mapper.segment import box_from_mask, box_iou, box_mask, nms, normalize_label
from mapper.segment._ops import (batched_nms, long_side_size, nms_reference, resize_bilinear,
                                 resize_bilinear_reference, short_side_size, sigmoid, to_nchw_normalized)


def _random_boxes(rng, n, size=50.0):
    xy = rng.uniform(0, size, (n, 2))
    wh = rng.uniform(1, size / 2, (n, 2))
    return np.concatenate([xy, xy + wh], axis=1)


@pytest.mark.parametrize("seed", range(12))
def test_nms_matches_brute_force_reference(seed):
    rng = np.random.default_rng(seed)
    n = int(rng.integers(0, 60))
    boxes = _random_boxes(rng, n)
    # Quantised scores make ties common, so the tie rule is exercised too.
    scores = np.round(rng.uniform(0, 1, n), 1)
    for thr in (0.0, 0.3, 0.5, 0.9):
        assert nms(boxes, scores, thr).tolist() == nms_reference(boxes, scores, thr)


def test_nms_suppresses_overlaps_and_keeps_separate_boxes():
    boxes = np.array([[0, 0, 10, 10], [1, 1, 11, 11], [20, 20, 30, 30], [0, 0, 10, 10]], float)
    scores = np.array([0.9, 0.95, 0.5, 0.9])
    keep = nms(boxes, scores, 0.5)
    # box 1 (best) suppresses 0 and 3 (IoU 81/119 = 0.68); box 2 does not overlap.
    assert keep.tolist() == [1, 2]
    assert nms(np.zeros((0, 4)), np.zeros(0), 0.5).tolist() == []
    # IoU exactly at the threshold is kept (suppression needs IoU > threshold).
    half = np.array([[0, 0, 10, 10], [0, 0, 10, 5]], float)      # IoU 0.5
    assert nms(half, np.array([1.0, 0.5]), 0.5).tolist() == [0, 1]
    assert nms(half, np.array([1.0, 0.5]), 0.49).tolist() == [0]


def test_batched_nms_only_suppresses_within_a_label():
    boxes = np.array([[0, 0, 10, 10], [0, 0, 10, 10], [0, 0, 10, 10]], float)
    scores = np.array([0.5, 0.9, 0.7])
    labels = np.array(["chair", "table", "chair"])
    assert batched_nms(boxes, scores, labels, 0.5).tolist() == [1, 2]


def test_box_iou_values():
    a = np.array([[0, 0, 2, 2]], float)
    b = np.array([[1, 1, 3, 3], [2, 2, 4, 4], [0, 0, 2, 2], [5, 5, 5, 5]], float)
    np.testing.assert_allclose(box_iou(a, b)[0], [1 / 7, 0.0, 1.0, 0.0])


@pytest.mark.parametrize("shape,out", [((7, 5), (13, 11)), ((16, 16), (64, 64)), ((5, 9), (3, 4)), ((4, 4), (4, 4))])
def test_resize_bilinear_matches_reference_and_torch(shape, out):
    torch = pytest.importorskip("torch")
    rng = np.random.default_rng(0)
    x = rng.normal(size=(2,) + shape).astype(np.float32)
    fast = resize_bilinear(x, *out)
    np.testing.assert_allclose(fast[1], resize_bilinear_reference(x[1], *out), atol=1e-5)
    ref = torch.nn.functional.interpolate(torch.from_numpy(x)[None], size=out, mode="bilinear",
                                          align_corners=False)[0].numpy()
    np.testing.assert_allclose(fast, ref, atol=1e-5)


def test_resize_bilinear_crop_equals_full_then_slice():
    x = np.random.default_rng(1).normal(size=(16, 16)).astype(np.float32)
    full = resize_bilinear(x, 64, 64)
    np.testing.assert_allclose(resize_bilinear(x, 64, 64, keep_h=48, keep_w=30), full[:48, :30], atol=1e-6)


def test_resize_rules():
    # Grounding DINO: short side 800, long side capped at 1333.
    assert short_side_size(480, 640, 800, 1333) == (800, 1066)
    assert short_side_size(640, 480, 800, 1333) == (1066, 800)
    assert short_side_size(100, 1000, 800, 1333) == (133, 1330)       # int(133 * 10), as the reference
    # SAM: long side 1024, rounded.
    assert long_side_size(480, 640, 1024) == (768, 1024)
    assert long_side_size(60, 80, 64) == (48, 64)


def test_normalisation_and_sigmoid():
    rgb = np.full((2, 3, 3), (255, 0, 128), np.uint8)
    x = to_nchw_normalized(rgb)
    assert x.shape == (1, 3, 2, 3) and x.dtype == np.float32
    np.testing.assert_allclose(x[0, :, 0, 0], [(1 - 0.485) / 0.229, (0 - 0.456) / 0.224, (128 / 255 - 0.406) / 0.225],
                               rtol=1e-5)
    with np.errstate(over="raise"):
        s = sigmoid(np.array([-1000.0, 0.0, 1000.0]))
    np.testing.assert_allclose(s, [0.0, 0.5, 1.0])


def test_box_from_mask_uses_pixel_centre_edges_and_round_trips():
    mask = np.zeros((6, 8), bool)
    mask[2:5, 3:7] = True                      # rows 2..4, cols 3..6
    box = box_from_mask(mask)
    np.testing.assert_array_equal(box, [2.5, 1.5, 6.5, 4.5])
    assert box.dtype == np.float32
    np.testing.assert_array_equal(box_mask(box, 6, 8), mask)
    assert np.isnan(box_from_mask(np.zeros((3, 3), bool))).all()


@pytest.mark.parametrize("raw,norm", [("The Office_Chair.", "office chair"), ("  TV-monitor ", "tv monitor"),
                                      ("a lamp", "lamp"), ("\"sofa\",", "sofa"), ("", ""), ("an  apple  tree", "apple tree")])
def test_normalize_label(raw, norm):
    assert normalize_label(raw) == norm
