"""Ingest throughput: frames per second reading a contract log with mapper.ingest.LogReader.

    python -m bench.bench_ingest [--frames 300] [--width 160] [--height 120] [--repeat 3] [--driver-frames 60]

Builds synthetic logs with LogWriter (smooth textured colour, depth, /tf, instances, labels) in a temp dir, in
each colour format, then times: the index pass (LogReader(...), what `mapper info` costs) and a full frames()
pass (decode everything). Best of --repeat runs.

Then real-driver logs at 640x480 (DriverLogWriter: realsense-ros 4.x topics, bgr8 colour, depth through
compressedDepth, /tf_static camera_link -> optical frames, /tf odom -> base_link at 30 Hz 11 ms out of phase, so
every pose is interpolated), beside a 640x480 contract log of the same frames: compressedDepth png, + plumb_bob
undistortion of colour and depth, compressedDepth rvl, and depth in its own optical frame registered to colour.
Prints the tables and writes its section of bench/RESULTS.md.
"""
from __future__ import annotations

import argparse
import os
import platform
import tempfile
import time
from pathlib import Path

import numpy as np

from mapper.ingest import CameraModel, DriverLogWriter, LogReader, LogWriter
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


def _frame(k: int, frames: int, width: int, height: int, noise: np.ndarray):
    u = np.linspace(0, 1, width, dtype=np.float32)[None, :]
    v = np.linspace(0, 1, height, dtype=np.float32)[:, None]
    phase = k / frames
    rgb = np.stack([200 * ((u + phase) % 1) + 0 * v, 180 * v + 0 * u, 120 * (u * v) + 60], -1) + noise
    depth = (1.0 + 2.0 * v + 0.5 * np.sin(6 * u + phase)).astype(np.float32)
    depth[:, :8] = 0.0                                     # a realistic invalid band
    pose = pose_from_quat_trans([np.cos(phase), 0, 0, np.sin(phase)], [phase, 0, 1.2])
    return rgb.clip(0, 255).astype(np.uint8), depth, pose


def _driver_logs(tmp: Path, *, frames: int, width: int, height: int) -> dict[str, Path]:
    """The 640x480 variants (see the module doc) and a contract log of the same frames."""
    k = np.array([[0.8 * width, 0, (width - 1) / 2], [0, 0.8 * width, (height - 1) / 2], [0, 0, 1.0]])
    pin = CameraModel(k, width, height, "plumb_bob", (0.0,) * 5)
    bent = CameraModel(k, width, height, "plumb_bob", (-0.11, 0.035, 0.0008, -0.0006, 0.0))
    rng = np.random.default_rng(0)
    noise = rng.integers(0, 24, (height, width, 3)).astype(np.float32)
    base_opt = pose_from_quat_trans([0.5, -0.5, 0.5, -0.5], [0.1, 0.0, 0.3])
    period = 33_333_333
    out = {"contract (raw rgb8 + 16UC1, /tf per frame)": tmp / "contract.mcap",
           "compressedDepth png + /tf interpolated": tmp / "png.mcap",
           "  + plumb_bob undistortion": tmp / "undist.mcap",
           "compressedDepth rvl + /tf interpolated": tmp / "rvl.mcap",
           "depth in its own frame, registered": tmp / "reg.mcap"}
    writers = {
        "png": DriverLogWriter(out["compressedDepth png + /tf interpolated"]),
        "undist": DriverLogWriter(out["  + plumb_bob undistortion"]),
        "rvl": DriverLogWriter(out["compressedDepth rvl + /tf interpolated"], depth_transport="compressedDepth rvl"),
        "reg": DriverLogWriter(out["depth in its own frame, registered"], aligned=False),
    }
    intr = Intrinsics(fx=k[0, 0], fy=k[1, 1], cx=k[0, 2], cy=k[1, 2], width=width, height=height)
    with LogWriter(out["contract (raw rgb8 + 16UC1, /tf per frame)"]) as cw:
        cw.write_camera_info(intr, stamp_ns=0)
        for name, w in writers.items():
            w.add_static("base_link", "camera_color_optical_frame", base_opt)
            if name == "reg":
                w.add_static("camera_color_optical_frame", "camera_depth_optical_frame",
                             pose_from_quat_trans([1, 0, 0, 0], [-0.015, 0, 0]))
        for f in range(frames):
            rgb, depth, pose = _frame(f, frames, width, height, noise)
            t = f * period
            cw.write_frame(stamp_ns=t, rgb=rgb, depth_m=depth, world_from_camera=pose)
            odom = pose @ np.linalg.inv(base_opt)
            for name, w in writers.items():
                if f == 0:
                    w.write_tf("odom", "base_link", odom, stamp_ns=max(t - 22_000_000, 0))
                w.write_tf("odom", "base_link", odom, stamp_ns=t + 11_000_000)
                w.write_frame(stamp_ns=t, rgb=rgb, depth_m=depth, color_camera=bent if name == "undist" else pin,
                              depth_camera=pin if name == "reg" else None)
        for w in writers.values():
            w.close()
    return out


def run_driver(*, frames: int, width: int, height: int, repeat: int) -> list[dict]:
    rows = []
    with tempfile.TemporaryDirectory(prefix="bench_ingest_driver_") as tmp:
        logs = _driver_logs(Path(tmp), frames=frames, width=width, height=height)
        for name, path in logs.items():
            index_s = _best(lambda: LogReader(path), repeat)
            reader = LogReader(path)
            info = reader.info()
            assert info.frame_count == frames and info.posed_frame_count == frames, (name, info.frame_count)

            def read_all():
                n = sum(1 for _ in reader.frames())
                assert n == frames, n

            read_s = _best(read_all, repeat)
            rows.append({"log": name, "size_mib": os.path.getsize(path) / 2**20, "index_s": index_s,
                         "read_fps": frames / read_s, "total_fps": frames / (index_s + read_s)})
    return rows


def main(argv=None) -> int:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--frames", type=int, default=300)
    p.add_argument("--width", type=int, default=160)
    p.add_argument("--height", type=int, default=120)
    p.add_argument("--repeat", type=int, default=3)
    p.add_argument("--driver-frames", type=int, default=60, help="frames of each 640x480 driver-style log")
    a = p.parse_args(argv)
    rows = run(frames=a.frames, width=a.width, height=a.height, repeat=a.repeat)
    drows = run_driver(frames=a.driver_frames, width=640, height=480, repeat=a.repeat)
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
    lines += [
        "",
        f"Real-driver logs, {a.driver_frames} frames at 640x480 (realsense-ros 4.x topics, bgr8 colour, depth through "
        "compressedDepth, /tf odom -> base_link at 30 Hz 11 ms out of phase with the images: every pose "
        "interpolated), beside the contract log of the same frames; best of "
        f"{a.repeat}, same machine, shared with other jobs (figures move with the load).",
        "",
        "| log | MiB | index s | read fps (decode all) | open + read fps |",
        "|---|---|---|---|---|",
    ]
    for r in drows:
        lines.append(f"| {r['log']} | {r['size_mib']:.1f} | {r['index_s']:.3f} | {r['read_fps']:.1f} | "
                     f"{r['total_fps']:.1f} |")
    md = "\n".join(lines)
    print(md)
    from bench._results import write_section

    write_section("bench_ingest", md)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
