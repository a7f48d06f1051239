"""The `mapstore` commands (CONTRACT.md section 2)."""
from __future__ import annotations

import json
import subprocess
import sys

import numpy as np
import pytest
from PIL import Image

import mapstore as ms
from mapstore import cli
from mapstore._render import BACKGROUND, HIGHLIGHT, object_color


def run(capsys, *argv) -> tuple[int, str, str]:
    capsys.readouterr()
    rc = cli.main([str(a) for a in argv])
    cap = capsys.readouterr()
    return rc, cap.out, cap.err


def test_inspect_json(built_map, content, capsys):
    rc, out, _ = run(capsys, "inspect", built_map, "--json")
    assert rc == 0
    info = json.loads(out)
    assert (info["frames"], info["keyframes"], info["splats"], info["objects"]) == (10, 3, 500, 3)
    assert [c["label"] for c in info["classes"]] == content["labels"]
    assert info["metrics"] == content["metrics"]
    assert info["sizes_bytes"]["total"] == sum(p.stat().st_size for p in built_map.rglob("*") if p.is_file())
    rc, out, _ = run(capsys, "inspect", built_map)
    assert rc == 0 and "splats       500" in out


def test_objects_json(built_map, content, capsys):
    rc, out, _ = run(capsys, "objects", built_map, "--json")
    rows = json.loads(out)
    assert rc == 0 and [r["id"] for r in rows] == [1, 2, 3]
    for r, o in zip(rows, content["objects"]):
        assert r["label"] == o.label and r["splat_count"] == o.splat_count
        assert r["bbox_min"] == o.bbox_min.tolist() and r["bbox_max"] == o.bbox_max.tolist()
        assert r["keyframes"] == sorted({ob.keyframe_id for ob in content["observations"] if ob.object_id == o.id})
    rc, out, _ = run(capsys, "objects", built_map)
    assert rc == 0 and "chair" in out and "lamp" in out


def test_trajectory_tum(built_map, content, capsys, tmp_path):
    rc, out, _ = run(capsys, "trajectory", built_map)
    assert rc == 0
    lines = [l for l in out.splitlines() if not l.startswith("#")]
    assert len(lines) == 10
    for line, stamp, pose in zip(lines, content["stamps"], content["poses"]):
        f = line.split()
        assert len(f) == 8
        assert f[0] == f"{stamp // 10**9}.{stamp % 10**9:09d}"
        t, (qx, qy, qz, qw) = np.array(f[1:4], float), np.array(f[4:8], float)
        np.testing.assert_allclose(t, pose[:3, 3], atol=1e-8)
        np.testing.assert_allclose(ms.quat_to_matrix([qw, qx, qy, qz]), pose[:3, :3], atol=1e-7)
    rc, _, _ = run(capsys, "trajectory", built_map, "--out", tmp_path / "traj.txt")
    assert rc == 0 and (tmp_path / "traj.txt").read_text() == out
    rc, out, _ = run(capsys, "trajectory", built_map, "--json")
    rows = json.loads(out)
    assert rc == 0 and [r["stamp_ns"] for r in rows] == [int(s) for s in content["stamps"]]
    np.testing.assert_allclose([[r["tx"], r["ty"], r["tz"]] for r in rows],
                               [p[:3, 3] for p in content["poses"]], atol=1e-8)


def test_export_ply(built_map, capsys, tmp_path):
    rc, _, _ = run(capsys, "export", built_map, "--ply", tmp_path / "out.ply")
    assert rc == 0 and (tmp_path / "out.ply").read_bytes() == (built_map / "splats.ply").read_bytes()
    rc, _, err = run(capsys, "export", built_map, "--ply", tmp_path / "nodir" / "out.ply")
    assert rc == 2 and "does not exist" in err


def _colour_count(img: np.ndarray, rgb) -> int:
    return int(np.all(img == np.array(rgb, np.uint8), axis=-1).sum())


def test_render_top_down(built_map, capsys, tmp_path):
    out = tmp_path / "top.png"
    rc, _, _ = run(capsys, "render", built_map, "--out", out, "--top-down")
    assert rc == 0
    img = np.asarray(Image.open(out).convert("RGB"))
    assert img.shape == (800, 800, 3)
    cols = [object_color(i) for i in (0, 1, 2, 3)]
    assert len(set(cols)) == 4
    assert min(np.abs(np.subtract(a, b)).sum() for i, a in enumerate(cols) for b in cols[i + 1:]) > 60
    for c in cols:                  # every object (and the unlabelled grey) shows up in its own colour
        assert _colour_count(img, c) > 50
    assert _colour_count(img, BACKGROUND) > 0.5 * 800 * 800
    rc, _, _ = run(capsys, "render", built_map, "--out", tmp_path / "small.png", "--size", 300)
    assert rc == 0 and Image.open(tmp_path / "small.png").size == (300, 300)


