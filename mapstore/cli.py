"""`mapstore` command line (CONTRACT.md section 2): typed functions behind a thin argparse shell.

Exit status: 0 ok; 2 bad usage or bad input (not a map, damaged or too new a map, bad flag), one line on stderr;
1 internal failure. `verify` exits 1 when the map is damaged and names each damaged file.
"""
from __future__ import annotations

import argparse
import hashlib
import json
import sys
from pathlib import Path

import numpy as np

from . import _manifest as mf
from ._camera import matrix_to_quat
from ._errors import CorruptMapError, MapInputError
from ._atomic import atomic_write, write_bytes_atomic
from ._reader import Map, open_map
from ._types import keyframe_quality_summary


# -- typed functions ------------------------------------------------------------------------------------------------
def _dir_sizes(path: Path) -> dict[str, int]:
    sizes = {"sqlite": 0, "splats": 0, "classes": 0, "keyframes": 0, "other": 0}
    for rel in mf.list_files(path):
        n = (path / rel).stat().st_size
        key = ("sqlite" if rel == mf.SQLITE else "splats" if rel in (mf.PLY, "splats.npz")
               else "classes" if rel in (mf.FAISS, "classes.npy") else "keyframes"
               if rel.startswith(mf.KEYFRAMES_DIR + "/") else "other")
        sizes[key] += n
    sizes["manifest"] = (path / mf.MANIFEST).stat().st_size
    sizes["total"] = sum(sizes.values())
    return sizes


def _segmentation_summary(m: Map) -> dict | None:
    """How many keyframes carry a segmentation image, their size(s) and bytes; None when none does."""
    kfs = [k for k in m.keyframes if k.segmentation_file is not None]
    if not kfs:
        return None
    sizes = sorted({(k.segmentation_intrinsics.width, k.segmentation_intrinsics.height) for k in kfs})
    files = m.manifest.get("files", {})
    return {"keyframes": len(kfs), "sizes": [list(s) for s in sizes],
            "bytes": int(sum(files.get(k.segmentation_file, {}).get("size", 0) for k in kfs))}


def inspect_map(m: Map) -> dict:
    """Summary of an open map: counts, classes, sizes in bytes, metrics."""
    man = m.manifest
    fp = m.frame_poses()
    return {
        "path": str(m.path),
        "format_version": m.format_version,
        "creator": man.get("creator") or man.get("created_by"),
        "created_utc": man.get("created_utc"),
        "source_log": man.get("source_log"),
        "intrinsics": m.intrinsics.to_dict(),
        "frames": len(fp),
        "keyframes": len(m.keyframes),
        "splats": len(m.splats),
        "isotropic": bool(m.splats.isotropic),
        "objects": len(m.objects),
        "observations": len(m.observations),
        "classes": [{"label": c.label, "objects": c.object_count} for c in m.classes],
        "embedder": m.embedder,
        "sizes_bytes": _dir_sizes(m.path),
        "segmentation_images": _segmentation_summary(m),
        "metrics": m.metrics,
        # Per-keyframe render quality of the final map (mapper build): the summary, then every keyframe's row;
        # None / [] for maps written before it was stored.
        "keyframe_quality": keyframe_quality_summary(m.keyframe_quality),
        "keyframe_quality_rows": [r.to_dict() for r in m.keyframe_quality],
        # The resolved config tree the map was built with (preset + --config), as `mapper build` stored it.
        "config": m.config.get("build"),
    }


def _config_lines(tree: dict, prefix: str = "") -> list[str]:
    """One line per table of a config tree: `[slam.tracking] align = "rgbd", iterations = 10, ...`."""
    scalars = {k: v for k, v in tree.items() if not isinstance(v, dict)}
    lines = []
    if scalars:
        body = ", ".join(f"{k} = {json.dumps(v)}" for k, v in scalars.items())
        lines.append(f"[{prefix}] {body}" if prefix else body)
    for k, v in tree.items():
        if isinstance(v, dict):
            lines += _config_lines(v, f"{prefix}.{k}" if prefix else k)
    return lines


