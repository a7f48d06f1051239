"""Loop closure on long revisiting paths, and the per-frame cost as the log grows.

    python -m bench.bench_loop [--scenes office,living] [--frames 1000] [--path laps] [--cost-frames 3000]
                               [--preset fast] [--dir DIR] [--jobs 2] [--downscale 1] [--no-short] [--no-write]

Simulates `--path` logs (`mapper simulate --path laps --realistic kinect --motion-blur 0`: the realistic Kinect
sensor without motion blur, so tracking drifts)
and runs the SLAM over each twice, without and with `[loop] enabled`, side by side (`--jobs` runs at a time, one
thread each). office and bedroom are the scenes the loop settings were tuned on; the others are held back.
Reports ATE (cm, against the
log's ground truth), mean keyframe PSNR (dB) from the final map, loops closed / refused, and s/frame. `--cost-frames
N` adds one N-frame run (loop closure on, office) and reports tracking + mapping s/frame and RSS over the 50 frames
before frame 300, 1000 and N (one run, so the windows share the machine's load as far as it is steady).
Writes the `bench_loop` section of bench/RESULTS.md. `--cost-only --cost-frames N [--cost-loops on,off]` runs only
the N-frame office cost runs and writes the `bench_loop_long` section: wall and CPU s/frame and RSS at 300 / 1000 /
N frames, and the worst 50-frame CPU window (the refused-candidate spikes).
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

from bench._results import load_average, publish

WINDOW = 50
TUNING = ("office", "bedroom")   # the rooms loop closure was tuned on; every other room is held back
PROGRESS_EVERY = 50   # frames between progress lines (ATE so far, PSNR of 10 keyframes, CPU, RSS)


def _rss_mb() -> float:
    with open("/proc/self/statm") as f:
        return int(f.read().split()[1]) * os.sysconf("SC_PAGE_SIZE") / 2**20


# The realistic Kinect sensor (mapper simulate --realistic kinect: registered offset depth camera, Kinect v1 noise,
# exposure drift, depth-edge artefacts) without its motion blur, whose sub-frame renders made a 1000-frame log cost
# 20+ minutes on the shared machine.
SENSOR = ("--realistic", "kinect", "--motion-blur", "0")


def simulate(directory: Path, scene: str, frames: int, path: str) -> Path:
    log = directory / f"{scene}_{path}_{frames}_kinect.mcap"
    if not log.exists():
        r = subprocess.run([sys.executable, "-m", "mapper.cli", "simulate", "--scene", scene, "--frames", str(frames),
                            "--path", path, *SENSOR, "--out", str(log)], capture_output=True, text=True)
        if r.returncode:
            raise SystemExit(r.stderr)
    return log


def exposure_config(cfg, exposure: str):
    """The SLAM config with the per-keyframe exposure as `exposure` says: "preset" as it is, "off" lr_exposure 0,
    "on" the preset's lr_exposure (or the `fast` preset's where the preset has it off)."""
    from mapper.slam import load_config

    if exposure == "off":
        return cfg.replace(mapping={"lr_exposure": 0.0})
    if exposure == "on" and cfg.mapping.lr_exposure <= 0:
        return cfg.replace(mapping={"lr_exposure": load_config("fast").mapping.lr_exposure})
    return cfg


def run_slam(log: Path, *, frames: int, loop: bool, preset: str, marks: tuple[int, ...] = (), progress=None,
             downscale: int = 1, dump: Path | None = None, exposure: str = "preset") -> dict:
    """SLAM over the log's first `frames` frames; figures as a JSON-able dict. `dump`: an .npz of the estimated
    and true frame poses (F, 4, 4) and the keyframes' frame indices, for looking into a run afterwards.
    exposure: "preset", "on" or "off" (`exposure_config`)."""
    import numpy as np
    import torch

    from mapper.ingest import LogReader
    from mapper.slam import SplatSlam, ate_rmse_cm, load_config, psnr_db, resize_nearest, resize_rgb

    torch.set_num_threads(1)
    reader = LogReader(log)
    intr = reader.intrinsics if downscale == 1 else reader.intrinsics.scaled(1.0 / downscale)
    cfg = load_config(preset)
    cfg = exposure_config(cfg.replace(loop={"enabled": loop}), exposure)
    slam = SplatSlam(intr, cfg)
    gt, per_frame, wall, rss = [], [], [], {}
    t_start = time.perf_counter()
    for frame in reader.frames(max_frames=frames):
        c0, w0 = time.process_time(), time.perf_counter()
        rgb, depth = frame.rgb, frame.depth_m
        if downscale != 1:      # as `mapper build --downscale`
            rgb, depth = resize_rgb(rgb, intr.width, intr.height), resize_nearest(depth, intr.width, intr.height)
        st = slam.process(index=frame.index, stamp_ns=frame.stamp_ns, rgb=rgb, depth_m=depth,
                          world_from_camera=frame.world_from_camera)
        per_frame.append(time.process_time() - c0)     # CPU seconds: the shared machine's load varies
        wall.append(time.perf_counter() - w0)
        gt.append(frame.world_from_camera)
        if len(per_frame) in marks:
            rss[len(per_frame)] = _rss_mb()
        if progress is not None and len(per_frame) % PROGRESS_EVERY == 0:   # what a run cut short still tells
            step = max(1, len(slam.keyframes) // 10)
            psnr = [psnr_db(slam.render_keyframe(kf).color.cpu(), kf.rgb.astype(np.float32) / 255.0)
                    for kf in (slam.keyframes.get(k) for k in range(0, len(slam.keyframes), step))]
            progress.write(json.dumps({
                "frames": len(per_frame), "ate_cm": ate_rmse_cm(np.stack(slam.poses), np.stack(gt)),
                "psnr_db_sampled": float(np.mean(psnr)), "cpu_s_last": float(np.mean(per_frame[-PROGRESS_EVERY:])),
                "wall_s_last": float(np.mean(wall[-PROGRESS_EVERY:])),
                "rss_mb": _rss_mb(), "gaussians": len(slam.gaussians), "keyframes": len(slam.keyframes),
                "loops": 0 if slam.loop_closer is None else len(slam.loop_closer.loops),
                "refused": 0 if slam.loop_closer is None else slam.loop_closer.refused}) + "\n")
            progress.flush()
    finish_s = slam.finish_loops()     # as `mapper build` does at the end of the log
    seconds = time.perf_counter() - t_start
    n = len(per_frame)
    ate = ate_rmse_cm(np.stack(slam.poses), np.stack(gt))
    from mapper._build import keyframe_quality   # what `mapper build` stores per keyframe (degenerate views)

    quality = keyframe_quality(slam, list(range(len(slam.keyframes))))
    psnrs = [q.psnr_db for q in quality]
    worst = sorted(quality, key=lambda q: q.psnr_db)[:5]
    record = slam.loop_closer.record() if slam.loop_closer is not None else {"loops": [], "refused": 0}
    windows = {m: float(np.mean(per_frame[max(0, m - WINDOW):m])) for m in marks if m <= n}
    wall_windows = {m: float(np.mean(wall[max(0, m - WINDOW):m])) for m in marks if m <= n}
    # every 50-frame window's CPU s/frame: the spikes the marks alone miss
    all_windows = [float(np.mean(per_frame[i:i + WINDOW])) for i in range(0, n - WINDOW + 1, WINDOW)]
    out = {"log": str(log), "frames": n, "loop": loop, "ate_cm": ate, "psnr_db": float(np.mean(psnrs)),
           "psnr_raw_db": float(np.mean([q.psnr_raw_db for q in quality])), "lr_exposure": cfg.mapping.lr_exposure,
           "loops": len(record["loops"]), "refused": record["refused"], "pairs": [(lp["slot"], lp["match"]) for lp in record["loops"]],
           "s_per_frame": seconds / n, "cpu_s_per_frame": float(np.mean(per_frame)), "window_s": windows,
           "wall_window_s": wall_windows, "all_windows_s": all_windows,
           "verifications": record.get("verifications", 0), "global_attempts": record.get("global_attempts", 0),
           "rss_mb": rss, "gaussians": len(slam.gaussians), "keyframes": len(slam.keyframes), "finish_s": finish_s,
           "degenerate": [q.keyframe_id for q in quality if q.degenerate],
           "min_render_std": min(q.render_std for q in quality), "max_coverage": max(q.max_coverage for q in quality),
           "depth_l1_cm": float(np.mean([q.depth_l1_cm for q in quality])),
           "worst": [(q.keyframe_id, round(q.psnr_db, 2)) for q in worst],
           "kf_psnr_db": [round(q.psnr_db, 2) for q in quality]}
    if dump is not None:
        np.savez(dump, poses=np.stack(slam.poses), gt=np.stack(gt),
                 keyframe_frames=np.asarray(slam.keyframes.frame_indices), frame_indices=np.asarray(slam.frame_indices))
    slam.close()
    return out


def scoring_table(keyframe_counts=(60, 200, 600), repeats: int = 20) -> str:
    """CPU ms of one keyframe-overlap scoring call (the per-frame term that grew with the log) at K keyframes of a
    long office laps path: the bounded `overlap_scores` against `overlap_scores_reference` (every keyframe)."""
    import numpy as np

    from mapper.sim import Renderer, camera_trajectory, intrinsics_for, make_scene
    from mapper.slam._keyframes import KeyframeStore

    scene = make_scene("office", seed=0)
    intr = intrinsics_for(width=160, height=120)
    poses = camera_trajectory(scene, 5 * max(keyframe_counts), "laps")
    renderer = Renderer(scene)
    rows = ["| keyframes | bounded ms | reference ms | keyframes scored | keyframes seeing the view |", "|---:|---:|---:|---:|---:|"]
    for k in keyframe_counts:
        store = KeyframeStore()
        store.poses = [poses[5 * i] for i in range(k)]
        pose = poses[5 * k - 1]
        depth = renderer.cast(pose, intr).depth_m
        timed = {}
        for name, fn in (("bounded", store.overlap_scores), ("reference", store.overlap_scores_reference)):
            c0 = time.process_time()
            for _ in range(repeats):
                out = fn(depth, pose, intr, samples=1024)
            timed[name] = ((time.process_time() - c0) / repeats * 1000, out)
        rows.append(f"| {k} | {timed['bounded'][0]:.1f} | {timed['reference'][0]:.1f} | "
                    f"{int((timed['bounded'][1] > 0).sum())} | {int((timed['reference'][1] > 0).sum())} |")
    return "\n".join(rows)


def _room(scene: str) -> str:
    """The scene as the tables name it: held-back rooms say so."""
    return scene if scene in TUNING else f"{scene} (held back)"


def _machine(load: str) -> str:
    return (f"Machine: {platform.machine()}, {os.cpu_count()} CPUs shared with other jobs (load average {load} at "
            f"the end), Python {platform.python_version()}")


def _downscale_flag(args) -> str:
    return f" --downscale {args.downscale}" if args.downscale != 1 else ""


def _slam_size(args) -> str:
    """The SLAM frames' size: the logs' 160x120 over --downscale."""
    return f"{160 // args.downscale}x{120 // args.downscale}"


def _marks(results: dict) -> list[int]:
    return sorted({int(k) for m in results.values() for k in m["window_s"]})


def _child(args) -> int:
    marks = tuple(int(m) for m in args.marks.split(",") if m)
    tag = f"{args.loop}.{args.frames}" + ("" if args.exposure == "preset" else f".exposure-{args.exposure}")
    with open(f"{args.log}.{tag}.progress", "w") as progress:
        print(json.dumps(run_slam(Path(args.log), frames=args.frames, loop=args.loop == "on", preset=args.preset,
                                  marks=marks, progress=progress, downscale=args.downscale,
                                  dump=Path(f"{args.log}.{tag}.npz"), exposure=args.exposure)))
    return 0


def exposure_report(results: dict, args, scenes: list[str]) -> str:
    """The bench_loop_exposure section: the long logs with the per-keyframe exposure off and on, side by side."""
    load = load_average()
    lines = [f"## Per-keyframe exposure on long realistic logs (`python -m bench.bench_loop --scenes {args.scenes} "
             f"--frames {args.frames} --path {args.path} --loops {args.loops} --exposure {args.exposure} --no-short"
             f"{_downscale_flag(args)} --jobs {args.jobs}`)", "",
             f"{_machine(load)}; `mapper simulate --path {args.path} "
             f"{' '.join(SENSOR)}` (auto exposure / white balance drift), {args.frames} frames at 160x120, SLAM at "
             f"{_slam_size(args)}, preset `{args.preset}`, SLAM only, {args.jobs} runs at "
             f"a time, one thread each. exposure: `[mapping] lr_exposure` 0 (off) or the preset's (on). PSNR: mean "
             "keyframe PSNR of the final map as `mapper build` stores it (under each keyframe's exposure when on); "
             "raw: the render as it is (the same figure when off). "
             f"{' and '.join(TUNING)}: tuning rooms; the others held back, run once after the code was fixed.", "",
             "| scene | loop closure | exposure | ATE cm | PSNR dB | PSNR raw dB | depth L1 cm | worst KF PSNR dB | "
             "degenerate / KF | CPU s/frame | Gaussians |",
             "|---|---|---|---:|---:|---:|---:|---:|---:|---:|---:|"]
    for scene in scenes:
        for key in sorted(k for k in results if k[0] == scene):
            m = results[key]
            lines.append(f"| {_room(scene)} | {key[1]} | {key[2]} | "
                         f"{m['ate_cm']:.2f} | {m['psnr_db']:.2f} | {m['psnr_raw_db']:.2f} | {m['depth_l1_cm']:.2f} | "
                         f"{m['worst'][0][1]:.1f} | {len(m['degenerate'])} / {m['keyframes']} | "
                         f"{m['cpu_s_per_frame']:.3f} | {m['gaussians']} |")
    return "\n".join(lines)


def prefix_report(results: dict, args, scenes: list[str]) -> str:
    """The bench_loop_prefix section: each long log against its own first `--prefix-frames` frames, same settings,
    so the difference is what the log's length costs the map (not another room, sensor or resolution)."""
    load = load_average()
    n = args.prefix_frames
    lines = [f"## Long logs against their own first {n} frames (`python -m bench.bench_loop --scenes {args.scenes} "
             f"--frames {args.frames} --path {args.path} --loops {args.loops} --exposure {args.exposure} --no-short "
             f"--prefix-frames {n}{_downscale_flag(args)} "
             f"--jobs {args.jobs}`)", "",
             f"{_machine(load)}; `mapper simulate --path {args.path} "
             f"{' '.join(SENSOR)}`, {args.frames} frames at 160x120, SLAM at {_slam_size(args)}, preset `{args.preset}`, SLAM only, {args.jobs} runs at a time, one thread "
             f"each. Each room's map from the first {n} frames of its log and from all {args.frames}, the same "
             "settings: PSNR is the mean keyframe PSNR of the final map as `mapper build` stores it (under each "
             "keyframe's exposure when it is on). "
             f"{' and '.join(TUNING)}: tuning rooms; the others held back.", "",
             f"| scene | loop closure | exposure | PSNR dB @{n} | PSNR dB @{args.frames} | long - short dB | "
             f"ATE cm @{n} | ATE cm @{args.frames} | depth L1 cm @{n} | depth L1 cm @{args.frames} | "
             f"degenerate / KF @{args.frames} |", "|---|---|---|---:|---:|---:|---:|---:|---:|---:|---:|"]
    for scene in scenes:
        for key in sorted(k for k in results if k[0] == scene):
            long, short = results[key], results.get((f"{scene}@{n}", *key[1:]))
            if short is None:
                continue
            lines.append(f"| {_room(scene)} | {key[1]} | {key[2]} | "
                         f"{short['psnr_db']:.2f} | {long['psnr_db']:.2f} | {long['psnr_db'] - short['psnr_db']:+.2f} "
                         f"| {short['ate_cm']:.2f} | {long['ate_cm']:.2f} | {short['depth_l1_cm']:.2f} | "
                         f"{long['depth_l1_cm']:.2f} | {len(long['degenerate'])} / {long['keyframes']} |")
    return "\n".join(lines)


