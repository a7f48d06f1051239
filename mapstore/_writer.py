"""MapWriter: builds a map in a sibling temp directory and commits it atomically.

Commit protocol (the manifest is the commit record):
1. everything but the manifest is written into `.{name}.tmp-XXXX` next to the target; map.sqlite is built in WAL
   mode, then checkpointed and switched to journal_mode=DELETE so the final file is self-contained;
2. every file is fsynced and hashed; manifest.json (sizes + sha256 of every other file) is written last;
3. the temp dir is renamed into place. A previous map at the target is first renamed to `.{name}.old-XXXX`,
   and deleted only after the new map is in place, so a failed rebuild never destroys it.
A build killed at any point leaves either the old map or the new one at `path` (plus a stray temp/backup dir,
which open_map refuses to open). Each temp dir records its writer (`.writer.json`: host, pid, process start time);
the next build of the same map removes the temp dirs whose writer ran on this host and is gone, and `verify`
lists the stale ones it sees.
"""
from __future__ import annotations

import datetime as _dt
import json
import logging
import math
import os
import shutil
import socket
import sqlite3
import tempfile
from dataclasses import dataclass
from pathlib import Path
from typing import Mapping, Sequence

import numpy as np

from . import _db, _images, _manifest as mf, _ply
from ._modes import honour_umask
from ._camera import Intrinsics
from ._errors import MapInputError, MapstoreError, MapWriteError
from ._types import KeyframeQuality, MapObject, Observation, Splats


log = logging.getLogger("mapstore")

OWNER_FILE = ".writer.json"   # inside a temp dir; removed before the files are hashed, so never part of a map


def _process_start_ticks(pid: int) -> int | None:
    """Start time of `pid` in clock ticks since boot (Linux /proc), None elsewhere: tells a reused pid apart."""
    try:
        with open(f"/proc/{pid}/stat", "rb") as f:
            # the command name (field 2) may hold spaces and parentheses: split after its closing ')'
            return int(f.read().rsplit(b")", 1)[1].split()[19])
    except (OSError, IndexError, ValueError):
        return None


def _pid_alive(pid: int, start_ticks: int | None) -> bool:
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except PermissionError:   # another user's live process
        pass
    if start_ticks is not None:
        now = _process_start_ticks(pid)
        if now is not None and now != start_ticks:
            return False      # the pid was reused by a later process
    return True


@dataclass(frozen=True)
class TempDir:
    """A `.NAME.tmp-*` directory next to a map: an unfinished or interrupted write."""

    path: Path
    host: str | None          # None: no owner record (an older goslam, or killed before it was written)
    pid: int | None
    stale: bool               # its writer ran on this host and is gone: safe to remove

    def describe(self) -> str:
        if self.host is None:
            return f"{self.path.name}: temp dir of an interrupted write with no owner record; remove it by hand " \
                   f"once no build of this map is running"
        if self.stale:
            return f"{self.path.name}: stale temp dir of a killed build (pid {self.pid} on {self.host} is gone); " \
                   f"the next build of this map removes it"
        return f"{self.path.name}: temp dir of a build in progress or on another host (pid {self.pid} on {self.host})"


def find_temp_dirs(path: str | Path) -> list[TempDir]:
    """The temp dirs of writes of the map `path` (`.NAME.tmp-*` beside it), each with its owner and staleness."""
    path = Path(path).absolute()
    out = []
    if not path.parent.is_dir():
        return out
    host = socket.gethostname()
    for d in sorted(path.parent.glob(f".{path.name}{mf.TEMP_MARK}*")):
        if not d.is_dir():
            continue
        try:
            owner = json.loads((d / OWNER_FILE).read_text(encoding="utf-8"))
            o_host, o_pid = str(owner["host"]), int(owner["pid"])
            ticks = owner.get("start_ticks")
            ticks = int(ticks) if ticks is not None else None
        except (OSError, ValueError, KeyError, TypeError):
            out.append(TempDir(d, None, None, False))
            continue
        stale = o_host == host and not _pid_alive(o_pid, ticks)
        out.append(TempDir(d, o_host, o_pid, stale))
    return out


