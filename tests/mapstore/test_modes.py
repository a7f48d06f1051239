"""Maps and exports are created with the user's umask (not tempfile's 0600 / 0700), so another account can read
a map, and a copy keeps sensible modes. Each case runs in a subprocess: the suite's own umask is never touched."""
from __future__ import annotations

import json
import os
import subprocess
import sys
from pathlib import Path

import pytest

REPO = Path(__file__).resolve().parents[2]

_SCRIPT = r"""
import json, os, stat, sys
from pathlib import Path
os.umask(int(sys.argv[2], 8))
from tests.mapstore._helpers import make_content, write_map
from mapstore.cli import main

root = Path(sys.argv[1])
mp = write_map(root / "office", make_content(seed=1, n_splats=50, n_keyframes=2))
outs = root / "out"
outs.mkdir()
for args in (["export", str(mp), "--ply", str(outs / "a.ply")],
             ["export", str(mp), "--ply", str(outs / "b.ply"), "--sh-degree", "3"],
             ["export", str(mp), "--mcap", str(outs / "c.mcap")],
             ["trajectory", str(mp), "--out", str(outs / "t.txt")],
             ["render", str(mp), "--top-down", "--out", str(outs / "r.png"), "--size", "64"]):
    assert main(args) == 0, args
# The other packages' outputs go through the same writer: a log, a plan picture.
from mapper.cli import main as mapper_main
assert mapper_main(["simulate", "--scene", "office", "--frames", "2", "--width", "32", "--height", "24",
                    "--out", str(outs / "s.mcap"), "--json"]) == 0
import numpy as np
from planner import Planner, render_plan_png
pl = Planner.from_points(np.random.default_rng(0).uniform(0, 2, (200, 3)), np.ones(200))
render_plan_png(pl, out=outs / "p.png")
modes = {}
for p in sorted([mp, *mp.rglob("*"), *outs.iterdir()]):
    modes[str(p.relative_to(root))] = [stat.S_IMODE(p.stat().st_mode), p.is_dir()]
print(json.dumps(modes))
"""


@pytest.mark.parametrize("umask,file_mode,dir_mode", [("022", 0o644, 0o755), ("077", 0o600, 0o700)])
def test_created_files_and_directories_honour_the_umask(tmp_path, umask, file_mode, dir_mode):
    env = dict(os.environ, PYTHONPATH=str(REPO) + os.pathsep + os.environ.get("PYTHONPATH", ""))
    r = subprocess.run([sys.executable, "-c", _SCRIPT, str(tmp_path), umask], capture_output=True, text=True,
                       env=env, cwd=REPO, timeout=300)
    assert r.returncode == 0, r.stderr
    modes = json.loads(r.stdout.strip().splitlines()[-1])
    names = set(modes)
    assert {"office", "office/manifest.json", "office/map.sqlite", "office/splats.ply", "office/keyframes",
            "out/a.ply", "out/b.ply", "out/c.mcap", "out/t.txt", "out/r.png", "out/s.mcap", "out/p.png"} <= names
    wrong = {n: oct(m) for n, (m, is_dir) in modes.items() if m != (dir_mode if is_dir else file_mode)}
    assert not wrong, f"umask {umask}: expected files {oct(file_mode)}, dirs {oct(dir_mode)}; got {wrong}"
