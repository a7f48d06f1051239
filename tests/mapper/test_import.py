"""mapper.importers: tiny TUM and Replica folders -> contract logs -> LogReader, and bad folders."""
from __future__ import annotations

import json

import numpy as np
import pytest
from PIL import Image

from mapper.cli import main
from mapper.importers import REPLICA_INTRINSICS, TUM_INTRINSICS, import_replica, import_tum
from mapper.ingest import DatasetError, LogReader
from mapstore import matrix_to_quat, pose_from_quat_trans

W, H = 16, 12


def _rgb(k):
    return np.random.default_rng(k).integers(0, 256, (H, W, 3), dtype=np.uint8)


def _raw_depth(k, scale):
    d = np.random.default_rng(50 + k).uniform(0.4, 4.0, (H, W))
    raw = np.rint(d * scale).astype(np.uint16)
    raw[0, 0] = 0
    return raw


def _pose(k):
    a = 0.2 * k
    return pose_from_quat_trans([np.cos(a / 2), 0.3 * np.sin(a / 2), 0.0, np.sqrt(0.91) * np.sin(a / 2)],
                                [0.1 * k, 1.0, 1.4 - 0.05 * k])


def _tum_folder(root, name="rgbd_dataset_freiburg2_xyz", n=6, drop_depth=(3,), calibration=None):
    src = root / name
    (src / "rgb").mkdir(parents=True)
    (src / "depth").mkdir()
    rgb_lines, depth_lines, gt_lines = ["# color images", "# timestamp filename"], ["# depth"], ["# ground truth"]
    for k in range(n):
        t = 1305031102.175304 + k * 0.0333
        Image.fromarray(_rgb(k)).save(src / f"rgb/{t:.6f}.png")
        rgb_lines.append(f"{t:.6f} rgb/{t:.6f}.png")
        if k not in drop_depth:
            td = t + (0.011 if k % 2 else -0.007)
            Image.fromarray(_raw_depth(k, 5000)).save(src / f"depth/{td:.6f}.png")
            depth_lines.append(f"{td:.6f} depth/{td:.6f}.png")
    # ground truth at ~100 Hz, slightly offset; pose k sampled at the frame stamp
    for k in range(n):
        t = 1305031102.175304 + k * 0.0333 + 0.004
        m = _pose(k)
        w, x, y, z = matrix_to_quat(m[:3, :3])
        gt_lines.append(f"{t:.4f} {m[0, 3]:.6f} {m[1, 3]:.6f} {m[2, 3]:.6f} {x:.9f} {y:.9f} {z:.9f} {w:.9f}")
    (src / "rgb.txt").write_text("\n".join(rgb_lines) + "\n")
    (src / "depth.txt").write_text("\n".join(depth_lines) + "\n")
    (src / "groundtruth.txt").write_text("\n".join(gt_lines) + "\n")
    if calibration is not None:
        (src / "calibration.txt").write_text(calibration)
    return src


def test_tum_round_trip(tmp_path):
    src = _tum_folder(tmp_path)
    res = import_tum(src, tmp_path / "tum.mcap")
    assert res.frame_count == 5 and res.posed_frame_count == 5 and res.skipped == 1
    assert res.intrinsics_source == "freiburg2 default"
    r = LogReader(tmp_path / "tum.mcap")
    fx, fy, cx, cy = TUM_INTRINSICS["freiburg2"]
    s = W / 640
    assert r.intrinsics.width == W and r.intrinsics.height == H
    np.testing.assert_allclose([r.intrinsics.fx, r.intrinsics.fy], [fx * s, fy * s])
    np.testing.assert_allclose([r.intrinsics.cx, r.intrinsics.cy], [(cx + 0.5) * s - 0.5, (cy + 0.5) * s - 0.5])
    frames = list(r.frames())
    kept = [0, 1, 2, 4, 5]
    assert len(frames) == 5
    for f, k in zip(frames, kept):
        np.testing.assert_array_equal(f.rgb, _rgb(k))                       # PNG passed through: exact
        expect = np.rint(_raw_depth(k, 5000) / 5.0) / 1000.0                # 1/5000 m -> whole mm
        np.testing.assert_allclose(f.depth_m, expect, atol=1e-6)
        assert f.depth_m[0, 0] == 0
        np.testing.assert_allclose(f.world_from_camera, _pose(k), atol=1e-5)
    assert frames[0].stamp_ns == 1305031102175304000


