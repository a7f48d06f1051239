"""`mapstore export --mcap` and `mapstore view`: what Foxglove receives is the map (splats, boxes, poses, images)."""
from __future__ import annotations

import base64
import io
import json
import os
import signal
import socket
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest
from PIL import Image

import mapstore as ms
from mapstore.cli import main

from ._foxglove_decode import message_class, read_mcap
from ._helpers import INTR

REPO = Path(__file__).resolve().parents[2]
TOPICS = {"/goslam/splats", "/goslam/objects", "/goslam/trajectory", "/goslam/tf", "/goslam/keyframe/image",
          "/goslam/keyframe/camera_info"}


def _cloud_records(msg) -> np.ndarray:
    """A decoded foxglove.PointCloud -> structured array built from its own field list (name, offset, type)."""
    kinds = {1: "u1", 2: "i1", 3: "<u2", 4: "<i2", 5: "<u4", 6: "<i4", 7: "<f4", 8: "<f8"}
    dt = np.dtype({"names": [f.name for f in msg.fields], "formats": [kinds[f.type] for f in msg.fields],
                   "offsets": [f.offset for f in msg.fields], "itemsize": msg.point_stride})
    assert len(msg.data) % msg.point_stride == 0
    return np.frombuffer(msg.data, dtype=dt)


def _stamp_ns(ts) -> int:
    return int(ts.seconds) * 1_000_000_000 + int(ts.nanos)


def _check_cloud(msg, m, *, every: int = 1) -> None:
    rec = _cloud_records(msg)
    s = m.splats
    means = np.asarray(s.means)[::every]
    assert len(rec) == len(means)
    assert msg.frame_id == "map"
    np.testing.assert_array_equal(np.stack([rec["x"], rec["y"], rec["z"]], axis=1), means)
    rgb = np.rint(np.clip(np.asarray(s.colors, np.float64)[::every], 0, 1) * 255).astype(np.uint8)
    np.testing.assert_array_equal(np.stack([rec["red"], rec["green"], rec["blue"]], axis=1), rgb)
    np.testing.assert_array_equal(rec["object_id"], np.asarray(s.object_ids)[::every])


def _check_objects(msg, m) -> None:
    ents = {e.id: e for e in msg.entities}
    assert set(ents) == {f"object/{o.id}" for o in m.objects}
    colours = set()
    for o in m.objects:
        e = ents[f"object/{o.id}"]
        assert e.frame_id == "map"
        (cube,) = e.cubes
        p = cube.pose.position
        np.testing.assert_allclose([p.x, p.y, p.z], (np.asarray(o.bbox_min) + o.bbox_max) / 2, atol=1e-9)
        np.testing.assert_allclose([cube.size.x, cube.size.y, cube.size.z], np.asarray(o.bbox_max) - o.bbox_min,
                                   atol=1e-9)
        assert e.texts[0].text == f"{o.label} #{o.id}"
        assert len(e.lines[0].points) == 24   # 12 edges
        colours.add((round(cube.color.r, 3), round(cube.color.g, 3), round(cube.color.b, 3)))
    assert len(colours) == len(m.objects)    # a colour per object


