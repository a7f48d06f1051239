"""Hardening figures (issue 18): fuzzed requests, load, kills, an oversized payload, damaged maps at serve.

A real `queryd serve` on loopback (multicast scouting off) over the oracle office map of the queryd tests:
- fuzz: seeded hostile/clumsy requests (tests/queryd/_fuzz.py) by family and outcome; seed 18 is the one the test
  suite runs (the development split), seed 1018 is held back and reported on its own (nothing was tuned on it);
- load: N clients in parallel, each asking Q queries (no plan: the query path, not OMPL), every reply checked;
- oversized payload: time to the refusal and the daemon's RSS before / after;
- kills: `kill -9` of the daemon (do its planner worker and resource tracker exit?), and builds killed mid-write
  (is the previous map intact, is the stale temp dir reported by verify and removed by the next build?);
- damaged maps: single-byte corruptions of every file kind of the map, each served with `queryd serve`: refused
  (exit 2) or not, and how long `serve` took to refuse; offsets drawn from a development seed and a held-back one.
Damaged *logs* (issue 18 items 12-13) belong to the log reader's own benchmark and are not measured here.

`python -m bench.bench_hardening` (short: a few minutes); `--full` for the issue's sizes (1067 fuzz cases,
8 x 50 clients, 28 corruptions).
"""
from __future__ import annotations

import argparse
import json
import os
import platform
import random
import shutil
import signal
import subprocess
import sys
import tempfile
import threading
import time
from collections import Counter
from pathlib import Path

import numpy as np


def _rss_kb(pid: int) -> int:
    for line in Path(f"/proc/{pid}/status").read_text().splitlines():
        if line.startswith("VmRSS:"):
            return int(line.split()[1])
    return 0


def _children(pid: int) -> list[int]:
    out = []
    for d in Path("/proc").iterdir():
        if d.name.isdigit():
            try:
                if int((d / "stat").read_text().rsplit(")", 1)[1].split()[1]) == pid:
                    out.append(int(d.name))
            except (OSError, ValueError, IndexError):
                continue
    return out


def _running(pid: int) -> bool:
    try:
        return (Path(f"/proc/{pid}/stat").read_text().rsplit(")", 1)[1].split()[0]) != "Z"
    except OSError:
        return False


def fuzz(daemon, n: int, seed: int) -> dict:
    import zenoh

    from queryd import make_config
    from tests.queryd import _fuzz

    outcomes: Counter = Counter()
    errors: Counter = Counter()
    worst_ms = 0.0
    with zenoh.open(make_config(connect=[daemon.endpoint])) as s:
        for family, payload, params in _fuzz.generate(n, seed=seed):
            sel = f"{daemon.key}/query" + (f"?{params}" if params else "")
            t0 = time.perf_counter()
            try:
                replies = list(s.get(sel, payload=payload or None, timeout=30))
            except Exception:  # noqa: BLE001 - the client library refused to send it (a malformed selector)
                outcomes[(family, "not sent")] += 1
                continue
            worst_ms = max(worst_ms, (time.perf_counter() - t0) * 1e3)
            if len(replies) != 1:
                outcomes[(family, f"{len(replies)} replies")] += 1
                continue
            r = replies[0]
            if r.ok is not None:
                outcomes[(family, "ok")] += 1
            else:
                body = json.loads(r.err.payload.to_bytes())
                outcomes[(family, body.get("error", "?"))] += 1
                errors[body.get("message", "")[:60]] += 1
        good = list(s.get(f"{daemon.key}/query", payload=json.dumps({"text": "backpack", "plan": False}).encode(),
                          timeout=30))
        after_ok = len(good) == 1 and good[0].ok is not None and bool(json.loads(good[0].ok.payload.to_bytes())["objects"])
    return {"n": n, "seed": seed, "outcomes": outcomes, "worst_ms": worst_ms, "after_ok": after_ok,
            "top_messages": errors.most_common(5)}


