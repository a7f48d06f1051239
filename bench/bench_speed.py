"""Build speed (issue 21): tracking, the whole `fast` / `accurate` builds and their real-time factor, this checkout
against a baseline checkout, side by side in one run.

    git worktree add /tmp/goslam-baseline main && (cd /tmp/goslam-baseline && python setup.py build_ext --inplace)
    python -m bench.bench_speed --baseline /tmp/goslam-baseline [--quick] [--no-write]

Every figure is measured by `bench/_speed_probe.py` in a child process whose PYTHONPATH is the checkout under test,
baseline and new alternating (so a change of the machine's load hits both). The machine is shared (2 cores, other
engineers' jobs): wall times are inflated by the load printed beside them, so the ratios new / baseline and the
process CPU time per frame (less load-sensitive) are the figures to read.

1. Tracking only (mapping rounds off, `fast`): wall and CPU ms/frame and the per-step profile, office, 160x120 and
   320x240.
2. Whole builds (`mapper build`'s code path, `--poses slam`, no segmentation) of the whole 300-frame office log and
   of a held-back room (living, scene seed 1): `fast` at 160x120 and 320x240, `accurate` at 160x120: wall s/frame,
   process CPU s/frame (both threads), the stages, real-time factor (log seconds per wall second), ATE.
3. Tracking ATE on the 300-frame loops: office/living/bedroom as simulated by default (scene seed 0: the tracking
   changes were chosen on these) and the held-back split, the same rooms with scene seed 1 (other layouts,
   colours, textures and depth noise; never run while tuning).

Writes the `bench_speed` section of bench/RESULTS.md.
"""
from __future__ import annotations

import argparse
import itertools
import json
import os
import pickle
import subprocess
import sys
import tempfile
import time
from pathlib import Path

from bench._results import emit_section
from bench._results import load_average as _load

ROOT = Path(__file__).resolve().parents[1]
PROBE = Path(__file__).resolve().parent / "_speed_probe.py"
TARGETS = {"tracking_ms": 20.0, "fast_rtf_160": 1.0, "accurate_s": 0.2, "fast_320_s": 0.1}


def _probe(code: Path, *args) -> dict:
    env = {**os.environ, "PYTHONPATH": str(code), "OMP_NUM_THREADS": "1", "MKL_NUM_THREADS": "1"}
    env.pop("GOSLAM_ALIGN", None)
    out = subprocess.run([sys.executable, str(PROBE), *map(str, args)], env=env, cwd=code, capture_output=True,
                         text=True, timeout=3600)
    if out.returncode != 0:
        raise RuntimeError(f"probe {args} in {code} failed:\n{out.stderr[-3000:]}")
    res = json.loads(out.stdout.strip().splitlines()[-1])
    res["load"] = _load()
    return res


def _frames(workdir: Path, room: str, seed: int, w: int, h: int, n: int) -> Path:
    from mapper.sim import intrinsics_for, make_scene, render_frames

    path = workdir / f"frames_{room}_s{seed}_{w}x{h}_{n}.pkl"
    if not path.exists():
        frames = list(itertools.islice(render_frames(make_scene(room, seed=seed), frames=300, width=w, height=h,
                                                     depth_noise=True), n))
        tmp = path.with_suffix(".tmp")
        tmp.write_bytes(pickle.dumps((intrinsics_for(width=w, height=h), frames)))
        os.replace(tmp, path)
    return path


def _log(workdir: Path, room: str, w: int, h: int, seed: int = 0) -> Path:
    from mapper.sim import simulate_log

    path = workdir / (f"{room}_300_{w}x{h}_noisy.mcap" if seed == 0 else f"{room}_s{seed}_300_{w}x{h}_noisy.mcap")
    if not path.exists():
        simulate_log(room, path, frames=300, width=w, height=h, seed=seed, depth_noise=True, progress=False)
    return path


def _pair(base: Path, new: Path, *args) -> dict:
    out = {}
    for name, code in (("baseline", base), ("new", new)):
        out[name] = _probe(code, *args)
        print(f"  {name:8s} {json.dumps({k: v for k, v in out[name].items() if k != 'steps_ms'})}", flush=True)
    return out


def _ratio(a, b) -> str:
    return f"{b / a:.2f}" if a and b is not None else "n/a"