def remove_stale_temp_dirs(path: str | Path) -> list[Path]:
    """Remove the stale temp dirs of the map `path` (writer on this host, process gone); returns what went."""
    removed = []
    for t in find_temp_dirs(path):
        if t.stale:
            shutil.rmtree(t.path, ignore_errors=True)
            if not t.path.exists():
                removed.append(t.path)
                log.info("removed %s", t.describe())
    return removed


def _creator_version() -> str:
    try:
        from importlib.metadata import version

        return version("goslam")
    except Exception:
        return "unknown"


def _pose_array(pose, what: str) -> np.ndarray:
    p = np.asarray(pose, dtype=np.float64)
    if p.shape != (4, 4) or not np.all(np.isfinite(p)):
        raise MapInputError(f"{what} must be a finite (4, 4) matrix, got shape {p.shape}")
    return p


def _json_safe(obj, what: str):
    try:
        return json.loads(json.dumps(obj, allow_nan=False, default=_json_default))
    except (TypeError, ValueError) as e:
        raise MapInputError(f"{what} is not JSON-serialisable: {e}") from None


def _json_default(o):
    if isinstance(o, np.generic):
        return o.item()
    if isinstance(o, np.ndarray):
        return o.tolist()
    if isinstance(o, Path):
        return str(o)
    raise TypeError(f"{type(o).__name__} is not JSON-serialisable")


