"""Ingest throughput: frames per second reading a contract log with mapper.ingest.LogReader.

    python -m bench.bench_ingest [--frames 300] [--width 160] [--height 120] [--repeat 3]

Builds synthetic logs with LogWriter (smooth textured colour, depth, /tf, instances, labels) in a temp dir, in
each colour format, then times: the index pass (LogReader(...), what `mapper info` costs) and a full frames()
pass (decode everything). Best of --repeat runs. Prints the table and writes its section of bench/RESULTS.md.
"""
from __future__ import annotations

import argparse
import os
import platform
import tempfile
import time
from pathlib import Path

import numpy as np

from mapper.ingest import LogReader, LogWriter
from mapstore import Intrinsics, pose_from_quat_trans


def _make_log(path: Path, *, frames: int, width: int, height: int, color_format: str) -> None:
    intr = Intrinsics(fx=0.8 * width, fy=0.8 * width, cx=(width - 1) / 2, cy=(height - 1) / 2, width=width,
                      height=height)
    u = np.linspace(0, 1, width, dtype=np.float32)[None, :]
    v = np.linspace(0, 1, height, dtype=np.float32)[:, None]
    rng = np.random.default_rng(0)
    noise = rng.integers(0, 24, (height, width, 3)).astype(np.float32)
    with LogWriter(path) as w:
        w.write_camera_info(intr, stamp_ns=0)
        for k in range(frames):
            phase = k / frames
            rgb = np.stack([200 * ((u + phase) % 1) + 0 * v, 180 * v + 0 * u, 120 * (u * v) + 60], -1) + noise
            depth = (1.0 + 2.0 * v + 0.5 * np.sin(6 * u + phase)).astype(np.float32)
            inst = ((u * 4).astype(np.uint16) + 4 * (v * 3).astype(np.uint16)).astype(np.uint16)
            pose = pose_from_quat_trans([np.cos(phase), 0, 0, np.sin(phase)], [phase, 0, 1.2])
            w.write_frame(stamp_ns=k * 33_333_333, rgb=rgb.clip(0, 255).astype(np.uint8), depth_m=depth,
                          world_from_camera=pose, instances=inst, labels={i: f"obj{i}" for i in range(1, 13)},
                          color_format=color_format)


def _best(fn, repeat: int) -> float:
    best = float("inf")
    for _ in range(repeat):
        t0 = time.perf_counter()
        fn()
        best = min(best, time.perf_counter() - t0)
    return best


def run(*, frames: int, width: int, height: int, repeat: int) -> list[dict]:
    rows = []
    with tempfile.TemporaryDirectory(prefix="bench_ingest_") as tmp:
        for fmt in ("rgb8", "jpeg", "png"):
            path = Path(tmp) / f"{fmt}.mcap"
            t0 = time.perf_counter()
            _make_log(path, frames=frames, width=width, height=height, color_format=fmt)
            write_s = time.perf_counter() - t0
            index_s = _best(lambda: LogReader(path), repeat)
            reader = LogReader(path)

            def read_all():
                n = sum(1 for _ in reader.frames())
                assert n == frames, n

            read_s = _best(read_all, repeat)
            rows.append({"format": fmt, "size_mib": os.path.getsize(path) / 2**20, "write_fps": frames / write_s,
                         "index_s": index_s, "read_fps": frames / read_s,
                         "total_fps": frames / (index_s + read_s)})
    return rows


def main(argv=None) -> int:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--frames", type=int, default=300)
    p.add_argument("--width", type=int, default=160)
    p.add_argument("--height", type=int, default=120)
    p.add_argument("--repeat", type=int, default=3)
    a = p.parse_args(argv)
    rows = run(frames=a.frames, width=a.width, height=a.height, repeat=a.repeat)
    lines = [
        "## ingest (`python -m bench.bench_ingest`)",
        "",
        f"{a.frames} frames, {a.width}x{a.height}, colour + 16UC1 depth + /tf + 16UC1 instances + labels, zstd chunks; "
        f"best of {a.repeat}. Machine: {platform.processor() or platform.machine()}, {os.cpu_count()} CPUs "
        "(shared), Python " + platform.python_version() + ".",
        "",
        "| colour | log MiB | write fps | index s (`mapper info`) | read fps (decode all) | open + read fps |",
        "|---|---|---|---|---|---|",
    ]
    for r in rows:
        lines.append(f"| {r['format']} | {r['size_mib']:.1f} | {r['write_fps']:.0f} | {r['index_s']:.3f} | "
                     f"{r['read_fps']:.0f} | {r['total_fps']:.0f} |")
    md = "\n".join(lines)
    print(md)
    from bench._results import write_section

    write_section("bench_ingest", md)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
