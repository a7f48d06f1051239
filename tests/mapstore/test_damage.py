"""Every kind of damage is found by verify (report + `mapstore verify` exit 1 naming the file)."""
from __future__ import annotations

import json
import sqlite3
from pathlib import Path

import pytest

import mapstore as ms
from mapstore import cli
from mapstore._manifest import CHECKSUM_KEY, manifest_checksum, sha256_file


def _flip(path: Path, offset: int | None = None) -> None:
    b = bytearray(path.read_bytes())
    i = len(b) // 2 if offset is None else offset
    b[i] ^= 0x40
    path.write_bytes(bytes(b))


def _rehash(map_dir: Path, rel: str) -> None:
    """Make the manifest agree with a changed file, so only deeper checks can find the damage."""
    man = json.loads((map_dir / "manifest.json").read_text())
    p = map_dir / rel
    man["files"][rel] = {"sha256": sha256_file(p), "size": p.stat().st_size}
    man[CHECKSUM_KEY] = manifest_checksum(man)    # a careful forger re-seals the manifest too
    (map_dir / "manifest.json").write_text(json.dumps(man))


def _edit_sqlite(map_dir: Path, *statements: str) -> None:
    """Run SQL on the map's database behind the writer's back, then re-hash it (only deeper checks may notice)."""
    conn = sqlite3.connect(map_dir / "map.sqlite")
    for sql in statements:
        conn.execute(sql)
    conn.commit()
    conn.close()
    _rehash(map_dir, "map.sqlite")


def _cli_verify(map_dir: Path, capsys) -> tuple[int, str]:
    capsys.readouterr()
    rc = cli.main(["verify", str(map_dir)])
    cap = capsys.readouterr()
    return rc, cap.err


def test_intact_map_verifies(built_map, capsys):
    rep = ms.verify(built_map)
    assert rep.ok and rep.problems == () and rep.format_version == 2 and rep.files_checked == 11
    rc, _ = _cli_verify(built_map, capsys)
    assert rc == 0


@pytest.mark.parametrize("rel", [
    "map.sqlite", "splats.ply", "classes.faiss", "keyframes/000000_rgb.png", "keyframes/000001_depth.png",
    "keyframes/000002_instances.png",
])
def test_flipped_byte_detected(map_copy, rel, capsys):
    _flip(map_copy / rel)
    rep = ms.verify(map_copy)
    assert not rep.ok
    assert rel in {p.file for p in rep.problems}
    assert any("sha256" in p.detail for p in rep.problems if p.file == rel)
    rc, err = _cli_verify(map_copy, capsys)
    assert rc == 1 and rel in err


def test_flipped_manifest_byte_detected(map_copy, capsys):
    _flip(map_copy / "manifest.json", offset=0)     # '{' -> ';': no longer JSON
    rep = ms.verify(map_copy)
    assert [p.file for p in rep.problems] == ["manifest.json"]
    rc, err = _cli_verify(map_copy, capsys)
    assert rc == 1 and "manifest.json" in err
    with pytest.raises(ms.CorruptMapError, match="manifest.json"):
        ms.open_map(map_copy)


def test_missing_file(map_copy, capsys):
    (map_copy / "keyframes/000001_rgb.png").unlink()
    rep = ms.verify(map_copy)
    assert any(p.file == "keyframes/000001_rgb.png" and "missing" in p.detail for p in rep.problems)
    rc, err = _cli_verify(map_copy, capsys)
    assert rc == 1 and "keyframes/000001_rgb.png" in err
    with pytest.raises(ms.CorruptMapError, match="000001_rgb.png.*missing"):   # open_map's cheap check
        ms.open_map(map_copy)


def test_extra_file(map_copy, capsys):
    (map_copy / "keyframes" / "stray.png").write_bytes(b"x")
    rep = ms.verify(map_copy)
    assert [(p.file, "extra" in p.detail) for p in rep.problems] == [("keyframes/stray.png", True)]
    rc, err = _cli_verify(map_copy, capsys)
    assert rc == 1 and "stray.png" in err


def test_truncated_ply_refused_by_open(map_copy):
    p = map_copy / "splats.ply"
    p.write_bytes(p.read_bytes()[:-76])
    with pytest.raises(ms.CorruptMapError, match="splats.ply.*bytes"):
        ms.open_map(map_copy)
    _rehash(map_copy, "splats.ply")     # even with an agreeing manifest, the header promises more
    with pytest.raises(ms.CorruptMapError, match="splats.ply.*header promises"):
        ms.open_map(map_copy)
    assert any(p.file == "splats.ply" and "header" in p.detail for p in ms.verify(map_copy).problems)


