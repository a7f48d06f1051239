"""mapper.ingest: LogWriter -> LogReader round trips, pairing, /tf chains, bad logs, `mapper info`."""
from __future__ import annotations

import json
import subprocess
import sys
import warnings

import numpy as np
import pytest
from mcap_ros2.writer import Writer as Ros2Writer

from mapper.cli import main
from mapper.ingest import (CorruptLogError, GroundTruthObject, ImageSizeMismatchError, IngestOptions, LogReader,
                           LogWriter, MissingTopicError, NoPairedFramesError, NotMcapError, Topics,
                           UnsupportedEncodingError, WrongTopicTypeError)
from mapper.ingest import _msgdefs as md
from mapstore import Intrinsics, matrix_to_quat, pose_from_quat_trans

W, H = 16, 12
INTR = Intrinsics(fx=20.0, fy=21.0, cx=7.5, cy=5.5, width=W, height=H)
MS = 1_000_000


def _rgb(k: int) -> np.ndarray:
    rng = np.random.default_rng(k)
    return rng.integers(0, 256, (H, W, 3), dtype=np.uint8)


def _depth_mm(k: int) -> np.ndarray:
    rng = np.random.default_rng(100 + k)
    mm = rng.integers(300, 5000, (H, W)).astype(np.float32)
    mm[0, :3] = 0  # invalid pixels
    return mm / np.float32(1000.0)


def _pose(k: int) -> np.ndarray:
    a = 0.3 * k + 0.1
    q = np.array([np.cos(a / 2), 0.2 * np.sin(a / 2), 0.5 * np.sin(a / 2), np.sqrt(0.71) * np.sin(a / 2)])
    return pose_from_quat_trans(q, [0.1 * k, -0.2 * k, 1.5])


def _write_log(path, n=5, *, color_format="rgb8", depth_format="16UC1", poses=True, instances=False,
               labels=None, gt=None, period_ns=33 * MS):
    with LogWriter(path) as w:
        w.write_camera_info(INTR, stamp_ns=0)
        for k in range(n):
            inst = np.full((H, W), k % 3, np.uint16) if instances else None
            w.write_frame(stamp_ns=1_000 * MS + k * period_ns, rgb=_rgb(k), depth_m=_depth_mm(k),
                          world_from_camera=_pose(k) if poses else None, instances=inst,
                          labels=labels(k) if labels else None, color_format=color_format,
                          depth_format=depth_format)
        if gt is not None:
            w.write_ground_truth(gt, stamp_ns=0)
    return path


