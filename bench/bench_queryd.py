"""queryd benchmark: a real `queryd serve` subprocess, queried over zenoh on loopback (127.0.0.1, scouting off).

    python -m bench.bench_queryd [--quick] [--maps DIR ... [--logs LOG ...] [--scene NAME ...]] [--no-results] [--json]

Measures, per daemon map:
  - readiness: process start -> the liveliness token KEY/alive visible to a peer (target <= 15 s);
  - latency p50 / p95 of one sequential client over the scene's default query set (queryd/queries/<scene>.json)
    repeated, without planning (target p50 <= 50 ms) and with planning (target p50 <= 500 ms); the first pass over
    the set (texts the daemon has not seen) is reported apart as "cold";
  - throughput: answers/s from 4 concurrent clients, each its own zenoh session (threads), no planning (>= 20 q/s);
and, in this process, the `queryd eval` table (Go-SLAM vs baselines 1 and 2: precision / recall / IoU) for the office,
living and bedroom scenes, plus a split of QueryEngine.localize into embed / faiss / prune / keyframe reads / segmenter
/ vote, the query embedding with the BLAS pool's default thread count vs one thread, and how close each paraphrase
query's embedding is to its target label against the annotations match threshold.

Maps: by default oracle maps from the simulator's ground truth (tests/queryd/_oracle_map.py, 160x120; 60 frames with
--quick, 90 without), cached under --cache; the evaluation log is `mapper.sim.simulate_log` with the same frames, size
and seed 0. With --maps, real maps from `mapper build` (logs next to them, or --logs).
Writes the `bench_queryd` section of bench/RESULTS.md (bench/_results.py) unless --no-results.
"""
from __future__ import annotations

import argparse
import json
import os
import platform
import sys
import time
from dataclasses import asdict
from pathlib import Path

import numpy as np

from ._results import load_average
from ._queryd_maps import (DEFAULT_CACHE, BenchInputError, BenchMap, build_oracle_map_cached,
                           cached_oracle_map, given_maps, query_texts)

TARGETS = {"ready_s": 15.0, "noplan_p50_ms": 50.0, "plan_p50_ms": 500.0, "qps": 20.0}
EVAL_SCENES = ("office", "living", "bedroom")

_SPLIT_CHILD = r"""
import json, sys, time
T = time.perf_counter(); out = {}
def lap(k):
    global T
    t = time.perf_counter(); out[k] = t - T; T = t
import zenoh, numpy; lap("import zenoh + numpy")
import mapstore; m = mapstore.open_map(sys.argv[1]); lap("import mapstore + open_map")
from mapper.embed import make_embedder; e = make_embedder(m.embedder or "minilm"); lap("make_embedder (MiniLM weights)")
from queryd import QueryEngine, QueryRequest; lap("import queryd")
# The model is loaded once per process, so from_map_dir (what `queryd serve` calls) now costs the rest.
eng = QueryEngine.from_map_dir(sys.argv[1], plan=True)
lap("QueryEngine.from_map_dir minus the model: segmenter, planner worker spawn + Planner.from_map + roadmap")
out["  = before KEY/alive (sum)"] = sum(out.values())
T = time.perf_counter()
text = sys.argv[2]
r = eng.answer(QueryRequest(text, plan=True))
lap("after ready: 1st answer with plan (faiss load, label embeddings, keyframe decode)")
r = eng.answer(QueryRequest(text, plan=True)); lap("after ready: 2nd answer, same text")
eng.close()
print(json.dumps(out))
"""


def _machine() -> dict:
    try:
        nproc = len(os.sched_getaffinity(0))
    except AttributeError:  # pragma: no cover - not Linux
        nproc = os.cpu_count()
    try:
        import importlib.metadata as md

        zenoh_v = md.version("eclipse-zenoh")
    except Exception:  # noqa: BLE001
        zenoh_v = "?"
    return {"arch": platform.machine(), "nproc": nproc, "python": platform.python_version(), "zenoh": zenoh_v,
            "load_start": load_average()}


def _log(msg: str) -> None:
    print(msg, flush=True)


def _progress() -> bool:
    return sys.stderr.isatty()


