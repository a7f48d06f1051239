"""`queryd` command line: serve a map over zenoh, ask a daemon, evaluate a map (CONTRACT.md sections 2-4).

Exit status: 0 ok, 2 bad usage or bad input (one-line reason on stderr), 1 internal failure.
"""
from __future__ import annotations

import argparse
import json
import logging
import signal
import sys
import threading
from pathlib import Path

from ._errors import QuerydError
from ._zconfig import DEFAULT_ENDPOINT


def _parse_xyz(text: str) -> tuple[float, float, float]:
    try:
        parts = [float(v) for v in text.split(",")]
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected X,Y,Z in metres, got {text!r}") from None
    if len(parts) != 3:
        raise argparse.ArgumentTypeError(f"expected 3 comma-separated numbers, got {text!r}")
    return tuple(parts)  # type: ignore[return-value]


def _goslam_version() -> str:
    from importlib.metadata import PackageNotFoundError, version

    try:
        return version("goslam")
    except PackageNotFoundError:   # run from a source tree that was never installed
        return "unknown"


def build_parser() -> argparse.ArgumentParser:
    from mapper.segment import segmenter_names

    parser = argparse.ArgumentParser(prog="queryd", description="Open-vocabulary object queries over goslam maps.")
    parser.add_argument("--version", action="version", version=f"%(prog)s (goslam) {_goslam_version()}")
    sub = parser.add_subparsers(dest="command", required=True)

    p = sub.add_parser("serve", help="serve a map on zenoh")
    p.add_argument("map_dir", type=Path)
    p.add_argument("--key", help="key prefix (default goslam/<map name>)")
    p.add_argument("--listen", action="append", help=f"zenoh endpoint to listen on (default {DEFAULT_ENDPOINT})")
    p.add_argument("--connect", action="append", help="zenoh endpoint to connect to (a router or another peer)")
    p.add_argument("--config", type=Path, help="zenoh JSON5 config file (for real networks)")
    p.add_argument("--workers", type=int, default=4, help="query worker threads")
    p.add_argument("--segmenter", choices=[n for n in segmenter_names() if n != "none"],
                   help="re-segments keyframes at query time (default: the one the map was built with)")
    p.add_argument("--query-config", type=Path, metavar="FILE.toml",
                   help="query tuning: the [query] table (EngineConfig keys, see queryd/_config.py)")
    p.add_argument("--robot", choices=["aerial", "ground"], help="planner robot model (default aerial)")
    p.add_argument("--robot-radius", type=float, help="metres (default 0.15)")
    p.add_argument("--no-plan", action="store_true", help="never plan (no planner worker)")
    p.add_argument("--foxglove", type=int, metavar="PORT",
                   help="also serve the map and each answer's boxes and path to Foxglove (WebSocket; 0: any port)")
    p.add_argument("--foxglove-host", default="127.0.0.1", help="address of the Foxglove WebSocket (default 127.0.0.1)")

    p = sub.add_parser("ask", help="ask the daemon(s) for an object")
    p.add_argument("text")
    p.add_argument("--key", default="goslam/*", help="a daemon's key, or a wildcard for a fleet (default goslam/*)")
    p.add_argument("--connect", action="append", help=f"zenoh endpoint (default {DEFAULT_ENDPOINT})")
    p.add_argument("--start", type=_parse_xyz, help="X,Y,Z start of the path, metres (default: first camera position)")
    p.add_argument("--no-plan", action="store_true")
    p.add_argument("--max-results", type=int, default=5)
    p.add_argument("--timeout", type=float, default=10.0, help="seconds")
    p.add_argument("--json", action="store_true", help="print exactly the reply object (one per daemon and line)")
    p.add_argument("--png", type=Path, help="also draw the answer and path over the map (needs the map locally)")
    p.add_argument("--map", type=Path, help="the map directory for --png (default: the daemon's info); with --mcap, "
                                            "the map is recorded too")
    p.add_argument("--mcap", type=Path, metavar="OUT.mcap", help="record the answers' boxes and paths for Foxglove")

    p = sub.add_parser("eval", help="precision / recall / IoU of the Go-SLAM query and two baselines")
    p.add_argument("map_dir", type=Path)
    p.add_argument("--log", required=True, type=Path, help="the log with /groundtruth/objects")
    p.add_argument("--queries", type=Path, help='JSON [{"text": ..., "targets": [gt ids]}]')
    p.add_argument("--json", action="store_true")
    p.add_argument("--out", type=Path, help="also write the JSON results here")
    return parser