def report(results: dict, args, scenes: list[str]) -> str:
    load = load_average()
    lines = [f"## Loop closure on long revisiting paths (`python -m bench.bench_loop --scenes {args.scenes} --frames "
             f"{args.frames} --path {args.path}{f' --cost-frames {args.cost_frames}' if args.cost_frames else ''}"
             f"{_downscale_flag(args)} --jobs {args.jobs}`)",
             "",
             f"{_machine(load)}; `mapper simulate --path {args.path} "
             f"{' '.join(SENSOR)}`, {args.frames} frames simulated at 160x120, SLAM at "
             f"{_slam_size(args)}, preset `{args.preset}`, SLAM only (no segmentation), "
             f"{args.jobs} runs at a time, one thread each. {' and '.join(TUNING)} tuned the `[loop]` settings; "
             "the other rooms are held back. Per keyframe (the final map rendered from every keyframe, as `mapper "
             "build` stores it): degenerate views (mapper.slam.DEGENERATE_*), the lowest render std (0-255), the "
             "largest one-Gaussian coverage, the worst keyframe PSNR. finish s: the end-of-log joint pose-graph "
             "solve (`SplatSlam.finish_loops`).",
             "", "| scene | loop closure | ATE cm | PSNR dB | depth L1 cm | loops closed | refused | degenerate / KF | "
             "min render std | max 1-Gaussian coverage | worst KF PSNR dB | wall s/frame | finish s | Gaussians |",
             "|---|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|"]
    for scene in scenes:
        for loop in ("off", "on"):
            m = results[(scene, loop)]
            lines.append(f"| {_room(scene)} | {loop} | {m['ate_cm']:.2f} | "
                         f"{m['psnr_db']:.2f} | {m['depth_l1_cm']:.2f} | {m['loops']} | {m['refused']} | "
                         f"{len(m['degenerate'])} / {m['keyframes']} | {m['min_render_std']:.1f} | "
                         f"{100 * m['max_coverage']:.1f}% | {m['worst'][0][1]:.1f} | {m['s_per_frame']:.2f} | "
                         f"{m['finish_s']:.1f} | {m['gaussians']} |")
    if ("short", "on") in results:
        off, on = results[("short", "off")], results[("short", "on")]
        lines += ["", "The short loop (`mapper simulate --scene office --frames 300`, clean depth; bench_build_fast "
                  "has ATE 0.32 cm, PSNR 27.81 dB on it at 160x120 with the whole build), at the SLAM size above, "
                  "loop closure off / on: ATE "
                  f"{off['ate_cm']:.2f} / {on['ate_cm']:.2f} cm, PSNR {off['psnr_db']:.2f} / {on['psnr_db']:.2f} dB, "
                  f"{on['loops']} loops closed, {on['refused']} refused."]
    lines.append("")
    for scene in scenes:
        off, on = results[(scene, "off")], results[(scene, "on")]
        lines.append(f"{scene}: ATE with / without loop closure {on['ate_cm'] / off['ate_cm']:.2f} (target <= 0.5).")
    lines += ["", f"Per-frame cost: CPU seconds of `SplatSlam.process` per frame (one thread: the shared machine's "
              f"load changes wall time, not CPU time) over the {WINDOW} frames before each mark, and the process RSS "
              "there, within one run each.", "",
              "| run | frames | " + " | ".join(f"s/frame @{m}" for m in _marks(results)) + " | " +
              " | ".join(f"RSS MB @{m}" for m in _marks(results)) + " | ratio last / 300 |",
              "|---|---:|" + "---:|" * (2 * len(_marks(results)) + 1)]
    for (label, loop), m in results.items():
        if not m["window_s"]:
            continue
        ws = {int(k): v for k, v in m["window_s"].items()}
        rss = {int(k): v for k, v in m["rss_mb"].items()}
        lines.append(f"| {label} loop {loop} | {m['frames']} | " + " | ".join(f"{ws.get(k, float('nan')):.3f}"
                     for k in _marks(results)) + " | " + " | ".join(f"{rss.get(k, float('nan')):.0f}"
                     for k in _marks(results)) + f" | {ws[max(ws)] / ws[300]:.2f} |")
    lines += ["", "Target: per-frame cost at 3000 frames within 1.5x of at 300."]
    return "\n".join(lines)


