"""Native CPU rasterizer vs the pure-torch tiled twin: forward+backward time on a realistic room scene.

The scene is a box room (floor, ceiling, four walls) with a few boxes in it, seen from inside. A depth image is
ray-cast at 4x the render resolution, N of its pixels are back-projected into isotropic Gaussians with
scale = depth / focal (SplaTAM's seeding), so the overlaps are those of a freshly seeded map. The render pose is
offset a little from the seeding pose, as in tracking. Both rasterizers run side by side in one process.

    python -m bench.bench_raster_native            # default: 160x120, 20k Gaussians, plus the scaling grid
    python -m bench.bench_raster_native --quick    # fewer repeats, smaller scaling grid
    python -m bench.bench_raster_native --baseline /tmp/goslam-baseline   # + kernel before/after, side by side
    python -m bench.bench_raster_native --baseline /tmp/goslam-baseline --builds   # + whole fast office builds

With --baseline (a checkout of the code to compare against, its extension built:
`git worktree add --detach /tmp/goslam-baseline main && (cd /tmp/goslam-baseline && python setup.py build_ext
--inplace)`), the kernel alone (forward + backward, no autograd) is timed on the mapping sizes (160x120 and
320x240, 5k / 20k / 60k Gaussians) in child processes whose PYTHONPATH is the baseline or this checkout,
alternating, on the same inputs; outputs and gradients of the two are compared too. Scene seed 0 is the scene the
kernel changes were measured on; seed 1 (other pixels, colours, opacities) is the held-back split.
"""
from __future__ import annotations

import os
import sys

# libgomp reads its wait policy once, when torch loads it: set it before importing torch. Idle OpenMP workers
# spin by default, which on a small shared machine steals the cores the kernels need (both rasterizers).
if "--omp-passive" in sys.argv[1:]:
    os.environ["OMP_WAIT_POLICY"] = "PASSIVE"
# What libgomp will read when torch loads it below; `mapper` sets PASSIVE too, but only for processes that import
# it before torch, which this one does not.
_OMP_POLICY = os.environ.get("OMP_WAIT_POLICY", "unset (libgomp spins a while before sleeping)")

import argparse
import math
import platform
import statistics
import tempfile
import time
from dataclasses import dataclass

import numpy as np
import torch

from bench._results import load_average, write_section
from splatraster import _native as _raster_native

SECTION = "bench_raster_native"


def _rot_y(angle_rad: float) -> np.ndarray:
    c, s = math.cos(angle_rad), math.sin(angle_rad)
    return np.array([[c, 0, s], [0, 1, 0], [-s, 0, c]])


def room_depth(width: int, height: int, fx: float, fy: float, cx: float, cy: float) -> tuple[np.ndarray, np.ndarray]:
    """Ray-cast a room seen from the camera at the origin (optical frame, y down).

    Returns depth_m (H, W) (camera z, metres) and albedo (H, W, 3) in [0, 1].
    """
    v, u = np.meshgrid(np.arange(height, dtype=np.float64), np.arange(width, dtype=np.float64), indexing="ij")
    dirs = np.stack([(u - cx) / fx, (v - cy) / fy, np.ones_like(u)], axis=-1)  # z = 1: t along ray is camera z
    dirs = dirs @ _rot_y(0.35).T  # look a bit to the side so two walls and a corner show
    best = np.full((height, width), np.inf)
    albedo = np.zeros((height, width, 3))
    # Axis-aligned room [-2.5, 2.5] x [-1.2 (ceiling), 1.3 (floor)] x [-1, 4.5] around the camera.
    lo = np.array([-2.5, -1.2, -1.0])
    hi = np.array([2.5, 1.3, 4.5])
    palette = np.array([[0.8, 0.75, 0.7], [0.6, 0.6, 0.65], [0.45, 0.35, 0.3], [0.7, 0.8, 0.7], [0.5, 0.55, 0.8],
                        [0.85, 0.6, 0.5]])
    for axis in range(3):
        d = dirs[..., axis]
        for k, bound in enumerate((lo[axis], hi[axis])):
            with np.errstate(divide="ignore", invalid="ignore"):
                t = bound / d
            t = np.where(t > 1e-6, t, np.inf)
            closer = t < best
            best = np.where(closer, t, best)
            albedo[closer] = palette[2 * axis + k]
    # Boxes (furniture): ray/slab intersection from inside-out is skipped, they are in front of the walls.
    boxes = [((-1.5, 0.5, 2.5), (-0.7, 1.3, 3.3), (0.7, 0.3, 0.2)), ((0.3, 0.2, 3.0), (1.3, 1.3, 3.6), (0.2, 0.4, 0.7)),
             ((1.6, -0.3, 1.8), (2.2, 1.3, 2.4), (0.3, 0.6, 0.3))]
    for bmin, bmax, col in boxes:
        bmin, bmax = np.array(bmin), np.array(bmax)
        with np.errstate(divide="ignore", invalid="ignore"):
            t1 = bmin / dirs
            t2 = bmax / dirs
        tnear = np.nanmax(np.minimum(t1, t2), axis=-1)
        tfar = np.nanmin(np.maximum(t1, t2), axis=-1)
        hit = (tnear <= tfar) & (tnear > 1e-6) & (tnear < best)
        best = np.where(hit, tnear, best)
        albedo[hit] = col
    # Camera z of the hit point: dirs were rotated, so z_cam = t * (original z = 1).
    shade = 0.85 + 0.15 * np.sin(u * 0.21) * np.cos(v * 0.17)  # some texture so colours vary
    return best.astype(np.float32), np.clip(albedo * shade[..., None], 0, 1).astype(np.float32)


