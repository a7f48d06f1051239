"""Segmentation benchmark: the weight-free box segmenter, YOLOX-Nano on simulated rooms and a `detect` build.

    python -m bench.bench_segment                  # short: 3 scenes at 640x480, build of 120 office frames
    python -m bench.bench_segment --frames 300 --build-scenes office living bedroom   # fuller run

1. Masks: every ground-truth instance (>= MIN_PX pixels) of every --stride'th frame, its box from its instance mask as
   the prompt; IoU of the weight-free mask (mapper.segment.depth_box_mask) with the instance mask, beside the box
   itself as a mask (the no-segmenter baseline). The options are chosen on the office scene (the tuning split) and
   reported on living and bedroom (held back). SAM is measured only when --sam-encoder/--sam-decoder are given.
2. Detector: YOLOX-Nano (../shared/models/yolox_nano.onnx) on the same frames at full resolution, against the
   simulated objects whose class COCO has (SIM_TO_COCO: an office chair is a COCO chair, a desktop monitor a tv);
   a detection is a true positive at box IoU >= 0.5 with an unmatched object of its class.
3. Time per keyframe at 640x480 (detector, then the masks), on this machine's 2 shared cores.
4. Build: `mapper build --segmenter detect --downscale 4` (SLAM at 160x120, detection on the 640x480 log frames) and
   the same build with `--segmenter none`: the added time, the stored objects, and queryd's P / R / IoU
   (CONTRACT.md section 4) for one query per COCO class present, against the objects of that class.
The simulator's textures are synthetic: what the detector finds there is measured, not tuned for.
"""
from __future__ import annotations

import argparse
import json
import os
import platform
import shutil
import subprocess
import sys
import time
from pathlib import Path

import numpy as np

REPO = Path(__file__).resolve().parents[1]
SHARED = Path(os.environ.get("GOSLAM_SHARED", REPO.parent / "shared"))
YOLOX = SHARED / "models" / "yolox_nano.onnx"
SUNRGBD = SHARED / "realdata" / "sunrgbd4"
MIN_PX = 400
TUNE, HELD_BACK = ("office",), ("living", "bedroom")
# Simulator labels -> the COCO class a COCO-trained detector would call them (evaluation only).
SIM_TO_COCO = {"office chair": "chair", "chair": "chair", "armchair": "chair", "desktop monitor": "tv", "tv": "tv",
               "sofa": "couch", "bed": "bed", "laptop": "laptop", "backpack": "backpack", "water bottle": "bottle",
               "plant": "potted plant", "vase": "vase", "table": "dining table", "coffee table": "dining table",
               "desk": "dining table"}
QUERY_WORD = {"chair": "chair", "tv": "tv", "couch": "couch", "bed": "bed", "laptop": "laptop",
              "backpack": "backpack", "bottle": "bottle", "potted plant": "plant", "vase": "vase",
              "dining table": "table"}
# The options tried on the tuning split (colour cut off / on at a few strengths, the default depth gaps).
GRID = {"depth only": {}, "colour 15": {"colour_gap": 15.0}, "colour 30": {"colour_gap": 30.0},
        "colour 50": {"colour_gap": 50.0}, "depth only, gap 5%": {"gap_rel": 0.05},
        "colour 30, gap 5%": {"gap_rel": 0.05, "colour_gap": 30.0}}


def _logs(args) -> dict[str, Path]:
    from mapper.sim import simulate_log

    args.work.mkdir(parents=True, exist_ok=True)
    out = {}
    for scene in sorted(set(TUNE + HELD_BACK) | set(args.build_scenes)):
        p = args.work / f"{scene}_{args.frames}_{args.width}x{args.height}.mcap"
        if not p.exists():
            simulate_log(scene, p, frames=args.frames, width=args.width, height=args.height, seed=0, progress=False)
        out[scene] = p
    return out


def _frames(log: Path, stride: int):
    from mapper.ingest import LogReader

    yield from LogReader(log).frames(stride=stride)


def _mask_iou(a: np.ndarray, b: np.ndarray) -> float:
    return float(np.count_nonzero(a & b) / max(np.count_nonzero(a | b), 1))


