"""zenoh session configuration: loopback and no multicast scouting unless told otherwise.

zenoh's own defaults listen on every interface and multicast to find peers. goslam keeps its safe defaults
(mode peer, multicast scouting off, listen only where told) even under a user's config file, unless that file
sets the key itself: a file of `{ mode: "peer" }` does not open the daemon to the whole network.
"""
from __future__ import annotations

import json
import re
import socket
from dataclasses import dataclass
from pathlib import Path

import zenoh

from ._errors import UsageError

DEFAULT_ENDPOINT = "tcp/127.0.0.1:7447"

# zenoh reports a key the file did not set with its built-in default: the comparison tells us which keys the
# user set. (A file that spells out zenoh's exact default is taken as not setting it: we stay on the safe side.)
_SAFE_KEYS = ("mode", "scouting/multicast/enabled", "listen/endpoints")
_RX_MAX = "transport/link/rx/max_message_size"


@dataclass(frozen=True)
class SessionPlan:
    """What a session will do, for the daemon to print: its listen and connect endpoints and multicast."""

    listen: tuple[str, ...]
    connect: tuple[str, ...]
    multicast: bool
    config_file: Path | None

    def describe(self) -> str:
        listen = ", ".join(self.listen) or "no endpoint"
        scouting = "multicast scouting on" if self.multicast else "multicast scouting off"
        src = f", config {self.config_file}" if self.config_file else ""
        return f"listening on {listen}; {scouting}{src}"


def _json_of(conf: zenoh.Config, key: str):
    try:
        return json.loads(conf.get_json(key))
    except Exception:  # noqa: BLE001 - zenoh raises ZError for an unknown key
        return None


def _first_line(exc: Exception) -> str:
    """zenoh's message on one line: without the Rust source location, the caret drawing folded in."""
    text = re.sub(r" at /\S+\.rs:\d+\.?", "", str(exc))
    m = re.search(r"-->\s*(\d+):(\d+).*?=\s*(.+)", text, flags=re.S)
    if m:   # a JSON5 syntax error: " --> 1:9 | ... = expected array, ..."
        return f"line {m.group(1)} column {m.group(2)}: {m.group(3).strip()}"
    m = re.search(r'msg: "(.*?)", location: Some\(Location \{ line: (\d+), column: (\d+)', text, flags=re.S)
    if m:
        return f"line {m.group(2)} column {m.group(3)}: {m.group(1)}"
    return " ".join(text.split()) or type(exc).__name__


def load_config_file(path: Path, *, flag: str = "--config") -> zenoh.Config:
    """A zenoh JSON5 config file; UsageError naming the flag and file when it is missing or unreadable."""
    if not path.is_file():
        raise UsageError(flag, f"{path} does not exist" if not path.exists() else f"{path} is not a file")
    try:
        return zenoh.Config.from_file(str(path))
    except Exception as exc:  # noqa: BLE001 - zenoh.ZError: a JSON5 or config-key error
        raise UsageError(flag, f"{path} is not a valid zenoh config: {_first_line(exc)}") from None


def make_config(*, listen: list[str] | None = None, connect: list[str] | None = None,
                config_file: Path | None = None) -> zenoh.Config:
    """A peer config: listen only on `listen` (none: no listener), connect to `connect`, no multicast.

    With `config_file`, the file's settings win for every key it sets; mode, multicast scouting and listen
    endpoints it does not set keep the safe values above. --listen / --connect always apply on top.
    Raises UsageError for a bad endpoint or config file.
    """
    return make_session(listen=listen, connect=connect, config_file=config_file)[0]


