"""open_map: the read-only view of a committed map (splats memory-mapped, tables read on first use)."""
from __future__ import annotations

import json
import sqlite3
import threading
from functools import cached_property
from pathlib import Path
from typing import Iterable, Literal, Sequence

import numpy as np

from . import _db, _images, _manifest as mf, _ply
from ._camera import Intrinsics
from ._errors import CorruptMapError, MapInputError, MapstoreError
from ._types import ClassEntry, FramePoses, Keyframe, KeyframeQuality, MapObject, Observation, Splats


def _pose(row: Sequence[float]) -> np.ndarray:
    return np.asarray(row, dtype=np.float64).reshape(4, 4)


class Map:
    """A committed map, opened read-only. Use `open_map(path)`.

    Thread-safe for reads (queryd serves from several threads): sqlite access is serialised by a lock.
    """

    def __init__(self, path: Path, manifest: dict, conn: sqlite3.Connection, splats, *,
                 class_source=None) -> None:
        self.path = path
        self.manifest = manifest
        self.format_version = int(manifest["format_version"])
        self.intrinsics = Intrinsics.from_dict(manifest["intrinsics"])
        self._conn = conn
        self._lock = threading.Lock()
        self.splats = splats   # LazySplats (v2) or Splats (v1): same attributes
        self._class_source = class_source  # v1: (embeddings, embedder) kept in memory

    # -- plumbing -----------------------------------------------------------------------------------------------
    def _rows(self, sql: str, args: tuple = ()) -> list[tuple]:
        try:
            with self._lock:
                return self._conn.execute(sql, args).fetchall()
        except sqlite3.ProgrammingError:
            raise MapstoreError(f"map {self.path} is closed") from None
        except sqlite3.DatabaseError as e:
            raise CorruptMapError(mf.SQLITE, f"query failed ({e})") from None

    def close(self) -> None:
        with self._lock:
            self._conn.close()
        verts = getattr(self.splats, "vertices", None)
        mm = getattr(verts, "_mmap", None)
        if mm is not None:
            try:
                mm.close()
            except (BufferError, ValueError):
                pass   # an array view is still alive; the mapping goes when it does

    def __enter__(self) -> "Map":
        return self

    def __exit__(self, *exc) -> None:
        self.close()

    def __repr__(self) -> str:
        c = self.manifest.get("counts", {})
        return (f"Map({str(self.path)!r}, v{self.format_version}, {len(self.splats)} splats, "
                f"{len(self.objects)} objects, {len(self.keyframes)} keyframes)")

    # -- tables -------------------------------------------------------------------------------------------------
    @cached_property
    def keyframes(self) -> list[Keyframe]:
        cols = ", ".join(_db.POSE_COLUMNS)
        rows = self._rows(f"SELECT id, frame_index, stamp_ns, rgb_file, depth_file, instances_file, {cols} "
                          f"FROM keyframes ORDER BY id")
        seg = self._segmentation_rows
        out = []
        for r in rows:
            file, intr = seg.get(r[0], (None, None))
            out.append(Keyframe(id=r[0], frame_index=r[1], stamp_ns=r[2], world_from_camera=_pose(r[6:22]),
                                rgb_file=r[3], depth_file=r[4], instances_file=r[5], segmentation_file=file,
                                segmentation_intrinsics=intr))
        return out

    def _has_table(self, name: str) -> bool:
        """Whether the map's database has table `name` (tables added after the first format are optional)."""
        with self._lock:
            try:
                return _db.has_table(self._conn, name)
            except sqlite3.DatabaseError as e:
                raise CorruptMapError(mf.SQLITE, f"query failed ({e})") from None

    @cached_property
    def _segmentation_rows(self) -> dict[int, tuple[str, Intrinsics]]:
        """{keyframe id: (file, intrinsics)} of the segmentation images; empty for maps written before them."""
        if not self._has_table("segmentation_images"):
            return {}
        rows = self._rows("SELECT keyframe_id, file, width, height, fx, fy, cx, cy FROM segmentation_images")
        out = {}
        for kid, file, w, h, fx, fy, cx, cy in rows:
            try:
                out[int(kid)] = (str(file), Intrinsics(float(fx), float(fy), float(cx), float(cy), int(w), int(h)))
            except (TypeError, ValueError):
                raise CorruptMapError(mf.SQLITE, f"segmentation_images row of keyframe {kid} is not valid") from None
        return out

    @property
    def has_segmentation_images(self) -> bool:
        """Whether any keyframe carries a segmentation image (maps built with a model segmenter, since they exist)."""
        return bool(self._segmentation_rows)

    @cached_property
    def _keyframe_by_id(self) -> dict[int, Keyframe]:
        return {k.id: k for k in self.keyframes}

    @cached_property
    def objects(self) -> list[MapObject]:
        rows = self._rows("SELECT id, label, min_x, min_y, min_z, max_x, max_y, max_z, splat_count, centroid_x, "
                          "centroid_y, centroid_z FROM objects ORDER BY id")
        return [MapObject(id=r[0], label=r[1], bbox_min=np.array(r[2:5]), bbox_max=np.array(r[5:8]),
                          splat_count=r[8], centroid=np.array(r[9:12])) for r in rows]

    @cached_property
    def _object_by_id(self) -> dict[int, MapObject]:
        return {o.id: o for o in self.objects}

    def object(self, object_id: int) -> MapObject:
        try:
            return self._object_by_id[int(object_id)]
        except KeyError:
            raise MapInputError(f"map {self.path.name} has no object {object_id}") from None

    @cached_property
    def observations(self) -> list[Observation]:
        rows = self._rows("SELECT keyframe_id, object_id, x0, y0, x1, y1, pixel_count FROM observations "
                          "ORDER BY rowid")
        return [Observation(keyframe_id=r[0], object_id=r[1], box_xyxy=r[2:6], pixel_count=r[6]) for r in rows]

    @cached_property
    def classes(self) -> list[ClassEntry]:
        rows = self._rows("SELECT row, label, object_count FROM classes ORDER BY row")
        return [ClassEntry(row=r[0], label=r[1], object_count=r[2]) for r in rows]

    @cached_property
    def keyframe_quality(self) -> list[KeyframeQuality]:
        """Per-keyframe render quality of the final map, by keyframe id; empty for maps written before it."""
        if not self._has_table("keyframe_quality"):
            return []
        # maps written before the exposure columns lack them: NULLs in their place (raw PSNR not recorded)
        have = {r[1] for r in self._rows("PRAGMA table_info(keyframe_quality)")}
        extra = ", ".join(c if c in have else "NULL" for c in _db.KEYFRAME_QUALITY_NEW)
        rows = self._rows("SELECT keyframe_id, psnr_db, depth_l1_cm, render_std, max_coverage, degenerate, "
                          f"{extra} FROM keyframe_quality ORDER BY keyframe_id")
        nan = float("nan")
        opt = lambda x: nan if x is None else float(x)  # noqa: E731
        triple = lambda v: None if any(x is None for x in v) else tuple(float(x) for x in v)  # noqa: E731
        try:
            return [KeyframeQuality(int(r[0]), float(r[1]), opt(r[2]), float(r[3]), float(r[4]), bool(r[5]),
                                    psnr_raw_db=opt(r[6]), exposure_gain=triple(r[7:10]), exposure_bias=triple(r[10:13]))
                    for r in rows]
        except (TypeError, ValueError):
            raise CorruptMapError(mf.SQLITE, "a keyframe_quality row is not valid") from None

    @cached_property
    def metrics(self) -> dict:
        return {k: json.loads(v) for k, v in self._rows("SELECT key, value FROM metrics ORDER BY key")}

    @cached_property
    def config(self) -> dict:
        rows = self._rows("SELECT json FROM config")
        return json.loads(rows[0][0]) if rows else {}

    def frame_poses(self) -> FramePoses:
        """The estimated camera trajectory, ordered by frame index."""
        cols = ", ".join(_db.POSE_COLUMNS)
        rows = self._rows(f"SELECT frame_index, stamp_ns, {cols} FROM frame_poses ORDER BY frame_index")
        if not rows:
            return FramePoses(np.zeros(0, np.int64), np.zeros(0, np.int64), np.zeros((0, 4, 4)))
        a = np.asarray(rows, dtype=object)
        return FramePoses(frame_indices=a[:, 0].astype(np.int64), stamps_ns=a[:, 1].astype(np.int64),
                          world_from_camera=a[:, 2:].astype(np.float64).reshape(-1, 4, 4))

    # -- spatial queries ----------------------------------------------------------------------------------------
    def splats_in_box(self, lo, hi) -> np.ndarray:
        """Indices (int64, ascending) of splats whose mean lies in the closed box [lo, hi] (metres, world)."""
        lo = np.asarray(lo, dtype=np.float32).reshape(3)
        hi = np.asarray(hi, dtype=np.float32).reshape(3)
        cols = self._means_by_axis
        inside = cols[0] >= lo[0]   # axis by axis on contiguous columns: ~10x faster than an (N, 3) mask
        for a in range(3):
            if a:
                inside &= cols[a] >= lo[a]
            inside &= cols[a] <= hi[a]
        return np.flatnonzero(inside).astype(np.int64)

    @cached_property
    def _means_by_axis(self) -> np.ndarray:
        """(3, N) float32: the means, one contiguous row per axis (x, y, z)."""
        return np.ascontiguousarray(np.asarray(self.splats.means).T)

    def splats_of_objects(self, object_ids: Iterable[int]) -> np.ndarray:
        """Indices (int64, ascending) of the splats assigned to any of `object_ids`."""
        ids = np.asarray(list(object_ids), dtype=np.int32)
        return np.flatnonzero(np.isin(self.splats.object_ids, ids)).astype(np.int64)

    def keyframes_showing(self, object_ids: Iterable[int], *, order: str = "id") -> list[int]:
        """Keyframe ids with an observation of any of `object_ids`.

        order="id": ascending id; order="pixels": most observed pixels (summed over the objects) first.
        """
        ids = [int(i) for i in object_ids]
        if not ids:
            return []
        marks = ",".join("?" * len(ids))
        rows = self._rows(f"SELECT keyframe_id, SUM(pixel_count) FROM observations WHERE object_id IN ({marks}) "
                          f"GROUP BY keyframe_id", tuple(ids))
        if order == "id":
            return sorted(int(r[0]) for r in rows)
        if order == "pixels":
            return [int(r[0]) for r in sorted(rows, key=lambda r: (-r[1], r[0]))]
        raise MapInputError(f"keyframes_showing order must be 'id' or 'pixels', got {order!r}")

    # -- keyframes ----------------------------------------------------------------------------------------------
    def keyframe(self, k: int) -> Keyframe:
        try:
            return self._keyframe_by_id[int(k)]
        except KeyError:
            raise MapInputError(f"map {self.path.name} has no keyframe {k} (it has {len(self.keyframes)})") from None

    def keyframe_pose(self, k: int) -> np.ndarray:
        """world_from_camera (4, 4) float64 of keyframe k."""
        return self.keyframe(k).world_from_camera.copy()

    def keyframe_rgb(self, k: int, *, resolution: Literal["keyframe", "segmentation"] = "keyframe") -> np.ndarray:
        """(H, W, 3) uint8 at the map intrinsics' size; resolution="segmentation": the keyframe's segmentation
        image ((h, w, 3), `keyframe_intrinsics(k, resolution="segmentation")`), or the keyframe itself when it has
        none (older maps, maps built with the annotations segmenter)."""
        kf = self.keyframe(k)
        if resolution == "segmentation" and kf.segmentation_file is not None:
            intr = kf.segmentation_intrinsics
            return _images.read_rgb_jpeg(self.path / kf.segmentation_file, kf.segmentation_file,
                                         width=intr.width, height=intr.height)
        if resolution not in ("keyframe", "segmentation"):
            raise MapInputError(f"keyframe_rgb resolution must be 'keyframe' or 'segmentation', got {resolution!r}")
        return _images.read_rgb(self.path / kf.rgb_file, kf.rgb_file)

    def keyframe_intrinsics(self, k: int, *, resolution: Literal["keyframe", "segmentation"] = "keyframe"
                            ) -> Intrinsics:
        """The intrinsics of `keyframe_rgb(k, resolution=...)` (the map's, when there is no segmentation image)."""
        kf = self.keyframe(k)
        if resolution not in ("keyframe", "segmentation"):
            raise MapInputError(f"keyframe_intrinsics resolution must be 'keyframe' or 'segmentation', got "
                                f"{resolution!r}")
        if resolution == "segmentation" and kf.segmentation_intrinsics is not None:
            return kf.segmentation_intrinsics
        return self.intrinsics

    def keyframe_depth(self, k: int) -> np.ndarray:
        """(H, W) float32 metres, 0 = invalid (millimetre resolution)."""
        kf = self.keyframe(k)
        return _images.read_depth(self.path / kf.depth_file, kf.depth_file)

    def keyframe_instances(self, k: int) -> np.ndarray | None:
        """(H, W) uint16 instance ids, or None when the keyframe has none."""
        kf = self.keyframe(k)
        if kf.instances_file is None:
            return None
        return _images.read_u16(self.path / kf.instances_file, kf.instances_file)

    # -- classes ------------------------------------------------------------------------------------------------
    @property
    def embedder(self) -> str | None:
        meta = self.manifest.get("classes")
        if self.format_version == 1:
            return meta.get("embedder") if meta else None
        return meta["embedder"] if meta else None

    @cached_property
    def class_index(self):
        """faiss IndexFlatIP over the unit class embeddings (row i = classes[i]); None when the map has none."""
        import faiss

        if self._class_source is not None:
            emb = self._class_source
            index = faiss.IndexFlatIP(emb.shape[1])
            index.add(np.ascontiguousarray(emb, dtype=np.float32))
            return index
        meta = self.manifest.get("classes")
        if not meta:
            return None
        try:
            index = faiss.read_index(str(self.path / meta["file"]))
        except Exception as e:  # faiss raises RuntimeError with a C++ message
            raise CorruptMapError(meta["file"], f"cannot be read by faiss ({str(e).splitlines()[0]})") from None
        if index.ntotal != len(self.classes) or index.d != meta["dim"]:
            raise CorruptMapError(meta["file"], f"holds {index.ntotal} x {index.d} vectors but the map has "
                                                f"{len(self.classes)} classes of dim {meta['dim']}")
        return index

    def search_classes(self, vec: np.ndarray, k: int = 5) -> list[tuple[str, float]]:
        """The k classes closest to `vec` ((D,) float, normalised here) as [(label, cosine score)], best first."""
        index = self.class_index
        if index is None or index.ntotal == 0:
            return []
        q = np.asarray(vec, dtype=np.float32).reshape(1, -1)
        if q.shape[1] != index.d:
            raise MapInputError(f"query embedding has dim {q.shape[1]} but the class index has dim {index.d}")
        n = float(np.linalg.norm(q))
        if not np.isfinite(n) or n == 0:
            raise MapInputError("query embedding is zero or not finite")
        scores, rows = index.search(q / n, min(int(k), index.ntotal))
        labels = [c.label for c in self.classes]
        return [(labels[r], float(s)) for s, r in zip(scores[0], rows[0]) if r >= 0]


