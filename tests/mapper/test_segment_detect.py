"""The `detect` backend: YOLOX-Nano (real weights, ../shared/models) on real SUN RGB-D bedroom photos, the output
layouts against their reference decode, class prompts, and the registry it was added through."""
from __future__ import annotations


import numpy as np
import pytest

from mapper import InputError
from mapper.segment import (COCO_CLASSES, ModelConfigError, ModelFileError, SegmenterBackend,
                            box_iou, make_segmenter, parse_segment_config, record_model_paths, register_segmenter,
                            segmenter_backend, segmenter_names)
from mapper.segment import _registry
from mapper.segment._detect import (Letterbox, decode_yolox, decode_yolox_reference, grid_cells, letterbox,
                                    parse_classes, split_output, to_image_boxes)

from .._shared import SHARED, needs

YOLOX = SHARED / "models" / "yolox_nano.onnx"
SUNRGBD = SHARED / "realdata" / "sunrgbd4"
# SUN RGB-D's annotated classes that COCO has (the rest of the labels -- night_stand, dresser, lamp, ottoman,
# dresser_mirror -- are not COCO classes, so a COCO detector cannot be asked for them).
SUN_TO_COCO = {"bed": "bed", "chair": "chair", "sofa": "couch", "toilet": "toilet", "tv": "tv", "table": "dining table"}

needs_shared = needs(YOLOX, SUNRGBD / "image")


def _photo(name: str) -> np.ndarray:
    from PIL import Image

    return np.asarray(Image.open(SUNRGBD / "image" / f"{name}.jpg").convert("RGB"))


def _annotations(name: str) -> list[tuple[str, np.ndarray]]:
    """(label, xyxy box, pixel-centre convention) per annotated object; the file has x y w h in pixels."""
    out = []
    for line in (SUNRGBD / "label" / f"{name}.txt").read_text().splitlines():
        parts = line.split()
        x, y, w, h = (float(v) for v in parts[1:5])
        out.append((parts[0], np.array([x - 0.5, y - 0.5, x + w - 0.5, y + h - 0.5], np.float32)))
    return out


@pytest.fixture(scope="module")
def detect():
    return make_segmenter("detect", {"detect": {"model": str(YOLOX), "mask": "box"}})


@needs_shared
def test_yolox_nano_finds_the_annotated_coco_objects_in_real_photos(detect):
    names = sorted(p.stem for p in (SUNRGBD / "image").glob("*.jpg"))
    assert len(names) == 4
    found, wanted, ious = 0, 0, []
    for name in names:
        dets = detect.segment(_photo(name))
        for label, box in _annotations(name):
            coco = SUN_TO_COCO.get(label)
            if coco is None:
                continue
            wanted += 1
            same = [d for d in dets if d.label == coco]
            best = max((float(box_iou(box[None], d.box_xyxy[None])[0, 0]) for d in same), default=0.0)
            ious.append(best)
            found += best >= 0.5
    # Four beds are annotated (the only COCO class among the labels); the one in 000001 is seen from its side
    # behind an ottoman and YOLOX-Nano calls it nothing (measured; docs/MODELS.md). The other three overlap >= 0.5.
    assert wanted == 4
    assert found >= 3, ious
    assert sorted(ious)[-3] >= 0.5 and max(ious) >= 0.9


@needs_shared
def test_prompts_restrict_the_classes_and_synonyms_reach_them(detect):
    rgb = _photo("000003")
    everything = {d.label for d in detect.segment(rgb)}
    assert {"bed", "potted plant", "tv"} <= everything
    assert {d.label for d in detect.segment(rgb, prompts=["bed"])} == {"bed"}
    # COCO's terse names answer to readable synonyms, without any text embedder (exact synonym match).
    assert {d.label for d in detect.segment(rgb, prompts=["television"])} == {"tv"}
    assert {d.label for d in detect.segment(rgb, prompts=["houseplant"])} == {"potted plant"}
    assert detect.segment(rgb, prompts=["giraffe"]) == []           # a class, but not in the picture
    assert detect.segment(rgb, prompts=["whiteboard"]) == []        # not a class: nothing is scored
    assert detect.match_classes(["sofa"]) == [COCO_CLASSES.index("couch")]


@needs_shared
def test_depth_masks_follow_the_surface_inside_each_box(detect):
    rgb = _photo("000003")
    h, w = rgb.shape[:2]
    (bed,) = [d for d in detect.segment(rgb) if d.label == "bed"]
    # A wall at 4 m and, in the bed's box, a slab at 2.5 m covering its lower two thirds: the mask is the slab.
    depth = np.full((h, w), 4.0, np.float32)
    x0, y0, x1, y1 = bed.box_xyxy
    slab = np.zeros((h, w), bool)
    slab[int(y0 + (y1 - y0) / 3):int(y1), int(x0):int(x1)] = True
    depth[slab] = 2.5
    seg = make_segmenter("detect", {"detect": {"model": str(YOLOX)}})
    (det,) = seg.segment(rgb, depth_m=depth, prompts=["bed"])
    inter = np.count_nonzero(det.mask & slab)
    assert inter / np.count_nonzero(det.mask | slab) > 0.95