def objects_rows(m: Map) -> list[dict]:
    """One row per object: id, label, box (metres, world), centroid, splat count, keyframes that show it."""
    shown: dict[int, set[int]] = {}
    for ob in m.observations:
        shown.setdefault(ob.object_id, set()).add(ob.keyframe_id)
    return [{"id": o.id, "label": o.label, "bbox_min": [float(v) for v in o.bbox_min],
             "bbox_max": [float(v) for v in o.bbox_max], "center": [float(v) for v in o.centroid],
             "splat_count": int(o.splat_count), "keyframes": sorted(shown.get(o.id, ()))} for o in m.objects]


def export_ply(m: Map, out: Path, *, sh_degree: int = 0, axes: str = "z-up") -> Path:
    """Write the map's splats as a 3DGS-convention PLY (with the extra `object_id` property) to `out`, atomically.

    sh_degree 0: the map's own layout; 3: the 62 fields of the INRIA 3DGS layout (f_rest_* zero), which its loader
    and gsplat-based viewers require. axes "z-up" (the map's frame) or "opencv" (y down, z forward, as COLMAP
    scenes). A version-2 map's splats.ply has its sha256 checked against the manifest on the way.
    """
    from . import _ply

    out = Path(out)
    _ply.export_fields(sh_degree)   # refuse a bad option before creating anything
    if axes not in _ply.EXPORT_AXES:
        raise MapInputError(f"--axes must be one of {list(_ply.EXPORT_AXES)}, got {axes!r}")
    verbatim = m.format_version >= 2 and sh_degree == 0 and axes == "z-up"
    if m.format_version >= 2 and not verbatim:
        _check_ply_sha256(m, None)
    with atomic_write(out) as f:
        if verbatim:
            _check_ply_sha256(m, f)
        else:
            _ply.write_export(f, m.splats, sh_degree=sh_degree, axes=axes)
    return out


def _check_ply_sha256(m: Map, copy_to) -> None:
    """Hash the map's splats.ply against its manifest, copying it to the open file `copy_to` when given."""
    h = hashlib.sha256()
    with open(m.path / mf.PLY, "rb") as src:
        while chunk := src.read(1 << 20):
            h.update(chunk)
            if copy_to is not None:
                copy_to.write(chunk)
    if h.hexdigest() != m.manifest["files"][mf.PLY]["sha256"]:
        raise CorruptMapError(mf.PLY, "sha256 does not match the manifest: refusing to export it")


def trajectory_tum(m: Map) -> list[str]:
    """The estimated trajectory as TUM lines `t tx ty tz qx qy qz qw` (t in seconds); keyframe poses when the
    map stores no per-frame poses."""
    fp = m.frame_poses()
    if len(fp):
        stamps, poses = fp.stamps_ns, fp.world_from_camera
    else:
        stamps = np.array([k.stamp_ns for k in m.keyframes], dtype=np.int64)
        poses = np.array([k.world_from_camera for k in m.keyframes]).reshape(-1, 4, 4)
    lines = []
    for s, p in zip(stamps, poses):
        w, x, y, z = matrix_to_quat(p[:3, :3])
        t = p[:3, 3]
        lines.append(f"{int(s) // 10**9}.{int(s) % 10**9:09d} {t[0]:.9f} {t[1]:.9f} {t[2]:.9f} "
                     f"{x:.9f} {y:.9f} {z:.9f} {w:.9f}")
    return lines


def write_text_atomic(out: Path, text: str) -> Path:
    return write_bytes_atomic(out, text.encode("utf-8"))


