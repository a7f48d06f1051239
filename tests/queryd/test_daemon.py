"""A real daemon in a subprocess on loopback, queried with the real client."""
from __future__ import annotations

import json
import os
import random
import signal
import subprocess
import sys
import threading

import jsonschema
import numpy as np
import pytest
import zenoh

from queryd import Client, NoDaemonError, QueryRequest, RemoteError, make_config
from schemas import load_schema

from .conftest import Daemon, free_port


def _gt_boxes(label):
    from mapper.sim import ground_truth_objects, make_scene

    return [(np.asarray(g.min), np.asarray(g.max)) for g in ground_truth_objects(make_scene("office", seed=0))
            if g.label == label]


def test_paraphrase_finds_both_office_chairs(daemon):
    from queryd._eval import score_query

    with Client(connect=[daemon.endpoint]) as c:
        [answer] = c.ask(QueryRequest("swivel chair", plan=False), key=daemon.key, timeout_s=30)
    reply = answer.reply
    jsonschema.validate(reply, load_schema("query_reply"))
    assert reply["matched_class"] == "office chair"
    assert reply["path"] is None
    boxes = [(np.asarray(o["bbox_min"]), np.asarray(o["bbox_max"])) for o in reply["objects"]]
    tp, precision, recall, iou = score_query(boxes, _gt_boxes("office chair"))
    assert tp == 2 and precision == 1.0 and iou > 0.6


def test_query_with_plan_returns_a_path_ending_near_the_object(daemon):
    with Client(connect=[daemon.endpoint]) as c:
        [answer] = c.ask(QueryRequest("whiteboard"), key=daemon.key, timeout_s=30)
    reply = answer.reply
    jsonschema.validate(reply, load_schema("query_reply"))
    assert reply["objects"] and reply["objects"][0]["label"] == "whiteboard"
    path = reply["path"]
    assert path is not None and path["planner"] == "PRM" and len(path["waypoints"]) >= 2
    lo, hi = np.asarray(reply["objects"][0]["bbox_min"]), np.asarray(reply["objects"][0]["bbox_max"])
    goal = np.asarray(path["goal"])
    gap = np.linalg.norm(np.maximum(0, np.maximum(lo - goal, goal - hi)))
    assert gap < 1.0


def test_no_match_is_not_an_error(daemon):
    with Client(connect=[daemon.endpoint]) as c:
        [answer] = c.ask(QueryRequest("purple elephant statue"), key=daemon.key, timeout_s=30)
    assert answer.reply["objects"] == [] and answer.reply["path"] is None
    jsonschema.validate(answer.reply, load_schema("query_reply"))


def _raw_get(session, key, payload, timeout_s=10.0):
    out = []
    for r in session.get(f"{key}/query", payload=payload, timeout=timeout_s):
        out.append(("ok", json.loads(r.ok.payload.to_bytes())) if r.ok is not None
                   else ("err", json.loads(r.err.payload.to_bytes())))
    return out


def test_daemon_survives_fuzzed_payloads(daemon):
    rng = random.Random(7)
    payloads = [bytes(rng.randrange(256) for _ in range(rng.randrange(1, 300))) for _ in range(30)]
    payloads += [b"", b"null", b"[]", b'{"text": null}', b'{"text": ["a"]}', json.dumps({"text": "x" * 10000}).encode(),
                 b"[" * 3000 + b"]" * 3000, b'{"text": "a", "start": {"x": 1}}', b"\x00" * 100000,
                 json.dumps({"text": "sofa", "max_results": 10 ** 30}).encode()]
    with zenoh.open(make_config(connect=[daemon.endpoint])) as s:
        for p in payloads:
            [(kind, body)] = _raw_get(s, daemon.key, p)
            assert kind == "err" and body["error"] == "bad_request", (p[:40], body)
            jsonschema.validate(body, load_schema("error_reply"))
        [(kind, body)] = _raw_get(s, daemon.key, json.dumps({"text": "backpack", "plan": False}).encode())
        assert kind == "ok" and body["objects"]