def room_scene(num_gaussians: int, *, width: int = 160, height: int = 120, seed: int = 0):
    """Gaussians seeded from a room depth image, in the render camera frame.

    Returns (means_cam (N, 3), cov_cam (N, 3, 3), colors (N, 3), opacities (N,)) float32 tensors, and the
    intrinsics dict (fx, fy, cx, cy, width, height) of a width x height render.
    """
    rng = np.random.default_rng(seed)
    fx = fy = 0.8 * width
    cx, cy = (width - 1) / 2, (height - 1) / 2
    # Seed from a depth image with at least num_gaussians pixels, 4x the render resolution per axis by default.
    up = max(4, math.ceil(math.sqrt(num_gaussians / (width * height))) + 1)
    sw, sh = width * up, height * up
    depth, albedo = room_depth(sw, sh, fx * up, fy * up, cx * up + (up - 1) / 2, cy * up + (up - 1) / 2)
    pick = rng.choice(sw * sh, size=num_gaussians, replace=False)
    vv, uu = np.divmod(pick, sw)
    d = depth.reshape(-1)[pick].astype(np.float64)
    rays = np.stack([(uu - (cx * up + (up - 1) / 2)) / (fx * up), (vv - (cy * up + (up - 1) / 2)) / (fy * up),
                     np.ones_like(d)], axis=-1)
    means_seed = rays * d[:, None]  # hit points, seeding camera frame (depth is camera z)
    # SplaTAM: radius = depth / focal (at the render resolution) so a Gaussian covers about one pixel.
    scale = d / fx
    colors = albedo.reshape(-1, 3)[pick] + rng.normal(0, 0.03, (num_gaussians, 3))
    opacities = rng.uniform(0.4, 0.95, num_gaussians)
    # Render from a pose 5 cm / 2 degrees away from the seeding pose (a tracking iteration).
    r = _rot_y(math.radians(2.0))
    means_cam = means_seed @ r.T + np.array([0.05, -0.02, 0.03])
    cov_cam = (scale**2)[:, None, None] * np.eye(3)[None]
    tensors = [torch.from_numpy(np.ascontiguousarray(a, dtype=np.float32))
               for a in (means_cam, cov_cam, np.clip(colors, 0, 1), opacities)]
    return tensors, dict(fx=fx, fy=fy, cx=cx, cy=cy, width=width, height=height)


def scaled_intrinsics(intr: dict, width: int, height: int) -> dict:
    s = width / intr["width"]
    return dict(fx=intr["fx"] * s, fy=intr["fy"] * s, cx=(intr["cx"] + 0.5) * s - 0.5, cy=(intr["cy"] + 0.5) * s - 0.5,
                width=width, height=height)


@dataclass(frozen=True)
class Timing:
    """Milliseconds over the timed repeats: wall medians, best wall, and process CPU time (all threads) median."""

    fwd_ms: float
    total_ms: float
    best_total_ms: float
    cpu_total_ms: float


