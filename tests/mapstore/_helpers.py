"""Test helpers: tiny maps with known content, and a writer of the old (format version 1) layout."""
from __future__ import annotations

import json
import sqlite3
from pathlib import Path

import numpy as np
from PIL import Image

import mapstore as ms

INTR = ms.Intrinsics(fx=40.0, fy=40.0, cx=15.5, cy=11.5, width=32, height=24)
LABELS = ["chair", "table", "lamp"]


def unit_rows(a: np.ndarray) -> np.ndarray:
    return (a / np.linalg.norm(a, axis=1, keepdims=True)).astype(np.float32)


def make_splats(n: int, *, seed: int = 0, isotropic: bool = True, n_objects: int = 3) -> ms.Splats:
    rng = np.random.default_rng(seed)
    rot = rng.normal(size=(n, 4)).astype(np.float32)
    rot /= np.linalg.norm(rot, axis=1, keepdims=True)
    ids = rng.integers(0, n_objects + 1, n).astype(np.int32)
    means = rng.uniform(-2, 2, (n, 3)).astype(np.float32)
    means[:, 0] += ids * 3.0   # objects side by side along x, so top-down colours separate
    return ms.Splats(
        means=means,
        log_scales=(rng.normal(size=(n, 1 if isotropic else 3)) - 4).astype(np.float32),
        rotations=rot,
        colors=rng.random((n, 3), dtype=np.float32),
        opacities=rng.uniform(0.001, 0.999, n).astype(np.float32),
        object_ids=ids,
    )


def make_content(seed: int = 0, *, n_splats: int = 500, n_keyframes: int = 3, isotropic: bool = True) -> dict:
    """Everything a small map holds, as plain arrays (the expected values of round-trip tests)."""
    rng = np.random.default_rng(seed)
    splats = make_splats(n_splats, seed=seed, isotropic=isotropic)
    kfs = []
    for i in range(n_keyframes):
        q = rng.normal(size=4)
        pose = ms.pose_from_quat_trans(q, rng.normal(size=3))
        depth_mm = rng.integers(0, 8000, (INTR.height, INTR.width)).astype(np.float64)
        kfs.append(dict(frame_index=i * 4, stamp_ns=1_700_000_000_000_000_000 + i * 133_000_000,
                        world_from_camera=pose,
                        rgb=rng.integers(0, 256, (INTR.height, INTR.width, 3), dtype=np.uint8),
                        depth_m=(depth_mm / 1000.0).astype(np.float32),
                        instances=rng.integers(0, 4, (INTR.height, INTR.width)).astype(np.uint16) if i % 2 == 0
                        else None))
    objects = []
    for oid in (1, 2, 3):
        sel = splats.means[splats.object_ids == oid].astype(np.float64)
        objects.append(ms.MapObject(oid, LABELS[oid - 1], sel.min(0), sel.max(0), int(len(sel))))
    obs = [ms.Observation(k, oid, (1.5 * oid, 2.0, 10.0 + oid, 20.25), 40 * oid + k)
           for k in range(n_keyframes) for oid in (1, 2, 3) if (k + oid) % 2 == 0 or oid == 1]
    f = 10
    stamps = 1_700_000_000_000_000_000 + np.arange(f, dtype=np.int64) * 33_333_333
    poses = np.stack([ms.pose_from_quat_trans(rng.normal(size=4), rng.normal(size=3)) for _ in range(f)])
    emb = unit_rows(rng.normal(size=(3, 16)))
    return dict(splats=splats, keyframes=kfs, objects=objects, observations=obs, stamps=stamps, poses=poses,
                labels=list(LABELS), embeddings=emb, metrics={"psnr_db": 31.25, "ate_cm": 1.5, "note": "test"},
                config={"preset": "fast", "stride": 2})


def write_map(path: Path, content: dict, *, source_log: Path | None = None) -> Path:
    with ms.MapWriter.create(path, intrinsics=INTR, source_log=source_log) as w:
        for kf in content["keyframes"]:
            w.add_keyframe(**kf)
        w.set_frame_poses(content["stamps"], content["poses"])
        w.set_splats(content["splats"])
        for o in content["objects"]:
            w.add_object(o)
        for ob in content["observations"]:
            w.add_observation(ob)
        w.set_classes(content["labels"], content["embeddings"], embedder="test-embedder")
        w.set_metrics(content["metrics"])
        w.set_config(content["config"])
    return path


