"""manifest.json: loading, JSON Schema validation and the file hashing it records."""
from __future__ import annotations

import hashlib
import json
import os
from functools import lru_cache
from pathlib import Path

from ._errors import CorruptMapError, NotAMapError, UnsupportedVersionError

FORMAT_NAME = "goslam-map"
FORMAT_VERSION = 2
MANIFEST = "manifest.json"
SQLITE = "map.sqlite"
PLY = "splats.ply"
FAISS = "classes.faiss"
KEYFRAMES_DIR = "keyframes"
TEMP_MARK = ".tmp-"
BACKUP_MARK = ".old-"


@lru_cache(maxsize=1)
def manifest_schema() -> dict:
    import schemas

    return json.loads((Path(schemas.__file__).parent / "manifest.schema.json").read_text())


@lru_cache(maxsize=2)
def _validator(version: int):
    import jsonschema

    schema = manifest_schema()
    if version == 1:
        schema = {**schema["$defs"]["manifest_v1"], "$defs": schema["$defs"]}
    cls = jsonschema.validators.validator_for(schema)
    cls.check_schema(schema)
    return cls(schema)


def validate_manifest(manifest: dict) -> None:
    """Raise CorruptMapError(manifest.json, ...) unless `manifest` matches the schema of its format version."""
    import jsonschema

    error = jsonschema.exceptions.best_match(_validator(1 if manifest.get("format_version") == 1 else 2)
                                             .iter_errors(manifest))
    if error is not None:
        where = "/".join(str(p) for p in error.absolute_path) or "(top level)"
        raise CorruptMapError(MANIFEST, f"does not match the manifest schema at {where}: {error.message}")


def sha256_file(path: str | Path, *, chunk: int = 1 << 20, fsync: bool = False) -> str:
    """Hex sha256 of a file; fsync=True also flushes it to disk (the writer hashes and syncs in one pass)."""
    h = hashlib.sha256()
    with open(path, "rb") as f:
        while True:
            b = f.read(chunk)
            if not b:
                break
            h.update(b)
        if fsync:
            os.fsync(f.fileno())
    return h.hexdigest()


def list_files(root: Path) -> list[str]:
    """Every regular file under `root` except the manifest, as sorted '/'-separated relative paths."""
    out = []
    for dirpath, _dirs, files in os.walk(root):
        for f in files:
            rel = os.path.relpath(os.path.join(dirpath, f), root).replace(os.sep, "/")
            if rel != MANIFEST:
                out.append(rel)
    return sorted(out)


def check_map_dir(path: Path) -> None:
    """NotAMapError unless `path` is a committed map directory (exists, is no temp dir, has a manifest)."""
    if path.name.startswith(".") and TEMP_MARK in path.name:
        raise NotAMapError(path, "this is the temporary directory of an unfinished or interrupted map write")
    if not path.exists():
        backups = sorted(path.parent.glob(f".{path.name}{BACKUP_MARK}*")) if path.parent.exists() else []
        hint = f"; a previous version survives as {backups[0]} (an interrupted replace)" if backups else ""
        raise NotAMapError(path, f"no such directory{hint}")
    if not path.is_dir():
        raise NotAMapError(path, "not a directory")
    if not (path / MANIFEST).is_file():
        raise NotAMapError(path, f"no {MANIFEST} (an interrupted write never gets one)")


def load_manifest(path: Path) -> dict:
    """Read, version-check and schema-validate the manifest of map `path`."""
    check_map_dir(path)
    try:
        manifest = json.loads((path / MANIFEST).read_text(encoding="utf-8"))
    except (UnicodeDecodeError, json.JSONDecodeError) as e:
        raise CorruptMapError(MANIFEST, f"is not valid JSON ({e})") from None
    if not isinstance(manifest, dict):
        raise CorruptMapError(MANIFEST, "is not a JSON object")
    version = manifest.get("format_version")
    if not isinstance(version, int) or isinstance(version, bool):
        raise CorruptMapError(MANIFEST, f"format_version {version!r} is not an integer")
    if version > FORMAT_VERSION or version < 1:
        raise UnsupportedVersionError(path, version, FORMAT_VERSION)
    validate_manifest(manifest)
    return manifest


def write_json_atomic(path: Path, obj) -> None:
    tmp = path.with_name(f".{path.name}{TEMP_MARK}{os.getpid()}")
    with open(tmp, "w", encoding="utf-8") as f:
        json.dump(obj, f, indent=2, sort_keys=False)
        f.write("\n")
        f.flush()
        os.fsync(f.fileno())
    os.replace(tmp, path)


def fsync_dir(path: Path) -> None:
    fd = os.open(path, os.O_RDONLY)
    try:
        os.fsync(fd)
    finally:
        os.close(fd)