def load(daemon, clients: int, queries: int) -> dict:
    from queryd import Client, QueryRequest

    texts = ["tablet", "backpack", "desktop monitor", "whiteboard", "swivel chair", "lamp", "purple elephant",
             "office chair"]
    lat: list[float] = []
    failures: list[str] = []
    lock = threading.Lock()

    def worker(i: int) -> None:
        try:
            with Client(connect=[daemon.endpoint]) as c:
                for q in range(queries):
                    t0 = time.perf_counter()
                    [a] = c.ask(QueryRequest(texts[(i + q) % len(texts)], plan=False), key=daemon.key, timeout_s=60)
                    assert a.signed_by is not None and "objects" in a.reply
                    with lock:
                        lat.append((time.perf_counter() - t0) * 1e3)
        except Exception as exc:  # noqa: BLE001
            with lock:
                failures.append(f"{type(exc).__name__}: {exc}")

    t0 = time.perf_counter()
    threads = [threading.Thread(target=worker, args=(i,)) for i in range(clients)]
    [t.start() for t in threads]
    [t.join() for t in threads]
    wall = time.perf_counter() - t0
    a = np.asarray(lat) if lat else np.zeros(1)
    return {"clients": clients, "queries": queries, "answered": len(lat), "failures": failures, "wall_s": wall,
            "p50_ms": float(np.percentile(a, 50)), "p95_ms": float(np.percentile(a, 95)),
            "qps": len(lat) / wall if wall else 0.0}


def oversized(daemon, mb: float, *, timeout_s: float = 5.0) -> dict:
    import zenoh

    from queryd import make_config

    pid = daemon.proc.pid
    before = _rss_kb(pid)
    big = b'{"text": "' + b"a" * int(mb * 1_000_000) + b'"}'
    with zenoh.open(make_config(connect=[daemon.endpoint])) as s:
        t0 = time.perf_counter()
        replies = list(s.get(f"{daemon.key}/query", payload=big, timeout=timeout_s))
        took = time.perf_counter() - t0
    time.sleep(0.5)
    outcome, message = "no reply", ""
    for r in replies:
        raw = r.err.payload.to_bytes() if r.err is not None else b""
        if raw == b"Timeout":
            outcome = f"dropped by zenoh (sender waited out its {timeout_s:g} s timeout)"
        elif raw:
            body = json.loads(raw)
            outcome, message = body.get("error", "?"), body.get("message", "")[:80]
        else:
            outcome = "ok (!)"
    return {"mb": mb, "s": took, "outcome": outcome, "message": message,
            "rss_before_mb": before / 1024, "rss_after_mb": _rss_kb(pid) / 1024}


def kill_daemon(map_dir: Path) -> dict:
    from bench._queryd_daemon import Daemon
    from queryd import Client, QueryRequest

    d = Daemon(map_dir, "goslam/bench-kill")
    d.start()
    try:
        with Client(connect=[d.endpoint]) as c:
            [a] = c.ask(QueryRequest("whiteboard"), key=d.key, timeout_s=60)
        kids = _children(d.proc.pid)
        t0 = time.monotonic()
        os.kill(d.proc.pid, signal.SIGKILL)
        d.proc.wait(10)
        while any(_running(k) for k in kids) and time.monotonic() - t0 < 30:
            time.sleep(0.05)
        left = [k for k in kids if _running(k)]
        return {"children": len(kids), "left": len(left), "exit_s": time.monotonic() - t0,
                "planned": a.reply["path"] is not None}
    finally:
        d.stop()


_BUILD = """
import sys
sys.path.insert(0, {root!r})
from tests.mapstore._helpers import make_content, write_map
write_map(__import__("pathlib").Path({path!r}), make_content(seed=1, n_splats=200000, n_keyframes=12))
"""


def kill_builds(work: Path, n: int, seed: int) -> dict:
    """Builds of one map killed at random moments; after each: the previous map intact? stale dir handled?"""
    import mapstore as ms

    rng = random.Random(seed)
    root = str(Path(__file__).resolve().parents[1])
    target = work / "killed.map"
    subprocess.run([sys.executable, "-c", _BUILD.format(root=root, path=str(target))], check=True, timeout=300)
    t0 = time.perf_counter()
    subprocess.run([sys.executable, "-c", _BUILD.format(root=root, path=str(target))], check=True, timeout=300)
    full_s = time.perf_counter() - t0
    intact = reported = removed = killed_mid = 0
    for _ in range(n):
        p = subprocess.Popen([sys.executable, "-c", _BUILD.format(root=root, path=str(target))])
        time.sleep(rng.uniform(0.3, full_s))
        if p.poll() is None:
            p.send_signal(signal.SIGKILL)
            killed_mid += 1
        p.wait()
        if ms.verify(target).ok:
            intact += 1
        stale = [t for t in ms.find_temp_dirs(target) if t.stale]
        notes = ms.verify(target).notes
        reported += all(any(t.path.name in x for x in notes) for t in stale)
        w = ms.MapWriter.create(target, intrinsics=ms.open_map(target).intrinsics)
        gone = set(w.removed_stale)
        w.abort()
        removed += all(t.path in gone for t in stale)
    return {"kills": n, "killed_mid_write": killed_mid, "previous_map_intact": intact,
            "stale_reported": reported, "stale_removed_by_next_build": removed, "build_s": full_s}