class MapWriter:
    """Write a map; use `MapWriter.create(...)` as a context manager (commit on success, discard on exception)."""

    def __init__(self, path: Path, tmp_dir: Path, *, intrinsics: Intrinsics, source_log: dict | None,
                 replace: bool) -> None:
        self.path = path
        self.tmp_dir = tmp_dir
        self.intrinsics = intrinsics
        self._source_log = source_log
        self._replace = replace
        self._state = "open"
        self.removed_stale: tuple[Path, ...] = ()   # stale temp dirs of killed builds that create() removed
        mf.write_json_atomic(tmp_dir / OWNER_FILE, {"host": socket.gethostname(), "pid": os.getpid(),
                                                    "start_ticks": _process_start_ticks(os.getpid())})
        (tmp_dir / mf.KEYFRAMES_DIR).mkdir()
        import sqlite_utils

        self._db = sqlite_utils.Database(tmp_dir / mf.SQLITE)
        self._db.enable_wal()
        for sql in _db.SCHEMA_V2:
            self._db.execute(sql)
        self._db.conn.commit()
        self._keyframe_ids: list[int] = []
        self._keyframe_set: set[int] = set()
        self._segmentation: set[int] = set()
        self._frame_poses: tuple[np.ndarray, np.ndarray, np.ndarray] | None = None
        self._splats: Splats | None = None
        self._objects: dict[int, MapObject] = {}
        self._observations: list[Observation] = []
        self._classes: tuple[list[str], np.ndarray, str] | None = None
        self._metrics: dict = {}
        self._config: dict = {}
        self._keyframe_quality: list[dict] = []

    # -- construction -------------------------------------------------------------------------------------------
    @classmethod
    def create(cls, path: str | Path, *, intrinsics: Intrinsics, source_log: str | Path | None = None,
               source_log_sha256: str | None = None, replace: bool = True) -> "MapWriter":
        """Start writing the map `path` (its parent must exist).

        source_log: the log the map is built from; its path, size and sha256 go into the manifest (pass
        `source_log_sha256` when you already hashed it). replace: allow replacing an existing map at `path`
        (only ever a map or an empty directory; anything else is refused).
        """
        path = Path(path).absolute()
        if not isinstance(intrinsics, Intrinsics):
            raise MapInputError(f"intrinsics must be a mapstore.Intrinsics, got {type(intrinsics).__name__}")
        if not path.parent.is_dir():
            raise MapInputError(f"cannot create map {path}: parent directory {path.parent} does not exist")
        if path.exists():
            if not replace:
                raise MapWriteError(path, "exists (pass replace=True to rebuild it)")
            if not path.is_dir():
                raise MapWriteError(path, "exists and is not a directory; refusing to replace it")
            if not (path / mf.MANIFEST).exists() and any(path.iterdir()):
                raise MapWriteError(path, "exists, is not empty and is not a map; refusing to replace it")
        src = None
        if source_log is not None:
            log = Path(source_log)
            if not log.is_file():
                raise MapInputError(f"source log {log} does not exist")
            src = {"path": str(log.absolute()), "sha256": source_log_sha256 or mf.sha256_file(log),
                   "size": log.stat().st_size}
        removed = remove_stale_temp_dirs(path)
        tmp = Path(tempfile.mkdtemp(prefix=f".{path.name}{mf.TEMP_MARK}", dir=path.parent))
        try:
            honour_umask(tmp, directory=True)   # the map directory is this temp dir once renamed into place
            writer = cls(path, tmp, intrinsics=intrinsics, source_log=src, replace=replace)
            writer.removed_stale = tuple(removed)
            return writer
        except BaseException:
            shutil.rmtree(tmp, ignore_errors=True)
            raise

    def __enter__(self) -> "MapWriter":
        return self

    def __exit__(self, exc_type, exc, tb) -> bool:
        if exc_type is None:
            self.commit()
        else:
            self.abort()
        return False

    def _check_open(self) -> None:
        if self._state != "open":
            raise MapWriteError(self.path, f"the writer is already {self._state}")

    # -- content ------------------------------------------------------------------------------------------------
    def add_keyframe(self, *, frame_index: int, stamp_ns: int, world_from_camera: np.ndarray, rgb: np.ndarray,
                     depth_m: np.ndarray, instances: np.ndarray | None = None) -> int:
        """Store one keyframe; returns its id (0, 1, 2, ...).

        rgb (H, W, 3) uint8; depth_m (H, W) float metres (stored as uint16 mm, 0 = invalid); instances (H, W)
        uint16 or None; (H, W) must match the map intrinsics. world_from_camera (4, 4).
        """
        self._check_open()
        pose = _pose_array(world_from_camera, "add_keyframe world_from_camera")
        h, w = self.intrinsics.height, self.intrinsics.width
        for name, arr in (("rgb", rgb), ("depth_m", depth_m), ("instances", instances)):
            if arr is not None and np.shape(arr)[:2] != (h, w):
                raise MapInputError(f"keyframe {name} is {np.shape(arr)[1::-1][:2]} (W, H) but the map intrinsics "
                                 f"are {w}x{h}")
        kid = len(self._keyframe_ids)
        rgb_file = f"{mf.KEYFRAMES_DIR}/{kid:06d}_rgb.png"
        depth_file = f"{mf.KEYFRAMES_DIR}/{kid:06d}_depth.png"
        inst_file = f"{mf.KEYFRAMES_DIR}/{kid:06d}_instances.png" if instances is not None else None
        _images.write_rgb(self.tmp_dir / rgb_file, rgb)
        _images.write_depth(self.tmp_dir / depth_file, depth_m)
        if inst_file:
            _images.write_instances(self.tmp_dir / inst_file, instances)
        row = {"id": kid, "frame_index": int(frame_index), "stamp_ns": int(stamp_ns), "rgb_file": rgb_file,
               "depth_file": depth_file, "instances_file": inst_file}
        row.update(zip(_db.POSE_COLUMNS, (float(v) for v in pose.reshape(-1))))
        self._db["keyframes"].insert(row)
        self._keyframe_ids.append(kid)
        self._keyframe_set.add(kid)
        return kid

    def set_keyframe_pose(self, keyframe_id: int, world_from_camera: np.ndarray) -> None:
        """Replace the pose of keyframe `keyframe_id` (4, 4) world_from_camera: loop closure moves keyframes after
        they were written."""
        self._check_open()
        if keyframe_id not in self._keyframe_set:
            raise MapInputError(f"set_keyframe_pose: keyframe {keyframe_id} was never added")
        pose = _pose_array(world_from_camera, "set_keyframe_pose world_from_camera")
        self._db["keyframes"].update(int(keyframe_id), dict(zip(_db.POSE_COLUMNS, (float(v) for v in pose.reshape(-1)))))

    def add_segmentation_image(self, keyframe_id: int, rgb: np.ndarray, *, intrinsics: Intrinsics,
                               jpeg_quality: int = 90) -> str:
        """Store keyframe `keyframe_id`'s colour at a higher resolution, for query-time re-segmentation; returns
        its file name (relative to the map).

        rgb (h, w, 3) uint8 of the same view as the keyframe; intrinsics: that image's (h, w must match), the map's
        camera scaled (fx / width and fy / height within 1% of the map's). Stored as JPEG of `jpeg_quality`.
        """
        self._check_open()
        kid = int(keyframe_id)
        if kid not in self._keyframe_set:
            raise MapInputError(f"segmentation image for keyframe {kid}, which was never added")
        if kid in self._segmentation:
            raise MapInputError(f"segmentation image for keyframe {kid} added twice")
        if not isinstance(intrinsics, Intrinsics):
            raise MapInputError(f"segmentation image intrinsics must be a mapstore.Intrinsics, got "
                                f"{type(intrinsics).__name__}")
        if np.shape(rgb)[:2] != (intrinsics.height, intrinsics.width):
            shape = np.shape(rgb)
            size = f"{shape[1]}x{shape[0]}" if len(shape) >= 2 else f"of shape {shape}"
            raise MapInputError(f"segmentation image of keyframe {kid} is {size} but its intrinsics are "
                                f"{intrinsics.width}x{intrinsics.height}")
        mine = self.intrinsics
        for name, a, b in (("fx / width", intrinsics.fx / intrinsics.width, mine.fx / mine.width),
                           ("fy / height", intrinsics.fy / intrinsics.height, mine.fy / mine.height)):
            if not (math.isfinite(a) and abs(a - b) <= 0.01 * abs(b)):
                raise MapInputError(f"segmentation image of keyframe {kid}: intrinsics {name} {a:.4g} is not the "
                                    f"map camera's ({b:.4g}); it must be the same camera, scaled")
        rel = f"{mf.KEYFRAMES_DIR}/{kid:06d}_seg.jpg"
        _images.write_rgb_jpeg(self.tmp_dir / rel, rgb, quality=jpeg_quality)
        self._db["segmentation_images"].insert(
            {"keyframe_id": kid, "file": rel, "width": int(intrinsics.width), "height": int(intrinsics.height),
             "fx": float(intrinsics.fx), "fy": float(intrinsics.fy), "cx": float(intrinsics.cx),
             "cy": float(intrinsics.cy)})
        self._segmentation.add(kid)
        return rel

    def set_frame_poses(self, stamps_ns: Sequence[int] | np.ndarray, world_from_camera: np.ndarray, *,
                        frame_indices: Sequence[int] | np.ndarray | None = None) -> None:
        """The estimated trajectory: stamps_ns (F,), world_from_camera (F, 4, 4); frame_indices default 0..F-1."""
        self._check_open()
        stamps = np.asarray(stamps_ns, dtype=np.int64).reshape(-1)
        poses = np.asarray(world_from_camera, dtype=np.float64)
        if poses.shape != (stamps.shape[0], 4, 4):
            raise MapInputError(f"set_frame_poses: world_from_camera must be ({stamps.shape[0]}, 4, 4), got {poses.shape}")
        if not np.all(np.isfinite(poses)):
            raise MapInputError("set_frame_poses: poses contain NaN or inf")
        idx = np.arange(stamps.shape[0]) if frame_indices is None else np.asarray(frame_indices, np.int64).reshape(-1)
        if idx.shape != stamps.shape or len(np.unique(idx)) != len(idx):
            raise MapInputError("set_frame_poses: frame_indices must be unique, one per stamp")
        self._frame_poses = (idx, stamps, poses)

    def set_splats(self, splats: Splats) -> None:
        self._check_open()
        if not isinstance(splats, Splats):
            raise MapInputError(f"set_splats expects mapstore.Splats, got {type(splats).__name__}")
        self._splats = splats

    def add_object(self, obj: MapObject) -> None:
        self._check_open()
        if not isinstance(obj, MapObject):
            raise MapInputError(f"add_object expects mapstore.MapObject, got {type(obj).__name__}")
        if int(obj.id) in self._objects:
            raise MapInputError(f"object id {obj.id} added twice")
        self._objects[int(obj.id)] = obj

    def add_observation(self, obs: Observation) -> None:
        self._check_open()
        if not isinstance(obs, Observation):
            raise MapInputError(f"add_observation expects mapstore.Observation, got {type(obs).__name__}")
        self._observations.append(obs)

    def set_classes(self, labels: Sequence[str], embeddings: np.ndarray, *, embedder: str) -> None:
        """labels (C,) unique; embeddings (C, D) float32 unit rows (row i = labels[i]); embedder: its name."""
        self._check_open()
        labels = [str(s) for s in labels]
        emb = np.ascontiguousarray(np.asarray(embeddings, dtype=np.float32))
        if emb.ndim != 2 or emb.shape[0] != len(labels) or emb.shape[1] < 1:
            raise MapInputError(f"set_classes: embeddings must be ({len(labels)}, D), got {emb.shape}")
        if len(set(labels)) != len(labels):
            raise MapInputError("set_classes: labels must be unique")
        if any(not s for s in labels):
            raise MapInputError("set_classes: labels must be non-empty")
        norms = np.linalg.norm(emb, axis=1)
        if len(labels) and (not np.all(np.isfinite(norms)) or np.max(np.abs(norms - 1.0)) > 1e-3):
            raise MapInputError("set_classes: embeddings must be unit rows (|row| = 1)")
        if not embedder:
            raise MapInputError("set_classes: embedder name is required")
        self._classes = (labels, emb, str(embedder))

    def set_keyframe_quality(self, rows: Sequence[KeyframeQuality]) -> None:
        """Per-keyframe render quality of the final map (replaces any given before); each row names a keyframe
        already added, once. psnr_db may be +inf, depth_l1_cm nan (no valid depth); the rest must be finite."""
        self._check_open()
        seen: set[int] = set()
        out = []
        for r in rows:
            if not isinstance(r, KeyframeQuality):
                raise MapInputError(f"set_keyframe_quality: rows must be mapstore.KeyframeQuality, got "
                                    f"{type(r).__name__}")
            kid = int(r.keyframe_id)
            if kid not in self._keyframe_set:
                raise MapInputError(f"keyframe quality for keyframe {kid}, which was never added")
            if kid in seen:
                raise MapInputError(f"keyframe quality for keyframe {kid} given twice")
            seen.add(kid)
            psnr, l1, raw = float(r.psnr_db), float(r.depth_l1_cm), float(r.psnr_raw_db)
            exposure = [r.exposure_gain, r.exposure_bias]
            if (exposure[0] is None) != (exposure[1] is None) or any(
                    len(v) != 3 or not all(math.isfinite(float(x)) for x in v) for v in exposure if v is not None):
                raise MapInputError(f"keyframe quality of keyframe {kid}: the exposure needs a finite gain and bias "
                                    f"of 3 channels each, or neither: {r}")
            if math.isnan(psnr) or psnr == -math.inf or raw == -math.inf or l1 == math.inf or l1 < 0 or not (
                    math.isfinite(r.render_std) and math.isfinite(r.max_coverage) and 0 <= r.max_coverage <= 1):
                raise MapInputError(f"keyframe quality of keyframe {kid} is not valid: {r}")
            values = [None] * 6 if exposure[0] is None else [float(x) for v in exposure for x in v]
            out.append({"keyframe_id": kid, "psnr_db": psnr, "depth_l1_cm": None if math.isnan(l1) else l1,
                        "render_std": float(r.render_std), "max_coverage": float(r.max_coverage),
                        "degenerate": int(bool(r.degenerate)), "psnr_raw_db": None if math.isnan(raw) else raw,
                        **dict(zip(_db.KEYFRAME_QUALITY_EXPOSURE, values))})
        self._keyframe_quality = out

    def set_metrics(self, metrics: Mapping[str, object]) -> None:
        self._check_open()
        self._metrics.update(_json_safe(dict(metrics), "metrics"))

    def set_config(self, config: Mapping[str, object]) -> None:
        self._check_open()
        self._config = _json_safe(dict(config), "config")

    # -- commit -------------------------------------------------------------------------------------------------
    def abort(self) -> None:
        """Discard everything written; the previous map at `path` (if any) is untouched."""
        if self._state in ("committed", "aborted"):
            return
        self._state = "aborted"
        try:
            self._db.conn.close()
        except Exception:
            pass
        shutil.rmtree(self.tmp_dir, ignore_errors=True)

    def commit(self) -> Path:
        """Finish the map and move it into place; returns its path."""
        self._check_open()
        self._state = "committing"
        try:
            manifest = self._finish_files()
            mf.write_json_atomic(self.tmp_dir / mf.MANIFEST, manifest)
            mf.fsync_dir(self.tmp_dir / mf.KEYFRAMES_DIR)
            mf.fsync_dir(self.tmp_dir)
            self._swap_into_place()
        except BaseException as e:
            self._state = "open"
            self.abort()
            if isinstance(e, MapstoreError) or not isinstance(e, Exception):
                raise
            raise MapWriteError(self.path, f"{type(e).__name__}: {e}") from e
        self._state = "committed"
        return self.path

    def _finish_files(self) -> dict:
        splats = self._splats if self._splats is not None else Splats.empty()
        ids = np.asarray(splats.object_ids)
        known = set(self._objects)
        unknown = sorted(set(np.unique(ids).tolist()) - known - {0})
        if unknown:
            raise MapInputError(f"splats reference object ids with no MapObject: {unknown[:10]}")
        kf = set(self._keyframe_ids)
        for o in self._observations:
            if o.keyframe_id not in kf:
                raise MapInputError(f"observation names keyframe {o.keyframe_id}, which was never added")
            if o.object_id not in known:
                raise MapInputError(f"observation names object {o.object_id}, which was never added")

        # centroids: given, else the mean of the object's splats, else the box centre
        centroids: dict[int, np.ndarray] = {}
        if len(ids) and known:
            order = np.argsort(ids, kind="stable")
            sorted_ids = ids[order]
            means = np.asarray(splats.means, dtype=np.float64)[order]
            uniq, starts = np.unique(sorted_ids, return_index=True)
            sums = np.add.reduceat(means, starts, axis=0)
            counts = np.diff(np.append(starts, len(sorted_ids)))
            for u, s, c in zip(uniq.tolist(), sums, counts):
                centroids[u] = s / c
        labels_of = {}
        obj_rows = []
        for oid, o in sorted(self._objects.items()):
            c = o.centroid if o.centroid is not None else centroids.get(
                oid, (np.asarray(o.bbox_min, np.float64) + np.asarray(o.bbox_max, np.float64)) / 2)
            lo, hi = np.asarray(o.bbox_min, np.float64), np.asarray(o.bbox_max, np.float64)
            obj_rows.append({"id": oid, "label": o.label, "min_x": lo[0], "min_y": lo[1], "min_z": lo[2],
                             "max_x": hi[0], "max_y": hi[1], "max_z": hi[2], "splat_count": int(o.splat_count),
                             "centroid_x": float(c[0]), "centroid_y": float(c[1]), "centroid_z": float(c[2])})
            labels_of[o.label] = labels_of.get(o.label, 0) + 1
        db = self._db
        with db.conn:
            db["objects"].insert_all(({k: (float(v) if isinstance(v, np.floating) else v) for k, v in r.items()}
                                      for r in obj_rows), batch_size=1000)
            db["observations"].insert_all(
                ({"keyframe_id": o.keyframe_id, "object_id": o.object_id, "x0": o.box_xyxy[0], "y0": o.box_xyxy[1],
                  "x1": o.box_xyxy[2], "y1": o.box_xyxy[3], "pixel_count": o.pixel_count}
                 for o in self._observations), batch_size=1000)
            if self._frame_poses is not None:
                idx, stamps, poses = self._frame_poses
                flat = poses.reshape(-1, 16)
                db["frame_poses"].insert_all(
                    ({"frame_index": int(i), "stamp_ns": int(s), **dict(zip(_db.POSE_COLUMNS, map(float, p)))}
                     for i, s, p in zip(idx, stamps, flat)), batch_size=1000)
            if self._classes is not None:
                labels, _emb, _name = self._classes
                db["classes"].insert_all(({"row": i, "label": s, "object_count": labels_of.get(s, 0)}
                                          for i, s in enumerate(labels)), batch_size=1000)
            db["keyframe_quality"].insert_all(self._keyframe_quality, batch_size=1000)
            db["metrics"].insert_all(({"key": str(k), "value": json.dumps(v)} for k, v in self._metrics.items()))
            db["config"].insert({"json": json.dumps(self._config, sort_keys=True)})
        # make the file self-contained: fold the WAL back in and leave WAL mode (no -wal/-shm files)
        db.execute("PRAGMA wal_checkpoint(TRUNCATE)")
        db.disable_wal()
        check = db.execute("PRAGMA integrity_check").fetchone()[0]
        db.conn.close()
        if check != "ok":
            raise MapWriteError(self.path, f"map.sqlite failed its integrity check right after writing: {check}")
        for suffix in ("-wal", "-shm", "-journal"):
            if (self.tmp_dir / (mf.SQLITE + suffix)).exists():
                raise MapWriteError(self.path, f"{mf.SQLITE}{suffix} was left behind after the checkpoint")

        _ply.write_ply(self.tmp_dir / mf.PLY, splats)

        classes_meta = None
        if self._classes is not None:
            import faiss

            labels, emb, name = self._classes
            index = faiss.IndexFlatIP(emb.shape[1])
            if len(labels):
                index.add(emb)
            part = self.tmp_dir / f".{mf.FAISS}{mf.TEMP_MARK}"
            faiss.write_index(index, str(part))
            os.replace(part, self.tmp_dir / mf.FAISS)
            classes_meta = {"file": mf.FAISS, "embedder": name, "dim": int(emb.shape[1]), "count": len(labels),
                            "metric": "inner_product"}

        (self.tmp_dir / OWNER_FILE).unlink(missing_ok=True)
        files = {}
        for rel in mf.list_files(self.tmp_dir):
            p = self.tmp_dir / rel
            files[rel] = {"sha256": mf.sha256_file(p, fsync=True), "size": p.stat().st_size}
        manifest = {
            "format": mf.FORMAT_NAME,
            "format_version": mf.FORMAT_VERSION,
            "creator": {"name": "goslam", "version": _creator_version()},
            "created_utc": _dt.datetime.now(_dt.timezone.utc).strftime("%Y-%m-%dT%H:%M:%S.%fZ"),
            "source_log": self._source_log,
            "intrinsics": {k: (int(v) if k in ("width", "height") else float(v))
                           for k, v in self.intrinsics.to_dict().items()},
            "counts": {"frames": 0 if self._frame_poses is None else int(len(self._frame_poses[1])),
                       "keyframes": len(self._keyframe_ids), "splats": splats.count, "objects": len(self._objects),
                       "observations": len(self._observations),
                       "classes": 0 if self._classes is None else len(self._classes[0])},
            "splats": {"file": mf.PLY, "isotropic": bool(splats.isotropic), "sh_degree": 0, "count": splats.count},
            "classes": classes_meta,
            "files": files,
        }
        for k in ("fx", "fy", "cx", "cy"):
            if not math.isfinite(manifest["intrinsics"][k]):
                raise MapInputError(f"intrinsics {k} is not finite")
        manifest[mf.CHECKSUM_KEY] = mf.manifest_checksum(manifest)
        mf.validate_manifest(manifest)
        return manifest

    def _swap_into_place(self) -> None:
        path = self.path
        backup = None
        if path.exists():
            backup = Path(tempfile.mkdtemp(prefix=f".{path.name}{mf.BACKUP_MARK}", dir=path.parent))
            os.rmdir(backup)   # we only needed a unique name
            try:
                os.replace(path, backup)
            except FileNotFoundError:   # another writer replaced it meanwhile: nothing to keep
                backup = None
        try:
            os.replace(self.tmp_dir, path)
        except BaseException:
            if backup is not None:
                os.replace(backup, path)
            raise
        mf.fsync_dir(path.parent)
        if backup is not None:
            shutil.rmtree(backup, ignore_errors=True)
