"""One mapping step's torch-side cost (issue 21): this checkout against a baseline checkout, side by side in one run.

    git worktree add /tmp/goslam-baseline main && (cd /tmp/goslam-baseline && python setup.py build_ext --inplace)
    python -m bench.bench_map_step --baseline /tmp/goslam-baseline [--frames 100] [--no-write]

1. Per step: `bench/_map_step_probe.py` times `optimise_map` steps with `fast`'s mapping config on a ~18k-Gaussian
   map seeded from frame 0 and three views, and the SSIM term's forward + backward alone, CPU ms, `before` (main's
   SSIM and Adam swapped back in) and `after` alternating round by round in one process (between processes the
   shared machine's load moves CPU ms/step by +-30 %, more than the change). The final losses show the two compute
   the same thing (`before`'s equals the baseline checkout's).
2. Whole builds: the first FRAMES frames with `fast`, SLAM inline (bench_map_schedule's child: CPU s/frame, the map
   work's CPU s/frame, ATE, PSNR, depth L1), and `mapper build`'s threaded code path (bench_speed's probe: wall
   s/frame, real-time factor) on the office log.

Split: office (scene seed 0) is what the changes were measured on while writing them; living (seed 0) is held back.
Writes the `bench_map_step` section of bench/RESULTS.md.
"""
from __future__ import annotations

import argparse
import json
import os
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

from bench._results import emit_section
from bench._results import load_average as _load

ROOT = Path(__file__).resolve().parents[1]
PROBE = Path(__file__).resolve().parent / "_map_step_probe.py"
SCENES = {"office": "measured on", "living": "held back"}


def _json_child(cmd: list[str], code: Path) -> dict:
    env = {**os.environ, "PYTHONPATH": str(code), "OMP_NUM_THREADS": "1", "MKL_NUM_THREADS": "1"}
    env.pop("GOSLAM_ALIGN", None)
    out = subprocess.run([sys.executable, *cmd], env=env, cwd=code, capture_output=True, text=True, timeout=3600)
    if out.returncode != 0:
        raise RuntimeError(f"{cmd} in {code} failed:\n{out.stderr[-3000:]}")
    res = json.loads(out.stdout.strip().splitlines()[-1])
    res["load"] = _load()
    return res


def _ratio(a: float, b: float) -> str:
    return f"{b / a:.2f}" if a else "n/a"


