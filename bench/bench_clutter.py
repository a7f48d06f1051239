"""Queries on the cluttered rooms (issue 19): simulate -> `mapper build --preset accurate --poses slam` (annotations
segmenter) -> the go-slam query of every seen object, scored per CONTRACT.md section 4, split by object size, for
groups of one class, and for the held-back room apart.

    python -m bench.bench_clutter [--scenes kitchen,openoffice,apartment] [--res 160x120,320x240] [--frames 300]
                                  [--runs kitchen@160x120,openoffice@160x120,apartment@160x120,kitchen@320x240]
                                  [--min-px 200] [--dir DIR] [--reuse] [--jobs 2] [--note TEXT] [--no-write]

Seen objects: those covering >= --min-px pixels (the same count at every resolution, so a higher resolution sees
more small objects) in some frame of the log's instance images. The query set per room: one query per distinct
label of the seen objects, its text the label (everyday names), its targets the seen objects of that label; plus
ABSENT probes (things not in the room, which should get no box). Size classes by the ground-truth box's largest
side: small < 15 cm, large > 1 m, medium between. A group query is one whose label has >= 2 seen objects.
`apartment` is held back: nothing is tuned on it; it is reported in its own rows. Every target whose best box has
IoU < 0.5 is listed with a reason (module `reason`). Writes the `bench_clutter` section of RESULTS.md; every query,
target (pixels, IoU, reason) and probe is kept in DIR/ROOM_WxH.evalN.json. A 300-frame `accurate` build of one room
took 30-34 min with three at a time on the loaded shared cores (load 14-35).
"""
from __future__ import annotations

import argparse
import json
import os
import platform
import re
import subprocess
import sys
import time
from pathlib import Path

import numpy as np

from bench._results import load_average

HELD_BACK = ("apartment",)
SMALL_M, LARGE_M = 0.15, 1.0
ABSENT = {
    "kitchen": ("bathtub", "piano", "bicycle", "washing machine", "office chair"),
    "openoffice": ("bathtub", "bed", "refrigerator", "toaster", "guitar"),
    "apartment": ("bathtub", "piano", "bicycle", "office chair", "whiteboard"),
}


def _py(*args: str, env=None) -> subprocess.CompletedProcess:
    return subprocess.run([sys.executable, "-m", *args], capture_output=True, text=True, env=env)


def size_class(extent_m: float) -> str:
    return "small" if extent_m < SMALL_M else ("large" if extent_m > LARGE_M else "medium")


def seen_pixels(log: Path) -> dict[int, int]:
    """Ground-truth id -> the most pixels it covers in any one frame of the log's instance images."""
    from mapper.ingest import LogReader

    best: dict[int, int] = {}
    for f in LogReader(log).frames():
        ids, counts = np.unique(f.instances, return_counts=True)
        for i, c in zip(ids.tolist(), counts.tolist()):
            if i:
                best[i] = max(best.get(i, 0), c)
    return best


def _inter(a_min, a_max, b_min, b_max) -> float:
    return float(np.prod(np.clip(np.minimum(a_max, b_max) - np.maximum(a_min, b_min), 0, None)))


def _vol(lo, hi) -> float:
    return float(np.prod(np.clip(np.asarray(hi) - np.asarray(lo), 0, None)))


def greedy_matches(ious: np.ndarray, thr: float) -> dict[int, int]:
    """target index -> returned index of the contract's greedy matching (highest IoU first, IoU >= thr)."""
    out: dict[int, int] = {}
    used = set()
    for flat in np.argsort(-ious, axis=None, kind="stable"):
        i, j = divmod(int(flat), ious.shape[1])
        if ious[i, j] < thr:
            break
        if i in used or j in out:
            continue
        used.add(i)
        out[j] = i
    return out


