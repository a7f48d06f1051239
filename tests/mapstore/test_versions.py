"""Format version 1 opens (migrated in memory), migrates to version 2 on disk; newer versions are refused."""
from __future__ import annotations

import sqlite3

import numpy as np
import pytest

import mapstore as ms
from mapstore import _db, cli

from ._helpers import write_v1_map


@pytest.fixture
def v1_map(tmp_path, content):
    return write_v1_map(tmp_path / "old", content)


def test_v1_map_opens(v1_map, content):
    m = ms.open_map(v1_map)
    assert m.format_version == 1
    s = content["splats"]
    for name in ("means", "log_scales", "rotations", "colors", "opacities", "object_ids"):
        assert np.array_equal(getattr(m.splats, name), getattr(s, name)), name
    assert [(o.id, o.label, o.splat_count) for o in m.objects] == [(o.id, o.label, o.splat_count)
                                                                     for o in content["objects"]]
    for o, want in zip(m.objects, content["objects"]):
        assert np.array_equal(o.bbox_min, want.bbox_min) and np.array_equal(o.bbox_max, want.bbox_max)
        np.testing.assert_allclose(o.centroid, (want.bbox_min + want.bbox_max) / 2)   # v1 had none: box centre
    assert m.observations == content["observations"]
    fp = m.frame_poses()
    assert np.array_equal(fp.world_from_camera, content["poses"])    # JSON text -> REAL columns, exact
    for k, kf in zip(m.keyframes, content["keyframes"]):
        assert np.array_equal(m.keyframe_pose(k.id), kf["world_from_camera"])
        assert np.array_equal(m.keyframe_rgb(k.id), kf["rgb"])
        assert np.array_equal(m.keyframe_depth(k.id), kf["depth_m"])
        assert m.keyframe_instances(k.id) is None
    assert [c.label for c in m.classes] == content["labels"]
    assert m.search_classes(content["embeddings"][1], 1)[0][0] == "table"
    assert m.metrics == content["metrics"] and m.config == content["config"]
    assert m.keyframes_showing([3]) == sorted({o.keyframe_id for o in content["observations"] if o.object_id == 3})
    rep = ms.verify(v1_map)
    assert rep.ok and rep.notes and "no checksums" in rep.notes[0]


def test_sql_migration_gives_the_v2_layout(v1_map, tmp_path):
    mem = sqlite3.connect(":memory:", isolation_level=None)
    src = sqlite3.connect(v1_map / "map.sqlite")
    src.backup(mem)
    src.close()
    assert _db.migrate_connection(mem) == [1]
    fresh = sqlite3.connect(":memory:")
    for sql in _db.SCHEMA_V2:
        fresh.execute(sql)
    assert _db.table_columns(mem) == _db.table_columns(fresh)
    idx = lambda c: sorted(r[0] for r in c.execute("SELECT name FROM sqlite_master WHERE type='index' "  # noqa: E731
                                                   "AND name NOT LIKE 'sqlite_%'"))
    assert idx(mem) == idx(fresh)
    assert _db.schema_version(mem) == 2


def test_migrate_in_place(v1_map, content, capsys):
    assert cli.main(["migrate", str(v1_map)]) == 0
    m = ms.open_map(v1_map)
    assert m.format_version == 2 and ms.verify(v1_map).ok
    assert np.array_equal(m.splats.means, content["splats"].means)
    assert np.array_equal(m.frame_poses().world_from_camera, content["poses"])
    assert np.array_equal(m.keyframe_depth(2), content["keyframes"][2]["depth_m"])
    for o in m.objects:     # now the writer's rule: mean of the object's splats
        sel = content["splats"].means[content["splats"].object_ids == o.id].astype(np.float64)
        np.testing.assert_allclose(o.centroid, sel.mean(0), atol=1e-12)
    assert m.search_classes(content["embeddings"][0], 1)[0][0] == "chair"
    assert sorted(p.name for p in v1_map.parent.iterdir()) == ["old"]
    with pytest.raises(ms.MapInputError, match="already format version 2"):
        ms.migrate(v1_map)


def test_newer_v1_sqlite_mismatch_detected(v1_map):
    conn = sqlite3.connect(v1_map / "map.sqlite")
    conn.execute("UPDATE schema_version SET version = 7")
    conn.commit()
    conn.close()
    with pytest.raises(ms.CorruptMapError, match="map.sqlite.*schema version 7"):
        ms.open_map(v1_map)
    assert any(p.file == "map.sqlite" for p in ms.verify(v1_map).problems)
