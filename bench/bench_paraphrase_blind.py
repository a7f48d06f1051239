"""The paraphrase benchmark on the BLIND held-back set (issue 16, round 3).

    python -m bench.bench_paraphrase_blind [--no-results]

bench/_paraphrase_blind.py was written by hand, and committed before any run, by an engineer who saw neither the
matcher (mapper/vocab) nor the two earlier sets, both burnt by tuning. Both of its halves (blind-A, blind-B) are held
back. Same evaluation as `bench_paraphrase_fresh`: the text step (`mapper.vocab.ClassMatcher` over each scene's
labels: top-1 class for pairs, no class for absent probes) and the engine step (QueryEngine.localize on the 60-frame
oracle maps of the three simulated rooms), per kind, per scene and per half, every miss listed. Queries that also
appear (same scene, same lower-cased text) in an earlier set are counted, and the figures without them are given.

`BlindSet` describes one such set; later rounds (bench_paraphrase_blind4) run theirs through the same code.
"""
from __future__ import annotations

import functools
import os
import platform
from collections import Counter
from dataclasses import dataclass
from typing import Callable

from . import _paraphrase_blind
from .bench_paraphrase import SCENE_LABELS, TARGET_ABSENT, TARGET_TOP1, _rate, run_set


def _earlier_than_round3() -> list[dict]:
    from .bench_paraphrase import all_queries
    from .bench_paraphrase_fresh import fresh_queries

    return all_queries() + fresh_queries()


@dataclass(frozen=True, kw_only=True)
class BlindSet:
    """One blind set and how its RESULTS section reads."""
    section: str                                # RESULTS.md section and module name, bench.<section>
    title: str                                  # the section heading after "<section>: "
    source: str                                 # the data file, as named in the section
    pairs: Callable[[], list]                   # () -> rows with scene, query, intended_class, kind
    probes: Callable[[], list]                  # () -> rows with scene, query, kind
    half_of: Callable[[str, str], str]          # (scene, query) -> one of `halves`
    halves: tuple[str, str]
    scene_labels: dict[str, tuple[str, ...]]    # each scene's classes, for the text step
    scene_note: str                             # which scenes the text step runs over, for the section
    earlier: Callable[[], list[dict]]           # () -> rows (scene, query) of the earlier, burnt sets
    list_misses: bool = True                    # False: the section counts misses but does not name them
    status: str = "both halves are held back"   # whether the set is still blind, for the section

    @property
    def scenes(self) -> tuple[str, ...]:
        return tuple(self.scene_labels)


ROUND3 = BlindSet(
    section="bench_paraphrase_blind", title="round 3's blind set (issue 16; TUNING DATA since round 4)",
    source="bench/_paraphrase_blind.py", pairs=_paraphrase_blind.blind_pairs, probes=_paraphrase_blind.blind_probes,
    half_of=_paraphrase_blind.half_of, halves=("blind-A", "blind-B"), scene_labels=SCENE_LABELS,
    scene_note="office, living, bedroom; coco = all 80 COCO classes", earlier=_earlier_than_round3,
    status="both halves were held back in round 3 (its figures then: top-1 85.5%, absent probes empty 85.6%); "
           "round 4 tuned with its misses in view, by kind (loan words, brands, descriptions, shares-word probes), "
           "through general data and rules, never per query, so **these figures are tuning data**; round 4's own "
           "blind set is bench_paraphrase_blind4. Round 5 (WordNet glosses: descriptions, broad heads, locative "
           "clauses, a modifier's sense) tuned with both halves in view; before it: blind-A top-1 88.6%, absent "
           "90.5%; blind-B top-1 89.6%, absent 90.6%")

HALVES = ROUND3.halves
SCENES = ROUND3.scenes


def blind_queries(spec: BlindSet = ROUND3) -> list[dict]:
    rows = [{"scene": p.scene, "query": p.query, "label": p.intended_class, "kind": p.kind} for p in spec.pairs()]
    rows += [{"scene": p.scene, "query": p.query, "label": None, "kind": "absent", "probe_kind": p.kind}
             for p in spec.probes()]
    for r in rows:
        r["half"] = spec.half_of(r["scene"], r["query"])
    return rows


