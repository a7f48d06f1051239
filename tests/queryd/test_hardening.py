"""Issue 18, daemon and client: fuzzed requests, bad usage, config defaults, forged replies, info, kill -9, damaged maps.

Everything runs on loopback with multicast scouting off (queryd.make_config), real daemons in subprocesses.
"""
from __future__ import annotations

import json
import os
import shutil
import signal
import socket
import subprocess
import sys
import time
from collections import Counter
from pathlib import Path

import jsonschema
import pytest
import zenoh

from queryd import Client, Pin, QueryRequest, UntrustedReplyError, make_config
from queryd._signing import ReplySigner, signer_of_answer, signer_of_error
from queryd._zconfig import make_session
from schemas import load_schema

from . import _fuzz
from .conftest import Daemon, free_port


def _get(session: zenoh.Session, key: str, payload: bytes, params: str = "", timeout_s: float = 30.0):
    """[(kind, body)] of one query: kind ok / err."""
    out = []
    selector = f"{key}/query" + (f"?{params}" if params else "")
    for r in session.get(selector, payload=payload if payload else None, timeout=timeout_s):
        out.append(("ok", json.loads(r.ok.payload.to_bytes())) if r.ok is not None
                   else ("err", json.loads(r.err.payload.to_bytes())))
    return out


def _queryd(*args: str, timeout_s: float = 120.0) -> subprocess.CompletedProcess:
    return subprocess.run([sys.executable, "-m", "queryd.cli", *args], capture_output=True, text=True,
                          timeout=timeout_s)


# -- 1 + 7: fuzzing never reaches `internal` ---------------------------------------------------------------------
def test_fuzzed_requests_are_ok_or_bad_request_never_internal(daemon):
    cases = _fuzz.generate(300, seed=18)
    outcomes: Counter = Counter()
    reply_v, error_v = load_schema("query_reply"), load_schema("error_reply")
    with zenoh.open(make_config(connect=[daemon.endpoint])) as s:
        for family, payload, params in cases:
            replies = _get(s, daemon.key, payload, params)
            assert len(replies) == 1, (family, payload[:60], params, replies)
            [(kind, body)] = replies
            if kind == "ok":
                jsonschema.validate(body, reply_v)
            else:
                jsonschema.validate(body, error_v)
                assert body["error"] == "bad_request" and body["message"], (family, payload[:80], params, body)
            outcomes[(family, kind)] += 1
        # ... and the daemon still answers a good query afterwards
        [(kind, body)] = _get(s, daemon.key, json.dumps({"text": "backpack", "plan": False}).encode())
        assert kind == "ok" and body["objects"] and body["objects"][0]["label"] == "backpack"
    assert sum(outcomes.values()) == 300
    oks = sum(n for (_f, kind), n in outcomes.items() if kind == "ok")
    assert oks >= 5 and outcomes[("object", "err")] > 50   # the generator reaches both outcomes


def test_the_issue_inputs_get_bad_request_with_a_message(daemon):
    with zenoh.open(make_config(connect=[daemon.endpoint])) as s:
        for payload, fragment in [
                (b'{"text":"swivel chair","start":[1' + b"0" * 400 + b',0,0]}', "integer literal of 401 digits"),
                (b'{"text":"\\ud800"}', "lone surrogate"),
                (b'{"text":"desk","start":[NaN,0,0]}', "NaN"),
                (b'{"text":"desk","start":[1e400,0,0]}', "'start'")]:
            [(kind, body)] = _get(s, daemon.key, payload)
            assert (kind, body["error"]) == ("err", "bad_request") and fragment in body["message"], body


def _rss_mb(pid: int) -> float:
    for line in Path(f"/proc/{pid}/status").read_text().splitlines():
        if line.startswith("VmRSS:"):
            return int(line.split()[1]) / 1024
    return 0.0