class RawLog:
    """Write arbitrary ROS 2 messages (any topic, encoding, stamp) with the real schemas, for odd logs."""

    def __init__(self, path):
        self.f = open(path, "wb")
        self.w = Ros2Writer(self.f)
        self.schemas = {}

    def msg(self, topic, type_name, msg, t_ns):
        if type_name not in self.schemas:
            self.schemas[type_name] = self.w.register_msgdef(type_name, md.schema_text(type_name))
        self.w.write_message(topic, self.schemas[type_name], msg, log_time=t_ns)

    def image(self, topic, t_ns, arr, encoding, frame_id="camera_color_optical_frame"):
        h, w = arr.shape[:2]
        data = np.ascontiguousarray(arr).tobytes()
        self.msg(topic, md.IMAGE, {"header": _hdr(t_ns, frame_id), "height": h, "width": w, "encoding": encoding,
                                   "is_bigendian": 0, "step": len(data) // h, "data": data}, t_ns)

    def camera_info(self, topic="/camera/color/camera_info", intr=INTR):
        self.msg(topic, md.CAMERA_INFO, {"header": _hdr(0, "cam"), "height": intr.height, "width": intr.width,
                                         "k": [intr.fx, 0, intr.cx, 0, intr.fy, intr.cy, 0, 0, 1]}, 0)

    def tf(self, parent, child, m, t_ns, topic="/tf"):
        w, x, y, z = matrix_to_quat(m[:3, :3])
        self.msg(topic, md.TF_MESSAGE, {"transforms": [{
            "header": _hdr(t_ns, parent), "child_frame_id": child,
            "transform": {"translation": dict(zip("xyz", m[:3, 3])), "rotation": {"x": x, "y": y, "z": z, "w": w}}}]},
            t_ns)

    def close(self):
        self.w.finish()
        self.f.close()


def _hdr(t_ns, frame_id):
    return {"stamp": {"sec": t_ns // 10**9, "nanosec": t_ns % 10**9}, "frame_id": frame_id}


# -- round trips ---------------------------------------------------------------------------------------------------

@pytest.mark.parametrize("color_format", ["rgb8", "bgr8", "png"])
def test_round_trip_exact(tmp_path, color_format):
    log = _write_log(tmp_path / "a.mcap", color_format=color_format)
    r = LogReader(log)
    assert r.intrinsics == INTR
    frames = list(r.frames())
    assert [f.index for f in frames] == list(range(5))
    for k, f in enumerate(frames):
        assert f.stamp_ns == 1_000 * MS + k * 33 * MS
        assert f.rgb.dtype == np.uint8 and f.rgb.shape == (H, W, 3)
        np.testing.assert_array_equal(f.rgb, _rgb(k))
        assert f.depth_m.dtype == np.float32
        np.testing.assert_array_equal(f.depth_m, _depth_mm(k))
        np.testing.assert_allclose(f.world_from_camera, _pose(k), atol=1e-12)
        assert f.instances is None and dict(f.labels) == {}
    assert r.info().color_encoding == color_format
    assert not r.info().has_instances and not r.info().has_ground_truth


def _smooth(k: int) -> np.ndarray:
    u = np.linspace(0, 1, W)[None, :]
    v = np.linspace(0, 1, H)[:, None]
    img = np.stack([200 * u + 10 * k + 0 * v, 150 * v + 20 + 0 * u, 100 * (u + v) / 2 + 50], axis=-1)
    return img.astype(np.uint8)


def test_round_trip_jpeg_and_32fc1(tmp_path):
    with LogWriter(tmp_path / "a.mcap") as w:
        w.write_camera_info(INTR, stamp_ns=0)
        for k in range(3):
            w.write_frame(stamp_ns=k * 33 * MS, rgb=_smooth(k), depth_m=_depth_mm(k), color_format="jpeg",
                          depth_format="32FC1")
    r = LogReader(tmp_path / "a.mcap")
    assert r.info().color_encoding == "jpeg" and r.info().depth_encoding == "32FC1"
    frames = list(r.frames())
    assert len(frames) == 3
    for k, f in enumerate(frames):
        err = np.abs(f.rgb.astype(int) - _smooth(k).astype(int))
        assert err.mean() < 3 and err.max() <= 16      # lossy, but the same image
        np.testing.assert_array_equal(f.depth_m, _depth_mm(k))  # 32FC1 metres: exact, invalid stays 0
        assert np.all(f.depth_m[0, :3] == 0)


def test_32fc1_nan_and_inf_become_zero(tmp_path):
    log = tmp_path / "nan.mcap"
    rl = RawLog(log)
    rl.camera_info()
    d = np.full((H, W), 2.5, np.float32)
    d[0, 0], d[1, 1], d[2, 2] = np.nan, np.inf, -1.0
    rl.image("/camera/color/image_raw", 0, _rgb(0), "rgb8")
    rl.image("/camera/depth/image_raw", 0, d, "32FC1")
    rl.close()
    (f,) = LogReader(log).frames()
    assert f.depth_m[0, 0] == 0 and f.depth_m[1, 1] == 0 and f.depth_m[2, 2] == 0 and f.depth_m[3, 3] == 2.5


def test_instances_labels_and_ground_truth(tmp_path):
    gt = [GroundTruthObject(7, "chair", np.array([0.0, 1.0, 0.0]), np.array([0.5, 1.5, 0.9])),
          GroundTruthObject(9, "lamp", np.array([-1.0, 0.0, 0.0]), np.array([-0.8, 0.2, 1.7]))]
    # labels published per frame, growing: frame k knows ids 1..k+1, and id 1 is renamed at frame 3
    labels = lambda k: {i: ("sofa" if (i == 1 and k >= 3) else f"obj{i}") for i in range(1, k + 2)}  # noqa: E731
    log = _write_log(tmp_path / "a.mcap", instances=True, labels=labels, gt=gt)
    r = LogReader(log)
    info = r.info()
    assert info.has_instances and info.instance_frame_count == 5 and info.has_ground_truth
    assert info.ground_truth_count == 2 and info.label_count == 5
    for k, f in enumerate(r.frames()):
        assert f.instances.dtype == np.uint16
        np.testing.assert_array_equal(f.instances, np.full((H, W), k % 3))
        assert dict(f.labels) == labels(k)
    got = r.ground_truth_objects()
    assert [(o.id, o.label) for o in got] == [(7, "chair"), (9, "lamp")]
    np.testing.assert_array_equal(got[0].min, [0.0, 1.0, 0.0])
    np.testing.assert_array_equal(got[1].max, [-0.8, 0.2, 1.7])


def test_labels_published_once_apply_to_every_frame(tmp_path):
    log = _write_log(tmp_path / "a.mcap", instances=True, labels=lambda k: {1: "chair", 2: "desk"} if k == 2 else None)
    frames = list(LogReader(log).frames())
    # published with frame 2 only: frames before it get the one known map too (it is the "once" case)
    assert all(dict(f.labels) == {1: "chair", 2: "desk"} for f in frames)


def test_stride_and_max_frames(tmp_path):
    log = _write_log(tmp_path / "a.mcap", n=9)
    r = LogReader(log)
    got = list(r.frames(stride=3))
    assert [f.index for f in got] == [0, 1, 2]
    assert [f.stamp_ns for f in got] == [1_000 * MS + k * 33 * MS for k in (0, 3, 6)]
    np.testing.assert_array_equal(got[2].rgb, _rgb(6))
    assert len(list(r.frames(stride=2, max_frames=2))) == 2
    assert list(r.frames(max_frames=0)) == []


def test_writer_is_atomic(tmp_path):
    out = tmp_path / "x.mcap"
    with pytest.raises(RuntimeError):
        with LogWriter(out) as w:
            w.write_camera_info(INTR, stamp_ns=0)
            raise RuntimeError("boom")
    assert not out.exists() and list(tmp_path.iterdir()) == []
    with pytest.raises(ImageSizeMismatchError, match="/camera/depth/image_raw"):
        with LogWriter(out) as w:
            w.write_camera_info(INTR, stamp_ns=0)
            w.write_frame(stamp_ns=0, rgb=_rgb(0), depth_m=np.ones((H + 1, W), np.float32))
    assert list(tmp_path.iterdir()) == []


def test_schemas_are_real_ros2_definitions(tmp_path):
    """The generic mcap_ros2 decoder (what other tools use) reads the log back field by field."""
    from mcap.reader import make_reader
    from mcap_ros2.decoder import DecoderFactory

    log = _write_log(tmp_path / "a.mcap", n=2, instances=True, labels=lambda k: {1: "a"})
    seen = {}
    with open(log, "rb") as f:
        reader = make_reader(f, decoder_factories=[DecoderFactory()])
        for schema, channel, message, decoded in reader.iter_decoded_messages():
            seen.setdefault(channel.topic, (schema.name, decoded))
            assert "=" * 80 + "\nMSG: std_msgs/Header" in schema.data.decode() or schema.name == md.STRING
    assert seen["/camera/color/image_raw"][0] == "sensor_msgs/msg/Image"
    assert seen["/camera/color/image_raw"][1].encoding == "rgb8"
    tf = seen["/tf"][1].transforms[0]
    assert (tf.header.frame_id, tf.child_frame_id) == ("map", "camera_color_optical_frame")
    assert seen["/camera/color/camera_info"][1].k[0] == INTR.fx
    assert json.loads(seen["/camera/instances/labels"][1].data) == {"1": "a"}


# -- pairing ------------------------------------------------------------------------------------------------------

def test_pairing_with_jitter_and_dropped_frames(tmp_path):
    log = tmp_path / "p.mcap"
    rl = RawLog(log)
    rl.camera_info()
    rng = np.random.default_rng(3)
    dropped_depth, dropped_color = {2, 5}, {7}
    expect = []
    for k in range(10):
        t = 5_000 * MS + k * 33 * MS
        if k not in dropped_color:
            rl.image("/camera/color/image_raw", t, _rgb(k), "rgb8")
        if k not in dropped_depth:
            jitter = int(rng.integers(-15, 16)) * MS
            mm = np.rint(_depth_mm(k) * 1000).astype(np.uint16)
            rl.image("/camera/depth/image_raw", t + jitter, mm, "16UC1")
        if k not in dropped_color and k not in dropped_depth:
            expect.append(k)
    # a depth image 25 ms away from the last colour image pairs with nothing
    t = 5_000 * MS + 10 * 33 * MS
    rl.image("/camera/color/image_raw", t, _rgb(10), "rgb8")
    rl.image("/camera/depth/image_raw", t + 25 * MS, np.ones((H, W), np.uint16), "16UC1")
    rl.close()
    r = LogReader(log)
    assert r.info().color_count == 10 and r.info().depth_count == 9 and r.info().frame_count == len(expect)
    frames = list(r.frames())
    assert [f.stamp_ns for f in frames] == [5_000 * MS + k * 33 * MS for k in expect]
    for f, k in zip(frames, expect):
        np.testing.assert_array_equal(f.rgb, _rgb(k))
        np.testing.assert_array_equal(f.depth_m, _depth_mm(k))
        assert f.world_from_camera is None


def test_pairing_tolerance_is_20ms(tmp_path):
    log = tmp_path / "p.mcap"
    rl = RawLog(log)
    rl.camera_info()
    mm = np.full((H, W), 1000, np.uint16)
    rl.image("/camera/color/image_raw", 1_000 * MS, _rgb(0), "rgb8")
    rl.image("/camera/depth/image_raw", 1_020 * MS, mm, "16UC1")        # exactly 20 ms: pairs
    rl.image("/camera/color/image_raw", 2_000 * MS, _rgb(1), "rgb8")
    rl.image("/camera/depth/image_raw", 2_021 * MS, mm, "16UC1")        # 21 ms: does not
    rl.close()
    assert [f.stamp_ns for f in LogReader(log).frames()] == [1_000 * MS]


def test_out_of_order_messages_still_pair(tmp_path):
    """Depth written long after its colour image (file order != stamp order) still completes the frame."""
    log = tmp_path / "o.mcap"
    rl = RawLog(log)
    rl.camera_info()
    for k in range(4):
        rl.image("/camera/color/image_raw", k * 33 * MS, _rgb(k), "rgb8")
    for k in reversed(range(4)):
        rl.image("/camera/depth/image_raw", k * 33 * MS, np.rint(_depth_mm(k) * 1000).astype(np.uint16), "16UC1")
    rl.close()
    frames = list(LogReader(log).frames())
    assert len(frames) == 4
    for k, f in enumerate(frames):
        np.testing.assert_array_equal(f.depth_m, _depth_mm(k))


# -- /tf chains ----------------------------------------------------------------------------------------------------

def _rot(axis, a):
    q = np.concatenate([[np.cos(a / 2)], np.sin(a / 2) * np.asarray(axis, float) / np.linalg.norm(axis)])
    return q


def _odom_base(t_s):
    """Odometry moving at a constant 0.7 m/s and 0.9 rad/s about z: interpolation between samples is exact."""
    return pose_from_quat_trans(_rot([0, 0, 1], 0.9 * t_s), [0.7 * t_s, 0.05 * t_s, 0])


def test_tf_chain_through_intermediate_frames_interpolated(tmp_path):
    log = tmp_path / "tf.mcap"
    rl = RawLog(log)
    rl.camera_info()
    # static: base_link -> camera_link -> camera_color_optical_frame (REP 103 optical rotation), on /tf_static
    base_cam = pose_from_quat_trans(_rot([0, 1, 0], 0.2), [0.2, 0.0, 0.5])
    cam_opt = pose_from_quat_trans(_rot([1, -1, 1], 2 * np.pi / 3), [0.0, 0.015, 0.0])
    rl.tf("base_link", "camera_link", base_cam, 0, topic="/tf_static")
    rl.tf("camera_link", "camera_color_optical_frame", cam_opt, 0, topic="/tf_static")
    map_odom = pose_from_quat_trans(_rot([0, 0, 1], 0.05), [0.3, -0.1, 0])
    # dynamic: map -> odom at 10 Hz (constant), odom -> base_link at 30 Hz, 13 ms out of phase with the images,
    # then a 0.5 s hole in the odometry
    t0 = 1_000 * MS
    for k in range(12):
        rl.tf("map", "odom", map_odom, t0 - 50 * MS + k * 100 * MS)
    odom_stamps = [t0 - 20 * MS + k * 33 * MS + 13 * MS for k in range(36)]
    odom_stamps = [s for s in odom_stamps if not (t0 + 400 * MS < s < t0 + 900 * MS)]
    for s in odom_stamps:
        rl.tf("/odom", "base_link", _odom_base(s / 1e9), s)   # leading '/' is tolerated (ROS 1 habit)
    stamps = [t0 + k * 33 * MS for k in range(30)]
    for k, t in enumerate(stamps):
        rl.image("/camera/color/image_raw", t, _rgb(k), "rgb8")
        rl.image("/camera/depth/image_raw", t, np.full((H, W), 1000, np.uint16), "16UC1")
    rl.close()
    r = LogReader(log)
    frames = list(r.frames())
    info = r.info()
    in_hole = [t for t in stamps if any(a < t < b and b - a > 200 * MS for a, b in zip(odom_stamps, odom_stamps[1:]))]
    assert in_hole and info.dropped_frames == {"tf_gap": len(in_hole)}
    assert len(frames) == 30 - len(in_hole) and info.posed_frame_count == len(frames)
    assert info.world_frame == "map" and info.camera_frame == "camera_color_optical_frame"
    for f in frames:
        expect = map_odom @ _odom_base(f.stamp_ns / 1e9) @ base_cam @ cam_opt
        np.testing.assert_allclose(f.world_from_camera, expect, atol=1e-9)
    # the hole is bridged when the user allows it
    r2 = LogReader(log, options=IngestOptions(tf_max_gap_s=1.0))
    assert len(r2) == 30 and not r2.info().dropped_frames


def test_tf_edge_walked_backwards(tmp_path):
    """A tree published as camera -> map (map is the child) still gives map <- camera by inversion."""
    log = tmp_path / "inv.mcap"
    rl = RawLog(log)
    rl.camera_info()
    m = _pose(2)
    rl.tf("camera_color_optical_frame", "map", np.linalg.inv(m), 0)
    rl.image("/camera/color/image_raw", 0, _rgb(0), "rgb8")
    rl.image("/camera/depth/image_raw", 0, np.full((H, W), 1000, np.uint16), "16UC1")
    rl.close()
    (f,) = LogReader(log).frames()
    np.testing.assert_allclose(f.world_from_camera, m, atol=1e-9)


def test_tf_interpolated_between_the_samples_around_the_stamp(tmp_path):
    log = tmp_path / "near.mcap"
    rl = RawLog(log)
    rl.camera_info()
    for dt in (-15, -4, 7):      # the image stamp lies between the -4 ms and the 7 ms samples
        rl.tf("map", "camera_color_optical_frame", pose_from_quat_trans([1, 0, 0, 0], [dt, 0, 0]),
              1_000 * MS + dt * MS)
    rl.image("/camera/color/image_raw", 1_000 * MS, _rgb(0), "rgb8")
    rl.image("/camera/depth/image_raw", 1_000 * MS, np.full((H, W), 1000, np.uint16), "16UC1")
    rl.close()
    (f,) = LogReader(log).frames()
    assert f.world_from_camera[0, 3] == pytest.approx(0.0, abs=1e-12)


# -- topic discovery ----------------------------------------------------------------------------------------------

def test_topics_found_by_type_when_defaults_absent(tmp_path):
    log = tmp_path / "rs.mcap"
    rl = RawLog(log)
    rl.camera_info("/camera/camera/color/camera_info")
    rl.camera_info("/camera/camera/depth/camera_info", Intrinsics(1, 1, 1, 1, W, H))
    for k in range(3):
        t = k * 33 * MS
        rl.image("/camera/camera/color/image_rect_raw", t, _rgb(k), "bgr8")
        rl.image("/camera/camera/aligned_depth_to_color/image_raw", t, np.rint(_depth_mm(k) * 1000).astype(np.uint16),
                 "16UC1")
        rl.image("/camera/camera/depth/image_rect_raw", t, np.zeros((H, W), np.uint16), "16UC1")
        rl.image("/sim/instance_ids", t, np.full((H, W), 4, np.uint16), "16UC1")
    rl.close()
    r = LogReader(log)
    used = r.info().used_topics
    assert used["color"] == "/camera/camera/color/image_rect_raw"
    assert used["depth"] == "/camera/camera/aligned_depth_to_color/image_raw"
    assert used["camera_info"] == "/camera/camera/color/camera_info"
    assert used["instances"] == "/sim/instance_ids"
    assert r.intrinsics == INTR
    frames = list(r.frames())
    np.testing.assert_array_equal(frames[1].rgb, _rgb(1)[..., ::-1])  # bytes were BGR
    np.testing.assert_array_equal(frames[2].depth_m, _depth_mm(2))


def test_override_topics(tmp_path):
    topics = Topics(color="/a/rgb", depth="/a/d", camera_info="/a/info", tf="/a/tf")
    with LogWriter(tmp_path / "o.mcap", topics=topics) as w:
        w.write_camera_info(INTR, stamp_ns=0)
        w.write_frame(stamp_ns=0, rgb=_rgb(0), depth_m=_depth_mm(0), world_from_camera=_pose(0))
    r = LogReader(tmp_path / "o.mcap", topics=topics)
    (f,) = r.frames()
    np.testing.assert_allclose(f.world_from_camera, _pose(0), atol=1e-12)
    with pytest.raises(MissingTopicError, match="/b/depth"):
        LogReader(tmp_path / "o.mcap", topics=Topics(color="/a/rgb", depth="/b/depth", camera_info="/a/info"))


# -- bad input ---------------------------------------------------------------------------------------------------

def test_missing_required_topics(tmp_path):
    for missing in ("color", "depth", "camera_info"):
        log = tmp_path / f"no_{missing}.mcap"
        rl = RawLog(log)
        if missing != "camera_info":
            rl.camera_info()
        if missing != "color":
            rl.image("/camera/color/image_raw", 0, _rgb(0), "rgb8")
        if missing != "depth":
            rl.image("/camera/depth/image_raw", 0, np.ones((H, W), np.uint16), "16UC1")
        rl.close()
        topic = getattr(Topics(), missing)
        with pytest.raises(MissingTopicError, match=topic) as ei:
            LogReader(log)
        assert ei.value.topic == topic


def test_image_size_mismatch_names_both_topics(tmp_path):
    log = tmp_path / "size.mcap"
    rl = RawLog(log)
    rl.camera_info()
    rl.image("/camera/color/image_raw", 0, _rgb(0), "rgb8")
    rl.image("/camera/depth/image_raw", 0, np.ones((H // 2, W // 2), np.uint16), "16UC1")
    rl.close()
    with pytest.raises(ImageSizeMismatchError) as ei:
        LogReader(log)
    msg = str(ei.value)
    assert "/camera/color/image_raw" in msg and "/camera/depth/image_raw" in msg
    assert f"{W}x{H}" in msg and f"{W // 2}x{H // 2}" in msg


@pytest.mark.parametrize("topic,encoding", [("/camera/color/image_raw", "yuv422"),
                                            ("/camera/depth/image_raw", "8UC1")])
def test_unknown_encoding_names_topic_and_encoding(tmp_path, topic, encoding):
    log = tmp_path / "enc.mcap"
    rl = RawLog(log)
    rl.camera_info()
    color_enc = encoding if "color" in topic else "rgb8"
    depth = np.ones((H, W), np.uint8 if encoding == "8UC1" else np.uint16)
    rl.image("/camera/color/image_raw", 0, _rgb(0) if color_enc == "rgb8" else np.zeros((H, W, 2), np.uint8),
             color_enc)
    rl.image("/camera/depth/image_raw", 0, depth, encoding if "depth" in topic else "16UC1")
    rl.close()
    with pytest.raises(UnsupportedEncodingError) as ei:
        LogReader(log)
    assert ei.value.topic == topic and ei.value.encoding == encoding
    assert topic in str(ei.value) and encoding in str(ei.value)


def test_wrong_topic_type(tmp_path):
    log = tmp_path / "t.mcap"
    rl = RawLog(log)
    rl.camera_info()
    rl.image("/camera/color/image_raw", 0, _rgb(0), "rgb8")
    rl.msg("/camera/depth/image_raw", md.STRING, {"data": "x"}, 0)
    rl.close()
    with pytest.raises(WrongTopicTypeError, match="/camera/depth/image_raw"):
        LogReader(log)


def test_no_pairs(tmp_path):
    log = tmp_path / "np.mcap"
    rl = RawLog(log)
    rl.camera_info()
    rl.image("/camera/color/image_raw", 0, _rgb(0), "rgb8")
    rl.image("/camera/depth/image_raw", 500 * MS, np.ones((H, W), np.uint16), "16UC1")
    rl.close()
    with pytest.raises(NoPairedFramesError, match="20 ms"):
        LogReader(log)


def test_truncated_log_yields_earlier_frames_and_logs(tmp_path, caplog):
    cut = tmp_path / "cut.mcap"
    # small chunks so that a cut lands mid-log
    with LogWriter(tmp_path / "b.mcap", chunk_size=4096) as w:
        w.write_camera_info(INTR, stamp_ns=0)
        for k in range(40):
            w.write_frame(stamp_ns=k * 33 * MS, rgb=_rgb(k), depth_m=_depth_mm(k), world_from_camera=_pose(k))
    data = (tmp_path / "b.mcap").read_bytes()
    cut.write_bytes(data[: len(data) // 2])
    with warnings.catch_warnings():
        warnings.simplefilter("error")           # damage is logged, never a Python warning (issue 18 item 14)
        with caplog.at_level("WARNING", logger="mapper.ingest"):
            r = LogReader(cut)
    offset = r.info().damage_offset
    assert offset is not None and 0 < offset <= len(data) // 2
    assert any(str(offset) in rec.getMessage() and rec.levelname == "WARNING" for rec in caplog.records)
    frames = list(r.frames())
    assert 5 <= len(frames) < 40
    for k, f in enumerate(frames):
        np.testing.assert_array_equal(f.rgb, _rgb(k))
        np.testing.assert_array_equal(f.depth_m, _depth_mm(k))
        np.testing.assert_allclose(f.world_from_camera, _pose(k), atol=1e-12)


def _chunked_log(tmp_path, n=30, *, info_every_frame=False):
    with LogWriter(tmp_path / "b.mcap", chunk_size=4096) as w:
        w.write_camera_info(INTR, stamp_ns=0)
        for k in range(n):
            if info_every_frame and k:        # as drivers do: camera_info beside every image
                w.write_camera_info(INTR, stamp_ns=k * 33 * MS)
            w.write_frame(stamp_ns=k * 33 * MS, rgb=_rgb(k), depth_m=_depth_mm(k))
    return bytearray((tmp_path / "b.mcap").read_bytes())


def _chunk_offsets(path):
    from mcap.reader import make_reader

    with open(path, "rb") as f:
        s = make_reader(f).get_summary()
    return sorted((c.chunk_start_offset, c.chunk_length, c.message_start_time, c.message_end_time)
                  for c in s.chunk_indexes)


def test_corrupt_chunk_mid_log_is_skipped_and_the_rest_kept(tmp_path, caplog):
    data = _chunked_log(tmp_path)
    chunks = _chunk_offsets(tmp_path / "b.mcap")
    off, length, t0, t1 = chunks[len(chunks) // 2]
    mid = off + length // 2
    data[mid:mid + 64] = bytes(64)  # zero a run of bytes inside that chunk
    bad = tmp_path / "bad.mcap"
    bad.write_bytes(bytes(data))
    with caplog.at_level("WARNING", logger="mapper.ingest"):
        r = LogReader(bad)
        frames = list(r.frames())
    info = r.info()
    assert info.damage_offset == off and len(info.lost) == 1
    assert f"{t0}..{t1}" in info.lost[0]       # the lost stamps are reported
    assert any("damaged" in rec.getMessage() for rec in caplog.records)
    lost = {k for k in range(30) if t0 <= k * 33 * MS <= t1}
    assert 0 < len(lost) <= 8
    kept = [k for k in range(30) if k not in lost]
    # every frame outside the damaged chunk survives, also those after it
    assert [f.stamp_ns for f in frames] == [k * 33 * MS for k in kept]
    for k, f in zip(kept, frames):
        np.testing.assert_array_equal(f.rgb, _rgb(k))


def test_chunk_with_a_broken_length_is_skipped_by_index_or_resync(tmp_path):
    data = _chunked_log(tmp_path)
    chunks = _chunk_offsets(tmp_path / "b.mcap")
    off, length, t0, t1 = chunks[2]
    data[off + 1:off + 9] = b"\xff" * 8           # the chunk's length field: its end cannot be found from it
    with_index = tmp_path / "idx.mcap"
    with_index.write_bytes(bytes(data))
    r = LogReader(with_index)
    n_index = len(r)
    assert r.info().damage_offset == off and 20 < n_index < 30
    # the same damage in a truncated copy (no summary, no chunk index): the resynchronising scan finds the next
    # chunk header
    footer_start = chunks[-1][0] + chunks[-1][1]
    no_index = tmp_path / "noidx.mcap"
    no_index.write_bytes(bytes(data[:footer_start]))
    r2 = LogReader(no_index)
    assert len(r2) == n_index
    assert [f.stamp_ns for f in r2.frames()] == [f.stamp_ns for f in r.frames()]


def test_damage_in_the_first_chunk_keeps_the_others(tmp_path):
    data = _chunked_log(tmp_path, info_every_frame=True)
    chunks = _chunk_offsets(tmp_path / "b.mcap")
    off, length, t0, t1 = chunks[0]
    data[off + length - 40:off + length - 8] = bytes(32)
    bad = tmp_path / "first.mcap"
    bad.write_bytes(bytes(data))
    r = LogReader(bad)       # channels and schemas come from the summary section
    assert r.info().damage_offset == off
    assert 20 < len(r) < 30 and len(list(r.frames())) == len(r)


def test_log_corrupt_from_the_start(tmp_path):
    log = _write_log(tmp_path / "a.mcap", n=3)
    data = bytearray(log.read_bytes())
    data[8:40] = b"\xff" * 32   # the header record itself: the chunk index still finds every chunk
    bad = tmp_path / "bad.mcap"
    bad.write_bytes(bytes(data))
    r = LogReader(bad)
    assert r.info().damage_offset == 8 and len(r) == 3
    # truncated after the header and camera_info but before any depth image: nothing usable -> an error
    with LogWriter(tmp_path / "small.mcap", chunk_size=512) as w:
        w.write_camera_info(INTR, stamp_ns=0)
        for k in range(3):
            w.write_frame(stamp_ns=k * 33 * MS, rgb=_rgb(k), depth_m=_depth_mm(k))
    early = tmp_path / "early.mcap"
    early.write_bytes((tmp_path / "small.mcap").read_bytes()[:1200])
    with pytest.raises(CorruptLogError, match="nothing usable") as ei:
        LogReader(early)
    assert 8 < ei.value.offset < 1200
    only_magic = tmp_path / "m.mcap"
    only_magic.write_bytes(data[:8] + b"\x01")
    with pytest.raises(CorruptLogError):
        LogReader(only_magic)


def test_not_an_mcap_file(tmp_path):
    junk = tmp_path / "junk.mcap"
    junk.write_bytes(b"this is not a log\n" * 10)
    with pytest.raises(NotMcapError, match="not an MCAP log"):
        LogReader(junk)
    empty = tmp_path / "empty.mcap"
    empty.write_bytes(b"")
    with pytest.raises(NotMcapError, match="empty"):
        LogReader(empty)


# -- mapper info -------------------------------------------------------------------------------------------------

def test_info_json_main(tmp_path, capsys):
    gt = [GroundTruthObject(1, "chair", np.zeros(3), np.ones(3))]
    log = _write_log(tmp_path / "a.mcap", n=4, instances=True, labels=lambda k: {1: "chair"}, gt=gt)
    assert main(["info", str(log), "--json"]) == 0
    info = json.loads(capsys.readouterr().out)
    assert info["frame_count"] == 4 and info["resolution"] == [W, H]
    assert info["intrinsics"] == INTR.to_dict()
    assert info["has_poses"] and info["has_instances"] and info["has_ground_truth"]
    assert abs(info["duration_s"] - 3 * 0.033) < 1e-9
    counts = {t["name"]: (t["type"], t["count"]) for t in info["topics"]}
    assert counts["/camera/color/image_raw"] == ("sensor_msgs/msg/Image", 4)
    assert counts["/tf"] == ("tf2_msgs/msg/TFMessage", 4)
    assert main(["info", str(log)]) == 0
    text = capsys.readouterr().out
    assert "4 paired" in text and f"{W} x {H}" in text and "fx=20.000" in text


def test_info_cli_exit_codes(tmp_path):
    log = _write_log(tmp_path / "a.mcap", n=2)
    ok = subprocess.run([sys.executable, "-m", "mapper.cli", "info", str(log), "--json"], capture_output=True,
                        text=True, timeout=60)
    assert ok.returncode == 0, ok.stderr
    assert json.loads(ok.stdout)["frame_count"] == 2
    junk = tmp_path / "junk.mcap"
    junk.write_text("hello")
    bad = subprocess.run([sys.executable, "-m", "mapper.cli", "info", str(junk)], capture_output=True, text=True,
                         timeout=60)
    assert bad.returncode == 2 and "not an MCAP log" in bad.stderr and bad.stderr.count("\n") == 1


def test_info_summarises_a_log_a_build_cannot_use(tmp_path, capsys):
    log = tmp_path / "nodepth.mcap"
    rl = RawLog(log)
    rl.camera_info()
    rl.image("/camera/color/image_raw", 0, _rgb(0), "rgb8")
    rl.close()
    assert main(["info", str(log)]) == 0
    out = capsys.readouterr().out
    assert "build         not possible: log has no topic /camera/depth/image_raw" in out
    assert "/camera/color/image_raw (Image, rgb8)" in out     # the error names the image topics that are there
    assert main(["info", str(log), "--json"]) == 0
    info = json.loads(capsys.readouterr().out)
    assert info["buildable"] is False and "/camera/depth/image_raw" in info["lacks"][0]
    assert {t["name"] for t in info["topics"]} == {"/camera/color/image_raw", "/camera/color/camera_info"}
    # bad usage still exits 2 with one line naming it
    assert main(["info", str(tmp_path / "nope.mcap")]) == 2
    assert main(["info", str(log), "--depth-topic", "/x/depth"]) == 2
    err = capsys.readouterr().err
    assert "/x/depth" in err and "Traceback" not in err