def test_yolox_decode_matches_the_reference_and_the_readme():
    rng = np.random.default_rng(0)
    raw = rng.normal(size=(3549, 85)).astype(np.float32)
    fast = decode_yolox(raw, 416)
    ref = decode_yolox_reference(raw, 416)
    for a, b in zip(fast, ref):
        np.testing.assert_allclose(a, b, rtol=1e-5, atol=1e-4)
    cells, steps = grid_cells(416)
    # Row 52*52 + 26*3 + 5 is stride 16, cell (x 5, y 3): offsets 0 and log-size 0 put a 16 px box at its corner.
    i = 52 * 52 + 26 * 3 + 5
    assert tuple(cells[i]) == (5, 3) and steps[i] == 16
    raw[i, :4] = [0.5, 0.5, 0.0, np.log(2.0)]
    boxes, _, _ = decode_yolox(raw, 416)
    np.testing.assert_allclose(boxes[i], [(5.5) * 16, (3.5) * 16, 16, 32])


def test_layouts_by_shape_and_boxes_back_to_image_pixels():
    g = 3549
    assert split_output(np.zeros((1, g, 85)), "auto", 416, 80)[0] == "yolox"
    assert split_output(np.zeros((1, 3 * g, 85)), "auto", 416, 80)[0] == "yolov5"
    v8 = np.zeros((1, 84, 100), np.float32)
    v8[0, :4, 7] = [100, 50, 20, 10]
    v8[0, 4 + 56, 7] = 0.9
    layout, boxes, obj, cls = split_output(v8, "auto", 640, 80)
    assert layout == "yolov8" and obj is None and cls.shape == (100, 80)
    np.testing.assert_allclose(boxes[7], [100, 50, 20, 10])
    with pytest.raises(Exception, match="fits no layout"):
        split_output(np.zeros((1, 10, 85)), "auto", 416, 80)
    # A 730 x 530 photo at 416: r = 416 / 730; a box over the whole letterboxed image maps to the image's edges.
    img = np.zeros((530, 730, 3), np.uint8)
    boxed, lb = letterbox(img, 416, centred=False)
    assert boxed.shape == (416, 416, 3) and (lb.new_w, lb.new_h) == (416, 302) and boxed[-1, 0, 0] == 114
    full = to_image_boxes(np.array([[208.0, 151.0, 416.0, 302.0]]), lb, 530, 730)
    np.testing.assert_allclose(full[0], [-0.5, -0.5, 729.5, 529.5], atol=1.5)
    centred = to_image_boxes(np.array([[20.0, 30.0, 10.0, 10.0]]), Letterbox(0.5, 10.0, 4.0, 0, 0), 100, 100)
    np.testing.assert_allclose(centred[0], [(15 - 10) / 0.5 - 0.5, (25 - 4) / 0.5 - 0.5, (25 - 10) / 0.5 - 0.5,
                                            (35 - 4) / 0.5 - 0.5])


def test_class_lists_carry_synonyms():
    names, syn = parse_classes([])
    assert names == COCO_CLASSES and len(names) == 80 and "sofa" in syn["couch"] and "television" in syn["tv"]
    names, syn = parse_classes(["Couch|sofa|settee", "chair"])
    assert names == ("couch", "chair") and syn == {"couch": ("sofa", "settee"), "chair": ()}
    with pytest.raises(ModelConfigError, match=r"\[segment.detect\] classes.*entry 1"):
        parse_classes(["chair", "|"])


def test_detect_config_errors_name_the_key_or_file(tmp_path):
    with pytest.raises(ModelConfigError, match=r"\[segment.detect\] model: not set"):
        make_segmenter("detect", {})
    with pytest.raises(ModelFileError, match="nope.onnx.*no such file"):
        make_segmenter("detect", {"detect": {"model": "nope.onnx"}}, base_dir=tmp_path)
    with pytest.raises(ModelConfigError, match=r"\[segment.detect\] score_threshold"):
        make_segmenter("detect", {"detect": {"model": "x.onnx", "score_threshold": 2.0}})
    with pytest.raises(ModelConfigError, match=r"\[segment.detect\] mask"):
        make_segmenter("detect", {"detect": {"model": "x.onnx", "mask": "magic"}})
    with pytest.raises(InputError, match=r"\[segment.detect\] nms_iou: expected a number"):
        parse_segment_config("detect", {"detect": {"nms_iou": "high"}})
    with pytest.raises(ModelConfigError, match=r"\[segment\].*unknown key 'modle'"):
        parse_segment_config("detect", {"modle": "x.onnx"})
    # A shared top-level key applies; another backend's key at the top level is not an error for this one.
    cfg = parse_segment_config("detect", {"min_pixels": 7, "match_threshold": 0.6, "detect": {"model": "m.onnx"}})
    assert (cfg.min_pixels, cfg.match_threshold, cfg.model) == (7, 0.6, "m.onnx")
    assert parse_segment_config("detect", {"box_threshold": 0.3}).model is None