# -- shell ----------------------------------------------------------------------------------------------------------
def _goslam_version() -> str:
    from importlib.metadata import PackageNotFoundError, version

    try:
        return version("goslam")
    except PackageNotFoundError:   # run from a source tree that was never installed
        return "unknown"


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(prog="mapstore", description="Inspect, check and export goslam maps.")
    parser.add_argument("--version", action="version", version=f"%(prog)s (goslam) {_goslam_version()}")
    sub = parser.add_subparsers(dest="command", required=True)
    p = sub.add_parser("inspect", help="summary: frames, keyframes, splats, objects, classes, sizes, metrics")
    p.add_argument("map_dir", type=Path)
    p.add_argument("--json", action="store_true")
    p = sub.add_parser("objects", help="one row per object: id, label, box, splat count, keyframes")
    p.add_argument("map_dir", type=Path)
    p.add_argument("--json", action="store_true")
    p = sub.add_parser("export", help="write the splats as a 3DGS-convention PLY and/or the map as Foxglove MCAP")
    p.add_argument("map_dir", type=Path)
    p.add_argument("--ply", type=Path, metavar="OUT.ply")
    p.add_argument("--sh-degree", type=int, choices=[0, 3], default=0,
                   help="PLY: 3 writes the 62 INRIA 3DGS fields (f_rest_* zero) its loader requires (default 0)")
    p.add_argument("--axes", choices=["z-up", "opencv"], default="z-up",
                   help="PLY: the map's z-up frame, or OpenCV/COLMAP (y down, z forward) (default z-up)")
    p.add_argument("--mcap", type=Path, metavar="OUT.mcap",
                   help="the map as Foxglove messages: splats, object boxes, trajectory, keyframes, transforms")
    p.add_argument("--max-splats", type=int, metavar="N", help="MCAP: thin the point cloud to at most N points")
    p.add_argument("--json", action="store_true")
    p = sub.add_parser("view", help="serve the map live to Foxglove over its WebSocket protocol")
    p.add_argument("map_dir", type=Path)
    p.add_argument("--host", default="127.0.0.1", help="address to listen on (default 127.0.0.1)")
    p.add_argument("--port", type=int, default=8765, help="WebSocket port; 0 picks a free one (default 8765)")
    p.add_argument("--keyframe-period", type=float, default=1.0, metavar="S",
                   help="seconds per keyframe of the camera loop; 0 shows the first only (default 1)")
    p.add_argument("--max-splats", type=int, metavar="N", help="thin the point cloud to at most N points")
    p.add_argument("--json", action="store_true", help="print the address as one JSON line")
    p = sub.add_parser("render", help="top-down view (default) or a keyframe re-rendered from the map")
    p.add_argument("map_dir", type=Path)
    p.add_argument("--out", required=True, type=Path, metavar="OUT.png")
    g = p.add_mutually_exclusive_group()
    g.add_argument("--keyframe", type=int, metavar="K")
    g.add_argument("--top-down", action="store_true")
    p.add_argument("--highlight", metavar="TEXT", help="emphasise the objects whose label matches TEXT")
    p.add_argument("--size", type=int, default=800, help="top-down picture size in pixels (square)")
    p.add_argument("--max-z", type=float, default=None, metavar="M", help="top-down: drop splats above M metres")
    p.add_argument("--device", default="cpu", choices=["cpu", "cuda"])
    p.add_argument("--json", action="store_true", help="print what was written (and highlighted) as JSON")
    p = sub.add_parser("verify", help="integrity check (hashes, sqlite, PLY); exit 1 on damage")
    p.add_argument("map_dir", type=Path)
    p.add_argument("--json", action="store_true")
    p = sub.add_parser("trajectory", help="estimated camera trajectory in TUM format")
    p.add_argument("map_dir", type=Path)
    p.add_argument("--out", type=Path, metavar="FILE")
    p.add_argument("--json", action="store_true", help="print the poses as JSON rows instead of TUM lines")
    p = sub.add_parser("migrate", help="rewrite a version-1 map as the current format (in place or to --out)")
    p.add_argument("map_dir", type=Path)
    p.add_argument("--out", type=Path, metavar="MAP_DIR")
    p.add_argument("--json", action="store_true")
    return parser


