"""Write -> read round trip: every table, splats, images, poses and the class index come back as written."""
from __future__ import annotations

import hashlib
import json
import sqlite3

import numpy as np
import pytest

import mapstore as ms
from mapstore._ply import decode_colors, encode_colors

from ._helpers import INTR, make_content, make_splats, write_map


def test_splats_round_trip(built_map, content):
    m = ms.open_map(built_map)
    s, r = content["splats"], m.splats
    assert len(r) == s.count == m.manifest["counts"]["splats"]
    # stored as-is in the PLY: bit-exact
    for name in ("means", "log_scales", "rotations", "object_ids"):
        got, want = getattr(r, name), getattr(s, name)
        assert got.dtype == want.dtype and np.array_equal(got, want), name
    # colours/opacities go through the 3DGS encodings (f_dc, logit): exact to the canonical value, ~1e-7 to input
    assert np.array_equal(r.colors, ms.canonical_colors(s.colors))
    assert np.array_equal(r.opacities, ms.canonical_opacities(s.opacities))
    assert np.max(np.abs(r.colors - s.colors)) < 1e-6
    assert np.max(np.abs(r.opacities - s.opacities)) < 1e-6
    # and reading is lazy: the vertex block is a memory map
    assert isinstance(r.vertices, np.memmap)
    assert m.manifest["splats"]["isotropic"] is True
    loaded = r.load()
    assert isinstance(loaded, ms.Splats) and np.array_equal(loaded.means, s.means)
    sub = r.subset(np.array([3, 1, 4]))
    assert np.array_equal(sub.means, s.means[[3, 1, 4]]) and np.array_equal(sub.colors, r.colors[[3, 1, 4]])


def test_anisotropic_round_trip(tmp_path):
    c = make_content(seed=5, isotropic=False, n_splats=64, n_keyframes=1)
    m = ms.open_map(write_map(tmp_path / "aniso", c))
    assert m.manifest["splats"]["isotropic"] is False
    assert m.splats.log_scales.shape == (64, 3)
    assert np.array_equal(m.splats.log_scales, c["splats"].log_scales)
    assert np.array_equal(m.splats.rotations, c["splats"].rotations)


def test_tables_round_trip(built_map, content, source_log):
    m = ms.open_map(built_map)
    assert m.intrinsics == INTR
    assert m.objects == [ms.MapObject(o.id, o.label, o.bbox_min, o.bbox_max, o.splat_count,
                                      centroid=m.object(o.id).centroid) for o in content["objects"]]
    for o in m.objects:  # centroid = mean of the object's splats when not given
        sel = content["splats"].means[content["splats"].object_ids == o.id].astype(np.float64)
        np.testing.assert_allclose(o.centroid, sel.mean(0), rtol=0, atol=1e-12)
    assert m.observations == content["observations"]
    assert m.metrics == content["metrics"]
    assert m.config == content["config"]
    assert [c.label for c in m.classes] == content["labels"]
    assert [c.object_count for c in m.classes] == [1, 1, 1]
    fp = m.frame_poses()
    assert np.array_equal(fp.stamps_ns, content["stamps"])
    assert np.array_equal(fp.world_from_camera, content["poses"])       # bit-exact float64
    assert np.array_equal(fp.frame_indices, np.arange(len(content["stamps"])))
    src = m.manifest["source_log"]
    assert src["sha256"] == hashlib.sha256(source_log.read_bytes()).hexdigest()
    assert src["size"] == source_log.stat().st_size
    assert m.manifest["counts"] == {"frames": 10, "keyframes": 3, "splats": 500, "objects": 3,
                                    "observations": len(content["observations"]), "classes": 3}
    assert m.manifest["classes"]["embedder"] == "test-embedder" and m.manifest["classes"]["dim"] == 16


def test_keyframes_round_trip(built_map, content):
    m = ms.open_map(built_map)
    assert [k.id for k in m.keyframes] == [0, 1, 2]
    for k, kf in zip(m.keyframes, content["keyframes"]):
        assert k.frame_index == kf["frame_index"] and k.stamp_ns == kf["stamp_ns"]
        assert np.array_equal(m.keyframe_pose(k.id), kf["world_from_camera"])
        assert np.array_equal(m.keyframe_rgb(k.id), kf["rgb"])
        depth = m.keyframe_depth(k.id)
        assert depth.dtype == np.float32 and np.array_equal(depth, kf["depth_m"])   # whole millimetres: exact
        inst = m.keyframe_instances(k.id)
        if kf["instances"] is None:
            assert inst is None and k.instances_file is None
        else:
            assert inst.dtype == np.uint16 and np.array_equal(inst, kf["instances"])
    with pytest.raises(ms.MapInputError, match="no keyframe 7"):
        m.keyframe_rgb(7)


def test_depth_encoding_rules(tmp_path):
    c = make_content(seed=1, n_keyframes=1, n_splats=16)
    d = c["keyframes"][0]["depth_m"].copy()
    d[0, :4] = [np.nan, -1.0, 70.0, 0.0004]    # invalid, negative, beyond 65.535 m, rounds to 0
    d[1, 0] = 1.2346                            # rounds to the nearest millimetre
    c["keyframes"][0]["depth_m"] = d
    m = ms.open_map(write_map(tmp_path / "m", c))
    got = m.keyframe_depth(0)
    assert np.array_equal(got[0, :4], np.zeros(4, np.float32))
    assert got[1, 0] == np.float32(1.235)


