"""The mapping step's cost (issue 21): where one step's time goes, this checkout against a baseline checkout, side by
side in one run; whole builds; and whether fewer steps per frame keep the map.

    git worktree add /tmp/goslam-baseline main && (cd /tmp/goslam-baseline && python setup.py build_ext --inplace)
    python -m bench.bench_map_step --baseline /tmp/goslam-baseline [--frames 100] [--no-write]

1. Profile: `bench/_map_step_profile.py` takes one `fast` mapping step apart stage by stage (view culling and
   gathers, projection, binning, forward and backward raster, the chain rule, SSIM, the other loss terms, Adam; and
   the once-per-round densify), CPU ms, at 160x120 and 320x240, on a map seeded from frame 0 and densified from
   frames 5 and 10: the baseline checkout's step, this checkout's (`new`), and this checkout with the torch twins
   of the two replaced stages (`new, torch twins`: the mask + gathers + `to_camera` render and the torch SSIM),
   one process each, alternating.
2. Whole builds, SLAM inline (bench_map_schedule's child: CPU s/frame, the map work's CPU s/frame, ATE, PSNR, depth
   L1), `fast`, the first FRAMES frames at 160x120, baseline and new alternating.
3. Steps per mapping round (this checkout): `fast` with 8 (the preset), 6 and 5 Adam steps a round, SLAM inline as
   in 2. The rule for changing the preset: PSNR within 0.2 dB and ATE within 5 % on both rooms.
4. `mapper build`'s threaded code path (bench_speed's probe: wall s/frame, CPU s/frame, real-time factor) on the
   office log: `fast` 160x120 (FRAMES frames), `fast` 320x240 and `accurate` 160x120 (60 frames), against issue
   21's targets.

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
PROFILE = Path(__file__).resolve().parent / "_map_step_profile.py"
SCENES = {"office": "measured on", "living": "held back"}
SIZES = ((160, 120), (320, 240))
STAGES = (("cull", "view culling + gathers (torch)"), ("to_camera", "world -> camera, covariances (torch)"),
          ("to_camera_cull_bwd", "... their backward (torch)"), ("k_project", "kernel: per-Gaussian projection"),
          ("k_sort_bin", "kernel: depth sort + tile binning"), ("k_composite", "kernel: forward raster"),
          ("k_backward_tiles", "kernel: backward raster"), ("k_chain", "kernel: backward chain rule"),
          ("glue", "autograd glue, conversions"), ("ssim", "SSIM forward + backward"),
          ("loss", "L1 colour + depth forward + backward"), ("adam", "Adam (fused, whole map)"))
STEP_VARIANTS = {"fast (8 steps)": {}, "6 steps": {"iterations": 6}, "5 steps": {"iterations": 5}}
TARGETS = {("fast", 160): ("RTF >= 1.0", lambda m: m["rtf"] >= 1.0),
           ("fast", 320): ("<= 0.1 s/frame", lambda m: m["s_per_frame"] <= 0.1),
           ("accurate", 160): ("<= 0.2 s/frame", lambda m: m["s_per_frame"] <= 0.2)}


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
    p.add_argument("--frames", type=int, default=100, help="frames of each 160x120 `fast` build")
    p.add_argument("--small-frames", type=int, default=60, help="frames of the 320x240 and `accurate` builds")
    p.add_argument("--steps", type=int, default=16, help="profiled steps per mode and process")
    p.add_argument("--build-repeats", type=int, default=2, help="inline builds per side and scene (median CPU)")
    p.add_argument("--workdir", type=Path, default=Path(tempfile.gettempdir()) / "goslam-bench-speed")
    p.add_argument("--no-write", action="store_true")
    args = p.parse_args(argv)
    from bench.bench_speed import _frames, _log
    from bench.bench_speed import _probe as _speed_probe

    base, new = args.baseline.resolve(), ROOT
    sides = (("baseline", base), ("new", new))
    args.workdir.mkdir(parents=True, exist_ok=True)
    t0, start_load = time.perf_counter(), _load()

    def frames(room: str, w: int, h: int, n: int) -> Path:     # bench_speed's pickles: the whole loop's if there
        whole = args.workdir / f"frames_{room}_s0_{w}x{h}_300.pkl"
        return whole if whole.exists() else _frames(args.workdir, room, 0, w, h, n)

    # 1. profile
    prof: dict = {}
    for w, h in SIZES:
        for room in SCENES:
            for name, code, mode in (("baseline", base, "before"), ("new", new, "after"), ("twins", new, "before")):
                prof[(w, room, name)] = r = _json_child([str(PROFILE), str(frames(room, w, h, 20)), str(args.steps),
                                                         mode], code)
                print(f"  profile {w}x{h} {room:7s} {name:8s} {json.dumps(r)}", flush=True)
    # 2. inline builds
    builds: dict = {}
    for room in SCENES:
        runs = {name: [] for name, _ in sides}
        for _ in range(args.build_repeats):
            for name, code in sides:
                runs[name].append(_json_child(["-m", "bench.bench_map_schedule", "--child",
                                               str(frames(room, 160, 120, args.frames)), str(args.frames), "fast",
                                               "{}"], code))
                print(f"  build {room:7s} {name:8s} {json.dumps(runs[name][-1])}", flush=True)
        for name, rs in runs.items():     # median CPU over the repeats; the rest is deterministic
            builds[(room, name)] = {**rs[-1], **{k: statistics.median(r[k] for r in rs)
                                                 for k in ("cpu_s_per_frame", "mapping_cpu_s_per_frame")}}
    # 3. steps per round (this checkout)
    sweep: dict = {}
    for room in SCENES:
        for variant, ov in STEP_VARIANTS.items():
            sweep[(room, variant)] = r = _json_child(["-m", "bench.bench_map_schedule", "--child",
                                                      str(frames(room, 160, 120, args.frames)), str(args.frames),
                                                      "fast", json.dumps(ov)], new)
            print(f"  steps {room:7s} {variant:15s} {json.dumps(r)}", flush=True)
    # 4. mapper build, threaded
    threaded: dict = {}
    for preset, w, h, n in (("fast", 160, 120, args.frames), ("fast", 320, 240, args.small_frames),
                             ("accurate", 160, 120, args.small_frames)):
        log = _log(args.workdir, "office", w, h)
        for name, code in sides:
            threaded[(preset, w, name)] = r = _speed_probe(code, "build", log,
                                                           args.workdir / f"map_step_{preset}_{w}_{name}", preset, n)
            print(f"  mapper build {preset} {w}x{h} {name:8s} {json.dumps(r)}", flush=True)

    def commit(code: Path) -> str:
        r = subprocess.run(["git", "-C", str(code), "rev-parse", "--short", "HEAD"], capture_output=True, text=True)
        return r.stdout.strip() or "?"

    lines = [f"Command: `python -m bench.bench_map_step {' '.join(sys.argv[1:] if argv is None else map(str, argv))}`.",
             "", f"Machine: {os.cpu_count()} cores shared with other jobs, load average {start_load} at the start, "
             f"{_load()} at the end ({(time.perf_counter() - t0) / 60:.1f} min). Baseline: `{base}` at {commit(base)}; "
             f"new: this checkout at {commit(new)} (plus uncommitted edits, if any). CPU time (the figure the shared "
             "machine hurts least); baseline and new alternate.", ""]
    for w, h in SIZES:
        g = prof[(w, "office", "new")]
        lines += [f"### One `fast` mapping step, {w}x{h}, stage by stage (CPU ms, median of {args.steps} steps)", "",
                  f"Map seeded from frame 0, densified from frames 5 and 10 ({g['gaussians']} Gaussians office, "
                  f"{prof[(w, 'living', 'new')]['gaussians']} living; ~{g['in_view']} in view); kernel on one thread. "
                  "`new, torch twins`: this checkout's process with the mask + gathers + `to_camera` render and the "
                  "torch SSIM in place of the fused render and the native SSIM (what the malloc policy and the "
                  "build flags alone do). One process per column, baseline / new / twins alternating.",
                  "", "| stage | office baseline | office new, torch twins | office new | living (held back) baseline "
                  "| living new, torch twins | living new |", "|---|---|---|---|---|---|---|"]
        def res(room, side):
            r = prof[(w, room, side)]
            return r[r["modes"][0]]
        for key, label in STAGES:
            row = [" | ".join(f"{res(room, side)['stages_ms'].get(key, 0.0):.2f}" for side in ("baseline", "twins", "new"))
                   for room in SCENES]
            lines.append(f"| {label} | " + " | ".join(row) + " |")
        lines.append("| **step** | " + " | ".join(" | ".join(f"**{res(room, side)['total_ms']:.2f}**" for side in
                                                             ("baseline", "twins", "new")) for room in SCENES) + " |")
        lines.append("| / baseline | " + " | ".join(
            " | ".join(f"{_ratio(res(room, 'baseline')['total_ms'], res(room, side)['total_ms'])}"
                       for side in ("baseline", "twins", "new")) for room in SCENES) + " |")
        lines.append("| densify (once a round) | " + " | ".join(
            " | ".join(f"{prof[(w, room, side)]['densify_ms']:.2f}" for side in ("baseline", "twins", "new"))
            for room in SCENES) + " |")
        lines.append("| load after | " + " | ".join(
            " | ".join(prof[(w, room, side)]["load"] for side in ("baseline", "twins", "new")) for room in SCENES) + " |")
        lines.append("")
    lines += [f"### Whole `fast` builds, first {args.frames} frames, 160x120, Kinect-like depth noise", "",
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
    lines += ["", f"### Steps per mapping round (`fast`, this checkout, first {args.frames} frames, 160x120)", "",
              "SLAM inline as above, one run each. The preset changes only if PSNR stays within 0.2 dB and ATE within "
              "5 % on both rooms.", "",
              "| split | scene | steps | CPU s/frame | map work CPU s/frame | ATE cm | PSNR dB | PSNR vs 8 | depth L1 cm "
              "| depth L1 vs 8 | load |", "|---|---|---|---|---|---|---|---|---|---|---|"]
    for (room, variant), r in sweep.items():
        ref = sweep[(room, next(iter(STEP_VARIANTS)))]
        lines.append(f"| {SCENES[room]} | {room} | {variant} | {r['cpu_s_per_frame']:.3f} | "
                     f"{r['mapping_cpu_s_per_frame']:.3f} | {r['ate_cm']:.3f} | {r['psnr_db']:.2f} | "
                     f"{r['psnr_db'] - ref['psnr_db']:+.2f} dB | {r['depth_l1_cm']:.2f} | "
                     f"{_ratio(ref['depth_l1_cm'], r['depth_l1_cm'])}x | {r['load']} |")
    lines += ["", "### `mapper build`'s code path (office log, `--poses slam`, no segmentation, mapping on its worker "
              "thread)", "", "| preset | size | frames | code | s/frame | CPU s/frame | tracking | mapping | RTF | ATE cm "
              "| PSNR dB | target | met | load |", "|---|---|---|---|---|---|---|---|---|---|---|---|---|---|"]
    for (preset, w, name), m in threaded.items():
        target, ok = TARGETS[(preset, w)]
        lines.append(f"| {preset} | {w}x{w * 3 // 4} | {m['frames']} | {name} | {m['s_per_frame']:.3f} | "
                     f"{m['cpu_s_per_frame']:.3f} | {m['tracking_s_per_frame']:.3f} | {m['mapping_s_per_frame']:.3f} | "
                     f"{m['rtf']:.2f} | {m['ate_cm']:.3f} | {m['psnr_db']:.2f} | {target} | "
                     f"{'yes' if ok(m) else 'no'} | {m['load']} |")
    emit_section("bench_map_step", lines, write=not args.no_write)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
