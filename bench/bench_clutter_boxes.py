"""What each box fix of issue 19 changes on the cluttered rooms, side by side on the same inputs, without SLAM.

    python -m bench.bench_clutter_boxes [--scenes kitchen,openoffice,apartment] [--dir /tmp/goslam-bench-clutter]

Per room, bench_clutter's 160x120 log (simulated here when the folder lacks it): every 5th frame becomes a keyframe
with the log's poses, its back-projected pixels (3 cm cells) stand in for the Gaussians, and the build's semantic
half (`mapper._semantic.semantic_pass`: annotations masks, fusion, amodal boxes) makes the map
(`mapper.testing.fuse_scene.build_fused_map`); bench_clutter's scoring then runs the go-slam query of every seen
label (>= 200 px in some frame) and the absent probes. Variants, each one amodal change switched off
(`fuse.AmodalConfig`): no sideways reach to the surface closing unobserved space (`max_reach_side_m = 0`), no
growth up for open tops (`max_grow_up_m = 0`), no support test (`support_share > 1`). SLAM's part (poses, Gaussians)
is bench_clutter's; this isolates segmentation-to-box. `apartment` is held back: reported, never tuned on.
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
            "no support": {"support_share": 2.0}}


def keyframes_of(log: Path, every: int = 5):
    from mapper.ingest import LogReader
    from mapper.testing.fuse_scene import SceneKeyframe

    r = LogReader(log)
    kfs = [SceneKeyframe(f.index // every, f.rgb, f.depth_m, f.instances, dict(f.labels), f.world_from_camera)
           for f in r.frames() if f.index % every == 0]
    return r.intrinsics, kfs


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--scenes", default="kitchen,openoffice,apartment")
    ap.add_argument("--dir", type=Path, default=Path("/tmp/goslam-bench-clutter"))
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
        for scene in args.scenes.split(","):
            log = args.dir / f"{scene}_160x120.mcap"
            if not log.exists():
                args.dir.mkdir(parents=True, exist_ok=True)
                subprocess.run([sys.executable, "-m", "mapper.cli", "simulate", "--scene", scene, "--frames", "300",
                                "--width", "160", "--height", "120", "--out", str(log), "--json"], check=True,
                               capture_output=True)
            intr, kfs = keyframes_of(log)
            for name, change in VARIANTS.items():
                out = Path(tmp) / f"{scene}-{name.replace(' ', '-')}.map"
                build_fused_map(out, None, intr, None, embedder=embedder, keyframes=kfs,
                                amodal_config=AmodalConfig(**change))
                res = evaluate_scene(out, log, scene, min_px=200)
                q = res["queries"]
                rows.append((scene, name, q, sum(a["returned"] == 0 for a in res["absent"]), len(res["absent"])))
                print(scene, name, _prf(q), f"({time.perf_counter() - t0:.0f} s)", flush=True)
    lines = ["## cluttered rooms, box fixes side by side (`python -m bench.bench_clutter_boxes`)", "",
             f"Machine: {platform.machine()}, {os.cpu_count()} CPUs (shared; load average {load0} at the start), Python "
             f"{platform.python_version()}; {time.perf_counter() - t0:.0f} s. bench_clutter's 160x120 logs, keyframes "
             "every 5th frame with the log's poses, back-projected pixels as Gaussians, the build's semantic half, "
             "bench_clutter's scoring (P / R / IoU, mean over queries, count in brackets). Each variant switches "
             "one amodal change off (module doc). `apartment` is held back.", "",
             "| room | split | variant | all | small | medium | large | groups | absent with no box |",
             "|---|---|---|---|---|---|---|---|---|"]
    for scene, name, q, ok, n in rows:
        lines.append(f"| {scene} | {'held back' if scene in HELD_BACK else 'tuned on'} | {name} | {_prf(q)} | "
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