def test_render_highlight(built_map, capsys, tmp_path):
    out = tmp_path / "hi.png"
    rc, _, err = run(capsys, "render", built_map, "--out", out, "--highlight", "Chair")
    assert rc == 0 and "[1]" in err and "substring" in err     # the test embedder is not installed
    img = np.asarray(Image.open(out).convert("RGB"))
    assert _colour_count(img, HIGHLIGHT) > 400                   # the chair's thick box
    assert _colour_count(img, object_color(1)) > 50              # chair splats keep their colour
    assert _colour_count(img, object_color(2)) == 0              # other objects are dimmed
    rc, out_json, err = run(capsys, "render", built_map, "--out", out, "--highlight", "Chair", "--json")
    reply = json.loads(out_json)
    assert rc == 0 and err == "" and reply["highlighted_objects"] == [1] and reply["width"] == img.shape[1]


def test_render_top_down_library_path(built_map, tmp_path):
    m = ms.open_map(built_map)
    path = np.array([[0.0, 0.0, 0.5], [3.0, 1.0, 0.5], [9.0, -1.0, 0.5]])
    img = ms.render_top_down(m, path_xyz=path, highlight_ids=[3], out=tmp_path / "p.png", size_px=400)
    assert img.size == (400, 400) and Image.open(tmp_path / "p.png").size == (400, 400)
    assert _colour_count(np.asarray(img), (0, 170, 0)) > 10    # the start marker


def test_render_keyframe(built_map, capsys, tmp_path):
    out = tmp_path / "kf.png"
    rc, _, err = run(capsys, "render", built_map, "--out", out, "--keyframe", 1)
    assert rc == 0, err
    img = np.asarray(Image.open(out).convert("RGB"))
    m = ms.open_map(built_map)
    f = 10    # 32 px keyframes enlarged to >= 320 px per half
    assert img.shape == (24 * f, 2 * 32 * f, 3)
    stored = np.repeat(np.repeat(m.keyframe_rgb(1), f, axis=0), f, axis=1)
    assert np.array_equal(img[60:, :320], stored[60:])          # left half is the stored keyframe (below labels)
    rc, _, err = run(capsys, "render", built_map, "--out", out, "--keyframe", 9)
    assert rc == 2 and "no keyframe 9" in err


def test_errors_and_exit_codes(tmp_path, capsys):
    rc, _, err = run(capsys, "inspect", tmp_path / "nothing")
    assert rc == 2 and err.count("\n") == 1 and "not a goslam map" in err
    rc, _, err = run(capsys, "verify", tmp_path / "nothing")
    assert rc == 1 and "nothing" in err
    with pytest.raises(SystemExit) as e:
        cli.main(["render", str(tmp_path), "--out", "x.png", "--keyframe", "1", "--top-down"])
    assert e.value.code == 2


def test_console_script(built_map, tmp_path):
    exe = [sys.executable, "-m", "mapstore.cli"]
    r = subprocess.run(exe + ["inspect", str(built_map), "--json"], capture_output=True, text=True, timeout=60)
    assert r.returncode == 0 and json.loads(r.stdout)["splats"] == 500
    r = subprocess.run(exe + ["objects", str(tmp_path)], capture_output=True, text=True, timeout=60)
    assert r.returncode == 2 and "no manifest.json" in r.stderr


def test_render_keyframe_without_rasterizer(built_map, capsys, tmp_path, monkeypatch):
    monkeypatch.setitem(sys.modules, "splatraster", None)     # makes `from splatraster import ...` fail
    rc, _, err = run(capsys, "render", built_map, "--out", tmp_path / "kf.png", "--keyframe", 0)
    assert rc == 2 and "splatraster.rasterize is unavailable" in err and err.count("\n") == 1
    assert not (tmp_path / "kf.png").exists()


def test_highlight_uses_the_class_index(built_map, content, monkeypatch):
    """With the map's embedder available, the best class wins even when no label contains the text."""
    from mapstore._render import match_objects, plugin_embedder

    class FakeEmbedder:
        name, dim = "test-embedder", 16

        def embed(self, texts):
            return content["embeddings"][[1]]       # everything means "table"

    import mapper.embed

    seen = []
    monkeypatch.setattr(mapper.embed, "make_embedder", lambda spec, **kw: seen.append(spec) or FakeEmbedder())
    m = ms.open_map(built_map)
    embedder = plugin_embedder(m.embedder)  # found through the entry point mapper registers
    ids, how = match_objects(m, "desk", embedder=embedder)
    assert seen == ["test-embedder"] and ids == [2] and "class 'table'" in how
    ids, how = match_objects(m, "lamp", embedder=embedder)     # substring hits are kept too
    assert ids == [2, 3]


def test_trajectory_falls_back_to_keyframes(tmp_path, capsys):
    from ._helpers import INTR, make_content

    c = make_content(seed=9, n_splats=8, n_keyframes=2)
    with ms.MapWriter.create(tmp_path / "m", intrinsics=INTR) as w:   # no set_frame_poses
        for kf in c["keyframes"]:
            w.add_keyframe(**kf)
    rc, out, _ = run(capsys, "trajectory", tmp_path / "m")
    lines = [l.split() for l in out.splitlines() if not l.startswith("#")]
    assert rc == 0 and len(lines) == 2
    np.testing.assert_allclose(np.array(lines[1][1:4], float), c["keyframes"][1]["world_from_camera"][:3, 3],
                               atol=1e-8)