def run_serve(args: argparse.Namespace) -> int:
    from mapstore import open_map

    from schemas.config import merge_table

    from ._config import load_engine_config
    from ._engine import QueryEngine
    from ._server import QueryServer
    from ._zconfig import make_config

    handler = logging.StreamHandler()
    handler.setFormatter(logging.Formatter("%(asctime)s queryd %(levelname)s %(message)s"))
    qlog = logging.getLogger("queryd")   # only ours: faiss and friends log noise at INFO
    qlog.addHandler(handler)
    qlog.setLevel(logging.INFO)
    map_dir: Path = args.map_dir
    key = args.key or f"goslam/{map_dir.resolve().name}"
    flags = {k: v for k, v in (("robot", args.robot), ("robot_radius_m", args.robot_radius)) if v is not None}
    config = merge_table(load_engine_config(args.query_config), flags, source="command line")
    open_map(map_dir)  # fail fast (exit 2) on a missing or damaged map, before models load
    engine = QueryEngine.from_map_dir(map_dir, segmenter=args.segmenter, config=config, plan=not args.no_plan)
    listen = args.listen or ([DEFAULT_ENDPOINT] if args.config is None else None)
    zconf = make_config(listen=listen, connect=args.connect, config_file=args.config)
    stop = threading.Event()
    for sig in (signal.SIGINT, signal.SIGTERM):
        signal.signal(sig, lambda *_: stop.set())
    view = None
    try:
        if args.foxglove is not None:
            from mapstore import MapView, ViewOptions

            from ._foxglove import PublishingEngine

            view = MapView(open_map(map_dir), options=ViewOptions(host=args.foxglove_host, port=args.foxglove,
                                                                   name=f"queryd {key}"))
            view.start()
            engine = PublishingEngine(engine, view, key=key)
            print(f"queryd: Foxglove view of {map_dir} and its answers on {view.url}", flush=True)
        with QueryServer(engine, key=key, config=zconf, workers=args.workers):
            print(f"queryd: serving {map_dir} on {key}/query (listening on {', '.join(listen or ['config'])})",
                  flush=True)
            stop.wait()
            print("queryd: shutting down, answering queries in flight", flush=True)
    finally:
        engine.close()
        if view is not None:
            view.stop()
            view.map.close()
    return 0


def _format_human(key: str, reply: dict) -> str:
    lines = [f"[{key}] '{reply['query']}' -> class {reply['matched_class']!r} (score {reply['class_score']})"]
    if not reply["objects"]:
        lines.append("  no matching object")
    for i, o in enumerate(reply["objects"], 1):
        lo = ", ".join(f"{v:.2f}" for v in o["bbox_min"])
        hi = ", ".join(f"{v:.2f}" for v in o["bbox_max"])
        lines.append(f"  {i}. {o['label']} ids={o['object_ids']} score={o['score']:.2f} box=[{lo}] .. [{hi}] "
                     f"gaussians={o['gaussian_count']} keyframes={o['keyframes'][:8]}")
    path = reply.get("path")
    if path:
        lines.append(f"  path ({path['planner']}): {len(path['waypoints'])} waypoints, {path['length_m']:.2f} m, "
                     f"start {[round(v, 2) for v in path['start']]} -> goal {[round(v, 2) for v in path['goal']]}")
    elif reply.get("no_path_reason"):
        lines.append(f"  no path: {reply['no_path_reason']}")
    t = reply.get("timing_ms", {})
    lines.append("  timing " + " ".join(f"{k}={v:.1f}ms" for k, v in t.items()))
    return "\n".join(lines)


def run_ask(args: argparse.Namespace) -> int:
    from ._client import Client
    from ._request import QueryRequest

    request = QueryRequest(text=args.text, start=args.start, plan=not args.no_plan, max_results=args.max_results)
    with Client(connect=args.connect or [DEFAULT_ENDPOINT]) as client:
        answers = client.ask(request, key=args.key, timeout_s=args.timeout)
        for a in answers:
            print(json.dumps(a.reply) if args.json else _format_human(a.key, a.reply))
        if args.mcap:
            from ._foxglove import write_answers_mcap

            rec = write_answers_mcap([(a.key.removesuffix("/query"), a.reply) for a in answers], args.mcap,
                                     map_dir=args.map)
            if not args.json:
                print(f"wrote {rec.path} ({len(answers)} answer(s))")
        if args.png:
            from ._draw import draw_answer

            map_dir = args.map
            if map_dir is None:
                info = client.info(answers[0].key.removesuffix("/query"))
                map_dir = Path(next(iter(info.values())).get("map_dir", "")) if info else None
            if map_dir is None or not Path(map_dir).exists():
                raise QuerydError("--png needs the map directory: pass --map MAP_DIR")
            draw_answer(Path(map_dir), answers[0].reply, args.png)
            if not args.json:
                print(f"wrote {args.png}")
    return 0


def run_eval(args: argparse.Namespace) -> int:
    import os
    import tempfile

    from ._eval import EvalInputError, evaluate, format_go_slam_queries, format_table

    if not args.log.exists():
        raise EvalInputError(str(args.log), "no such file")
    scene = args.map_dir.resolve().name
    result = evaluate(args.map_dir, args.log, queries_file=args.queries)
    if args.out:
        fd, tmp = tempfile.mkstemp(dir=Path(args.out).resolve().parent, suffix=".tmp")
        with os.fdopen(fd, "w") as f:
            json.dump(result, f, indent=1)
        os.replace(tmp, args.out)
    if args.json:
        json.dump(result, sys.stdout)
        print()
    else:
        print(format_table({scene: result}))
        print(format_go_slam_queries(result))
    return 0


def main(argv: list[str] | None = None) -> int:
    from schemas import report_error

    parser = build_parser()
    args = parser.parse_args(argv)
    try:
        return {"serve": run_serve, "ask": run_ask, "eval": run_eval}[args.command](args)
    except BaseException as exc:   # noqa: BLE001  (the one error rule: schemas.report_error)
        return report_error(exc, prog=f"queryd {args.command}")


if __name__ == "__main__":
    sys.exit(main())
