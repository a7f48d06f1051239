"""Keyframes kept for query-time re-segmentation at a detector's resolution: queries with and without them.

    python -m bench.bench_kf_resolution                 # short: office (+ living held back), 120 frames at 640x480
    python -m bench.bench_kf_resolution --frames 300    # longer logs

Per scene: a 640x480 simulated log, `mapper build --segmenter detect --downscale 4` (SLAM and the stored keyframes
at 160x120; detection during the build on the 640x480 log frames; each keyframe's colour also stored as a
`[segment] keyframe_width_px = 640` JPEG). Then queryd (the detect backend) answers "chair", "tv", "table", "couch"
on that one map twice: re-segmenting the 640x480 segmentation images (the default), and re-segmenting the 160x120
keyframes (`[query] use_segmentation_images = false`, what every map did before). P / R / IoU per CONTRACT.md
section 4 against the scene's objects of that COCO class (bench_segment's SIM_TO_COCO), the time per query and the
map's bytes per keyframe. Nothing here is tuned: the width is the issue's default; office is the scene the issue
names, living is reported apart as held back. The simulator's textures are synthetic.
"""
from __future__ import annotations

import argparse
import os
import platform
import shutil
import sys
import time
from pathlib import Path

import numpy as np

from bench.bench_segment import SIM_TO_COCO, YOLOX, _build

QUERIES = {"chair": "chair", "tv": "tv", "table": "dining table", "couch": "couch"}
SCENES, HELD_BACK = ("office",), ("living",)


def _sizes(map_dir: Path) -> dict:
    from mapstore import open_map

    m = open_map(map_dir)
    try:
        files = m.manifest["files"]
        n = len(m.keyframes)
        seg = [files[k.segmentation_file]["size"] for k in m.keyframes if k.segmentation_file]
        kf = [files[k.rgb_file]["size"] + files[k.depth_file]["size"] for k in m.keyframes]
        seg_px = None
        if seg:
            intr = m.keyframes[0].segmentation_intrinsics
            seg_px = (intr.width, intr.height)
        return {"keyframes": n, "with_seg": len(seg), "seg_kb": float(np.mean(seg)) / 1024 if seg else 0.0,
                "kf_kb": float(np.mean(kf)) / 1024 if kf else 0.0,
                "map_kb_per_kf": sum(v["size"] for v in files.values()) / 1024 / max(n, 1), "seg_px": seg_px,
                "kf_px": (m.intrinsics.width, m.intrinsics.height)}
    finally:
        m.close()


def _queries(map_dir: Path, gt: list, *, use_seg: bool) -> dict:
    from queryd._engine import EngineConfig, QueryEngine
    from queryd._eval import score_query

    engine = QueryEngine.from_map_dir(map_dir, plan=False, config=EngineConfig(use_segmentation_images=use_seg))
    inner = engine.segmenter.segment
    seen = {"images": 0, "detections": 0, "px": set()}

    def counting(rgb, **kw):        # what the detector was given and found, per query
        dets = inner(rgb, **kw)
        seen["images"] += 1
        seen["detections"] += len(dets)
        seen["px"].add(f"{rgb.shape[1]}x{rgb.shape[0]}")
        return dets

    engine.segmenter.segment = counting
    out = {}
    try:
        for word, coco in QUERIES.items():
            targets = [(np.asarray(o.min, float), np.asarray(o.max, float)) for o in gt
                       if SIM_TO_COCO.get(o.label) == coco]
            seen.update(images=0, detections=0)
            t0 = time.perf_counter()
            hits = engine.localize(word, max_results=20).objects
            ms = (time.perf_counter() - t0) * 1e3
            tp, p, r, iou = score_query([(h.bbox_min, h.bbox_max) for h in hits], targets)
            out[word] = {"targets": len(targets), "returned": len(hits), "tp": tp, "p": p, "r": r, "iou": iou,
                         "ms": ms, "images": seen["images"], "detections": seen["detections"]}
    finally:
        engine.close()
    out["_px"] = ", ".join(sorted(seen["px"])) or "-"
    return out


def run(args) -> dict:
    from mapper.ingest import LogReader
    from mapper.sim import simulate_log

    args.work.mkdir(parents=True, exist_ok=True)
    cfg = args.work / "detect.toml"
    cfg.write_text(f"[segment]\nkeyframe_width_px = {args.keyframe_width}\n[segment.detect]\nmodel = \"{YOLOX}\"\n")
    results = {}
    for scene in SCENES + HELD_BACK:
        log = args.work / f"{scene}_{args.frames}_640x480.mcap"
        if not log.exists():
            simulate_log(scene, log, frames=args.frames, width=640, height=480, seed=0, progress=False)
        map_dir = args.work / f"{scene}_detect.map"
        if map_dir.exists():
            shutil.rmtree(map_dir)
        build = _build(log, map_dir, "detect", cfg, args)
        gt = LogReader(log).ground_truth_objects()
        results[scene] = {"build": build, "sizes": _sizes(map_dir),
                          "with": _queries(map_dir, gt, use_seg=True), "without": _queries(map_dir, gt, use_seg=False)}
        print(f"bench_kf_resolution: {scene} done", file=sys.stderr)
    return results