def _print_inspect(info: dict) -> None:
    print(f"map          {info['path']}  (format v{info['format_version']})")
    if info.get("source_log"):
        src = info["source_log"]
        print(f"source log   {src['path'] if isinstance(src, dict) else src}")
    i = info["intrinsics"]
    print(f"camera       {i['width']}x{i['height']}  fx={i['fx']:.2f} fy={i['fy']:.2f} cx={i['cx']:.2f} cy={i['cy']:.2f}")
    print(f"frames       {info['frames']}")
    print(f"keyframes    {info['keyframes']}")
    print(f"splats       {info['splats']} ({'isotropic' if info['isotropic'] else 'anisotropic'})")
    print(f"objects      {info['objects']}  ({info['observations']} observations)")
    labels = ", ".join(f"{c['label']} ({c['objects']})" for c in info["classes"])
    print(f"classes      {len(info['classes'])}{': ' + labels if labels else ''}"
          f"{'  [' + info['embedder'] + ']' if info['embedder'] else ''}")
    seg = info.get("segmentation_images")
    if seg:
        px = ", ".join(f"{w}x{h}" for w, h in seg["sizes"])
        print(f"seg. images  {seg['keyframes']} keyframes at {px}  ({seg['bytes'] / seg['keyframes'] / 1e3:.1f} kB each,"
              f" for query-time re-segmentation)")
    s = info["sizes_bytes"]
    print("sizes        " + "  ".join(f"{k} {v / 1e6:.2f} MB" for k, v in s.items() if v))
    for k, v in info["metrics"].items():
        print(f"metric       {k} = {v}")
    q = info.get("keyframe_quality")
    if q:
        fmt = lambda x, unit: "n/a" if x is None else f"{x:.2f} {unit}"  # noqa: E731
        print(f"kf quality   {q['keyframes']} keyframes: mean PSNR {fmt(q['psnr_db_mean'], 'dB')}, depth L1 "
              f"{fmt(q['depth_l1_cm_mean'], 'cm')}, {len(q['degenerate'])} degenerate"
              + (f" ({', '.join(map(str, q['degenerate'][:20]))}{', ...' if len(q['degenerate']) > 20 else ''})"
                 if q["degenerate"] else ""))
        for r in q["worst"]:
            print(f"kf worst     keyframe {r['keyframe']}: PSNR {fmt(r['psnr_db'], 'dB')}, depth L1 "
                  f"{fmt(r['depth_l1_cm'], 'cm')}, render std {r['render_std']:.1f}, one Gaussian covers "
                  f"{100 * r['max_coverage']:.0f}%{'  DEGENERATE' if r['degenerate'] else ''}")
    if info.get("config"):
        for line in _config_lines(info["config"]):
            print(f"config       {line}")


