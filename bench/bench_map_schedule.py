"""Mapping schedule (issue 21): the map work per frame of log, variants side by side on the same frames.

    python -m bench.bench_map_schedule [--frames 100] [--variants a,b] [--scenes office:0,...] [--jobs 2] [--no-write]

Each (variant, scene) runs `SplatSlam` inline (no worker thread, so the process CPU time is the work itself) in its
own child process on the first FRAMES frames of a 300-frame loop at 160x120 with Kinect-like depth noise (bench_speed's
frames). Reported: CPU s/frame (all of it, and the map work's share), ATE, and the final map rendered from every
keyframe: PSNR and depth L1 against the keyframe (as `mapper build`'s metrics). Split: office and bedroom (scene seed
0) are what the variants were tuned on; living (seed 0) and office (seed 1: another layout, colours, textures and
noise) are held back.

Writes the `bench_map_schedule` section of bench/RESULTS.md.
"""
from __future__ import annotations

import argparse
import json
import os
import subprocess
import sys
import tempfile
import time
from concurrent.futures import ThreadPoolExecutor
from pathlib import Path

from bench._results import emit_section
from bench._results import load_average as _load

ROOT = Path(__file__).resolve().parents[1]
SCENES = {"office:0": "tuning", "bedroom:0": "tuning", "living:0": "held back", "office:1": "held back"}
# name -> (preset, [mapping] overrides)
VARIANTS = {
    "fast (before)": ("fast", {"every_n_frames": 4, "iterations": 12, "densify_between_rounds": True}),
    "fast": ("fast", {}),
    "fast + half-res steps": ("fast", {"half_res_fraction": 0.5, "iterations": 6}),
    "accurate (before)": ("accurate", {"iterations": 20, "densify_between_rounds": True}),
    "accurate": ("accurate", {}),
}


def _child(frames_path: str, n: int, preset: str, overrides: dict) -> dict:
    """One run (in the child process): CPU s/frame, the map work's CPU s/frame, ATE, PSNR, depth L1."""
    import mapper  # noqa: F401  (before torch: mapper sets the OpenMP wait policy)
    import pickle

    import numpy as np
    import torch

    from mapper.slam import SplatSlam, ate_rmse_cm, depth_l1_cm, load_config, psnr_db

    torch.set_num_threads(1)
    with open(frames_path, "rb") as f:
        intr, frames = pickle.load(f)
    frames = frames[:n]
    sections: dict = {}
    for key, val in overrides.items():
        sec, _, name = key.rpartition(".")
        sections.setdefault(sec or "mapping", {})[name] = val
    cfg = load_config(preset).replace(**sections)
    slam = SplatSlam(intr, cfg)
    c0 = time.process_time()
    for k, fr in enumerate(frames):
        slam.process(index=k, stamp_ns=fr.stamp_ns, rgb=fr.rgb, depth_m=fr.depth_m,
                     world_from_camera=fr.world_from_camera if k == 0 else None)
    cpu = time.process_time() - c0
    psnr, l1 = [], []
    for kf in slam.keyframes:
        r = slam.render_keyframe(kf)
        psnr.append(psnr_db(r.color, kf.rgb.astype(np.float32) / 255.0))
        l1.append(depth_l1_cm(r.depth, kf.depth_m))
    out = {"cpu_s_per_frame": cpu / n, "mapping_cpu_s_per_frame": slam.mapping_cpu_seconds / n,
           "ate_cm": ate_rmse_cm(np.stack(slam.poses), np.stack([f.world_from_camera for f in frames])),
           "psnr_db": float(np.mean(psnr)), "depth_l1_cm": float(np.nanmean(l1)), "gaussians": len(slam.gaussians)}
    slam.close()
    return out


def _run(frames_path: Path, n: int, preset: str, overrides: dict) -> dict:
    env = {**os.environ, "PYTHONPATH": str(ROOT), "OMP_NUM_THREADS": "1", "MKL_NUM_THREADS": "1"}
    out = subprocess.run([sys.executable, "-m", "bench.bench_map_schedule", "--child", str(frames_path), str(n),
                          preset, json.dumps(overrides)], env=env, cwd=ROOT, capture_output=True, text=True,
                         timeout=3600)
    if out.returncode != 0:
        raise RuntimeError(f"{preset} {overrides} on {frames_path} failed:\n{out.stderr[-3000:]}")
    res = json.loads(out.stdout.strip().splitlines()[-1])
    res["load"] = _load()
    return res


