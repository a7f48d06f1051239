"""TUM RGB-D (https://cvg.cit.tum.de/data/datasets/rgbd-dataset) -> contract log.

Folder: rgb.txt and depth.txt ("timestamp filename" per line, '#' comments), the PNGs they name, and optionally
groundtruth.txt ("timestamp tx ty tz qx qy qz qw"). Depth PNGs are uint16 with 5000 units per metre.

Association: each colour image gets the depth image nearest in time, one-to-one, at most 0.02 s away (what TUM's
associate.py does); unpaired colour images are dropped. The depth image is written at the colour image's stamp.
A frame's pose is the ground-truth sample nearest to its colour stamp within 0.02 s, else the frame has no pose.

Pose convention (TUM file format page): tx ty tz is the position of the colour camera's optical centre and
qx qy qz qw its orientation, both relative to the motion-capture world; the camera frame is the optical frame
(x right, y down, z forward). So each line is world_from_camera of the optical frame, written to /tf as
map <- camera_color_optical_frame unchanged (the mocap world has z up: camera heights are tz ~ 1-2 m).

Intrinsics, in order of precedence:
  1. `calibration.txt` or `camera.txt` in the folder: the first non-comment line holding at least four numbers
     is read as "fx fy cx cy" (the ETH3D / TUM-format convention; any further numbers, e.g. distortion, ignored);
  2. else the published ROS-default calibration of the sensor named by the folder (freiburg1/2/3, matched in the
     folder's name or a parent's), default freiburg1. Lens distortion is ignored (the pipeline assumes rectified
     images; freiburg3 sequences are already undistorted, fr1/fr2 have mild distortion).
"""
from __future__ import annotations

import re
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from mapstore import Intrinsics, pose_from_quat_trans

from ..ingest import DatasetError, ImageSizeMismatchError, LogWriter
from ..ingest import pair_nearest
from ._common import image_format, progress, read_depth_png, require_dir, require_file, seconds_to_ns

TUM_DEPTH_SCALE = 5000.0
MAX_DT_NS = 20_000_000
TUM_INTRINSICS = {   # fx, fy, cx, cy at 640 x 480
    "freiburg1": (517.3, 516.5, 318.6, 255.3),
    "freiburg2": (520.9, 521.0, 325.1, 249.7),
    "freiburg3": (535.4, 539.2, 320.1, 247.6),
}


@dataclass(frozen=True)
class ImportResult:
    out: Path
    frame_count: int
    posed_frame_count: int
    intrinsics: Intrinsics
    intrinsics_source: str        # e.g. "calibration.txt", "freiburg2 default", "cam_params.json"
    skipped: int = 0              # source frames dropped (no depth partner)


def _read_list(path: Path) -> list[tuple[int, str]]:
    out = []
    for n, line in enumerate(path.read_text().splitlines(), 1):
        line = line.strip()
        if not line or line.startswith("#"):
            continue
        parts = line.split()
        if len(parts) < 2:
            raise DatasetError(f"{path}:{n}", f"expected 'timestamp filename', got {line!r}")
        out.append((seconds_to_ns(parts[0], where=f"{path}:{n}"), parts[1]))
    if not out:
        raise DatasetError(path, "lists no images")
    return out


def _read_groundtruth(path: Path) -> tuple[np.ndarray, list[np.ndarray]]:
    stamps, poses = [], []
    for n, line in enumerate(path.read_text().splitlines(), 1):
        line = line.strip()
        if not line or line.startswith("#"):
            continue
        parts = line.split()
        if len(parts) != 8:
            raise DatasetError(f"{path}:{n}", f"expected 'timestamp tx ty tz qx qy qz qw', got {line!r}")
        try:
            tx, ty, tz, qx, qy, qz, qw = (float(v) for v in parts[1:])
        except ValueError:
            raise DatasetError(f"{path}:{n}", f"non-numeric value in {line!r}") from None
        q = np.array([qw, qx, qy, qz])
        if not np.all(np.isfinite(q)) or np.linalg.norm(q) < 1e-9:
            raise DatasetError(f"{path}:{n}", "quaternion is zero or not finite")
        stamps.append(seconds_to_ns(parts[0], where=f"{path}:{n}"))
        poses.append(pose_from_quat_trans(q, [tx, ty, tz]))
    order = np.argsort(np.asarray(stamps, dtype=np.int64), kind="stable")
    return np.asarray(stamps, dtype=np.int64)[order], [poses[i] for i in order]


