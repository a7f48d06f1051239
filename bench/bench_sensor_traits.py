"""What each simulated real-sensor trait does to SLAM: ATE / PSNR / depth L1 with no trait, each trait alone, and
all of them (`--realistic`), on office (the split the traits' settings were looked at on) and bedroom (held back).

    python -m bench.bench_sensor_traits [--scenes office,bedroom] [--variants none,exposure,...]
                                        [--held-back-variants none,realistic-kinect,...] [--frames 300]
                                        [--jobs 2] [--workdir DIR] [--no-write]

Each (scene, variant) is simulated with `mapper.sim.simulate_log(traits=...)` (cached under --workdir) and built
with `mapper build`'s code path (`--preset fast --poses slam`, no segmentation), so unregistered depth goes
through the real ingest registration. PSNR and depth L1 are the build's own figures: the map rendered at each
keyframe against that keyframe's logged colour and depth, i.e. against the *corrupted* sensor frames (a map can
only be as close to them as their noise allows). Writes the `bench_sensor_traits` section of bench/RESULTS.md,
after every finished build (a cut-short run keeps what it measured).
"""
from __future__ import annotations

import argparse
import json
import os
import platform
import tempfile
import time
from concurrent.futures import ProcessPoolExecutor, as_completed
from pathlib import Path

import numpy as np

from bench._results import load_average

VARIANTS = {
    "none": {},
    "offset-unregistered": {"depth_camera": "unregistered"},
    "offset-registered": {"depth_camera": "registered"},
    "exposure": {"exposure_drift": True},
    "blur": {"motion_blur_s": 0.02},
    "edges": {"depth_edges": True},
    "noise-kinect": {"noise_model": "kinect"},
    "noise-realsense": {"noise_model": "realsense"},
    "realistic-kinect": "kinect",
    "realistic-realsense": "realsense",
}
# in the order they run (after every scene's none and realistic-kinect): a cut-short run has the telling rows
DEFAULT_VARIANTS = ("none", "realistic-kinect", "noise-kinect", "edges", "offset-unregistered", "exposure", "blur",
                    "realistic-realsense", "noise-realsense", "offset-registered")
DEFAULT_HELD_BACK = ("none", "realistic-kinect", "noise-kinect", "edges", "offset-unregistered", "exposure", "blur",
                     "realistic-realsense")
SPLIT = {"office": "tuning", "bedroom": "held back"}


def traits_for(variant: str):
    from mapper.sim import SensorTraits

    spec = VARIANTS[variant]
    return SensorTraits.realistic(spec) if isinstance(spec, str) else SensorTraits(**spec)


def run_one(scene: str, variant: str, frames: int, width: int, height: int, workdir: str) -> dict:
    """Simulate (cached) and build one (scene, variant); returns the build's metrics and timings."""
    os.environ.setdefault("OMP_NUM_THREADS", "1")
    import torch

    torch.set_num_threads(1)
    from mapper._build import BuildOptions, build_map
    from mapper.sim import simulate_log

    wd = Path(workdir)
    key = f"{scene}_{variant}_{frames}_{width}x{height}"
    done = wd / f"{key}.{_code_hash()}.json"
    if done.exists():                        # measured by an earlier run of the same simulator code
        return json.loads(done.read_text())
    log = wd / f"{key}.{_code_hash()}.mcap"
    t0 = time.perf_counter()
    if not log.exists():
        simulate_log(scene, log, frames=frames, width=width, height=height, progress=False,
                     traits=traits_for(variant))
    sim_s = time.perf_counter() - t0
    t0, c0 = time.perf_counter(), time.process_time()
    res = build_map(BuildOptions(log=log, out=wd / f"map_{scene}_{variant}", preset="fast", poses="slam",
                                 segmenter="none", device="cpu"))
    m = res.metrics
    out = {"scene": scene, "variant": variant, "frames": m["frames"], "keyframes": m["keyframes"],
            "gaussians": m["gaussians"], "ate_rmse_cm": m["ate_rmse_cm"], "psnr_db": m["psnr_db"],
            "depth_l1_cm": m["depth_l1_cm"], "sim_s": sim_s, "build_s": time.perf_counter() - t0,
            "cpu_s_per_frame": (time.process_time() - c0) / max(1, m["frames"]),
            "registered": any("registered" in c for c in res.ingest.get("choices", ()))}
    out = {k: (float(v) if isinstance(v, np.floating) else v) for k, v in out.items()}
    from mapstore import atomic_write

    with atomic_write(done) as f:
        f.write(json.dumps(out).encode())
    return out


