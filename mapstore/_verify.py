"""verify(path): the full integrity check of a map (hashes, sqlite integrity, PLY, versions, missing/extra files)."""
from __future__ import annotations

import sqlite3
from dataclasses import dataclass, field
from pathlib import Path

from . import _db, _images, _manifest as mf, _ply
from ._errors import CorruptMapError, MapstoreError


@dataclass(frozen=True)
class Problem:
    file: str       # relative to the map directory
    detail: str

    def __str__(self) -> str:
        return f"{self.file}: {self.detail}"


@dataclass(frozen=True)
class VerifyReport:
    path: Path
    format_version: int | None
    files_checked: int
    problems: tuple[Problem, ...] = field(default_factory=tuple)
    notes: tuple[str, ...] = field(default_factory=tuple)

    @property
    def ok(self) -> bool:
        return not self.problems

    def to_dict(self) -> dict:
        return {"path": str(self.path), "ok": self.ok, "format_version": self.format_version,
                "files_checked": self.files_checked, "problems": [{"file": p.file, "detail": p.detail}
                                                                  for p in self.problems], "notes": list(self.notes)}


def _sqlite_checks(db_path: Path, expect_version: int, counts: dict | None) -> list[Problem]:
    out = []
    try:
        conn = _db.connect_readonly(db_path)
        try:
            rows = [r[0] for r in conn.execute("PRAGMA integrity_check").fetchall()]
            if rows != ["ok"]:
                out.append(Problem(mf.SQLITE, "sqlite integrity check failed: " + "; ".join(rows[:3])))
                return out
            version = _db.schema_version(conn)
            if version != expect_version:
                out.append(Problem(mf.SQLITE, f"schema version {version} does not match manifest format version "
                                              f"{expect_version}"))
                return out
            if counts is not None:
                for table, key in (("keyframes", "keyframes"), ("objects", "objects"), ("classes", "classes"),
                                   ("observations", "observations"), ("frame_poses", "frames")):
                    n = conn.execute(f"SELECT COUNT(*) FROM {table}").fetchone()[0]
                    if n != counts[key]:
                        out.append(Problem(mf.SQLITE, f"table {table} has {n} rows but the manifest records "
                                                      f"{counts[key]} {key}"))
            mode = conn.execute("PRAGMA journal_mode").fetchone()[0]
            if expect_version >= 2 and mode.lower() == "wal":
                out.append(Problem(mf.SQLITE, "is still in WAL mode (not self-contained)"))
        finally:
            conn.close()
    except sqlite3.DatabaseError as e:
        out.append(Problem(mf.SQLITE, f"cannot be read by sqlite ({e})"))
    return out


def _segmentation_checks(path: Path, conn: sqlite3.Connection, keyframe_ids: set[int], listed: dict,
                         present: set[str]) -> list[Problem]:
    """Each segmentation image: of a stored keyframe, in the manifest, a JPEG of the size the table records."""
    out = []
    for kid, rel, w, h in conn.execute("SELECT keyframe_id, file, width, height FROM segmentation_images"):
        if int(kid) not in keyframe_ids:
            out.append(Problem(rel, f"is the segmentation image of keyframe {kid}, which the map does not have"))
        if rel not in listed:
            out.append(Problem(rel, "is named by the segmentation_images table but not in the manifest"))
            continue
        if rel not in present:
            continue        # reported as missing above
        try:
            size = _images.jpeg_size(path / rel, rel)
        except CorruptMapError as e:
            out.append(Problem(e.file, e.detail))
            continue
        if size != (w, h):
            out.append(Problem(rel, f"is {size[0]}x{size[1]} but the segmentation_images table records {w}x{h}"))
    return out