# -- phases ---------------------------------------------------------------------------------------------------------
def prepare_maps(args) -> tuple[list[BenchMap], list[BenchMap], dict[str, float]]:
    """(daemon maps, eval maps, build seconds per scene) for this run."""
    if args.maps:
        maps = given_maps(args.maps, args.logs, args.scene)
        return maps, [m for m in maps if m.log is not None], {}
    frames = args.frames or (60 if args.quick else 90)
    built: dict[str, float] = {}
    embedder = None
    out: dict[str, BenchMap] = {}
    for scene in EVAL_SCENES:
        bm = None if args.rebuild else cached_oracle_map(scene, frames=frames, width=160, height=120, cache=args.cache)
        if bm is None:
            if embedder is None:
                from mapper.embed import make_embedder

                embedder = make_embedder("minilm")
            _log(f"building oracle map + log for {scene} ({frames} frames, 160x120) into {args.cache} ...")
            bm, built[scene] = build_oracle_map_cached(scene, frames=frames, width=160, height=120, cache=args.cache,
                                                       embedder=embedder)
        out[scene] = bm
    daemon_scenes = [s for s in EVAL_SCENES if s in (args.daemon_scenes or (["office"] if args.quick else EVAL_SCENES))]
    return [out[s] for s in daemon_scenes], list(out.values()), built


BLAS_ONE = {"OPENBLAS_NUM_THREADS": "1", "OMP_NUM_THREADS": "1", "MKL_NUM_THREADS": "1"}