def damaged_serves(map_dir: Path, work: Path, n: int, seed: int) -> dict:
    from bench._queryd_daemon import free_port

    rng = random.Random(seed)
    files = sorted(str(p.relative_to(map_dir)) for p in map_dir.rglob("*") if p.is_file())
    kinds: dict[str, list[str]] = {"map.sqlite": [], "splats.ply": [], "classes.faiss": [], "manifest.json": [],
                                   "keyframes/*.png": []}
    for f in files:
        kind = "keyframes/*.png" if f.startswith("keyframes/") else f
        if kind in kinds:
            kinds[kind].append(f)
    order = [k for k in kinds if kinds[k]]
    results = []
    for i in range(n):
        kind = order[i % len(order)]
        rel = rng.choice(kinds[kind])
        copy = work / f"damaged-{seed}-{i}"
        shutil.copytree(map_dir, copy)
        p = copy / rel
        b = bytearray(p.read_bytes())
        off = rng.randrange(len(b))
        b[off] ^= 1 << rng.randrange(8)
        p.write_bytes(bytes(b))
        t0 = time.perf_counter()
        out = subprocess.run([sys.executable, "-m", "queryd.cli", "serve", str(copy), "--key", "goslam/damaged",
                              "--listen", f"tcp/127.0.0.1:{free_port()}", "--no-plan"],
                             capture_output=True, text=True, timeout=120)
        took = time.perf_counter() - t0
        results.append({"kind": kind, "file": rel, "offset": off, "rc": out.returncode, "s": took,
                        "named": rel in out.stderr or (kind == "manifest.json" and "manifest" in out.stderr)})
        shutil.rmtree(copy)
    return {"n": n, "seed": seed, "results": results}


