"""Planner benchmark: occupancy + depth carving time, roadmap build time (daemon readiness), per-query planning
latency, path optimality vs grid A*, and collision-freeness against the simulator's ground-truth meshes.

Maps (MAP_DIRs read with mapstore.open_map and built with Planner.from_map, as queryd does):
  default   keyframe maps of the simulated scenes (mapper.sim): the loop's frames ray cast at 160x120, every
            5th frame a keyframe with its depth image, splat centres = back-projected keyframe depth pixels;
  --built D the maps `mapper build LOG --out D/SCENE_map --poses log --preset fast` wrote (logs from
            `mapper simulate --scene SCENE --frames 300`);
  --synthetic  the planner's own synthetic rooms (plain arrays, ray carving from camera positions).
Queries: one per ground-truth object, from the first camera position (ground robots: snapped onto free floor).

    python -m bench.bench_planner                      # aerial, 3 scenes, 6 objects each
    python -m bench.bench_planner --robot ground
    python -m bench.bench_planner --full               # every object
"""
from __future__ import annotations

import argparse
import platform
import sys
import time
from pathlib import Path

import numpy as np

from planner import Planner, PlannerConfig, RobotModel


def _gt(scene_name: str, seed: int):
    import open3d as o3d
    from mapper.sim import ground_truth_objects, make_scene
    from mapper.sim._scene import build_mesh

    scene = make_scene(scene_name, seed=seed)
    mesh = build_mesh(scene)
    rs = o3d.t.geometry.RaycastingScene()
    rs.add_triangles(o3d.core.Tensor(mesh.vertices), o3d.core.Tensor(mesh.triangles))
    # Without the floor slab (every vertex at z <= 0) for ground robots, which stand on it.
    tri_z = mesh.vertices[mesh.triangles][:, :, 2]
    keep = ~np.all(tri_z <= 1e-6, axis=1)
    rs_nofloor = o3d.t.geometry.RaycastingScene()
    rs_nofloor.add_triangles(o3d.core.Tensor(mesh.vertices), o3d.core.Tensor(mesh.triangles[keep]))

    def gt_distance(xyz, *, floor=True):
        sc = rs if floor else rs_nofloor
        return sc.compute_distance(o3d.core.Tensor(np.asarray(xyz, np.float32))).numpy()

    objects = [(o.label, o.min, o.max) for o in ground_truth_objects(scene)]
    return scene, objects, gt_distance


def make_keyframe_map(scene_name: str, out: Path, *, frames: int = 300, width: int = 160, height: int = 120,
                      keyframe_every: int = 5, pixel_stride: int = 2, seed: int = 0) -> Path:
    """Write a mapstore map of a simulated scene: keyframes (every `keyframe_every`-th loop frame) with ray-cast
    depth, all frame poses, splats at the back-projected keyframe depth pixels (every `pixel_stride`-th)."""
    import mapstore
    from mapper.sim import Renderer, camera_trajectory, intrinsics_for, make_scene
    from mapper.sim._trajectory import stamps_ns

    scene = make_scene(scene_name, seed=seed)
    r = Renderer(scene)
    poses = camera_trajectory(scene, frames)
    stamps = stamps_ns(frames)
    intr = intrinsics_for(width=width, height=height)
    pts = []
    with mapstore.MapWriter.create(out, intrinsics=intr) as w:
        for i in range(0, frames, keyframe_every):
            hits = r.cast(poses[i], intr)
            d = hits.depth_m
            w.add_keyframe(frame_index=i, stamp_ns=int(stamps[i]), world_from_camera=poses[i],
                           rgb=r.shade(hits), depth_m=d)
            ok = d[::pixel_stride, ::pixel_stride] > 0
            pts.append(hits.points[::pixel_stride, ::pixel_stride][ok])
        w.set_frame_poses(stamps, poses)
        means = np.concatenate(pts).astype(np.float32)
        n = len(means)
        w.set_splats(mapstore.Splats(means=means, log_scales=np.full((n, 1), np.log(0.01), np.float32),
                                     rotations=np.tile(np.array([1, 0, 0, 0], np.float32), (n, 1)),
                                     colors=np.full((n, 3), 0.5, np.float32),
                                     opacities=np.full(n, 0.9, np.float32), object_ids=np.zeros(n, np.int32)))
    return out


