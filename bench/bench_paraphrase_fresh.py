"""The paraphrase benchmark on the second ("fresh") set (issue 16; held back in round 2, tuning data since round 3).

    python -m bench.bench_paraphrase_fresh [--no-results]

bench/_paraphrase_fresh.py was written by hand by an engineer who saw neither the matcher (mapper/vocab) nor the
first set (bench/_paraphrase_pairs.py), while another engineer improved the matcher on the first set alone; query
strings shared with the first set were removed mechanically. Nothing was tuned on it in round 2; its misses were
published then, and round 3 tuned with them in view, so it is tuning data now (the blind set that replaced it as
the held-back figure is evaluated apart from the matcher's authors).
The text step and the engine step are the same code as `bench_paraphrase` (its first set's held-back half became
tuning data once its misses were published).
"""
from __future__ import annotations

import os
import platform
from collections import Counter


from ._paraphrase_fresh import fresh_absent, fresh_pairs
from .bench_paraphrase import TARGET_ABSENT, TARGET_TOP1, _rate, run_set


def fresh_queries() -> list[dict]:
    rows = [{"scene": p.scene, "query": p.query, "label": p.intended_class, "kind": p.kind, "source": "hand"}
            for p in fresh_pairs()]
    rows += [{"scene": s, "query": q, "label": None, "kind": "absent", "source": "hand"} for s, q in fresh_absent()]
    return rows


def markdown(queries: list[dict], elapsed_s: float) -> str:
    pairs = [r for r in queries if r["label"] is not None]
    absent = [r for r in queries if r["label"] is None]
    top1, n1 = _rate(pairs)
    empty, n2 = _rate(absent)
    e_top1, ne1 = _rate(pairs, "e_ok")
    e_empty, ne2 = _rate(absent, "e_ok")
    by_kind = sorted(Counter(r["kind"] for r in pairs))
    kinds = " / ".join(f"{k} {_rate([r for r in pairs if r['kind'] == k])[0]:.1%} "
                       f"({_rate([r for r in pairs if r['kind'] == k])[1]})" for k in by_kind)
    by_scene = " / ".join(f"{s} {_rate([r for r in pairs if r['scene'] == s])[0]:.1%}"
                          for s in ("office", "living", "bedroom", "coco"))
    misses = [f"{r['scene']} '{r['query']}' -> {r['classes'][0] if r['classes'] else r['verdict']}"
              f" (wanted {r['label'] or 'nothing'})" for r in queries if not r["ok"]]
    md = ["## bench_paraphrase_fresh: the second set (issue 16; held back in round 2, TUNING DATA since round 3)", "",
          f"Machine: {platform.machine()}, {os.cpu_count()} CPUs shared with other work, Python "
          f"{platform.python_version()}, embedder all-MiniLM-L6-v2; {elapsed_s:.0f} s. "
          "`python -m bench.bench_paraphrase_fresh`.", "",
          f"{n1} (query, intended class) pairs and {n2} absent-object probes written by hand by an engineer who saw "
          "neither the matcher nor the first set (overlap with it removed mechanically). Round 2 did not tune on them "
          "(its figures then: top-1 76.2%, absent probes empty 84.0%, engine 75.1% / 74.1%); rounds 3, 4 and 5 tuned "
          "with their misses in view, by general mechanisms (never per word), so **these figures are tuning data** "
          "(before round 5: top-1 82.2%, absent probes empty 93.0%). "
          "Same text step (`mapper.vocab.ClassMatcher` over each scene's labels) and engine step (QueryEngine on the "
          "60-frame oracle maps) as `bench_paraphrase`.", "",
          "| | second set (tuning data) | target (on a blind held-back set) |", "|---|---|---|",
          f"| top-1 class | {top1:.1%} ({n1}) | >= {TARGET_TOP1:.0%} |",
          f"| absent probes answered with no class | {empty:.1%} ({n2}) | >= {TARGET_ABSENT:.0%} |",
          f"| engine: first object has the intended label | {e_top1:.1%} ({ne1}) | |",
          f"| engine: absent probes answered with no objects | {e_empty:.1%} ({ne2}) | |",
          f"| top-1 by kind | {kinds} | |",
          f"| top-1 by scene | {by_scene} | |", "",
          f"Misses ({len(misses)}): " + "; ".join(misses) + "."]
    return "\n".join(md)


def main(argv: list[str] | None = None) -> int:
    return run_set(argv, section="bench_paraphrase_fresh", doc=__doc__, queries=fresh_queries, render=markdown)


if __name__ == "__main__":
    raise SystemExit(main())
