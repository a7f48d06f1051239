"""The whole mapper on the simulated scenes: simulate -> `mapper build` -> SLAM quality -> `queryd eval` (Table I).

    python -m bench.bench_build [--scenes office,living,bedroom] [--frames 300] [--preset fast] [--dir DIR]
                                [--reuse [--refuse]] [--depth-noise]

--reuse keeps logs and maps already in DIR (a 300-frame build takes ~10 min per scene on 2 cores); --refuse then
re-runs only the semantic half of the build (segment, fuse, boxes, classes: bench/_refuse.py) on those maps, so
fusion and query changes can be measured without re-running SLAM. --depth-noise simulates Kinect-like depth noise and
holes (`mapper simulate --depth-noise`). Writes the `bench_build_<preset>` (`bench_build_<preset>_noisy`) section of
RESULTS.md. The builds run one after another; to build in parallel, run `mapper build SCENE.mcap --out SCENE.map
--preset P --json` per scene in DIR first, then this with --reuse.
"""
from __future__ import annotations

import argparse
import json
import os
import platform
import subprocess
import sys
import time
from pathlib import Path


def _run(*args: str) -> subprocess.CompletedProcess:
    return subprocess.run([sys.executable, "-m", *args], capture_output=True, text=True)


def default_dir(depth_noise: bool) -> Path:
    """Where the simulated logs (and maps) of this benchmark live; other benchmarks reuse the logs."""
    return Path("/tmp/goslam-bench-build" + ("-noisy" if depth_noise else ""))