def reason(target, returned, map_objects, gt, *, small: bool) -> str:
    """Why a target's best box is poor, by kind: 'too small' / 'missing' (no map object near it), 'not returned'
    (the query returned nothing), 'query box worse than the map's' (a map object boxes it better than any box the
    query returned: lost in the query's re-segmentation or in the class step), 'merged with <label>' (the best box
    holds most of another object), 'split' (two or more map objects each inside the target), 'seen in part' (the
    best box lies inside the target and covers little of it: its top missing, or one face seen and the depth
    missing), 'box too large', else 'offset'."""
    from queryd._eval import box_iou

    t_lo, t_hi = np.asarray(target.min), np.asarray(target.max)
    touching = [o for o in map_objects if _inter(o.bbox_min, o.bbox_max, t_lo, t_hi) > 0.05 * _vol(t_lo, t_hi)]
    if not touching:
        return "too small (not in the map)" if small else "missing from the map"
    if returned:
        r = max(returned, key=lambda b: box_iou(b[0], b[1], t_lo, t_hi))
    else:
        return "not returned (query)"
    best_map = max(touching, key=lambda o: box_iou(o.bbox_min, o.bbox_max, t_lo, t_hi))
    if box_iou(r[0], r[1], t_lo, t_hi) + 0.1 < box_iou(best_map.bbox_min, best_map.bbox_max, t_lo, t_hi):
        return "query box worse than the map's"
    inter = _inter(r[0], r[1], t_lo, t_hi)
    for o in gt:
        if int(o.id) == int(target.id):
            continue
        if _inter(r[0], r[1], o.min, o.max) > 0.5 * _vol(o.min, o.max) and _vol(o.min, o.max) > 0.05 * _vol(*r):
            return f"merged with neighbour ({o.label})"
    inside = [o for o in touching
              if _inter(o.bbox_min, o.bbox_max, t_lo, t_hi) > 0.5 * _vol(o.bbox_min, o.bbox_max)]
    if len(inside) >= 2 and box_iou(r[0], r[1], t_lo, t_hi) < 0.6:
        return "split"
    if inter > 0.7 * _vol(*r) and inter < 0.6 * _vol(t_lo, t_hi):
        # which part is missing: the top (a tall thing seen below its top) or the depth (one face seen)
        z_cover = (min(r[1][2], t_hi[2]) - max(r[0][2], t_lo[2])) / max(t_hi[2] - t_lo[2], 1e-9)
        return "seen in part (top missing)" if z_cover < 0.8 else "seen in part (one face, depth missing)"
    if inter > 0.7 * _vol(t_lo, t_hi) and inter < 0.6 * _vol(*r):
        return "box too large"
    if t_hi[2] - t_lo[2] < 0.05:
        return "offset (thin: the box off in height)"
    return "offset"


