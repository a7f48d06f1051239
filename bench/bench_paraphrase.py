"""Paraphrase benchmark: do query words that name a map's object find it, and words that name an absent thing nothing?

    python -m bench.bench_paraphrase [--no-daemon] [--show-held] [--no-results] [--json]

Queries (bench/_paraphrase_pairs.py): (scene, query, intended class) pairs over the simulator's three rooms and the
80 COCO labels (as the classes of a fourth "map"), most written by hand, plus absent-object probes. Each query is in
the tuning half or the held-back half by the parity of the first byte of sha1("scene|query"), fixed before any
tuning; the matcher's thresholds were tuned on the tuning half only and both halves are reported.

Three measurements:
1. text step: mapper.vocab.ClassMatcher over each scene's labels. top-1: the first matched class is the intended one;
   absent probes are right when no class matches (verdict "absent", or "unknown", which the engine then searches
   for with the text: step 2 says whether that finds anything).
2. engine: queryd.QueryEngine on oracle maps of the three simulated rooms (60 frames; pairs whose object those frames
   never saw are left out and counted): top-1 = the first returned object carries the intended label; absent = no
   object returned.
3. daemon: a real `queryd serve` on the office oracle map over zenoh (loopback), every office query once, no
   planning: client-side latency p50 / p90 (each query text is new to the daemon: no reply cache).
"""
from __future__ import annotations

import argparse
import hashlib
import json
import os
import platform
import sys
import time
from pathlib import Path

import numpy as np

from ._results import load_average
from ._paraphrase_pairs import SCENE_LABELS, absent_probes, generated_pairs, hand_pairs

SIM_SCENES = ("office", "living", "bedroom")
DEFAULT_CACHE = Path(os.environ.get("XDG_CACHE_HOME") or Path.home() / ".cache") / "goslam" / "bench_paraphrase"
TARGET_TOP1, TARGET_ABSENT, TARGET_P50_MS = 0.95, 0.95, 50.0


def split_of(scene: str, query: str) -> str:
    """'tune' or 'held': fixed by a hash of the query, never by its outcome."""
    return "tune" if hashlib.sha1(f"{scene}|{query}".encode()).digest()[0] % 2 == 0 else "held"


def all_queries() -> list[dict]:
    rows = hand_pairs() + generated_pairs() + absent_probes()
    seen = set()
    out = []
    for r in rows:
        key = (r["scene"], r["query"].lower())
        if key in seen:      # a generated plural that a hand line already asks
            continue
        seen.add(key)
        out.append({**r, "split": split_of(r["scene"], r["query"])})
    return out


def _log(msg: str) -> None:
    print(msg, file=sys.stderr, flush=True)


def text_step(queries: list[dict], embedder, *, scene_labels: dict[str, tuple[str, ...]] = SCENE_LABELS) -> None:
    """Adds to each row: verdict, classes, top1/empty correctness, concept, in_lexicon (the query is a vocabulary
    name or synonym as a whole). `scene_labels`: each scene's classes (a set with more rooms passes its own)."""
    from mapper.vocab import ClassMatcher, packaged_vocabulary

    vocab = packaged_vocabulary()
    matchers = {s: ClassMatcher(list(labels), embedder=embedder) for s, labels in scene_labels.items()}
    for r in queries:
        t0 = time.perf_counter()
        m = matchers[r["scene"]].match(r["query"])
        r["match_ms"] = (time.perf_counter() - t0) * 1e3
        r["verdict"] = m.verdict
        r["classes"] = list(m.classes)
        r["concept"] = m.concept.name if m.concept else None
        r["in_lexicon"] = bool(vocab.lookup(r["query"]))
        if r["label"] is None:
            r["ok"] = m.verdict != "matched"
        else:
            r["ok"] = m.verdict == "matched" and m.classes[0] == r["label"]