def test_tum_calibration_file_and_32fc1(tmp_path):
    src = _tum_folder(tmp_path, name="my_sequence", calibration="# fx fy cx cy\n12.5 13.0 7.25 5.75 0.1 0.0\n")
    res = import_tum(src, tmp_path / "t.mcap", depth_format="32FC1")
    assert res.intrinsics_source == "calibration.txt"
    r = LogReader(tmp_path / "t.mcap")
    assert (r.intrinsics.fx, r.intrinsics.fy, r.intrinsics.cx, r.intrinsics.cy) == (12.5, 13.0, 7.25, 5.75)
    f = next(r.frames())
    np.testing.assert_allclose(f.depth_m, _raw_depth(0, 5000) / 5000.0, rtol=1e-6)


def test_tum_default_is_freiburg1(tmp_path):
    src = _tum_folder(tmp_path, name="whatever", n=2, drop_depth=())
    assert import_tum(src, tmp_path / "t.mcap").intrinsics_source == "freiburg1 default"


def test_tum_bad_folders(tmp_path):
    with pytest.raises(DatasetError, match="does not exist"):
        import_tum(tmp_path / "nope", tmp_path / "x.mcap")
    src = _tum_folder(tmp_path, n=2, drop_depth=())
    (src / "depth.txt").unlink()
    with pytest.raises(DatasetError, match="depth.txt"):
        import_tum(src, tmp_path / "x.mcap")
    src2 = _tum_folder(tmp_path / "b", n=3, drop_depth=())
    victim = sorted((src2 / "rgb").iterdir())[1]
    victim.unlink()
    with pytest.raises(DatasetError, match=victim.name):
        import_tum(src2, tmp_path / "x.mcap")
    assert not (tmp_path / "x.mcap").exists()          # atomic: nothing left behind
    assert [p.name for p in tmp_path.iterdir() if p.suffix == ".tmp"] == []


def _replica_folder(root, n=4, *, cam=True, scale=6553.5):
    src = root / "room0"
    (src / "results").mkdir(parents=True)
    lines = []
    for k in range(n):
        Image.fromarray(_rgb(k)).save(src / f"results/frame{k:06d}.jpg", quality=90)
        Image.fromarray(_raw_depth(k, scale)).save(src / f"results/depth{k:06d}.png")
        lines.append(" ".join(f"{v:.12e}" for v in _pose(k).ravel()))
    (src / "traj.txt").write_text("\n".join(lines) + "\n")
    if cam:
        (src / "cam_params.json").write_text(json.dumps(
            {"camera": {"w": W, "h": H, "fx": 9.0, "fy": 9.5, "cx": 7.5, "cy": 5.5, "scale": scale}}))
    return src


def test_replica_round_trip(tmp_path):
    src = _replica_folder(tmp_path)
    res = import_replica(src, tmp_path / "rep.mcap")
    assert res.frame_count == 4 and res.intrinsics_source == "cam_params.json"
    r = LogReader(tmp_path / "rep.mcap")
    assert (r.intrinsics.fx, r.intrinsics.fy, r.intrinsics.cx, r.intrinsics.cy) == (9.0, 9.5, 7.5, 5.5)
    assert r.info().color_encoding == "jpeg"
    frames = list(r.frames())
    for k, f in enumerate(frames):
        with Image.open(src / f"results/frame{k:06d}.jpg") as im:
            np.testing.assert_array_equal(f.rgb, np.asarray(im.convert("RGB")))  # JPEG bytes copied, not re-encoded
        np.testing.assert_allclose(f.depth_m, _raw_depth(k, 6553.5) / 6553.5, atol=0.5e-3 + 1e-6)
        np.testing.assert_allclose(f.world_from_camera, _pose(k), atol=1e-9)
        assert f.stamp_ns == round(k * 1e9 / 30)


