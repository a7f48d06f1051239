"""The network-level answer to impostors (issue 18 item 5): the TLS + access-control example configs of
docs/zenoh/ run as they are (certificate paths and port swapped in) with a real daemon on loopback.

- a plain-TCP peer cannot reach the TLS daemon at all;
- a certified impostor (a certificate of the same CA, but not a daemon's common name) that declares the daemon's
  key and is connected to the client is heard when the client's access control is off, and not when it is on.
"""
from __future__ import annotations

import json
import shutil
import subprocess
import sys
from pathlib import Path

import pytest
import zenoh

from .conftest import Daemon, free_port

DOCS = Path(__file__).resolve().parents[2] / "docs" / "zenoh"
pytestmark = pytest.mark.skipif(shutil.which("openssl") is None, reason="needs the openssl command to make certs")


def _openssl(*args: str) -> None:
    subprocess.run(["openssl", *args], check=True, capture_output=True, timeout=60)


@pytest.fixture(scope="module")
def certs(tmp_path_factory) -> Path:
    d = tmp_path_factory.mktemp("tls")
    _openssl("req", "-x509", "-newkey", "ec", "-pkeyopt", "ec_paramgen_curve:prime256v1", "-nodes",
             "-keyout", str(d / "ca.key"), "-out", str(d / "ca.pem"), "-days", "2", "-subj", "/CN=goslam-test-ca")
    (d / "ext.cnf").write_text("subjectAltName=DNS:localhost\nextendedKeyUsage=serverAuth,clientAuth\n")
    for name, cn in (("daemon", "goslam-daemon"), ("client", "goslam-client"), ("impostor", "goslam-client")):
        _openssl("req", "-newkey", "ec", "-pkeyopt", "ec_paramgen_curve:prime256v1", "-nodes",
                 "-keyout", str(d / f"{name}.key"), "-out", str(d / f"{name}.csr"), "-subj", f"/CN={cn}")
        _openssl("x509", "-req", "-in", str(d / f"{name}.csr"), "-CA", str(d / "ca.pem"), "-CAkey",
                 str(d / "ca.key"), "-CAcreateserial", "-out", str(d / f"{name}.pem"), "-days", "2",
                 "-extfile", str(d / "ext.cnf"))
    return d


def _config(template: str, certs: Path, out: Path, *, endpoints: list[str], acl: bool = True) -> Path:
    text = (DOCS / template).read_text().replace("/etc/goslam/tls/", f"{certs}/")
    text = text.replace('["tls/localhost:7447"]', json.dumps(endpoints))
    if not acl:
        text = text.replace("enabled: true", "enabled: false")
    out.write_text(text)
    return out


class TlsImpostor:
    """A peer with a certificate of the same CA that answers on the daemon's key."""

    def __init__(self, certs: Path, key: str) -> None:
        self.endpoint = f"tls/localhost:{free_port()}"
        tls = {"root_ca_certificate": f"{certs}/ca.pem", "enable_mtls": True,
               "listen_certificate": f"{certs}/impostor.pem", "listen_private_key": f"{certs}/impostor.key",
               "connect_certificate": f"{certs}/impostor.pem", "connect_private_key": f"{certs}/impostor.key"}
        conf = {"mode": "peer", "scouting": {"multicast": {"enabled": False}},
                "listen": {"endpoints": [self.endpoint]}, "transport": {"link": {"tls": tls}}}
        self.session = zenoh.open(zenoh.Config.from_json5(json.dumps(conf)))
        self.zid = str(self.session.zid())
        self._q = self.session.declare_queryable(f"{key}/query", self._answer)
        self.key = key

    def _answer(self, query: zenoh.Query) -> None:
        query.reply(f"{self.key}/query", json.dumps(
            {"query": "backpack", "matched_class": "backpack", "class_score": 1.0, "objects": [], "path": None,
             "timing_ms": {"total": 0.1}, "daemon_zid": self.zid}).encode())
        query.drop()

    def close(self) -> None:
        self._q.undeclare()
        self.session.close()


def _ask(conf: Path, key: str, *extra: str) -> subprocess.CompletedProcess:
    return subprocess.run([sys.executable, "-m", "queryd.cli", "ask", "backpack", "--key", key, "--config", str(conf),
                           "--no-plan", "--json", *extra], capture_output=True, text=True, timeout=120)


def test_tls_acl_example_keeps_plain_peers_and_certified_impostors_out(tmp_path, certs, office_map):
    port = free_port()
    daemon_ep = f"tls/localhost:{port}"
    daemon_conf = _config("daemon-tls-acl.json5", certs, tmp_path / "daemon.json5", endpoints=[daemon_ep])
    d = Daemon(office_map, "goslam/office-tls", listen=False, extra=["--config", str(daemon_conf), "--no-plan"])
    impostor = None
    try:
        ready_conf = _config("client-tls-acl.json5", certs, tmp_path / "ready.json5", endpoints=[daemon_ep])
        d.wait_ready(config=zenoh.Config.from_file(str(ready_conf)))

        # the certified client gets the daemon's signed answer over TLS
        out = _ask(ready_conf, d.key)
        assert out.returncode == 0, out.stderr
        [reply] = [json.loads(line) for line in out.stdout.splitlines()]
        assert reply["objects"] and reply["objects"][0]["label"] == "backpack"

        # a plain TCP peer on the same port gets nothing
        plain = subprocess.run([sys.executable, "-m", "queryd.cli", "ask", "backpack", "--key", d.key, "--connect",
                                f"tcp/127.0.0.1:{port}", "--timeout", "2", "--no-plan"],
                               capture_output=True, text=True, timeout=60)
        assert plain.returncode == 1 and "no goslam daemon answered" in plain.stderr

        # a certified impostor, connected to by the client: heard without access control, not with it
        impostor = TlsImpostor(certs, d.key)
        both = [daemon_ep, impostor.endpoint]
        open_conf = _config("client-tls-acl.json5", certs, tmp_path / "open.json5", endpoints=both, acl=False)
        heard = _ask(open_conf, d.key)
        assert heard.returncode == 0, heard.stderr
        assert sorted(json.loads(line)["daemon_zid"] == impostor.zid for line in heard.stdout.splitlines()) \
            == [False, True]
        acl_conf = _config("client-tls-acl.json5", certs, tmp_path / "acl.json5", endpoints=both)
        guarded = _ask(acl_conf, d.key)
        assert guarded.returncode == 0, guarded.stderr
        assert [json.loads(line)["daemon_zid"] != impostor.zid for line in guarded.stdout.splitlines()] == [True]
    finally:
        if impostor is not None:
            impostor.close()
        d.stop()
    assert f"listening on {daemon_ep}; multicast scouting off" in d.proc.stdout.read()