def test_export_mcap_reads_back_and_every_message_decodes(built_map, tmp_path, capsys):
    out = tmp_path / "office.mcap"
    assert main(["export", str(built_map), "--mcap", str(out), "--json"]) == 0
    report = json.loads(capsys.readouterr().out)
    assert report["mcap"]["path"] == str(out)
    assert [p.name for p in tmp_path.iterdir()] == ["office.mcap"]     # no temp file left behind
    msgs = read_mcap(out)
    by_topic: dict[str, list] = {}
    for topic, schema, log_time, msg in msgs:
        by_topic.setdefault(topic, []).append((schema, log_time, msg))
    assert set(by_topic) == TOPICS
    assert {t: len(v) for t, v in by_topic.items()} == report["mcap"]["messages"]

    with ms.open_map(built_map) as m:
        fp = m.frame_poses()
        start = int(min(fp.stamps_ns.min(), min(k.stamp_ns for k in m.keyframes)))
        (schema, t, cloud), = by_topic["/goslam/splats"]
        assert schema == "foxglove.PointCloud" and t == start
        _check_cloud(cloud, m)
        (schema, t, objects), = by_topic["/goslam/objects"]
        assert schema == "foxglove.SceneUpdate"
        _check_objects(objects, m)

        # every camera pose of the map, keyframes included, by stamp
        poses = {int(st): p for st, p in zip(fp.stamps_ns, fp.world_from_camera)}
        poses.update({int(k.stamp_ns): k.world_from_camera for k in m.keyframes})

        (_, _, traj), = by_topic["/goslam/trajectory"]
        ents = {e.id: e for e in traj.entities}
        strip = [[p.x, p.y, p.z] for p in ents["trajectory"].lines[0].points]
        np.testing.assert_allclose(strip, [poses[st][:3, 3] for st in sorted(poses)], atol=1e-12)
        assert len(ents["keyframes"].lines[0].points) == 16 * len(m.keyframes)

        # ... and each is on /goslam/tf at its own stamp
        tfs = by_topic["/goslam/tf"]
        assert sorted(t for _, t, _ in tfs) == sorted(poses)
        for _, t, tf in tfs:
            assert (tf.parent_frame_id, tf.child_frame_id) == ("map", "goslam_camera")
            assert _stamp_ns(tf.timestamp) == t
            q = [tf.rotation.w, tf.rotation.x, tf.rotation.y, tf.rotation.z]
            np.testing.assert_allclose(ms.quat_to_matrix(np.array(q)), poses[t][:3, :3], atol=1e-9)
            np.testing.assert_allclose([tf.translation.x, tf.translation.y, tf.translation.z], poses[t][:3, 3],
                                       atol=1e-12)

        images = by_topic["/goslam/keyframe/image"]
        calibs = by_topic["/goslam/keyframe/camera_info"]
        assert [t for _, t, _ in images] == [k.stamp_ns for k in m.keyframes] == [t for _, t, _ in calibs]
        for k, (_, _, img), (_, _, cal) in zip(m.keyframes, images, calibs):
            assert img.format == "png" and img.frame_id == "goslam_camera"
            np.testing.assert_array_equal(np.asarray(Image.open(io.BytesIO(img.data)).convert("RGB")),
                                          m.keyframe_rgb(k.id))
            assert (cal.width, cal.height, cal.frame_id) == (INTR.width, INTR.height, "goslam_camera")
            np.testing.assert_allclose(np.reshape(cal.K, (3, 3)),
                                       [[INTR.fx, 0, INTR.cx], [0, INTR.fy, INTR.cy], [0, 0, 1]])