def test_queries(built_map, content):
    m = ms.open_map(built_map)
    s = content["splats"]
    lo, hi = np.array([2.5, -1.0, -0.5]), np.array([6.0, 1.0, 0.5])
    want = np.flatnonzero(np.all((s.means >= lo.astype(np.float32)) & (s.means <= hi.astype(np.float32)), axis=1))
    got = m.splats_in_box(lo, hi)
    assert got.dtype == np.int64 and np.array_equal(got, want) and len(got) > 0
    assert np.array_equal(m.splats_of_objects([2, 3]), np.flatnonzero(np.isin(s.object_ids, [2, 3])))
    assert m.keyframes_showing([3]) == sorted({o.keyframe_id for o in content["observations"] if o.object_id == 3})
    assert m.keyframes_showing([1]) == [0, 1, 2]
    # order="pixels": most observed pixels first (pixel_count = 40 * oid + k)
    assert m.keyframes_showing([1], order="pixels") == [2, 1, 0]
    assert m.keyframes_showing([]) == []


def test_class_search(built_map, content):
    m = ms.open_map(built_map)
    assert m.class_index.ntotal == 3
    for label, vec in zip(content["labels"], content["embeddings"]):
        hits = m.search_classes(vec * 3.0, 2)      # any norm: normalised before the search
        assert hits[0][0] == label and hits[0][1] == pytest.approx(1.0, abs=1e-5)
        assert len(hits) == 2 and hits[1][1] < hits[0][1]
    with pytest.raises(ms.MapInputError, match="dim"):
        m.search_classes(np.ones(5), 1)


def test_sqlite_is_self_contained(built_map):
    assert not list(built_map.glob("*-wal")) and not list(built_map.glob("*-shm"))
    conn = sqlite3.connect(built_map / "map.sqlite")
    try:
        assert conn.execute("PRAGMA journal_mode").fetchone()[0] == "delete"
        assert conn.execute("SELECT version FROM schema_version").fetchall() == [(2,)]
    finally:
        conn.close()
    man = json.loads((built_map / "manifest.json").read_text())
    assert set(man["files"]) == {p.relative_to(built_map).as_posix() for p in built_map.rglob("*")
                                 if p.is_file() and p.name != "manifest.json"}


def test_ply_opens_in_open3d(built_map, content):
    o3d = pytest.importorskip("open3d")
    pc = o3d.t.io.read_point_cloud(str(built_map / "splats.ply"))
    s = content["splats"]
    assert np.array_equal(pc.point.positions.numpy(), s.means)
    assert np.array_equal(pc.point["object_id"].numpy().reshape(-1), s.object_ids)
    assert np.array_equal(pc.point["f_dc"].numpy(), encode_colors(s.colors))
    np.testing.assert_allclose(decode_colors(pc.point["f_dc"].numpy()), s.colors, atol=1e-6)
    np.testing.assert_allclose(1 / (1 + np.exp(-pc.point["opacity"].numpy().reshape(-1).astype(np.float64))),
                               s.opacities, atol=1e-6)
    # open3d recognises the 3DGS convention: it activates the log-scales (exp); isotropic = 3 equal scales
    np.testing.assert_allclose(pc.point["scale"].numpy(), np.exp(np.repeat(s.log_scales, 3, axis=1)), rtol=1e-6)
    assert np.array_equal(pc.point["rot"].numpy(), s.rotations)


def test_writer_rejects_bad_input(tmp_path):
    c = make_content(seed=2, n_keyframes=1, n_splats=16)
    with pytest.raises(ms.MapInputError, match="rgb"):
        with ms.MapWriter.create(tmp_path / "m", intrinsics=INTR) as w:
            w.add_keyframe(frame_index=0, stamp_ns=0, world_from_camera=np.eye(4),
                           rgb=np.zeros((10, 10, 3), np.uint8), depth_m=np.zeros((24, 32), np.float32))
    with pytest.raises(ms.MapInputError, match="keyframe 5"):
        with ms.MapWriter.create(tmp_path / "m", intrinsics=INTR) as w:
            w.add_observation(ms.Observation(5, 1, (0, 0, 1, 1), 3))
    with pytest.raises(ms.MapInputError, match=r"object ids with no MapObject: \[1, 2, 3\]"):
        with ms.MapWriter.create(tmp_path / "m", intrinsics=INTR) as w:
            w.set_splats(make_splats(40))
    with pytest.raises(ms.MapInputError, match="unit rows"):
        with ms.MapWriter.create(tmp_path / "m", intrinsics=INTR) as w:
            w.set_classes(["a"], np.ones((1, 4)), embedder="x")
    with pytest.raises(ms.MapInputError, match=r"log_scales must be \(N, 1\) or \(N, 3\)"):
        ms.Splats(means=np.zeros((3, 3)), log_scales=np.zeros((3, 2)), rotations=np.zeros((3, 4)),
                  colors=np.zeros((3, 3)), opacities=np.zeros(3), object_ids=np.zeros(3))
    with pytest.raises(ms.MapInputError, match="source log"):
        ms.MapWriter.create(tmp_path / "m", intrinsics=INTR, source_log=tmp_path / "missing.mcap")
    assert list(tmp_path.iterdir()) == []   # nothing left behind by any failed write


def test_empty_map(tmp_path):
    with ms.MapWriter.create(tmp_path / "empty", intrinsics=INTR):
        pass
    m = ms.open_map(tmp_path / "empty")
    assert len(m.splats) == 0 and m.objects == [] and m.search_classes(np.ones(4), 3) == []
    assert len(m.splats_in_box([-1, -1, -1], [1, 1, 1])) == 0 and len(m.frame_poses()) == 0
    assert ms.verify(tmp_path / "empty").ok