def test_oversized_payload_is_refused_early_with_the_cap_named(daemon):
    big = b'{"text": "' + b"a" * 1_000_000 + b'"}'       # over the request cap, under zenoh's message cap
    with zenoh.open(make_config(connect=[daemon.endpoint])) as s:
        [(kind, body)] = _get(s, daemon.key, big, timeout_s=60)
        assert kind == "err" and body["error"] == "bad_request"
        assert f"payload is {len(big)} bytes, the limit is 16384" in body["message"]
        # 50 MB: zenoh drops it before buffering it (the daemon caps its message size), so it costs no memory
        rss_before = _rss_mb(daemon.proc.pid)
        huge = b'{"text": "' + b"a" * 50_000_000 + b'"}'
        replies = list(s.get(f"{daemon.key}/query", payload=huge, timeout=3))
        assert all(r.ok is None and r.err.payload.to_bytes() == b"Timeout" for r in replies)
        assert _rss_mb(daemon.proc.pid) - rss_before < 20
        # the same session is still served
        [(kind, body)] = _get(s, daemon.key, json.dumps({"text": "backpack", "plan": False}).encode())
        assert kind == "ok" and body["objects"]


# -- issue 20: selector parameters --------------------------------------------------------------------------------
def test_selector_parameters_are_an_alternative_to_a_payload(daemon):
    with zenoh.open(make_config(connect=[daemon.endpoint])) as s:
        [(kind, body)] = _get(s, daemon.key, b"", "text=backpack;plan=false")
        assert kind == "ok" and body["query"] == "backpack" and body["path"] is None and body["objects"]
        jsonschema.validate(body, load_schema("query_reply"))
        [(kind, body)] = _get(s, daemon.key, b"", "text=office%20chair;plan=false;max_results=1")
        assert kind == "ok" and body["query"] == "office chair" and len(body["objects"]) == 1
        [(kind, body)] = _get(s, daemon.key, b"", "text=backpack;plan=maybe")
        assert kind == "err" and body["error"] == "bad_request" and "'plan'" in body["message"]
        [(kind, body)] = _get(s, daemon.key, b'{"text": "backpack"}', "text=backpack")
        assert kind == "err" and "not both" in body["message"]


# -- 5: forged replies -------------------------------------------------------------------------------------------
class Impostor:
    """A third peer on the daemon's network that declares KEY/query and answers with a fake box."""

    def __init__(self, endpoint: str, key: str, *, claim: dict, replay: tuple[bytes, bytes] | None = None) -> None:
        """claim: the identity fields it puts in its replies; replay: (payload, attachment) of a real signed reply
        it sends instead, byte for byte."""
        self.replay = replay
        # It listens too, as a peer on the network does: zenoh peers reach each other directly, not through the
        # daemon, once gossip has told them where.
        self.endpoint = f"tcp/127.0.0.1:{free_port()}"
        self.session = zenoh.open(make_config(listen=[self.endpoint], connect=[endpoint]))
        self.zid = str(self.session.zid())
        self.claim = claim
        self._q = self.session.declare_queryable(f"{key}/query", self._answer)
        self.key = key

    def _answer(self, query: zenoh.Query) -> None:
        if self.replay is not None:
            query.reply(f"{self.key}/query", self.replay[0], attachment=self.replay[1])
            query.drop()
            return
        fake = {"query": "backpack", "matched_class": "backpack", "class_score": 0.99,
                "objects": [{"object_ids": [1], "label": "backpack", "score": 1.0, "bbox_min": [9, 9, 9],
                             "bbox_max": [10, 10, 10], "center": [9.5, 9.5, 9.5], "gaussian_count": 1,
                             "keyframes": [0]}],
                "path": None, "timing_ms": {"total": 0.1}, **self.claim}
        query.reply(f"{self.key}/query", json.dumps(fake).encode())
        query.drop()

    def close(self) -> None:
        self._q.undeclare()
        self.session.close()


def _both_reply(client: Client, key: str, n: int = 2):
    """Peers learn of each other by gossip: ask until n replies (trusted or rejected) come back."""
    deadline = time.monotonic() + 30
    while True:
        try:
            res = client.ask_all(QueryRequest("backpack", plan=False), key=key, timeout_s=10)
        except UntrustedReplyError:
            res = None
        if res is not None and len(res.answers) + len(res.rejected) >= n:
            return res
        assert time.monotonic() < deadline, "the impostor never became reachable"
        time.sleep(0.2)