def bench_masks(logs, args, sam=None) -> dict:
    from mapper.segment import BoxSegOptions, box_from_mask, box_mask, depth_box_mask

    per: dict[str, dict[str, list[float]]] = {}
    for scene in TUNE + HELD_BACK:
        rows = per.setdefault(scene, {k: [] for k in (*GRID, "box", "sam")})
        for f in _frames(logs[scene], args.stride):
            ids, counts = np.unique(f.instances, return_counts=True)
            boxes, truths = [], []
            for i, c in zip(ids, counts):
                if i == 0 or c < MIN_PX:
                    continue
                truth = f.instances == i
                truths.append(truth)
                boxes.append(box_from_mask(truth))
            for name, kw in GRID.items():
                opts = BoxSegOptions(**kw)
                rows[name] += [_mask_iou(depth_box_mask(f.depth_m, b, rgb=f.rgb, options=opts), t)
                               for b, t in zip(boxes, truths)]
            h, w = f.depth_m.shape
            rows["box"] += [_mask_iou(box_mask(b, h, w), t) for b, t in zip(boxes, truths)]
            if sam is not None and boxes:
                masks, _ = sam.masks(f.rgb, np.stack(boxes))
                rows["sam"] += [_mask_iou(m, t) for m, t in zip(masks, truths)]
    tune = {k: float(np.mean([v for s in TUNE for v in per[s][k]])) for k in GRID}
    chosen = max(tune, key=tune.get)
    return {"per": per, "tune": tune, "chosen": chosen}


def _match(dets, gts, thr=0.5):
    """Greedy per-class matching, best IoU first: (TP, [IoU of each TP])."""
    from mapper.segment import box_iou

    if not dets or not gts:
        return 0, []
    iou = box_iou(np.stack([d[1] for d in dets]), np.stack([g[1] for g in gts]))
    same = np.array([[d[0] == g[0] for g in gts] for d in dets])
    iou = np.where(same, iou, 0.0)
    used_d, used_g, hits = set(), set(), []
    for flat in np.argsort(-iou, axis=None, kind="stable"):
        i, j = divmod(int(flat), len(gts))
        if iou[i, j] < thr:
            break
        if i in used_d or j in used_g:
            continue
        used_d.add(i)
        used_g.add(j)
        hits.append(float(iou[i, j]))
    return len(hits), hits


def bench_detector(logs, args, options) -> dict:
    from mapper.segment import BoxSegOptions, box_from_mask, depth_box_mask, make_segmenter

    seg = make_segmenter("detect", {"detect": {"model": str(YOLOX), "mask": "box"}})
    coco = set(SIM_TO_COCO.values())
    out = {}
    det_ms, mask_ms, n_boxes = [], [], []
    for scene in TUNE + HELD_BACK:
        stats = {c: {"tp": 0, "det": 0, "gt": 0, "iou": [], "mask_iou": []} for c in coco}
        other: dict[str, int] = {}
        for f in _frames(logs[scene], args.stride):
            t0 = time.perf_counter()
            found = seg.detector.detect(f.rgb)
            t1 = time.perf_counter()
            masks = [depth_box_mask(f.depth_m, b, rgb=f.rgb, options=BoxSegOptions(**options)) for b in found.boxes]
            t2 = time.perf_counter()
            det_ms.append((t1 - t0) * 1e3)
            mask_ms.append((t2 - t1) * 1e3)
            n_boxes.append(len(found.boxes))
            dets = [(seg.classes[int(c)], b, m) for c, b, m in zip(found.class_ids, found.boxes, masks)]
            gts = []
            for i, c in zip(*np.unique(f.instances, return_counts=True)):
                label = (f.labels or {}).get(int(i))
                if i and c >= MIN_PX and label in SIM_TO_COCO:
                    t = f.instances == i
                    gts.append((SIM_TO_COCO[label], box_from_mask(t), t))
            for d in dets:
                if d[0] not in coco:
                    other[d[0]] = other.get(d[0], 0) + 1
            for c in coco:
                dc = [d for d in dets if d[0] == c]
                gc = [g for g in gts if g[0] == c]
                tp, hits = _match(dc, gc)
                s = stats[c]
                s["tp"] += tp
                s["det"] += len(dc)
                s["gt"] += len(gc)
                s["iou"] += hits
                # mask quality of each true positive's depth mask against its object's instance mask
                for d in dc:
                    best = max(gc, key=lambda g: float(_box_iou(d[1], g[1])), default=None)
                    if best is not None and _box_iou(d[1], best[1]) >= 0.5:
                        s["mask_iou"].append(_mask_iou(d[2], best[2]))
        out[scene] = {"classes": stats, "other": other}
    return {"scenes": out, "det_ms": float(np.median(det_ms)), "mask_ms": float(np.median(mask_ms)),
            "boxes": float(np.mean(n_boxes)), "frames": len(det_ms)}


