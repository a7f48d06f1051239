"""`queryd` command line: serve a map over zenoh, ask a daemon, evaluate a map (CONTRACT.md sections 2-4).

Exit status: 0 ok, 2 bad usage or bad input (one-line reason on stderr), 1 internal failure.
"""
from __future__ import annotations

import argparse
import json
import logging
import math
import signal
import sys
import threading
import time
from pathlib import Path

import zenoh

from ._errors import DamagedMapError, UsageError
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
    p.add_argument("--key", help="key prefix (default goslam/<map name without a .map suffix>)")
    p.add_argument("--listen", action="append", help=f"zenoh endpoint to listen on (default {DEFAULT_ENDPOINT}, "
                                                     f"unless --config sets listen endpoints)")
    p.add_argument("--connect", action="append", help="zenoh endpoint to connect to (a router or another peer)")
    p.add_argument("--config", type=Path, help="zenoh JSON5 config file (TLS, access control; docs/ZENOH_SECURITY.md)")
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
    p.add_argument("--no-verify", action="store_true", help="serve without checking the map's hashes first")
    p.add_argument("--sign-key", type=Path, metavar="FILE",
                   help="Ed25519 key that signs every reply, created (mode 0600) when missing, so clients can pin "
                        "it across restarts (default: a new key each run)")
    p.add_argument("--json", action="store_true",
                   help="print the daemon's status (verified, serving, stopped) as one JSON object per line")
    p.add_argument("--info-paths", action="store_true",
                   help="also publish the map's absolute path and its source log's path on KEY/info")

    p = sub.add_parser("ask", help="ask the daemon(s) for an object")
    p.add_argument("text")
    p.add_argument("--key", default="goslam/*", help="a daemon's key, or a wildcard for a fleet (default goslam/*)")
    p.add_argument("--connect", action="append", help=f"zenoh endpoint (default {DEFAULT_ENDPOINT} unless --config "
                                                      f"sets connect endpoints)")
    p.add_argument("--config", type=Path, help="zenoh JSON5 config file (TLS, access control; docs/ZENOH_SECURITY.md)")
    p.add_argument("--start", type=_parse_xyz, help="X,Y,Z start of the path, metres (default: first camera position)")
    p.add_argument("--no-plan", action="store_true")
    p.add_argument("--max-results", type=int, default=5)
    p.add_argument("--timeout", type=float, default=10.0, help="seconds")
    p.add_argument("--expect-map", metavar="MAP_ID", help="trust only replies naming this map id (serve prints it)")
    p.add_argument("--expect-zid", metavar="ZID", help="trust only replies sent by this daemon zenoh id")
    p.add_argument("--expect-key", metavar="PUBLIC_KEY",
                   help="trust only replies signed by this daemon's Ed25519 public key (hex; serve prints it)")
    p.add_argument("--json", action="store_true", help="print exactly the reply object (one per daemon and line)")
    p.add_argument("--png", type=Path, help="also draw the answer and path over the map (needs the map locally)")
    p.add_argument("--map", type=Path, help="the map directory for --png (default: the daemon's info, when it "
                                            "publishes paths); with --mcap, the map is recorded too")
    p.add_argument("--mcap", type=Path, metavar="OUT.mcap", help="record the answers' boxes and paths for Foxglove")

    p = sub.add_parser("eval", help="precision / recall / IoU of the Go-SLAM query and two baselines")
    p.add_argument("map_dir", type=Path)
    p.add_argument("--log", required=True, type=Path, help="the log with /groundtruth/objects")
    p.add_argument("--queries", type=Path, help='JSON [{"text": ..., "targets": [gt ids]}]')
    p.add_argument("--json", action="store_true")
    p.add_argument("--out", type=Path, help="also write the JSON results here")
    return parser


def default_key(map_dir: Path) -> str:
    """goslam/<map name>, without a `.map` directory suffix (goslam/office for office.map; before 0.3 the key
    kept the suffix: pass --key goslam/office.map to keep serving the old key)."""
    name = map_dir.resolve().name
    return f"goslam/{name.removesuffix('.map') or name}"


