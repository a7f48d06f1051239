"""`mapper build --segmenter detect` stores objects and queryd answers on the map, from a log of real colour.

The log's colour frames are a real SUN RGB-D bedroom photo (../shared/realdata/sunrgbd4, 730 x 530) seen by a still
camera; the photo's depth was not shipped, so its depth is a flat wall 3 m away (the weight-free segmenter then
keeps each whole box). What this checks is the plumbing on real pixels: YOLOX-Nano at the log's full resolution
during the build, the masks carried to the SLAM frame, the objects fused and stored with their classes, the model
path recorded beside the map, and queryd re-segmenting keyframes with the same backend to answer.
"""
from __future__ import annotations

import json
import shutil
from pathlib import Path

import numpy as np
import pytest

from mapper.cli import main

import mapper.ingest as ingest
import mapstore

from .._shared import SHARED, needs

YOLOX = SHARED / "models" / "yolox_nano.onnx"
PHOTO = SHARED / "realdata" / "sunrgbd4" / "image" / "000003.jpg"
# The builds read the real weights and photo; the config tests below them do not, and run without ../shared.
needs_shared = needs(YOLOX, PHOTO)

QUICK = """
[mapping]
iterations = 5
first_frame_iterations = 20
every_n_frames = 2
[keyframes]
every_n_frames = 2

[segment]
[segment.detect]
model = "models/yolox_nano.onnx"
"""


@pytest.fixture(scope="module")
def built(tmp_path_factory):
    import torch
    from PIL import Image

    torch.set_num_threads(1)
    d = tmp_path_factory.mktemp("detect_build")
    (d / "models").mkdir()
    shutil.copy(YOLOX, d / "models" / "yolox_nano.onnx")
    (d / "detect.toml").write_text(QUICK)
    rgb = np.asarray(Image.open(PHOTO).convert("RGB"))
    h, w = rgb.shape[:2]
    # SUN RGB-D's calibration for this photo: fx = fy = 529.5, centre (365, 265).
    intr = mapstore.Intrinsics(529.5, 529.5, 365.0, 265.0, w, h)
    log = d / "photo.mcap"
    with ingest.LogWriter(log) as writer:
        writer.write_camera_info(intr, stamp_ns=0)
        for i in range(3):
            writer.write_frame(stamp_ns=(i + 1) * 33_333_333, rgb=rgb, depth_m=np.full((h, w), 3.0, np.float32),
                               world_from_camera=np.eye(4))
    out = d / "map"
    rc = main(["build", str(log), "--out", str(out), "--segmenter", "detect", "--config", str(d / "detect.toml"),
               "--poses", "log", "--downscale", "2", "--json"])
    assert rc == 0
    return {"dir": d, "map": out}


@needs_shared
def test_the_build_stores_the_detected_objects_with_their_classes(built, capsys):
    m = mapstore.open_map(built["map"])
    labels = sorted(o.label for o in m.objects)
    assert "bed" in labels and "potted plant" in labels, labels
    assert m.config["segmenter"] == "detect"
    # The model path is recorded relative to the map (it lies beside it), so the pair can move together.
    assert m.config["segmenter_config"]["detect"]["model"] == "../models/yolox_nano.onnx"
    bed = next(o for o in m.objects if o.label == "bed")
    assert bed.splat_count > 50
    # On the wall 3 m away, the bed's box (x 70-482 px of 730 at fx 529.5) spans about 2.3 m.
    assert 1.5 < bed.bbox_max[0] - bed.bbox_min[0] < 3.0


@needs_shared
def test_queryd_answers_on_the_detect_map_with_the_same_backend(built):
    from queryd._engine import QueryEngine
    from queryd._request import QueryRequest

    engine = QueryEngine.from_map_dir(built["map"], plan=False)
    try:
        assert engine.segmenter.name == "detect"
        reply = engine.answer(QueryRequest("bed", plan=False))
        assert reply["segmenter"] == "detect" and reply["matched_class"] == "bed"
        assert reply["objects"] and reply["objects"][0]["label"] == "bed"
        # A readable synonym reaches COCO's terse name through the class embedding (name + synonyms).
        plant = engine.answer(QueryRequest("houseplant", plan=False))
        assert plant["matched_class"] == "potted plant" and plant["objects"][0]["label"] == "potted plant"
        assert engine.answer(QueryRequest("giraffe", plan=False))["objects"] == []
    finally:
        engine.close()


@needs_shared
def test_a_missing_model_on_the_serving_machine_is_named(built, tmp_path, capsys):
    from queryd.cli import main as queryd_main

    moved = tmp_path / "map"
    shutil.copytree(built["map"], moved)                     # the map alone, without its models folder
    rc = queryd_main(["serve", str(moved), "--no-plan"])
    err = capsys.readouterr().err
    assert rc == 2 and "yolox_nano.onnx" in err and "no such file" in err and "Traceback" not in err


# -- keyframes kept for query-time re-segmentation at the detector's resolution ----------------------------------