def test_recorded_model_paths_are_relative_to_the_map_where_they_can_be(tmp_path):
    project = tmp_path / "project"
    table = {"segmenter": "detect", "detect": {"model": "models/yolox.onnx", "mask": "depth"}}
    rec = record_model_paths("detect", table, base_dir=project, map_dir=project / "maps" / "office")
    # two folders up from the map: absolute (a relative path would break when the map alone moves)
    assert rec["detect"] == {"model": str(project / "models" / "yolox.onnx"), "mask": "depth"}
    # beside the map (under the map folder's parent): relative, so the pair can move together
    rec = record_model_paths("detect", table, base_dir=project, map_dir=project / "office")
    assert rec["detect"]["model"] == "../models/yolox.onnx"
    # far away: absolute
    rec = record_model_paths("detect", {"model": "/opt/models/y.onnx"}, base_dir=project, map_dir=project / "a" / "b")
    assert rec["model"] == "/opt/models/y.onnx"
    assert table["detect"]["model"] == "models/yolox.onnx"          # the caller's table is not changed
    # only the chosen backend's path keys are rewritten
    rec = record_model_paths("annotations", {"grounded": {"detector": "d.onnx"}}, base_dir=project, map_dir=project)
    assert rec == {"grounded": {"detector": "d.onnx"}}


def test_a_new_backend_is_one_registration(tmp_path):
    """What adding `detect` took: a module with a config dataclass, a factory and one register_segmenter call."""
    from dataclasses import dataclass

    from mapper.cli import build_parser
    from mapper.segment import Detection, box_mask

    @dataclass(frozen=True)
    class ToyConfig:
        weights: str | None = None
        side_px: int = 4

    class Toy:
        name = "toy"

        def __init__(self, cfg, weights):
            self.cfg, self.weights = cfg, weights

        def segment(self, rgb, *, depth_m=None, prompts=None, instances=None, labels=None):
            box = np.array([-0.5, -0.5, self.cfg.side_px - 0.5, self.cfg.side_px - 0.5], np.float32)
            return [Detection("toy", 1.0, box, box_mask(box, *rgb.shape[:2]))]

    def factory(cfg, *, embedder=None, device="cpu", base_dir=None):
        return Toy(cfg, _registry.model_path(cfg.weights, "weights", backend="toy", base_dir=base_dir, why="toy"))

    register_segmenter(SegmenterBackend("toy", ToyConfig, factory, path_keys=("weights",)))
    try:
        assert "toy" in segmenter_names() and segmenter_backend("toy").path_keys == ("weights",)
        sub = build_parser()._subparsers._group_actions[0].choices["build"]
        assert "toy" in next(a for a in sub._actions if a.dest == "segmenter").choices
        seg = make_segmenter("toy", {"side_px": 3, "toy": {"weights": "w.bin"}}, base_dir=tmp_path)
        assert seg.weights == tmp_path / "w.bin"
        (d,) = seg.segment(np.zeros((6, 6, 3), np.uint8))
        assert d.pixel_count == 9
        assert record_model_paths("toy", {"toy": {"weights": "w.bin"}}, base_dir=tmp_path,
                                  map_dir=tmp_path / "map")["toy"]["weights"] == "../w.bin"
        # ... and its keys are known to the [segment] check of every other backend
        parse_segment_config("annotations", {"side_px": 2})
    finally:
        _registry._BACKENDS.pop("toy")
    with pytest.raises(ModelConfigError, match="unknown segmenter 'toy'"):
        make_segmenter("toy", {})


def test_registry_lists_the_backends_and_checks_registrations():
    assert set(segmenter_names()) >= {"annotations", "grounded", "detect", "none"}
    assert segmenter_backend("annotations").needs_instances and not segmenter_backend("detect").needs_instances
    assert make_segmenter("none").segment(np.zeros((2, 2, 3), np.uint8)) == []

    class NotADataclass:
        pass

    with pytest.raises(TypeError, match="dataclass"):
        register_segmenter(SegmenterBackend("bad", NotADataclass, lambda *a, **k: None))
    with pytest.raises(TypeError, match="path keys"):
        register_segmenter(SegmenterBackend("bad", segmenter_backend("detect").config_type, lambda *a, **k: None,
                                            path_keys=("weights",)))
    assert "bad" not in segmenter_names()