def bench_daemons(bm: BenchMap, args, variants: list[tuple[str, dict | None]]) -> list[dict]:
    """Serve `bm` once per variant (name, extra environment), all at the same time on their own ports and keys;
    readiness is timed one daemon at a time, latency runs interleave the daemons query by query, throughput
    alternates slices. -> one result dict per variant."""
    from ._queryd_daemon import Daemon, latency, merge_throughput, throughput

    texts = query_texts(bm)
    scene = bm.scene or bm.map_dir.name
    base = f"goslam/bench-{bm.scene or bm.map_dir.resolve().name}"
    daemons: list[Daemon] = []
    results: list[dict] = []
    try:
        for i, (variant, env) in enumerate(variants):
            key = base if i == 0 else f"{base}-v{i}"
            res: dict = {"scene": scene, "variant": variant, "key": key, "map": str(bm.map_dir), "source": bm.source,
                         "queries": len(texts), "load_at_start": load_average()}
            _log(f"[{scene}] starting daemon ({variant}) ...")
            d = Daemon(bm.map_dir, key, env=env)
            daemons.append(d)
            results.append(res)
            r = d.start(timeout_s=args.ready_timeout)
            res["readiness"] = asdict(r)
            _log(f"[{scene}] ({variant}) ready in {r.ready_s:.2f} s ('serving' printed at "
                 f"{r.serving_line_s or float('nan'):.2f} s)")
        targets = [(d.endpoint, d.key) for d in daemons]
        rep_np, rep_p = (5, 2) if args.quick else (10, 4)
        if args.repeats:
            rep_np = rep_p = args.repeats
        runs = {"cold": latency(targets, texts, plan=False, repeats=1, progress=_progress()),
                "no_plan": latency(targets, texts, plan=False, repeats=rep_np, progress=_progress()),
                "plan": latency(targets, texts, plan=True, repeats=rep_p, progress=_progress())}
        for name, per_daemon in runs.items():
            for res, run in zip(results, per_daemon):
                res[name] = {"n": len(run.wall_ms), "p50_ms": run.pct(50), "p95_ms": run.pct(95),
                             "mean_ms": float(np.mean(run.wall_ms)) if run.wall_ms else float("nan"),
                             "stages_ms": run.stage_median(), "found": run.found, "paths": run.paths,
                             "first_ms": run.wall_ms[0] if run.wall_ms else float("nan"),
                             "errors": run.errors[:5], "no_path": run.no_path}
                _log(f"[{scene}] ({res['variant']}) latency {name:8}: p50 {run.pct(50):7.1f} ms  p95 "
                     f"{run.pct(95):7.1f} ms  first {res[name]['first_ms']:7.1f} ms (n={len(run.wall_ms)}, with "
                     f"objects {run.found}, with path {run.paths}, errors {len(run.errors)}) stages p50 "
                     + " ".join(f"{k}={v:.1f}" for k, v in run.stage_median().items())
                     + (f"; no path: {run.no_path}" if run.no_path else ""))
        if not args.no_throughput:
            total = args.duration or (10.0 if args.quick else 20.0)
            slices = 1 if len(daemons) == 1 else 2
            parts: list[list] = [[] for _ in daemons]
            for sl in range(slices):
                order = range(len(daemons)) if sl % 2 == 0 else reversed(range(len(daemons)))
                for j in order:
                    parts[j].append(throughput(daemons[j].endpoint, daemons[j].key, texts, clients=args.clients,
                                               duration_s=total / slices))
            for res, part in zip(results, parts):
                tp = merge_throughput(part)
                res["throughput"] = {"clients": tp.clients, "duration_s": tp.duration_s, "completed": tp.completed,
                                     "errors": tp.errors, "qps": tp.qps,
                                     "p50_ms": float(np.percentile(tp.wall_ms, 50)) if tp.wall_ms else float("nan"),
                                     "p95_ms": float(np.percentile(tp.wall_ms, 95)) if tp.wall_ms else float("nan"),
                                     "one_client_qps": 1e3 / res["no_plan"]["mean_ms"]}
                _log(f"[{scene}] ({res['variant']}) throughput {tp.clients} clients: {tp.qps:.1f} q/s "
                     f"({tp.completed} answers in {tp.duration_s:.1f} s, {tp.errors} errors; per-query p50 "
                     f"{res['throughput']['p50_ms']:.1f} ms); 1 sequential client: "
                     f"{res['throughput']['one_client_qps']:.1f} q/s")
            # With planning too (not a target): the engine plans in one worker process, so this shows the queueing.
            tp = throughput(daemons[0].endpoint, daemons[0].key, texts, clients=args.clients, plan=True,
                            duration_s=total / 2)
            results[0]["throughput_plan"] = {
                "clients": tp.clients, "duration_s": tp.duration_s, "completed": tp.completed, "errors": tp.errors,
                "qps": tp.qps, "p50_ms": float(np.percentile(tp.wall_ms, 50)) if tp.wall_ms else float("nan"),
                "one_client_qps": 1e3 / results[0]["plan"]["mean_ms"]}
            _log(f"[{scene}] ({results[0]['variant']}) throughput {tp.clients} clients WITH planning: {tp.qps:.1f} q/s "
                 f"(per-query p50 {results[0]['throughput_plan']['p50_ms']:.1f} ms; 1 sequential client "
                 f"{results[0]['throughput_plan']['one_client_qps']:.1f} q/s)")
    finally:
        for d, res in zip(daemons, results):
            rc, secs = d.stop()
            res["shutdown"] = {"exit_status": rc, "seconds": secs}
            if rc not in (0, None):
                _log(f"[{scene}] ({res['variant']}) daemon exited with status {rc}; its output:\n{d.output[-3000:]}")
    return results


def _bench_all_daemons(daemon_maps: list[BenchMap], args, results: dict) -> None:
    from mapstore import open_map

    for i, bm in enumerate(daemon_maps):
        variants: list[tuple[str, dict | None]] = [("as shipped", None)]
        if i == 0 and not args.no_blas_ab:
            # Side by side on the first map: the same daemon with its BLAS pools at one thread (the environment is
            # read when numpy loads OpenBLAS), to show whether BLAS threads help or hurt on this machine.
            variants.append(("OPENBLAS_NUM_THREADS=1", BLAS_ONE))
        for res in bench_daemons(bm, args, variants):
            res["splats"] = int(open_map(bm.map_dir).manifest["counts"]["splats"])
            results["daemons"].append(res)