def evaluate_scene(map_dir: Path, log: Path, scene: str, *, min_px: int) -> dict:
    """Per query and per target scores of one map (module doc)."""
    from mapper.ingest import LogReader
    from queryd._engine import QueryEngine
    from queryd._eval import IOU_TP, box_iou, score_query

    gt = LogReader(log).ground_truth_objects()
    px = seen_pixels(log)
    seen = [o for o in gt if px.get(int(o.id), 0) >= min_px]
    ext = {int(o.id): float(np.max(np.asarray(o.max) - np.asarray(o.min))) for o in gt}
    by_label: dict[str, list] = {}
    for o in seen:
        by_label.setdefault(o.label, []).append(o)
    engine = QueryEngine.from_map_dir(map_dir, plan=False)
    objects = engine.map.objects
    queries, targets_out = [], []
    for label, objs in sorted(by_label.items()):
        loc = engine.localize(label, max_results=20)
        ret = [(np.asarray(h.bbox_min), np.asarray(h.bbox_max)) for h in loc.objects]
        tboxes = [(np.asarray(o.min), np.asarray(o.max)) for o in objs]
        # a box on an object of this label that the camera saw too little of to be a target is right, not a false
        # positive: it is left out of the scoring (counted in `ignored`)
        seen_ids = {int(o.id) for o in objs}
        unseen = [(np.asarray(o.min), np.asarray(o.max)) for o in gt
                  if o.label == label and int(o.id) not in seen_ids]
        keep = [b for b in ret if not unseen or max(box_iou(*b, *u) for u in unseen) < IOU_TP
                or max(box_iou(*b, *u) for u in unseen) <= max(box_iou(*b, *t) for t in tboxes)]
        ignored, ret = len(ret) - len(keep), keep
        tp, p, r, iou = score_query(ret, tboxes)
        ious = np.array([[box_iou(*a, *b) for b in tboxes] for a in ret]).reshape(len(ret), len(tboxes))
        matched = greedy_matches(ious, IOU_TP)
        cls = size_class(float(np.median([ext[int(o.id)] for o in objs])))
        queries.append({"text": label, "targets": len(objs), "returned": len(ret), "ignored": ignored, "tp": tp,
                        "precision": p,
                        "recall": r, "iou": iou, "size": cls, "group": len(objs) >= 2,
                        "classes": list(loc.classes), "verdict": loc.verdict})
        for j, o in enumerate(objs):
            best = float(ious[:, j].max()) if len(ret) else 0.0
            small = ext[int(o.id)] < SMALL_M
            targets_out.append({"id": int(o.id), "label": o.label, "extent_m": round(ext[int(o.id)], 3),
                                "size": size_class(ext[int(o.id)]), "pixels": px.get(int(o.id), 0),
                                "iou": best, "found": j in matched,
                                "reason": "" if best >= 0.5 else reason(o, ret, objects, gt, small=small)})
    absent = []
    for text in ABSENT.get(scene, ()):
        loc = engine.localize(text, max_results=20)
        absent.append({"text": text, "returned": len(loc.objects), "verdict": loc.verdict,
                       "classes": list(loc.classes)})
    small_all = [o for o in gt if ext[int(o.id)] < SMALL_M]
    return {"scene": scene, "map": str(map_dir), "log": str(log), "objects": len(gt), "seen": len(seen),
            "small": len(small_all), "small_seen": sum(1 for o in small_all if px.get(int(o.id), 0) >= min_px),
            "map_objects": len(objects), "metrics": dict(engine.map.metrics), "queries": queries,
            "targets": targets_out, "absent": absent}


def _mean(rows, key):
    return float(np.mean([r[key] for r in rows])) if rows else float("nan")


def _prf(rows) -> str:
    if not rows:
        return "- (0)"
    return f"{_mean(rows, 'precision'):.2f} / {_mean(rows, 'recall'):.2f} / {_mean(rows, 'iou'):.2f} ({len(rows)})"


def _git_rev() -> str:
    r = subprocess.run(["git", "rev-parse", "--short", "HEAD"], capture_output=True, text=True,
                       cwd=Path(__file__).resolve().parent)
    return r.stdout.strip() or "unknown"


