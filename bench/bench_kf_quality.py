"""Per-keyframe map quality and degenerate views (issue 17), before and after the mapping rules.

    python -m bench.bench_kf_quality [--jobs 2] [--dir DIR] [--reuse] [--ablation] [--no-write]

Scenes: office (the rules were tuned on it) and bedroom (held back: built only to report). Settings:
- `loop300`: the default `mapper simulate` 300-frame loop (clean depth), today's short-loop figures;
- `hard`: 600 frames (`mapper.testing.sensor_log`): Kinect depth noise and edge holes, flying pixels at 70% of the
  depth jumps' far-side pixels, two near-camera passes per loop (the camera moves in until what it looks at is
  about 5 cm away, 4-5 cm per frame at the fastest) and an auto-exposure gain drift of +-15%.
Variants: `before` = the `fast` preset with the three rules off (`[densify] edge_mask_rel = 0`, `[prune] carve_rel
= 0`, `max_view_fraction = 0`, what every map did before), `after` = the `fast` preset as it ships. `mapper build
--preset fast --poses slam --segmenter none` (segmentation does not touch the Gaussians). Per build: ATE, the mean
keyframe PSNR / depth L1, the 5 worst keyframes by PSNR, the degenerate count (mapper.slam.DEGENERATE_*), the
largest one-Gaussian coverage of any keyframe, Gaussians, s/frame. Writes the `bench_kf_quality` section.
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

from bench._results import load_average
from mapper.slam import DEGENERATE_COVERAGE

SCENES, HELD_BACK = ("office",), ("bedroom",)
SETTINGS = ("loop300", "hard")
RULES_OFF = "[densify]\nedge_mask_rel = 0.0\n[prune]\ncarve_rel = 0.0\nmax_view_fraction = 0.0\n"
# --ablation (office, hard): one rule at a time, the others off (the footprint rule alone is the `after` row minus
# these: it never fired on these maps, see max 1-Gaussian coverage)
ABLATION = {"mask-only": "[prune]\ncarve_rel = 0.0\nmax_view_fraction = 0.0\n",
            "carve-only": "[densify]\nedge_mask_rel = 0.0\n[prune]\nmax_view_fraction = 0.0\n"}
HARD = dict(frames=600, depth_noise=True, flying=0.7, swoops=2, gain=0.15)


def _log(directory: Path, scene: str, setting: str, reuse: bool) -> Path:
    log = directory / f"{scene}_{setting}.mcap"
    if reuse and log.exists():
        return log
    if setting == "loop300":
        r = subprocess.run([sys.executable, "-m", "mapper.cli", "simulate", "--scene", scene, "--frames", "300",
                            "--out", str(log)], capture_output=True, text=True)
        if r.returncode:
            raise SystemExit(r.stderr)
    else:
        from mapper.testing.sensor_log import write_sensor_log

        write_sensor_log(scene, log, **HARD)
    return log


def floaters(m) -> int:
    """Gaussians (opacity > 0.5) that the stored depth of at least two keyframes sees through (free-space
    violations, `mapper.slam._mapping.seen_through` at 10%): what flying pixels and mis-posed seeds leave."""
    import numpy as np
    import torch

    from mapper.slam._gaussians import GaussianMap
    from mapper.slam._mapping import seen_through
    from mapstore import invert_pose

    s = m.splats
    g = GaussianMap()
    g.add(torch.tensor(np.asarray(s.means)), torch.tensor(np.asarray(s.colors)), torch.tensor(np.asarray(s.log_scales)),
          torch.logit(torch.tensor(np.asarray(s.opacities)).clamp(1e-6, 1 - 1e-6)))
    hits = torch.zeros(len(g), dtype=torch.int32)
    for kf in m.keyframes:
        cam = torch.tensor(invert_pose(kf.world_from_camera), dtype=torch.float32)
        hits += seen_through(g, torch.tensor(m.keyframe_depth(kf.id)), cam, m.intrinsics, 0.1).int()
    return int(((hits >= 2) & (torch.sigmoid(g.opacity_logits) > 0.5)).sum())


def flying_pixel_mask_figures(scene: str, *, frames: int = 300, every: int = 15) -> dict:
    """The flying-pixel mask (`[densify] edge_mask_rel` of the fast preset) against the injector's ground truth
    on every `every`-th frame of the loop at 160x120: the share of injected mixed pixels it flags (all of them, and
    those more than 12% of their depth from both surfaces: the ones that would seed a floater), and the share of
    the other valid pixels it flags, on Kinect-noisy and on clean depth."""
    import numpy as np
    import torch

    from mapper.sim import Renderer, camera_trajectory, intrinsics_for, kinect_noise, make_scene
    from mapper.slam import preset_config
    from mapper.slam._gaussians import depth_edge_mask
    from mapper.testing.sensor_log import depth_edges, flying_pixels

    rel = preset_config("fast").densify.edge_mask_rel
    sc = make_scene(scene, seed=0)
    ren, intr = Renderer(sc), intrinsics_for(width=160, height=120)
    poses = camera_trajectory(sc, frames)
    n = {k: 0 for k in ("inj", "inj_hit", "far", "far_hit", "real", "real_hit", "clean", "clean_hit")}
    for k in range(0, frames, every):
        hits = ren.cast(poses[k], intr)
        view = hits.points - poses[k][:3, 3]
        view /= np.maximum(np.linalg.norm(view, axis=-1, keepdims=True), 1e-12)
        rng = np.random.default_rng([0, k, 17])
        noisy = kinect_noise(hits.depth_m, -np.sum(view * hits.normals, axis=-1), rng)
        fly = flying_pixels(noisy, rng, fraction=HARD["flying"])
        truth = fly != noisy
        _, near = depth_edges(noisy)
        far = truth & (np.abs(fly - near) > 0.12 * fly) & (np.abs(fly - noisy) > 0.12 * fly)
        m = depth_edge_mask(torch.tensor(fly), rel).numpy()
        c = depth_edge_mask(torch.tensor(hits.depth_m), rel).numpy()
        for key, sel, mask in (("inj", truth, m), ("far", far, m), ("real", ~truth & (fly > 0), m),
                               ("clean", hits.depth_m > 0, c)):
            n[key] += int(sel.sum())
            n[key + "_hit"] += int((sel & mask).sum())
    return {k: n[k + "_hit"] / max(n[k], 1) for k in ("inj", "far", "real", "clean")} | {"injected": n["inj"]}


def _row(map_dir: Path, seconds: float) -> dict:
    from mapstore import keyframe_quality_summary, open_map

    m = open_map(map_dir)
    try:
        met, rows = m.metrics, m.keyframe_quality
        q = keyframe_quality_summary(rows)
        return {"ate_cm": met["ate_rmse_cm"], "psnr_db": met["psnr_db"], "depth_l1_cm": met["depth_l1_cm"],
                "worst": [(r["keyframe"], r["psnr_db"]) for r in q["worst"]], "degenerate": len(q["degenerate"]),
                "max_coverage": max(r.max_coverage for r in rows), "min_std": min(r.render_std for r in rows),
                "gaussians": met["gaussians"], "s_per_frame": met["seconds_per_frame"], "wall_s": seconds,
                "keyframes": len(rows), "floaters": floaters(m)}
    finally:
        m.close()


def _flags(args) -> str:
    """The command line's non-default choices of what was built, for the section heading."""
    out = ""
    if args.scenes != ",".join(SCENES + HELD_BACK):
        out += f" --scenes {args.scenes}"
    if args.settings != ",".join(SETTINGS):
        out += f" --settings {args.settings}"
    return out + (" --ablation" if args.ablation else "")


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--dir", type=Path, default=Path("/tmp/goslam-bench-kfq"))
    ap.add_argument("--jobs", type=int, default=2, help="builds at a time (each single-threaded)")
    ap.add_argument("--scenes", default=",".join(SCENES + HELD_BACK))
    ap.add_argument("--settings", default=",".join(SETTINGS))
    ap.add_argument("--reuse", action="store_true", help="keep logs and maps already in DIR")
    ap.add_argument("--ablation", action="store_true", help="also office/hard with each rule alone")
    ap.add_argument("--no-write", action="store_true")
    args = ap.parse_args(argv)
    args.dir.mkdir(parents=True, exist_ok=True)
    configs = {"before": args.dir / "rules_off.toml", "after": None}
    configs["before"].write_text(RULES_OFF)
    for name, text in ABLATION.items():
        configs[name] = args.dir / f"{name}.toml"
        configs[name].write_text(text)
    scenes, settings = args.scenes.split(","), args.settings.split(",")
    jobs = []
    for scene in scenes:
        for setting in settings:
            log = _log(args.dir, scene, setting, args.reuse)
            extra = tuple(ABLATION) if args.ablation and scene in SCENES and setting == "hard" else ()
            for variant in ("before", "after", *extra):
                jobs.append((scene, setting, variant, log, args.dir / f"{scene}_{setting}_{variant}.map"))
    env = dict(os.environ, OMP_NUM_THREADS="1", MKL_NUM_THREADS="1")
    results: dict = {}
    todo = [j for j in jobs if not (args.reuse and j[4].exists())]
    for i in range(0, len(todo), args.jobs):
        t0 = time.perf_counter()
        procs = []
        for scene, setting, variant, log, out in todo[i:i + args.jobs]:
            cmd = [sys.executable, "-m", "mapper.cli", "build", str(log), "--out", str(out), "--preset", "fast",
                   "--poses", "slam", "--segmenter", "none", "--json"]
            if configs[variant] is not None:
                cmd += ["--config", str(configs[variant])]
            procs.append(((scene, setting, variant), subprocess.Popen(cmd, env=env, stdout=subprocess.DEVNULL,
                                                                      stderr=subprocess.PIPE, text=True)))
        for key, p in procs:
            _, err = p.communicate()
            if p.returncode:
                print(err, file=sys.stderr)
                return 1
            results[key] = time.perf_counter() - t0
    rows = {(s, st, v): _row(out, results.get((s, st, v), float("nan"))) for s, st, v, _, out in jobs}
    for k, r in rows.items():
        print(*k, json.dumps(r))

    def worst(r):
        return ", ".join(f"{k} {p:.1f}" if p is not None else f"{k} inf" for k, p in r["worst"])

    lines = [
        f"## Per-keyframe quality and degenerate views (`python -m bench.bench_kf_quality{_flags(args)}`)",
        "",
        f"Machine: {platform.machine()}, {os.cpu_count()} CPUs (shared), Python {platform.python_version()}; "
        f"load average at the end {load_average()}. 160x120, `mapper build --preset fast "
        f"--poses slam --segmenter none`, builds {args.jobs} at a time single-threaded. `loop300`: the default simulated "
        "300-frame loop; `hard`: 600 frames with Kinect noise + edge holes, flying pixels (70% of far-side jump "
        "pixels blended), two near-camera passes (to ~5 cm from what the camera faces) and a +-15% exposure drift "
        "(mapper/testing/sensor_log.py). `before`: the three rules off; `after`: the preset as shipped; `mask-only` / "
        "`carve-only`: one rule alone (--ablation). office "
        "tuned the rules; bedroom is held back. Worst 5: keyframe id and PSNR dB. Floaters: Gaussians (opacity > "
        "0.5) the stored depth of >= 2 keyframes sees through (free-space violations). s/frame: one core's share "
        "under the load above (not comparable between rows built at different times).",
        "",
        "| scene | setting | variant | ATE cm | PSNR dB | depth L1 cm | worst 5 (kf PSNR) | degenerate / KF | "
        "max 1-Gaussian coverage | min render std | floaters | Gaussians | s/frame |",
        "|---|---|---|---:|---:|---:|---|---:|---:|---:|---:|---:|---:|",
    ]
    for (s, st, v), r in rows.items():
        split = " (held back)" if s in HELD_BACK else ""
        lines.append(f"| {s}{split} | {st} | {v} | {r['ate_cm']:.2f} | {r['psnr_db']:.2f} | {r['depth_l1_cm']:.2f} | "
                     f"{worst(r)} | {r['degenerate']} / {r['keyframes']} | {100 * r['max_coverage']:.1f}% | "
                     f"{r['min_std']:.1f} | {r['floaters']} | {r['gaussians']} | {r['s_per_frame']:.2f} |")
    lines += ["", "Flying-pixel mask vs the injector's ground truth (every 15th frame of the 300-frame loop, Kinect noise "
              "+ 70% flying): share flagged of the injected mixed pixels / of those > 12% of their depth from both "
              "surfaces / of the other valid pixels; and of clean depth's pixels.", "",
              "| scene | injected | flagged: all injected | > 12% from both | other pixels | clean depth |",
              "|---|---:|---:|---:|---:|---:|"]
    for s in scenes:
        f = flying_pixel_mask_figures(s)
        split = " (held back)" if s in HELD_BACK else ""
        lines.append(f"| {s}{split} | {f['injected']} | {100 * f['inj']:.1f}% | {100 * f['far']:.1f}% | "
                     f"{100 * f['real']:.3f}% | {100 * f['clean']:.3f}% |")
    for s in scenes:
        got = [(v, rows[(s, "hard", v)]["floaters"]) for v in ("before", *ABLATION, "after") if (s, "hard", v) in rows]
        if got:
            lines += ["", f"Floaters, {s} hard: " + ", ".join(f"{v} {n}" for v, n in got) + "."]
    degenerate = sum(r["degenerate"] for r in rows.values())
    lines += ["", f"Degenerate keyframes over all {len(rows)} builds: {degenerate} (largest one-Gaussian coverage of "
              f"any keyframe {100 * max(r['max_coverage'] for r in rows.values()):.1f}%, detector at "
              f"{100 * DEGENERATE_COVERAGE:.0f}%)."]
    for s in scenes:
        if (s, "loop300", "before") in rows and (s, "loop300", "after") in rows:
            d = rows[(s, "loop300", "after")]["psnr_db"] - rows[(s, "loop300", "before")]["psnr_db"]
            lines.append("")
            lines.append(f"Short loop, {s}: PSNR after - before = {d:+.2f} dB (bound: no drop over 0.2 dB: "
                         f"{'met' if d >= -0.2 else 'MISSED'}).")
    off_cov = max((r["max_coverage"] for (_, _, v), r in rows.items() if v == "before"), default=float("nan"))
    lines += ["", "Not reproduced: no simulated setting here made a degenerate view, with the rules or without them "
              "(the issue's blank kitchen keyframes came from a real log we do not have). The rules are judged on "
              "what they measurably change: carving removes the floaters on office (the mask alone does not; a "
              "guess, not measured: after frame 0 densification seeds a mixed pixel only past its depth-error "
              "test), the held-back bedroom has few floaters and keeps them (a guess, not measured: they come "
              "from the unclosed loop's drift, which no per-frame rule sees), and the footprint rule finds nothing to remove: with every rule off no keyframe "
              f"has a Gaussian over {100 * off_cov:.1f}% of its view. It stays as the guard against the reported symptom (tested on "
              "a planted near-camera Gaussian), unmeasured on a real log."]
    text = "\n".join(lines)
    print(text)
    if not args.no_write:
        from bench._results import write_section

        write_section("bench_kf_quality", text)
    return 0


if __name__ == "__main__":
    sys.exit(main())