def _totals(rows: dict) -> tuple[float, float, float]:
    tp = sum(r["tp"] for r in rows.values())
    ret = sum(r["returned"] for r in rows.values())
    tgt = sum(r["targets"] for r in rows.values())
    return (tp / ret if ret else 0.0), (tp / tgt if tgt else 0.0), float(np.median([r["ms"] for r in rows.values()]))


def report(args, results) -> str:
    lines = [f"## keyframe resolution for query-time re-segmentation (`python -m bench.bench_kf_resolution"
             f"{' ' + ' '.join(args.argv) if args.argv else ''}`)", "",
             f"Machine: {platform.machine()}, {os.cpu_count()} CPUs (shared with other work while it ran), Python "
             f"{platform.python_version()}, onnxruntime on the CPU. Simulated scenes (seed 0), {args.frames} frames at "
             f"640x480; `mapper build --segmenter detect --downscale {args.downscale}` (fast preset), "
             f"`[segment] keyframe_width_px = {args.keyframe_width}`. One map per scene, queried by the detect backend "
             "re-segmenting the stored segmentation images ('with') and the SLAM-resolution keyframes ('without', "
             "`[query] use_segmentation_images = false`). TP at box IoU >= 0.25 (CONTRACT.md section 4). Nothing is "
             f"tuned; {', '.join(SCENES)} is the issue's scene, {', '.join(HELD_BACK)} is held back and reported apart.",
             "'images / dets': keyframes the detector re-segmented for the query and the masks it returned "
             "(a query whose class the map lacks is answered 'absent' without re-segmenting).",
             "", "| scene | query | targets | with: images / dets | returned / TP | P | R | IoU | ms | "
             "without: images / dets | returned / TP | P | R | IoU | ms |",
             "|---|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|"]
    for scene, res in results.items():
        tag = " (held back)" if scene in HELD_BACK else ""
        for q in QUERIES:
            a, b = res["with"][q], res["without"][q]
            lines.append(f"| {scene}{tag} | {q} | {a['targets']} | {a['images']} / {a['detections']} | "
                         f"{a['returned']} / {a['tp']} | {a['p']:.2f} | {a['r']:.2f} | {a['iou']:.2f} | {a['ms']:.0f} | "
                         f"{b['images']} / {b['detections']} | {b['returned']} / {b['tp']} | {b['p']:.2f} | "
                         f"{b['r']:.2f} | {b['iou']:.2f} | {b['ms']:.0f} |")
        rows_a = {q: res["with"][q] for q in QUERIES}
        rows_b = {q: res["without"][q] for q in QUERIES}
        pa, ra, ma = _totals(rows_a)
        pb, rb, mb = _totals(rows_b)
        lines.append(f"| {scene}{tag} | **all four** (at {res['with']['_px']} / {res['without']['_px']}) | | | | "
                     f"{pa:.2f} | {ra:.2f} | | {ma:.0f} (median) | | | {pb:.2f} | {rb:.2f} | | {mb:.0f} (median) |")
    lines += ["", "Map size (manifest sizes): the segmentation image per keyframe, beside the keyframe's own colour PNG "
              "+ depth PNG and the whole map divided by its keyframes.", "",
              "| scene | keyframes (with a segmentation image) | segmentation image | KB / keyframe (JPEG q 90) | "
              "keyframe PNGs KB | map KB / keyframe | build s/frame |", "|---|---:|---|---:|---:|---:|---:|"]
    for scene, res in results.items():
        s = res["sizes"]
        px = f"{s['seg_px'][0]}x{s['seg_px'][1]}" if s["seg_px"] else "none"
        lines.append(f"| {scene} | {s['keyframes']} ({s['with_seg']}) | {px} | {s['seg_kb']:.1f} | {s['kf_kb']:.1f} | "
                     f"{s['map_kb_per_kf']:.1f} | {res['build']['metrics']['seconds_per_frame']:.3f} |")
    return "\n".join(lines)


def main(argv=None) -> int:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--frames", type=int, default=120, help="frames of each scene's log")
    p.add_argument("--downscale", type=int, default=4)
    p.add_argument("--keyframe-width", type=int, default=640, help="[segment] keyframe_width_px of the builds")
    p.add_argument("--work", type=Path, default=Path("/tmp/goslam-bench-kf-resolution"))
    p.add_argument("--no-write", action="store_true", help="print only; leave bench/RESULTS.md alone")
    args = p.parse_args(argv)
    args.argv = list(argv if argv is not None else sys.argv[1:])
    if not YOLOX.is_file():
        print(f"bench_kf_resolution: {YOLOX} not found (set GOSLAM_SHARED)", file=sys.stderr)
        return 2
    md = report(args, run(args))
    print(md)
    if not args.no_write:
        from bench._results import write_section

        write_section("bench_kf_resolution", md)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