def _box_iou(a, b) -> float:
    from mapper.segment import box_iou

    return float(box_iou(np.asarray(a)[None], np.asarray(b)[None])[0, 0])


def _build(log: Path, out: Path, segmenter: str, config: Path | None, args) -> dict:
    cmd = [sys.executable, "-m", "mapper.cli", "build", str(log), "--out", str(out), "--segmenter", segmenter,
           "--downscale", str(args.downscale), "--json"]
    if config is not None:
        cmd += ["--config", str(config)]
    t0 = time.perf_counter()
    res = subprocess.run(cmd, capture_output=True, text=True, env={**os.environ, "PYTHONPATH": str(REPO)})
    wall = time.perf_counter() - t0
    if res.returncode != 0:
        raise SystemExit(f"bench_segment: {' '.join(cmd)} failed:\n{res.stderr[-2000:]}")
    report = json.loads(res.stdout)
    report["wall_s"] = wall
    return report


def bench_build(logs, args, options) -> dict:
    from mapper.ingest import LogReader
    from mapstore import open_map
    from queryd._engine import QueryEngine
    from queryd._eval import score_query

    cfg = args.work / "detect.toml"
    opts = "".join(f"depth_{k} = {v}\n" for k, v in options.items())
    cfg.write_text(f"[segment.detect]\nmodel = \"{YOLOX}\"\n{opts}")
    out = {}
    for scene in args.build_scenes:
        det_map = args.work / f"{scene}_detect.map"
        none_map = args.work / f"{scene}_none.map"
        for old in (det_map, none_map):
            if old.exists():
                shutil.rmtree(old)
        det = _build(logs[scene], det_map, "detect", cfg, args)
        base = _build(logs[scene], none_map, "none", None, args)
        gt = LogReader(logs[scene]).ground_truth_objects()
        m = open_map(det_map)
        engine = QueryEngine.from_map_dir(det_map, plan=False)
        queries = {}
        try:
            for c in sorted({SIM_TO_COCO[o.label] for o in gt if o.label in SIM_TO_COCO}):
                targets = [(np.asarray(o.min, float), np.asarray(o.max, float)) for o in gt
                           if SIM_TO_COCO.get(o.label) == c]
                hits = engine.localize(QUERY_WORD[c], max_results=20).objects
                tp, p, r, iou = score_query([(h.bbox_min, h.bbox_max) for h in hits], targets)
                queries[QUERY_WORD[c]] = {"targets": len(targets), "returned": len(hits), "p": p, "r": r, "iou": iou}
        finally:
            engine.close()
        if args.pictures and scene == args.build_scenes[0]:
            pic = REPO / "docs" / "images" / f"detect_{scene}_topdown_chair.png"
            pic.parent.mkdir(parents=True, exist_ok=True)
            subprocess.run([sys.executable, "-m", "mapstore.cli", "render", str(det_map), "--top-down", "--highlight",
                            "chair", "--size", "384", "--out", str(pic)], check=True, capture_output=True,
                           env={**os.environ, "PYTHONPATH": str(REPO)})
        out[scene] = {"detect": det, "none": base, "objects": sorted(o.label for o in m.objects), "queries": queries}
    return out


