"""The paraphrase benchmark on round 6's BLIND held-back set (issue 16).

    python -m bench.bench_paraphrase_blind6 [--no-results]

bench/_paraphrase_blind6.py was written by hand, and committed before any run, by an engineer who saw neither the
matcher (mapper/vocab), its vocabulary program, nor the tables of the five earlier sets (pairs, fresh, round 3's,
round 4's and round 5's blind sets), all burnt by tuning or by a run. Both of its halves (blind6-A, blind6-B) are
held back. The evaluation is bench_paraphrase_blind's (`BlindSet`): the text step over round 4's seven scenes (the
simulator's three small rooms, its three cluttered rooms and coco), the engine step on the three small rooms' oracle
maps, per kind, per scene and per half, with the count of queries that an earlier set also asks. Misses are counted
but not named in RESULTS.md, so the set stays blind to whoever tunes the matcher.
"""
from __future__ import annotations

from . import _paraphrase_blind6 as _set
from .bench_paraphrase_blind import BlindSet, blind_queries, run_blind


def _earlier_than_round6() -> list[dict]:
    from .bench_paraphrase_blind5 import ROUND5

    return ROUND5.earlier() + blind_queries(ROUND5)


ROUND6 = BlindSet(
    section="bench_paraphrase_blind6", title="the blind held-back set of round 7 (issue 16)",
    source="bench/_paraphrase_blind6.py", pairs=_set.blind_pairs, probes=_set.blind_probes, half_of=_set.half_of,
    halves=("blind6-A", "blind6-B"), scene_labels=_set.SCENE_LABELS,
    scene_note="office, living, bedroom; kitchen, openoffice, apartment: the cluttered rooms, text step only; "
               "coco = all 80 COCO classes",
    earlier=_earlier_than_round6, list_misses=False)


def main(argv: list[str] | None = None) -> int:
    return run_blind(argv, ROUND6, __doc__)


if __name__ == "__main__":
    raise SystemExit(main())