def _calibration_file(src: Path) -> tuple[tuple[float, float, float, float], str] | None:
    for name in ("calibration.txt", "camera.txt"):
        path = src / name
        if not path.is_file():
            continue
        for line in path.read_text().splitlines():
            line = line.strip()
            if not line or line.startswith("#"):
                continue
            try:
                nums = [float(v) for v in re.split(r"[\s,]+", line) if v]
            except ValueError:
                continue
            if len(nums) >= 4:
                fx, fy, cx, cy = nums[:4]
                if fx <= 0 or fy <= 0:
                    raise DatasetError(path, f"focal lengths must be positive, got fx={fx} fy={fy}")
                return (fx, fy, cx, cy), name
        raise DatasetError(path, "holds no line 'fx fy cx cy'")
    return None


def tum_intrinsics(src_dir, width: int, height: int) -> tuple[Intrinsics, str]:
    """Intrinsics for a TUM folder and where they came from (see the module docstring)."""
    src = Path(src_dir)
    found = _calibration_file(src)
    if found is not None:
        (fx, fy, cx, cy), source = found
        return Intrinsics(fx, fy, cx, cy, width, height), source
    names = [p.name.lower() for p in (src.resolve(), *src.resolve().parents)]
    sensor = next((key for name in names for key in TUM_INTRINSICS if key in name or key.replace("freiburg", "fr")
                   + "_" in name), "freiburg1")
    fx, fy, cx, cy = TUM_INTRINSICS[sensor]
    if (width, height) != (640, 480):  # published values are for 640x480; scale for resized copies
        sx, sy = width / 640.0, height / 480.0
        fx, fy, cx, cy = fx * sx, fy * sy, (cx + 0.5) * sx - 0.5, (cy + 0.5) * sy - 0.5
    return Intrinsics(fx, fy, cx, cy, width, height), f"{sensor} default"


def import_tum(src_dir, out, *, depth_format: str = "16UC1") -> ImportResult:
    """Convert a TUM RGB-D sequence folder to a contract log at `out` (atomic)."""
    src = require_dir(src_dir)
    rgb_list = _read_list(require_file(src / "rgb.txt", "rgb.txt (colour image list)"))
    depth_list = _read_list(require_file(src / "depth.txt", "depth.txt (depth image list)"))
    gt_path = src / "groundtruth.txt"
    gt_stamps, gt_poses = _read_groundtruth(gt_path) if gt_path.is_file() else (np.zeros(0, np.int64), [])

    rgb_ns = np.array([s for s, _ in rgb_list], dtype=np.int64)
    depth_ns = np.array([s for s, _ in depth_list], dtype=np.int64)
    partner = pair_nearest(rgb_ns, depth_ns, MAX_DT_NS)
    keep = [i for i in np.argsort(rgb_ns, kind="stable") if partner[i] >= 0]
    if not keep:
        raise DatasetError(src, f"no colour image in rgb.txt has a depth image in depth.txt within 0.02 s")
    first_rgb = require_file(src / rgb_list[keep[0]][1], "colour image listed in rgb.txt")
    from PIL import Image

    with Image.open(first_rgb) as im:
        width, height = im.size
    intr, source = tum_intrinsics(src, width, height)

    posed = 0
    out = Path(out)
    with LogWriter(out) as w:
        w.write_camera_info(intr, stamp_ns=int(rgb_ns[keep[0]]))
        for i in progress(keep, total=len(keep), desc=f"import tum {src.name}"):
            stamp = int(rgb_ns[i])
            rgb_path = require_file(src / rgb_list[i][1], "colour image listed in rgb.txt")
            depth_path = require_file(src / depth_list[partner[i]][1], "depth image listed in depth.txt")
            depth = read_depth_png(depth_path, TUM_DEPTH_SCALE)
            if depth.shape != (height, width):
                raise DatasetError(depth_path, f"depth is {depth.shape[1]}x{depth.shape[0]}, colour images are "
                                               f"{width}x{height}")
            pose = None
            if len(gt_stamps):
                j = int(np.searchsorted(gt_stamps, stamp))
                best = min((k for k in (j - 1, j) if 0 <= k < len(gt_stamps)),
                           key=lambda k: abs(int(gt_stamps[k]) - stamp))
                if abs(int(gt_stamps[best]) - stamp) <= MAX_DT_NS:
                    pose = gt_poses[best]
                    posed += 1
            data = rgb_path.read_bytes()
            try:
                w.write_frame(stamp_ns=stamp, rgb=None, depth_m=depth, world_from_camera=pose,
                              color_format=image_format(rgb_path), color_data=data, depth_format=depth_format)
            except ImageSizeMismatchError as exc:
                raise DatasetError(rgb_path, str(exc)) from None
            except (OSError, ValueError) as exc:   # PIL cannot read the colour file's header
                raise DatasetError(rgb_path, f"colour image does not decode ({exc})") from None
    return ImportResult(out, len(keep), posed, intr, source, skipped=len(rgb_list) - len(keep))