def main(argv=None) -> int:
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--baseline", type=Path, required=True, help="a checkout of the code to compare against (built)")
    p.add_argument("--tracking-frames", type=int, default=60)
    p.add_argument("--build-frames", type=int, default=300,
                   help="frames of each whole build (300: the whole loop, so the first frame's seeding and the map's "
                        "write at the end weigh on the figure as little as a 300-frame log lets them)")
    p.add_argument("--ate-frames", type=int, default=300)
    p.add_argument("--quick", action="store_true", help="a smoke run: few frames, one room, nothing written")
    p.add_argument("--workdir", type=Path, default=Path(tempfile.gettempdir()) / "goslam-bench-speed")
    p.add_argument("--no-write", action="store_true")
    args = p.parse_args(argv)
    if args.quick:
        args.tracking_frames, args.build_frames, args.ate_frames, args.no_write = 8, 8, 20, True
    base, new = args.baseline.resolve(), ROOT
    args.workdir.mkdir(parents=True, exist_ok=True)
    t_start = time.perf_counter()
    def commit(code: Path) -> str:
        r = subprocess.run(["git", "-C", str(code), "rev-parse", "--short", "HEAD"], capture_output=True, text=True)
        return r.stdout.strip() or "?"

    cmd = " ".join(["python -m bench.bench_speed", *(sys.argv[1:] if argv is None else map(str, argv))])
    lines = [f"Command: `{cmd}`.", "",
             f"Machine: {os.cpu_count()} cores shared with other jobs; load average (1/5/15 min) at the start "
             f"{_load()}. Baseline: `{base}` at {commit(base)} (the code before this change); new: this checkout at "
             f"{commit(new)} (plus uncommitted edits, if any). Each figure measured in "
             "its own process, baseline and new alternating; `load` is the load average after that pair. "
             "300-frame loops with Kinect-like depth noise.", ""]

    # 1. tracking only
    track = {}
    for w, h in ((160, 120), (320, 240)):
        print(f"tracking {w}x{h}", flush=True)
        track[(w, h)] = _pair(base, new, "tracking", _frames(args.workdir, "office", 0, w, h, args.tracking_frames))
    lines += [f"### Tracking only (`fast`, mapping rounds off, frames 1..{args.tracking_frames - 1})", "",
              "| size | baseline ms/frame | new ms/frame | new / baseline | baseline CPU ms | new CPU ms | CPU ratio "
              f"| new <= {TARGETS['tracking_ms']:.0f} ms | load |", "|---|---|---|---|---|---|---|---|---|"]
    for (w, h), r in track.items():
        a, b = r["baseline"], r["new"]
        lines.append(f"| {w}x{h} | {a['tracking_ms']:.1f} | {b['tracking_ms']:.1f} | "
                     f"{_ratio(a['tracking_ms'], b['tracking_ms'])} | {a['tracking_cpu_ms']:.1f} | "
                     f"{b['tracking_cpu_ms']:.1f} | {_ratio(a['tracking_cpu_ms'], b['tracking_cpu_ms'])} | "
                     f"wall {'yes' if b['tracking_ms'] <= TARGETS['tracking_ms'] else 'no'}, CPU "
                     f"{'yes' if b['tracking_cpu_ms'] <= TARGETS['tracking_ms'] else 'no'} | {b['load']} |")
    lines.append("")
    for (w, h), r in track.items():
        lines += [f"Profile at {w}x{h} (wall ms/frame):", "", "| step | baseline | new |", "|---|---|---|"]
        for step in r["baseline"]["steps_ms"]:
            a, b = r["baseline"]["steps_ms"][step], r["new"]["steps_ms"].get(step, 0.0)
            lines.append(f"| {step} | {a:.1f} | {b:.1f} |")
        lines.append("")

    # 2. whole builds: office (the speed work was measured on it) and the held-back split, living with scene seed 1
    builds = {}
    build_rooms = (("office", 0),) if args.quick else (("office", 0), ("living", 1))
    for room, seed in build_rooms:
        for preset, (w, h) in (("fast", (160, 120)), ("fast", (320, 240)), ("accurate", (160, 120))):
            print(f"build {room} seed {seed} {preset} {w}x{h} {args.build_frames} frames", flush=True)
            log = _log(args.workdir, room, w, h, seed)
            builds[(room, seed, preset, w, h)] = _pair(base, new, "build", log,
                                                       args.workdir / f"map_{room}{seed}_{preset}_{w}", preset,
                                                       args.build_frames)
    lines += ["### Whole builds (`mapper build` code path, `--poses slam`, no segmentation)", "",
              "s/frame: wall clock of the whole call / frames (the first frame's seeding and the map's write "
              "included); CPU: process CPU time / frames (with concurrent "
              "mapping both threads count); RTF: log seconds / wall seconds (30 fps log); tracking and mapping: "
              "the stages' own seconds per frame (with concurrent mapping they overlap). office (scene seed 0) is "
              "the room the speed work was measured on; living with scene seed 1 is held back (never run while "
              "tuning).", "",
              "| split | room | preset | size | frames | code | s/frame | CPU s/frame | tracking | mapping | RTF | ATE cm "
              "| PSNR dB | load |", "|---|---|---|---|---|---|---|---|---|---|---|---|---|---|"]
    for (room, seed, preset, w, h), r in builds.items():
        for name in ("baseline", "new"):
            m = r[name]
            lines.append(f"| {'tuning' if seed == 0 else 'held-back'} | {room} ({seed}) | {preset} | {w}x{h} | "
                         f"{m['frames']} | {name} | {m['s_per_frame']:.3f} | "
                         f"{m['cpu_s_per_frame']:.3f} | {m['tracking_s_per_frame']:.3f} | "
                         f"{m['mapping_s_per_frame']:.3f} | {m['rtf']:.2f} | {m['ate_cm']:.3f} | "
                         f"{m['psnr_db']:.2f} | {m['load']} |")
    lines.append("")
    lines += ["| split | room | preset | size | s/frame new / baseline | CPU s/frame new / baseline | ATE new / baseline "
              "| target | met |", "|---|---|---|---|---|---|---|---|---|"]
    target = {("fast", 160, 120): ("RTF >= 1.0", lambda m: m["rtf"] >= TARGETS["fast_rtf_160"]),
              ("fast", 320, 240): ("<= 0.1 s/frame", lambda m: m["s_per_frame"] <= TARGETS["fast_320_s"]),
              ("accurate", 160, 120): ("<= 0.2 s/frame", lambda m: m["s_per_frame"] <= TARGETS["accurate_s"])}
    for (room, seed, *key), r in builds.items():
        a, b = r["baseline"], r["new"]
        label, ok = target[tuple(key)]
        lines.append(f"| {'tuning' if seed == 0 else 'held-back'} | {room} ({seed}) | {key[0]} | {key[1]}x{key[2]} | "
                     f"{_ratio(a['s_per_frame'], b['s_per_frame'])} | "
                     f"{_ratio(a['cpu_s_per_frame'], b['cpu_s_per_frame'])} | {_ratio(a['ate_cm'], b['ate_cm'])} | "
                     f"{label} | {'yes' if ok(b) else 'no'} |")
    lines.append("")

    # 3. tracking ATE, tuning rooms and the held-back split
    rooms = ("office",) if args.quick else ("office", "living", "bedroom")
    ate = {}
    for seed in (0, 1):
        for room in rooms:
            print(f"ATE {room} seed {seed}", flush=True)
            ate[(room, seed)] = _pair(base, new, "tracking", _frames(args.workdir, room, seed, 160, 120,
                                                                       args.ate_frames))
    lines += [f"### Tracking ATE, {args.ate_frames}-frame loops, 160x120, `fast` tracking (mapping rounds off: the "
              "alignment does not read the map)", "",
              "| split | room | scene seed | ATE cm baseline | ATE cm new | new / baseline | within 10 % | load |",
              "|---|---|---|---|---|---|---|---|"]
    for (room, seed), r in ate.items():
        a, b = r["baseline"]["ate_cm"], r["new"]["ate_cm"]
        split = "tuning" if seed == 0 else "held-back"
        lines.append(f"| {split} | {room} | {seed} | {a:.3f} | {b:.3f} | {b / a:.3f} | "
                     f"{'yes' if b <= 1.1 * a else 'NO'} | {r['new']['load']} |")
    lines += ["", f"Load average at the end: {_load()}; the run took {(time.perf_counter() - t_start) / 60:.1f} min."]
    emit_section("bench_speed", lines, write=not args.no_write)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
