"""Cluttered counters on synthetic scenes: small objects by size and resolution, touching neighbours of one class,
tall furniture, near-neighbour classes (issue 19), through the build's semantic half and the real query engine.

    python -m bench.bench_clutter_synth              # 3 tuning rooms + 2 held back, at 160x120 and 320x240

Each room (mapper.testing.fuse_scene, seeded): four kitchen cabinets side by side against a wall (their tops the
counter), small things on it (4-15 cm: mug, apple, salt shaker, ...) and a toaster beside a toaster oven, three
stools touching in a row, a fridge and a wardrobe; the room is turned 0-40 degrees off the map's axes. A person's
camera path: 1.45-1.65 m high, walking along the counter 0.9-2.6 m from it and looking down at it, then around the
room; SLAM-like pose error (1 cm, 0.3 degrees) per keyframe and Kinect-like depth noise. Gaussians are the
back-projected keyframe pixels (3 cm cells): this measures segmentation-to-box, not SLAM. Masks are the scene's
perfect instance masks (the annotations backend). Every label is queried once; P / R / IoU per CONTRACT.md section 4
(IoU >= 0.25 is a hit), pooled by the size of the queried objects (small < 15 cm, large > 1 m, medium between) and
for the labels with several touching instances. Side by side on the same maps: the query with the old 30-pixel mask
floor. Rooms 0-2 are the ones looked at while changing code; rooms 10-11 are held back and only reported.
"""
from __future__ import annotations

import argparse
import os
import platform
import sys
import tempfile
import time
from dataclasses import replace
from pathlib import Path

import numpy as np

from bench._results import load_average

TUNE, HELD_BACK = (0, 1, 2), (10, 11)
SMALL = [("mug", 0.09, 0.09, 0.10), ("apple", 0.08, 0.08, 0.08), ("salt shaker", 0.04, 0.04, 0.09),
         ("remote control", 0.15, 0.05, 0.03), ("cup", 0.07, 0.07, 0.09), ("bowl", 0.14, 0.14, 0.06),
         ("phone", 0.07, 0.14, 0.01), ("kettle", 0.15, 0.14, 0.14)]


def make_room(seed: int):
    from mapper.testing import fuse_scene as S

    rng = np.random.default_rng(seed)
    shapes = [S.box(1 + i, "kitchen cabinet", (-1.2 + 0.6 * i, 2.4, 0.0), (-0.6 + 0.6 * i, 3.0, 0.9)) for i in range(4)]
    shapes += [S.box(10 + i, "stool", (-0.9 + 0.38 * i, 1.7, 0.0), (-0.52 + 0.38 * i, 2.08, 0.65)) for i in range(3)]
    shapes += [S.box(20, "fridge", (1.3, 2.3, 0.0), (2.0, 3.0, 1.8)), S.box(21, "wardrobe", (-2.8, 1.0, 0.0), (-2.2, 2.2, 2.0))]
    # On the counter: a toaster beside a toaster oven, then small things in free slots along it.
    shapes += [S.box(30, "toaster", (-1.1, 2.6, 0.9), (-0.82, 2.76, 1.1)),
               S.box(31, "toaster oven", (-0.74, 2.5, 0.9), (-0.3, 2.85, 1.15))]
    picks = rng.choice(len(SMALL), 5, replace=False)
    slots = np.linspace(-0.15, 1.05, 5)
    for n, (j, x) in enumerate(zip(picks, slots)):
        label, sx, sy, sz = SMALL[j]
        x0, y0 = x + rng.uniform(-0.05, 0.05), rng.uniform(2.45, 2.9 - sy)
        shapes.append(S.box(40 + n, label, (x0, y0, 0.9), (x0 + sx, y0 + sy, 0.9 + sz)))
    scene = S.Scene(shapes, room_min=(-3.0, -1.0, 0.0), room_max=(2.2, 3.0, 2.6))
    return scene, S.yaw(float(rng.uniform(0, 40)))


def person_path(seed: int, n_counter: int = 14, n_around: int = 6) -> list[np.ndarray]:
    from mapstore import look_at

    rng = np.random.default_rng(seed + 1000)
    poses = []
    for x in np.linspace(-1.3, 1.6, n_counter):
        d = rng.uniform(0.9, 2.6)
        eye = np.array([x, 2.4 - d, rng.uniform(1.45, 1.65)])
        poses.append(look_at(eye, (x + rng.uniform(-0.2, 0.2), 2.7, rng.uniform(0.6, 1.0))))
    for a in np.linspace(-2.6, 0.3, n_around):
        eye = np.array([rng.uniform(-1.0, 0.5), rng.uniform(0.0, 0.6), 1.55])
        poses.append(look_at(eye, eye + np.array([np.cos(a), np.sin(a), -0.45])))
    return poses


def size_class(lo, hi) -> str:
    ext = float(np.max(np.asarray(hi) - np.asarray(lo)))
    return "small" if ext < 0.15 else "large" if ext > 1.0 else "medium"