def time_fwd_bwd(fn, tensors, intr, *, repeats: int, warmup: int = 1) -> Timing:
    """Forward, then backward of a loss over all three outputs (colour, depth, silhouette)."""
    fwd, total, cpu = [], [], []
    for k in range(warmup + repeats):
        xs = [t.clone().requires_grad_(True) for t in tensors]
        c0 = time.process_time()
        t0 = time.perf_counter()
        color, depth, sil = fn(*xs, **intr)
        t1 = time.perf_counter()
        loss = color.abs().sum() + 0.5 * depth.abs().sum() + 0.1 * sil.sum()
        loss.backward()
        t2 = time.perf_counter()
        c1 = time.process_time()
        if k >= warmup:
            fwd.append((t1 - t0) * 1e3)
            total.append((t2 - t0) * 1e3)
            cpu.append((c1 - c0) * 1e3)
    return Timing(statistics.median(fwd), statistics.median(total), min(total), statistics.median(cpu))


def time_kernel(tensors, intr, *, threads: int, repeats: int) -> tuple[float, float]:
    """The C++ forward + backward alone (no autograd, no torch ops in between): median wall ms, median CPU ms."""
    ext = _raster_native._ext
    arrays = [t.numpy() for t in tensors]
    h, w = intr["height"], intr["width"]
    rng = np.random.default_rng(0)
    grads = [rng.random((h, w, 3), dtype=np.float32), rng.random((h, w), dtype=np.float32),
             rng.random((h, w), dtype=np.float32)]
    cam = (intr["fx"], intr["fy"], intr["cx"], intr["cy"], w, h)
    wall, cpu = [], []
    for k in range(repeats + 1):
        c0, t0 = time.process_time(), time.perf_counter()
        *_, state = ext.forward(*arrays, *cam, threads)
        ext.backward(state, *grads, arrays[0], arrays[1])
        if k:
            wall.append((time.perf_counter() - t0) * 1e3)
            cpu.append((time.process_time() - c0) * 1e3)
    return statistics.median(wall), statistics.median(cpu)


SIDE_CASES = ((160, 120, 5_000), (160, 120, 20_000), (160, 120, 60_000), (320, 240, 5_000), (320, 240, 20_000),
              (320, 240, 60_000))


def probe_kernel(seed: int, repeats: int, dump: str | None) -> dict:
    """Kernel-alone timings of whichever extension this process imports (child of --baseline): for each case and
    1 / 2 threads, median (wall ms, process CPU ms) over `repeats`; with `dump`, the 1-thread outputs and gradients
    go to DUMP_<w>_<n>.npz for the comparison."""
    ext = _raster_native._ext
    out = {}
    for w, h, n in SIDE_CASES:
        tensors, intr = room_scene(n, seed=seed)
        intr = scaled_intrinsics(intr, w, h)
        for th in (1, 2):
            out[f"{w}x{h} {n // 1000}k {th}t"] = time_kernel(tensors, intr, threads=th, repeats=repeats)
        if dump:
            arrays = [t.numpy() for t in tensors]
            rng = np.random.default_rng(0)
            grads = [rng.random((h, w, 3), dtype=np.float32), rng.random((h, w), dtype=np.float32),
                     rng.random((h, w), dtype=np.float32)]
            *res, state = ext.forward(*arrays, intr["fx"], intr["fy"], intr["cx"], intr["cy"], w, h, 1)
            res += list(ext.backward(state, *grads, arrays[0], arrays[1]))
            np.savez(f"{dump}_{w}_{n}.npz", *res)
    return out