def test_impostor_is_rejected_when_pinned(daemon):
    with Client(connect=[daemon.endpoint]) as c:
        info = c.info(daemon.key)[daemon.key]
        real_zid, real_map, real_key = info["daemon_zid"], info["map_id"], info["public_key"]
        # 1) an impostor that copies the daemon's ids: its claim does not match the zid zenoh saw send it
        forger = Impostor(daemon.endpoint, daemon.key, claim={"map_id": real_map, "daemon_zid": real_zid})
        try:
            res = _both_reply(c, daemon.key)
            assert [a.zid for a in res.answers] == [real_zid]
            assert [r.zid for r in res.rejected] == [forger.zid] and "forged" in res.rejected[0].reason
            # pinned by key, a reply signed with another key names both keys
            other = ReplySigner.generate()
            assert "not the expected" in Pin(public_key=real_key).problem(
                claimed_map=real_map, claimed_zid=None, sender_zid=None, signed_by=other.public_key)
        finally:
            forger.close()
        # 2) an honest-looking impostor (its own zid, the real map id): shown unpinned, rejected when pinned
        impostor = Impostor(daemon.endpoint, daemon.key, claim={"map_id": real_map, "daemon_zid": None})
        try:
            res = _both_reply(c, daemon.key)
            assert sorted(a.zid for a in res.answers) == sorted([real_zid, impostor.zid])
            pinned = c.ask_all(QueryRequest("backpack", plan=False), key=daemon.key, timeout_s=10,
                               pin=Pin(zid=real_zid))
            assert [a.zid for a in pinned.answers] == [real_zid]
            assert pinned.answers[0].reply["objects"][0]["bbox_min"] != [9, 9, 9]
            assert [r.zid for r in pinned.rejected] == [impostor.zid]
            with pytest.raises(UntrustedReplyError, match="not the expected"):
                c.ask(QueryRequest("backpack", plan=False), key=daemon.key, timeout_s=10,
                      pin=Pin(zid="0123456789abcdef"))
            # the CLI: ask shows who answered; --expect-zid prints only the real reply, names the rejected one
            # (a fresh CLI session connects to both peers: gossip would find the impostor, but not at once)
            both = ["--connect", daemon.endpoint, "--connect", impostor.endpoint]
            out = _queryd("ask", "backpack", "--key", daemon.key, *both, "--no-plan",
                          "--expect-zid", real_zid, "--expect-map", real_map, "--json")
            assert out.returncode == 0, out.stderr
            [line] = out.stdout.splitlines()
            reply = json.loads(line)
            assert reply["daemon_zid"] == real_zid and reply["map_id"] == real_map
            assert f"from zid {impostor.zid}" in out.stderr and "rejected" in out.stderr
            human = _queryd("ask", "backpack", "--key", daemon.key, *both, "--no-plan")
            assert f"from daemon zid {real_zid}, map id {real_map}, signed by key {real_key[:16]}" in human.stdout
            assert "from daemon zid None, map id %s, unsigned" % real_map in human.stdout   # the impostor's
            # the key pin: the impostor cannot sign
            out = _queryd("ask", "backpack", "--key", daemon.key, *both, "--no-plan",
                          "--expect-key", real_key, "--json")
            assert out.returncode == 0 and len(out.stdout.splitlines()) == 1, out.stderr
            assert "not signed by the expected key" in out.stderr
        finally:
            impostor.close()
        # 3) a replay: the impostor resends, byte for byte, a reply the daemon really signed (for another request)
        with zenoh.open(make_config(connect=[daemon.endpoint])) as s:
            [r] = list(s.get(f"{daemon.key}/query", payload=json.dumps({"text": "backpack", "plan": False}).encode(),
                             timeout=30))
            captured = (r.ok.payload.to_bytes(), r.ok.attachment.to_bytes())
        replayer = Impostor(daemon.endpoint, daemon.key, claim={}, replay=captured)
        try:
            res = _both_reply(c, daemon.key)      # unpinned: the copied zid claim gives it away
            assert [r.zid for r in res.rejected] == [replayer.zid] and "forged" in res.rejected[0].reason
            pinned = c.ask_all(QueryRequest("backpack", plan=False), key=daemon.key, timeout_s=10,
                               pin=Pin(public_key=real_key))
            # pinned by key: the real signature binds the old request, not this one (a fresh nonce)
            assert [a.zid for a in pinned.answers] == [real_zid] and pinned.answers[0].signed_by == real_key
            assert [r.zid for r in pinned.rejected] == [replayer.zid]
            assert pinned.rejected[0].reason == "the reply is not signed by the expected key"
        finally:
            replayer.close()


