"""Segmentation images: a keyframe's colour kept at a detector's resolution (JPEG), recorded with its intrinsics,
hashed and verified like every file, read on demand; maps without them open and read as before."""
from __future__ import annotations

import numpy as np
import pytest

import mapstore as ms
from mapstore import _db

from ._helpers import INTR, make_content, write_map

SEG = INTR.scaled(4.0)          # 128 x 96: the same camera, 4x the pixels per side


def _smooth_rgb(h: int, w: int, seed: int) -> np.ndarray:
    """A smooth picture (JPEG's worst case is noise; a camera's colour is not noise)."""
    rng = np.random.default_rng(seed)
    y, x = np.mgrid[0:h, 0:w] / max(h, w)
    phase = rng.uniform(0, 6, 3)
    return np.stack([127 + 100 * np.sin(4 * x + 3 * y + p) for p in phase], axis=-1).astype(np.uint8)


def _write_with_segmentation(path, content, *, only=(0, 2)):
    seg = {k: _smooth_rgb(SEG.height, SEG.width, k) for k in only}
    with ms.MapWriter.create(path, intrinsics=INTR) as w:
        for kf in content["keyframes"]:
            kid = w.add_keyframe(**kf)
            if kid in seg:
                assert w.add_segmentation_image(kid, seg[kid], intrinsics=SEG) == f"keyframes/{kid:06d}_seg.jpg"
        w.set_splats(content["splats"])
        for o in content["objects"]:
            w.add_object(o)
    return seg


@pytest.fixture(scope="module")
def seg_map(tmp_path_factory):
    content = make_content(seed=3)
    path = tmp_path_factory.mktemp("seg") / "map"
    seg = _write_with_segmentation(path, content)
    return path, content, seg


def test_segmentation_images_round_trip_with_their_intrinsics(seg_map):
    path, content, seg = seg_map
    m = ms.open_map(path)
    assert m.has_segmentation_images
    for k, kf in enumerate(content["keyframes"]):
        small = m.keyframe_rgb(k)
        assert np.array_equal(small, kf["rgb"])           # the keyframe itself is untouched (lossless)
        if k in seg:
            big = m.keyframe_rgb(k, resolution="segmentation")
            assert big.shape == (SEG.height, SEG.width, 3)
            assert np.abs(big.astype(int) - seg[k]).mean() < 2.0   # JPEG q 90 on a smooth picture
            assert m.keyframe_intrinsics(k, resolution="segmentation") == SEG
            assert m.keyframe(k).segmentation_file == f"keyframes/{k:06d}_seg.jpg"
        else:   # a keyframe without one falls back to the keyframe
            assert np.array_equal(m.keyframe_rgb(k, resolution="segmentation"), small)
            assert m.keyframe_intrinsics(k, resolution="segmentation") == INTR
    assert all(f"keyframes/{k:06d}_seg.jpg" in m.manifest["files"] for k in seg)
    with pytest.raises(ms.MapInputError, match="resolution must be 'keyframe' or 'segmentation'"):
        m.keyframe_rgb(1, resolution="full")
    m.close()
    assert ms.verify(path).ok


def test_verify_names_a_damaged_or_resized_segmentation_image(seg_map, tmp_path):
    import shutil

    from PIL import Image

    path = tmp_path / "map"
    shutil.copytree(seg_map[0], path)
    rel = "keyframes/000002_seg.jpg"
    raw = bytearray((path / rel).read_bytes())
    raw[len(raw) // 2] ^= 0xFF
    (path / rel).write_bytes(bytes(raw))
    rep = ms.verify(path)
    assert not rep.ok and [p.file for p in rep.problems] == [rel] and "damaged" in rep.problems[0].detail

    # a JPEG of another size (re-hashed, as a careless tool would) is refused by verify and by the reader
    Image.fromarray(_smooth_rgb(48, 64, 0)).save(path / rel, format="JPEG", quality=90)
    import json

    man = json.loads((path / "manifest.json").read_text())
    man["files"][rel] = {"sha256": ms._manifest.sha256_file(path / rel), "size": (path / rel).stat().st_size}
    man[ms._manifest.CHECKSUM_KEY] = ms._manifest.manifest_checksum(man)
    (path / "manifest.json").write_text(json.dumps(man))
    rep = ms.verify(path)
    assert [str(p) for p in rep.problems] == [f"{rel}: is 64x48 but the segmentation_images table records 128x96"]
    m = ms.open_map(path)
    with pytest.raises(ms.CorruptMapError, match=r"000002_seg.jpg.*is 64x48 but the map records 128x96"):
        m.keyframe_rgb(2, resolution="segmentation")
    m.close()


def test_the_writer_refuses_a_segmentation_image_that_does_not_fit(tmp_path):
    content = make_content(seed=4, n_keyframes=1)
    w = ms.MapWriter.create(tmp_path / "map", intrinsics=INTR)
    try:
        kid = w.add_keyframe(**content["keyframes"][0])
        rgb = _smooth_rgb(SEG.height, SEG.width, 0)
        with pytest.raises(ms.MapInputError, match="keyframe 5, which was never added"):
            w.add_segmentation_image(5, rgb, intrinsics=SEG)
        with pytest.raises(ms.MapInputError, match="keyframe 0 is 128x96 but its intrinsics are 64x48"):
            w.add_segmentation_image(kid, rgb, intrinsics=INTR.scaled(2.0))
        other = ms.Intrinsics(SEG.fx * 1.5, SEG.fy, SEG.cx, SEG.cy, SEG.width, SEG.height)
        with pytest.raises(ms.MapInputError, match="fx / width .* same camera, scaled"):
            w.add_segmentation_image(kid, rgb, intrinsics=other)
        w.add_segmentation_image(kid, rgb, intrinsics=SEG)
        with pytest.raises(ms.MapInputError, match="keyframe 0 added twice"):
            w.add_segmentation_image(kid, rgb, intrinsics=SEG)
    finally:
        w.abort()


def test_a_map_from_before_segmentation_images_opens_and_falls_back(tmp_path, monkeypatch):
    # The writer of the version before: the same v2 layout without the segmentation_images table.
    monkeypatch.setattr(_db, "SCHEMA_V2", [s for s in _db.SCHEMA_V2 if s != _db.SEGMENTATION_IMAGES_DDL])
    content = make_content(seed=5)
    path = write_map(tmp_path / "old", content)
    monkeypatch.undo()
    m = ms.open_map(path)
    assert not m.has_segmentation_images
    for k, kf in enumerate(content["keyframes"]):
        assert m.keyframe(k).segmentation_file is None
        assert np.array_equal(m.keyframe_rgb(k, resolution="segmentation"), kf["rgb"])
        assert m.keyframe_intrinsics(k, resolution="segmentation") == INTR
    m.close()
    assert ms.verify(path).ok


def test_inspect_reports_the_segmentation_images(seg_map, capsys):
    import json

    from mapstore.cli import main

    assert main(["inspect", str(seg_map[0]), "--json"]) == 0
    seg = json.loads(capsys.readouterr().out)["segmentation_images"]
    assert seg["keyframes"] == 2 and seg["sizes"] == [[SEG.width, SEG.height]] and seg["bytes"] > 0
    assert main(["inspect", str(seg_map[0])]) == 0
    assert "seg. images  2 keyframes at 128x96" in capsys.readouterr().out
