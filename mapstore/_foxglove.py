"""A map as Foxglove messages (foxglove-sdk, protobuf): written to an MCAP file here, served live by `_view`.

What is sent, every topic in the world frame `map` (z-up, metres, the frame of the source log):

| topic                        | schema                     | content                                              |
|------------------------------|----------------------------|------------------------------------------------------|
| /goslam/splats               | foxglove.PointCloud        | splat centres; red/green/blue (uint8) from the SH DC |
|                              |                            | term, alpha 255, opacity (f32), object_id (i32)      |
| /goslam/objects              | foxglove.SceneUpdate       | per object: translucent cube, edges, label; a colour |
|                              |                            | per object (the top-down PNG's)                      |
| /goslam/trajectory           | foxglove.SceneUpdate       | camera path (line strip), a frustum per keyframe     |
| /goslam/tf                   | foxglove.FrameTransform    | map -> goslam_camera (optical: x right, y down)      |
| /goslam/keyframe/image       | foxglove.CompressedImage   | keyframe colour (the stored PNG), goslam_camera      |
| /goslam/keyframe/camera_info | foxglove.CameraCalibration | the map intrinsics, frame goslam_camera              |

In an MCAP export every message is stamped with the log's own time (the static ones at the first frame), so the
file plays next to the source log in Foxglove; the camera frame is `goslam_camera`, not the log's optical frame, so
the estimated and the logged poses can be shown side by side.
"""
from __future__ import annotations

import time
from dataclasses import dataclass
from pathlib import Path
from typing import Iterable, Iterator, Sequence

import numpy as np
from schemas import UserInputError

from ._atomic import atomic_write
from ._camera import Intrinsics, matrix_to_quat
from ._errors import MapInputError, MapstoreError
from ._render import object_color

WORLD_FRAME = "map"
CAMERA_FRAME = "goslam_camera"
TOPIC_SPLATS = "/goslam/splats"
TOPIC_OBJECTS = "/goslam/objects"
TOPIC_TRAJECTORY = "/goslam/trajectory"
TOPIC_TF = "/goslam/tf"
TOPIC_IMAGE = "/goslam/keyframe/image"
TOPIC_CALIBRATION = "/goslam/keyframe/camera_info"

TRAJECTORY_RGB = (40, 90, 200)
FRUSTUM_RGB = (230, 140, 20)

# point record of /goslam/splats: 24 bytes, little endian
POINT_DTYPE = np.dtype([("x", "<f4"), ("y", "<f4"), ("z", "<f4"), ("red", "u1"), ("green", "u1"), ("blue", "u1"),
                        ("alpha", "u1"), ("opacity", "<f4"), ("object_id", "<i4")])


class FoxgloveUnavailableError(MapstoreError, UserInputError):
    """The foxglove-sdk package is missing or broken."""


    def __init__(self, cause: str) -> None:
        super().__init__(f"foxglove-sdk is unavailable ({cause}): pip install foxglove-sdk")


def _fox():
    try:
        import foxglove.messages as fm
    except Exception as e:  # ImportError, or a broken wheel
        raise FoxgloveUnavailableError(f"{type(e).__name__}: {e}") from None
    return fm