def long_report(results: dict, args) -> str:
    """The bench_loop_long section: per-frame cost and RSS at 300 / 1000 / N frames of one run each."""
    load = load_average()
    marks = _marks(results)
    lines = [f"## Per-frame cost as the log grows (`python -m bench.bench_loop --cost-only --cost-frames "
             f"{args.cost_frames} --cost-loops {args.cost_loops}"
             f"{_downscale_flag(args)} --jobs {args.jobs}`)",
             "",
             f"{_machine(load)}; `mapper simulate --scene office "
             f"--path {args.path} --frames {args.cost_frames} {' '.join(SENSOR)}` at 160x120, SLAM at "
             f"{_slam_size(args)}, preset `{args.preset}`, SLAM only, {args.jobs} runs "
             f"at a time, one thread each. Each figure is the mean over the {WINDOW} frames before the mark, within "
             "one run: CPU = process CPU seconds of `SplatSlam.process` (what the load does not change), wall = its "
             "wall seconds (what the load does change); RSS of the process at the mark.", "",
             "| loop closure | " + " | ".join(f"CPU s/frame @{m}" for m in marks) + " | " +
             " | ".join(f"wall s/frame @{m}" for m in marks) + " | " + " | ".join(f"RSS MB @{m}" for m in marks) +
             f" | CPU @{marks[-1]} / @300 | wall @{marks[-1]} / @300 | worst {WINDOW}-frame CPU window (frames) |",
             "|---|" + "---:|" * (3 * len(marks) + 3)]
    for (_, loop), m in results.items():
        ws = {int(k): v for k, v in m["window_s"].items()}
        ww = {int(k): v for k, v in m["wall_window_s"].items()}
        rss = {int(k): v for k, v in m["rss_mb"].items()}
        worst = int(max(range(len(m["all_windows_s"])), key=m["all_windows_s"].__getitem__))
        lines.append(f"| {loop} | " + " | ".join(f"{ws[k]:.3f}" for k in marks) + " | " +
                     " | ".join(f"{ww[k]:.3f}" for k in marks) + " | " + " | ".join(f"{rss[k]:.0f}" for k in marks) +
                     f" | {ws[marks[-1]] / ws[300]:.2f} | {ww[marks[-1]] / ww[300]:.2f} | "
                     f"{m['all_windows_s'][worst]:.3f} ({worst * WINDOW}-{(worst + 1) * WINDOW}) |")
    # Single 50-frame windows swing with what the frames hold (a loop closing, a refused candidate); six windows
    # either side are the figure to read.
    span = 6 * WINDOW
    lines += ["", f"Over {span} frames (the mean of six {WINDOW}-frame CPU windows): frames 200-500 against the last "
              f"{span} frames of the run.", "",
              f"| loop closure | CPU s/frame, frames 200-500 | CPU s/frame, last {span} frames | last / 200-500 |",
              "|---|---:|---:|---:|"]
    for (_, loop), m in results.items():
        w = m["all_windows_s"]
        early, late = sum(w[4:10]) / len(w[4:10]), sum(w[-6:]) / len(w[-6:])
        lines.append(f"| {loop} | {early:.3f} | {late:.3f} | {late / early:.2f} |")
    lines += ["", "| loop closure | ATE cm | PSNR dB | loops closed | refused | candidates verified | FPFH retries | "
              "keyframes | Gaussians |", "|---|---:|---:|---:|---:|---:|---:|---:|---:|"]
    for (_, loop), m in results.items():
        lines.append(f"| {loop} | {m['ate_cm']:.2f} | {m['psnr_db']:.2f} | {m['loops']} | {m['refused']} | "
                     f"{m['verifications']} | {m['global_attempts']} | {m['keyframes']} | {m['gaussians']} |")
    lines += ["", f"Target: per-frame cost at {marks[-1]} frames within 1.5x of at 300."]
    return "\n".join(lines)