def readiness_split(bm: BenchMap) -> dict[str, float]:
    """The daemon's start-up steps, timed in a fresh process (nothing imported yet, like `queryd serve`)."""
    import subprocess

    out = subprocess.run([sys.executable, "-c", _SPLIT_CHILD, str(bm.map_dir), query_texts(bm)[0]],
                         capture_output=True, text=True,
                         timeout=300, env={**os.environ, "PYTHONPATH": str(Path(__file__).resolve().parents[1])})
    if out.returncode != 0:
        _log(f"readiness split failed:\n{out.stderr[-2000:]}")
        return {}
    return json.loads(out.stdout.strip().splitlines()[-1])


def _sim_ok(row: dict, threshold: float) -> bool:
    """Whether the annotations matcher picks the target: exact label, or the closest label and >= the threshold."""
    return row["exact"] or (row["cos_target"] >= threshold and not row["cos_other"] >= row["cos_target"])


def label_similarity(engine, bm: BenchMap) -> dict | None:
    """For each query of the scene's set: cosine (the engine's embedder, normalised texts) to its target label(s)
    and to the closest other label present in the map, against the annotations match threshold the engine uses."""
    from mapper.segment import normalize_label
    from queryd import EngineConfig
    from queryd._eval import default_query_file

    qf = default_query_file(bm.scene) if bm.scene else None
    if qf is None:
        return None
    queries = [q for q in json.loads(qf.read_text()) if q.get("target_labels")]
    labels = sorted({o.label for o in engine.map.objects})
    if not queries or not labels:
        return None
    norm = lambda t: normalize_label(t) or t  # noqa: E731
    lab_vec = engine.embedder.embed([norm(l) for l in labels])
    rows = []
    for q in queries:
        sims = lab_vec @ engine.embedder.embed([norm(q["text"])])[0]
        tgt = [i for i, l in enumerate(labels) if l in q["target_labels"]]
        other = [i for i in range(len(labels)) if i not in tgt]
        if not tgt:
            continue
        t = max(tgt, key=lambda i: sims[i])
        o = max(other, key=lambda i: sims[i]) if other else None
        rows.append({"text": q["text"], "target": labels[t], "cos_target": float(sims[t]),
                     "exact": norm(q["text"]) == norm(labels[t]),
                     "other": labels[o] if o is not None else None,
                     "cos_other": float(sims[o]) if o is not None else float("nan")})
    threshold = getattr(EngineConfig(), "annotations_match_threshold", 0.55)
    return {"threshold": float(threshold), "rows": rows}