def engine_step(queries: list[dict], cache: Path, *, embedder) -> dict[str, dict]:
    """End to end through QueryEngine.localize on oracle maps; adds e_ok / e_skipped to the sim-scene rows."""
    sys.path.insert(0, str(Path(__file__).resolve().parents[1]))
    from queryd import QueryEngine
    from tests.queryd._oracle_map import build_oracle_map

    maps = {}
    cache.mkdir(parents=True, exist_ok=True)
    for scene in SIM_SCENES:
        out = cache / scene
        if not (out / "manifest.json").exists():
            _log(f"bench_paraphrase: building the {scene} oracle map ...")
            build_oracle_map(out, scene=scene, embedder=embedder)
        maps[scene] = out
    info = {}
    for scene, path in maps.items():
        eng = QueryEngine.from_map_dir(path, plan=False)
        present = {o.label for o in eng.map.objects}
        info[scene] = {"map": str(path), "labels": len(present)}
        for r in (q for q in queries if q["scene"] == scene):
            if r["label"] is not None and r["label"] not in present:
                r["e_skipped"] = True
                continue
            loc = eng.localize(r["query"])
            r["e_labels"] = [h.label for h in loc.objects]
            r["e_ok"] = (not loc.objects) if r["label"] is None else bool(loc.objects and
                                                                          loc.objects[0].label == r["label"])
        eng.close()
    return info


def daemon_step(queries: list[dict], cache: Path) -> dict:
    from ._queryd_daemon import Daemon, latency

    texts = [r["query"] for r in queries if r["scene"] == "office"]
    with Daemon(cache / "office", "goslam/paraphrase") as d:
        ready = d.start()
        [run] = latency([(d.endpoint, d.key)], texts, plan=False, repeats=1)
    return {"queries": len(texts), "ready_s": ready.ready_s, "p50_ms": run.pct(50), "p90_ms": run.pct(90),
            "errors": len(run.errors), "stage_median_ms": run.stage_median()}


def _rate(rows: list[dict], key: str = "ok") -> tuple[float, int]:
    vals = [bool(r[key]) for r in rows if key in r]
    return (float(np.mean(vals)) if vals else float("nan")), len(vals)


def summarise(queries: list[dict]) -> dict:
    out = {}
    for split in ("tune", "held"):
        rows = [r for r in queries if r["split"] == split]
        pos = [r for r in rows if r["label"] is not None]
        neg = [r for r in rows if r["label"] is None]
        s = {"top1": _rate(pos), "absent_empty": _rate(neg),
             "top1_hand": _rate([r for r in pos if r["source"] == "hand"]),
             "top1_generated": _rate([r for r in pos if r["source"] == "generated"]),
             "top1_in_lexicon": _rate([r for r in pos if r["in_lexicon"]]),
             "top1_not_in_lexicon": _rate([r for r in pos if not r["in_lexicon"]]),
             "absent_verdict_absent": _rate([{**r, "a": r["verdict"] == "absent"} for r in neg], "a"),
             "engine_top1": _rate(pos, "e_ok"), "engine_absent_empty": _rate(neg, "e_ok"),
             "engine_skipped": sum(bool(r.get("e_skipped")) for r in pos),
             "kinds": {}}
        for kind in sorted({r["kind"] for r in pos}):
            s["kinds"][kind] = _rate([r for r in pos if r["kind"] == kind])
        out[split] = s
    return out


def _pct(v: tuple[float, int]) -> str:
    return "-" if v[1] == 0 else f"{100 * v[0]:.1f}% ({v[1]})"


