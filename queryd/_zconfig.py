"""zenoh session configuration: loopback and no multicast scouting unless told otherwise."""
from __future__ import annotations

import json
from pathlib import Path

import zenoh

DEFAULT_ENDPOINT = "tcp/127.0.0.1:7447"


def make_config(*, listen: list[str] | None = None, connect: list[str] | None = None,
                config_file: Path | None = None) -> zenoh.Config:
    """A peer config.

    zenoh's default listens on every interface and multicasts; without a config file we listen only where told
    (loopback by default for the daemon) and turn multicast scouting off. A user's config file is taken as it is,
    with --listen/--connect applied on top.
    """
    if config_file is not None:
        conf = zenoh.Config.from_file(str(config_file))
    else:
        conf = zenoh.Config()
        conf.insert_json5("mode", json.dumps("peer"))
        conf.insert_json5("scouting/multicast/enabled", "false")
        conf.insert_json5("listen/endpoints", json.dumps(list(listen or [])))
    if config_file is not None and listen:
        conf.insert_json5("listen/endpoints", json.dumps(list(listen)))
    if connect:
        conf.insert_json5("connect/endpoints", json.dumps(list(connect)))
    return conf