def test_replica_default_intrinsics_and_bad_folders(tmp_path):
    src = _replica_folder(tmp_path, cam=False)
    # tiny images do not match the standard 1200x680 camera: a clear error naming the file and the source
    with pytest.raises(DatasetError, match="Replica default"):
        import_replica(src, tmp_path / "r.mcap")
    assert REPLICA_INTRINSICS.width == 1200 and REPLICA_INTRINSICS.cx == 599.5
    src = _replica_folder(tmp_path / "b")
    (src / "results" / "depth000002.png").unlink()
    with pytest.raises(DatasetError, match="depth000002.png"):
        import_replica(src, tmp_path / "r.mcap")
    src = _replica_folder(tmp_path / "c")
    (src / "traj.txt").unlink()
    with pytest.raises(DatasetError, match="traj.txt"):
        import_replica(src, tmp_path / "r.mcap")
    src = _replica_folder(tmp_path / "d")
    (src / "traj.txt").write_text("1 0 0 0\n")
    with pytest.raises(DatasetError, match="16 numbers"):
        import_replica(src, tmp_path / "r.mcap")


def test_import_cli(tmp_path, capsys):
    src = _replica_folder(tmp_path)
    assert main(["import", "replica", str(src), "--out", str(tmp_path / "o.mcap")]) == 0
    assert main(["info", str(tmp_path / "o.mcap"), "--json"]) == 0
    assert json.loads(capsys.readouterr().out)["frame_count"] == 4
    assert main(["import", "tum", str(tmp_path / "missing"), "--out", str(tmp_path / "o2.mcap")]) == 2
    assert "does not exist" in capsys.readouterr().err


# -- ROS 1 bags (rosbags) ------------------------------------------------------------------------------------------

