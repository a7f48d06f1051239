"""`mapper build --segmenter detect` stores objects and queryd answers on the map, from a log of real colour.

The log's colour frames are a real SUN RGB-D bedroom photo (../shared/realdata/sunrgbd4, 730 x 530) seen by a still
camera; the photo's depth was not shipped, so its depth is a flat wall 3 m away (the weight-free segmenter then
keeps each whole box). What this checks is the plumbing on real pixels: YOLOX-Nano at the log's full resolution
during the build, the masks carried to the SLAM frame, the objects fused and stored with their classes, the model
path recorded beside the map, and queryd re-segmenting keyframes with the same backend to answer.
"""
from __future__ import annotations

import json
import os
import shutil
from pathlib import Path

import numpy as np
import pytest

from mapper.cli import main

pytest.importorskip("onnxruntime")
ingest = pytest.importorskip("mapper.ingest")
mapstore = pytest.importorskip("mapstore")

SHARED = Path(os.environ.get("GOSLAM_SHARED", Path(__file__).resolve().parents[2].parent / "shared"))
YOLOX = SHARED / "models" / "yolox_nano.onnx"
PHOTO = SHARED / "realdata" / "sunrgbd4" / "image" / "000003.jpg"
pytestmark = pytest.mark.skipif(not (YOLOX.is_file() and PHOTO.is_file()),
                                reason=f"real weights / photos not found under {SHARED} (set GOSLAM_SHARED)")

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


def test_a_missing_model_on_the_serving_machine_is_named(built, tmp_path, capsys):
    from queryd.cli import main as queryd_main

    moved = tmp_path / "map"
    shutil.copytree(built["map"], moved)                     # the map alone, without its models folder
    rc = queryd_main(["serve", str(moved), "--no-plan"])
    err = capsys.readouterr().err
    assert rc == 2 and "yolox_nano.onnx" in err and "no such file" in err and "Traceback" not in err