def simulate_logs(directory: Path, scenes: list[str], *, frames: int = 300, depth_noise: bool = False,
                  reuse: bool = True) -> bool:
    """`mapper simulate` DIR/SCENE.mcap for each scene (kept when reuse and it exists); False (stderr printed)
    when a simulation fails."""
    directory.mkdir(parents=True, exist_ok=True)
    for scene in scenes:
        log = directory / f"{scene}.mcap"
        if not (reuse and log.exists()):
            r = _run("mapper.cli", "simulate", "--scene", scene, "--frames", str(frames), "--out", str(log),
                     *(["--depth-noise"] if depth_noise else []))
            if r.returncode:
                print(r.stderr, file=sys.stderr)
                return False
    return True


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--scenes", default="office,living,bedroom")
    ap.add_argument("--frames", type=int, default=300)
    ap.add_argument("--preset", default="fast", choices=["fast", "accurate"])
    ap.add_argument("--dir", type=Path, default=None, help="default /tmp/goslam-bench-build[-noisy]")
    ap.add_argument("--depth-noise", action="store_true")
    ap.add_argument("--jobs", type=int, default=1, help="builds at a time (each with OMP_NUM_THREADS=1 when > 1)")
    ap.add_argument("--reuse", action="store_true")
    ap.add_argument("--refuse", action="store_true")
    ap.add_argument("--config", type=Path, default=None,
                    help="a `mapper build --config` TOML over the preset (e.g. [mapping] lr_exposure = 0.0 to compare)")
    ap.add_argument("--no-write", action="store_true")
    args = ap.parse_args(argv)
    args.dir = args.dir or default_dir(args.depth_noise)
    rows, evals = [], {}
    scenes = args.scenes.split(",")
    if not simulate_logs(args.dir, scenes, frames=args.frames, depth_noise=args.depth_noise, reuse=args.reuse):
        return 1
    # Builds, `--jobs` at a time (each single-threaded then, so s/frame is one core's under that load).
    todo = [s for s in scenes if not (args.reuse and (args.dir / f"{s}.map").exists())]
    reused = [s for s in scenes if s not in todo]
    env = dict(os.environ, **({"OMP_NUM_THREADS": "1"} if args.jobs > 1 else {}))
    build_s: dict[str, float] = {}
    for i in range(0, len(todo), args.jobs):
        batch = todo[i:i + args.jobs]
        t0 = time.perf_counter()
        procs = {s: subprocess.Popen([sys.executable, "-m", "mapper.cli", "build", str(args.dir / f"{s}.mcap"), "--out",
                                      str(args.dir / f"{s}.map"), "--preset", args.preset, "--json",
                                      *(["--config", str(args.config)] if args.config else [])], env=env,
                                     stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True) for s in batch}
        for s, p in procs.items():
            _, err = p.communicate()
            if p.returncode:
                print(err, file=sys.stderr)
                return 1
            build_s[s] = time.perf_counter() - t0
    for scene in scenes:
        log, out = args.dir / f"{scene}.mcap", args.dir / f"{scene}.map"
        if args.reuse and args.refuse:
            from bench._refuse import refuse
            import shutil

            fresh = args.dir / f"{scene}.refused.map"
            shutil.rmtree(fresh, ignore_errors=True)
            refuse(out, fresh)
            out = fresh
        from mapstore import open_map

        m = open_map(out)
        met = m.metrics
        rows.append((scene, met, len(m.objects), build_s.get(scene)))
        r = _run("queryd.cli", "eval", str(out), "--log", str(log), "--queries",
                 str(Path(__file__).resolve().parent.parent / "queryd" / "queries" / f"{scene}.json"), "--json")
        if r.returncode:
            print(r.stderr, file=sys.stderr)
            return 1
        evals[scene] = json.loads(r.stdout)
        print(scene, {k: met.get(k) for k in ("ate_rmse_cm", "psnr_db", "psnr_raw_db", "depth_l1_cm",
                                              "seconds_per_frame")},
              {k: (round(v["precision"], 2), round(v["recall"], 2), round(v["iou"], 2))
               for k, v in evals[scene]["methods"].items()}, flush=True)
    from queryd._eval import format_table

    noisy = " --depth-noise" if args.depth_noise else ""
    lines = [f"## whole mapper, `{args.preset}`{', depth noise' if noisy else ''} (`python -m bench.bench_build "
             f"--preset {args.preset}{noisy}{' --scenes ' + args.scenes if noisy else ''}"
             f"{f' --jobs {args.jobs}' if args.jobs > 1 else ''}"
             f"{' --reuse --refuse' if args.refuse else ''}`)", "",
             f"Machine: {platform.machine()}, {os.cpu_count()} CPUs (shared), Python {platform.python_version()}; "
             f"simulated scenes{' with Kinect-like depth noise and holes' if noisy else ''}, {args.frames} frames at "
             f"160x120, preset `{args.preset}`, SLAM poses (tracking on), "
             "annotations segmenter, default query sets (queryd/queries/*.json, half paraphrased). "
             + (f"Maps built {args.jobs} at a time on the shared cores, single-threaded each: s/frame is one "
                "core's under that load." if args.jobs > 1 else "Maps built one at a time.")
             + (f" Maps of {', '.join(reused)} reused from an earlier run of this benchmark." if reused else "")
             + (f" Config over the preset: {args.config.name}." if args.config else "")
             + " PSNR: under each keyframe's exposure (`[mapping] lr_exposure`); raw: the render as it is.", "",
             "| scene | ATE cm | PSNR dB | PSNR raw dB | depth L1 cm | s/frame (track + map) | Gaussians | keyframes | "
             "objects |",
             "|---|---:|---:|---:|---:|---:|---:|---:|---:|"]
    for scene, met, n_obj, _ in rows:
        raw = met.get("psnr_raw_db", met["psnr_db"])
        lines.append(f"| {scene} | {met['ate_rmse_cm']:.2f} | {met['psnr_db']:.2f} | {raw:.2f} | {met['depth_l1_cm']:.2f} | "
                     f"{met['seconds_per_frame']:.2f} ({met['tracking_s_per_frame']:.2f} + "
                     f"{met['mapping_s_per_frame']:.2f}) | {met['gaussians']} | {met['keyframes']} | {n_obj} |")
    lines += ["", "Query metrics (CONTRACT.md section 4): precision / recall / IoU per scene and method "
              "(Go-SLAM paper on Replica: 0.61 / 0.73 / 0.59).", "", format_table(evals)]
    text = "\n".join(lines)
    print(text)
    if not args.no_write:
        from bench._results import write_section

        write_section(f"bench_build_{args.preset}{'_noisy' if noisy else ''}", text)
    return 0


if __name__ == "__main__":
    sys.exit(main())