# -- 6: KEY/info ---------------------------------------------------------------------------------------------------
def test_info_publishes_map_relative_facts_only(daemon, office_map):
    with Client(connect=[daemon.endpoint]) as c:
        info = c.info(daemon.key)[daemon.key]
    text = json.dumps(info)
    assert str(office_map.resolve()) not in text and str(office_map.parent) not in text
    assert "map_dir" not in info and "manifest" not in info
    assert info["name"] == office_map.name and len(info["map_id"]) == 16
    assert info["format"] == {"name": "goslam-map", "version": 2}
    assert info["counts"]["objects"] == len(info["objects"]) and info["classes"]
    assert info["source_log"] is None or "path" not in info["source_log"]


# -- 2: bad usage is one line, exit 2, before anything loads ------------------------------------------------------
@pytest.mark.parametrize("args, fragment", [
    (["serve", "MAP", "--key", "goslam/*"], "--key: 'goslam/*' holds a wildcard"),
    (["serve", "MAP", "--key", "goslam//x"], "empty chunks"),
    (["serve", "MAP", "--listen", "bogus"], "--listen: 'bogus' is not a zenoh endpoint"),
    (["serve", "MAP", "--config", "/nonexistent.json5"], "--config: /nonexistent.json5 does not exist"),
    (["serve", "MAP", "--workers", "0"], "--workers"),
    (["ask", "chair", "--timeout", "-1"], "--timeout: must be a positive number"),
    (["ask", "chair", "--timeout", "0"], "--timeout: must be a positive number"),
    (["ask", "chair", "--timeout", "nan"], "--timeout"),
    (["ask", "chair", "--connect", "bogus"], "--connect: 'bogus' is not a zenoh endpoint"),
    (["ask", "chair", "--key", "goslam//x"], "--key"),
    (["ask", "chair", "--config", "/nonexistent.json5"], "--config: /nonexistent.json5 does not exist"),
    (["ask", "x" * 201], "TEXT: 'text' must be 1 to 200"),
    (["ask", "chair", "--max-results", "0"], "--max-results"),
    (["ask", "chair", "--expect-zid", "not-hex"], "--expect-zid"),
])
def test_bad_usage_is_one_line_exit_2(office_map, args, fragment):
    args = [str(office_map) if a == "MAP" else a for a in args]
    t0 = time.perf_counter()
    out = _queryd(*args, timeout_s=60)
    assert out.returncode == 2, (out.returncode, out.stderr)
    assert fragment in out.stderr and len(out.stderr.strip().splitlines()) == 1, out.stderr
    assert "Traceback" not in out.stderr and "daemon replied" not in out.stderr
    assert time.perf_counter() - t0 < 30     # refused before the map and the models load


def test_listen_on_a_port_in_use_is_refused_before_loading(office_map):
    with socket.socket() as taken:
        taken.bind(("127.0.0.1", 0))
        taken.listen()
        port = taken.getsockname()[1]
        out = _queryd("serve", str(office_map), "--listen", f"tcp/127.0.0.1:{port}")
    assert out.returncode == 2 and f"cannot listen on tcp/127.0.0.1:{port}" in out.stderr, out.stderr
    assert "Address already in use" in out.stderr and "verified" not in out.stdout


def test_bad_config_file_names_the_line(tmp_path, office_map):
    bad = tmp_path / "bad.json5"
    bad.write_text("{ mode: ")
    out = _queryd("serve", str(office_map), "--config", str(bad))
    assert out.returncode == 2 and f"--config: {bad} is not a valid zenoh config: line 1" in out.stderr