def bench_eval_and_profile(eval_maps: list[BenchMap], args) -> tuple[dict, dict]:
    from queryd import QueryEngine
    from queryd._eval import default_query_file, evaluate

    from ._queryd_profile import blas_limit, cprofile_top, embed_threads, split

    evals, profiles = {}, {}
    for bm in eval_maps:
        name = bm.scene or bm.map_dir.name
        t0 = time.perf_counter()
        engine = QueryEngine.from_map_dir(bm.map_dir, plan=False)
        qf = default_query_file(bm.scene) if bm.scene else None
        if not args.no_eval and bm.log is not None:
            with blas_limit(1):  # scores do not depend on it; it only makes the eval faster on a busy machine
                evals[name] = evaluate(bm.map_dir, bm.log, queries_file=qf, engine=engine)
            evals[name]["seconds"] = time.perf_counter() - t0
            m = evals[name]["methods"]
            _log(f"[{name}] eval ({len(evals[name]['queries'])} queries, {evals[name]['seconds']:.1f} s): "
                 + "  ".join(f"{k} P={v['precision']:.2f} R={v['recall']:.2f} IoU={v['iou']:.2f}"
                             for k, v in m.items()))
            for q in m["go-slam"]["queries"]:
                if q["precision"] < 1 or q["recall"] < 1:
                    _log(f"    go-slam miss: {q['text']!r:20} targets={len(q['targets'])} returned={q['returned']} "
                         f"TP={q['true_positives']} P={q['precision']:.2f} R={q['recall']:.2f} IoU={q['iou']:.2f}")
        sim = label_similarity(engine, bm) if name in evals else None
        if sim is not None:
            evals[name]["label_similarity"] = sim
            for r in sim["rows"]:
                flag = "" if _sim_ok(r, sim["threshold"]) else "   <-- below the threshold or not the closest label"
                _log(f"    {r['text']!r:20} -> {r['target']!r:18} cos {r['cos_target']:.2f}; closest other "
                     f"{r['other']!r:18} cos {r['cos_other']:.2f}{flag}")
        if args.no_profile or (args.quick and name != "office"):
            engine.close()
            continue
        texts = query_texts(bm)
        # A fresh engine: its embedding and keyframe caches are empty, like a daemon seeing its first texts.
        engine.close()
        engine = QueryEngine.from_map_dir(bm.map_dir, plan=False)
        cold = split(engine, texts, repeats=1, warm=False)
        warm = split(engine, texts, repeats=1 if args.quick else 3, warm=False)
        warm1 = split(engine, texts, repeats=1 if args.quick else 3, warm=False, blas=1)
        profiles[name] = {"cold": asdict(cold), "warm": asdict(warm), "warm_blas1": asdict(warm1)}
        if name == (eval_maps[0].scene or eval_maps[0].map_dir.name):
            profiles[name]["embed_threads"] = embed_threads(getattr(engine.embedder, "inner", engine.embedder),
                                                            [f"{t} {i}" for i, t in enumerate(texts)],
                                                            repeats=1 if args.quick else 3)
        _log(f"[{name}] localize in-process: cold {cold.total_ms:.1f} ms/query, warm {warm.total_ms:.1f} ms/query, "
             f"warm with BLAS at 1 thread {warm1.total_ms:.1f} ms/query")
        for b in cold.per_query_ms:
            _log(f"    {b:46} cold {cold.per_query_ms[b]:7.2f} ms ({cold.calls_per_query[b]:4.1f} calls)   warm "
                 f"{warm.per_query_ms[b]:7.2f} ms ({warm.calls_per_query[b]:4.1f})   warm BLAS 1 thread "
                 f"{warm1.per_query_ms[b]:7.2f} ms")
        for k, (p50, p95) in profiles[name].get("embed_threads", {}).items():
            _log(f"    embed one text, {k:28}: p50 {p50:7.1f} ms  p95 {p95:7.1f} ms")
        if args.verbose:
            _log(cprofile_top(engine, texts, repeats=1 if args.quick else 2))
        engine.close()
    return evals, profiles


# -- report ---------------------------------------------------------------------------------------------------------
def _ok(value: float, target: float, *, less: bool) -> str:
    if not np.isfinite(value):
        return "n/a"
    return "yes" if (value <= target if less else value >= target) else "**MISS**"