def _map_dirs(args):
    from mapper.sim import SCENES

    if args.built:
        for name in SCENES:
            d = Path(args.built) / f"{name}_map"
            if (d / "manifest.json").exists():
                yield name, d
            else:
                print(f"{d}: no built map, skipped", file=sys.stderr)
        return
    cache = Path(args.cache)
    cache.mkdir(parents=True, exist_ok=True)
    for name in SCENES:
        d = cache / f"{name}_kf{args.frames}_{args.width}x{args.height}"
        if not (d / "manifest.json").exists():
            make_keyframe_map(name, d, frames=args.frames, width=args.width, height=args.height)
        yield name, d


def _synthetic_maps():
    from planner.testing import SCENES

    for name, make in SCENES.items():
        sc = make()
        def gt_distance(xyz, *, floor=True, sc=sc):
            return sc.distance_to_solids(xyz) if floor else sc.distance_to_solids(xyz, skip_floor=True)

        yield name, sc, [(k, lo, hi) for k, (lo, hi) in sc.objects.items()], gt_distance


def _seen_start(p, lo, hi):
    """The valid state nearest the first camera that lies in the same free component as a goal near [lo, hi]
    (a robot already standing on floor the map saw), None when no goal state exists."""
    g = p.grid
    lo_s, hi_s = p.to_state(np.asarray(lo)), p.to_state(np.asarray(hi))
    cells = np.argwhere(p.valid)
    centres = g.centre_of(cells)
    dist_box = np.linalg.norm(np.maximum(np.maximum(lo_s - centres, centres - hi_s), 0.0), axis=1)
    comps = np.unique(p.components[tuple(cells[dist_box <= p.config.standoff_m].T)])
    if len(comps) == 0:
        return None
    inc = np.isin(p.components[tuple(cells.T)], comps)
    first = p.to_state(p.first_camera_xyz)
    i = int(np.argmin(np.where(inc, np.linalg.norm(centres - first, axis=1), np.inf)))
    return p.to_xyz(centres[i]) if p.robot.dim == 2 else centres[i]


def _evaluate(p, robot, cfg, objects, gt_distance, time_limit_s, start_mode="camera"):
    ms, ratios, n_ok, n_free, min_clear, reasons, n_fb = [], [], 0, 0, np.inf, [], 0
    moved = []
    for label, lo, hi in objects:
        start = None
        if start_mode == "seen":
            start = _seen_start(p, lo, hi)
            if start is None:
                reasons.append(f"{label}: no free space near goal")
                ms.append(0.0)
                continue
        r = p.plan(start, lo, hi, time_limit_s=time_limit_s)
        if start is not None:
            moved.append(float(np.linalg.norm(p.to_state(start) - p.to_state(p.first_camera_xyz))))
        ms.append(r.planning_ms)
        if not r.ok:
            reasons.append(f"{label}: {r.reason}")
            continue
        n_ok += 1
        n_fb += r.planner != "PRM"
        ref = p.astar_length_m(r.start, r.goal)
        if np.isfinite(ref) and ref > 0:
            ratios.append(r.length_m / ref)
        w = r.waypoints
        dense = np.concatenate([a + np.linspace(0, 1, max(2, int(np.linalg.norm(b - a) / 0.01)))[:, None] * (b - a)
                                for a, b in zip(w[:-1], w[1:])])
        if robot.kind == "ground":
            # The cylinder's axis: check the column from the band's bottom to its top.
            zs = np.linspace(p.floor_z_m + robot.z_min_m, p.floor_z_m + robot.z_max_m, 8)
            dense = np.concatenate([np.c_[dense[:, :2], np.full(len(dense), z)] for z in zs])
        d = float(np.min(gt_distance(dense) if robot.kind == "aerial" else gt_distance(dense, floor=False)))
        min_clear = min(min_clear, d)
        n_free += d >= robot.radius_m - 0.5 * cfg.resolution_m
    if moved:
        print(f"   seen start: {np.median(moved):.2f} m (median; max {max(moved):.2f} m) from the first camera, horizontally"
              if p.robot.dim == 2 else f"   seen start: {np.median(moved):.2f} m (median) from the first camera")
    return ms, ratios, n_ok, n_free, min_clear, reasons, n_fb