def open_map(path: str | Path) -> Map:
    """Open the committed map at `path` read-only.

    Checks cheaply: manifest schema and version, every listed file present with the recorded size, the PLY header.
    `verify(path)` checks everything (hashes, sqlite integrity). Raises NotAMapError, UnsupportedVersionError,
    CorruptMapError.
    """
    path = Path(path)
    manifest = mf.load_manifest(path)
    if manifest["format_version"] == 1:
        from ._legacy import load_v1

        conn, splats, class_rows = load_v1(path, manifest)
        return Map(path, manifest, conn, splats, class_source=class_rows)
    for rel, meta in manifest["files"].items():
        p = path / rel
        try:
            size = p.stat().st_size
        except FileNotFoundError:
            raise CorruptMapError(rel, "is listed in the manifest but missing") from None
        if size != meta["size"]:
            raise CorruptMapError(rel, f"is {size} bytes but the manifest records {meta['size']}")
    splats = _ply.LazySplats(path / mf.PLY, isotropic=manifest["splats"]["isotropic"])
    if splats.count != manifest["counts"]["splats"]:
        raise CorruptMapError(mf.PLY, f"holds {splats.count} splats but the manifest records "
                                      f"{manifest['counts']['splats']}")
    try:
        conn = _db.connect_readonly(path / mf.SQLITE)
        version = _db.schema_version(conn)
    except sqlite3.DatabaseError as e:
        raise CorruptMapError(mf.SQLITE, f"cannot be opened ({e})") from None
    if version != manifest["format_version"]:
        conn.close()
        raise CorruptMapError(mf.SQLITE, f"schema version {version} does not match manifest format version "
                                         f"{manifest['format_version']}")
    return Map(path, manifest, conn, splats)
