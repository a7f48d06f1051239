"""Driver-log geometry: undistorted colour and depth, registered depth vs the rig's truth, and (--ate) build ATE.

The realsense-like rig of tests/mapper/_driver_scene.py renders the simulator's rooms through a distorted colour
lens and a depth camera 1.5 cm to the side. Per scene: PSNR of the undistorted colour vs the pinhole render, and
mean |d| / share within 1 mm / share with depth of the undistorted aligned depth and the registered depth vs the
true pinhole depth (the contract log: mm quantisation only). With --ate, the `--preset fast` build ATE of the
contract log, both driver logs and hybrids (the contract log with the true depth where a driver log has none),
which say how much of a gap the ~1-2 % of pixels on occlusion edges make. office is the scene ingest was tuned
on; living and bedroom are held back and reported separately.
"""
from __future__ import annotations

import argparse
import contextlib
import io
import os
import platform
import sys
import tempfile
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
if str(ROOT) not in sys.path:
    sys.path.insert(0, str(ROOT))

from mapper.ingest import LogReader, LogWriter, undistort_maps  # noqa: E402
from mapstore import Intrinsics, open_map  # noqa: E402
from tests.mapper._driver_scene import render_rig, write_contract_log, write_driver_log  # noqa: E402

SCENES = (("office", "tuned on"), ("living", "held back"), ("bedroom", "held back"))


def _psnr(a: np.ndarray, b: np.ndarray) -> float:
    mse = float(((a.astype(np.float64) - b.astype(np.float64)) ** 2).mean())
    return 10.0 * np.log10(255.0 ** 2 / mse)


def _depth_stats(frames, truths) -> tuple[float, float, float]:
    """(mean |d| mm, share within 1 mm, share of the truly valid pixels that have depth)."""
    errs, cover = [], []
    for f, t in zip(frames, truths):
        both = (f.depth_m > 0) & (t > 0)
        errs.append(np.abs(f.depth_m - t)[both])
        cover.append(both.sum() / max(1, (t > 0).sum()))
    e = np.concatenate(errs)
    return float(e.mean() * 1e3), float((e < 1e-3).mean()), float(np.mean(cover))


def _edge_mask(depth_m: np.ndarray, map_u: np.ndarray, map_v: np.ndarray, edge_ratio: float = 0.03) -> np.ndarray:
    """(H, W) bool: rectified pixels whose four source neighbours are not one surface (ingest's edge rule), where
    the undistorted depth falls back to the nearest neighbour."""
    h, w = depth_m.shape
    u0, v0 = np.floor(map_u).astype(np.int64), np.floor(map_v).astype(np.int64)
    inside = (u0 >= 0) & (u0 + 1 < w) & (v0 >= 0) & (v0 + 1 < h)
    u0, v0 = np.clip(u0, 0, w - 2), np.clip(v0, 0, h - 2)
    q = np.stack([depth_m[v0, u0], depth_m[v0, u0 + 1], depth_m[v0 + 1, u0], depth_m[v0 + 1, u0 + 1]])
    lo, hi = q.min(0), q.max(0)
    return ~(inside & (lo > 0) & (hi - lo <= edge_ratio * lo))


def _hybrid(path: Path, rig, depths) -> None:
    k = rig.pinhole_camera.k
    intr = Intrinsics(fx=k[0, 0], fy=k[1, 1], cx=k[0, 2], cy=k[1, 2], width=rig.pinhole_camera.width,
                      height=rig.pinhole_camera.height)
    with LogWriter(path) as w:
        w.write_camera_info(intr, stamp_ns=int(rig.stamps_ns[0]))
        for i, s in enumerate(rig.stamps_ns):
            w.write_frame(stamp_ns=int(s), rgb=rig.pinhole_rgb[i], depth_m=depths[i],
                          world_from_camera=rig.world_from_color[i])


def _ate_cm(log: Path, out: Path, rig) -> float:
    from mapper.cli import main as mapper_main
    from mapper.slam import ate_rmse_cm

    with contextlib.redirect_stdout(io.StringIO()), contextlib.redirect_stderr(io.StringIO()):
        rc = mapper_main(["build", str(log), "--out", str(out), "--preset", "fast", "--json"])
    if rc != 0:
        raise RuntimeError(f"build of {log} exited {rc}")
    fp = open_map(out).frame_poses()
    return float(ate_rmse_cm(fp.world_from_camera, rig.world_from_color[fp.frame_indices]))