# -- the old layout (format version 1, goslam 0.0.x), written independently of mapstore's own code ----------------
_V1_DDL = [
    "CREATE TABLE schema_version (version INTEGER PRIMARY KEY)",
    "CREATE TABLE keyframes (id INTEGER PRIMARY KEY, frame_index INTEGER NOT NULL, stamp_ns INTEGER NOT NULL, "
    "pose TEXT NOT NULL, rgb_file TEXT NOT NULL, depth_file TEXT NOT NULL)",
    "CREATE TABLE objects (id INTEGER PRIMARY KEY, label TEXT NOT NULL, "
    "min_x REAL NOT NULL, min_y REAL NOT NULL, min_z REAL NOT NULL, max_x REAL NOT NULL, max_y REAL NOT NULL, "
    "max_z REAL NOT NULL, splat_count INTEGER NOT NULL)",
    "CREATE TABLE observations (keyframe_id INTEGER NOT NULL, object_id INTEGER NOT NULL, "
    "x0 REAL NOT NULL, y0 REAL NOT NULL, x1 REAL NOT NULL, y1 REAL NOT NULL, pixel_count INTEGER NOT NULL)",
    "CREATE TABLE frame_poses (frame_index INTEGER PRIMARY KEY, stamp_ns INTEGER NOT NULL, pose TEXT NOT NULL)",
    "CREATE TABLE metrics (key TEXT PRIMARY KEY, value TEXT NOT NULL)",
    "CREATE TABLE config (json TEXT NOT NULL)",
    "INSERT INTO schema_version (version) VALUES (1)",
]


def write_v1_map(path: Path, content: dict) -> Path:
    """Write `content` in the version-1 layout (no checksums, splats.npz, classes.npy, JSON poses)."""
    path.mkdir()
    (path / "keyframes").mkdir()
    conn = sqlite3.connect(path / "map.sqlite")
    for sql in _V1_DDL:
        conn.execute(sql)
    for i, kf in enumerate(content["keyframes"]):
        rgb, depth = f"keyframes/{i:06d}_rgb.png", f"keyframes/{i:06d}_depth.png"
        Image.fromarray(kf["rgb"]).save(path / rgb)
        Image.fromarray(np.rint(kf["depth_m"].astype(np.float64) * 1000).astype(np.uint16)).save(path / depth)
        conn.execute("INSERT INTO keyframes VALUES (?, ?, ?, ?, ?, ?)",
                     (i, kf["frame_index"], kf["stamp_ns"], json.dumps(kf["world_from_camera"].reshape(-1).tolist()),
                      rgb, depth))
    for o in content["objects"]:
        conn.execute("INSERT INTO objects VALUES (?, ?, ?, ?, ?, ?, ?, ?, ?)",
                     (o.id, o.label, *map(float, o.bbox_min), *map(float, o.bbox_max), o.splat_count))
    for ob in content["observations"]:
        conn.execute("INSERT INTO observations VALUES (?, ?, ?, ?, ?, ?, ?)",
                     (ob.keyframe_id, ob.object_id, *ob.box_xyxy, ob.pixel_count))
    for i, (s, p) in enumerate(zip(content["stamps"], content["poses"])):
        conn.execute("INSERT INTO frame_poses VALUES (?, ?, ?)", (i, int(s), json.dumps(p.reshape(-1).tolist())))
    for k, v in content["metrics"].items():
        conn.execute("INSERT INTO metrics VALUES (?, ?)", (k, json.dumps(v)))
    conn.execute("INSERT INTO config VALUES (?)", (json.dumps(content["config"]),))
    conn.commit()
    conn.close()
    s = content["splats"]
    np.savez(path / "splats.npz", means=s.means, log_scales=s.log_scales, rotations=s.rotations, colors=s.colors,
             opacities=s.opacities, object_ids=s.object_ids)
    np.save(path / "classes.npy", content["embeddings"])
    (path / "manifest.json").write_text(json.dumps({
        "format_version": 1, "created_by": "goslam 0.0.9", "source_log": None, "intrinsics": INTR.to_dict(),
        "num_splats": s.count, "classes": {"embedder": "test-embedder", "labels": content["labels"]}}))
    return path
