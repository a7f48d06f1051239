"""Replica as rendered for NICE-SLAM / SplaTAM -> contract log.

Folder (one scene, e.g. room0/): results/frame%06d.jpg, results/depth%06d.png (uint16, 6553.5 units per metre),
traj.txt (one camera-to-world 4x4 per line, 16 numbers row-major, line i = frame i). Intrinsics from
cam_params.json ({"camera": {"w", "h", "fx", "fy", "cx", "cy", "scale"}}) in the folder or its parent (the
Replica download keeps it next to the scene folders), else the standard Replica camera: 1200x680, fx = fy = 600,
cx = 599.5, cy = 339.5; `scale` (default 6553.5) is the depth PNG's units per metre.

Poses: traj.txt holds world_from_camera with the OpenCV optical camera (x right, y down, z forward) -- NICE-SLAM
flips the y and z axes after loading to get its OpenGL convention, SplaTAM uses them as is -- so they go to /tf
as map <- camera_color_optical_frame unchanged. The renders have no clock: frame i is stamped i / 30 s.
The JPEG files are copied into the log byte for byte (CompressedImage jpeg), not re-encoded.
"""
from __future__ import annotations

import json
import re
from pathlib import Path

import numpy as np

from mapstore import Intrinsics

from ..ingest import DatasetError, ImageSizeMismatchError, LogWriter
from ._common import image_format, progress, read_depth_png, require_dir, require_file
from ._tum import ImportResult

REPLICA_INTRINSICS = Intrinsics(fx=600.0, fy=600.0, cx=599.5, cy=339.5, width=1200, height=680)
REPLICA_DEPTH_SCALE = 6553.5
FRAME_PERIOD_NS = 1_000_000_000 / 30.0


def replica_intrinsics(src_dir) -> tuple[Intrinsics, float, str]:
    """(intrinsics, depth units per metre, source) for a Replica scene folder."""
    src = Path(src_dir)
    for path in (src / "cam_params.json", src.parent / "cam_params.json"):
        if not path.is_file():
            continue
        try:
            cam = json.loads(path.read_text())["camera"]
            intr = Intrinsics(fx=float(cam["fx"]), fy=float(cam["fy"]), cx=float(cam["cx"]), cy=float(cam["cy"]),
                              width=int(cam["w"]), height=int(cam["h"]))
            scale = float(cam.get("scale", REPLICA_DEPTH_SCALE))
        except (json.JSONDecodeError, KeyError, TypeError, ValueError) as exc:
            raise DatasetError(
                path, f'expected {{"camera": {{"w", "h", "fx", "fy", "cx", "cy", "scale"}}}} ({exc!r})') from None
        if intr.fx <= 0 or intr.fy <= 0 or intr.width <= 0 or intr.height <= 0 or scale <= 0:
            raise DatasetError(path, "camera values must be positive")
        return intr, scale, str(path.name if path.parent == src else f"../{path.name}")
    return REPLICA_INTRINSICS, REPLICA_DEPTH_SCALE, "Replica default"


def _read_traj(path: Path) -> list[np.ndarray]:
    poses = []
    for n, line in enumerate(path.read_text().splitlines(), 1):
        if not line.strip():
            continue
        try:
            vals = [float(v) for v in line.split()]
        except ValueError:
            raise DatasetError(f"{path}:{n}", "non-numeric value") from None
        if len(vals) != 16:
            raise DatasetError(f"{path}:{n}", f"expected 16 numbers (a row-major 4x4), got {len(vals)}")
        m = np.array(vals, dtype=np.float64).reshape(4, 4)
        r = m[:3, :3]
        if not np.all(np.isfinite(m)) or not np.allclose(r @ r.T, np.eye(3), atol=1e-4) \
                or not np.allclose(m[3], [0, 0, 0, 1], atol=1e-6):
            raise DatasetError(f"{path}:{n}", "not a rigid camera-to-world transform")
        # Renders print rotations with ~1e-7 error: re-orthonormalise so /tf gets an exact rotation.
        u, _, vt = np.linalg.svd(r)
        m[:3, :3] = u @ vt
        poses.append(m)
    return poses


def import_replica(src_dir, out, *, depth_format: str = "16UC1") -> ImportResult:
    """Convert a NICE-SLAM/SplaTAM Replica scene folder to a contract log at `out` (atomic)."""
    src = require_dir(src_dir)
    results = src / "results"
    if not results.is_dir():
        raise DatasetError(results, "missing results/ folder (frame%06d.jpg, depth%06d.png)")
    traj_path = require_file(src / "traj.txt", "traj.txt (camera-to-world poses)")
    pat = re.compile(r"^frame(\d+)\.(jpg|jpeg|png)$")
    frames = sorted((int(m.group(1)), p) for p in results.iterdir() if (m := pat.match(p.name)))
    if not frames:
        raise DatasetError(results, "holds no frame%06d.jpg images")
    poses = _read_traj(traj_path)
    last = frames[-1][0]
    if len(poses) <= last:
        raise DatasetError(traj_path, f"has {len(poses)} poses but the images go up to frame {last}")
    intr, scale, source = replica_intrinsics(src)

    out = Path(out)
    with LogWriter(out) as w:
        w.write_camera_info(intr, stamp_ns=0)
        for idx, rgb_path in progress(frames, total=len(frames), desc=f"import replica {src.name}"):
            stamp = int(round(idx * FRAME_PERIOD_NS))
            depth_path = require_file(results / f"depth{idx:06d}.png", f"depth image of frame {idx}")
            depth = read_depth_png(depth_path, scale)
            if depth.shape != (intr.height, intr.width):
                raise DatasetError(depth_path, f"depth is {depth.shape[1]}x{depth.shape[0]}, the camera is "
                                               f"{intr.width}x{intr.height} ({source})")
            try:
                w.write_frame(stamp_ns=stamp, rgb=None, depth_m=depth, world_from_camera=poses[idx],
                              color_format=image_format(rgb_path), color_data=rgb_path.read_bytes(),
                              depth_format=depth_format)
            except ImageSizeMismatchError as exc:
                raise DatasetError(rgb_path, f"{exc} ({source})") from None
            except (OSError, ValueError) as exc:
                raise DatasetError(rgb_path, f"colour image does not decode ({exc})") from None
    return ImportResult(out, len(frames), len(frames), intr, source)