# -- 3: --config keeps the safe defaults unless the file sets them -----------------------------------------------
def test_config_file_keeps_loopback_and_no_multicast_unless_set(tmp_path):
    peer = tmp_path / "peer.json5"
    peer.write_text('{ mode: "peer" }')
    _conf, plan = make_session(listen=None, config_file=peer)
    assert plan.listen == () and plan.multicast is False
    _conf, plan = make_session(listen=None, config_file=peer, default_listen=["tcp/127.0.0.1:7447"])
    assert plan.listen == ("tcp/127.0.0.1:7447",)        # the daemon's loopback default survives the file
    _conf, plan = make_session(listen=["tcp/127.0.0.1:7999"], config_file=peer)
    assert plan.listen == ("tcp/127.0.0.1:7999",)
    open_ = tmp_path / "open.json5"
    open_.write_text('{ mode: "peer", listen: { endpoints: ["tcp/0.0.0.0:7998"] }, '
                     'scouting: { multicast: { enabled: true } } }')
    _conf, plan = make_session(listen=None, config_file=open_, default_listen=["tcp/127.0.0.1:7447"])
    assert plan.listen == ("tcp/0.0.0.0:7998",) and plan.multicast is True     # the file said so
    # the client side: a file without connect endpoints keeps the loopback daemon; one with them keeps its own
    _conf, plan = make_session(config_file=peer, default_connect=["tcp/127.0.0.1:7447"])
    assert plan.connect == ("tcp/127.0.0.1:7447",) and plan.listen == ()
    conn = tmp_path / "conn.json5"
    conn.write_text('{ connect: { endpoints: ["tcp/10.0.0.7:7447"] } }')
    _conf, plan = make_session(config_file=conn, default_connect=["tcp/127.0.0.1:7447"])
    assert plan.connect == ("tcp/10.0.0.7:7447",)


def test_default_key_drops_the_map_suffix():
    from queryd.cli import default_key

    assert default_key(Path("/x/office.map")) == "goslam/office"
    assert default_key(Path("/x/office")) == "goslam/office"


# -- 4: ask --config -------------------------------------------------------------------------------------------------
def test_ask_reads_a_config_file(tmp_path, daemon):
    conf = tmp_path / "client.json5"
    conf.write_text('{ mode: "peer", connect: { endpoints: ["%s"] } }' % daemon.endpoint)
    out = _queryd("ask", "backpack", "--key", daemon.key, "--config", str(conf), "--no-plan", "--json")
    assert out.returncode == 0, out.stderr
    assert json.loads(out.stdout)["objects"]