def markdown(results: dict) -> str:
    mach = results["machine"]
    mode = "--quick" if results["quick"] else "full"
    srcs = sorted({d["source"] for d in results["daemons"]} | set(results.get("eval_sources", [])))
    lines = [
        "## queryd (`python -m bench.bench_queryd"
        + "".join(f" {a}" for a in sys.argv[1:]) + "`)",
        "",
        f"Machine: {mach['arch']}, `nproc` {mach['nproc']}, Python {mach['python']}, eclipse-zenoh {mach['zenoh']}; "
        f"**shared and noisy** (up to 8 engineers on these cores; load average {mach['load_start']} at the "
        f"start, {mach['load_end']} at the end): figures are one run's wall clock, not best-of. Run: {mode}, "
        f"{results['date']}, {results['wall_s']:.0f} s in all.",
        "",
        f"Maps: {', '.join(srcs) or '-'}"
        + (f" (160x120, {results['frames']} frames, every 3rd a keyframe; not a SLAM map)." if results.get("frames")
           else "."),
        "Transport: `queryd serve` subprocess, zenoh peers over tcp/127.0.0.1, multicast scouting off "
        "(queryd.make_config); clients are queryd.Client sessions. Readiness: process start -> KEY/alive seen by a "
        "liveliness subscriber the daemon --connects to. Latency: one sequential client over the scene's default "
        "query set (queryd/queries/<scene>.json); 'cold' is the first pass (texts the daemon has not seen yet, "
        "keyframes not yet decoded), the no-plan and plan runs repeat the set and so hit the engine's text-embedding "
        "LRU and decoded-keyframe cache. Throughput: 4 client threads, each its own zenoh session, closed loop.",
        "",
        "| scene | daemon | splats | readiness s (<= 15) | cold p50 / p95 ms | no-plan p50 / p95 ms (p50 <= 50) | "
        "plan p50 / p95 ms (p50 <= 500; 1st plan query) | 4 clients q/s (>= 20) | 1 client q/s | shutdown s |",
        "|---|---|---:|---:|---:|---:|---:|---:|---:|---:|",
    ]
    for d in results["daemons"]:
        r, c, n, p = d["readiness"]["ready_s"], d["cold"], d["no_plan"], d["plan"]
        tp = d.get("throughput")
        lines.append(
            f"| {d['scene']} | {d['variant']} | {d.get('splats', '?'):,} | "
            f"{r:.1f} {_ok(r, TARGETS['ready_s'], less=True)} | "
            f"{c['p50_ms']:.0f} / {c['p95_ms']:.0f} | "
            f"{n['p50_ms']:.1f} / {n['p95_ms']:.1f} {_ok(n['p50_ms'], TARGETS['noplan_p50_ms'], less=True)} | "
            f"{p['p50_ms']:.0f} / {p['p95_ms']:.0f} {_ok(p['p50_ms'], TARGETS['plan_p50_ms'], less=True)} "
            f"({p['paths']}/{p['n']} with a path; 1st {p['first_ms']:.0f}) | "
            + (f"{tp['qps']:.1f} {_ok(tp['qps'], TARGETS['qps'], less=False)} (p50 {tp['p50_ms']:.0f} ms) | "
               f"{tp['one_client_qps']:.1f} | "
               if tp else "- | - | ")
            + f"{d['shutdown']['seconds']:.1f} |")
    tpp = [(d["scene"], d["throughput_plan"]) for d in results["daemons"] if d.get("throughput_plan")]
    if tpp:
        lines += ["", "With planning (no target; the engine plans in one worker process): " + "; ".join(
            f"{sc} {t['qps']:.1f} q/s from {t['clients']} clients (per-query p50 {t['p50_ms']:.0f} ms) vs "
            f"{t['one_client_qps']:.1f} q/s from 1 sequential client" for sc, t in tpp) + "."]
    lines += ["", "Daemon stage medians (the reply's `timing_ms`), ms:", "",
              "| scene | daemon | run | match | prune | segment | localize | plan | total | client wall |",
              "|---|---|---|---:|---:|---:|---:|---:|---:|---:|"]
    for d in results["daemons"]:
        for run in ("cold", "no_plan", "plan"):
            s = d[run]["stages_ms"]
            lines.append(f"| {d['scene']} | {d['variant']} | {run} | " + " | ".join(
                f"{s.get(k, float('nan')):.1f}" for k in ("match", "prune", "segment", "localize", "plan", "total"))
                + f" | {d[run]['p50_ms']:.1f} |")
    if results.get("readiness_split"):
        lines += ["", "Start-up split, timed in a fresh process: the steps `queryd serve` takes before it declares "
                      "KEY/alive, then its first two answers (same text, with planning), s:", "", "| step | s |",
                  "|---|---:|"]
        lines += [f"| {k} | {v:.2f} |" for k, v in results["readiness_split"].items()]
    if results["eval"]:
        from queryd._eval import format_table

        lines += ["", "`queryd eval` (CONTRACT.md section 4; each scene's default 10-query set; go-slam = the "
                      "daemon's QueryEngine.localize, baseline1 = COCO-80 closed set, baseline2 = label string match):",
                  "", format_table(results["eval"])]
    sims = {k: v["label_similarity"] for k, v in results["eval"].items() if v.get("label_similarity")}
    if sims:
        thr = next(iter(sims.values()))["threshold"]
        rows = [(scene, r) for scene, v in sims.items() for r in v["rows"]]
        sem = [(sc, r) for sc, r in rows if not r["exact"]]
        bad = [(sc, r) for sc, r in rows if not _sim_ok(r, thr)]
        line = (f"Query-to-label cosine (the engine's embedder, normalised texts): of the {len(rows)} queries "
                f"{len(rows) - len(sem)} name their label exactly; over the {len(sem)} paraphrases, against the "
                f"annotations match threshold {thr:.2f} (EngineConfig)")
        if sem:
            tmin = min(sem, key=lambda x: x[1]["cos_target"])
            omax = max(sem, key=lambda x: x[1]["cos_other"])
            line += (f": lowest target cosine {tmin[1]['cos_target']:.2f} ({tmin[0]}: '{tmin[1]['text']}' -> "
                     f"'{tmin[1]['target']}'), highest other-label cosine {omax[1]['cos_other']:.2f} ({omax[0]}: "
                     f"'{omax[1]['text']}' -> '{omax[1]['other']}')")
        line += f"; {len(bad)} paraphrase(s) below the threshold or closer to another label" + (":" if bad else ".")
        lines += ["", line]
        if bad:
            lines += ["", "| scene | query | target label | cos | closest other label | cos |",
                      "|---|---|---|---:|---|---:|"]
            lines += [f"| {sc} | {r['text']} | {r['target']} | {r['cos_target']:.2f} | {r['other']} | "
                      f"{r['cos_other']:.2f} |" for sc, r in bad]
    for scene, prof in results["profiles"].items():
        cold, warm, w1 = prof["cold"], prof["warm"], prof["warm_blas1"]
        lines += ["", f"Where localize() time goes ({scene}, in-process, mean ms per query; cold = a fresh engine's "
                      f"first pass over the set, warm = later passes; the last column caps the BLAS pool at one "
                      f"thread with threadpoolctl; calls per query in brackets):", "",
                  "| part | cold | warm | warm, BLAS 1 thread |", "|---|---:|---:|---:|"]
        for b in cold["per_query_ms"]:
            name = b.replace("  of which", "&nbsp;&nbsp;of which")
            lines.append(f"| {name} | {cold['per_query_ms'][b]:.2f} ({cold['calls_per_query'][b]:.1f}) | "
                         f"{warm['per_query_ms'][b]:.2f} ({warm['calls_per_query'][b]:.1f}) | "
                         f"{w1['per_query_ms'][b]:.2f} |")
        lines.append(f"| **localize() total** | {cold['total_ms']:.2f} | {warm['total_ms']:.2f} | "
                     f"{w1['total_ms']:.2f} |")
        if prof.get("embed_threads"):
            lines += ["", "Query embedding (one new text, the default numpy all-MiniLM-L6-v2), side by side:", "",
                      "| BLAS threads | p50 ms | p95 ms |", "|---|---:|---:|"]
            lines += [f"| {k} | {a:.1f} | {b:.1f} |" for k, (a, b) in prof["embed_threads"].items()]
    for d in results["daemons"]:
        if d["plan"].get("no_path"):
            results.setdefault("notes", []).append(
                f"{d['scene']} ({d['variant']}): plan requested and an object found but no path: " + "; ".join(
                    f"{n}x {why}" for why, n in d["plan"]["no_path"].items()))
    if results.get("notes"):
        lines += [""] + [f"- {n}" for n in results["notes"]]
    return "\n".join(lines)