def verify(path: str | Path) -> VerifyReport:
    """Check every file of the map at `path`; never raises for damage (it is listed in the report)."""
    path = Path(path)
    try:
        manifest = mf.load_manifest(path)
    except CorruptMapError as e:
        return VerifyReport(path, None, 0, (Problem(e.file, e.detail),))
    except MapstoreError as e:
        return VerifyReport(path, None, 0, (Problem(mf.MANIFEST, str(e)),))
    version = manifest["format_version"]
    from ._writer import find_temp_dirs

    temp_notes = tuple(t.describe() for t in find_temp_dirs(path))
    if version == 1:
        rep = _verify_v1(path, manifest)
        return VerifyReport(rep.path, rep.format_version, rep.files_checked, rep.problems, rep.notes + temp_notes)
    problems: list[Problem] = []
    notes: list[str] = []
    checksum_problem, checksum_note = mf.check_manifest_checksum(manifest)
    if checksum_problem:
        problems.append(Problem(mf.MANIFEST, checksum_problem))
    if checksum_note:
        notes.append(checksum_note)
    listed = manifest["files"]
    present = set(mf.list_files(path))
    for rel in sorted(present - set(listed)):
        problems.append(Problem(rel, "is not listed in the manifest (an extra file)"))
    checked = 0
    for rel, meta in sorted(listed.items()):
        p = path / rel
        if rel not in present:
            problems.append(Problem(rel, "is listed in the manifest but missing"))
            continue
        checked += 1
        size = p.stat().st_size
        if size != meta["size"]:
            problems.append(Problem(rel, f"is {size} bytes but the manifest records {meta['size']}"))
            continue
        digest = mf.sha256_file(p)
        if digest != meta["sha256"]:
            problems.append(Problem(rel, f"sha256 {digest[:12]}... does not match the manifest "
                                         f"({meta['sha256'][:12]}...): the file is damaged"))
    if mf.SQLITE in present:
        problems += _sqlite_checks(path / mf.SQLITE, version, manifest["counts"])
    if mf.PLY in present:
        try:
            header = _ply.read_header(path / mf.PLY)
            _ply.check_size(path / mf.PLY, header)
            if header.count != manifest["counts"]["splats"]:
                problems.append(Problem(mf.PLY, f"header holds {header.count} splats, the manifest records "
                                                f"{manifest['counts']['splats']}"))
        except CorruptMapError as e:
            problems.append(Problem(e.file, e.detail))
    meta = manifest.get("classes")
    if meta and meta["file"] in present:
        try:
            import faiss

            index = faiss.read_index(str(path / meta["file"]))
            if index.ntotal != meta["count"] or index.d != meta["dim"]:
                problems.append(Problem(meta["file"], f"holds {index.ntotal} x {index.d} vectors, the manifest "
                                                      f"records {meta['count']} x {meta['dim']}"))
        except Exception as e:  # faiss raises RuntimeError
            problems.append(Problem(meta["file"], f"cannot be read by faiss ({str(e).splitlines()[0]})"))
    # files the tables name must be in the manifest
    if mf.SQLITE in present and not any(p.file == mf.SQLITE for p in problems):
        conn = _db.connect_readonly(path / mf.SQLITE)
        try:
            kf_ids = set()
            for kid, rgb, depth, inst in conn.execute("SELECT id, rgb_file, depth_file, instances_file FROM keyframes"):
                kf_ids.add(int(kid))
                for rel in (rgb, depth, inst):
                    if rel is not None and rel not in listed:
                        problems.append(Problem(rel, "is named by the keyframes table but not in the manifest"))
            if _db.has_table(conn, "segmentation_images"):
                problems += _segmentation_checks(path, conn, kf_ids, listed, present)
            if _db.has_table(conn, "keyframe_quality"):
                for (kid,) in conn.execute("SELECT keyframe_id FROM keyframe_quality"):
                    if int(kid) not in kf_ids:
                        problems.append(Problem(mf.SQLITE, f"keyframe_quality has a row for keyframe {kid}, which "
                                                           "the map does not have"))
        finally:
            conn.close()
    # keep one entry per (file, detail), in order
    seen, uniq = set(), []
    for p in problems:
        if (p.file, p.detail) not in seen:
            seen.add((p.file, p.detail))
            uniq.append(p)
    return VerifyReport(path, version, checked, tuple(uniq), tuple(notes) + temp_notes)


def _verify_v1(path: Path, manifest: dict) -> VerifyReport:
    from ._legacy import V1_CLASSES, V1_FILES
    from ._reader import open_map

    problems: list[Problem] = []
    for rel in V1_FILES + ((V1_CLASSES,) if manifest.get("classes") else ()):
        if not (path / rel).is_file():
            problems.append(Problem(rel, "is missing"))
    if (path / mf.SQLITE).is_file():
        problems += _sqlite_checks(path / mf.SQLITE, 1, None)
    if not problems:
        try:
            m = open_map(path)
            for kf in m.keyframes:
                for rel in (kf.rgb_file, kf.depth_file):
                    if not (path / rel).is_file():
                        problems.append(Problem(rel, "is named by the keyframes table but missing"))
            m.close()
        except CorruptMapError as e:
            problems.append(Problem(e.file, e.detail))
    return VerifyReport(path, 1, len(mf.list_files(path)), tuple(problems),
                        ("format version 1 has no checksums: only structure was checked; `mapstore migrate` "
                         "rewrites it as version 2",))
