"""Planner benchmark: roadmap build time, per-query planning latency, path optimality vs grid A*, and
collision-freeness against the simulator's ground-truth meshes.

Maps: the simulated scenes (mapper.sim.make_scene) seen by ray casting their meshes from the camera loop at low
resolution (the back-projected hits stand in for splat centres, the loop for the keyframes); falls back to the
planner's synthetic rooms when mapper.sim is unavailable. Queries: one per ground-truth object, from the first camera.

    python -m bench.bench_planner              # short default (3 scenes, 6 objects each)
    python -m bench.bench_planner --full       # every object, more frames
"""
from __future__ import annotations

import argparse
import platform
import sys
import time

import numpy as np

from planner import Planner, PlannerConfig, RobotModel


def _sim_maps(frames: int, width: int, height: int, seed: int):
    import open3d as o3d
    from mapper.sim import camera_trajectory, ground_truth_objects, intrinsics_for, make_scene, SCENES
    from mapper.sim._scene import build_mesh

    for name in SCENES:
        scene = make_scene(name, seed=seed)
        mesh = build_mesh(scene)
        rs = o3d.t.geometry.RaycastingScene()
        rs.add_triangles(o3d.core.Tensor(mesh.vertices), o3d.core.Tensor(mesh.triangles))
        poses = camera_trajectory(scene, frames)
        intr = intrinsics_for(width=width, height=height)
        pts = []
        for wfc in poses:
            rays = o3d.t.geometry.RaycastingScene.create_rays_pinhole(
                o3d.core.Tensor(intr.K), o3d.core.Tensor(np.linalg.inv(wfc)), width, height)
            hit = rs.cast_rays(rays)["t_hit"].numpy()
            r = rays.numpy().reshape(-1, 6)
            t = hit.reshape(-1)
            ok = np.isfinite(t)
            pts.append(r[ok, :3] + r[ok, 3:] * t[ok, None])
        means = np.concatenate(pts).astype(np.float32)

        # Without the floor slab (every vertex at z <= 0) for ground robots, which stand on it.
        tri_z = mesh.vertices[mesh.triangles][:, :, 2]
        keep = ~np.all(tri_z <= 1e-6, axis=1)
        rs_nofloor = o3d.t.geometry.RaycastingScene()
        rs_nofloor.add_triangles(o3d.core.Tensor(mesh.vertices), o3d.core.Tensor(mesh.triangles[keep]))

        def gt_distance(xyz, *, floor=True, rs=rs, rs_nofloor=rs_nofloor):
            scene = rs if floor else rs_nofloor
            return scene.compute_distance(o3d.core.Tensor(np.asarray(xyz, np.float32))).numpy()

        objects = [(o.label, o.min, o.max) for o in ground_truth_objects(scene)]
        fov = (float(np.degrees(2 * np.arctan(width / (2 * intr.fx)))), float(np.degrees(2 * np.arctan(height / (2 * intr.fy)))))
        yield name, means, (poses, fov), objects, gt_distance