def make_session(*, listen: list[str] | None = None, connect: list[str] | None = None,
                 config_file: Path | None = None, default_listen: list[str] | None = None,
                 default_connect: list[str] | None = None,
                 rx_max_message_bytes: int | None = None) -> tuple[zenoh.Config, SessionPlan]:
    """make_config, and the SessionPlan that says what the resulting session listens on.

    Listen endpoints: `listen` (the flags) if given, else the file's, else `default_listen` (the daemon's
    loopback endpoint; none for a client). Connect endpoints likewise: `connect`, else the file's, else
    `default_connect` (the client's loopback daemon).

    rx_max_message_bytes: the largest message zenoh reassembles (unless the file sets
    transport/link/rx/max_message_size). zenoh's default is 1 GiB, and it buffers a message whole before the
    application sees its size: a daemon caps it so a huge payload is dropped by zenoh (the sender waits out its
    timeout) instead of costing its size in memory.
    """
    default = zenoh.Config()
    conf = load_config_file(config_file) if config_file is not None else zenoh.Config()
    unset = {k for k in (*_SAFE_KEYS, _RX_MAX, "connect/endpoints") if _json_of(conf, k) == _json_of(default, k)}
    if rx_max_message_bytes is not None and _RX_MAX in unset:
        conf.insert_json5(_RX_MAX, str(int(rx_max_message_bytes)))
    if "mode" in unset:
        conf.insert_json5("mode", json.dumps("peer"))
    if "scouting/multicast/enabled" in unset:
        conf.insert_json5("scouting/multicast/enabled", "false")
    if listen or "listen/endpoints" in unset:
        _insert_endpoints(conf, "listen/endpoints", list(listen or default_listen or []), "--listen")
    if connect or (default_connect and "connect/endpoints" in unset):
        _insert_endpoints(conf, "connect/endpoints", list(connect or default_connect or []), "--connect")
    listened = _json_of(conf, "listen/endpoints")
    if isinstance(listened, dict):   # zenoh's per-mode form
        listened = listened.get(_json_of(conf, "mode") or "peer", [])
    connected = _json_of(conf, "connect/endpoints")
    if isinstance(connected, dict):
        connected = connected.get(_json_of(conf, "mode") or "peer", [])
    plan = SessionPlan(listen=tuple(listened or ()), connect=tuple(connected or ()),
                       multicast=bool(_json_of(conf, "scouting/multicast/enabled")), config_file=config_file)
    return conf, plan


def _insert_endpoints(conf: zenoh.Config, key: str, endpoints: list[str], flag: str) -> None:
    for ep in endpoints:
        probe = zenoh.Config()
        try:
            probe.insert_json5(key, json.dumps([ep]))
        except Exception as exc:  # noqa: BLE001
            raise UsageError(flag, f"{ep!r} is not a zenoh endpoint (expected PROTOCOL/ADDRESS, e.g. "
                                   f"tcp/127.0.0.1:7447)") from None
    conf.insert_json5(key, json.dumps(endpoints))


def check_listen_free(endpoints: tuple[str, ...] | list[str], *, flag: str = "--listen") -> None:
    """UsageError when a tcp/udp/tls/quic listen endpoint's port is already taken (e.g. 7447 by a zenoh router).

    Checked before the map loads, so a taken port costs no loading time; SO_REUSEADDR mirrors zenoh's own bind, so
    only a port somebody listens on counts as taken.
    """
    for ep in endpoints:
        proto, _, rest = ep.partition("/")
        if proto not in ("tcp", "udp", "tls", "quic"):
            continue
        addr = rest.split("?")[0].split("#")[0]
        host, _, port_text = addr.rpartition(":")
        host = host.strip("[]")
        if not port_text.isdigit() or int(port_text) == 0:
            continue
        try:
            infos = socket.getaddrinfo(host or None, int(port_text),
                                       type=socket.SOCK_STREAM if proto in ("tcp", "tls") else socket.SOCK_DGRAM)
        except socket.gaierror as exc:
            raise UsageError(flag, f"{ep}: cannot resolve host {host!r} ({exc.strerror})") from None
        family, stype, _, _, sockaddr = infos[0]
        with socket.socket(family, stype) as s:
            s.setsockopt(socket.SOL_SOCKET, socket.SO_REUSEADDR, 1)
            try:
                s.bind(sockaddr)
            except OSError as exc:
                hint = " (7447 is also the default port of a zenoh router, e.g. ROS 2's rmw_zenoh)" \
                    if int(port_text) == 7447 else ""
                raise UsageError(flag, f"cannot listen on {ep}: {exc.strerror}{hint}; pick another port") from None


def check_key(key: str, *, flag: str = "--key", allow_wildcards: bool) -> str:
    """A valid zenoh key expression (concrete unless `allow_wildcards`); UsageError naming the flag otherwise."""
    if not key:
        raise UsageError(flag, "is empty")
    try:
        zenoh.KeyExpr(key)
    except Exception as exc:  # noqa: BLE001 - zenoh.ZError
        raise UsageError(flag, f"{key!r} is not a zenoh key expression: {_first_line(exc)}") from None
    if not allow_wildcards and any(c in key for c in "*$?#"):
        raise UsageError(flag, f"{key!r} holds a wildcard; a daemon serves one concrete key like goslam/office")
    if key.endswith(("/query", "/info", "/alive")):
        raise UsageError(flag, f"{key!r}: give the key prefix, without /query, /info or /alive")
    return key