def run_room(seed: int, width: int, embedder, work: Path) -> dict:
    from mapper.segment import make_segmenter
    from mapper.sim import intrinsics_for
    from mapper.testing import fuse_scene as S
    from mapstore import open_map
    from queryd import EngineConfig, QueryEngine
    from queryd._eval import score_query

    scene, world_from_scene = make_room(seed)
    intr = intrinsics_for(width=width, height=width * 3 // 4)
    path, sem, _ = S.build_fused_map(work / f"room{seed}-{width}", scene, intr, person_path(seed), embedder=embedder,
                                     world_from_scene=world_from_scene, pose_error=(0.01, 0.3), seed=seed)
    gt = S.world_gt_boxes(scene, world_from_scene)
    seg = make_segmenter("annotations", {"match_threshold": 0.45}, embedder=embedder)
    out = {}
    for variant, cfg in (("now", EngineConfig()), ("mask floor 30 px", EngineConfig(min_mask_pixels=30))):
        eng = QueryEngine(open_map(path), embedder=embedder, segmenter=seg, config=cfg, plan=False)
        rows = []
        for label in sorted(set(scene.labels.values())):
            targets = [gt[i] for i, l in scene.labels.items() if l == label]
            hits = eng.localize(label, max_results=10).objects
            tp, p, r, iou = score_query([(h.bbox_min, h.bbox_max) for h in hits], targets)
            rows.append({"label": label, "n": len(targets), "returned": len(hits), "tp": tp, "iou": iou,
                         "size": size_class(*targets[0]), "group": len(targets) > 1})
        eng.close()
        out[variant] = rows
    return out


def pooled(rows: list[dict]) -> tuple[float, float, float, int]:
    ret = sum(r["returned"] for r in rows)
    n = sum(r["n"] for r in rows)
    tp = sum(r["tp"] for r in rows)
    return (tp / ret if ret else 0.0, tp / n if n else 0.0, float(np.mean([r["iou"] for r in rows])) if rows else 0.0,
            len(rows))


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--widths", default="160,320")
    ap.add_argument("--no-write", action="store_true")
    args = ap.parse_args(argv)
    from mapper.embed import make_embedder

    embedder = make_embedder("minilm")
    t0 = time.perf_counter()
    results: dict = {}
    with tempfile.TemporaryDirectory(prefix="goslam-clutter-") as tmp:
        for width in map(int, args.widths.split(",")):
            for split, seeds in (("tune", TUNE), ("held back", HELD_BACK)):
                for seed in seeds:
                    for variant, rows in run_room(seed, width, embedder, Path(tmp)).items():
                        results.setdefault((width, split, variant), []).extend(rows)
                    print(f"room {seed} at {width} px done ({time.perf_counter() - t0:.0f} s)", flush=True)
    groups = [("all", lambda r: True), ("small < 15 cm", lambda r: r["size"] == "small"),
              ("medium", lambda r: r["size"] == "medium"), ("large > 1 m", lambda r: r["size"] == "large"),
              ("same-class groups", lambda r: r["group"])]
    lines = ["## synthetic cluttered counters (`python -m bench.bench_clutter_synth`)", "",
             f"Machine: {platform.machine()}, {os.cpu_count()} CPUs (shared), load average {load_average()}, Python "
             f"{platform.python_version()}; {time.perf_counter() - t0:.0f} s. Rooms of bench/bench_clutter_synth.py "
             "(docstring): perfect instance masks, back-projected Gaussians, pose error 1 cm / 0.3 deg, rooms turned "
             "off the axes. P / R / IoU pooled over the queries of each kind (queries, in brackets); rooms 0-2 tune, "
             "10-11 held back. `mask floor 30 px` is the query's old minimum mask size, on the same maps.", "",
             "| resolution | split | query | " + " | ".join(g for g, _ in groups) + " |",
             "|---|---|---|" + "---|" * len(groups)]
    for (width, split, variant), rows in sorted(results.items(), key=lambda kv: (kv[0][0], kv[0][1] != "tune", kv[0][2] != "now")):
        cells = []
        for _, keep in groups:
            p, r, iou, n = pooled([x for x in rows if keep(x)])
            cells.append(f"{p:.2f} / {r:.2f} / {iou:.2f} ({n})")
        lines.append(f"| {width}x{width * 3 // 4} | {split} | {variant} | " + " | ".join(cells) + " |")
    missed = sorted({(w, r["label"]) for (w, s, v), rows in results.items() if v == "now" for r in rows if r["tp"] < r["n"]})
    lines += ["", "Missed (resolution, label; any room, `now`): " + (", ".join(f"{w} px {l}" for w, l in missed) or "none")]
    text = "\n".join(lines)
    print(text)
    if not args.no_write:
        from bench._results import write_section

        write_section("bench_clutter_synth", text)
    return 0


if __name__ == "__main__":
    sys.exit(main())
