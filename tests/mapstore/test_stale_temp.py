"""Temp dirs of killed builds (issue 18 item 11): the next build of the same map removes the ones it owns, and
`mapstore verify` mentions every temp dir beside the map."""
from __future__ import annotations

import json
import os
import signal
import socket
import subprocess
import sys
from pathlib import Path

import mapstore as ms
from mapstore import cli

from ._helpers import write_map

_KILLED_BUILD = """
import os, signal
import mapstore as ms
w = ms.MapWriter.create({path!r}, intrinsics=ms.Intrinsics(fx=50.0, fy=50.0, cx=16.0, cy=12.0, width=32, height=24))
w.set_metrics({{"half": "written"}})
print(w.tmp_dir, flush=True)
os.kill(os.getpid(), signal.SIGKILL)     # killed mid-build: no abort, no cleanup
"""


def _killed_build(map_path: Path) -> Path:
    """Run a real build in a child process and SIGKILL it mid-way; returns the temp dir it left."""
    code = _KILLED_BUILD.format(path=str(map_path))
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=120,
                         env={**os.environ, "PYTHONPATH": os.pathsep.join(sys.path)})
    assert out.returncode == -signal.SIGKILL, out.stderr
    tmp = Path(out.stdout.strip())
    assert tmp.is_dir() and tmp.name.startswith(f".{map_path.name}.tmp-")
    return tmp


def test_killed_build_is_reported_then_removed_by_the_next_build(tmp_path, content, capsys):
    target = tmp_path / "office.map"
    write_map(target, content)
    stale = _killed_build(target)
    owner = json.loads((stale / ".writer.json").read_text())
    assert owner["host"] == socket.gethostname() and isinstance(owner["pid"], int)

    [t] = ms.find_temp_dirs(target)
    assert t.path == stale and t.stale
    rep = ms.verify(target)
    assert rep.ok and any(stale.name in n and "stale" in n for n in rep.notes), rep.notes
    capsys.readouterr()
    assert cli.main(["verify", str(target)]) == 0
    assert stale.name in capsys.readouterr().out

    with ms.MapWriter.create(target, intrinsics=ms.open_map(target).intrinsics) as w:
        assert w.removed_stale == (stale,)
    assert not stale.exists()
    assert ms.find_temp_dirs(target) == []
    assert ".writer.json" not in json.loads((target / "manifest.json").read_text())["files"]


def test_live_foreign_and_unowned_temp_dirs_are_kept(tmp_path, content):
    target = tmp_path / "office.map"
    write_map(target, content)
    live = tmp_path / ".office.map.tmp-live"
    live.mkdir()
    (live / ".writer.json").write_text(json.dumps({"host": socket.gethostname(), "pid": os.getpid(),
                                                   "start_ticks": None}))
    foreign = tmp_path / ".office.map.tmp-foreign"
    foreign.mkdir()
    (foreign / ".writer.json").write_text(json.dumps({"host": "another-host.invalid", "pid": 1}))
    unowned = tmp_path / ".office.map.tmp-old"
    unowned.mkdir()
    other_map = tmp_path / ".kitchen.map.tmp-x"    # another map's temp dir is none of this build's business
    other_map.mkdir()
    (other_map / ".writer.json").write_text(json.dumps({"host": socket.gethostname(), "pid": 999_999_999}))

    by_name = {t.path.name: t for t in ms.find_temp_dirs(target)}
    assert set(by_name) == {live.name, foreign.name, unowned.name}
    assert not any(t.stale for t in by_name.values())
    notes = ms.verify(target).notes
    assert any("no owner record" in n and unowned.name in n for n in notes)
    assert any("another host" in n and foreign.name in n for n in notes)
    write_map(target, content)
    assert live.exists() and foreign.exists() and unowned.exists() and other_map.exists()


def test_reused_pid_counts_as_gone(tmp_path, content):
    """A pid alive now but started after the build (a reused pid) does not keep a stale dir alive."""
    target = tmp_path / "office.map"
    d = tmp_path / ".office.map.tmp-reused"
    d.mkdir()
    (d / ".writer.json").write_text(json.dumps({"host": socket.gethostname(), "pid": os.getpid(),
                                                "start_ticks": 1}))   # this pid started long after tick 1
    assert [t.stale for t in ms.find_temp_dirs(target)] == [True]
    write_map(target, content)
    assert not d.exists()