def _current_presets() -> str:
    """The go-slam row of bench_build_accurate (the current presets, same preset and poses) from RESULTS.md."""
    from bench._results import RESULTS

    text = RESULTS.read_text() if RESULTS.exists() else ""
    sec = re.search(r"<!-- bench_build_accurate -->(.*?)<!-- /bench_build_accurate -->", text, re.S)
    if not sec:
        return "(bench_build_accurate has not been run)"
    head = re.search(r"^\| method \|.*$", sec.group(1), re.M)
    row = re.search(r"^\| go-slam \|.*$", sec.group(1), re.M)
    if not (head and row):
        return "(bench_build_accurate has no go-slam row)"
    cells = [c.strip() for c in row.group(0).strip("|").split("|")][1:]
    names = [c.strip() for c in head.group(0).strip("|").split("|")][1:]
    return ", ".join(f"{names[k].rsplit(' ', 1)[0]} {cells[k]} / {cells[k + 1]} / {cells[k + 2]}"
                     for k in range(0, len(cells) - 2, 3))


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--scenes", default="kitchen,openoffice,apartment")
    ap.add_argument("--res", default="160x120", help="comma-separated WxH list (320x240 finds the small objects)")
    ap.add_argument("--runs", default="", help="ROOM@WxH,... to build and score instead of every scene at every "
                    "--res (kitchen@160x120,kitchen@320x240: one room at the resolution that finds its small objects)")
    ap.add_argument("--frames", type=int, default=300)
    ap.add_argument("--min-px", type=int, default=200, help="pixels an object must cover in some frame to be seen")
    ap.add_argument("--dir", type=Path, default=Path("/tmp/goslam-bench-clutter"))
    ap.add_argument("--jobs", type=int, default=1, help="builds at a time (each single-threaded when > 1)")
    ap.add_argument("--reuse", action="store_true", help="keep logs, maps and scores already in DIR")
    ap.add_argument("--seen-res", default="160x120,320x240",
                    help="resolutions at which to count the seen small objects (logs only, no builds)")
    ap.add_argument("--note", default="", help="what the code under test is (printed in the section)")
    ap.add_argument("--no-write", action="store_true")
    args = ap.parse_args(argv)
    args.dir.mkdir(parents=True, exist_ok=True)
    runs = [(s, tuple(int(v) for v in r.split("x"))) for r in args.res.split(",") for s in args.scenes.split(",")]
    if args.runs:
        runs = [(s, tuple(int(v) for v in r.split("x"))) for s, r in (x.split("@") for x in args.runs.split(","))]
        args.res = ",".join(dict.fromkeys(f"{wh[0]}x{wh[1]}" for _, wh in runs))
        args.scenes = ",".join(dict.fromkeys(s for s, _ in runs))
    env = dict(os.environ, **({"OMP_NUM_THREADS": "1", "MKL_NUM_THREADS": "1"} if args.jobs > 1 else {}))
    stem = lambda s, wh: args.dir / f"{s}_{wh[0]}x{wh[1]}"
    load0 = load_average()
    for s, wh in runs:
        log = stem(s, wh).with_suffix(".mcap")
        if not (args.reuse and log.exists()):
            r = _py("mapper.cli", "simulate", "--scene", s, "--frames", str(args.frames), "--width", str(wh[0]),
                    "--height", str(wh[1]), "--out", str(log), "--json")
            if r.returncode:
                print(r.stderr, file=sys.stderr)
                return 1
    seen_rows = []
    for s in args.scenes.split(","):
        for r in args.seen_res.split(","):
            wh = tuple(int(v) for v in r.split("x"))
            log = stem(s, wh).with_suffix(".mcap")
            if not log.exists():
                p = _py("mapper.cli", "simulate", "--scene", s, "--frames", str(args.frames), "--width",
                        str(wh[0]), "--height", str(wh[1]), "--out", str(log), "--json")
                if p.returncode:
                    print(p.stderr, file=sys.stderr)
                    return 1
            seen_rows.append((s, r, *seen_counts(log, args.min_px)))
    todo = [(s, wh) for s, wh in runs if not (args.reuse and stem(s, wh).with_suffix(".map").exists())]
    build_s: dict[tuple, float] = {}
    for i in range(0, len(todo), args.jobs):
        batch = todo[i:i + args.jobs]
        t0 = time.perf_counter()
        procs = {k: subprocess.Popen(
            [sys.executable, "-m", "mapper.cli", "build", str(stem(*k).with_suffix(".mcap")), "--out",
             str(stem(*k).with_suffix(".map")), "--preset", "accurate", "--poses", "slam", "--segmenter",
             "annotations", "--json"], env=env, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True)
            for k in batch}
        for k, p in procs.items():
            _, err = p.communicate()
            if p.returncode:
                print(err, file=sys.stderr)
                return 1
            build_s[k] = time.perf_counter() - t0
            print(f"built {stem(*k).name} in {build_s[k]:.0f} s", flush=True)
    results = []
    for s, wh in runs:
        cache = stem(s, wh).with_suffix(f".eval{args.min_px}.json")
        if args.reuse and cache.exists() and (s, wh) not in build_s:
            res = json.loads(cache.read_text())
        else:
            res = evaluate_scene(stem(s, wh).with_suffix(".map"), stem(s, wh).with_suffix(".mcap"), s,
                                 min_px=args.min_px)
            cache.write_text(json.dumps(res))
        res["res"] = f"{wh[0]}x{wh[1]}"
        res["build_s"] = build_s.get((s, wh))
        results.append(res)
        q = res["queries"]
        print(s, res["res"], f"seen {res['seen']}/{res['objects']}", "P/R/IoU", _prf(q), flush=True)
    text = report(results, args=args, load=(load0, load_average()), seen_rows=seen_rows)
    print(text)
    if not args.no_write:
        from bench._results import write_section

        write_section("bench_clutter", text)
    return 0


