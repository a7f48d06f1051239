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
# The checksum of the manifest itself (format 2 maps written since goslam 0.3): without it, a flip in a field no
# other check reads (created_utc, source_log.sha256) went unnoticed. Versioned, so the rule can change and maps
# written under an older rule stay verifiable; a map without the key (written before) is verified as before,
# with a note saying those fields are unchecked.
CHECKSUM_KEY = "manifest_checksum"
CHECKSUM_RULE = 1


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


def _canonical_bytes(manifest: dict, rule: int) -> bytes:
    """Rule 1: the manifest without CHECKSUM_KEY as JSON, keys sorted, separators (',', ':'), ASCII escapes."""
    if rule != 1:
        raise ValueError(f"unknown manifest checksum rule {rule}")
    body = {k: v for k, v in manifest.items() if k != CHECKSUM_KEY}
    return json.dumps(body, sort_keys=True, separators=(",", ":"), ensure_ascii=True, allow_nan=False).encode()


def manifest_checksum(manifest: dict, *, rule: int = CHECKSUM_RULE) -> dict:
    """The value of CHECKSUM_KEY for `manifest`: {"rule": rule, "sha256": hex digest of its canonical bytes}."""
    return {"rule": rule, "sha256": hashlib.sha256(_canonical_bytes(manifest, rule)).hexdigest()}


def check_manifest_checksum(manifest: dict) -> tuple[str | None, str | None]:
    """(problem, note) of the manifest's own checksum: a problem when it does not match (or its rule is unknown),
    a note when the manifest predates checksums."""
    stored = manifest.get(CHECKSUM_KEY)
    if stored is None:
        return None, ("the manifest has no manifest_checksum (written before checksum rule 1): created_utc and "
                      "source_log are not covered by any hash; rebuilding or `mapstore migrate` adds one")
    rule = stored.get("rule")
    if rule != 1:
        return (f"manifest_checksum rule {rule!r} is unknown to this reader (knows rule {CHECKSUM_RULE}); "
                f"upgrade goslam to check it"), None
    actual = manifest_checksum(manifest, rule=rule)["sha256"]
    if actual != stored.get("sha256"):
        return (f"manifest_checksum {str(stored.get('sha256'))[:12]}... does not match the manifest's content "
                f"({actual[:12]}...): a field of manifest.json is damaged"), None
    return None, None


def map_id(manifest: dict) -> str:
    """A map's id: the first 16 hex digits of its manifest checksum (rule 1), so it names one build of one map;
    the same value for maps that predate stored checksums."""
    stored = manifest.get(CHECKSUM_KEY)
    if isinstance(stored, dict) and stored.get("rule") == 1 and isinstance(stored.get("sha256"), str):
        return stored["sha256"][:16]
    return hashlib.sha256(_canonical_bytes(manifest, 1)).hexdigest()[:16]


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