def timestamp(stamp_ns: int):
    """foxglove Timestamp of a stamp in nanoseconds (since the epoch, or whatever clock the log used)."""
    s = int(stamp_ns)
    return _fox().Timestamp(s // 1_000_000_000, s % 1_000_000_000)


def _color(rgb: Sequence[int], alpha: float):
    return _fox().Color(r=rgb[0] / 255.0, g=rgb[1] / 255.0, b=rgb[2] / 255.0, a=float(alpha))


def _pose(position=(0.0, 0.0, 0.0), quat_wxyz=(1.0, 0.0, 0.0, 0.0)):
    fm = _fox()
    w, x, y, z = (float(v) for v in quat_wxyz)
    return fm.Pose(position=fm.Vector3(x=float(position[0]), y=float(position[1]), z=float(position[2])),
                   orientation=fm.Quaternion(x=x, y=y, z=z, w=w))


def _points(xyz: np.ndarray) -> list:
    fm = _fox()
    return [fm.Point3(x=float(p[0]), y=float(p[1]), z=float(p[2])) for p in np.asarray(xyz, np.float64)]


# -- message builders -------------------------------------------------------------------------------------------
def splat_points(splats, *, max_points: int | None = None) -> np.ndarray:
    """(N,) POINT_DTYPE records of the splats (Splats or LazySplats); colour = SH DC decoded, clipped to [0, 1].

    max_points: keep every k-th splat so at most this many remain (a lighter cloud for a remote viewer).
    """
    n = len(splats)
    idx = slice(None)
    if max_points is not None:
        if max_points < 1:
            raise MapInputError(f"--max-splats must be at least 1, got {max_points}")
        if n > max_points:
            idx = np.arange(0, n, -(-n // max_points))
    means = np.asarray(splats.means)[idx]
    rgb = np.rint(np.clip(np.asarray(splats.colors, np.float64)[idx], 0.0, 1.0) * 255.0).astype(np.uint8)
    rec = np.zeros(len(means), dtype=POINT_DTYPE)
    rec["x"], rec["y"], rec["z"] = means[:, 0], means[:, 1], means[:, 2]
    rec["red"], rec["green"], rec["blue"] = rgb[:, 0], rgb[:, 1], rgb[:, 2]
    rec["alpha"] = 255
    rec["opacity"] = np.asarray(splats.opacities)[idx]
    rec["object_id"] = np.asarray(splats.object_ids)[idx]
    return rec


def point_cloud(points: np.ndarray, *, stamp_ns: int, frame_id: str = WORLD_FRAME):
    """foxglove.PointCloud of POINT_DTYPE records (metres, `frame_id`)."""
    fm = _fox()
    t = fm.PackedElementFieldNumericType
    kinds = {"<f4": t.Float32, "|u1": t.Uint8, "<i4": t.Int32}
    fields = [fm.PackedElementField(name=name, offset=POINT_DTYPE.fields[name][1],
                                    type=kinds[POINT_DTYPE.fields[name][0].str]) for name in POINT_DTYPE.names]
    return fm.PointCloud(timestamp=timestamp(stamp_ns), frame_id=frame_id, pose=_pose(),
                         point_stride=POINT_DTYPE.itemsize, fields=fields,
                         data=np.ascontiguousarray(points, dtype=POINT_DTYPE).tobytes())


_BOX_EDGES = np.array([(0, 1), (1, 3), (3, 2), (2, 0), (4, 5), (5, 7), (7, 6), (6, 4), (0, 4), (1, 5), (2, 6), (3, 7)])


def box_entity(entity_id: str, bbox_min: Sequence[float], bbox_max: Sequence[float], *, text: str,
               rgb: Sequence[int], stamp_ns: int, frame_id: str = WORLD_FRAME, fill_alpha: float = 0.25,
               metadata: dict[str, str] | None = None):
    """foxglove.SceneEntity of an axis-aligned box (metres, `frame_id`): a translucent cube, its 12 edges and a
    label above its top face, all in `rgb` (0..255)."""
    fm = _fox()
    lo = np.asarray(bbox_min, np.float64).reshape(3)
    hi = np.asarray(bbox_max, np.float64).reshape(3)
    if not (np.all(np.isfinite(lo)) and np.all(np.isfinite(hi)) and np.all(hi >= lo)):
        raise MapInputError(f"box {entity_id}: bbox_min {lo.tolist()} / bbox_max {hi.tolist()} is not a box")
    centre, size = (lo + hi) / 2, hi - lo
    corners = np.array([[(lo, hi)[i >> 2 & 1][0], (lo, hi)[i >> 1 & 1][1], (lo, hi)[i & 1][2]] for i in range(8)])
    return fm.SceneEntity(
        timestamp=timestamp(stamp_ns), frame_id=frame_id, id=entity_id,
        metadata=[fm.KeyValuePair(key=k, value=str(v)) for k, v in (metadata or {}).items()],
        cubes=[fm.CubePrimitive(pose=_pose(centre), size=fm.Vector3(x=float(size[0]), y=float(size[1]),
                                                                     z=float(size[2])),
                                color=_color(rgb, fill_alpha))],
        lines=[fm.LinePrimitive(type=fm.LinePrimitiveLineType.LineList, pose=_pose(), thickness=2.0,
                                scale_invariant=True, points=_points(corners[_BOX_EDGES.reshape(-1)]),
                                color=_color(rgb, 1.0))],
        texts=[fm.TextPrimitive(pose=_pose((centre[0], centre[1], hi[2] + 0.05)), billboard=True, font_size=14.0,
                                scale_invariant=True, color=_color(rgb, 1.0), text=text)],
    )


def path_entity(entity_id: str, waypoints: np.ndarray, *, rgb: Sequence[int], stamp_ns: int,
                frame_id: str = WORLD_FRAME, text: str | None = None):
    """foxglove.SceneEntity of a polyline through `waypoints` ((K, 3) metres, `frame_id`), start and goal marked."""
    fm = _fox()
    pts = np.asarray(waypoints, np.float64).reshape(-1, 3)
    if len(pts) == 0 or not np.all(np.isfinite(pts)):
        raise MapInputError(f"path {entity_id}: waypoints must be a non-empty finite (K, 3) array")
    ends = [fm.SpherePrimitive(pose=_pose(p), size=fm.Vector3(x=0.08, y=0.08, z=0.08), color=_color(c, 1.0))
            for p, c in ((pts[0], (0, 170, 0)), (pts[-1], (230, 30, 30)))]
    return fm.SceneEntity(
        timestamp=timestamp(stamp_ns), frame_id=frame_id, id=entity_id,
        lines=[fm.LinePrimitive(type=fm.LinePrimitiveLineType.LineStrip, pose=_pose(), thickness=4.0,
                                scale_invariant=True, points=_points(pts), color=_color(rgb, 1.0))],
        spheres=ends,
        texts=[] if text is None else [fm.TextPrimitive(pose=_pose(pts[-1] + [0, 0, 0.1]), billboard=True,
                                                        font_size=14.0, scale_invariant=True,
                                                        color=_color(rgb, 1.0), text=text)],
    )


def scene_update(entities: Iterable, *, replace: bool = False, stamp_ns: int | None = None):
    """foxglove.SceneUpdate of `entities`; replace=True first deletes every entity this topic showed before."""
    fm = _fox()
    deletions = []
    if replace:
        deletions = [fm.SceneEntityDeletion(timestamp=timestamp(stamp_ns or 0), type=fm.SceneEntityDeletionType.All)]
    return fm.SceneUpdate(deletions=deletions, entities=list(entities))


def object_update(objects, *, stamp_ns: int):
    """/goslam/objects: one entity `object/<id>` per MapObject, in the object's colour (as in the top-down PNG)."""
    return scene_update([box_entity(f"object/{o.id}", o.bbox_min, o.bbox_max, text=f"{o.label} #{o.id}",
                                    rgb=object_color(o.id), stamp_ns=stamp_ns,
                                    metadata={"label": o.label, "id": str(o.id), "splats": str(o.splat_count)})
                         for o in objects], replace=True, stamp_ns=stamp_ns)


def frustum_segments(world_from_camera: np.ndarray, intr: Intrinsics, *, depth_m: float) -> np.ndarray:
    """(16, 3) world points, pairs of a LINE_LIST: apex to the 4 image corners at `depth_m`, and the far rectangle."""
    u = np.array([0.0, intr.width, intr.width, 0.0])
    v = np.array([0.0, 0.0, intr.height, intr.height])
    far = np.stack([(u - intr.cx) / intr.fx, (v - intr.cy) / intr.fy, np.ones(4)], axis=1) * depth_m
    cam = np.concatenate([np.zeros((1, 3)), far])          # 0 = apex, 1..4 = corners
    pairs = [(0, 1), (0, 2), (0, 3), (0, 4), (1, 2), (2, 3), (3, 4), (4, 1)]
    pose = np.asarray(world_from_camera, np.float64)
    world = cam @ pose[:3, :3].T + pose[:3, 3]
    return world[np.array(pairs).reshape(-1)]


def trajectory_update(positions: np.ndarray, keyframe_poses: Sequence[np.ndarray], intr: Intrinsics, *,
                      stamp_ns: int, frustum_depth_m: float = 0.15):
    """/goslam/trajectory: entity `trajectory` (the camera centres, (F, 3) metres, as a line strip) and entity
    `keyframes` (one frustum per keyframe pose)."""
    fm = _fox()
    entities = []
    pos = np.asarray(positions, np.float64).reshape(-1, 3)
    if len(pos) >= 2:
        entities.append(fm.SceneEntity(
            timestamp=timestamp(stamp_ns), frame_id=WORLD_FRAME, id="trajectory",
            lines=[fm.LinePrimitive(type=fm.LinePrimitiveLineType.LineStrip, pose=_pose(), thickness=2.0,
                                    scale_invariant=True, points=_points(pos), color=_color(TRAJECTORY_RGB, 1.0))]))
    if len(keyframe_poses):
        seg = np.concatenate([frustum_segments(p, intr, depth_m=frustum_depth_m) for p in keyframe_poses])
        entities.append(fm.SceneEntity(
            timestamp=timestamp(stamp_ns), frame_id=WORLD_FRAME, id="keyframes",
            metadata=[fm.KeyValuePair(key="keyframes", value=str(len(keyframe_poses)))],
            lines=[fm.LinePrimitive(type=fm.LinePrimitiveLineType.LineList, pose=_pose(), thickness=1.5,
                                    scale_invariant=True, points=_points(seg), color=_color(FRUSTUM_RGB, 1.0))]))
    return scene_update(entities, replace=True, stamp_ns=stamp_ns)


def camera_transform(world_from_camera: np.ndarray, *, stamp_ns: int, parent: str = WORLD_FRAME,
                     child: str = CAMERA_FRAME):
    """foxglove.FrameTransform parent -> child of a (4, 4) parent_from_child pose."""
    fm = _fox()
    p = np.asarray(world_from_camera, np.float64)
    w, x, y, z = matrix_to_quat(p[:3, :3])
    return fm.FrameTransform(timestamp=timestamp(stamp_ns), parent_frame_id=parent, child_frame_id=child,
                             translation=fm.Vector3(x=float(p[0, 3]), y=float(p[1, 3]), z=float(p[2, 3])),
                             rotation=fm.Quaternion(x=float(x), y=float(y), z=float(z), w=float(w)))


def compressed_image(data: bytes, *, fmt: str, stamp_ns: int, frame_id: str = CAMERA_FRAME):
    return _fox().CompressedImage(timestamp=timestamp(stamp_ns), frame_id=frame_id, data=bytes(data), format=fmt)


def camera_calibration(intr: Intrinsics, *, stamp_ns: int, frame_id: str = CAMERA_FRAME):
    """foxglove.CameraCalibration of pinhole intrinsics (the keyframes are undistorted: D is zero)."""
    k = [intr.fx, 0.0, intr.cx, 0.0, intr.fy, intr.cy, 0.0, 0.0, 1.0]
    p = [intr.fx, 0.0, intr.cx, 0.0, 0.0, intr.fy, intr.cy, 0.0, 0.0, 0.0, 1.0, 0.0]
    return _fox().CameraCalibration(timestamp=timestamp(stamp_ns), frame_id=frame_id, width=int(intr.width),
                                    height=int(intr.height), distortion_model="plumb_bob", D=[0.0] * 5,
                                    K=[float(v) for v in k], R=[1.0, 0, 0, 0, 1.0, 0, 0, 0, 1.0],
                                    P=[float(v) for v in p])


# -- a whole map -------------------------------------------------------------------------------------------------
@dataclass(frozen=True)
class MapTimeline:
    """The stamps a map's messages are sent at (ns, the log's clock).

    start_ns: the first stamp (static messages); frame_stamps_ns (F,) + world_from_camera (F, 4, 4): the camera
    poses sent on /goslam/tf (the per-frame trajectory, keyframes included).
    """

    start_ns: int
    frame_stamps_ns: np.ndarray
    world_from_camera: np.ndarray


def map_timeline(m) -> MapTimeline:
    fp = m.frame_poses()
    stamps = [np.asarray(fp.stamps_ns, np.int64)]
    poses = [np.array(fp.world_from_camera, np.float64).reshape(-1, 4, 4)]
    row = {int(s): i for i, s in enumerate(stamps[0].tolist())}
    extra = []
    for k in m.keyframes:   # a keyframe's own pose wins at its stamp: it is the one its image was taken from
        if int(k.stamp_ns) in row:
            poses[0][row[int(k.stamp_ns)]] = k.world_from_camera
        else:
            extra.append(k)
    if extra:
        stamps.append(np.array([k.stamp_ns for k in extra], np.int64))
        poses.append(np.stack([k.world_from_camera for k in extra]))
    s, p = np.concatenate(stamps), np.concatenate(poses)
    order = np.argsort(s, kind="stable")
    start = int(s[order[0]]) if len(s) else time.time_ns()
    return MapTimeline(start_ns=start, frame_stamps_ns=s[order], world_from_camera=p[order])


def static_messages(m, *, stamp_ns: int, max_splats: int | None = None) -> list[tuple[str, object]]:
    """(topic, message) of what does not change: splats, objects, trajectory + keyframe frustums."""
    tl = map_timeline(m)
    return [
        (TOPIC_SPLATS, point_cloud(splat_points(m.splats, max_points=max_splats), stamp_ns=stamp_ns)),
        (TOPIC_OBJECTS, object_update(m.objects, stamp_ns=stamp_ns)),
        (TOPIC_TRAJECTORY, trajectory_update(tl.world_from_camera[:, :3, 3],
                                             [k.world_from_camera for k in m.keyframes], m.intrinsics,
                                             stamp_ns=stamp_ns)),
    ]


def keyframe_messages(m, k: int, *, stamp_ns: int) -> list[tuple[str, object]]:
    """(topic, message) of keyframe k at `stamp_ns`: its camera pose, stored PNG and calibration."""
    kf = m.keyframe(k)
    try:
        png = (m.path / kf.rgb_file).read_bytes()
    except OSError as e:
        from ._errors import CorruptMapError

        raise CorruptMapError(kf.rgb_file, f"cannot be read ({e.strerror})") from None
    return [(TOPIC_TF, camera_transform(kf.world_from_camera, stamp_ns=stamp_ns)),
            (TOPIC_IMAGE, compressed_image(png, fmt="png", stamp_ns=stamp_ns)),
            (TOPIC_CALIBRATION, camera_calibration(m.intrinsics, stamp_ns=stamp_ns))]


def map_messages(m, *, max_splats: int | None = None) -> Iterator[tuple[str, int, object]]:
    """Every message of a map MCAP as (topic, log_time_ns, message), in time order."""
    tl = map_timeline(m)
    for topic, msg in static_messages(m, stamp_ns=tl.start_ns, max_splats=max_splats):
        yield topic, tl.start_ns, msg
    kf_at = {int(k.stamp_ns): k.id for k in m.keyframes}
    for s, pose in zip(tl.frame_stamps_ns.tolist(), tl.world_from_camera):
        if s in kf_at:
            for topic, msg in keyframe_messages(m, kf_at.pop(s), stamp_ns=s):
                yield topic, s, msg
        else:
            yield TOPIC_TF, s, camera_transform(pose, stamp_ns=s)


# -- MCAP ----------------------------------------------------------------------------------------------------------
def channel_for(message, topic: str, *, context):
    """The typed foxglove-sdk channel (protobuf, schema attached) that logs `message` on `topic`."""
    import foxglove.channels as fc

    cls = getattr(fc, f"{type(message).__name__}Channel", None)
    if cls is None:
        raise MapInputError(f"no Foxglove channel type for {type(message).__name__} (topic {topic})")
    return cls(topic, context=context)


@dataclass(frozen=True)
class McapWritten:
    """An MCAP file written atomically: its path, messages per topic, size in bytes."""

    path: Path
    messages: dict[str, int]
    size_bytes: int


def write_mcap(out: str | Path, messages: Iterable[tuple[str, int, object]], *,
               metadata: dict[str, dict[str, str]] | None = None) -> McapWritten:
    """Write (topic, log_time_ns, foxglove message) to the MCAP file `out`: temp file + rename, so a reader never
    sees half a file; the mode follows the umask. metadata: MCAP metadata records, name -> {key: value}."""
    _fox()
    import foxglove

    out = Path(out)
    counts: dict[str, int] = {}
    with atomic_write(out) as f:
        context = foxglove.Context()   # a private context: nothing here reaches another sink (a live viewer)
        channels: dict[str, object] = {}
        writer = foxglove.open_mcap(f, context=context)
        try:
            for name, meta in (metadata or {}).items():
                writer.write_metadata(name, {str(k): str(v) for k, v in meta.items()})
            for topic, log_time_ns, msg in messages:
                ch = channels.get(topic)
                if ch is None:
                    ch = channels[topic] = channel_for(msg, topic, context=context)
                ch.log(msg, log_time=int(log_time_ns))
                counts[topic] = counts.get(topic, 0) + 1
        finally:
            writer.close()
    return McapWritten(path=out, messages=counts, size_bytes=out.stat().st_size)


def export_mcap(m, out: str | Path, *, max_splats: int | None = None) -> McapWritten:
    """The map `m` (an open Map) as an MCAP file of Foxglove messages (see the module docstring), atomically."""
    meta = {"goslam.map": {"path": str(m.path), "format_version": str(m.format_version),
                           "splats": str(len(m.splats)), "objects": str(len(m.objects)),
                           "keyframes": str(len(m.keyframes)), "world_frame": WORLD_FRAME,
                           "camera_frame": CAMERA_FRAME}}
    return write_mcap(out, map_messages(m, max_splats=max_splats), metadata=meta)