def _code_hash() -> str:
    """Short hash of the simulator's sensor code: a cached log or result is reused only for the same code."""
    import hashlib

    sim = Path(__file__).resolve().parent.parent / "mapper" / "sim"
    h = hashlib.sha1()
    for name in ("_sensor.py", "_render.py", "_log.py"):
        h.update((sim / name).read_bytes())
    return h.hexdigest()[:10]


def _fmt(v, d=2):
    return "n/a" if v is None else f"{v:.{d}f}"


def render_section(rows: list[dict], args, pending: list[tuple[str, str]], load: str) -> str:
    order = {v: i for i, v in enumerate(VARIANTS)}
    rows = sorted(rows, key=lambda r: (list(SPLIT).index(r["scene"]) if r["scene"] in SPLIT else 9,
                                       order[r["variant"]]))
    base = {r["scene"]: r for r in rows if r["variant"] == "none"}
    lines = [
        "## bench_sensor_traits",
        "",
        f"`python -m bench.bench_sensor_traits --jobs {args.jobs}`: {args.frames}-frame loops at "
        f"{args.width}x{args.height}, `mapper build --preset fast --poses slam` (CPU, 1 torch thread per build, "
        f"{args.jobs} builds at once), machine {platform.processor() or platform.machine()} with {os.cpu_count()} "
        f"shared CPUs (load average {load}). office = the split the trait settings were looked at on, bedroom = "
        f"held back. PSNR / depth L1 are against the logged (corrupted) frames. Delta ATE = ATE minus the same "
        f"scene's no-trait ATE.",
        "",
        "| scene (split) | traits | frames | keyframes | Gaussians | ATE cm | delta ATE cm | PSNR dB | depth L1 cm | "
        "depth registered by ingest | simulate s | build s | CPU s/frame |",
        "|---|---|---|---|---|---|---|---|---|---|---|---|---|",
    ]
    for r in rows:
        b = base.get(r["scene"])
        d = None if b is None or r["ate_rmse_cm"] is None or b["ate_rmse_cm"] is None \
            else r["ate_rmse_cm"] - b["ate_rmse_cm"]
        lines.append(f"| {r['scene']} ({SPLIT.get(r['scene'], '?')}) | {r['variant']} | {r['frames']} | "
                     f"{r['keyframes']} | {r['gaussians']} | {_fmt(r['ate_rmse_cm'])} | "
                     f"{'' if d is None else f'{d:+.2f}'} | {_fmt(r['psnr_db'])} | {_fmt(r['depth_l1_cm'])} | "
                     f"{'yes' if r['registered'] else 'no'} | {r['sim_s']:.0f} | {r['build_s']:.0f} | "
                     f"{r['cpu_s_per_frame']:.2f} |")
    lines.append("")
    for scene in [s for s in SPLIT if s in base]:
        singles = [r for r in rows if r["scene"] == scene and r["variant"] not in ("none",)
                   and not r["variant"].startswith("realistic") and r["ate_rmse_cm"] is not None]
        if singles:
            ranked = sorted(singles, key=lambda r: -r["ate_rmse_cm"])
            lines.append(f"Single traits by ATE, worst first ({scene}): " + ", ".join(
                f"{r['variant']} {r['ate_rmse_cm'] - base[scene]['ate_rmse_cm']:+.2f} cm" for r in ranked) + ".")
    traits_doc = ("Traits (mapper.sim.SensorTraits): offset = the depth camera 2.5 cm from colour with its own "
                  "58.5 deg pinhole (Kinect rig), unregistered = written in its own frame and registered by the "
                  "ingest, registered = forward-projected with a z-buffer by the simulator (librealsense align); "
                  "exposure = gain / white-balance drift + auto-exposure steps; blur = 20 ms exposure, mean of "
                  "sub-frame renders; edges = flying pixels + missing returns at edges, grazing angles and dark "
                  "surfaces; noise-kinect = Kinect v1 (Nguyen 2012 axial + lateral, 1/8 px disparity steps, projector "
                  "shadow, 0.5-5 m); noise-realsense = D435 (z^2 x 0.08 / (f b), second-imager shadow, 1 mm); "
                  "realistic-X = all of them at sensor X's settings (realsense: unregistered depth, 12.5 ms).")
    lines += ["", traits_doc]
    if args.note:
        lines += ["", args.note]
    if pending:
        lines += ["", "Not measured in this run (cut short or not asked): " +
                  ", ".join(f"{s} {v}" for s, v in pending) + "."]
    return "\n".join(lines)