def test_sqlite_integrity_failure(map_copy, capsys):
    # Forget an index in the schema without freeing its pages: a real inconsistency integrity_check reports.
    _edit_sqlite(map_copy, "PRAGMA writable_schema = ON",
                 "DELETE FROM sqlite_master WHERE type = 'index' AND name = 'observations_object'")
    rep = ms.verify(map_copy)
    assert [p.file for p in rep.problems] == ["map.sqlite"]
    assert "integrity" in rep.problems[0].detail
    rc, err = _cli_verify(map_copy, capsys)
    assert rc == 1 and "map.sqlite" in err and "integrity" in err


def test_sqlite_version_mismatch(map_copy, capsys):
    _edit_sqlite(map_copy, "UPDATE schema_version SET version = 1")
    rep = ms.verify(map_copy)
    assert any(p.file == "map.sqlite" and "schema version 1" in p.detail for p in rep.problems)
    with pytest.raises(ms.CorruptMapError, match="schema version 1 does not match"):
        ms.open_map(map_copy)
    rc, err = _cli_verify(map_copy, capsys)
    assert rc == 1 and "map.sqlite" in err


def test_table_count_mismatch(map_copy):
    _edit_sqlite(map_copy, "DELETE FROM objects WHERE id = 3")
    rep = ms.verify(map_copy)
    assert any(p.file == "map.sqlite" and "objects" in p.detail for p in rep.problems)


def test_newer_version_refused(map_copy, capsys):
    man = json.loads((map_copy / "manifest.json").read_text())
    man["format_version"] = 3
    (map_copy / "manifest.json").write_text(json.dumps(man))
    with pytest.raises(ms.UnsupportedVersionError) as e:
        ms.open_map(map_copy)
    assert "version 3" in str(e.value) and "1..2" in str(e.value)
    rc, err = _cli_verify(map_copy, capsys)
    assert rc == 1 and "manifest.json" in err and "3" in err
    capsys.readouterr()
    assert cli.main(["inspect", str(map_copy)]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "format version 3" in err


def test_schema_violation(map_copy):
    man = json.loads((map_copy / "manifest.json").read_text())
    del man["counts"]["splats"]
    (map_copy / "manifest.json").write_text(json.dumps(man))
    with pytest.raises(ms.CorruptMapError, match="manifest.json.*schema.*counts"):
        ms.open_map(map_copy)


# -- the manifest's own checksum (issue 18 item 10) ------------------------------------------------------------------
def _flip_manifest_char(map_dir: Path, needle: str) -> None:
    """Change one hex digit / character of the manifest field after `needle`, keeping valid JSON and schema."""
    text = (map_dir / "manifest.json").read_text()
    i = text.index(needle) + len(needle)
    while text[i] in ' :"':
        i += 1
    new = "0" if text[i] != "0" else "1"
    (map_dir / "manifest.json").write_text(text[:i] + new + text[i + 1:])


@pytest.mark.parametrize("needle", ['"created_utc"', '"sha256"'])   # the first "sha256" is source_log's
def test_flip_in_fields_no_file_hash_covers_is_detected(map_copy, needle, capsys):
    man = json.loads((map_copy / "manifest.json").read_text())
    assert man["source_log"] is not None and CHECKSUM_KEY in man
    _flip_manifest_char(map_copy, needle)
    changed = json.loads((map_copy / "manifest.json").read_text())
    assert changed != man
    rep = ms.verify(map_copy)
    assert [p.file for p in rep.problems] == ["manifest.json"], rep.problems
    assert "manifest_checksum" in rep.problems[0].detail
    rc, err = _cli_verify(map_copy, capsys)
    assert rc == 1 and "manifest.json" in err and "damaged" in err


def test_map_without_checksum_still_verifies_with_a_note(map_copy):
    """Maps written before checksum rule 1 have no manifest_checksum: still verifiable, the gap is said."""
    man = json.loads((map_copy / "manifest.json").read_text())
    del man[CHECKSUM_KEY]
    (map_copy / "manifest.json").write_text(json.dumps(man))
    rep = ms.verify(map_copy)
    assert rep.ok, rep.problems
    assert any("no manifest_checksum" in n for n in rep.notes)
    ms.open_map(map_copy).close()


def test_unknown_checksum_rule_is_reported_not_crashed(map_copy):
    man = json.loads((map_copy / "manifest.json").read_text())
    man[CHECKSUM_KEY]["rule"] = 7
    (map_copy / "manifest.json").write_text(json.dumps(man))
    rep = ms.verify(map_copy)
    assert not rep.ok and "rule 7" in rep.problems[0].detail


def test_map_id_names_one_build(map_copy, built_map):
    from mapstore import map_id

    a = map_id(json.loads((built_map / "manifest.json").read_text()))
    man = json.loads((map_copy / "manifest.json").read_text())
    del man[CHECKSUM_KEY]
    assert map_id(man) == a and len(a) == 16      # the same id whether or not the checksum is stored
    man["created_utc"] = "2030-01-01T00:00:00.000000Z"
    assert map_id(man) != a
