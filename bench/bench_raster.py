"""Rasterizer forward+backward time: torch vs native side by side, and scaling in Gaussians and resolution.

    python -m bench.bench_raster [--quick] [--device cpu|cuda] [--repeats N]

The scene is SLAM-like: Gaussians back-projected from a synthetic depth image with SplaTAM's scale = depth / focal,
so the footprint per Gaussian is what tracking and mapping see. Writes the `bench_raster` section of bench/RESULTS.md.
"""
from __future__ import annotations

import argparse
import platform
import time

import torch

from bench._results import write_section
from splatraster._project import to_camera
from splatraster._dispatch import native_available
from splatraster._torch import rasterize_camera_torch


def slam_like_scene(n: int, width: int, height: int, *, device: str, seed: int = 0):
    """n Gaussians covering a width x height view of a box-shaped room, one-pixel footprints at 160 px width."""
    g = torch.Generator().manual_seed(seed)
    f = 0.9 * width
    u = torch.rand(n, generator=g) * width
    v = torch.rand(n, generator=g) * height
    depth = 1.5 + 1.5 * torch.rand(n, generator=g)
    x = (u - width / 2) * depth / f
    y = (v - height / 2) * depth / f
    means = torch.stack([x, y, depth], 1)
    # SplaTAM initial scale is depth / focal at the *mapping* resolution; keep it in metres, independent of width.
    log_scales = torch.log(depth / (0.9 * 160.0))[:, None] + 0.3 * torch.randn(n, 1, generator=g)
    colors = torch.rand(n, 3, generator=g)
    opacities = torch.sigmoid(torch.randn(n, generator=g) + 1.0)
    intr = dict(fx=f, fy=f, cx=width / 2 - 0.5, cy=height / 2 - 0.5, width=width, height=height)
    return [t.to(device) for t in (means, log_scales, colors, opacities)], intr


def time_fwd_bwd(fn, scene, intr, *, repeats: int) -> float:
    """Median seconds for one forward + backward of an L1 loss through to_camera and `fn`."""
    means, log_scales, colors, opacities = [t.clone().requires_grad_(True) for t in scene]
    pose = torch.eye(4, device=means.device, requires_grad=True)
    times = []
    for i in range(repeats + 1):
        if means.device.type == "cuda":
            torch.cuda.synchronize()
        t0 = time.perf_counter()
        mc, cc = to_camera(means, log_scales, pose)
        color, depth, sil = fn(mc, cc, colors, opacities, **intr)
        loss = color.abs().sum() + depth.abs().sum() + sil.sum()
        loss.backward()
        if means.device.type == "cuda":
            torch.cuda.synchronize()
        if i:  # first run warms caches / allocator
            times.append(time.perf_counter() - t0)
    times.sort()
    return times[len(times) // 2]


def main(argv=None) -> int:
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--quick", action="store_true", help="fewer sizes and repeats (a few seconds)")
    p.add_argument("--device", default="cpu", choices=["cpu", "cuda"])
    p.add_argument("--repeats", type=int, default=None)
    p.add_argument("--threads", type=int, default=None,
                   help="torch intra-op threads (default: torch's); 1 is steadier on a shared, busy machine")
    p.add_argument("--no-write", action="store_true", help="print only, leave bench/RESULTS.md alone")
    args = p.parse_args(argv)
    if args.threads:
        torch.set_num_threads(args.threads)
    repeats = args.repeats or (2 if args.quick else 5)
    backends = {"torch": rasterize_camera_torch}
    if native_available() and args.device == "cpu":
        from splatraster._native import rasterize_camera_native  # type: ignore

        backends["native"] = rasterize_camera_native

    lines = []
    hw = f"{platform.processor() or platform.machine()}, torch {torch.__version__}, {torch.get_num_threads()} threads"
    if args.device == "cuda":
        hw = f"{torch.cuda.get_device_name()} , torch {torch.__version__}"
    lines.append(f"Device: {args.device} ({hw}). Median of {repeats} runs, forward + backward (L1 on colour, depth, "
                 f"silhouette) through `to_camera`; SLAM-like scene (scale = depth / focal).")
    lines.append("")

    # Headline: 160x120, 20k Gaussians, backends side by side in this run.
    scene, intr = slam_like_scene(20_000, 160, 120, device=args.device)
    head = {name: time_fwd_bwd(fn, scene, intr, repeats=repeats) for name, fn in backends.items()}
    lines.append("| 160x120, 20k Gaussians | fwd+bwd ms |")
    lines.append("|---|---|")
    for name, t in head.items():
        lines.append(f"| {name} | {t * 1e3:.1f} |")
    if "native" in head:
        lines.append(f"| ratio torch / native | {head['torch'] / head['native']:.1f}x |")
    else:
        lines.append("| native | not importable in this run |")
    lines.append("")

    counts = [5_000, 20_000] if args.quick else [5_000, 20_000, 80_000]
    sizes = [(80, 60), (160, 120)] if args.quick else [(80, 60), (160, 120), (320, 240)]
    names = list(backends)
    lines.append("Scaling (ms, fwd+bwd; " + " / ".join(names) + "):")
    lines.append("")
    lines.append("| Gaussians | " + " | ".join(f"{w}x{h}" for w, h in sizes) + " |")
    lines.append("|---|" + "---|" * len(sizes))
    for n in counts:
        row = [f"{n // 1000}k"]
        for w, h in sizes:
            scene, intr = slam_like_scene(n, w, h, device=args.device)
            ts = [time_fwd_bwd(backends[b], scene, intr, repeats=max(1, repeats // 2)) for b in names]
            row.append(" / ".join(f"{t * 1e3:.0f}" for t in ts))
        lines.append("| " + " | ".join(row) + " |")
        print(lines[-1], flush=True)
    md = "## bench_raster\n\n" + "\n".join(lines) + "\n"
    print(md)
    if not args.no_write:
        write_section("bench_raster", md)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