def side_by_side(baseline: str, *, rounds: int, repeats: int) -> list[str]:
    """Baseline vs this checkout, kernel alone, alternating child processes; markdown lines."""
    import json
    import subprocess
    import tempfile
    from pathlib import Path

    here = Path(__file__).resolve().parents[1]
    load0 = load_average()
    lines = []
    with tempfile.TemporaryDirectory() as tmp:
        res = {("baseline", 0): [], ("new", 0): [], ("baseline", 1): [], ("new", 1): []}
        for r in range(rounds):
            for seed in (0, 1):
                for name, code in (("baseline", baseline), ("new", str(here))):
                    env = {**os.environ, "PYTHONPATH": code, "OMP_NUM_THREADS": "1", "MKL_NUM_THREADS": "1",
                           "OMP_WAIT_POLICY": "PASSIVE"}
                    dump = f"{tmp}/{name}_s{seed}" if r == 0 else ""
                    cmd = [sys.executable, str(Path(__file__).resolve()), "--probe-kernel", str(seed), str(repeats),
                           dump or "-"]
                    proc = subprocess.run(cmd, env=env, cwd=code, capture_output=True, text=True, timeout=1800)
                    if proc.returncode:
                        raise RuntimeError(f"kernel probe in {code} failed:\n{proc.stderr[-3000:]}")
                    res[(name, seed)].append(json.loads(proc.stdout.strip().splitlines()[-1]))
                    print(f"  round {r} seed {seed} {name} done (load {load_average()})", flush=True)
        load1 = load_average()
        lines += [f"### Kernel before / after (`--baseline {baseline}`)", "",
                  f"Kernel alone (forward + backward, no autograd), median of {repeats} runs per process, median over "
                  f"{rounds} alternating processes per side; CPU = process CPU time (all threads), the figure least "
                  f"hurt by the shared machine. Load average {load0} at the start, {load1} at the end (2 cores).", "",
                  "| split | case | threads | baseline wall ms | new wall ms | baseline CPU ms | new CPU ms | "
                  "new / baseline (CPU) |", "|---|---|---|---|---|---|---|---|"]
        for seed in (0, 1):
            split = "measured on (seed 0)" if seed == 0 else "held back (seed 1)"
            for key in res[("baseline", seed)][0]:
                b = np.median([x[key] for x in res[("baseline", seed)]], axis=0)
                n = np.median([x[key] for x in res[("new", seed)]], axis=0)
                case, th = key.rsplit(" ", 1)
                lines.append(f"| {split} | {case} | {th[:-1]} | {b[0]:.2f} | {n[0]:.2f} | {b[1]:.2f} | {n[1]:.2f} | "
                             f"**{n[1] / b[1]:.2f}** |")
        worst = {}
        for seed in (0, 1):
            for w, h, n in SIDE_CASES:
                a = np.load(f"{tmp}/baseline_s{seed}_{w}_{n}.npz")
                b = np.load(f"{tmp}/new_s{seed}_{w}_{n}.npz")
                for k, name in zip(a.files, ("color", "depth", "silhouette", "grad means", "grad cov", "grad colors",
                                             "grad opacities")):
                    rel = float(np.abs(a[k] - b[k]).max() / max(1e-30, float(np.abs(a[k]).max())))
                    worst[name] = max(worst.get(name, 0.0), rel)
        lines += ["", "Largest difference new vs baseline over all cases, relative to the largest magnitude: " +
                  ", ".join(f"{k} {v:.1e}" for k, v in worst.items()) + "."]
    return lines


def builds_side_by_side(baseline: str, *, workdir: str, frames_160: int = 100, frames_320: int = 60) -> list[str]:
    """Whole `fast` office builds (bench_speed's probe: `mapper build`'s code path, --poses slam, no segmentation),
    baseline then this checkout, at 160x120 and 320x240; markdown lines."""
    import json
    import subprocess
    from pathlib import Path

    from bench.bench_speed import _log

    here = Path(__file__).resolve().parents[1]
    probe = here / "bench" / "_speed_probe.py"
    lines = ["", "### Whole `fast` office builds (`--builds`), baseline then new, one process each", "",
             "bench/_speed_probe.py build (the `mapper build` code path, `--poses slam`, no segmentation, mapping "
             "concurrent with tracking), 300-frame office log with Kinect-like depth noise, first N frames. CPU = "
             "process CPU time (both threads) per frame; mapping = the stage's own wall s/frame.", "",
             "| size | frames | code | s/frame | CPU s/frame | tracking s/frame | mapping s/frame | ATE cm | PSNR dB | "
             "load after |", "|---|---|---|---|---|---|---|---|---|---|"]
    for (w, h), nf in (((160, 120), frames_160), ((320, 240), frames_320)):
        log = _log(Path(workdir), "office", w, h)
        for name, code in (("baseline", baseline), ("new", str(here))):
            out = Path(workdir) / f"raster_build_{name}_{w}"
            subprocess.run(["rm", "-rf", str(out)], check=True)
            env = {**os.environ, "PYTHONPATH": code, "OMP_NUM_THREADS": "1", "MKL_NUM_THREADS": "1"}
            proc = subprocess.run([sys.executable, str(probe), "build", str(log), str(out), "fast", str(nf)], env=env,
                                  cwd=code, capture_output=True, text=True, timeout=3600)
            if proc.returncode:
                raise RuntimeError(f"build probe in {code} failed:\n{proc.stderr[-3000:]}")
            x = json.loads(proc.stdout.strip().splitlines()[-1])
            load = load_average()
            print(f"  build {w}x{h} {name}: {json.dumps(x)} load {load}", flush=True)
            lines.append(f"| {w}x{h} | {x['frames']} | {name} | {x['s_per_frame']:.3f} | {x['cpu_s_per_frame']:.3f} | "
                         f"{x['tracking_s_per_frame']:.3f} | {x['mapping_s_per_frame']:.3f} | {x['ate_cm']:.3f} | "
                         f"{x['psnr_db']:.2f} | {load} |")
    return lines