def test_export_mcap_max_splats_thins_the_cloud(built_map, tmp_path):
    out = tmp_path / "thin.mcap"
    assert main(["export", str(built_map), "--mcap", str(out), "--max-splats", "100"]) == 0
    (cloud,) = [msg for topic, _, _, msg in read_mcap(out) if topic == "/goslam/splats"]
    with ms.open_map(built_map) as m:
        every = -(-len(m.splats) // 100)
        _check_cloud(cloud, m, every=every)
        assert len(_cloud_records(cloud)) <= 100


def test_export_without_an_output_is_refused(built_map, capsys):
    assert main(["export", str(built_map)]) == 2
    err = capsys.readouterr().err.strip()
    assert "--ply" in err and "--mcap" in err and "\n" not in err


def test_export_mcap_into_a_missing_directory_is_refused(built_map, tmp_path, capsys):
    assert main(["export", str(built_map), "--mcap", str(tmp_path / "nope" / "o.mcap")]) == 2
    assert "nope" in capsys.readouterr().err


# -- the live WebSocket --------------------------------------------------------------------------------------------
def _start_view(map_dir: Path, *extra: str) -> subprocess.Popen:
    env = dict(os.environ, PYTHONPATH=str(REPO) + os.pathsep + os.environ.get("PYTHONPATH", ""))
    return subprocess.Popen([sys.executable, "-m", "mapstore.cli", "view", str(map_dir), "--port", "0", "--json",
                             *extra], stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, env=env, cwd=REPO)


def _stop(proc: subprocess.Popen) -> tuple[int, str]:
    if proc.poll() is None:
        proc.send_signal(signal.SIGTERM)
    try:
        _, err = proc.communicate(timeout=20)
    except subprocess.TimeoutExpired:
        proc.kill()
        _, err = proc.communicate()
    return proc.returncode, err


def _read_line(proc: subprocess.Popen, timeout_s: float) -> str:
    """The view's first stdout line (its address), waiting at most timeout_s for the process to get there."""
    import selectors

    sel = selectors.DefaultSelector()
    sel.register(proc.stdout, selectors.EVENT_READ)
    if not sel.select(timeout=timeout_s):
        raise AssertionError(f"mapstore view printed no address within {timeout_s} s")
    return proc.stdout.readline()


def test_view_serves_point_cloud_and_scene_update_over_websocket(built_map):
    from websockets.sync.client import connect

    proc = _start_view(built_map, "--keyframe-period", "0.2")
    try:
        line = _read_line(proc, 60)
        assert line, f"mapstore view exited: {_stop(proc)}"
        url = json.loads(line)["url"]
        assert url.startswith("ws://127.0.0.1:")
        # foxglove-sdk speaks the Foxglove WebSocket protocol as subprotocol foxglove.sdk.v1 (the successor of
        # foxglove.websocket.v1, which it refuses); offer both, as the Foxglove app does
        with connect(url, subprotocols=["foxglove.sdk.v1", "foxglove.websocket.v1"], open_timeout=20,
                     max_size=None) as ws:
            deadline = time.monotonic() + 30
            channels: dict[str, dict] = {}
            info = None
            while not TOPICS <= set(channels):
                msg = ws.recv(timeout=max(0.1, deadline - time.monotonic()))
                if isinstance(msg, str):
                    j = json.loads(msg)
                    if j["op"] == "serverInfo":
                        info = j
                    elif j["op"] == "advertise":
                        channels.update({c["topic"]: c for c in j["channels"]})
            assert info is not None and info["name"].startswith("goslam")
            wanted = ["/goslam/splats", "/goslam/objects", "/goslam/tf"]
            subs = {i: channels[t] for i, t in enumerate(wanted)}
            ws.send(json.dumps({"op": "subscribe",
                                "subscriptions": [{"id": i, "channelId": c["id"]} for i, c in subs.items()]}))
            got: dict[str, list] = {}
            while len(got) < len(wanted) or len(got["/goslam/tf"]) < 2:
                msg = ws.recv(timeout=max(0.1, deadline - time.monotonic()))
                if isinstance(msg, bytes) and msg[0] == 1:     # opcode 1: message data
                    c = subs[int.from_bytes(msg[1:5], "little")]
                    cls = message_class(c["schemaName"], base64.b64decode(c["schema"]))
                    got.setdefault(c["topic"], []).append(cls.FromString(msg[13:]))
        with ms.open_map(built_map) as m:
            _check_cloud(got["/goslam/splats"][0], m)
            _check_objects(got["/goslam/objects"][0], m)
            # the keyframe loop moves the camera: two transforms are two different keyframe poses
            kf_t = {tuple(np.round(k.world_from_camera[:3, 3], 6)) for k in m.keyframes}
            seen = {(round(t.translation.x, 6), round(t.translation.y, 6), round(t.translation.z, 6))
                    for t in got["/goslam/tf"]}
            assert seen <= kf_t and len(seen) >= 2
    finally:
        rc, err = _stop(proc)
    assert rc == 0, err


def test_view_on_a_busy_port_exits_2_naming_it(built_map):
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        s.listen(1)
        port = s.getsockname()[1]
        env = dict(os.environ, PYTHONPATH=str(REPO) + os.pathsep + os.environ.get("PYTHONPATH", ""))
        r = subprocess.run([sys.executable, "-m", "mapstore.cli", "view", str(built_map), "--port", str(port)],
                           capture_output=True, text=True, env=env, cwd=REPO, timeout=60)
    assert r.returncode == 2, r.stderr
    assert f"127.0.0.1:{port}" in r.stderr and "Traceback" not in r.stderr


def test_view_rejects_a_bad_port(built_map, capsys):
    assert main(["view", str(built_map), "--port", "70000"]) == 2
    assert "--port" in capsys.readouterr().err


def test_export_mcap_of_an_empty_map_and_of_a_version_1_map(tmp_path, content):
    from ._helpers import write_v1_map

    with ms.MapWriter.create(tmp_path / "empty", intrinsics=INTR):
        pass
    assert main(["export", str(tmp_path / "empty"), "--mcap", str(tmp_path / "e.mcap")]) == 0
    msgs = read_mcap(tmp_path / "e.mcap")
    assert {t for t, _, _, _ in msgs} == {"/goslam/splats", "/goslam/objects", "/goslam/trajectory"}
    (cloud,) = [m for t, _, _, m in msgs if t == "/goslam/splats"]
    assert len(_cloud_records(cloud)) == 0

    v1 = write_v1_map(tmp_path / "old", content)
    assert main(["export", str(v1), "--mcap", str(tmp_path / "v1.mcap")]) == 0
    msgs = read_mcap(tmp_path / "v1.mcap")
    with ms.open_map(v1) as m:
        (cloud,) = [msg for t, _, _, msg in msgs if t == "/goslam/splats"]
        _check_cloud(cloud, m)
        (objects,) = [msg for t, _, _, msg in msgs if t == "/goslam/objects"]
        _check_objects(objects, m)
        assert sum(t == "/goslam/keyframe/image" for t, _, _, _ in msgs) == len(m.keyframes)