def seen_counts(log: Path, min_px: int) -> tuple[int, int, int, int]:
    """(objects, seen, small objects, small seen) of a log at its own resolution."""
    from mapper.ingest import LogReader

    gt = LogReader(log).ground_truth_objects()
    px = seen_pixels(log)
    small = [o for o in gt if float(np.max(np.asarray(o.max) - np.asarray(o.min))) < SMALL_M]
    return (len(gt), sum(px.get(int(o.id), 0) >= min_px for o in gt), len(small),
            sum(px.get(int(o.id), 0) >= min_px for o in small))


def report(results: list[dict], *, args, load, seen_rows=()) -> str:
    built = {x["res"] for x in results}
    split = lambda s: "held back" if s in HELD_BACK else "tuned on"
    lines = [f"## Queries on the cluttered rooms (`python -m bench.bench_clutter "
             f"{'--runs ' + args.runs if args.runs else '--res ' + args.res}"
             f"{' --jobs ' + str(args.jobs) if args.jobs > 1 else ''}`)", "",
             f"Machine: {platform.machine()}, {os.cpu_count()} CPUs (shared; load average "
             f"{load[0]} at the start, {load[1]} at the end), Python {platform.python_version()}. "
             f"Simulated cluttered rooms (`mapper simulate --scene S`, the person's walk), {args.frames} frames, "
             "`mapper build --preset accurate --poses slam --segmenter annotations`, the go-slam query "
             "(`QueryEngine.localize`, up to 20 boxes). Seen: an object covering >= "
             f"{args.min_px} pixels in some frame (the same count at every resolution). One query per seen label "
             "(text = the label, targets = its seen objects), scored per CONTRACT.md section 4 (P / R / IoU, mean "
             "over queries, count in brackets); a returned box on an object of the label seen below the pixel "
             "count is left out (neither true nor false). Size by the ground-truth box's largest side: small < 15 "
             "cm, large > 1 m. Groups: labels with >= 2 seen objects. `apartment` is held back (never tuned on).", "",
             f"Code under test: {_git_rev()}{'; ' + args.note if args.note else ''}. Resolutions without maps in "
             f"this run: {', '.join(r for r in args.seen_res.split(',') if r not in built) or 'none'} "
             "(seen counts from their logs only).", "",
             f"Current presets, same preset and poses (`bench_build_accurate`, go-slam P / R / IoU): "
             f"{_current_presets()}.", "",
             "| room | split | res | objects | seen | small seen / all | ATE cm | map objects | P / R / IoU "
             "(queries) | absent probes with no box |",
             "|---|---|---|---:|---:|---:|---:|---:|---|---|"]
    for r in results:
        ab = r["absent"]
        ok = sum(a["returned"] == 0 for a in ab)
        ate = r["metrics"].get("ate_rmse_cm")
        lines.append(f"| {r['scene']} | {split(r['scene'])} | {r['res']} | {r['objects']} | {r['seen']} | "
                     f"{r['small_seen']} / {r['small']} | {'-' if ate is None else f'{ate:.2f}'} | "
                     f"{r['map_objects']} | {_prf(r['queries'])} | {ok} of {len(ab)} |")
    if seen_rows:
        lines += ["", f"Seen (>= {args.min_px} px in some frame) by resolution, from the logs alone:", "",
                  "| room | res | seen / objects | small seen / small |", "|---|---|---:|---:|"]
        lines += [f"| {s} | {r} | {n_seen} / {n} | {s_seen} / {n_small} |"
                  for s, r, n, n_seen, n_small, s_seen in seen_rows]
    lines += ["", "By size class and for groups of one class (P / R / IoU (queries)):", "",
              "| room | res | all | small | medium | large | groups (>= 2 of a label) |",
              "|---|---|---|---|---|---|---|"]
    for r in results:
        q = r["queries"]
        lines.append(f"| {r['scene']} | {r['res']} | {_prf(q)} | " + " | ".join(
            _prf([x for x in q if x["size"] == c]) for c in ("small", "medium", "large"))
            + f" | {_prf([x for x in q if x['group']])} |")
    for group, name in ((lambda s: s not in HELD_BACK, "tuned-on rooms"), (lambda s: s in HELD_BACK, "held back")):
        for res in sorted({r["res"] for r in results}):
            rs = [r for r in results if group(r["scene"]) and r["res"] == res]
            if rs:
                q = [x for r in rs for x in r["queries"]]
                lines.append(f"| all {name} | {res} | {_prf(q)} | " + " | ".join(
                    _prf([x for x in q if x["size"] == c]) for c in ("small", "medium", "large"))
                    + f" | {_prf([x for x in q if x['group']])} |")
    lines += ["", "Objects (targets) by size: found (a true positive) / seen, and mean best IoU:", "",
              "| room | res | small | medium | large |", "|---|---|---|---|---|"]
    for r in results:
        cells = []
        for c in ("small", "medium", "large"):
            t = [x for x in r["targets"] if x["size"] == c]
            cells.append(f"{sum(x['found'] for x in t)} / {len(t)}, {_mean(t, 'iou'):.2f}" if t else "-")
        lines.append(f"| {r['scene']} | {r['res']} | " + " | ".join(cells) + " |")
    lines += ["", "Why targets get a poor box (IoU < 0.5), count by reason:", ""]
    for r in results:
        bad = [x for x in r["targets"] if x["reason"]]
        counts: dict[str, int] = {}
        for x in bad:
            k = x["reason"].split(" (")[0] if x["reason"].startswith(("merged", "too small")) else x["reason"]
            counts[k] = counts.get(k, 0) + 1
        lines.append(f"- {r['scene']} {r['res']}: " + (", ".join(f"{k} {v}" for k, v in
                                                                  sorted(counts.items(), key=lambda kv: -kv[1]))
                                                       or "none"))
    lines += ["", "The worst targets by IoU (label, largest side, most pixels in a frame, IoU, reason):", ""]
    for r in results:
        worst = sorted(r["targets"], key=lambda x: x["iou"])[:12]
        lines.append(f"- {r['scene']} {r['res']}: " + "; ".join(
            f"{x['label']} #{x['id']} ({x['extent_m'] * 100:.0f} cm, {x['pixels']} px) {x['iou']:.2f} "
            f"{x['reason'] or 'ok'}" for x in worst))
    lines += ["", "Absent probes (returned boxes, verdict, matched classes):", ""]
    for r in results:
        lines.append(f"- {r['scene']} {r['res']}: " + "; ".join(
            f"{a['text']}: {a['returned']} ({a['verdict']}{', ' + ', '.join(a['classes']) if a['classes'] else ''})"
            for a in r["absent"]))
    lines += ["", "Near neighbours and groups (text: returned / targets, TP, IoU, classes matched):", ""]
    for r in results:
        picks = [x for x in r["queries"] if x["group"] or x["text"] in NEAR]
        lines.append(f"- {r['scene']} {r['res']}: " + "; ".join(
            f"{x['text']}: {x['returned']}/{x['targets']}"
            f"{' (+' + str(x['ignored']) + ' on objects seen too little)' if x.get('ignored') else ''}, "
            f"TP {x['tp']}, IoU {x['iou']:.2f} "
            f"[{', '.join(x['classes'])}]" for x in picks))
    return "\n".join(lines)


NEAR = ("toaster", "toaster oven", "microwave", "coffee table", "side table", "nightstand", "table", "chair",
        "office chair", "wall cabinet", "kitchen cabinet", "cabinet", "filing cabinet", "couch", "armchair")


if __name__ == "__main__":
    sys.exit(main())
