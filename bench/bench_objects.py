"""Object fusion benchmark: detections -> 3D objects and per-Gaussian ids, scored against ground truth.

    python -m bench.bench_objects                       # short: 3 simulated scenes, 120 frames at 160x120
    python -m bench.bench_objects --frames 600 --width 320 --height 240 --stride 10   # fuller run
    python -m bench.bench_objects --source synthetic    # the numpy box scenes of mapper.testing.fuse_scene
    python -m bench.bench_objects --scale-splats 500000 # also time finalize with that many Gaussians

Poses are the log's ground truth (`--poses log` equivalent) and detections come from the annotations backend.
The Gaussian map is a stand-in: keyframe depth back-projected and thinned to one point per --splat-cell-m cell
(what SplaTAM-style densification yields), each carrying the instance id of the pixel it came from, which is the
ground truth for "Gaussians on an object's surface".

Targets (the issue): >= 95% of GT objects seen with >= 200 px in some keyframe become a map object with the right
label; no GT object split into more than two ids; >= 90% of Gaussians on an object's surface carry its id.
Ground truth: /groundtruth/objects (boxes) and the instance images of the log (read via mapper.ingest.LogReader).
"""
from __future__ import annotations

import argparse
import json
import platform
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

from mapper.fuse import FuseConfig, ObjectFuser
from mapper.testing import fuse_scene as S

MIN_VISIBLE_PX = 200


def _iou(amin, amax, bmin, bmax) -> float:
    amin, amax, bmin, bmax = (np.asarray(x, float) for x in (amin, amax, bmin, bmax))
    inter = np.clip(np.minimum(amax, bmax) - np.maximum(amin, bmin), 0, None).prod()
    union = np.prod(amax - amin) + np.prod(bmax - bmin) - inter
    return float(inter / union) if union > 0 else 0.0


_EMBEDDERS: dict = {}


def _embedder(args):
    """The text embedder fusion compares labels with (as `mapper build` passes it), or None."""
    if not args.embedder:
        return None
    if args.embedder not in _EMBEDDERS:
        from mapper.embed import make_embedder

        _EMBEDDERS[args.embedder] = make_embedder(args.embedder)
    return _EMBEDDERS[args.embedder]


def _sim_keyframes(scene: str, args, workdir: Path):
    """Yields (keyframe_id, detections, depth, pose, instances) from a simulated log; returns GT via the reader."""
    from mapper.ingest import LogReader
    from mapper.segment import AnnotationsSegmenter
    from mapper.sim import simulate_log

    log = workdir / f"{scene}.mcap"
    if not log.exists():
        simulate_log(scene, log, frames=args.frames, width=args.width, height=args.height, seed=args.seed,
                     depth_noise=not args.no_depth_noise, progress=False)
    reader = LogReader(log)
    seg = AnnotationsSegmenter()
    gt = {o.id: (o.label, np.asarray(o.min, float), np.asarray(o.max, float)) for o in reader.ground_truth_objects()}

    def frames():
        for f in reader.frames(stride=args.stride):
            dets = seg.segment(f.rgb, depth_m=f.depth_m, instances=f.instances, labels=f.labels)
            yield f.index, dets, f.depth_m, f.world_from_camera, f.instances

    return reader.intrinsics, gt, frames()


