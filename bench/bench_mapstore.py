"""mapstore benchmark: map write time, open_map time, resident memory and a splats_in_box query.

    python -m bench.bench_mapstore [--sizes 50000,500000] [--repeats 20] [--no-results]

Each open is measured in a fresh child process (so the RSS delta is the map's, not the writer's leftovers):
RSS from /proc/self/statm before and after open_map, and after the first query (which decodes the means column
from the memory-mapped PLY). The page cache is warm (the map was just written), like a daemon reopening a map.
"""
from __future__ import annotations

import argparse
import json
import os
import platform
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

import mapstore as ms

_CHILD = r"""
import json, os, sys, time
import numpy as np
import mapstore as ms
page = os.sysconf("SC_PAGE_SIZE")
rss = lambda: int(open("/proc/self/statm").read().split()[1]) * page
path, repeats = sys.argv[1], int(sys.argv[2])
r0 = rss(); t0 = time.perf_counter()
m = ms.open_map(path)
t_open = time.perf_counter() - t0; r1 = rss()
lo, hi = np.array([-0.5, -0.5, -0.5]), np.array([0.5, 0.5, 0.5])
t0 = time.perf_counter(); idx = m.splats_in_box(lo, hi); t_first = time.perf_counter() - t0; r2 = rss()
ts = []
for _ in range(repeats):
    t0 = time.perf_counter(); m.splats_in_box(lo, hi); ts.append(time.perf_counter() - t0)
t0 = time.perf_counter(); sub = m.splats_of_objects([1, 2]); t_obj = time.perf_counter() - t0
t0 = time.perf_counter(); m2 = ms.open_map(path); t_open2 = time.perf_counter() - t0
print(json.dumps({"open_s": t_open, "rss_open_b": r1 - r0, "query_first_s": t_first, "rss_query_b": r2 - r0,
                  "query_warm_s": float(np.median(ts)), "hits": int(len(idx)), "objects_s": t_obj,
                  "open2_s": t_open2}))
"""


def _rss_bytes() -> int:
    return int(open("/proc/self/statm").read().split()[1]) * os.sysconf("SC_PAGE_SIZE")


def build(path: Path, n: int, *, seed: int = 0) -> float:
    rng = np.random.default_rng(seed)
    intr = ms.Intrinsics(200.0, 200.0, 79.5, 59.5, 160, 120)
    ids = rng.integers(0, 21, n).astype(np.int32)
    splats = ms.Splats(
        means=rng.uniform(-5, 5, (n, 3)).astype(np.float32), log_scales=np.full((n, 1), -4.0, np.float32),
        rotations=np.tile(np.array([1, 0, 0, 0], np.float32), (n, 1)), colors=rng.random((n, 3), dtype=np.float32),
        opacities=rng.uniform(0.05, 0.95, n).astype(np.float32), object_ids=ids)
    t0 = time.perf_counter()
    with ms.MapWriter.create(path, intrinsics=intr) as w:
        for k in range(4):
            w.add_keyframe(frame_index=k, stamp_ns=k * 10**8, world_from_camera=np.eye(4),
                           rgb=rng.integers(0, 256, (120, 160, 3), dtype=np.uint8),
                           depth_m=rng.uniform(0.5, 4, (120, 160)).astype(np.float32))
        w.set_splats(splats)
        for oid in range(1, 21):
            w.add_object(ms.MapObject(oid, f"class{oid % 7}", np.full(3, -5.0), np.full(3, 5.0), int((ids == oid).sum())))
    return time.perf_counter() - t0


def measure(path: Path, repeats: int) -> dict:
    out = subprocess.run([sys.executable, "-c", _CHILD, str(path), str(repeats)], capture_output=True, text=True,
                         check=True, env={**os.environ, "PYTHONPATH": str(Path(__file__).resolve().parents[1])})
    return json.loads(out.stdout)


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--sizes", default="50000,500000", help="comma-separated splat counts")
    ap.add_argument("--repeats", type=int, default=20, help="warm query repetitions (median reported)")
    ap.add_argument("--no-results", action="store_true", help="do not write bench/RESULTS.md")
    args = ap.parse_args(argv)
    sizes = [int(s) for s in args.sizes.split(",") if s]
    rows = []
    with tempfile.TemporaryDirectory(prefix="bench_mapstore_") as tmp:
        for n in sizes:
            path = Path(tmp) / f"map_{n}"
            t_write = build(path, n)
            r = measure(path, args.repeats)
            ply_mb = (path / "splats.ply").stat().st_size / 1e6
            t0 = time.perf_counter()
            ok = ms.verify(path).ok
            t_verify = time.perf_counter() - t0
            row = {"splats": n, "write_s": t_write, "ply_mb": ply_mb, "verify_s": t_verify, "verify_ok": ok, **r}
            rows.append(row)
            print(f"{n:>8} splats: write {t_write:.2f} s, PLY {ply_mb:.1f} MB, open_map {r['open_s'] * 1e3:.1f} ms "
                  f"(again {r['open2_s'] * 1e3:.1f} ms) "
                  f"(RSS +{r['rss_open_b'] / 1e6:.1f} MB), splats_in_box first {r['query_first_s'] * 1e3:.1f} ms "
                  f"(RSS +{r['rss_query_b'] / 1e6:.1f} MB) warm {r['query_warm_s'] * 1e3:.2f} ms "
                  f"({r['hits']} hits), splats_of_objects {r['objects_s'] * 1e3:.1f} ms, verify {t_verify:.2f} s")
    md = ["## mapstore (`python -m bench.bench_mapstore`)", "",
          f"Machine: {platform.machine()}, {os.cpu_count()} CPUs, Python {platform.python_version()}; "
          "page cache warm; each open in a fresh process; RSS from /proc/self/statm.", "",
          "| splats | write s | PLY MB | first open_map ms | again ms | RSS after open MB | first splats_in_box ms | RSS after query MB "
          "| warm splats_in_box ms | splats_of_objects ms | verify s |",
          "|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|"]
    for r in rows:
        md.append(f"| {r['splats']:,} | {r['write_s']:.2f} | {r['ply_mb']:.1f} | {r['open_s'] * 1e3:.1f} | {r['open2_s'] * 1e3:.1f} | "
                  f"{r['rss_open_b'] / 1e6:.1f} | {r['query_first_s'] * 1e3:.1f} | {r['rss_query_b'] / 1e6:.1f} | "
                  f"{r['query_warm_s'] * 1e3:.2f} | {r['objects_s'] * 1e3:.1f} | {r['verify_s']:.2f} |")
    md += ["", "The first open_map in a process includes importing jsonschema/sqlite3 (~70 ms). "
           "open_map reads the manifest, stats the files and parses the PLY header; the vertex block is an "
           "np.memmap, so memory grows only when a column is first decoded (the query decodes the means, 12 B/splat, plus a 12 B/splat per-axis copy; the RSS also counts "
           "the file-backed PLY pages the decode touched, which the kernel can drop)."]
    if not args.no_results:
        from bench._results import write_section

        write_section("bench_mapstore", "\n".join(md))
    print("\n".join(md))
    return 0


if __name__ == "__main__":
    sys.exit(main())