def run_children(runs, command, *, jobs: int, env: dict):
    """Run `command(run)` for each of `runs`, at most `jobs` at a time; yield (run, the JSON of the child's last
    stdout line) as each finishes. A child that fails stops the bench with its stderr's tail. stderr goes to a
    file, not a pipe, so a chatty child cannot fill the pipe and stall while nothing reads it."""
    import tempfile

    pending, active = list(runs), []
    while pending or active:
        while pending and len(active) < jobs:
            run = pending.pop(0)
            err = tempfile.TemporaryFile(mode="w+")
            active.append((run, err, subprocess.Popen(command(run), env=env, stdout=subprocess.PIPE, stderr=err,
                                                      text=True)))
        time.sleep(2)
        for item in list(active):
            run, err, p = item
            if p.poll() is None:
                continue
            active.remove(item)
            out, _ = p.communicate()
            err.seek(0)
            tail = err.read()[-3000:]
            err.close()
            if p.returncode:
                raise SystemExit(f"bench_loop child {run} failed:\n{tail}")
            yield run, json.loads(out.strip().splitlines()[-1])


PSNR_RUNS = (("truth", 300, "off"), ("truth", 1000, "off"), ("slam", 1000, "on"))   # (poses, frames, loop closure)


def psnr_diagnosis(args) -> str:
    """The bench_loop_psnr section: why long runs map below the short loops. bench/_long_psnr_probe.py over the
    office laps log (the tuning room): the log's true poses at 300 and 1000 frames, and this SLAM with loop closure
    at 1000; keyframe PSNR of the final map raw and after a per-keyframe affine colour fit, by 100-frame stretch."""
    log = simulate(args.dir, "office", 1000, args.path)
    env = dict(os.environ, OMP_NUM_THREADS="1", MKL_NUM_THREADS="1", OMP_WAIT_POLICY="PASSIVE")
    probe = Path(__file__).with_name("_long_psnr_probe.py")
    out = {}
    command = lambda run: [sys.executable, str(probe), str(log), str(run[1]), str(args.downscale), run[0], run[2],
                           "-", args.exposure]
    for run, res in run_children(PSNR_RUNS, command, jobs=args.jobs, env=env):
        out[run] = res
        print(run, out[run], flush=True)
    stretches = sorted({k for m in out.values() for k in m["by_100_frames_raw_fitted"]},
                       key=lambda k: int(k.split("-")[0]))
    lines = [f"## Long-run PSNR: where it goes (`python -m bench.bench_loop --psnr-diagnosis --exposure {args.exposure} --downscale "
             f"{args.downscale} --jobs {args.jobs}`)", "",
             f"Load average {load_average()} at the end. office (tuning) laps log (`mapper simulate --path laps "
             f"{' '.join(SENSOR)}`), SLAM at {_slam_size(args)}, preset `fast`, "
             "SLAM only. "
             "Poses `truth`: the map is built on the log's true poses (no pose error at all); `slam`: this SLAM's "
             "own, loop closure on. PSNR: every keyframe against the final map, raw / after a per-keyframe "
             "per-channel affine colour fit of the render (what one exposure and white balance per keyframe "
             "explains) / under the map's own per-keyframe exposure (`[mapping] lr_exposure` "
             f"{next(iter(out.values()))['lr_exposure']}; = raw when 0).", "",
             "| poses | frames | loop closure | ATE cm | PSNR dB raw | PSNR dB fitted | PSNR dB exposure | Gaussians | " +
             " | ".join(f"frames {k} raw / fitted / exposure" for k in stretches) + " |",
             "|---|---:|---|---:|---:|---:|---:|---:|" + "---|" * len(stretches)]
    for (poses, frames, loop), m in out.items():
        by = m["by_100_frames_raw_fitted"]
        lines.append(f"| {poses} | {frames} | {loop} | {m['ate_cm']:.2f} | {m['psnr_db']:.2f} | "
                     f"{m['psnr_fitted_db']:.2f} | {m['psnr_model_db']:.2f} | {m['gaussians']} | " +
                     " | ".join(f"{by[k][0]:.1f} / {by[k][1]:.1f} / {by[k][2]:.1f}" if k in by else ""
                                for k in stretches) + " |")
    t300, t1000, s1000 = (out[r] for r in PSNR_RUNS)
    lines += ["", f"True poses, 300 -> 1000 frames: raw {t300['psnr_db']:.2f} -> {t1000['psnr_db']:.2f} dB, fitted "
              f"{t300['psnr_fitted_db']:.2f} -> {t1000['psnr_fitted_db']:.2f} dB, under the map's exposure "
              f"{t300['psnr_model_db']:.2f} -> {t1000['psnr_model_db']:.2f} dB; this SLAM at 1000 frames: raw "
              f"{s1000['psnr_db']:.2f}, fitted {s1000['psnr_fitted_db']:.2f}, under the map's exposure "
              f"{s1000['psnr_model_db']:.2f} dB (pose error: "
              f"{t1000['psnr_db'] - s1000['psnr_db']:.2f} dB raw)."]
    return "\n".join(lines)


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--scenes", default="office,living")
    ap.add_argument("--frames", type=int, default=1000)
    ap.add_argument("--path", default="laps", choices=["laps", "figure8", "outback"])
    ap.add_argument("--cost-frames", type=int, default=0, help="0: no per-frame cost run")
    ap.add_argument("--preset", default="fast", choices=["fast", "accurate"])
    ap.add_argument("--dir", type=Path, default=Path("/tmp/goslam-bench-loop"))
    ap.add_argument("--jobs", type=int, default=2)
    ap.add_argument("--downscale", type=int, default=1, help="SLAM at 1/F of the logs' 160x120 (mapper build "
                    "--downscale F): 2 when the shared machine is too loaded for 1000-frame runs at full size")
    ap.add_argument("--no-short", dest="short", action="store_false",
                    help="skip the 300-frame office loop (clean) with and without loop closure")
    ap.add_argument("--scoring-only", action="store_true",
                    help="only the keyframe-overlap scoring cost at 60 / 200 / 600 keyframes (section bench_loop_scoring)")
    ap.add_argument("--cost-only", action="store_true",
                    help="only the --cost-frames office runs (section bench_loop_long)")
    ap.add_argument("--cost-loops", default="on", help="loop closure settings of the cost runs: on, off or on,off")
    ap.add_argument("--psnr-diagnosis", action="store_true",
                    help="only the long-run PSNR diagnosis (true vs SLAM poses, raw vs exposure-fitted; section "
                    "bench_loop_psnr)")
    ap.add_argument("--loops", default="off,on", help="loop closure settings of the long runs: off, on or off,on")
    ap.add_argument("--exposure", default="preset",
                    help="per-keyframe exposure ([mapping] lr_exposure): preset, on, off, or off,on side by side "
                    "(then the section is bench_loop_exposure); --psnr-diagnosis takes one setting")
    ap.add_argument("--prefix-frames", type=int, default=0,
                    help="also run the first N frames of each scene's log with the same settings and compare the "
                    "two maps' PSNR (same room, sensor and size: what the long log itself costs; section "
                    "bench_loop_prefix)")
    ap.add_argument("--no-write", action="store_true")
    ap.add_argument("--child-log", dest="log", help=argparse.SUPPRESS)
    ap.add_argument("--child-loop", dest="loop", help=argparse.SUPPRESS)
    ap.add_argument("--child-marks", dest="marks", default="", help=argparse.SUPPRESS)
    args = ap.parse_args(argv)
    if args.log:
        return _child(args)
    if args.scoring_only:
        load = load_average()
        text = ("## Keyframe overlap scoring cost as the log grows (`python -m bench.bench_loop --scoring-only`)\n\n"
                f"CPU time per call (1024 depth samples, 160x120, office laps path, a keyframe every 5 frames: 60 / "
                f"200 / 600 keyframes = 300 / 1000 / 3000 frames), load average {' '.join(load)}. Scored twice per "
                "re-alignment and every 4th frame for the mapping window (fast). The bounded scoring "
                "projects into at most `[keyframes] max_scored` = 60 keyframes (those whose view cone can hold the "
                "sample, best by a 64-point coarse score); the reference into all.\n\n" + scoring_table())
        publish("bench_loop_scoring", text, write=not args.no_write)
        return 0
    args.dir.mkdir(parents=True, exist_ok=True)
    if args.psnr_diagnosis:
        text = psnr_diagnosis(args)
        publish("bench_loop_psnr", text, write=not args.no_write)
        return 0
    scenes = args.scenes.split(",")
    side_by_side = "," in args.exposure
    if (side_by_side or args.prefix_frames) and (args.short or args.cost_frames):
        raise SystemExit("--exposure off,on and --prefix-frames compare the long runs only: give --no-short and no "
                         "--cost-frames")
    runs = []   # (label, log, frames, loop, marks, exposure)
    for scene in ([] if args.cost_only else scenes):
        log = simulate(args.dir, scene, args.frames, args.path)
        marks = ",".join(str(m) for m in (300, args.frames))
        runs += [(scene, log, args.frames, loop, marks, exposure) for loop in args.loops.split(",")
                 for exposure in args.exposure.split(",")]
        if args.prefix_frames:
            runs += [(f"{scene}@{args.prefix_frames}", log, args.prefix_frames, loop, "", exposure)
                     for loop in args.loops.split(",") for exposure in args.exposure.split(",")]
    if args.short and not args.cost_only:   # bench_build's 300-frame office loop (clean depth): may loop closure be on by default?
        log = args.dir / "office_loop_300.mcap"
        if not log.exists():
            r = subprocess.run([sys.executable, "-m", "mapper.cli", "simulate", "--scene", "office", "--frames", "300",
                                "--out", str(log)], capture_output=True, text=True)
            if r.returncode:
                raise SystemExit(r.stderr)
        runs += [("short", log, 300, "off", "", args.exposure), ("short", log, 300, "on", "", args.exposure)]
    if args.cost_frames:
        log = simulate(args.dir, "office", args.cost_frames, args.path)
        marks = ",".join(str(m) for m in (300, 1000, args.cost_frames) if m <= args.cost_frames)
        runs[:0] = [("cost", log, args.cost_frames, loop, marks, args.exposure) for loop in args.cost_loops.split(",")]
    elif args.cost_only:
        raise SystemExit("--cost-only needs --cost-frames N")
    env = dict(os.environ, OMP_NUM_THREADS="1", MKL_NUM_THREADS="1")
    results: dict[tuple[str, str], dict] = {}
    command = lambda r: [sys.executable, "-m", "bench.bench_loop", "--child-log", str(r[1]), "--frames", str(r[2]),
                         "--child-loop", r[3], "--child-marks", r[4], "--preset", args.preset, "--downscale",
                         str(args.downscale), "--exposure", r[5]]
    for r, res in run_children(runs, command, jobs=args.jobs, env=env):
        key = (r[0], r[3]) if not (side_by_side or args.prefix_frames) else (r[0], r[3], r[5])
        results[key] = res
        print(*key, results[key], flush=True)
    if args.prefix_frames:
        text, section = prefix_report(results, args, scenes), "bench_loop_prefix"
    elif side_by_side:
        text, section = exposure_report(results, args, scenes), "bench_loop_exposure"
    else:
        text = long_report(results, args) if args.cost_only else report(results, args, scenes)
        section = "bench_loop_long" if args.cost_only else "bench_loop"
    publish(section, text, write=not args.no_write)
    return 0


if __name__ == "__main__":
    sys.exit(main())