def _synthetic_keyframes(scene: str, args):
    sc = S.make_scene(scene, seed=args.seed)
    k = S.SynthIntrinsics(args.width * 0.8, args.width * 0.8, (args.width - 1) / 2, (args.height - 1) / 2,
                          args.width, args.height)
    rng = np.random.default_rng(args.seed)
    n = max(2, args.frames // args.stride)
    poses = S.orbit_poses(n, center=(0.0, 0.0, 0.6), radius=2.2, height=1.5)
    gt = {i: (sc.labels[i], lo, hi) for i, (lo, hi) in sc.gt_boxes().items()}

    def frames():
        for i, pose in enumerate(poses):
            depth, inst = S.render(sc, k, pose)
            sensed = depth if args.no_depth_noise else S.add_depth_noise(depth, rng)
            yield i, S.detections_from_instances(inst, sc.labels, min_pixels=20, bleed_px=1), sensed, pose, inst

    return k, gt, frames()


def evaluate_scene(scene: str, args, workdir: Path) -> dict:
    if args.source == "sim":
        intrinsics, gt, frames = _sim_keyframes(scene, args, workdir)
    else:
        intrinsics, gt, frames = _synthetic_keyframes(scene, args)
    fuser = ObjectFuser(intrinsics, config=FuseConfig(), embedder=_embedder(args))
    pts, ids = [], []
    max_px: dict[int, int] = {}
    t_add = 0.0
    n_kf = 0
    for kf, dets, depth, pose, inst in frames:
        t0 = time.process_time()
        fuser.add_keyframe(kf, dets, depth, pose)
        t_add += time.process_time() - t0
        n_kf += 1
        counts = np.bincount(inst.ravel().astype(np.int64))
        for i in np.nonzero(counts)[0]:
            if i:
                max_px[int(i)] = max(max_px.get(int(i), 0), int(counts[i]))
        p, g = S.surface_points(depth, inst, intrinsics, pose, stride=1)
        pts.append(p)
        ids.append(g)
    means, gt_of_splat = S.voxel_downsample(np.concatenate(pts), np.concatenate(ids), args.splat_cell_m)
    t0 = time.process_time()
    result = fuser.finalize(means)
    t_fin = time.process_time() - t0

    out = dict(scene=scene, keyframes=n_kf, splats=int(len(means)), add_ms_per_kf=1000 * t_add / max(n_kf, 1),
               finalize_s=t_fin, vote_memory_mb=result.stats["vote_memory_bytes"] / 1e6)
    objects = [(o.id, o.label, o.bbox_min, o.bbox_max) for o in result.objects]
    out.update(_score(gt, max_px, objects, result.splat_object_ids, gt_of_splat))
    return out


def _score(gt: dict, max_px: dict, objects, sid: np.ndarray, gt_of_splat: np.ndarray) -> dict:
    """Targets and diagnostics of one scene. objects: (id, label, bbox_min, bbox_max); gt_of_splat: (N,) ids."""
    obj_gt = {}
    for oid, _, bmin, bmax in objects:
        g = gt_of_splat[sid == oid]
        g = g[g > 0]
        if len(g):
            obj_gt[oid] = int(np.bincount(g).argmax())
        else:  # no Gaussians: the GT box it overlaps most
            best = max(gt, key=lambda j: _iou(bmin, bmax, gt[j][1], gt[j][2]), default=0)
            obj_gt[oid] = best if best and _iou(bmin, bmax, gt[best][1], gt[best][2]) > 0 else 0
    visible = sorted(j for j in gt if max_px.get(j, 0) >= MIN_VISIBLE_PX)
    rows, ious = [], []
    found = splits = worst_split = covered = on_surface = 0
    for j in visible:
        label, lo, hi = gt[j]
        objs = [o for o in objects if obj_gt[o[0]] == j]
        found += any(o[1] == label for o in objs)
        worst_split = max(worst_split, len(objs))
        splits += len(objs) > 2
        mine = gt_of_splat == j
        ok = np.isin(sid[mine], [o[0] for o in objs]) if objs else np.zeros(int(mine.sum()), bool)
        covered += int(ok.sum())
        on_surface += int(mine.sum())
        iou = max((_iou(o[2], o[3], lo, hi) for o in objs), default=0.0)
        ious.append(iou)
        rows.append((j, label, max_px[j], [o[0] for o in objs], float(ok.mean()) if len(ok) else 0.0, iou))
    labelled = sid > 0
    correct = np.array([obj_gt.get(int(o), -1) for o in sid[labelled]]) == gt_of_splat[labelled]
    false_objects = [o for o in objects if obj_gt[o[0]] == 0 or o[1] != gt.get(obj_gt[o[0]], ("",))[0]]
    return dict(
        gt_objects=len(gt), gt_visible=len(visible), found=found, recall=found / max(len(visible), 1),
        worst_split=worst_split, objects_split_gt2=splits, splat_coverage=covered / max(on_surface, 1),
        splat_precision=float(correct.mean()) if len(correct) else 0.0,
        box_iou=float(np.mean(ious)) if ious else 0.0, map_objects=len(objects), false_objects=len(false_objects),
        rows=rows, missed=[(j, label, px) for j, label, px, objs, _, _ in rows
                           if not any(o[1] == label for o in objects if o[0] in objs)],
    )


def evaluate_map(map_dir: str, log: str, args) -> dict:
    """Score the objects of a map built by `mapper build` (SLAM Gaussians and all) against its log.

    A Gaussian's ground truth is the instance of the nearest back-projected log pixel (object or background)
    within 5 cm: the Gaussians "within 5 cm of an object's surface" of the target.
    """
    from scipy.spatial import cKDTree

    from mapper.ingest import LogReader
    from mapstore import open_map

    m = open_map(map_dir)
    reader = LogReader(log)
    gt = {o.id: (o.label, np.asarray(o.min, float), np.asarray(o.max, float)) for o in reader.ground_truth_objects()}
    pts, ids = [], []
    for f in reader.frames(stride=args.stride):
        if f.world_from_camera is None or f.instances is None:
            continue
        p, g = S.surface_points(f.depth_m, f.instances, reader.intrinsics, f.world_from_camera, stride=1)
        pts.append(p)
        ids.append(g)
    surf, surf_id = S.voxel_downsample(np.concatenate(pts), np.concatenate(ids), 0.01)
    max_px: dict[int, int] = {}
    for k in m.keyframes:
        inst = m.keyframe_instances(k.id)
        if inst is None:
            continue
        counts = np.bincount(np.asarray(inst).ravel().astype(np.int64))
        for i in np.nonzero(counts)[0]:
            if i:
                max_px[int(i)] = max(max_px.get(int(i), 0), int(counts[i]))
    means = np.asarray(m.splats.means, np.float64)
    dist, nn = cKDTree(surf).query(means, k=1, distance_upper_bound=0.05)
    gt_of_splat = np.where(np.isfinite(dist), surf_id[np.minimum(nn, len(surf_id) - 1)], 0)
    mm = m.metrics or {}
    note = (f"{Path(map_dir).name}: preset {mm.get('preset')}, poses {mm.get('poses')}, {mm.get('frames')} frames, "
            f"depth L1 {mm.get('depth_l1_cm', float('nan')):.0f} cm, PSNR {mm.get('psnr_db', float('nan')):.1f} dB")
    out = dict(note=note, scene=Path(map_dir).name + (" (re-fused)" if args.refuse else ""), keyframes=len(m.keyframes),
               splats=int(len(means)), add_ms_per_kf=float("nan"), finalize_s=float("nan"), vote_memory_mb=float("nan"))
    if args.refuse:
        # Fuse again with this checkout's mapper.fuse, from the map's keyframes and its SLAM Gaussians.
        from mapper.segment import AnnotationsSegmenter

        seg = AnnotationsSegmenter()
        labels = {j: v[0] for j, v in gt.items()}
        fuser = ObjectFuser(m.intrinsics, config=FuseConfig(), embedder=_embedder(args))
        t_add = 0.0
        for k in m.keyframes:
            inst = m.keyframe_instances(k.id)
            dets = seg.segment(m.keyframe_rgb(k.id), instances=inst, labels=labels) if inst is not None else []
            t0 = time.process_time()
            fuser.add_keyframe(k.id, dets, m.keyframe_depth(k.id), m.keyframe_pose(k.id))
            t_add += time.process_time() - t0
        t0 = time.process_time()
        result = fuser.finalize(means.astype(np.float32))
        out.update(add_ms_per_kf=1000 * t_add / max(len(m.keyframes), 1), finalize_s=time.process_time() - t0,
                   vote_memory_mb=result.stats["vote_memory_bytes"] / 1e6)
        objects = [(o.id, o.label, o.bbox_min, o.bbox_max) for o in result.objects]
        sid = result.splat_object_ids
    else:
        objects = [(o.id, o.label, np.asarray(o.bbox_min), np.asarray(o.bbox_max)) for o in m.objects]
        sid = np.asarray(m.splats.object_ids)
    out.update(_score(gt, max_px, objects, sid, gt_of_splat))
    return out


def scale_test(n_splats: int, n_keyframes: int, seed: int = 0) -> dict:
    """finalize() wall time with many Gaussians: the synthetic office, Gaussians jittered copies of its surface."""
    sc = S.make_scene("office", seed=seed)
    k = S.SynthIntrinsics(256.0, 256.0, 159.5, 119.5, 320, 240)
    poses = S.orbit_poses(n_keyframes, center=(0.0, 0.0, 0.6), radius=2.2, height=1.5)
    fuser = ObjectFuser(k)
    pts = []
    t_add = 0.0
    for i, pose in enumerate(poses):
        depth, inst = S.render(sc, k, pose)
        dets = S.detections_from_instances(inst, sc.labels)
        t0 = time.process_time()   # fusion only, not rendering
        fuser.add_keyframe(i, dets, depth, pose)
        t_add += time.process_time() - t0
        pts.append(S.surface_points(depth, inst, k, pose, stride=4)[0])
    base = np.concatenate(pts)
    rng = np.random.default_rng(seed)
    means = (base[rng.integers(0, len(base), n_splats)] + rng.normal(0, 0.005, (n_splats, 3))).astype(np.float32)
    import tracemalloc

    tracemalloc.start()
    t0 = time.process_time()
    result = fuser.finalize(means)
    t_fin = time.process_time() - t0
    peak = tracemalloc.get_traced_memory()[1]
    tracemalloc.stop()
    return dict(splats=n_splats, keyframes=n_keyframes, add_s=t_add, finalize_s=t_fin, peak_mb=peak / 1e6,
                labelled=float((result.splat_object_ids > 0).mean()), vote_memory_mb=result.stats["vote_memory_bytes"] / 1e6)


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--scenes", default="office,living,bedroom")
    ap.add_argument("--source", choices=("sim", "synthetic"), default="sim")
    ap.add_argument("--frames", type=int, default=120, help="frames simulated per scene")
    ap.add_argument("--stride", type=int, default=4, help="every k-th frame is a keyframe")
    ap.add_argument("--width", type=int, default=160)
    ap.add_argument("--height", type=int, default=120)
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--no-depth-noise", action="store_true")
    ap.add_argument("--splat-cell-m", type=float, default=0.02)
    ap.add_argument("--scale-splats", type=int, default=0, help="also time finalize with this many Gaussians")
    ap.add_argument("--scale-keyframes", type=int, default=60)
    ap.add_argument("--workdir", default=None, help="where simulated logs are kept (default: a temp dir)")
    ap.add_argument("--map", action="append", default=[], metavar="MAP_DIR",
                    help="score a map built by `mapper build` instead (repeatable; needs --log per map)")
    ap.add_argument("--log", action="append", default=[], metavar="LOG", help="the log each --map was built from")
    ap.add_argument("--refuse", action="store_true",
                    help="with --map: fuse again from the map's keyframes and Gaussians with this checkout's code")
    ap.add_argument("--embedder", default=None, help="pass this text embedder to the fuser (e.g. minilm, as the build does)")
    ap.add_argument("--section", default=None, help="RESULTS.md section suffix (keeps several runs side by side)")
    ap.add_argument("--json", action="store_true")
    ap.add_argument("--no-write", action="store_true", help="do not update bench/RESULTS.md")
    args = ap.parse_args(argv)

    if args.source == "sim" and not args.map:
        try:
            import mapper.ingest  # noqa: F401
            import mapper.sim  # noqa: F401
        except ImportError as e:  # the simulator may not have landed in a checkout yet
            print(f"bench_objects: simulator unavailable ({e}); using --source synthetic", file=sys.stderr)
            args.source = "synthetic"
    tmp = None
    if args.workdir:
        workdir = Path(args.workdir)
        workdir.mkdir(parents=True, exist_ok=True)
    else:
        tmp = tempfile.TemporaryDirectory(prefix="bench_objects_")
        workdir = Path(tmp.name)
    if args.map:
        if len(args.log) != len(args.map):
            ap.error("give one --log per --map")
        results = [evaluate_map(mp, lg, args) for mp, lg in zip(args.map, args.log)]
    else:
        results = [evaluate_scene(s.strip(), args, workdir) for s in args.scenes.split(",") if s.strip()]
    scale = scale_test(args.scale_splats, args.scale_keyframes, args.seed) if args.scale_splats else None
    if tmp:
        tmp.cleanup()

    if args.json:
        print(json.dumps({"scenes": results, "scale": scale}, default=str, indent=1))
    machine = f"Machine: {platform.machine()}, {platform.python_implementation()} {platform.python_version()}, CPU only."
    if args.map:
        source = (f"Maps built by `mapper build` ({', '.join(args.map)}): their SLAM Gaussians and fused objects; a "
                  f"Gaussian's ground truth is the instance of the nearest log pixel within 5 cm (log stride "
                  f"{args.stride}). Maps: {'; '.join(r['note'] for r in results)}. "
                  + ("Objects re-fused with this checkout's mapper.fuse from the map's keyframes and Gaussians. "
                     if args.refuse else "Objects as the build stored them. ") + machine)
    else:
        source = (f"Source: {args.source}, {args.frames} frames at {args.width}x{args.height}, keyframe stride "
                  f"{args.stride}, {'noise-free' if args.no_depth_noise else 'noisy'} depth, ground-truth poses, "
                  f"annotations detections; Gaussians: keyframe depth back-projected, one per "
                  f"{args.splat_cell_m * 100:.0f} cm cell. {machine}")
    argv = list(sys.argv[1:] if argv is None else argv)
    shown = [a for i, a in enumerate(argv) if a not in ("--workdir", "--no-write")
             and (i == 0 or argv[i - 1] != "--workdir")]
    lines = [
        "## Object fusion (`" + " ".join(["python -m bench.bench_objects"] + shown) + "`)",
        "",
        source,
        "",
        "| scene | KF | Gaussians | GT vis>=200px | found w/ label | worst split | Gaussian coverage | Gaussian precision | box IoU | map objects | false objects | add_keyframe CPU ms/KF | finalize CPU s |",
        "|---|---|---|---|---|---|---|---|---|---|---|---|---|",
    ]
    for r in results:
        lines.append(f"| {r['scene']} | {r['keyframes']} | {r['splats']} | {r['gt_visible']} | {r['found']} ({r['recall']:.0%}) | "
                     f"{r['worst_split']} | {r['splat_coverage']:.1%} | {r['splat_precision']:.1%} | {r['box_iou']:.2f} | "
                     f"{r['map_objects']} | {r['false_objects']} | {r['add_ms_per_kf']:.1f} | {r['finalize_s']:.2f} |")
    missed = [f"{r['scene']}: {label} (GT {j}, max {px} px)" for r in results for j, label, px in r["missed"]]
    lines += ["", "Targets: found >= 95%, worst split <= 2, Gaussian coverage >= 90%. Times are process CPU time "
              "(the machine is shared, wall time is not comparable between runs).",
              "Missed: " + ("; ".join(missed) if missed else "none") + "."]
    if scale:
        lines += ["", f"Scale: finalize with {scale['splats']} Gaussians x {scale['keyframes']} keyframes (320x240): "
                  f"{scale['finalize_s']:.2f} CPU s, peak traced memory {scale['peak_mb']:.0f} MB, vote images "
                  f"{scale['vote_memory_mb']:.1f} MB; add_keyframe {1000 * scale['add_s'] / scale['keyframes']:.0f} CPU ms per keyframe."]
    md = "\n".join(lines)
    if not args.json:
        print(md)
        for r in results:
            for j, label, px, objs, cov, iou in r["rows"]:
                print(f"  {r['scene']:8s} GT {j:3d} {label:18s} max {px:6d} px -> objects {objs} coverage {cov:.1%} IoU {iou:.2f}")
    if not args.no_write:
        from bench._results import write_section

        name = "bench_objects_map" if args.map else "bench_objects"
        write_section(name + (f"_{args.section}" if args.section else ""), md)
    return 0


if __name__ == "__main__":
    sys.exit(main())