def _write_ros1_bag(path, frames=4, w=16, h=12):
    """A TUM-RGB-D-like ROS 1 bag written with rosbags' own writer: rgb8 colour, 32FC1 depth, camera_info with
    ROS 1 field names, /tf (tf/tfMessage) world -> kinect -> optical frame, and an Imu topic the import skips."""
    from rosbags.rosbag1 import Writer
    from rosbags.typesys import Stores, get_types_from_msg, get_typestore

    from mapstore import matrix_to_quat, pose_from_quat_trans

    ts = get_typestore(Stores.ROS1_NOETIC)
    ts.register(get_types_from_msg("geometry_msgs/TransformStamped[] transforms", "tf/msg/tfMessage"))
    T = ts.types
    Time, Header = T["builtin_interfaces/msg/Time"], T["std_msgs/msg/Header"]
    rng = np.random.default_rng(3)
    rgbs, depths, poses = [], [], []

    def tf(parent, child, m, t):
        wq, x, y, z = matrix_to_quat(m[:3, :3])
        return T["geometry_msgs/msg/TransformStamped"](
            header=Header(seq=0, stamp=t, frame_id=parent), child_frame_id=child,
            transform=T["geometry_msgs/msg/Transform"](
                translation=T["geometry_msgs/msg/Vector3"](x=m[0, 3], y=m[1, 3], z=m[2, 3]),
                rotation=T["geometry_msgs/msg/Quaternion"](x=x, y=y, z=z, w=wq)))

    kinect_opt = pose_from_quat_trans([0.5, -0.5, 0.5, -0.5], [0.0, -0.02, 0.0])
    with Writer(path) as bag:
        c_rgb = bag.add_connection("/camera/rgb/image_color", "sensor_msgs/msg/Image", typestore=ts)
        c_d = bag.add_connection("/camera/depth/image", "sensor_msgs/msg/Image", typestore=ts)
        c_info = bag.add_connection("/camera/rgb/camera_info", "sensor_msgs/msg/CameraInfo", typestore=ts)
        c_tf = bag.add_connection("/tf", "tf/msg/tfMessage", typestore=ts)
        c_imu = bag.add_connection("/imu", "sensor_msgs/msg/Imu", typestore=ts)
        roi = T["sensor_msgs/msg/RegionOfInterest"](x_offset=0, y_offset=0, height=0, width=0, do_rectify=False)
        for k in range(frames):
            t_ns = 1_305_031_102_000_000_000 + k * 33_000_000
            stamp = Time(sec=t_ns // 10**9, nanosec=t_ns % 10**9)
            hdr = Header(seq=k, stamp=stamp, frame_id="/openni_rgb_optical_frame")
            rgb = rng.integers(0, 256, (h, w, 3), dtype=np.uint8)
            d = rng.uniform(0.5, 4.0, (h, w)).astype(np.float32)
            d[0, 0] = np.nan
            world_kinect = pose_from_quat_trans([np.cos(0.1 * k), 0, 0, np.sin(0.1 * k)], [0.1 * k, 1.0, 1.5])
            rgbs.append(rgb), depths.append(d), poses.append(world_kinect @ kinect_opt)
            img = T["sensor_msgs/msg/Image"]
            bag.write(c_rgb, t_ns, ts.serialize_ros1(img(header=hdr, height=h, width=w, encoding="rgb8", is_bigendian=0,
                                                         step=3 * w, data=rgb.reshape(-1)), img.__msgtype__))
            bag.write(c_d, t_ns, ts.serialize_ros1(img(header=hdr, height=h, width=w, encoding="32FC1", is_bigendian=0,
                                                       step=4 * w, data=d.view(np.uint8).reshape(-1)),
                                                   img.__msgtype__))
            info = T["sensor_msgs/msg/CameraInfo"](header=hdr, height=h, width=w, distortion_model="plumb_bob",
                                                   D=np.zeros(5), K=np.array([20.0, 0, 7.5, 0, 21.0, 5.5, 0, 0, 1]),
                                                   R=np.eye(3).ravel(), P=np.zeros(12), binning_x=0, binning_y=0,
                                                   roi=roi)
            bag.write(c_info, t_ns, ts.serialize_ros1(info, info.__msgtype__))
            msg = T["tf/msg/tfMessage"](transforms=[tf("/world", "/kinect", world_kinect, stamp),
                                                    tf("/kinect", "/openni_rgb_optical_frame", kinect_opt, stamp)])
            bag.write(c_tf, t_ns, ts.serialize_ros1(msg, "tf/msg/tfMessage"))
            imu = T["sensor_msgs/msg/Imu"](header=hdr, orientation=T["geometry_msgs/msg/Quaternion"](x=0, y=0, z=0, w=1),
                                           orientation_covariance=np.zeros(9),
                                           angular_velocity=T["geometry_msgs/msg/Vector3"](x=0, y=0, z=0),
                                           angular_velocity_covariance=np.zeros(9),
                                           linear_acceleration=T["geometry_msgs/msg/Vector3"](x=0, y=0, z=9.8),
                                           linear_acceleration_covariance=np.zeros(9))
            bag.write(c_imu, t_ns, ts.serialize_ros1(imu, imu.__msgtype__))
    return rgbs, depths, poses


def test_rosbag1_import_keeps_topics_and_builds_frames(tmp_path, capsys):
    from mapper.ingest import LogReader

    bag = tmp_path / "fr1_desk.bag"
    rgbs, depths, poses = _write_ros1_bag(bag)
    out = tmp_path / "fr1_desk.mcap"
    assert main(["import", "rosbag1", str(bag), "--out", str(out), "--json"]) == 0
    summary = json.loads(capsys.readouterr().out)
    assert summary["written"] == {"/camera/rgb/image_color": 4, "/camera/depth/image": 4,
                                  "/camera/rgb/camera_info": 4, "/tf": 4}
    assert summary["skipped"] == {"/imu": {"type": "sensor_msgs/msg/Imu", "count": 4}}
    assert summary["frames"] == 4 and summary["posed_frames"] == 4 and summary["buildable"]
    r = LogReader(out)
    info = r.info()
    assert info.used_topics["color"] == "/camera/rgb/image_color" and info.depth_encoding == "32FC1"
    assert info.world_frame == "world"        # the root of the tree: no map, no odom
    for k, f in enumerate(r.frames()):
        np.testing.assert_array_equal(f.rgb, rgbs[k])
        expect = np.nan_to_num(depths[k], nan=0.0)
        np.testing.assert_array_equal(f.depth_m, expect)
        np.testing.assert_allclose(f.world_from_camera, poses[k], atol=1e-9)


def test_rosbag1_bad_files_exit_2(tmp_path, capsys):
    assert main(["import", "rosbag1", str(tmp_path / "none.bag"), "--out", str(tmp_path / "o.mcap")]) == 2
    assert "none.bag" in capsys.readouterr().err
    junk = tmp_path / "junk.bag"
    junk.write_bytes(b"#ROSBAG V2.0\n" + b"\x00" * 64)
    assert main(["import", "rosbag1", str(junk), "--out", str(tmp_path / "o.mcap")]) == 2
    err = capsys.readouterr().err
    assert "junk.bag" in err and "Traceback" not in err and len(err.strip().splitlines()) == 1
    assert not (tmp_path / "o.mcap").exists()