def _check_serve_args(args: argparse.Namespace) -> tuple[str, object, object, object]:
    """Every argument of `serve` checked before anything loads: (key, zenoh config, session plan, signer)."""
    from ._request import MAX_MESSAGE_BYTES
    from ._signing import ReplySigner
    from ._zconfig import check_key, check_listen_free, make_session

    if args.workers < 1:
        raise UsageError("--workers", f"must be at least 1, got {args.workers}")
    if args.robot_radius is not None and (not math.isfinite(args.robot_radius) or args.robot_radius < 0):
        raise UsageError("--robot-radius", f"must be a finite number of metres >= 0, got {args.robot_radius}")
    if args.key is not None:
        key = check_key(args.key, allow_wildcards=False)
    else:
        key = check_key(default_key(args.map_dir), flag="--key (default from the map name)", allow_wildcards=False)
    # Without --listen: the config file's listen endpoints, else loopback only (a file that does not say where to
    # listen does not open the daemon to every interface).
    zconf, plan = make_session(listen=args.listen, connect=args.connect, config_file=args.config,
                               default_listen=[DEFAULT_ENDPOINT], rx_max_message_bytes=MAX_MESSAGE_BYTES)
    check_listen_free(plan.listen, flag="--listen")
    signer = ReplySigner.from_file(args.sign_key) if args.sign_key is not None else ReplySigner.generate()
    return key, zconf, plan, signer


def _verify_map(map_dir: Path) -> tuple[int, float]:
    """Check every hash of the map; DamagedMapError unless intact. Returns (files checked, seconds)."""
    from mapstore import verify

    t0 = time.perf_counter()
    rep = verify(map_dir)
    took_s = time.perf_counter() - t0
    if not rep.ok:
        raise DamagedMapError(str(map_dir), [str(p) for p in rep.problems])
    return rep.files_checked, took_s


def _status(args: argparse.Namespace, event: str, text: str, **fields) -> None:
    """One status line of `serve`: the text, or with --json the event and its fields as one JSON object."""
    print(json.dumps({"event": event, **fields}) if args.json else f"queryd: {text}", flush=True)


def run_serve(args: argparse.Namespace) -> int:
    key, zconf, plan, signer = _check_serve_args(args)
    from mapstore import open_map

    from schemas.config import merge_table

    from ._config import load_engine_config
    from ._engine import QueryEngine
    from ._server import QueryServer

    map_dir: Path = args.map_dir
    open_map(map_dir).close()  # fail fast (exit 2) on a missing map or a broken manifest, before hashing
    if args.no_verify:
        _status(args, "not_verified", f"not verifying {map_dir} (--no-verify)", map=str(map_dir))
    else:
        files, took_s = _verify_map(map_dir)
        _status(args, "verified", f"verified {map_dir} ({files} files) in {took_s:.2f} s", map=str(map_dir),
                files=files, seconds=round(took_s, 3))
    handler = logging.StreamHandler()
    handler.setFormatter(logging.Formatter("%(asctime)s queryd %(levelname)s %(message)s"))
    qlog = logging.getLogger("queryd")   # only ours: faiss and friends log noise at INFO
    qlog.addHandler(handler)
    qlog.setLevel(logging.INFO)
    flags = {k: v for k, v in (("robot", args.robot), ("robot_radius_m", args.robot_radius)) if v is not None}
    config = merge_table(load_engine_config(args.query_config), flags, source="command line")
    engine = QueryEngine.from_map_dir(map_dir, segmenter=args.segmenter, config=config, plan=not args.no_plan)
    # Descriptions are matched against the classes' WordNet glosses: embedded now, not during the first one.
    t0 = time.perf_counter()
    glosses = engine.matcher.prepare_glosses()
    _status(args, "glosses", f"embedded {glosses} class glosses in {time.perf_counter() - t0:.1f} s", glosses=glosses)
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
            _status(args, "foxglove", f"Foxglove view of {map_dir} and its answers on {view.url}", url=view.url)
        server = QueryServer(engine, key=key, config=zconf, workers=args.workers, info_paths=args.info_paths,
                             signer=signer)
        try:
            server.start()
        except zenoh.ZError as exc:   # e.g. a port taken between our check and zenoh's bind
            raise UsageError("--listen", f"zenoh cannot start: {_zenoh_reason(exc)}") from None
        try:
            _status(args, "serving", f"serving {map_dir} (map id {server.map_id}) on {key}/query as zid {server.zid}, "
                    f"replies signed by ed25519 key {signer.public_key}; {plan.describe()}", map=str(map_dir),
                    map_id=server.map_id, key=key, zid=str(server.zid), public_key=signer.public_key,
                    listen=list(plan.listen), connect=list(plan.connect), multicast=plan.multicast)
            stop.wait()
            _status(args, "stopping", "shutting down, answering queries in flight")
        finally:
            server.stop()
    finally:
        engine.close()
        if view is not None:
            view.stop()
            view.map.close()
    return 0


