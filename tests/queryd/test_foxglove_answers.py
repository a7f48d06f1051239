"""`queryd serve --foxglove PORT` shows each answer live; `queryd ask --mcap` records it. Both carry the reply's boxes
and PRM path, checked against the reply itself."""
from __future__ import annotations

import base64
import json
import subprocess
import sys
import time

import numpy as np
import pytest

from queryd import Client, QueryRequest

from ..mapstore._foxglove_decode import message_class, read_mcap
from .conftest import Daemon, free_port


@pytest.fixture(scope="module")
def fox_daemon(office_map):
    port = free_port()
    d = Daemon(office_map, "goslam/office-fox", extra=["--foxglove", str(port)])
    d.foxglove_url = f"ws://127.0.0.1:{port}"
    try:
        d.wait_ready()
        yield d
    finally:
        d.stop()


def _check_answer_entities(update, key: str, reply: dict) -> None:
    ents = {e.id: e for e in update.entities}
    assert len(update.deletions) == 1          # each answer replaces the previous one
    boxes = [ents[f"{key}/object/{i}"] for i in range(1, len(reply["objects"]) + 1)]
    assert reply["objects"], "the query must find something for this test to mean anything"
    for e, o in zip(boxes, reply["objects"]):
        (cube,) = e.cubes
        p = cube.pose.position
        np.testing.assert_allclose([p.x, p.y, p.z], (np.asarray(o["bbox_min"]) + o["bbox_max"]) / 2, atol=1e-9)
        np.testing.assert_allclose([cube.size.x, cube.size.y, cube.size.z],
                                   np.asarray(o["bbox_max"]) - o["bbox_min"], atol=1e-9)
        assert o["label"] in e.texts[0].text
    path = reply["path"]
    assert path and path["waypoints"]
    line = ents[f"{key}/path"].lines[0]
    np.testing.assert_allclose([[q.x, q.y, q.z] for q in line.points], path["waypoints"], atol=1e-9)


def test_ask_mcap_records_the_boxes_and_path_of_the_reply(fox_daemon, office_map, tmp_path):
    out = tmp_path / "answer.mcap"
    r = subprocess.run([sys.executable, "-m", "queryd.cli", "ask", "whiteboard", "--key", fox_daemon.key,
                        "--connect", fox_daemon.endpoint, "--json", "--mcap", str(out), "--map", str(office_map)],
                       capture_output=True, text=True, timeout=120)
    assert r.returncode == 0, r.stderr
    reply = json.loads(r.stdout)
    msgs = read_mcap(out)
    topics = {t for t, _, _, _ in msgs}
    assert {"/goslam/query", "/goslam/splats", "/goslam/objects"} <= topics
    (update,) = [m for t, _, _, m in msgs if t == "/goslam/query"]
    _check_answer_entities(update, fox_daemon.key, reply)


def test_serve_foxglove_shows_each_answer_as_it_is_answered(fox_daemon):
    from websockets.sync.client import connect

    deadline = time.monotonic() + 60
    ws = None
    while ws is None:     # the view starts with the daemon, which is ready: connect, retrying while it comes up
        try:
            ws = connect(fox_daemon.foxglove_url, subprotocols=["foxglove.sdk.v1", "foxglove.websocket.v1"],
                         open_timeout=10, max_size=None)
        except OSError:
            if time.monotonic() > deadline:
                raise
            time.sleep(0.1)
    with ws:
        channels: dict[str, dict] = {}
        while "/goslam/splats" not in channels:
            msg = ws.recv(timeout=max(0.1, deadline - time.monotonic()))
            if isinstance(msg, str) and json.loads(msg)["op"] == "advertise":
                channels.update({c["topic"]: c for c in json.loads(msg)["channels"]})
        with Client(connect=[fox_daemon.endpoint]) as c:
            [answer] = c.ask(QueryRequest("whiteboard"), key=fox_daemon.key, timeout_s=60)
        # the answer's channel is advertised when the first answer is published
        while "/goslam/query" not in channels:
            msg = ws.recv(timeout=max(0.1, deadline - time.monotonic()))
            if isinstance(msg, str) and json.loads(msg)["op"] == "advertise":
                channels.update({c["topic"]: c for c in json.loads(msg)["channels"]})
        ch = channels["/goslam/query"]
        ws.send(json.dumps({"op": "subscribe", "subscriptions": [{"id": 7, "channelId": ch["id"]}]}))
        cls = message_class(ch["schemaName"], base64.b64decode(ch["schema"]))
        while True:
            msg = ws.recv(timeout=max(0.1, deadline - time.monotonic()))
            if isinstance(msg, bytes) and msg[0] == 1 and int.from_bytes(msg[1:5], "little") == 7:
                update = cls.FromString(msg[13:])
                break
    _check_answer_entities(update, fox_daemon.key, answer.reply)
