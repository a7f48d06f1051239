"""Atomic writes: an exception or a SIGKILL mid-write never leaves a valid map, nor harms the previous one."""
from __future__ import annotations

import json
import os
import signal
import subprocess
import sys
import textwrap
from pathlib import Path

import numpy as np
import pytest

import mapstore as ms

from ._helpers import INTR, make_content, write_map

REPO = Path(__file__).resolve().parents[2]


def _fingerprint(map_dir: Path) -> dict:
    return {p.relative_to(map_dir).as_posix(): p.read_bytes() for p in sorted(map_dir.rglob("*")) if p.is_file()}


def test_exception_in_block_discards(tmp_path):
    c = make_content(seed=3, n_splats=32, n_keyframes=2)
    with pytest.raises(RuntimeError, match="boom"):
        with ms.MapWriter.create(tmp_path / "m", intrinsics=INTR) as w:
            w.add_keyframe(**c["keyframes"][0])
            raise RuntimeError("boom")
    assert list(tmp_path.iterdir()) == []
    with pytest.raises(ms.NotAMapError, match="no such directory"):
        ms.open_map(tmp_path / "m")


def test_failed_rebuild_keeps_old_map(map_copy):
    before = _fingerprint(map_copy)
    c = make_content(seed=4, n_splats=32, n_keyframes=2)
    with pytest.raises(KeyboardInterrupt):
        with ms.MapWriter.create(map_copy, intrinsics=INTR) as w:
            w.add_keyframe(**c["keyframes"][0])
            w.set_splats(c["splats"])
            raise KeyboardInterrupt
    # a failure inside commit (bad content found at the end) also keeps it
    with pytest.raises(ms.MapInputError):
        with ms.MapWriter.create(map_copy, intrinsics=INTR) as w:
            w.set_splats(c["splats"])    # object ids 1..3 have no MapObject
    assert _fingerprint(map_copy) == before
    assert ms.verify(map_copy).ok
    assert sorted(p.name for p in map_copy.parent.iterdir()) == ["office"]


def test_rebuild_replaces_and_cleans_up(map_copy):
    c = make_content(seed=6, n_splats=40, n_keyframes=1)
    write_map(map_copy, c)
    m = ms.open_map(map_copy)
    assert len(m.splats) == 40 and len(m.keyframes) == 1 and ms.verify(map_copy).ok
    assert sorted(p.name for p in map_copy.parent.iterdir()) == ["office"]   # no temp dir, no backup


def test_refuses_to_replace_a_non_map(tmp_path):
    d = tmp_path / "photos"
    d.mkdir()
    (d / "holiday.jpg").write_bytes(b"precious")
    with pytest.raises(ms.MapWriteError, match="not a map; refusing"):
        ms.MapWriter.create(d, intrinsics=INTR)
    assert (d / "holiday.jpg").read_bytes() == b"precious"


def test_dir_without_manifest_is_not_a_map(tmp_path):
    (tmp_path / "half").mkdir()
    with pytest.raises(ms.NotAMapError, match="no manifest.json"):
        ms.open_map(tmp_path / "half")


# -- SIGKILL in a child process ------------------------------------------------------------------------------------
_CHILD = textwrap.dedent("""
    import sys, time, os
    sys.path.insert(0, {repo!r})
    from pathlib import Path
    import mapstore._writer as wr
    from tests.mapstore._helpers import make_content, write_map
    stage = {stage!r}
    c = make_content(seed=7, n_splats=200, n_keyframes=40)
    real_replace = os.replace
    if stage == "keyframes":
        orig = wr.MapWriter.add_keyframe
        def slow(self, **kw):
            k = orig(self, **kw)
            print("kf", k, flush=True)
            if k >= 3:
                time.sleep(60)
            return k
        wr.MapWriter.add_keyframe = slow
    elif stage == "before_swap":
        def hold(self):
            print("manifest written", flush=True)
            time.sleep(60)
        wr.MapWriter._swap_into_place = hold
    elif stage == "mid_swap":
        def replace(src, dst):
            real_replace(src, dst)
            if Path(src) == Path({target!r}):
                print("old map moved aside", flush=True)
                time.sleep(60)
        wr.os.replace = replace
    write_map(Path({target!r}), c)
    print("done", flush=True)
""")


def _kill_child_at(target: Path, stage: str, marker: str) -> None:
    code = _CHILD.format(repo=str(REPO), stage=stage, target=str(target))
    proc = subprocess.Popen([sys.executable, "-c", code], stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    try:
        for line in proc.stdout:
            if line.startswith(marker):
                break
        else:
            pytest.fail(f"child ended before {marker!r}: {proc.stderr.read()[-2000:]}")
        os.kill(proc.pid, signal.SIGKILL)
        proc.wait(timeout=30)
    finally:
        if proc.poll() is None:
            os.kill(proc.pid, signal.SIGKILL)
            proc.wait()
    assert proc.returncode == -signal.SIGKILL


def _temp_dirs(parent: Path) -> list[Path]:
    return [p for p in parent.iterdir() if ".tmp-" in p.name]


def test_sigkill_mid_write_leaves_no_map(tmp_path):
    target = tmp_path / "new_map"
    _kill_child_at(target, "keyframes", "kf 3")
    assert not target.exists()
    with pytest.raises(ms.NotAMapError):
        ms.open_map(target)
    temps = _temp_dirs(tmp_path)
    assert len(temps) == 1
    with pytest.raises(ms.NotAMapError, match="temporary directory"):
        ms.open_map(temps[0])
    assert not ms.verify(temps[0]).ok


def test_sigkill_after_manifest_before_rename(map_copy):
    before = _fingerprint(map_copy)
    _kill_child_at(map_copy, "before_swap", "manifest written")
    assert _fingerprint(map_copy) == before and ms.verify(map_copy).ok    # the old map is untouched
    temps = _temp_dirs(map_copy.parent)
    assert len(temps) == 1 and (temps[0] / "manifest.json").exists()     # complete, but never committed
    with pytest.raises(ms.NotAMapError, match="temporary directory"):
        ms.open_map(temps[0])


def test_sigkill_mid_swap_keeps_old_map_as_backup(map_copy):
    before = _fingerprint(map_copy)
    _kill_child_at(map_copy, "mid_swap", "old map moved aside")
    with pytest.raises(ms.NotAMapError, match=r"previous version survives as .*\.office\.old-"):
        ms.open_map(map_copy)
    backups = [p for p in map_copy.parent.iterdir() if ".old-" in p.name]
    assert len(backups) == 1 and _fingerprint(backups[0]) == before