def main(argv=None) -> int:
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--baseline", type=Path, required=True, help="a checkout of the code to compare against (built)")
    p.add_argument("--frames", type=int, default=100, help="frames of each whole build")
    p.add_argument("--processes", type=int, default=2, help="per-step probe processes per scene")
    p.add_argument("--rounds", type=int, default=8, help="optimise_map rounds per probe process")
    p.add_argument("--build-repeats", type=int, default=3, help="inline builds per side and scene (median CPU)")
    p.add_argument("--workdir", type=Path, default=Path(tempfile.gettempdir()) / "goslam-bench-speed")
    p.add_argument("--no-write", action="store_true")
    args = p.parse_args(argv)
    from bench.bench_speed import _frames, _log
    from bench.bench_speed import _probe as _speed_probe

    base, new = args.baseline.resolve(), ROOT
    sides = (("baseline", base), ("new", new))
    args.workdir.mkdir(parents=True, exist_ok=True)
    t0, start_load = time.perf_counter(), _load()

    def frames(room: str) -> Path:     # bench_speed's pickles: the whole loop's when there is one
        whole = args.workdir / f"frames_{room}_s0_160x120_300.pkl"
        return whole if whole.exists() else _frames(args.workdir, room, 0, 160, 120, max(args.frames, 20))

    steps: dict = {}
    for room in SCENES:
        steps[room] = [_json_child([str(PROBE), str(frames(room)), str(args.rounds), "8"], new)
                       for _ in range(args.processes)]
        print(f"  step {room:7s} {json.dumps(steps[room])}", flush=True)
    builds: dict = {}
    for room in SCENES:
        runs = {name: [] for name, _ in sides}
        for _ in range(args.build_repeats):
            for name, code in sides:
                runs[name].append(_json_child(["-m", "bench.bench_map_schedule", "--child", str(frames(room)),
                                               str(args.frames), "fast", "{}"], code))
                print(f"  build {room:7s} {name:8s} {json.dumps(runs[name][-1])}", flush=True)
        for name, rs in runs.items():     # median CPU over the repeats; the rest is deterministic
            builds[(room, name)] = {**rs[-1], **{k: statistics.median(r[k] for r in rs)
                                                 for k in ("cpu_s_per_frame", "mapping_cpu_s_per_frame")}}
    threaded = {}
    log = _log(args.workdir, "office", 160, 120)
    for name, code in sides:
        threaded[name] = _speed_probe(code, "build", log, args.workdir / f"map_step_{name}", "fast", args.frames)
        print(f"  mapper build {name:8s} {json.dumps(threaded[name])}", flush=True)

    def commit(code: Path) -> str:
        r = subprocess.run(["git", "-C", str(code), "rev-parse", "--short", "HEAD"], capture_output=True, text=True)
        return r.stdout.strip() or "?"

    med = lambda rs, k: statistics.median(r[k] for r in rs)  # noqa: E731
    lines = [f"Command: `python -m bench.bench_map_step {' '.join(sys.argv[1:] if argv is None else map(str, argv))}`.",
             "", f"Machine: {os.cpu_count()} cores shared with other jobs, load average {start_load} at the start, "
             f"{_load()} at the end ({(time.perf_counter() - t0) / 60:.1f} min). Baseline: `{base}` at {commit(base)}; "
             f"new: this checkout at {commit(new)} (plus uncommitted edits, if any). One thread, native rasterizer, "
             "CPU time (the figure the shared machine hurts least); baseline and new alternate.", "",
             "### One mapping step (`fast` config, 160x120, a map seeded from frame 0's pixels, three views)", "",
             f"{args.processes} process(es) per scene, each alternating `before` / `after` over {args.rounds} rounds of 8 "
             "steps (median per process, then median over processes). `SSIM` = the SSIM term's forward + backward "
             "alone. `loss`: the round's mean loss from the same start.", "",
             "| split | scene | Gaussians | before CPU ms/step | after CPU ms/step | after / before | before SSIM ms "
             "| after SSIM ms | SSIM after / before | loss before | loss after | load |",
             "|---|---|---|---|---|---|---|---|---|---|---|---|"]
    for room, runs in steps.items():
        a, b = [r["before"] for r in runs], [r["after"] for r in runs]
        lines.append(f"| {SCENES[room]} | {room} | {runs[0]['gaussians']} | {med(a, 'step_cpu_ms'):.1f} | "
                     f"{med(b, 'step_cpu_ms'):.1f} | {_ratio(med(a, 'step_cpu_ms'), med(b, 'step_cpu_ms'))} | "
                     f"{med(a, 'ssim_cpu_ms'):.2f} | {med(b, 'ssim_cpu_ms'):.2f} | "
                     f"{_ratio(med(a, 'ssim_cpu_ms'), med(b, 'ssim_cpu_ms'))} | {a[0]['loss']:.7f} | "
                     f"{b[0]['loss']:.7f} | {runs[-1]['load']} |")
    lines += ["", f"### Whole `fast` builds, first {args.frames} frames, 160x120, Kinect-like depth noise", "",
              f"SLAM inline (bench_map_schedule's child: the process CPU time is the work), {args.build_repeats} runs "
              "per side alternating, median CPU:", "",
              "| split | scene | code | CPU s/frame | map work CPU s/frame | ATE cm | PSNR dB | depth L1 cm | Gaussians "
              "| load |", "|---|---|---|---|---|---|---|---|---|---|"]
    for (room, name), r in builds.items():
        lines.append(f"| {SCENES[room]} | {room} | {name} | {r['cpu_s_per_frame']:.3f} | "
                     f"{r['mapping_cpu_s_per_frame']:.3f} | {r['ate_cm']:.3f} | {r['psnr_db']:.2f} | "
                     f"{r['depth_l1_cm']:.2f} | {r['gaussians']} | {r['load']} |")
    for room in SCENES:
        a, b = builds[(room, "baseline")], builds[(room, "new")]
        lines.append(f"| {SCENES[room]} | {room} | new / baseline | {_ratio(a['cpu_s_per_frame'], b['cpu_s_per_frame'])}"
                     f" | {_ratio(a['mapping_cpu_s_per_frame'], b['mapping_cpu_s_per_frame'])} | "
                     f"{_ratio(a['ate_cm'], b['ate_cm'])} | {b['psnr_db'] - a['psnr_db']:+.2f} dB | | | |")
    lines += ["", "`mapper build`'s code path (office log, `--poses slam`, no segmentation, mapping on its worker "
              "thread):", "", "| code | s/frame | CPU s/frame | tracking | mapping | RTF | ATE cm | PSNR dB | load |",
              "|---|---|---|---|---|---|---|---|---|"]
    for name, m in threaded.items():
        lines.append(f"| {name} | {m['s_per_frame']:.3f} | {m['cpu_s_per_frame']:.3f} | "
                     f"{m['tracking_s_per_frame']:.3f} | {m['mapping_s_per_frame']:.3f} | {m['rtf']:.2f} | "
                     f"{m['ate_cm']:.3f} | {m['psnr_db']:.2f} | {m['load']} |")
    emit_section("bench_map_step", lines, write=not args.no_write)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
