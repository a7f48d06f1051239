"""Foxglove and 3DGS export benchmark: `export --mcap` and `export --ply --sh-degree 3` time and size, and how long
`mapstore view` takes from start to a WebSocket client holding the whole point cloud.

    python -m bench.bench_foxglove [--sizes 50000,500000] [--no-results]

Maps are synthetic (random splats, 20 objects, 4 keyframes at 160x120), written with MapWriter like
bench_mapstore's. Nothing is tuned on them, so there is no held-back split to report. The view is timed
in-process: from building and logging the map's messages (what MapView.start does) until a client on loopback,
connected beforehand, has subscribed to the advertised cloud and received its last byte.
"""
from __future__ import annotations

import argparse
import json
import os
import platform
import sys
import tempfile
import threading
import time
from pathlib import Path


import mapstore as ms
from mapstore.cli import export_ply

from .bench_mapstore import build


def _view_seconds(map_dir: Path) -> tuple[float, int]:
    """Seconds from MapView.start() to the point cloud fully received by a subscribed client; its payload bytes."""
    from websockets.sync.client import connect

    with ms.open_map(map_dir) as m:
        # the latched publisher MapView uses, started empty: the client connects first, then the timed part builds
        # and logs the map's messages; the client subscribes when the cloud's channel is advertised, which makes
        # the view send the latched cloud again (the path every real subscriber takes)
        view = ms.FoxgloveView(options=ms.ViewOptions(port=0, keyframe_period_s=0)).start()
        try:
            got: dict = {}
            ready = threading.Event()

            def client() -> None:
                with connect(view.url, subprotocols=["foxglove.sdk.v1"], open_timeout=30, max_size=None) as ws:
                    ready.set()
                    deadline = time.monotonic() + 120
                    chan = None
                    while time.monotonic() < deadline:
                        msg = ws.recv(timeout=max(0.1, deadline - time.monotonic()))
                        if isinstance(msg, str):
                            j = json.loads(msg)
                            for c in j.get("channels", []) if j["op"] == "advertise" else []:
                                if c["topic"] == "/goslam/splats":
                                    chan = c
                                    ws.send(json.dumps({"op": "subscribe",
                                                        "subscriptions": [{"id": 1, "channelId": c["id"]}]}))
                        elif chan is not None and msg[0] == 1:
                            got["t"], got["bytes"] = time.perf_counter(), len(msg) - 13
                            return

            th = threading.Thread(target=client)
            th.start()
            ready.wait(30)
            t0 = time.perf_counter()
            for topic, message in ms.static_messages(m, stamp_ns=time.time_ns()):
                view.publish(topic, message)
            th.join(120)
            if "t" not in got:
                raise RuntimeError("the client received no point cloud within 120 s")
            return got["t"] - t0, got["bytes"]
        finally:
            view.stop()


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--sizes", default="50000,500000", help="comma-separated splat counts")
    ap.add_argument("--no-results", action="store_true", help="do not write bench/RESULTS.md")
    args = ap.parse_args(argv)
    rows = []
    with tempfile.TemporaryDirectory(prefix="bench_foxglove_") as tmp:
        for n in [int(s) for s in args.sizes.split(",") if s]:
            path = Path(tmp) / f"map_{n}"
            build(path, n)
            with ms.open_map(path) as m:
                t0 = time.perf_counter()
                rec = ms.export_mcap(m, Path(tmp) / f"{n}.mcap")
                t_mcap = time.perf_counter() - t0
                t0 = time.perf_counter()
                ply = export_ply(m, Path(tmp) / f"{n}.ply", sh_degree=3, axes="opencv")
                t_ply = time.perf_counter() - t0
            t_view, cloud_bytes = _view_seconds(path)
            row = {"splats": n, "mcap_s": t_mcap, "mcap_mb": rec.size_bytes / 1e6, "ply_s": t_ply,
                   "ply_mb": ply.stat().st_size / 1e6, "view_s": t_view, "cloud_mb": cloud_bytes / 1e6}
            rows.append(row)
            print(f"{n:>8} splats: export --mcap {t_mcap:.2f} s ({row['mcap_mb']:.1f} MB), --ply --sh-degree 3 "
                  f"--axes opencv {t_ply:.2f} s ({row['ply_mb']:.1f} MB), view start -> cloud received "
                  f"{t_view:.2f} s ({row['cloud_mb']:.1f} MB)", flush=True)
    md = ["## Foxglove and 3DGS export (`python -m bench.bench_foxglove`)", "",
          f"Machine: {platform.machine()}, {os.cpu_count()} CPUs (shared with other work while it ran), Python "
          f"{platform.python_version()}; synthetic maps (bench_mapstore's), nothing tuned on them; page cache warm.",
          "", "| splats | export --mcap s | MCAP MB (zstd) | export --ply --sh-degree 3 s | PLY MB "
          "| view start -> cloud received s | cloud message MB |", "|---:|---:|---:|---:|---:|---:|---:|"]
    for r in rows:
        md.append(f"| {r['splats']:,} | {r['mcap_s']:.2f} | {r['mcap_mb']:.1f} | {r['ply_s']:.2f} | {r['ply_mb']:.1f} "
                  f"| {r['view_s']:.2f} | {r['cloud_mb']:.1f} |")
    md += ["", "The point cloud is 24 bytes a splat (xyz, rgba, opacity, object_id); the random colours of these maps "
           "compress poorly, so a real map's MCAP is smaller."]
    if not args.no_results:
        from bench._results import write_section

        write_section("bench_foxglove", "\n".join(md))
    print("\n".join(md))
    return 0


if __name__ == "__main__":
    sys.exit(main())
