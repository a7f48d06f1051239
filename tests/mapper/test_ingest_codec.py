"""The fast paths of mapper.ingest against their obviously-correct twins: CDR parsing vs mcap_ros2's generic
decoder, pairing vs brute force, the /tf chain vs explicit matrix products, the scan vs mcap's own reader."""
from __future__ import annotations

import numpy as np
import pytest
from mcap.reader import make_reader
from mcap_ros2.decoder import DecoderFactory

from mapper.ingest import LogWriter
from mapper.ingest import _msgdefs as md
from mapper.ingest._images import decode_depth, parse_compressed, parse_image, parse_tf_message
from mapper.ingest._pairing import pair_nearest, pair_nearest_reference
from mapper.ingest._stream import McapScan
from mapper.ingest._tf import TfBuffer
from mapstore import Intrinsics, pose_from_quat_trans

MS = 1_000_000


def _log(tmp_path):
    intr = Intrinsics(10.0, 11.0, 4.5, 3.5, 9, 7)
    rng = np.random.default_rng(0)
    path = tmp_path / "c.mcap"
    with LogWriter(path) as w:
        w.write_camera_info(intr, stamp_ns=0)
        for k, fmt in enumerate(["rgb8", "bgr8", "jpeg", "png"]):
            q = rng.normal(size=4)
            w.write_frame(stamp_ns=1_234_567_891 + k * 40 * MS, rgb=rng.integers(0, 255, (7, 9, 3), dtype=np.uint8),
                          depth_m=rng.uniform(0.1, 4, (7, 9)).astype(np.float32),
                          world_from_camera=pose_from_quat_trans(q, rng.normal(size=3)),
                          instances=rng.integers(0, 9, (7, 9)).astype(np.uint16), color_format=fmt,
                          depth_format="16UC1" if k % 2 else "32FC1")
    return path


def test_cdr_parsers_match_mcap_ros2(tmp_path):
    path = _log(tmp_path)
    n = 0
    with open(path, "rb") as f:
        for schema, channel, message, ref in make_reader(f, decoder_factories=[DecoderFactory()]) \
                .iter_decoded_messages():
            stamp = ref.header.stamp.sec * 10**9 + ref.header.stamp.nanosec if hasattr(ref, "header") else None
            if schema.name == md.IMAGE:
                got = parse_image(memoryview(message.data))
                assert (got.stamp_ns, got.frame_id, got.height, got.width, got.encoding, got.is_bigendian,
                        got.step) == (stamp, ref.header.frame_id, ref.height, ref.width, ref.encoding,
                                      ref.is_bigendian, ref.step)
                assert bytes(got.data) == bytes(ref.data)
                n += 1
            elif schema.name == md.COMPRESSED_IMAGE:
                got = parse_compressed(memoryview(message.data))
                assert (got.stamp_ns, got.encoding, bytes(got.data)) == (stamp, ref.format, bytes(ref.data))
                n += 1
            elif schema.name == md.TF_MESSAGE:
                (got,) = parse_tf_message(memoryview(message.data))
                t = ref.transforms[0]
                assert got[:3] == (t.header.frame_id, t.child_frame_id,
                                   t.header.stamp.sec * 10**9 + t.header.stamp.nanosec)
                tr, rot = t.transform.translation, t.transform.rotation
                assert got[3] == (tr.x, tr.y, tr.z) and got[4] == (rot.x, rot.y, rot.z, rot.w)
                n += 1
    assert n == 4 * 4


def test_big_endian_and_padded_rows():
    """A 16UC1 image with is_bigendian=1 and a padded step decodes like the plain one."""
    import struct

    mm = np.arange(12, dtype=np.uint16).reshape(3, 4) * 250
    step = 4 * 2 + 6
    rows = b"".join(mm[r].astype(">u2").tobytes() + b"\0" * 6 for r in range(3))
    body = struct.pack("<iI", 5, 6) + struct.pack("<I", 4) + b"cam\0"
    body += struct.pack("<II", 3, 4) + struct.pack("<I", 6) + b"16UC1\0"
    body += b"\x01" + b"\0" * ((-(len(body) + 1)) % 4) + struct.pack("<I", step) + struct.pack("<I", len(rows)) + rows
    msg = parse_image(memoryview(b"\x00\x01\x00\x00" + body))
    assert (msg.height, msg.width, msg.step, msg.is_bigendian) == (3, 4, step, 1)
    np.testing.assert_array_equal(decode_depth(msg, "/d"), mm.astype(np.float32) / np.float32(1000))


@pytest.mark.parametrize("seed", range(5))
def test_pair_nearest_matches_brute_force(seed):
    rng = np.random.default_rng(seed)
    a = np.sort(rng.integers(0, 2000, 40)) * MS // 10
    b = np.concatenate([a[rng.random(40) < 0.8] + rng.integers(-30, 30, 1) * MS, rng.integers(0, 200, 5) * MS])
    rng.shuffle(b)
    np.testing.assert_array_equal(pair_nearest(a, b, 20 * MS), pair_nearest_reference(a, b, 20 * MS))


