"""What each box fix of issue 19 changes on the cluttered rooms, side by side on the same inputs, without SLAM.

    python -m bench.bench_clutter_boxes [--scenes kitchen,openoffice,apartment] [--dir /tmp/goslam-bench-clutter]

Per room, bench_clutter's 160x120 log (simulated here when the folder lacks it): every 5th frame becomes a keyframe
with the log's poses, its back-projected pixels (3 cm cells) stand in for the Gaussians, and the build's semantic
half (`mapper._semantic.semantic_pass`: annotations masks, fusion, amodal boxes) makes the map
(`mapper.testing.fuse_scene.build_fused_map`); bench_clutter's scoring then runs the go-slam query of every seen
label (>= 200 px in some frame) and the absent probes. Variants, each one amodal change switched off
(`fuse.AmodalConfig`): no sideways reach to the surface closing unobserved space (`max_reach_side_m = 0`), no
growth up for open tops (`max_grow_up_m = 0`), no support test (`support_share > 1`), no legs (`max_leg_gap_m = 0`:
a box stopped by seen-free space just above the floor keeps its seen bottom). SLAM's part (poses, Gaussians)
is bench_clutter's; this isolates segmentation-to-box. `apartment` is held back: reported, never tuned on.

Two more kinds of row, each with the code under test only (`now`): `SLAM map, re-fused`: where DIR holds
bench_clutter's SLAM-built map of the room (`ROOM_160x120.map`), its keyframes (SLAM poses) and Gaussians through the
semantic half again (`bench._refuse`), scored the same way: the issue's target figures without a 30-minute build.
`--presets office,living,bedroom`: the current presets' rooms the same way (log poses), the regression check.
"""
from __future__ import annotations

import argparse
import os
import platform
import subprocess
import sys
import tempfile
import time
from pathlib import Path

from bench._results import load_average

VARIANTS = {"now": {}, "no reach": {"max_reach_side_m": 0.0}, "no growth up": {"max_grow_up_m": 0.0},
            "no support": {"support_share": 2.0}, "no legs": {"max_leg_gap_m": 0.0}}


def keyframes_of(log: Path, every: int = 5):
    from mapper.ingest import LogReader
    from mapper.testing.fuse_scene import SceneKeyframe

    r = LogReader(log)
    kfs = [SceneKeyframe(f.index // every, f.rgb, f.depth_m, f.instances, dict(f.labels), f.world_from_camera)
           for f in r.frames() if f.index % every == 0]
    return r.intrinsics, kfs


def _commit() -> str:
    r = subprocess.run(["git", "rev-parse", "--short", "HEAD"], capture_output=True, text=True,
                       cwd=Path(__file__).resolve().parent)
    dirty = subprocess.run(["git", "status", "--porcelain", "--untracked-files=no"], capture_output=True, text=True,
                           cwd=Path(__file__).resolve().parent).stdout.strip()
    return (r.stdout.strip() or "unknown") + (" (plus uncommitted edits)" if dirty else "")


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--scenes", default="kitchen,openoffice,apartment")
    ap.add_argument("--dir", type=Path, default=Path("/tmp/goslam-bench-clutter"))
    ap.add_argument("--presets", default="office,living,bedroom", help="current presets to check ('' for none)")
    ap.add_argument("--no-write", action="store_true")
    args = ap.parse_args(argv)
    from bench.bench_clutter import HELD_BACK, _prf, evaluate_scene
    from mapper.embed import make_embedder
    from mapper.fuse import AmodalConfig
    from mapper.testing.fuse_scene import build_fused_map

    embedder = make_embedder("minilm")
    t0, load0 = time.perf_counter(), load_average()
    rows = []
    with tempfile.TemporaryDirectory(prefix="goslam-clutter-boxes-") as tmp:
        clutter = [x for x in args.scenes.split(",") if x]
        presets = [x for x in args.presets.split(",") if x]
        for scene in clutter + presets:
            log = args.dir / f"{scene}_160x120.mcap"
            if not log.exists():
                args.dir.mkdir(parents=True, exist_ok=True)
                subprocess.run([sys.executable, "-m", "mapper.cli", "simulate", "--scene", scene, "--frames", "300",
                                "--width", "160", "--height", "120", "--out", str(log), "--json"], check=True,
                               capture_output=True)
            intr, kfs = keyframes_of(log)
            for name, change in (VARIANTS if scene in clutter else {"now": {}}).items():
                out = Path(tmp) / f"{scene}-{name.replace(' ', '-')}.map"
                build_fused_map(out, None, intr, None, embedder=embedder, keyframes=kfs,
                                amodal_config=AmodalConfig(**change))
                res = evaluate_scene(out, log, scene, min_px=200)
                q = res["queries"]
                rows.append((scene, name, q, sum(a["returned"] == 0 for a in res["absent"]), len(res["absent"])))
                print(scene, name, _prf(q), f"({time.perf_counter() - t0:.0f} s)", flush=True)
            slam = args.dir / f"{scene}_160x120.map"
            if scene in clutter and slam.is_dir():
                from bench._refuse import refuse

                out = refuse(slam, Path(tmp) / f"{scene}-slam.map")
                res = evaluate_scene(out, log, scene, min_px=200)
                q = res["queries"]
                rows.append((scene, "SLAM map, re-fused", q, sum(a["returned"] == 0 for a in res["absent"]),
                             len(res["absent"])))
                print(scene, "slam", _prf(q), f"({time.perf_counter() - t0:.0f} s)", flush=True)
    lines = ["## cluttered rooms, box fixes side by side (`python -m bench.bench_clutter_boxes`)", "",
             f"Machine: {platform.machine()}, {os.cpu_count()} CPUs (shared; load average {load0} at the start), Python "
             f"{platform.python_version()}; {time.perf_counter() - t0:.0f} s. bench_clutter's 160x120 logs, keyframes "
             "every 5th frame with the log's poses, back-projected pixels as Gaussians, the build's semantic half, "
             "bench_clutter's scoring (P / R / IoU, mean over queries, count in brackets). Each variant switches "
             "one amodal change off (module doc). `SLAM map, re-fused`: bench_clutter's `accurate` SLAM map "
             "(SLAM poses and Gaussians) through the semantic half of the code under test. `current preset`: the "
             "regression check on the presets' rooms. `apartment` is held back. Code under test: "
             f"{_commit()}.", "",
             "| room | split | variant | all | small | medium | large | groups | absent with no box |",
             "|---|---|---|---|---|---|---|---|---|"]
    for scene, name, q, ok, n in rows:
        split = "held back" if scene in HELD_BACK else "tuned on" if scene in clutter else "current preset"
        lines.append(f"| {scene} | {split} | {name} | {_prf(q)} | "
                     + " | ".join(_prf([x for x in q if x["size"] == c]) for c in ("small", "medium", "large"))
                     + f" | {_prf([x for x in q if x['group']])} | {ok} of {n} |")
    text = "\n".join(lines)
    print(text)
    if not args.no_write:
        from bench._results import write_section

        write_section("bench_clutter_boxes", text)
    return 0


if __name__ == "__main__":
    sys.exit(main())