def daemon_ready_s(map_dir, robot: str, radius_m: float) -> float:
    """Seconds until a fresh spawned worker has run queryd's planner initialiser (open_map, Planner.from_map,
    build_roadmap) and answered a no-op: what `queryd serve` waits for before it says it is ready."""
    import multiprocessing as mp
    from concurrent.futures import ProcessPoolExecutor

    from queryd import _engine

    t0 = time.perf_counter()
    with ProcessPoolExecutor(max_workers=1, mp_context=mp.get_context("spawn"), initializer=_engine._planner_worker_init,
                             initargs=(str(map_dir), robot, radius_m)) as pool:
        pool.submit(_engine._noop).result()
        return time.perf_counter() - t0


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--full", action="store_true", help="every object of every scene")
    ap.add_argument("--objects", type=int, default=6, help="queries per scene (default 6; --full: all)")
    ap.add_argument("--resolution", type=float, default=0.05, help="voxel size, metres")
    ap.add_argument("--roadmap-s", type=float, default=None, help="PRM roadmap build time, seconds (default: config)")
    ap.add_argument("--time-limit", type=float, default=0.5, help="per-query PRM time limit, seconds")
    ap.add_argument("--robot", choices=["aerial", "ground"], default="aerial")
    ap.add_argument("--unobserved-free", action="store_true", help="treat space no camera saw as free")
    ap.add_argument("--synthetic", action="store_true", help="the planner's synthetic rooms, not mapper.sim maps")
    ap.add_argument("--built", metavar="DIR", help="use DIR/SCENE_map written by `mapper build` instead")
    ap.add_argument("--frames", type=int, default=300, help="loop frames of the keyframe maps (default 300)")
    ap.add_argument("--width", type=int, default=160, help="keyframe map image width (pixels)")
    ap.add_argument("--height", type=int, default=120, help="keyframe map image height (pixels)")
    ap.add_argument("--cache", default="/tmp/goslam-bench-planner", help="where keyframe maps are kept")
    ap.add_argument("--start", choices=["camera", "seen"], default="camera",
                    help="camera: the first camera position (the contract's default start); seen: the free state "
                         "nearest to it that connects to the goal (a robot standing on floor the map saw)")
    ap.add_argument("--daemon-ready", action="store_true",
                    help="also time queryd's planner worker start (spawn + imports + from_map + build_roadmap)")
    ap.add_argument("--max-snap", type=float, default=None, help="PlannerConfig.max_snap_m (default: config)")
    ap.add_argument("--no-write", action="store_true", help="do not write bench/RESULTS.md")
    args = ap.parse_args(argv)
    robot = RobotModel.aerial(radius_m=0.15) if args.robot == "aerial" else RobotModel.ground(radius_m=0.2)
    kw = {} if args.roadmap_s is None else {"roadmap_time_s": args.roadmap_s}
    if args.max_snap is not None:
        kw["max_snap_m"] = args.max_snap
    cfg = PlannerConfig(resolution_m=args.resolution, unobserved_blocked=not args.unobserved_free, **kw)

    rows = []
    all_ms, all_ratio = [], []
    if args.synthetic:
        source = "the planner's synthetic rooms (ray carving from camera positions)"
        items = [(name, None, sc, objs, gd) for name, sc, objs, gd in _synthetic_maps()]
    else:
        from mapstore import open_map

        source = (f"maps written by `mapper build --poses log --preset fast` from {args.frames}-frame "
                  f"`mapper simulate` logs ({args.built})" if args.built else
                  f"keyframe maps of the mapper.sim scenes ({args.frames}-frame loop at {args.width}x{args.height}, "
                  f"every 5th frame a keyframe with ray-cast depth, splats = back-projected keyframe pixels)")
        items = []
        for name, d in _map_dirs(args):
            _, objs, gd = _gt(name, 0)
            items.append((name, d, None, objs, gd))
    for name, map_dir, sc, objects, gt_distance in items:
        t0 = time.perf_counter()
        c0 = time.process_time()
        if map_dir is not None:
            m = open_map(map_dir)
            p = Planner.from_map(m, robot=robot, config=cfg)
            n_kf = len(m.keyframes)
        else:
            p = Planner.from_points(sc.means, sc.opacities, camera_xyz=sc.cameras_xyz, robot=robot, config=cfg)
            n_kf = 0
        occ_s = time.perf_counter() - t0
        occ_cpu_s = time.process_time() - c0
        milestones = p.build_roadmap()
        build_s = p.roadmap_build_s
        ready = daemon_ready_s(map_dir, robot.kind, robot.radius_m) if args.daemon_ready and map_dir else float("nan")
        if not args.full:
            objects = objects[: args.objects]
        ms, ratios, n_ok, n_free, min_clear, reasons, n_fb = _evaluate(p, robot, cfg, objects, gt_distance,
                                                                      args.time_limit, args.start)
        all_ms += ms
        all_ratio += ratios
        rows.append((name, p.grid3.shape, n_kf, (occ_s, occ_cpu_s), build_s, milestones, len(objects), n_ok, np.percentile(ms, 50),
                     np.percentile(ms, 95), np.median(ratios) if ratios else np.nan, max(ratios) if ratios else np.nan,
                     n_free, min_clear, reasons, n_fb, ready))
        print(f"{name}: grid {p.grid3.shape} keyframes {n_kf} from_map {occ_s:.2f}s (cpu {occ_cpu_s:.2f}s) roadmap {build_s:.2f}s "
              f"({milestones} milestones) ok {n_ok}/{len(objects)} (A* fallback {n_fb}) p50 {rows[-1][8]:.1f} ms "
              f"p95 {rows[-1][9]:.1f} ms ratio median {rows[-1][10]:.3f} max {rows[-1][11]:.3f} "
              f"gt-free {n_free}/{n_ok} min clearance {min_clear:.3f} m; queryd worker ready {ready:.2f} s", flush=True)
        for why in reasons:
            print("   no path:", why)

    p50 = float(np.percentile(all_ms, 50))
    p95 = float(np.percentile(all_ms, 95))
    ratio_max = max(all_ratio) if all_ratio else float("nan")
    n_ok_all = sum(r[7] for r in rows)
    n_q_all = sum(r[6] for r in rows)
    n_free_all = sum(r[12] for r in rows)
    flags = "".join([" --full" if args.full else "", f" --robot {args.robot}" if args.robot != "aerial" else "",
                     " --unobserved-free" if args.unobserved_free else "", " --synthetic" if args.synthetic else "",
                     f" --built {args.built}" if args.built else "",
                     " --start seen" if args.start == "seen" else "", " --daemon-ready" if args.daemon_ready else "",
                     f" --max-snap {args.max_snap}" if args.max_snap is not None else ""])
    md = [f"## planner (`python -m bench.bench_planner{flags}`)", "",
          f"Machine: {platform.processor() or platform.machine()}, 2 shared cores (other engineers' jobs running: "
          f"wall times are upper bounds); {source}; robot {robot.kind} r={robot.radius_m} m"
          + (f" band {robot.z_min_m}..{robot.z_max_m} m" if robot.kind == "ground" else "") +
          f"; unobserved space {'free' if args.unobserved_free else 'blocked'}; voxel {cfg.resolution_m} m; "
          f"roadmap {cfg.roadmap_time_s} s; per-query limit {args.time_limit} s; start: "
          + ("the first camera position" if args.start == "camera" else
             "the free state nearest the first camera that connects to the goal (robot on seen floor)") + ". "
          f"from_map s = open_map + voxelising + depth carving from the keyframes + floor detection + inflation "
          f"(queryd's worker runs from_map + build_roadmap before the daemon is ready; 'queryd worker ready' times "
          f"that worker's real start: spawn + imports + its initialiser; nan without --daemon-ready). Planning time is "
          f"per query after "
          f"the roadmap is built (goal selection + PRM solve + simplification + re-check). Ratio = path length / "
          f"26-connected (ground: 8-connected) grid A* length on the same inflated grid, same start and goal. GT-free: "
          f"every 1 cm path sample at least radius - half a voxel from the ground-truth mesh (ground robots: its "
          f"footprint column z_min..z_max, floor excluded).", "",
          "| scene | grid | keyframes | from_map s (CPU s) | roadmap s (milestones) | from_map + roadmap s | queryd worker ready s | "
          "ok (A* fallback) | plan p50 ms | plan p95 ms | ratio median | ratio max | GT-free | min GT clearance m |",
          "|---|---|---|---|---|---|---|---|---|---|---|---|---|---|"]
    for (name, shape, n_kf, (occ_s, occ_cpu), build_s, mil, nq, n_ok, a50, a95, rmed, rmax, n_free, mc, _, n_fb,
         ready) in rows:
        md.append(f"| {name} | {'x'.join(map(str, shape))} | {n_kf} | {occ_s:.2f} ({occ_cpu:.2f}) | {build_s:.2f} ({mil}) | "
                  f"{occ_s + build_s:.2f} | {'-' if np.isnan(ready) else f'{ready:.2f}'} | {n_ok}/{nq} ({n_fb}) | {a50:.1f} | {a95:.1f} | {rmed:.3f} | {rmax:.3f} | "
                  f"{n_free}/{n_ok} | {mc:.3f} |")
    md += ["", f"All queries: success {n_ok_all}/{n_q_all}, GT-free {n_free_all}/{n_ok_all}; p50 {p50:.1f} ms "
           f"(target <= 200), p95 {p95:.1f} ms; worst length ratio {ratio_max:.3f} (target <= 1.2)."]
    if robot.kind == "ground" and not args.unobserved_free and not args.synthetic:
        md += ["", "Why ground robots need a start on seen floor: the simulated hand-held camera (1.25-1.45 m high, "
               "pitched down ~17 +- 6 degrees, ~48 degree vertical field of view, looking outwards) never sees the "
               "floor within ~1.3-1.6 m of its own path, so the first camera position and the loop around it are "
               "unobserved for a robot on the floor, and treating unobserved space as blocked leaves it nowhere to "
               "stand (`--start camera`). `--start seen` starts from the nearest seen floor connected to the goal. "
               "Treating unobserved space as free instead (`--unobserved-free`) collides with furniture no camera saw."]
    fails = [w for r in rows for w in r[14]]
    if fails:
        md += ["", "No path: " + "; ".join(fails)]
    print("\n".join(md[-3:]))
    if not args.no_write:
        from bench._results import write_section
        section = "planner" if robot.kind == "aerial" else f"planner-{robot.kind}"
        if args.unobserved_free:
            section += "-unobserved-free"
        if args.built:
            section += "-built"
        if args.synthetic:
            section += "-synthetic"
        if args.start == "seen":
            section += "-seen-start"
        write_section(section, "\n".join(md))
    return 0


if __name__ == "__main__":
    sys.exit(main())