# -- main -----------------------------------------------------------------------------------------------------------
def build_parser() -> argparse.ArgumentParser:
    ap = argparse.ArgumentParser(prog="python -m bench.bench_queryd", description=__doc__.splitlines()[0])
    ap.add_argument("--quick", action="store_true", help="short run (~3 min): office daemon only, fewer repeats")
    ap.add_argument("--maps", nargs="+", type=Path, help="real maps from `mapper build` instead of oracle maps")
    ap.add_argument("--logs", nargs="+", type=Path, help="their logs (with /groundtruth/objects), same order")
    ap.add_argument("--scene", nargs="+", help="their simulated scene names (pick the query sets), same order")
    ap.add_argument("--daemon-scenes", nargs="+", choices=EVAL_SCENES, help="oracle scenes to serve (default: office "
                    "with --quick, all three otherwise)")
    ap.add_argument("--frames", type=int, help="oracle map frames (default 60 with --quick, else 90)")
    ap.add_argument("--cache", type=Path, default=DEFAULT_CACHE, help=f"oracle map cache (default {DEFAULT_CACHE})")
    ap.add_argument("--rebuild", action="store_true", help="rebuild cached oracle maps")
    ap.add_argument("--repeats", type=int, help="passes over the query set per latency run, no plan and plan "
                    "(default 5 and 2 with --quick, else 10 and 4)")
    ap.add_argument("--clients", type=int, default=4, help="concurrent clients for throughput (default 4)")
    ap.add_argument("--duration", type=float, help="throughput seconds (default 10 quick, 20 full)")
    ap.add_argument("--ready-timeout", type=float, default=240.0, help="seconds to wait for KEY/alive")
    ap.add_argument("--no-throughput", action="store_true")
    ap.add_argument("--no-eval", action="store_true")
    ap.add_argument("--no-profile", action="store_true")
    ap.add_argument("--no-blas-ab", action="store_true", help="skip the second daemon run with OPENBLAS_NUM_THREADS=1")
    ap.add_argument("--readiness-split", action="store_true", help="time the start-up steps in a fresh process "
                    "(default on in full runs)")
    ap.add_argument("--no-results", action="store_true", help="do not write bench/RESULTS.md")
    ap.add_argument("--json", action="store_true", help="also print the results as one JSON line at the end")
    ap.add_argument("-v", "--verbose", action="store_true", help="print the cProfile top of localize()")
    return ap