def _run(args) -> int:
    if args.command == "verify":
        from ._verify import verify

        rep = verify(args.map_dir)
        if args.json:
            print(json.dumps(rep.to_dict(), indent=2))
        elif rep.ok:
            print(f"OK {args.map_dir}: format v{rep.format_version}, {rep.files_checked} files checked")
            for n in rep.notes:
                print(f"note: {n}")
        else:
            for p in rep.problems:
                print(f"DAMAGED {p.file}: {p.detail}", file=sys.stderr)
            for n in rep.notes:
                print(f"note: {n}", file=sys.stderr)
        return 0 if rep.ok else 1
    if args.command == "migrate":
        from ._migrate import migrate

        out = migrate(args.map_dir, out=args.out)
        if args.json:
            print(json.dumps({"map": str(args.map_dir), "out": str(out), "format_version": mf.FORMAT_VERSION}))
        else:
            print(f"migrated {args.map_dir} -> {out} (format v{mf.FORMAT_VERSION})")
        return 0
    with open_map(args.map_dir) as m:
        if args.command == "inspect":
            info = inspect_map(m)
            print(json.dumps(info, indent=2)) if args.json else _print_inspect(info)
        elif args.command == "objects":
            rows = objects_rows(m)
            if args.json:
                print(json.dumps(rows, indent=2))
            else:
                print(f"{'id':>5}  {'label':<20} {'splats':>8}  {'box min (m)':<24} {'box max (m)':<24} keyframes")
                for r in rows:
                    fmt = lambda v: " ".join(f"{x:7.2f}" for x in v)  # noqa: E731
                    kfs = ",".join(map(str, r["keyframes"][:12])) + ("..." if len(r["keyframes"]) > 12 else "")
                    print(f"{r['id']:>5}  {r['label']:<20} {r['splat_count']:>8}  {fmt(r['bbox_min']):<24} "
                          f"{fmt(r['bbox_max']):<24} {kfs}")
        elif args.command == "export":
            if args.ply is None and args.mcap is None:
                raise MapInputError("export needs --ply OUT.ply and/or --mcap OUT.mcap")
            done: dict = {}
            if args.ply is not None:
                out = export_ply(m, args.ply, sh_degree=args.sh_degree, axes=args.axes)
                done["ply"] = {"path": str(out), "splats": len(m.splats), "sh_degree": args.sh_degree,
                               "axes": args.axes}
                if not args.json:
                    print(f"wrote {out} ({len(m.splats)} splats, SH degree {args.sh_degree}, axes {args.axes})")
            if args.mcap is not None:
                from ._foxglove import export_mcap

                res = export_mcap(m, args.mcap, max_splats=args.max_splats)
                done["mcap"] = {"path": str(res.path), "messages": res.messages, "size_bytes": res.size_bytes}
                if not args.json:
                    print(f"wrote {res.path} ({sum(res.messages.values())} messages on {len(res.messages)} "
                          f"topics, {res.size_bytes / 1e6:.2f} MB)")
            if args.json:
                print(json.dumps(done))
        elif args.command == "view":
            _serve_view(m, args)
        elif args.command == "trajectory":
            lines = trajectory_tum(m)
            if args.json:
                text = json.dumps([_tum_row(line) for line in lines]) + "\n"
            else:
                text = "# timestamp tx ty tz qx qy qz qw\n" + "".join(l + "\n" for l in lines)
            if args.out:
                write_text_atomic(args.out, text)
            else:
                sys.stdout.write(text)
        elif args.command == "render":
            from ._render import match_objects, plugin_embedder, render_keyframe, render_top_down

            hot, how = (None, None)
            if args.highlight:
                embedder = plugin_embedder(m.embedder, device=args.device) if m.classes and m.embedder else None
                hot, how = match_objects(m, args.highlight, embedder=embedder)
                if not args.json:
                    print(f"highlight {args.highlight!r}: objects {hot} ({how})", file=sys.stderr)
            if args.keyframe is not None:
                img = render_keyframe(m, args.keyframe, out=args.out, highlight_ids=hot, device=args.device)
            else:
                img = render_top_down(m, out=args.out, highlight_ids=hot, size_px=args.size, max_z_m=args.max_z)
            if args.json:
                print(json.dumps({"out": str(args.out), "width": img.width, "height": img.height,
                                  "highlight": args.highlight, "highlighted_objects": hot, "matched_by": how}))
            else:
                print(f"wrote {args.out} ({img.width}x{img.height})")
    return 0


def _tum_row(line: str) -> dict:
    """One TUM line as a JSON row; the stamp as integer nanoseconds (a float would lose them)."""
    f = line.split()
    sec, _, frac = f[0].partition(".")
    return {"stamp_ns": int(sec) * 10**9 + int(frac.ljust(9, "0")[:9]),
            **dict(zip(("tx", "ty", "tz", "qx", "qy", "qz", "qw"), map(float, f[1:])))}


def _serve_view(m: Map, args) -> None:
    import signal
    import threading

    from ._view import MapView, ViewOptions

    stop = threading.Event()
    for sig in (signal.SIGINT, signal.SIGTERM):
        signal.signal(sig, lambda *_: stop.set())
    opts = ViewOptions(host=args.host, port=args.port, keyframe_period_s=args.keyframe_period,
                       max_splats=args.max_splats, name=f"goslam {m.path.name}")
    with MapView(m, options=opts) as view:
        if args.json:
            print(json.dumps({"url": view.url, "host": args.host, "port": view.port, "map": str(m.path)}), flush=True)
        else:
            print(f"serving {m.path} to Foxglove on {view.url} (Open connection > Foxglove WebSocket); "
                  f"Ctrl-C stops", flush=True)
        stop.wait()


def main(argv: list[str] | None = None) -> int:
    from schemas import report_error

    args = build_parser().parse_args(argv)
    try:
        return _run(args)
    except BaseException as exc:   # noqa: BLE001  (the one error rule: schemas.report_error)
        return report_error(exc, prog=f"mapstore {args.command}")


if __name__ == "__main__":
    sys.exit(main())