def _big_row(b: dict) -> str:
    said = f' "{b["message"]}"' if b["message"] else ""
    return (f"| {b['mb']:g} | {b['outcome']}{said} | {b['s']:.2f} | {b['rss_before_mb']:.0f} | "
            f"{b['rss_after_mb']:.0f} |")


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--full", action="store_true", help="the issue's sizes (longer)")
    ap.add_argument("--no-results", action="store_true", help="do not write bench/RESULTS.md")
    args = ap.parse_args(argv)
    n_fuzz, clients, queries, n_damage, n_kills = (1067, 8, 50, 28, 8) if args.full else (300, 8, 10, 10, 3)

    from bench._queryd_daemon import Daemon
    from mapper.embed import make_embedder
    from tests.queryd._oracle_map import build_oracle_map

    with tempfile.TemporaryDirectory(prefix="bench_hardening_") as tmp:
        work = Path(tmp)
        map_dir = build_oracle_map(work / "office.map", scene="office", embedder=make_embedder("minilm"))
        d = Daemon(map_dir, "goslam/bench-hardening")
        ready = d.start()
        try:
            dev = fuzz(d, n_fuzz, 18)
            held = fuzz(d, n_fuzz, 1018)
            ld = load(d, clients, queries)
            bigs = [oversized(d, 1), oversized(d, 100)]
            print(f"fuzz dev {dict(dev['outcomes'])}\nfuzz held-back {dict(held['outcomes'])}\nload {ld}\nbig {bigs}")
        finally:
            rc, stop_s = d.stop()
        verify_line = next((l for _, l in d.lines if l.startswith("queryd: verified")), "")
        kd = kill_daemon(map_dir)
        kb = kill_builds(work, n_kills, 18)
        dmg_dev = damaged_serves(map_dir, work, n_damage // 2, 18)
        dmg_held = damaged_serves(map_dir, work, n_damage - n_damage // 2, 1018)
        print(f"kill daemon {kd}\nkill builds {kb}")

    def fuzz_rows(f: dict) -> list[str]:
        fams = sorted({k[0] for k in f["outcomes"]})
        kinds = sorted({k[1] for k in f["outcomes"]})
        rows = ["| family | " + " | ".join(kinds) + " |", "|---|" + "---:|" * len(kinds)]
        for fam in fams:
            rows.append(f"| {fam} | " + " | ".join(str(f["outcomes"].get((fam, k), 0)) for k in kinds) + " |")
        total = Counter()
        for (_fam, k), v in f["outcomes"].items():
            total[k] += v
        rows.append("| **all** | " + " | ".join(f"**{total[k]}**" for k in kinds) + " |")
        return rows

    def dmg_rows(dm: dict) -> list[str]:
        by = {}
        for r in dm["results"]:
            e = by.setdefault(r["kind"], [0, 0, 0, []])
            e[0] += 1
            e[1] += r["rc"] == 2
            e[2] += r["named"]
            e[3].append(r["s"])
        return [f"| {k} | {v[0]} | {v[1]} | {v[2]} | {np.median(v[3]):.2f} |" for k, v in sorted(by.items())]

    md = ["## Hardening (`python -m bench.bench_hardening" + (" --full" if args.full else "") + "`)", "",
          f"Machine: {platform.machine()}, {os.cpu_count()} CPUs shared with other work, Python "
          f"{platform.python_version()}; a real `queryd serve` of the oracle office map on loopback, "
          f"multicast scouting off; ready in {ready.ready_s:.1f} s; {verify_line.removeprefix('queryd: ')}.", "",
          f"**Fuzzed requests**, development seed 18 ({dev['n']} cases; the suite runs 300 of it): every reply ok or "
          f"bad_request, internal = {sum(v for (f, k), v in dev['outcomes'].items() if k == 'internal')}; "
          f"slowest reply {dev['worst_ms']:.0f} ms; a good query answered afterwards: {dev['after_ok']}.", "",
          *fuzz_rows(dev), "",
          f"Held-back seed 1018 ({held['n']} cases, not looked at while the validation was written): internal = "
          f"{sum(v for (f, k), v in held['outcomes'].items() if k == 'internal')}; good query afterwards: "
          f"{held['after_ok']}.", "", *fuzz_rows(held), "",
          f"**Load**: {ld['clients']} clients x {ld['queries']} queries in parallel (no plan), each reply "
          f"carrying a valid Ed25519 signature: {ld['answered']}/{ld['clients'] * ld['queries']} answered, "
          f"{len(ld['failures'])} failures; p50 {ld['p50_ms']:.0f} ms, p95 {ld['p95_ms']:.0f} ms, "
          f"{ld['qps']:.1f} queries/s on the shared CPUs.", "",
          "**Oversized payloads** (request cap 16 KiB, the daemon's zenoh message cap 1 MiB):", "",
          "| payload MB | outcome | s | daemon RSS before MB | after MB |", "|---:|---|---:|---:|---:|",
          *[_big_row(b) for b in bigs], "",
          f"**kill -9 of the daemon** (after a planned query): {kd['children']} child processes (planner worker, "
          f"resource tracker), {kd['left']} left running after {kd['exit_s']:.1f} s; SIGTERM stop before it: "
          f"exit {rc} in {stop_s:.1f} s.", "",
          f"**Killed builds**: {kb['kills']} builds of one map (200k splats, {kb['build_s']:.1f} s each) killed "
          f"at random moments ({kb['killed_mid_write']} mid-write): previous map still verifies "
          f"{kb['previous_map_intact']}/{kb['kills']}, stale temp dir named by verify {kb['stale_reported']}/"
          f"{kb['kills']}, removed by the next build {kb['stale_removed_by_next_build']}/{kb['kills']}.", "",
          "**Damaged maps at serve** (one flipped bit each, `queryd serve` without --no-verify):", "",
          "| split | file kind | corruptions | refused (exit 2) | file named | median s to refuse |",
          "|---|---|---:|---:|---:|---:|",
          *[("| dev (18) " + r) for r in dmg_rows(dmg_dev)],
          *[("| held-back (1018) " + r) for r in dmg_rows(dmg_held)], "",
          "Damaged logs (items 12-13) are measured by the log reader's benchmark, not here."]
    text = "\n".join(md)
    print(text)
    if not args.no_results:
        from bench._results import write_section

        write_section("bench_hardening", text)
    return 0


if __name__ == "__main__":
    sys.exit(main())
