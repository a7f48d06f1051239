"""The paraphrase benchmark on the BLIND held-back set (issue 16, round 3).

    python -m bench.bench_paraphrase_blind [--no-results]

bench/_paraphrase_blind.py was written by hand, and committed before any run, by an engineer who saw neither the
matcher (mapper/vocab) nor the two earlier sets, both burnt by tuning. Both of its halves (blind-A, blind-B) are held
back. Same evaluation as `bench_paraphrase_fresh`: the text step (`mapper.vocab.ClassMatcher` over each scene's
labels: top-1 class for pairs, no class for absent probes) and the engine step (QueryEngine.localize on the 60-frame
oracle maps of the three simulated rooms), per kind, per scene and per half, every miss listed. Queries that also
appear (same scene, same lower-cased text) in an earlier set are counted, and the figures without them are given.
"""
from __future__ import annotations

import os
import platform
from collections import Counter

from ._paraphrase_blind import blind_pairs, blind_probes, half_of
from .bench_paraphrase import TARGET_ABSENT, TARGET_TOP1, _rate, run_set

HALVES = ("blind-A", "blind-B")
SCENES = ("office", "living", "bedroom", "coco")


def blind_queries() -> list[dict]:
    rows = [{"scene": p.scene, "query": p.query, "label": p.intended_class, "kind": p.kind} for p in blind_pairs()]
    rows += [{"scene": p.scene, "query": p.query, "label": None, "kind": "absent", "probe_kind": p.kind}
             for p in blind_probes()]
    for r in rows:
        r["half"] = half_of(r["scene"], r["query"])
    return rows


def mark_seen(queries: list[dict]) -> int:
    """Flags rows whose (scene, lower-cased query) is in an earlier, burnt set; returns how many. Only the count
    and the figures without them are reported, so the earlier sets stay unread."""
    from .bench_paraphrase import all_queries
    from .bench_paraphrase_fresh import fresh_queries

    earlier = {(r["scene"], r["query"].lower()) for r in all_queries() + fresh_queries()}
    for r in queries:
        r["seen"] = (r["scene"], r["query"].lower()) in earlier
    return sum(r["seen"] for r in queries)


def _cell(rows: list[dict], key: str = "ok") -> str:
    rate, n = _rate(rows, key)
    return f"{rate:.1%} ({n})" if n else "-"


def markdown(queries: list[dict], seconds: float) -> str:
    pairs = [r for r in queries if r["label"] is not None]
    absent = [r for r in queries if r["label"] is None]

    def line(name: str, rows: list[dict], key: str, target: str = "") -> str:
        halves = [_cell([r for r in rows if r["half"] == h], key) for h in HALVES]
        return f"| {name} | {halves[0]} | {halves[1]} | {_cell(rows, key)} | {target} |"

    unseen_pairs = [r for r in pairs if not r["seen"]]
    unseen_absent = [r for r in absent if not r["seen"]]
    n_seen = sum(r["seen"] for r in queries)
    md = ["## bench_paraphrase_blind: round 3's blind set (issue 16; TUNING DATA since round 4)", "",
          f"Machine: {platform.machine()}, {os.cpu_count()} CPUs shared with other work, Python "
          f"{platform.python_version()}, embedder all-MiniLM-L6-v2; {seconds:.0f} s. "
          "`python -m bench.bench_paraphrase_blind`.", "",
          f"{len(pairs)} (query, intended class) pairs and {len(absent)} absent-object probes "
          "(bench/_paraphrase_blind.py), written by hand and committed before any run by an engineer who saw neither "
          "the matcher nor the earlier sets. Both halves were held back in round 3 (its figures then: top-1 85.5%, "
          "absent probes empty 85.6%); round 4 tuned with its misses in view, by kind (loan words, brands, "
          "descriptions, shares-word probes), through general data and rules, never per query, so **these figures "
          "are tuning data**; a new blind set is evaluated by the lead. Text step: `mapper.vocab.ClassMatcher` over "
          "each scene's labels (office, living, bedroom; coco = all 80 COCO classes). Engine step: QueryEngine on "
          "the 60-frame oracle maps of the three rooms (coco has no map).", "",
          "| | blind-A | blind-B | both | target |", "|---|---|---|---|---|",
          line("top-1 class", pairs, "ok", f">= {TARGET_TOP1:.0%}"),
          line("absent probes answered with no class", absent, "ok", f">= {TARGET_ABSENT:.0%}"),
          line("engine: first object has the intended label", pairs, "e_ok"),
          line("engine: absent probes answered with no objects", absent, "e_ok"),
          line("top-1 class, queries in no earlier set", unseen_pairs, "ok"),
          line("absent empty, queries in no earlier set", unseen_absent, "ok"), "",
          f"{n_seen} of {len(queries)} queries also appear (same scene, same lower-cased text) in an earlier set; "
          "the two rows above leave them out.", "",
          "| top-1 by kind | rate (n) |", "|---|---|"]
    md += [f"| {k} | {_cell([r for r in pairs if r['kind'] == k])} |" for k in sorted(Counter(r['kind'] for r in pairs))]
    md += ["", "| absent empty by probe kind | rate (n) |", "|---|---|"]
    md += [f"| {k} | {_cell([r for r in absent if r['probe_kind'] == k])} |"
           for k in sorted(Counter(r["probe_kind"] for r in absent))]
    md += ["", "| by scene | top-1 class | absent empty | engine top-1 | engine absent empty |", "|---|---|---|---|---|"]
    md += [f"| {s} | {_cell([r for r in pairs if r['scene'] == s])} | {_cell([r for r in absent if r['scene'] == s])} "
           f"| {_cell([r for r in pairs if r['scene'] == s], 'e_ok')} "
           f"| {_cell([r for r in absent if r['scene'] == s], 'e_ok')} |" for s in SCENES]
    misses = [f"{r['scene']} '{r['query']}' ({r['kind'] if r['label'] else r['probe_kind']}) -> "
              f"{r['classes'][0] if r['classes'] else r['verdict']} (wanted {r['label'] or 'nothing'})"
              for r in queries if not r["ok"]]
    e_misses = [f"{r['scene']} '{r['query']}' -> {r['e_labels'][0] if r['e_labels'] else 'nothing'} "
                f"(wanted {r['label'] or 'nothing'})" for r in queries if r.get("e_ok") is False]
    md += ["", f"Text-step misses ({len(misses)}): " + "; ".join(misses) + ".", "",
           f"Engine misses ({len(e_misses)}): " + "; ".join(e_misses) + "."]
    return "\n".join(md)


def _marked_queries() -> list[dict]:
    queries = blind_queries()
    mark_seen(queries)
    return queries


def main(argv: list[str] | None = None) -> int:
    return run_set(argv, section="bench_paraphrase_blind", doc=__doc__, queries=_marked_queries, render=markdown)


if __name__ == "__main__":
    raise SystemExit(main())