# -- 9: a damaged map is refused at serve ---------------------------------------------------------------------------
def test_damaged_map_is_refused_at_serve(tmp_path, office_map):
    bad = tmp_path / "office"
    shutil.copytree(office_map, bad)
    db = bad / "map.sqlite"
    b = bytearray(db.read_bytes())
    b[len(b) // 2] ^= 0x01          # one flipped bit
    db.write_bytes(bytes(b))
    out = _queryd("serve", str(bad), "--listen", f"tcp/127.0.0.1:{free_port()}")
    assert out.returncode == 2, out.stderr
    assert "is damaged: map.sqlite: sha256" in out.stderr and "--no-verify" in out.stderr
    assert len(out.stderr.strip().splitlines()) == 1


# -- 8 (+ 3, 9, 6 on the same daemon): --no-verify, --config output, --info-paths; then kill -9 --------------------
def _children(pid: int) -> list[int]:
    out = []
    for d in Path("/proc").iterdir():
        if d.name.isdigit():
            try:
                stat = (d / "stat").read_text()
            except OSError:
                continue
            if int(stat.rsplit(")", 1)[1].split()[1]) == pid:
                out.append(int(d.name))
    return out


def _cmdline(pid: int) -> str:
    try:
        return (Path("/proc") / str(pid) / "cmdline").read_bytes().replace(b"\0", b" ").decode()
    except OSError:
        return ""


def test_workers_die_with_a_killed_daemon(tmp_path, office_map):
    served = tmp_path / "office"
    shutil.copytree(office_map, served)
    (served / "stray.txt").write_text("not in the manifest")       # damage that still loads
    conf = tmp_path / "peer.json5"
    conf.write_text('{ mode: "peer" }')
    d = Daemon(served, "goslam/office-kill", extra=["--no-verify", "--config", str(conf), "--info-paths"])
    try:
        d.wait_ready()
        with Client(connect=[d.endpoint]) as c:
            info = c.info(d.key)[d.key]
            assert info["map_dir"] == str(served.resolve())
            [a] = c.ask(QueryRequest("whiteboard"), key=d.key, timeout_s=60)
            assert a.reply["path"] is not None            # the planner worker is up
        kids = _children(d.proc.pid)
        assert any("multiprocessing" in _cmdline(k) for k in kids), [(k, _cmdline(k)) for k in kids]
        os.kill(d.proc.pid, signal.SIGKILL)
        d.proc.wait(timeout=10)
        deadline = time.monotonic() + 20
        while any(Path(f"/proc/{k}").exists() and _state(k) != "Z" for k in kids) and time.monotonic() < deadline:
            time.sleep(0.1)
        alive = [(k, _cmdline(k)) for k in kids if Path(f"/proc/{k}").exists() and _state(k) != "Z"]
        assert not alive, f"outlived the daemon: {alive}"
    finally:
        d.stop()
    out = d.proc.stdout.read()
    assert "not verifying" in out and f"listening on {d.endpoint}; multicast scouting off, config {conf}" in out


def _state(pid: int) -> str:
    try:
        return (Path("/proc") / str(pid) / "stat").read_text().rsplit(")", 1)[1].split()[0]
    except OSError:
        return "gone"


def test_serve_verifies_and_reports_the_time(office_map):
    from queryd.cli import _verify_map

    files, took_s = _verify_map(office_map)
    assert files >= 4 and 0 < took_s < 60


def test_serve_json_prints_one_status_object_per_line(office_map):
    d = Daemon(office_map, "goslam/office-json", extra=["--json", "--no-plan"])
    try:
        d.wait_ready()
    finally:
        rc = d.stop()
    events = [json.loads(line) for line in d.proc.stdout.read().splitlines() if line.startswith("{")]
    by = {e["event"]: e for e in events}
    assert rc == 0 and list(by) == ["verified", "glosses", "serving", "stopping"]
    assert by["verified"]["files"] >= 4 and by["verified"]["seconds"] >= 0
    assert by["glosses"]["glosses"] > 0      # the classes' WordNet glosses, embedded before serving
    serving = by["serving"]
    assert serving["key"] == "goslam/office-json" and serving["listen"] == [d.endpoint]
    assert serving["multicast"] is False and len(serving["map_id"]) >= 8 and serving["zid"] and serving["public_key"]


# -- 5: signatures ---------------------------------------------------------------------------------------------------
def test_signatures_bind_key_request_and_reply():
    signer = ReplySigner.generate()
    att = signer.attachment(key_expr="goslam/a/query", request=b'{"text":"desk"}', reply=b'{"objects":[]}')
    assert signer_of_answer(att, key_expr="goslam/a/query", request=b'{"text":"desk"}',
                            reply=b'{"objects":[]}') == signer.public_key
    for kw in [dict(key_expr="goslam/b/query", request=b'{"text":"desk"}', reply=b'{"objects":[]}'),
               dict(key_expr="goslam/a/query", request=b'{"text":"lamp"}', reply=b'{"objects":[]}'),
               dict(key_expr="goslam/a/query", request=b'{"text":"desk"}', reply=b'{"objects":[1]}')]:
        assert signer_of_answer(att, **kw) is None
    assert signer_of_answer(b"not json", key_expr="k", request=b"", reply=b"") is None
    err = signer.sign_error({"error": "bad_request", "message": "x", "map_id": None}, request=b"r")
    assert signer_of_error(json.loads(json.dumps(err)), request=b"r") == signer.public_key
    assert signer_of_error({**err, "message": "y"}, request=b"r") is None


def test_sign_key_file_is_private_and_stable(tmp_path):
    path = tmp_path / "daemon.key"
    a = ReplySigner.from_file(path)
    assert (path.stat().st_mode & 0o777) == 0o600
    assert ReplySigner.from_file(path).public_key == a.public_key
    path.write_text("not a key")
    from queryd import UsageError

    with pytest.raises(UsageError, match="--sign-key.*Ed25519"):
        ReplySigner.from_file(path)