def detection_picture(path: Path) -> None:
    """YOLOX-Nano's detections (class, score) on the four SUN RGB-D photos, their annotated boxes dashed."""
    from PIL import Image, ImageDraw

    from mapper.segment import make_segmenter

    seg = make_segmenter("detect", {"detect": {"model": str(YOLOX), "mask": "box"}})
    tiles = []
    for img in sorted((SUNRGBD / "image").glob("*.jpg")):
        im = Image.open(img).convert("RGB")
        dets = seg.segment(np.asarray(im))            # before anything is drawn on it
        draw = ImageDraw.Draw(im)
        for line in (SUNRGBD / "label" / f"{img.stem}.txt").read_text().splitlines():
            p = line.split()
            x, y, w, h = (float(v) for v in p[1:5])
            for k in range(0, int(w), 12):
                draw.line([(x + k, y), (x + min(k + 6, w), y)], fill=(255, 255, 255), width=2)
                draw.line([(x + k, y + h), (x + min(k + 6, w), y + h)], fill=(255, 255, 255), width=2)
            for k in range(0, int(h), 12):
                draw.line([(x, y + k), (x, y + min(k + 6, h))], fill=(255, 255, 255), width=2)
                draw.line([(x + w, y + k), (x + w, y + min(k + 6, h))], fill=(255, 255, 255), width=2)
            draw.text((x + 4, y + h - 14), p[0], fill=(255, 255, 255))
        for d in dets:
            x0, y0, x1, y1 = (float(v) + 0.5 for v in d.box_xyxy)
            draw.rectangle([x0, y0, x1, y1], outline=(255, 40, 40), width=3)
            draw.rectangle([x0, y0, x0 + 8 * len(d.label) + 40, y0 + 14], fill=(255, 40, 40))
            draw.text((x0 + 3, y0 + 1), f"{d.label} {d.score:.2f}", fill=(255, 255, 255))
        tiles.append(im.resize((im.width // 2, im.height // 2), Image.BILINEAR))
    w, h = tiles[0].size
    sheet = Image.new("RGB", (2 * w, 2 * h))
    for k, t in enumerate(tiles):
        sheet.paste(t, ((k % 2) * w, (k // 2) * h))
    from mapstore import atomic_write

    with atomic_write(path, parents=True) as f:
        sheet.quantize(colors=96, method=Image.Quantize.MEDIANCUT).save(f, format="PNG", optimize=True)  # small for git


def _mean(v) -> str:
    return f"{np.mean(v):.2f}" if len(v) else "-"


def report(args, masks, detector, builds) -> str:
    chosen = masks["chosen"]
    lines = [f"## segmentation (`python -m bench.bench_segment{' ' + ' '.join(args.argv) if args.argv else ''}`)", "",
             f"Machine: {platform.machine()}, {os.cpu_count()} CPUs (shared with other work while it ran), Python "
             f"{platform.python_version()}, onnxruntime on the CPU. Simulated scenes (seed 0), {args.frames} frames "
             f"at {args.width}x{args.height}, every {args.stride}th frame scored; objects with >= {MIN_PX} px.", "",
             "### Weight-free box segmenter (ground-truth boxes as prompts)", "",
             f"Mask IoU with the simulator's instance masks, mean over objects. Options chosen on "
             f"{', '.join(TUNE)} (tuning split); {', '.join(HELD_BACK)} held back. SAM: "
             + ("given" if masks["per"][TUNE[0]]["sam"] else "not measured (no SAM weights on this machine)") + ".",
             "", "| options | " + " | ".join(f"{s}{' (tune)' if s in TUNE else ' (held back)'}"
                                             for s in TUNE + HELD_BACK) + " | objects |",
             "|---|" + "---:|" * (len(TUNE + HELD_BACK) + 1)]
    for name in (*GRID, "box", "sam"):
        vals = [masks["per"][s][name] for s in TUNE + HELD_BACK]
        if not any(vals):
            continue
        tag = " **(chosen)**" if name == chosen else (" (the box itself)" if name == "box" else "")
        lines.append(f"| {name}{tag} | " + " | ".join(_mean(v) for v in vals) + f" | {sum(len(v) for v in vals)} |")
    lines += ["", "### YOLOX-Nano on the simulated rooms (full-resolution frames)", "",
              "Per COCO class the rooms hold: true positives at box IoU >= 0.5 / detections / ground-truth objects "
              "(frames x objects), precision, recall, mean box IoU of the true positives, and the depth mask's IoU "
              f"with the instance mask for them (options: {chosen}).", "",
              "| scene | class | TP / det / GT | P | R | box IoU | mask IoU |", "|---|---|---|---:|---:|---:|---:|"]
    for scene, r in detector["scenes"].items():
        for c, s in sorted(r["classes"].items()):
            if s["gt"] == 0 and s["det"] == 0:
                continue
            p = s["tp"] / s["det"] if s["det"] else 0.0
            rec = s["tp"] / s["gt"] if s["gt"] else 0.0
            lines.append(f"| {scene} | {c} | {s['tp']} / {s['det']} / {s['gt']} | {p:.2f} | {rec:.2f} | "
                         f"{_mean(s['iou'])} | {_mean(s['mask_iou'])} |")
        other = ", ".join(f"{k} {v}" for k, v in sorted(r["other"].items(), key=lambda kv: -kv[1]))
        lines.append(f"| {scene} | other classes (false) | {other or 'none'} | | | | |")
    lines += ["", f"Time per keyframe at {args.width}x{args.height} (median over {detector['frames']} frames): "
              f"detector {detector['det_ms']:.0f} ms, depth masks {detector['mask_ms']:.0f} ms for "
              f"{detector['boxes']:.1f} boxes on average."]
    if builds:
        lines += ["", f"### `mapper build --segmenter detect` (fast preset, --downscale {args.downscale}: SLAM at "
                  f"{args.width // args.downscale}x{args.height // args.downscale}, detection on the "
                  f"{args.width}x{args.height} log frames, keyframes only)", "",
                  "s/frame is the build's own figure (SLAM + the keyframes' full-resolution detection, which runs inside "
                  "it); 'added' compares it with the same build without a segmenter, 'estimate' is the detector + "
                  "mask time above times keyframes / frames over the plain build's s/frame (the shared machine makes "
                  "the measured difference noisy).", "",
                  "| scene | s/frame none | s/frame detect | added (measured) | added (estimate) | keyframes / frames | "
                  "objects stored |",
                  "|---|---:|---:|---:|---:|---:|---|"]
        for scene, b in builds.items():
            n, d = b["none"]["metrics"], b["detect"]["metrics"]
            added = d["seconds_per_frame"] / n["seconds_per_frame"] - 1
            objs = {}
            for o in b["objects"]:
                objs[o] = objs.get(o, 0) + 1
            est = ((detector["det_ms"] + detector["mask_ms"]) / 1e3 * d["keyframes"] / d["frames"]
                   / n["seconds_per_frame"])
            lines.append(f"| {scene} | {n['seconds_per_frame']:.3f} | {d['seconds_per_frame']:.3f} | "
                         f"{100 * added:+.0f}% | {100 * est:+.0f}% | {d['keyframes']} / {d['frames']} | "
                         + (", ".join(f"{k} {v}" for k, v in sorted(objs.items())) or "none") + " |")
        lines += ["", "queryd on the detect maps (CONTRACT.md section 4; targets: the scene's objects of that COCO "
                  "class):", "", "| scene | query | targets | returned | P | R | IoU |", "|---|---|---:|---:|---:|---:|---:|"]
        for scene, b in builds.items():
            for q, s in b["queries"].items():
                lines.append(f"| {scene} | {q} | {s['targets']} | {s['returned']} | {s['p']:.2f} | {s['r']:.2f} | "
                             f"{s['iou']:.2f} |")
        if args.pictures:
            lines += ["", f"Top-down render of the {args.build_scenes[0]} detect map, chairs highlighted: "
                      f"`docs/images/detect_{args.build_scenes[0]}_topdown_chair.png`."]
    if args.pictures:
        lines += ["", "YOLOX-Nano on the four SUN RGB-D photos (red: detections, white dashed: annotations): "
                  "`docs/images/detect_sunrgbd4.png`."]
    return "\n".join(lines)


def main(argv=None) -> int:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--frames", type=int, default=48)
    p.add_argument("--width", type=int, default=640)
    p.add_argument("--height", type=int, default=480)
    p.add_argument("--stride", type=int, default=8, help="score every Nth frame")
    p.add_argument("--build-frames", type=int, default=120, help="frames of the build's log")
    p.add_argument("--build-scenes", nargs="*", default=["office"])
    p.add_argument("--downscale", type=int, default=4)
    p.add_argument("--sam-encoder", type=Path)
    p.add_argument("--sam-decoder", type=Path)
    p.add_argument("--no-pictures", dest="pictures", action="store_false")
    p.add_argument("--work", type=Path, default=Path("/tmp/goslam-bench-segment"))
    p.add_argument("--no-write", action="store_true", help="print only; leave bench/RESULTS.md alone")
    args = p.parse_args(argv)
    args.argv = list(argv if argv is not None else sys.argv[1:])
    if not YOLOX.is_file():
        print(f"bench_segment: {YOLOX} not found (set GOSLAM_SHARED)", file=sys.stderr)
        return 2
    logs = _logs(args)
    sam = None
    if args.sam_encoder and args.sam_decoder:
        from mapper.segment import SamBoxSegmenter

        sam = SamBoxSegmenter(args.sam_encoder, args.sam_decoder)
    masks = bench_masks(logs, args, sam)
    options = GRID[masks["chosen"]]
    detector = bench_detector(logs, args, options)
    builds = {}
    if args.build_scenes:
        from mapper.sim import simulate_log

        build_logs = {}
        for scene in args.build_scenes:
            pth = args.work / f"{scene}_{args.build_frames}_{args.width}x{args.height}.mcap"
            if not pth.exists():
                simulate_log(scene, pth, frames=args.build_frames, width=args.width, height=args.height, seed=0,
                             progress=False)
            build_logs[scene] = pth
        builds = bench_build(build_logs, args, options)
    if args.pictures:
        detection_picture(REPO / "docs" / "images" / "detect_sunrgbd4.png")
    md = report(args, masks, detector, builds)
    print(md)
    if not args.no_write:
        from bench._results import write_section

        write_section("bench_segment", md)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