@pytest.fixture(scope="module")
def built_640(tmp_path_factory):
    """The photo as a 640x480 log, built at --downscale 4 (160x120 SLAM frames, where a detector finds little)."""
    import torch
    from PIL import Image

    torch.set_num_threads(1)
    d = tmp_path_factory.mktemp("detect_640")
    (d / "models").mkdir()
    shutil.copy(YOLOX, d / "models" / "yolox_nano.onnx")
    (d / "detect.toml").write_text(QUICK)
    photo = Image.open(PHOTO).convert("RGB")
    rgb = np.asarray(photo.resize((640, 480), Image.BOX))
    sx, sy = 640 / photo.width, 480 / photo.height
    intr = mapstore.Intrinsics(529.5 * sx, 529.5 * sy, (365.0 + 0.5) * sx - 0.5, (265.0 + 0.5) * sy - 0.5, 640, 480)
    log = d / "photo640.mcap"
    with ingest.LogWriter(log) as writer:
        writer.write_camera_info(intr, stamp_ns=0)
        for i in range(3):
            writer.write_frame(stamp_ns=(i + 1) * 33_333_333, rgb=rgb, depth_m=np.full((480, 640), 3.0, np.float32),
                               world_from_camera=np.eye(4))
    out = d / "map"
    assert main(["build", str(log), "--out", str(out), "--segmenter", "detect", "--config", str(d / "detect.toml"),
                 "--poses", "log", "--downscale", "4", "--json"]) == 0
    return {"map": out, "rgb": rgb}


@needs_shared
def test_a_detect_map_keeps_its_keyframes_at_640_for_re_segmentation(built_640):
    m = mapstore.open_map(built_640["map"])
    assert (m.intrinsics.width, m.intrinsics.height) == (160, 120)
    assert m.has_segmentation_images and m.config["segmentation_images"]["width"] == 640
    for kf in m.keyframes:
        big = m.keyframe_rgb(kf.id, resolution="segmentation")
        assert big.shape == (480, 640, 3)
        assert np.abs(big.astype(int) - built_640["rgb"]).mean() < 4.0    # the log's colour, JPEG q 90
        intr = m.keyframe_intrinsics(kf.id, resolution="segmentation")
        assert intr.width == 640 and abs(intr.fx - 4 * m.intrinsics.fx) < 1e-6
        assert kf.segmentation_file in m.manifest["files"]
    m.close()
    assert mapstore.verify(built_640["map"]).ok


@needs_shared
def test_queryd_re_segments_the_640_images_and_answers(built_640):
    from queryd._engine import QueryEngine
    from queryd._request import QueryRequest

    engine = QueryEngine.from_map_dir(built_640["map"], plan=False)
    seen: list[tuple[int, ...]] = []
    inner = engine.segmenter.segment

    def recording(rgb, **kw):
        seen.append(rgb.shape)
        return inner(rgb, **kw)

    engine.segmenter.segment = recording
    try:
        reply = engine.answer(QueryRequest("bed", plan=False))
        assert seen and set(seen) == {(480, 640, 3)}, seen
        assert reply["segmenter"] == "detect" and reply["objects"] and reply["objects"][0]["label"] == "bed"
        # the masks were carried down and back-projected at 160x120: the box is the bed's, on the wall 3 m away
        bed = next(o for o in mapstore.open_map(built_640["map"]).objects if o.label == "bed")
        got = reply["objects"][0]
        assert got["object_ids"] == [bed.id]
        assert 1.5 < got["bbox_max"][0] - got["bbox_min"][0] < 3.0
    finally:
        engine.close()


def test_which_builds_keep_segmentation_images():
    from types import SimpleNamespace

    from mapper._build import segmentation_image_intrinsics
    from mapper._config import BuildConfig, KeyframeImagesConfig

    full = mapstore.Intrinsics(600.0, 600.0, 319.5, 239.5, 1280, 960)
    src = lambda name, slam_w=160: SimpleNamespace(segmenter_name=name, reader=SimpleNamespace(intrinsics=full),  # noqa: E731
                                                   intrinsics=full.scaled(slam_w / 1280))
    got = segmentation_image_intrinsics(src("detect"), BuildConfig())
    assert (got.width, got.height) == (640, 480) and got.fx == 300.0
    assert segmentation_image_intrinsics(src("grounded"), BuildConfig()).width == 640
    # never upscaled: the log's own width is the most it keeps
    wide = BuildConfig(keyframe_images=KeyframeImagesConfig(keyframe_width_px=4000))
    assert segmentation_image_intrinsics(src("detect"), wide) == full
    # annotations maps re-read instance masks, `none` maps have no objects: neither keeps them; 0 turns them off;
    # a SLAM frame as wide as the asked width gains nothing
    assert segmentation_image_intrinsics(src("annotations"), BuildConfig()) is None
    assert segmentation_image_intrinsics(src("none"), BuildConfig()) is None
    off = BuildConfig(keyframe_images=KeyframeImagesConfig(keyframe_width_px=0))
    assert segmentation_image_intrinsics(src("detect"), off) is None
    assert segmentation_image_intrinsics(src("detect", slam_w=640), BuildConfig()) is None


def test_keyframe_width_is_a_segment_key_checked_by_the_loader(tmp_path):
    from mapper import load_build_config
    from schemas.config import ConfigError

    f = tmp_path / "b.toml"
    f.write_text("[segment]\nkeyframe_width_px = 320\nmin_pixels = 9\n")
    cfg = load_build_config("fast", f)
    assert cfg.keyframe_images.keyframe_width_px == 320 and cfg.segment == {"min_pixels": 9}
    assert cfg.to_table()["segment"]["keyframe_width_px"] == 320
    f.write_text("[segment]\nkeyframe_width_px = -1\n")
    with pytest.raises(ConfigError, match=r"b.toml: \[segment\]: keyframe_width_px must be >= 0"):
        load_build_config("fast", f)
    f.write_text('[segment]\nkeyframe_width_px = "wide"\n')
    with pytest.raises(ConfigError, match=r"\[segment\] keyframe_width_px"):
        load_build_config("fast", f)