def test_concurrent_clients(daemon):
    errors, replies = [], []

    def worker(text):
        try:
            with Client(connect=[daemon.endpoint]) as c:
                for _ in range(3):
                    replies.append(c.ask(QueryRequest(text, plan=False), key=daemon.key, timeout_s=60)[0].reply)
        except Exception as exc:  # noqa: BLE001
            errors.append(exc)

    threads = [threading.Thread(target=worker, args=(t,)) for t in ("tablet", "backpack", "desktop monitor", "lamp")]
    [t.start() for t in threads]
    [t.join() for t in threads]
    assert not errors and len(replies) == 12
    assert all(r["objects"] for r in replies)


def test_bad_request_through_the_client_is_a_remote_error(daemon):
    with Client(connect=[daemon.endpoint]) as c:
        with pytest.raises(RemoteError) as exc:
            c.ask(QueryRequest("x" * 300), key=daemon.key, timeout_s=10)
    assert exc.value.kind == "bad_request"


def test_info_lists_objects(daemon):
    with Client(connect=[daemon.endpoint]) as c:
        info = c.info(daemon.key)
    assert daemon.key in info
    labels = {o["label"] for o in info[daemon.key]["objects"]}
    assert {"office chair", "whiteboard", "tablet"} <= labels


def test_ask_cli_json_prints_exactly_the_reply(daemon):
    out = subprocess.run([sys.executable, "-m", "queryd.cli", "ask", "backpack", "--key", daemon.key, "--connect",
                          daemon.endpoint, "--no-plan", "--json"], capture_output=True, text=True, timeout=60)
    assert out.returncode == 0, out.stderr
    reply = json.loads(out.stdout)
    jsonschema.validate(reply, load_schema("query_reply"))


def test_no_daemon_is_a_clear_error():
    port = free_port()
    out = subprocess.run([sys.executable, "-m", "queryd.cli", "ask", "chair", "--key", "goslam/nobody",
                          "--connect", f"tcp/127.0.0.1:{port}", "--timeout", "1"], capture_output=True, text=True,
                         timeout=60)
    assert out.returncode == 1 and "no goslam daemon answered" in out.stderr


def test_fleet_wildcard_and_clean_shutdown(office_map, daemon):
    # A second daemon for another "robot" joins the first one's network; a wildcard query reaches both.
    other = Daemon(office_map, "goslam/office-b", extra=["--connect", daemon.endpoint, "--no-plan"])
    try:
        other.wait_ready()
        # Peers learn of each other by gossip through the first daemon: poll until both answer.
        import time

        keys = set()
        deadline = time.monotonic() + 30
        with Client(connect=[daemon.endpoint]) as c:
            while keys != {"goslam/office-b/query", "goslam/office-test/query"} and time.monotonic() < deadline:
                keys = {a.key for a in c.ask(QueryRequest("tablet", plan=False), key="goslam/*", timeout_s=30)}
        assert keys == {"goslam/office-b/query", "goslam/office-test/query"}
        other.proc.send_signal(signal.SIGTERM)
        assert other.proc.wait(timeout=30) == 0
    finally:
        other.stop()
    assert "shutting down" in other.proc.stdout.read()
    # The first daemon is unaffected.
    with Client(connect=[daemon.endpoint]) as c:
        assert c.ask(QueryRequest("tablet", plan=False), key="goslam/*", timeout_s=30)[0].key == "goslam/office-test/query"


class SlowEngine:
    def __init__(self):
        self.started = threading.Event()

    def answer(self, request):
        self.started.set()
        import time

        time.sleep(1.0)
        return {"query": request.text, "matched_class": None, "class_score": None, "objects": [], "path": None,
                "timing_ms": {"total": 1000.0}}

    def info(self, *, include_paths=False):
        return {}

    def close(self):
        pass


def test_stop_answers_queries_in_flight():
    from queryd import QueryServer

    port = free_port()
    engine = SlowEngine()
    server = QueryServer(engine, key="goslam/slow", config=make_config(listen=[f"tcp/127.0.0.1:{port}"])).start()
    try:
        with Client(connect=[f"tcp/127.0.0.1:{port}"]) as c:
            for _ in range(100):
                if c.alive("goslam/slow"):
                    break
            results = []
            t = threading.Thread(target=lambda: results.append(c.ask(QueryRequest("x"), key="goslam/slow", timeout_s=20)))
            t.start()
            assert engine.started.wait(10)
            server.stop()          # while the query sleeps in the engine
            t.join(20)
            assert results and results[0][0].reply["query"] == "x"
    finally:
        server.stop()
