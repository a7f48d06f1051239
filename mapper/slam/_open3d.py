"""Open3D calls that give the same answer every run: one OpenMP thread for the length of the call.

Open3D's parallel loops are not reproducible with more than one thread, even with `open3d.utility.random.seed`:
RANSAC's threads draw from one shared generator in whatever order they get to it, and the information matrix sums
its per-thread partial matrices (each started at the identity) in the order the threads finish, so the last bits
change from run to run (measured: 2 of 3 runs of tests/mapper/test_slam_loop.py's information test differed by
~5e-13 after an earlier torch call woke the OpenMP pool; ten in-process builds of a 10-frame loop log gave 4 to 6
distinct pose hashes, with the map work behind tracking or inline). The pose graph turns those bits into poses. The SLAM calls Open3D only on the caller's
thread, for loop closure and relocalisation, so the cost is those calls on one core.
"""
from __future__ import annotations

import contextlib
from typing import Iterator


@contextlib.contextmanager
def serial_open3d() -> Iterator:
    """`with serial_open3d() as o3d:` the open3d module, limited to one thread until the block ends."""
    import open3d as o3d

    before = o3d.utility.get_max_threads()
    o3d.utility.set_max_threads(1)
    try:
        yield o3d
    finally:
        o3d.utility.set_max_threads(before)