def _torch_twin():
    try:
        from splatraster._torch import rasterize_camera_torch
    except ImportError:
        return None
    return rasterize_camera_torch


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--quick", action="store_true", help="fewer repeats and a smaller scaling grid")
    ap.add_argument("--repeats", type=int, default=None, help="timed repeats per case (median reported)")
    ap.add_argument("--no-write", action="store_true", help="print only, leave bench/RESULTS.md alone")
    ap.add_argument("--omp-passive", action="store_true",
                    help="run with OMP_WAIT_POLICY=PASSIVE (idle OpenMP threads sleep instead of spinning)")
    ap.add_argument("--baseline", default=None,
                    help="a checkout (extension built) to compare the kernel against, side by side")
    ap.add_argument("--builds", action="store_true",
                    help="with --baseline: also whole `fast` office builds at 160x120 and 320x240, baseline then new")
    ap.add_argument("--workdir", default=os.path.join(tempfile.gettempdir(), "goslam-bench-speed"),
                    help="where --builds keeps its simulated logs (shared with bench_speed)")
    ap.add_argument("--probe-kernel", nargs=3, metavar=("SEED", "REPEATS", "DUMP"), help=argparse.SUPPRESS)
    args = ap.parse_args(argv)
    if args.probe_kernel:
        import json

        seed, reps, dump = args.probe_kernel
        print(json.dumps(probe_kernel(int(seed), int(reps), None if dump == "-" else dump)))
        return 0
    if not _raster_native.available():
        print("native extension not built: pip install --no-build-isolation -e .", file=sys.stderr)
        return 1
    repeats = args.repeats or (3 if args.quick else 5)
    native = _raster_native.rasterize_camera_native
    twin = _torch_twin()
    threads = _raster_native.default_num_threads()
    load = load_average()
    flags = ((" --quick" if args.quick else "") + (" --omp-passive" if args.omp_passive else "") +
             (f" --baseline {args.baseline}" if args.baseline else "") + (" --builds" if args.builds else ""))
    lines = [f"## Native CPU rasterizer (`python -m bench.bench_raster_native{flags}`)", "",
             f"Machine: {platform.machine()}, {os.cpu_count()} logical CPUs (load average {load} at start: "
             f"the cores are shared, so wall times carry contention), native kernel on {threads} OpenMP threads, "
             f"torch {torch.__version__} ({torch.get_num_threads()} intra-op threads), "
             f"OMP_WAIT_POLICY={_OMP_POLICY}, native kernels {_raster_native._ext.isa()}. Room scene seeded from a depth "
             "image (scale = depth / focal, like SplaTAM), rendered 5 cm / 2 deg off the seeding pose; forward + "
             f"backward of a loss on colour, depth and silhouette; median of {repeats} runs (best in brackets), CPU = "
             "process CPU time of all threads.", ""]

    def fmt(t: Timing) -> str:
        return f"{t.fwd_ms:.1f} | {t.total_ms:.1f} ({t.best_total_ms:.1f}) | {t.cpu_total_ms:.1f}"

    header = ("| case | rasterizer | fwd ms | fwd+bwd ms (best) | fwd+bwd CPU ms |\n"
              "|---|---|---|---|---|")
    lines.append(header)
    # Headline: 160x120, 20k Gaussians, native vs the torch twin side by side (or the reference on a small case).
    tensors, intr = room_scene(20_000)
    nat = time_fwd_bwd(native, tensors, intr, repeats=repeats)
    print(f"native 160x120 20k: forward {nat.fwd_ms:.1f} ms, forward+backward {nat.total_ms:.1f} ms "
          f"(best {nat.best_total_ms:.1f}, CPU {nat.cpu_total_ms:.1f})")
    lines.append(f"| 160x120, 20k Gaussians | native C++ | {fmt(nat)} |")
    for th in sorted({1, threads}):
        kw, kc = time_kernel(tensors, intr, threads=th, repeats=repeats)
        print(f"native kernel alone, {th} thread(s): forward+backward {kw:.1f} ms wall, {kc:.1f} ms CPU")
        lines.append(f"| 160x120, 20k Gaussians | native kernel alone, no autograd, {th} thread(s) | | {kw:.1f} | "
                     f"{kc:.1f} |")
    if twin is not None:
        tw = time_fwd_bwd(twin, tensors, intr, repeats=max(1, repeats // 2))
        ratio, best_ratio = tw.total_ms / nat.total_ms, tw.best_total_ms / nat.best_total_ms
        print(f"torch  160x120 20k: forward {tw.fwd_ms:.1f} ms, forward+backward {tw.total_ms:.1f} ms "
              f"(best {tw.best_total_ms:.1f}) -> native x{ratio:.1f} (best vs best x{best_ratio:.1f})")
        lines.append(f"| 160x120, 20k Gaussians | torch tiled twin | {fmt(tw)} |")
        lines += ["", f"Speed-up of native over the torch twin, forward+backward: **{ratio:.1f}x** (medians), "
                  f"{best_ratio:.1f}x (best runs), {tw.cpu_total_ms / nat.cpu_total_ms:.1f}x (CPU time)."]
    else:
        from splatraster._reference import rasterize_camera_reference

        small, sintr = room_scene(1_000, width=40, height=30)
        ns = time_fwd_bwd(native, small, sintr, repeats=repeats)
        rs = time_fwd_bwd(rasterize_camera_reference, small, sintr, repeats=1, warmup=0)
        print(f"(torch twin missing) reference 40x30 1k: {rs.total_ms:.0f} ms vs native {ns.total_ms:.2f} ms")
        lines.append(f"| 40x30, 1k Gaussians | native C++ | {fmt(ns)} |")
        lines.append(f"| 40x30, 1k Gaussians | brute-force reference | {fmt(rs)} |")
        lines += ["", "The torch tiled twin was not importable, so the side-by-side is against the brute-force "
                  f"reference on a small case: **{rs.total_ms / ns.total_ms:.0f}x**."]

    # Scaling grid, native only.
    counts = (5_000, 20_000) if args.quick else (5_000, 20_000, 80_000)
    sizes = ((80, 60), (160, 120)) if args.quick else ((80, 60), (160, 120), (320, 240))
    lines += ["", "Native scaling, forward+backward ms, median (forward ms in brackets):", "",
              "| Gaussians | " + " | ".join(f"{w}x{h}" for w, h in sizes) + " |",
              "|---|" + "---|" * len(sizes)]
    for n in counts:
        tensors, intr = room_scene(n)
        row = []
        for w, h in sizes:
            t = time_fwd_bwd(native, tensors, scaled_intrinsics(intr, w, h), repeats=repeats)
            print(f"native {w}x{h} {n // 1000}k: forward {t.fwd_ms:.1f} ms, forward+backward {t.total_ms:.1f} ms")
            row.append(f"{t.total_ms:.1f} ({t.fwd_ms:.1f})")
        lines.append(f"| {n // 1000}k | " + " | ".join(row) + " |")
    if args.baseline:
        lines += [""] + side_by_side(args.baseline, rounds=2 if args.quick else 3, repeats=repeats)
        if args.builds:
            lines += builds_side_by_side(args.baseline, workdir=args.workdir)
        print("\n".join(lines[-34:]))
    if not args.no_write:
        section = SECTION + ("_omp_passive" if args.omp_passive else "")
        write_section(section, "\n".join(lines))
        print("wrote section", section, "of bench/RESULTS.md")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
