"""map.sqlite: the table layout (schema version 2), the historical version-1 layout and the SQL migrations.

Poses are stored as 16 REAL columns p00..p33 (row-major world_from_camera), so they round-trip bit-exactly.
Metrics values are JSON text; config is one JSON document.
"""
from __future__ import annotations

import sqlite3

SCHEMA_VERSION = 2

POSE_COLUMNS = [f"p{r}{c}" for r in range(4) for c in range(4)]
_POSE_DDL = ", ".join(f"{c} REAL NOT NULL" for c in POSE_COLUMNS)

# Optional per-keyframe colour at a higher resolution, for query-time re-segmentation (same camera; the intrinsics
# of that image). Maps written before it existed lack the table: readers check for it (`has_table`).
SEGMENTATION_IMAGES_DDL = ("CREATE TABLE segmentation_images (keyframe_id INTEGER PRIMARY KEY, file TEXT NOT NULL, "
                           "width INTEGER NOT NULL, height INTEGER NOT NULL, fx REAL NOT NULL, fy REAL NOT NULL, "
                           "cx REAL NOT NULL, cy REAL NOT NULL)")

# Optional per-keyframe render quality of the final map (mapper build, issue 17): PSNR and depth L1 of the map
# rendered from the keyframe's pose against the stored keyframe, the render's colour std (0-255), the largest
# fraction of the view one Gaussian covers at alpha >= 0.5, and whether the view is degenerate. Added within
# version 2 like segmentation_images: maps written before lack the table (`has_table`). depth_l1_cm is NULL when
# the keyframe has no valid depth; psnr_db may be +inf (a perfect render).
# Later within version 2 (issue 17, per-keyframe exposure): psnr_db is measured under the keyframe's exposure
# exposure_{gain,bias}_{r,g,b} (observed ~ gain * rendered + bias per channel, colours in [0, 1]; NULL: none, i.e.
# identity), psnr_raw_db on the render as it is. Tables written before lack these columns (`KEYFRAME_QUALITY_NEW`).
KEYFRAME_QUALITY_EXPOSURE = tuple(f"exposure_{k}_{c}" for k in ("gain", "bias") for c in "rgb")
KEYFRAME_QUALITY_NEW = ("psnr_raw_db", *KEYFRAME_QUALITY_EXPOSURE)
KEYFRAME_QUALITY_DDL = ("CREATE TABLE keyframe_quality (keyframe_id INTEGER PRIMARY KEY, psnr_db REAL NOT NULL, "
                        "depth_l1_cm REAL, render_std REAL NOT NULL, max_coverage REAL NOT NULL, "
                        "degenerate INTEGER NOT NULL, " + ", ".join(f"{c} REAL" for c in KEYFRAME_QUALITY_NEW) + ")")

SCHEMA_V2 = [
    "CREATE TABLE schema_version (version INTEGER PRIMARY KEY)",
    f"CREATE TABLE keyframes (id INTEGER PRIMARY KEY, frame_index INTEGER NOT NULL, stamp_ns INTEGER NOT NULL, "
    f"{_POSE_DDL}, rgb_file TEXT NOT NULL, depth_file TEXT NOT NULL, instances_file TEXT)",
    "CREATE TABLE objects (id INTEGER PRIMARY KEY, label TEXT NOT NULL, "
    "min_x REAL NOT NULL, min_y REAL NOT NULL, min_z REAL NOT NULL, max_x REAL NOT NULL, max_y REAL NOT NULL, "
    "max_z REAL NOT NULL, splat_count INTEGER NOT NULL, "
    "centroid_x REAL NOT NULL, centroid_y REAL NOT NULL, centroid_z REAL NOT NULL)",
    "CREATE TABLE observations (keyframe_id INTEGER NOT NULL, object_id INTEGER NOT NULL, "
    "x0 REAL NOT NULL, y0 REAL NOT NULL, x1 REAL NOT NULL, y1 REAL NOT NULL, pixel_count INTEGER NOT NULL)",
    "CREATE INDEX observations_object ON observations (object_id)",
    "CREATE INDEX observations_keyframe ON observations (keyframe_id)",
    "CREATE TABLE classes (row INTEGER PRIMARY KEY, label TEXT NOT NULL UNIQUE, object_count INTEGER NOT NULL)",
    f"CREATE TABLE frame_poses (frame_index INTEGER PRIMARY KEY, stamp_ns INTEGER NOT NULL, {_POSE_DDL})",
    "CREATE TABLE metrics (key TEXT PRIMARY KEY, value TEXT NOT NULL)",
    "CREATE TABLE config (json TEXT NOT NULL)",
    SEGMENTATION_IMAGES_DDL,
    KEYFRAME_QUALITY_DDL,
    "INSERT INTO schema_version (version) VALUES (2)",
]