def run_scene(scene: str, *, frames: int, ate: bool, tmp: Path) -> dict:
    rig = render_rig(frames, scene=scene)
    d = tmp / scene
    d.mkdir()
    logs = {"contract": d / "contract.mcap", "aligned": d / "aligned.mcap", "offset": d / "offset.mcap"}
    write_contract_log(logs["contract"], rig)
    write_driver_log(logs["aligned"], rig)
    write_driver_log(logs["offset"], rig, aligned=False, distorted=False, depth_transport="compressedDepth rvl")
    read = {name: list(LogReader(p).frames()) for name, p in logs.items()}
    row = {"scene": scene,
           "psnr_db": float(np.mean([_psnr(f.rgb, t) for f, t in zip(read["aligned"], rig.pinhole_rgb)]))}
    for name in logs:
        row[f"depth_{name}"] = _depth_stats(read[name], rig.pinhole_depth)
    if ate:
        # the true depth with holes on the aligned log's edge pixels, and where the registered log has no depth
        mu, mv = undistort_maps(rig.color_camera)
        logs["holes_aligned"], logs["holes_offset"] = d / "holes_aligned.mcap", d / "holes_offset.mcap"
        _hybrid(logs["holes_aligned"], rig, [np.where(_edge_mask(np.rint(s * 1e3) / 1e3, mu, mv), 0, t)
                                             .astype(np.float32)
                                             for s, t in zip(rig.distorted_depth, rig.pinhole_depth)])
        _hybrid(logs["holes_offset"], rig, [np.where(f.depth_m > 0, t, 0).astype(np.float32)
                                            for f, t in zip(read["offset"], rig.pinhole_depth)])
        row["ate"] = {name: _ate_cm(p, d / f"{name}.map", rig) for name, p in logs.items()}
    return row


def main(argv=None) -> int:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--frames", type=int, default=12, help="frames per scene (the ATE test uses 36)")
    p.add_argument("--ate", action="store_true", help="also build every log (--preset fast) and report ATE")
    a = p.parse_args(argv)
    with tempfile.TemporaryDirectory() as tmp:
        rows = [run_scene(s, frames=a.frames, ate=a.ate, tmp=Path(tmp)) for s, _ in SCENES]
    split = dict(SCENES)
    lines = [
        f"## driver-log geometry (`python -m bench.bench_driver_geometry --frames {a.frames}" + (" --ate" if a.ate else "")
        + "`)",
        "",
        f"{a.frames} frames per scene, 160x120, the realsense-like rig of tests/mapper/_driver_scene.py (plumb_bob "
        "colour, depth 1.5 cm to the side). office: ingest tuned on it; living, bedroom: held back. Machine: "
        f"{platform.processor() or platform.machine()}, {os.cpu_count()} CPUs (shared with other jobs).",
        "",
        "| scene | split | colour PSNR dB | aligned depth: mean mm / within 1 mm / has depth | registered | contract |",
        "|---|---|---|---|---|---|",
    ]
    for r in rows:
        cells = [" / ".join((f"{m:.2f}", f"{w:.3f}", f"{c:.3f}")) for m, w, c in
                 (r["depth_aligned"], r["depth_offset"], r["depth_contract"])]
        lines.append(f"| {r['scene']} | {split[r['scene']]} | {r['psnr_db']:.1f} | " + " | ".join(cells) + " |")
    if a.ate:
        lines += ["", "ATE cm (`--preset fast`); holes_aligned: the TRUE depth with 0 on the pixels where "
                  "undistortion meets an occlusion edge (~1-2 %); holes_offset: the TRUE depth with 0 where the "
                  "registered log has none (disocclusions): the build's sensitivity to those pixels alone.", "",
                  "| scene | split | contract | aligned | offset (registered) | holes_aligned | holes_offset |",
                  "|---|---|---|---|---|---|---|"]
        for r in rows:
            e = r["ate"]
            lines.append(f"| {r['scene']} | {split[r['scene']]} | " + " | ".join(
                f"{e[n]:.3f}" for n in ("contract", "aligned", "offset", "holes_aligned", "holes_offset")) + " |")
    md = "\n".join(lines)
    print(md)
    from bench._results import write_section

    write_section("bench_driver_geometry", md)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