def main(argv=None) -> int:
    if argv is None and len(sys.argv) > 1 and sys.argv[1] == "--child":
        path, n, preset, ov = sys.argv[2:6]
        print(json.dumps(_child(path, int(n), preset, json.loads(ov))))
        return 0
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--frames", type=int, default=100)
    p.add_argument("--variants", default=",".join(VARIANTS), help="comma-separated names of VARIANTS")
    p.add_argument("--extra", action="append", default=[],
                   help='an extra variant NAME=PRESET:JSON, e.g. \'it8=fast:{"iterations": 8}\' (keys: [mapping], '
                        'or section.key)')
    p.add_argument("--scenes", default=",".join(SCENES))
    p.add_argument("--jobs", type=int, default=2)
    p.add_argument("--size", default="160x120", help="WxH of the frames")
    p.add_argument("--workdir", type=Path, default=Path(tempfile.gettempdir()) / "goslam-bench-speed")
    p.add_argument("--no-write", action="store_true")
    args = p.parse_args(argv)
    from bench.bench_speed import _frames

    variants = {k: VARIANTS[k] for k in args.variants.split(",") if k}
    for spec in args.extra:
        name, _, rest = spec.partition("=")
        preset, _, js = rest.partition(":")
        variants[name] = (preset, json.loads(js))
    scenes = [s for s in args.scenes.split(",") if s]
    size = tuple(int(x) for x in args.size.split("x"))
    args.workdir.mkdir(parents=True, exist_ok=True)
    def frames(scene: str) -> Path:     # bench_speed's pickles: the whole loop's when there is one, else FRAMES
        room, seed = scene.split(":")
        whole = args.workdir / f"frames_{room}_s{seed}_{size[0]}x{size[1]}_300.pkl"
        return whole if whole.exists() else _frames(args.workdir, room, int(seed), *size, args.frames)

    paths = {s: frames(s) for s in scenes}
    t0 = time.perf_counter()
    start_load = _load()
    jobs = [(v, s) for s in scenes for v in variants]
    with ThreadPoolExecutor(max_workers=args.jobs) as ex:
        futs = {job: ex.submit(_run, paths[job[1]], args.frames, *variants[job[0]]) for job in jobs}
        res = {}
        for job, fut in futs.items():
            res[job] = fut.result()
            print(f"  {job[1]:10s} {job[0]:24s} {json.dumps(res[job])}", flush=True)
    lines = [f"Command: `python -m bench.bench_map_schedule {' '.join(sys.argv[1:] if argv is None else argv)}`.", "",
             f"Machine: {os.cpu_count()} cores shared with other jobs, load average {start_load} at the start, "
             f"{_load()} at the end ({(time.perf_counter() - t0) / 60:.1f} min, {args.jobs} runs at a time). "
             f"First {args.frames} frames of each 300-frame loop, {args.size}, Kinect-like depth noise, mapping inline "
             "(CPU time = the work; `mapper build` overlaps the map work with tracking on a second thread). "
             "PSNR / depth L1: the final map from every keyframe's pose against the keyframe.", "",
             "| split | scene (seed) | variant | CPU s/frame | map work CPU s/frame | ATE cm | PSNR dB | depth L1 cm "
             "| Gaussians | load |", "|---|---|---|---|---|---|---|---|---|---|"]
    for (v, s), r in res.items():
        room, seed = s.split(":")
        lines.append(f"| {SCENES.get(s, '?')} | {room} ({seed}) | {v} | {r['cpu_s_per_frame']:.3f} | "
                     f"{r['mapping_cpu_s_per_frame']:.3f} | {r['ate_cm']:.3f} | {r['psnr_db']:.2f} | "
                     f"{r['depth_l1_cm']:.2f} | {r['gaussians']} | {r['load']} |")
    lines += ["", "Variants: " + "; ".join(f"`{k}` = {p} + {json.dumps(o)}" for k, (p, o) in variants.items())]
    emit_section("bench_map_schedule", lines, write=not args.no_write)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