def mark_seen(queries: list[dict], spec: BlindSet = ROUND3) -> int:
    """Flags rows whose (scene, lower-cased query) is in an earlier, burnt set; returns how many. Only the count
    and the figures without them are reported, so the earlier sets stay unread."""
    earlier = {(r["scene"], r["query"].lower()) for r in spec.earlier()}
    for r in queries:
        r["seen"] = (r["scene"], r["query"].lower()) in earlier
    return sum(r["seen"] for r in queries)


def _cell(rows: list[dict], key: str = "ok") -> str:
    rate, n = _rate(rows, key)
    return f"{rate:.1%} ({n})" if n else "-"


def markdown(queries: list[dict], seconds: float, spec: BlindSet = ROUND3) -> str:
    pairs = [r for r in queries if r["label"] is not None]
    absent = [r for r in queries if r["label"] is None]
    h_a, h_b = spec.halves

    def line(name: str, rows: list[dict], key: str, target: str = "") -> str:
        halves = [_cell([r for r in rows if r["half"] == h], key) for h in spec.halves]
        return f"| {name} | {halves[0]} | {halves[1]} | {_cell(rows, key)} | {target} |"

    unseen_pairs = [r for r in pairs if not r["seen"]]
    unseen_absent = [r for r in absent if not r["seen"]]
    n_seen = sum(r["seen"] for r in queries)
    md = [f"## {spec.section}: {spec.title}", "",
          f"Machine: {platform.machine()}, {os.cpu_count()} CPUs shared with other work, Python "
          f"{platform.python_version()}, embedder all-MiniLM-L6-v2; {seconds:.0f} s. "
          f"`python -m bench.{spec.section}`.", "",
          f"{len(pairs)} (query, intended class) pairs and {len(absent)} absent-object probes "
          f"({spec.source}), written by hand and committed before any run by an engineer who saw neither "
          f"the matcher nor the earlier sets; {spec.status}. Text step: `mapper.vocab.ClassMatcher` over "
          f"each scene's labels ({spec.scene_note}). Engine step: QueryEngine on "
          "the 60-frame oracle maps of the three rooms (coco has no map).", "",
          f"| | {h_a} | {h_b} | both | target |", "|---|---|---|---|---|",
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
           f"| {_cell([r for r in absent if r['scene'] == s], 'e_ok')} |" for s in spec.scenes]
    misses = [f"{r['scene']} '{r['query']}' ({r['kind'] if r['label'] else r['probe_kind']}) -> "
              f"{r['classes'][0] if r['classes'] else r['verdict']} (wanted {r['label'] or 'nothing'})"
              for r in queries if not r["ok"]]
    e_misses = [f"{r['scene']} '{r['query']}' -> {r['e_labels'][0] if r['e_labels'] else 'nothing'} "
                f"(wanted {r['label'] or 'nothing'})" for r in queries if r.get("e_ok") is False]
    if spec.list_misses:
        md += ["", f"Text-step misses ({len(misses)}): " + "; ".join(misses) + ".", "",
               f"Engine misses ({len(e_misses)}): " + "; ".join(e_misses) + "."]
    else:
        md += ["", f"Text-step misses: {len(misses)}; engine misses: {len(e_misses)}. They are not named here, so "
               "that the set stays blind to whoever tunes the matcher."]
    return "\n".join(md)


def _marked_queries(spec: BlindSet = ROUND3) -> list[dict]:
    queries = blind_queries(spec)
    mark_seen(queries, spec)
    return queries


def run_blind(argv: list[str] | None, spec: BlindSet, doc: str) -> int:
    return run_set(argv, section=spec.section, doc=doc, queries=functools.partial(_marked_queries, spec),
                   render=functools.partial(markdown, spec=spec), scene_labels=spec.scene_labels)


def main(argv: list[str] | None = None) -> int:
    return run_blind(argv, ROUND3, __doc__)


if __name__ == "__main__":
    raise SystemExit(main())