def main(argv: list[str] | None = None) -> int:
    args = build_parser().parse_args(argv)
    for flag in ("repeats", "clients", "frames"):
        v = getattr(args, flag)
        if v is not None and v < 1:
            print(f"bench_queryd: --{flag} must be >= 1, got {v}", file=sys.stderr)
            return 2
    if args.duration is not None and args.duration <= 0:
        print(f"bench_queryd: --duration must be > 0 s, got {args.duration}", file=sys.stderr)
        return 2
    t_start = time.perf_counter()
    results: dict = {"machine": _machine(), "quick": args.quick, "date": time.strftime("%Y-%m-%d %H:%M UTC",
                                                                                         time.gmtime()),
                     "daemons": [], "eval": {}, "profiles": {}, "notes": []}
    try:
        daemon_maps, eval_maps, built = prepare_maps(args)
    except BenchInputError as exc:
        print(f"bench_queryd: {exc}", file=sys.stderr)
        return 2
    if not args.maps:
        results["frames"] = args.frames or (60 if args.quick else 90)
        _log("maps: oracle map from simulator ground truth (160x120, "
             f"{results['frames']} frames) in {args.cache}" + (
                 f"; built now: {', '.join(f'{k} {v:.1f} s' for k, v in built.items())}" if built else "; cached"))
    else:
        _log("maps: " + ", ".join(f"{m.map_dir} (log {m.log or 'none: no eval'})" for m in daemon_maps))
        for m in daemon_maps:
            if m.log is None:
                results["notes"].append(f"{m.map_dir}: no log found (pass --logs), so no eval for it")
    from ._queryd_daemon import DaemonFailed

    try:
        _bench_all_daemons(daemon_maps, args, results)
    except DaemonFailed as exc:
        print(f"bench_queryd: {exc}", file=sys.stderr)
        return 1
    if args.readiness_split or (not args.quick and daemon_maps):
        results["readiness_split"] = readiness_split(daemon_maps[0])
        _log("start-up split (fresh process): " + ", ".join(f"{k} {v:.2f} s"
                                                           for k, v in results["readiness_split"].items()))
    if not args.no_eval or not args.no_profile:
        evals, profiles = bench_eval_and_profile(eval_maps if not args.no_eval else daemon_maps[:1], args)
        results["eval"] = {} if args.no_eval else evals
        results["eval_sources"] = sorted({m.source for m in eval_maps})
        results["profiles"] = profiles
    if results["eval"]:
        from queryd._eval import format_table

        _log("\n" + format_table(results["eval"]))
    results["machine"]["load_end"] = load_average()
    results["wall_s"] = time.perf_counter() - t_start
    md = markdown(results)
    _log("\n" + md)
    if not args.no_results:
        from ._results import write_section

        write_section("bench_queryd", md)
        _log("\nwrote the bench_queryd section of bench/RESULTS.md")
    if args.json:
        print(json.dumps(results, default=str))
    return 0


if __name__ == "__main__":
    sys.exit(main())
