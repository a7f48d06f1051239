"""Format version 1 (goslam 0.0.x): reader and migration to version 2.

Version-1 layout: manifest.json (no checksums; `num_splats`, `classes: {embedder, labels}`), map.sqlite with schema
1 (poses as JSON text, no centroids, no classes table), splats.npz (the Splats arrays), classes.npy (C, D) float32,
keyframes/NNNNNN_rgb.png and NNNNNN_depth.png. Opening one runs the SQL migrations on an in-memory copy of the
database, so the rest of mapstore only ever sees schema 2. `mapstore.migrate(path)` (in _migrate.py) rewrites the map
as version 2.
"""
from __future__ import annotations

import sqlite3
import zipfile
from pathlib import Path

import numpy as np

from . import _db, _manifest as mf
from ._errors import CorruptMapError, MapInputError
from ._types import Splats

V1_SPLATS = "splats.npz"
V1_CLASSES = "classes.npy"
V1_FILES = (mf.SQLITE, V1_SPLATS)


def _load_splats_v1(path: Path, manifest: dict) -> Splats:
    try:
        with np.load(path / V1_SPLATS) as z:
            s = Splats(means=z["means"], log_scales=z["log_scales"], rotations=z["rotations"], colors=z["colors"],
                       opacities=z["opacities"], object_ids=z["object_ids"].astype(np.int32))
    except FileNotFoundError:
        raise CorruptMapError(V1_SPLATS, "is missing") from None
    except (KeyError, ValueError, OSError, zipfile.BadZipFile, MapInputError) as e:
        raise CorruptMapError(V1_SPLATS, f"cannot be read ({e})") from None
    if s.count != manifest["num_splats"]:
        raise CorruptMapError(V1_SPLATS, f"holds {s.count} splats but the manifest records {manifest['num_splats']}")
    return s


def migrated_connection(path: Path, manifest: dict) -> sqlite3.Connection:
    """An in-memory copy of a v1 map.sqlite, migrated to schema 2 with the classes table filled."""
    db = path / mf.SQLITE
    if not db.is_file():
        raise CorruptMapError(mf.SQLITE, "is missing")
    try:
        src = _db.connect_readonly(db)
        mem = sqlite3.connect(":memory:", check_same_thread=False, isolation_level=None)
        src.backup(mem)
        src.close()
        version = _db.schema_version(mem)
        if version != 1:
            raise CorruptMapError(mf.SQLITE, f"schema version {version} does not match manifest format version 1")
        _db.migrate_connection(mem)
        labels = (manifest.get("classes") or {}).get("labels", [])
        mem.executemany("INSERT INTO classes (row, label, object_count) VALUES (?, ?, "
                        "(SELECT COUNT(*) FROM objects WHERE label = ?))",
                        [(i, s, s) for i, s in enumerate(labels)])
    except sqlite3.DatabaseError as e:
        raise CorruptMapError(mf.SQLITE, f"cannot be read or migrated ({e})") from None
    return mem


def load_v1(path: Path, manifest: dict) -> tuple[sqlite3.Connection, Splats, np.ndarray | None]:
    """The parts `mapstore.Map` is made of, read from a version-1 map: the migrated database, splats, class rows."""
    for rel in V1_FILES:
        if not (path / rel).is_file():
            raise CorruptMapError(rel, "is missing")
    conn = migrated_connection(path, manifest)
    splats = _load_splats_v1(path, manifest)
    emb = None
    if manifest.get("classes"):
        try:
            emb = np.load(path / V1_CLASSES).astype(np.float32)
        except (OSError, ValueError) as e:
            raise CorruptMapError(V1_CLASSES, f"cannot be read ({e})") from None
        if emb.ndim != 2 or emb.shape[0] != len(manifest["classes"]["labels"]):
            raise CorruptMapError(V1_CLASSES, f"has shape {emb.shape}, expected "
                                              f"({len(manifest['classes']['labels'])}, D)")
    return conn, splats, emb