def markdown(queries: list[dict], summ: dict, daemon: dict | None, engine_info: dict | None, machine: dict,
             elapsed_s: float) -> str:
    n_pos = sum(r["label"] is not None for r in queries)
    n_neg = len(queries) - n_pos
    n_hand = sum(r["source"] == "hand" and r["label"] is not None for r in queries)
    lines = ["## bench_paraphrase: query words -> the map's classes (issue 16)", "",
             f"Machine: {machine['arch']}, {machine['nproc']} CPU cores shared with other work (load "
             f"{machine['load']} at start), Python {machine['python']}, embedder all-MiniLM-L6-v2; "
             f"{elapsed_s:.0f} s in all. `python -m bench.bench_paraphrase`.", "",
             f"{n_pos} (query, intended class) pairs ({n_hand} written by hand, {n_pos - n_hand} generated: a typo "
             f"and a plural of every label) over the office / living / bedroom labels and the 80 COCO labels, and "
             f"{n_neg} absent-object probes. Split by sha1(scene|query) parity before tuning; round 1 tuned its thresholds on "
             "the tuning half only. Text step = `mapper.vocab.ClassMatcher`; engine = `QueryEngine.localize` on "
             "60-frame oracle maps of the three rooms (pairs whose object those frames never saw left out).", "",
             "**Both halves are tuning data**: the old held-back half's misses were published in round 1, round 2 "
             "(WordNet names, the real-word spelling guard) was tuned with both halves in view, and round 3 (the "
             "WordNet noun hierarchy, head nouns, near-but-absent siblings, class-name typos, descriptions) with "
             "both halves and the fresh set (bench_paraphrase_fresh, now tuning data too) in view. Round 2's figures "
             "here were: tuning half top-1 91.9% (284), absent 100.0% (70); old held-back half top-1 94.6% (312), "
             "absent 98.8% (82). Round 4 (FreeDict translations, a brand table, compounds that name their own "
             "thing, free relative clauses as descriptions) was tuned, by kind, with these, the fresh set and round "
             "3's blind set (bench_paraphrase_blind, now tuning data too) in view, and round 5 (WordNet glosses: "
             "descriptions, broad heads, locative clauses, a modifier's sense) with the same sets; before round 5: "
             "tuning half top-1 90.1%, absent 98.6%; old held-back half top-1 93.9%, absent 97.6%; daemon p50 "
             "24.0 ms (load 8.2). The held-back figure is a new blind set written apart from the matcher, evaluated "
             "by the lead.", "",
             "| | tuning half | old held-back half (tuning data) | target (on a blind held-back set) |",
             "|---|---|---|---|"]
    rows = [("top-1 class, all pairs", "top1", f">= {TARGET_TOP1:.0%}"),
            ("top-1, hand-written", "top1_hand", ""), ("top-1, generated", "top1_generated", ""),
            ("top-1, query is a vocabulary name/synonym", "top1_in_lexicon", ""),
            ("top-1, query is not", "top1_not_in_lexicon", ""),
            ("absent probes answered with no class", "absent_empty", f">= {TARGET_ABSENT:.0%}"),
            ("... of which verdict 'absent' (concept named)", "absent_verdict_absent", ""),
            ("engine: first object has the intended label", "engine_top1", ""),
            ("engine: absent probes answered with no objects", "engine_absent_empty", "")]
    for name, key, target in rows:
        lines.append(f"| {name} | {_pct(summ['tune'][key])} | {_pct(summ['held'][key])} | {target} |")
    kinds = sorted(set(summ["tune"]["kinds"]) | set(summ["held"]["kinds"]))
    lines.append("| top-1 by kind: " + ", ".join(kinds) + " | "
                 + " / ".join(_pct(summ["tune"]["kinds"].get(k, (0, 0))) for k in kinds) + " | "
                 + " / ".join(_pct(summ["held"]["kinds"].get(k, (0, 0))) for k in kinds) + " | |")
    if daemon:
        ok = "met" if daemon["p50_ms"] <= TARGET_P50_MS else "NOT met"
        lines += ["", f"Daemon over zenoh (office oracle map, {daemon['queries']} distinct queries once, no planning, "
                  f"each text new to the daemon): p50 {daemon['p50_ms']:.1f} ms, p90 {daemon['p90_ms']:.1f} ms "
                  f"(target p50 <= {TARGET_P50_MS:.0f} ms: {ok}); match step median "
                  f"{daemon['stage_median_ms'].get('match', float('nan')):.1f} ms; {daemon['errors']} errors."]
    held_fail = [r for r in queries if r["split"] == "held" and not r["ok"]]
    if held_fail:
        lines += ["", "Old held-back half's misses (text step; tuning data now): " + "; ".join(
            f"{r['scene']} '{r['query']}' -> {r['classes'][0] if r['classes'] else r['verdict']}"
            + (f" (wanted {r['label']})" if r["label"] else " (absent)") for r in held_fail) + "."]
    return "\n".join(lines)