def _synthetic_maps():
    from planner._synthetic import SCENES

    for name, make in SCENES.items():
        sc = make()
        def gt_distance(xyz, *, floor=True, sc=sc):
            return sc.distance_to_solids(xyz) if floor else sc.distance_to_solids(xyz, skip_floor=True)

        yield name, sc.means, sc.cameras_xyz, [(k, lo, hi) for k, (lo, hi) in sc.objects.items()], gt_distance


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--full", action="store_true", help="every object of every scene, 60 frames")
    ap.add_argument("--objects", type=int, default=6, help="queries per scene (default 6; --full: all)")
    ap.add_argument("--resolution", type=float, default=0.05, help="voxel size, metres")
    ap.add_argument("--roadmap-s", type=float, default=1.5, help="PRM roadmap build time, seconds")
    ap.add_argument("--time-limit", type=float, default=0.5, help="per-query PRM time limit, seconds")
    ap.add_argument("--robot", choices=["aerial", "ground"], default="aerial")
    ap.add_argument("--unobserved-free", action="store_true", help="treat space no camera saw as free")
    ap.add_argument("--synthetic", action="store_true", help="use the planner's synthetic rooms, not mapper.sim")
    ap.add_argument("--width", type=int, default=128, help="ray-cast frame width (pixels)")
    ap.add_argument("--height", type=int, default=96, help="ray-cast frame height (pixels)")
    ap.add_argument("--no-write", action="store_true", help="do not write bench/RESULTS.md")
    args = ap.parse_args(argv)
    frames = 60 if args.full else 24
    robot = RobotModel.aerial(radius_m=0.15) if args.robot == "aerial" else RobotModel.ground(radius_m=0.2)
    cfg = PlannerConfig(resolution_m=args.resolution, roadmap_time_s=args.roadmap_s,
                        unobserved_blocked=not args.unobserved_free)
    source = "synthetic rooms"
    maps = None
    if not args.synthetic:
        try:
            maps = list(_sim_maps(frames, args.width, args.height, 0))
            source = f"mapper.sim scenes, {frames} ray-cast frames at {args.width}x{args.height} (hits as splat centres)"
        except ImportError as e:  # mapper.sim not there yet
            print(f"mapper.sim unavailable ({e}); using synthetic rooms", file=sys.stderr)
    if maps is None:
        maps = list(_synthetic_maps())

    rows = []
    all_ms, all_ratio = [], []
    for name, means, cams, objects, gt_distance in maps:
        t0 = time.perf_counter()
        if isinstance(cams, tuple):        # (poses, fov): frustum-limited carving, as from_map does
            kw = {"camera_poses": cams[0], "camera_fov_deg": cams[1]}
        else:
            kw = {"camera_xyz": cams}
        p = Planner.from_points(means, np.full(len(means), 0.9, np.float32), robot=robot, config=cfg, **kw)
        occ_s = time.perf_counter() - t0
        milestones = p.build_roadmap()
        build_s = p.roadmap_build_s
        if not args.full:
            objects = objects[: args.objects]
        ms, ratios, n_ok, n_free, min_clear, reasons, n_fb = [], [], 0, 0, np.inf, [], 0
        for label, lo, hi in objects:
            r = p.plan(None, lo, hi, time_limit_s=args.time_limit)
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
        all_ms += ms
        all_ratio += ratios
        rows.append((name, p.grid3.shape, occ_s, build_s, milestones, len(objects), n_ok, np.percentile(ms, 50),
                     np.percentile(ms, 95), np.median(ratios) if ratios else np.nan, max(ratios) if ratios else np.nan,
                     n_free, min_clear, reasons, n_fb))
        print(f"{name}: grid {p.grid3.shape} occupancy {occ_s:.2f}s roadmap {build_s:.2f}s ({milestones} milestones) "
              f"ok {n_ok}/{len(objects)} (A* fallback {n_fb}) p50 {rows[-1][7]:.1f} ms p95 {rows[-1][8]:.1f} ms "
              f"ratio median {rows[-1][9]:.3f} max {rows[-1][10]:.3f} gt-free {n_free}/{n_ok} min clearance {min_clear:.3f} m")
        for why in reasons:
            print("   no path:", why)

    p50 = float(np.percentile(all_ms, 50))
    p95 = float(np.percentile(all_ms, 95))
    ratio_max = max(all_ratio) if all_ratio else float("nan")
    flags = "".join([" --full" if args.full else "", f" --robot {args.robot}" if args.robot != "aerial" else "",
                     " --unobserved-free" if args.unobserved_free else "", " --synthetic" if args.synthetic else ""])
    md = [f"## planner (`python -m bench.bench_planner{flags}`)", "",
          f"Machine: {platform.processor() or platform.machine()}, shared CPU; {source}; robot {robot.kind} "
          f"r={robot.radius_m} m; unobserved space {'free' if args.unobserved_free else 'blocked'}; voxel {cfg.resolution_m} m; roadmap {cfg.roadmap_time_s} s; per-query limit "
          f"{args.time_limit} s. Planning time is per query after the roadmap is built (goal selection + PRM solve + "
          f"simplification + re-check). Occupancy s = voxelising + frustum-limited ray carving + inflation. Ratio = path length / 26-connected grid A* length on the same inflated "
          f"grid, same start and goal. GT-free: every 1 cm path sample at least radius - half a voxel from the "
          f"ground-truth mesh (ground robots: its footprint column z_min..z_max, floor excluded).", "",
          "| scene | grid | occupancy s | roadmap s (milestones) | ok (A* fallback) | plan p50 ms | plan p95 ms | ratio median | ratio max | GT-free | min GT clearance m |",
          "|---|---|---|---|---|---|---|---|---|---|---|"]
    for (name, shape, occ_s, build_s, mil, nq, n_ok, a50, a95, rmed, rmax, n_free, mc, _, n_fb) in rows:
        md.append(f"| {name} | {'x'.join(map(str, shape))} | {occ_s:.2f} | {build_s:.2f} ({mil}) | {n_ok}/{nq} ({n_fb}) | "
                  f"{a50:.1f} | {a95:.1f} | {rmed:.3f} | {rmax:.3f} | {n_free}/{n_ok} | {mc:.3f} |")
    md += ["", f"All queries: p50 {p50:.1f} ms (target <= 200), p95 {p95:.1f} ms; worst length ratio "
           f"{ratio_max:.3f} (target <= 1.2)."]
    fails = [w for r in rows for w in r[13]]
    if fails:
        md += ["", "No path: " + "; ".join(fails)]
    print("\n".join(md[-3:]))
    if not args.no_write:
        from bench._results import write_section
        section = "planner" if (robot.kind == "aerial" and not args.unobserved_free) else \
            f"planner-{robot.kind}{'-unobserved-free' if args.unobserved_free else ''}"
        write_section(section, "\n".join(md))
    return 0


if __name__ == "__main__":
    sys.exit(main())