def test_tf_lookup_matches_matrix_products():
    rng = np.random.default_rng(1)
    poses = {}
    tf = TfBuffer()
    chain = ["map", "odom", "base_link", "camera_link", "camera_color_optical_frame"]
    for parent, child in zip(chain[:-1], chain[1:]):
        q = rng.normal(size=4)
        t = rng.normal(size=3)
        poses[(parent, child)] = pose_from_quat_trans(q, t)
        q_xyzw = (q / np.linalg.norm(q))[[1, 2, 3, 0]]
        tf.add(parent, child, t, q_xyzw, stamp_ns=100, static=parent != "odom")
    expect = np.eye(4)
    for edge in zip(chain[:-1], chain[1:]):
        expect = expect @ poses[edge]
    np.testing.assert_allclose(tf.lookup("map", "camera_color_optical_frame", 110, tol_ns=20), expect, atol=1e-12)
    np.testing.assert_allclose(tf.lookup("camera_color_optical_frame", "map", 110, tol_ns=20), np.linalg.inv(expect),
                               atol=1e-10)
    assert tf.lookup("map", "camera_color_optical_frame", 200, tol_ns=20) is None   # odom sample too old
    assert tf.lookup("map", "nowhere", 100, tol_ns=20) is None


def test_scan_matches_mcap_reader(tmp_path):
    path = _log(tmp_path)
    scan = McapScan(path)
    got = [(m.channel.topic, m.log_time, bytes(m.data)) for m in scan.messages()]
    assert scan.damage is None and scan.clean_end
    with open(path, "rb") as f:
        ref = [(c.topic, m.log_time, m.data) for _, c, m in make_reader(f).iter_messages(log_time_order=False)]
    assert got == ref


def test_unchunked_and_lz4_logs(tmp_path):
    """Messages outside chunks (mcap use_chunking=False) and lz4 chunks read like the default zstd log."""
    from mcap.well_known import SchemaEncoding
    from mcap.writer import Writer
    from mcap_ros2._dynamic import serialize_dynamic

    from mapper.ingest import LogReader

    rgb = np.arange(7 * 9 * 3, dtype=np.uint8).reshape(7, 9, 3)
    mm = np.arange(63, dtype=np.uint16).reshape(7, 9) * 10
    path = tmp_path / "flat.mcap"
    with open(path, "wb") as f:
        w = Writer(f, use_chunking=False)
        w.start(profile="ros2")
        ids = {}
        for type_name in (md.IMAGE, md.CAMERA_INFO):
            text = md.schema_text(type_name)
            sid = w.register_schema(type_name, SchemaEncoding.ROS2, text.encode())
            ids[type_name] = (sid, serialize_dynamic(type_name, text)[type_name])

        def put(topic, type_name, msg):
            sid, enc = ids[type_name]
            cid = ids.setdefault(topic, w.register_channel(topic, "cdr", sid))
            w.add_message(cid, log_time=0, data=enc(msg), publish_time=0)

        hdr = {"stamp": {"sec": 3, "nanosec": 5}, "frame_id": "cam"}
        put("/camera/color/camera_info", md.CAMERA_INFO, {"header": hdr, "height": 7, "width": 9,
                                                          "k": [10.0, 0, 4, 0, 10.0, 3, 0, 0, 1]})
        put("/camera/color/image_raw", md.IMAGE, {"header": hdr, "height": 7, "width": 9, "encoding": "rgb8",
                                                  "step": 27, "data": rgb.tobytes()})
        put("/camera/depth/image_raw", md.IMAGE, {"header": hdr, "height": 7, "width": 9, "encoding": "16UC1",
                                                  "step": 18, "data": mm.tobytes()})
        w.finish()
    (f,) = LogReader(path).frames()
    assert f.stamp_ns == 3_000_000_005
    np.testing.assert_array_equal(f.rgb, rgb)
    np.testing.assert_array_equal(f.depth_m, mm / np.float32(1000))

    lz = tmp_path / "lz4.mcap"
    with LogWriter(lz, compression="lz4") as w:
        w.write_camera_info(Intrinsics(10.0, 10.0, 4.0, 3.0, 9, 7), stamp_ns=0)
        w.write_frame(stamp_ns=7, rgb=rgb, depth_m=mm / np.float32(1000))
    (g,) = LogReader(lz).frames()
    np.testing.assert_array_equal(g.rgb, rgb)


def test_ros2_bag_folder(tmp_path):
    """`ros2 bag record -s mcap` writes a folder with one .mcap (and metadata.yaml): the folder is accepted."""
    from mapper.ingest import LogReader

    bag = tmp_path / "rosbag2_2026_01_01"
    bag.mkdir()
    (bag / "metadata.yaml").write_text("rosbag2_bagfile_information: {}\n")
    _log_path = _log(tmp_path)
    _log_path.rename(bag / "rosbag2_2026_01_01_0.mcap")
    # _log writes two frames raw (rgb8, bgr8) and two compressed: the raw colour topic wins, 2 frames
    r = LogReader(bag)
    assert len(r) == 2 and r.info().used_topics["color"] == "/camera/color/image_raw"