def _zenoh_reason(exc: Exception) -> str:
    from ._zconfig import _first_line

    return _first_line(exc)

def _format_human(key: str, reply: dict, *, signed_by: str | None = None) -> str:
    signed = f"signed by key {signed_by[:16]}..." if signed_by else "unsigned"
    lines = [f"[{key}] '{reply['query']}' -> class {reply['matched_class']!r} (score {reply['class_score']})",
             f"  from daemon zid {reply.get('daemon_zid')}, map id {reply.get('map_id')}, {signed}"]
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


def _check_ask_args(args: argparse.Namespace):
    """Every argument of `ask` checked before any session opens: (request, zenoh config, pin)."""
    from ._client import Pin
    from ._errors import BadRequestError
    from ._request import QueryRequest, parse_request
    from ._zconfig import check_key, make_session

    if not math.isfinite(args.timeout) or args.timeout <= 0:
        raise UsageError("--timeout", f"must be a positive number of seconds, got {args.timeout:g}")
    check_key(args.key, allow_wildcards=True)
    request = QueryRequest(text=args.text, start=args.start, plan=not args.no_plan, max_results=args.max_results)
    try:   # the daemon's own validation, here, so a bad request is refused without a round trip
        request = parse_request(json.dumps(request.to_json()).encode())
    except BadRequestError as exc:
        flag = {"'text'": "TEXT", "'start'": "--start", "'max_results'": "--max-results"}
        raise UsageError(next((f for k, f in flag.items() if k in exc.detail), "TEXT"), exc.detail) from None
    except (ValueError, OverflowError) as exc:
        raise UsageError("--start", str(exc)) from None
    zconf, _plan = make_session(connect=args.connect, config_file=args.config, default_connect=[DEFAULT_ENDPOINT])
    for flag, value in (("--expect-map", args.expect_map), ("--expect-zid", args.expect_zid),
                        ("--expect-key", args.expect_key)):
        if value is not None and (not value or any(c not in "0123456789abcdef" for c in value)):
            raise UsageError(flag, f"{value!r} is not a lowercase hex id (serve prints its map id, zid and key)")
    if args.expect_key is not None and len(args.expect_key) != 64:
        raise UsageError("--expect-key", f"an Ed25519 public key is 64 hex digits, got {len(args.expect_key)}")
    return request, zconf, Pin(map_id=args.expect_map, zid=args.expect_zid, public_key=args.expect_key)


def run_ask(args: argparse.Namespace) -> int:
    from ._client import Client

    request, zconf, pin = _check_ask_args(args)
    with Client(config=zconf) as client:
        result = client.ask_all(request, key=args.key, timeout_s=args.timeout, pin=pin)
        for r in result.rejected:
            print(f"queryd ask: rejected a reply on {r.key} from zid {r.zid}: {r.reason}", file=sys.stderr)
        for a in result.answers:
            print(json.dumps(a.reply) if args.json else _format_human(a.key, a.reply, signed_by=a.signed_by))
        answers = result.answers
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
                info = client.info(answers[0].key.removesuffix("/query"), pin=pin)
                published = next(iter(info.values())).get("map_dir") if info else None
                map_dir = Path(published) if published else None
            if map_dir is None or not Path(map_dir).exists():
                raise UsageError("--png", "needs the map directory: pass --map MAP_DIR (the daemon publishes its "
                                          "path only when served with --info-paths)")
            draw_answer(Path(map_dir), answers[0].reply, args.png)
            if not args.json:
                print(f"wrote {args.png}")
    return 0


def run_eval(args: argparse.Namespace) -> int:
    from mapstore import write_bytes_atomic

    from ._eval import EvalInputError, evaluate, format_go_slam_queries, format_table

    if not args.log.exists():
        raise EvalInputError(str(args.log), "no such file")
    scene = args.map_dir.resolve().name
    result = evaluate(args.map_dir, args.log, queries_file=args.queries)
    if args.out:
        write_bytes_atomic(args.out, json.dumps(result, indent=1).encode("utf-8"))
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