def build_parser() -> argparse.ArgumentParser:
    ap = argparse.ArgumentParser(prog="python -m bench.bench_paraphrase", description=__doc__.splitlines()[0])
    ap.add_argument("--no-daemon", action="store_true", help="skip the zenoh latency run")
    ap.add_argument("--no-engine", action="store_true", help="skip the end-to-end engine run on oracle maps")
    ap.add_argument("--cache", type=Path, default=DEFAULT_CACHE, help=f"oracle map cache (default {DEFAULT_CACHE})")
    ap.add_argument("--show-held", action="store_true", help="also list the held-back half's misses on stdout")
    ap.add_argument("--no-results", action="store_true", help="do not write bench/RESULTS.md")
    ap.add_argument("--json", action="store_true", help="print the per-query rows as JSON at the end")
    return ap


def run_set(argv: list[str] | None, *, section: str, doc: str, queries, render,
            scene_labels: dict[str, tuple[str, ...]] = SCENE_LABELS) -> int:
    """The command line of a separately reported set (bench_paraphrase_fresh, bench_paraphrase_blind[4]): its rows
    from `queries()` through this benchmark's text step (over `scene_labels`) and engine step (the three small
    rooms' oracle maps), then `render(rows, elapsed_s)` printed and written to RESULTS.md section `section` unless
    --no-results."""
    ap = argparse.ArgumentParser(prog=f"python -m bench.{section}", description=doc.splitlines()[0])
    ap.add_argument("--no-results", action="store_true", help="do not write bench/RESULTS.md")
    args = ap.parse_args(argv)
    from mapper.embed import make_embedder

    t0 = time.perf_counter()
    embedder = make_embedder("minilm")
    rows = queries()
    text_step(rows, embedder, scene_labels=scene_labels)
    engine_step(rows, DEFAULT_CACHE, embedder=embedder)
    text = render(rows, time.perf_counter() - t0)
    print(text)
    if not args.no_results:
        from ._results import write_section

        write_section(section, text)
    return 0


def main(argv: list[str] | None = None) -> int:
    args = build_parser().parse_args(argv)
    t_start = time.perf_counter()
    try:
        nproc = len(os.sched_getaffinity(0))
    except AttributeError:  # pragma: no cover
        nproc = os.cpu_count()
    machine = {"arch": platform.machine(), "nproc": nproc, "python": platform.python_version(),
               "load": load_average()}
    from mapper.embed import make_embedder

    embedder = make_embedder("minilm")
    queries = all_queries()
    text_step(queries, embedder)
    engine_info = None if args.no_engine else engine_step(queries, args.cache, embedder=embedder)
    daemon = None if (args.no_daemon or args.no_engine) else daemon_step(queries, args.cache)
    summ = summarise(queries)
    for split in ("tune", "held"):
        s = summ[split]
        print(f"{split:5}: top-1 {_pct(s['top1'])} (hand {_pct(s['top1_hand'])}, generated "
              f"{_pct(s['top1_generated'])}, in-lexicon {_pct(s['top1_in_lexicon'])}, not "
              f"{_pct(s['top1_not_in_lexicon'])}); absent empty {_pct(s['absent_empty'])}; engine top-1 "
              f"{_pct(s['engine_top1'])}, absent {_pct(s['engine_absent_empty'])}")
    for r in queries:
        if not r["ok"] and (r["split"] == "tune" or args.show_held):
            print(f"  miss [{r['split']}] {r['scene']:8} {r['kind']:5} {r['query']!r:28} -> {r['verdict']:8} "
                  f"{r['classes'][:2]} concept={r['concept']!r} wanted={r['label']!r}")
    if daemon:
        print(f"daemon: p50 {daemon['p50_ms']:.1f} ms, p90 {daemon['p90_ms']:.1f} ms over {daemon['queries']} "
              f"queries, stages {json.dumps({k: round(v, 2) for k, v in daemon['stage_median_ms'].items()})}")
    md = markdown(queries, summ, daemon, engine_info, machine, time.perf_counter() - t_start)
    if not args.no_results:
        from ._results import write_section

        write_section("bench_paraphrase", md)
    if args.json:
        print(json.dumps(queries, default=str))
    return 0


if __name__ == "__main__":
    sys.exit(main())