def main(argv=None) -> int:
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--scenes", default="office,bedroom")
    p.add_argument("--variants", default=",".join(DEFAULT_VARIANTS), help="variants built on office")
    p.add_argument("--held-back-variants", default=",".join(DEFAULT_HELD_BACK), help="variants built on bedroom")
    p.add_argument("--frames", type=int, default=300)
    p.add_argument("--width", type=int, default=160)
    p.add_argument("--height", type=int, default=120)
    p.add_argument("--jobs", type=int, default=2)
    p.add_argument("--workdir", type=Path, default=Path(tempfile.gettempdir()) / "goslam-bench-sensor-traits")
    p.add_argument("--no-write", action="store_true")
    p.add_argument("--note", default="", help="a sentence appended to the section (how the run went)")
    p.add_argument("--from-cache", action="store_true",
                   help="only report (scene, variant) pairs an earlier run measured with this simulator code")
    args = p.parse_args(argv)
    scenes = [s for s in args.scenes.split(",") if s]
    tasks = []
    for scene in scenes:
        vs = args.held_back_variants if SPLIT.get(scene) == "held back" else args.variants
        for v in [v for v in vs.split(",") if v]:
            if v not in VARIANTS:
                p.error(f"unknown variant {v!r}; choose from {', '.join(VARIANTS)}")
            tasks.append((scene, v))
    # interleave so that the most telling rows (none, realistic) of both scenes come first
    tasks.sort(key=lambda t: (({"none": 0, "realistic-kinect": 1}.get(t[1], 2)), 0))
    args.workdir.mkdir(parents=True, exist_ok=True)
    rows: list[dict] = []
    pending = list(tasks)
    if args.from_cache:
        tasks = [(s, v) for s, v in tasks
                 if (args.workdir / f"{s}_{v}_{args.frames}_{args.width}x{args.height}.{_code_hash()}.json").exists()]
    import multiprocessing as mp

    md = render_section(rows, args, pending, load_average())
    with ProcessPoolExecutor(max_workers=args.jobs, mp_context=mp.get_context("spawn")) as ex:
        futs = {ex.submit(run_one, s, v, args.frames, args.width, args.height, str(args.workdir)): (s, v)
                for s, v in tasks}
        for fut in as_completed(futs):
            s, v = futs[fut]
            pending.remove((s, v))
            r = fut.result()
            rows.append(r)
            print(f"{s:8s} {v:20s} frames {r['frames']} ATE {_fmt(r['ate_rmse_cm'])} cm  PSNR {_fmt(r['psnr_db'])} dB  "
                  f"depth L1 {_fmt(r['depth_l1_cm'])} cm  gaussians {r['gaussians']}  sim {r['sim_s']:.0f} s  "
                  f"build {r['build_s']:.0f} s  cpu {r['cpu_s_per_frame']:.2f} s/f", flush=True)
            load = load_average()
            md = render_section(rows, args, pending, load)
            if not args.no_write:
                from bench._results import write_section

                write_section("bench_sensor_traits", md)
    print(md)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