# Version 1 (goslam 0.0.x): poses as a JSON list of 16 numbers, no instance images, no centroids, classes kept
# outside the database (classes.json + classes.npy), splats in splats.npz. Kept for reference and tests.
SCHEMA_V1 = [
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

_POSE_FROM_JSON = ", ".join(f"json_extract(pose, '$[{i}]')" for i in range(16))

# MIGRATIONS[v] turns schema v into v + 1. Pure SQL, run in one transaction. Classes are not in a v1 database:
# the v1 reader fills the (new, empty) classes table from classes.json after these steps.
MIGRATIONS: dict[int, list[str]] = {
    1: [
        f"CREATE TABLE keyframes_v2 (id INTEGER PRIMARY KEY, frame_index INTEGER NOT NULL, "
        f"stamp_ns INTEGER NOT NULL, {_POSE_DDL}, rgb_file TEXT NOT NULL, depth_file TEXT NOT NULL, "
        f"instances_file TEXT)",
        f"INSERT INTO keyframes_v2 SELECT id, frame_index, stamp_ns, {_POSE_FROM_JSON}, rgb_file, depth_file, NULL "
        f"FROM keyframes",
        "DROP TABLE keyframes",
        "ALTER TABLE keyframes_v2 RENAME TO keyframes",
        f"CREATE TABLE frame_poses_v2 (frame_index INTEGER PRIMARY KEY, stamp_ns INTEGER NOT NULL, {_POSE_DDL})",
        f"INSERT INTO frame_poses_v2 SELECT frame_index, stamp_ns, {_POSE_FROM_JSON} FROM frame_poses",
        "DROP TABLE frame_poses",
        "ALTER TABLE frame_poses_v2 RENAME TO frame_poses",
        # v1 had no centroid: the box centre is the best the database alone knows.
        "CREATE TABLE objects_v2 (id INTEGER PRIMARY KEY, label TEXT NOT NULL, "
        "min_x REAL NOT NULL, min_y REAL NOT NULL, min_z REAL NOT NULL, max_x REAL NOT NULL, max_y REAL NOT NULL, "
        "max_z REAL NOT NULL, splat_count INTEGER NOT NULL, "
        "centroid_x REAL NOT NULL, centroid_y REAL NOT NULL, centroid_z REAL NOT NULL)",
        "INSERT INTO objects_v2 SELECT id, label, min_x, min_y, min_z, max_x, max_y, max_z, splat_count, "
        "(min_x + max_x) / 2, (min_y + max_y) / 2, (min_z + max_z) / 2 FROM objects",
        "DROP TABLE objects",
        "ALTER TABLE objects_v2 RENAME TO objects",
        "CREATE INDEX observations_object ON observations (object_id)",
        "CREATE INDEX observations_keyframe ON observations (keyframe_id)",
        "CREATE TABLE classes (row INTEGER PRIMARY KEY, label TEXT NOT NULL UNIQUE, object_count INTEGER NOT NULL)",
        SEGMENTATION_IMAGES_DDL,
        KEYFRAME_QUALITY_DDL,
        "INSERT INTO schema_version (version) VALUES (2)",
    ],
}


def schema_version(conn: sqlite3.Connection) -> int:
    """The highest version recorded in `schema_version` (raises sqlite3.Error when the table is missing)."""
    row = conn.execute("SELECT MAX(version) FROM schema_version").fetchone()
    return int(row[0]) if row and row[0] is not None else 0


def migrate_connection(conn: sqlite3.Connection, *, to_version: int = SCHEMA_VERSION) -> list[int]:
    """Apply MIGRATIONS in order inside one transaction; returns the versions migrated from."""
    done = []
    current = schema_version(conn)
    if current > to_version:
        raise ValueError(f"database schema version {current} is newer than {to_version}")
    conn.execute("BEGIN")
    try:
        while current < to_version:
            for sql in MIGRATIONS[current]:
                conn.execute(sql)
            done.append(current)
            current += 1
        conn.execute("COMMIT")
    except BaseException:
        conn.execute("ROLLBACK")
        raise
    return done


def table_columns(conn: sqlite3.Connection) -> dict[str, list[tuple[str, str, int]]]:
    """{table: [(column, declared type, notnull), ...]} for every user table, to compare layouts."""
    out = {}
    for (name,) in conn.execute("SELECT name FROM sqlite_master WHERE type = 'table' ORDER BY name"):
        out[name] = [(r[1], r[2], r[3]) for r in conn.execute(f"PRAGMA table_info({name})")]
    return out


def has_table(conn: sqlite3.Connection, name: str) -> bool:
    return conn.execute("SELECT 1 FROM sqlite_master WHERE type = 'table' AND name = ?", (name,)).fetchone() is not None


def connect_readonly(path) -> sqlite3.Connection:
    """Read-only connection; `immutable=1` because a committed map never changes (no locks, no -wal/-shm files)."""
    from urllib.parse import quote

    conn = sqlite3.connect(f"file:{quote(str(path))}?mode=ro&immutable=1", uri=True, check_same_thread=False,
                           isolation_level=None)
    return conn
