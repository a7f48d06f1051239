"""The paraphrase benchmark on round 4's BLIND held-back set (issue 16).

    python -m bench.bench_paraphrase_blind4 [--no-results]

bench/_paraphrase_blind4.py was written by hand, and committed before any run, by an engineer who saw neither the
matcher (mapper/vocab) nor the three earlier sets (pairs, fresh, round 3's blind), all burnt by tuning. Both of its
halves (blind4-A, blind4-B) are held back. The evaluation is bench_paraphrase_blind's (`BlindSet`): the text step
over seven scenes (the simulator's three small rooms, its three cluttered rooms and coco), the engine step on the
three small rooms' oracle maps, per kind, per scene and per half, with the count of queries that an earlier set
also asks. Misses are counted but not named in RESULTS.md, so the set stays blind to whoever tunes the matcher.
"""
from __future__ import annotations

from . import _paraphrase_blind4 as _set
from .bench_paraphrase_blind import BlindSet, blind_queries, run_blind


def _earlier_than_round4() -> list[dict]:
    from .bench_paraphrase_blind import ROUND3

    return ROUND3.earlier() + blind_queries(ROUND3)


ROUND4 = BlindSet(
    section="bench_paraphrase_blind4", title="the blind held-back set of round 4 (issue 16)",
    source="bench/_paraphrase_blind4.py", pairs=_set.blind_pairs, probes=_set.blind_probes, half_of=_set.half_of,
    halves=("blind4-A", "blind4-B"), scene_labels=_set.SCENE_LABELS,
    scene_note="office, living, bedroom; kitchen, openoffice, apartment: the cluttered rooms, text step only; "
               "coco = all 80 COCO classes",
    earlier=_earlier_than_round4, list_misses=False,
    status="both halves were held back through round 5; round 6 (branch vocab6) tuned with its misses in view, "
           "through general rules (foreign words read more fully through the dictionaries), never per query, so "
           "**these figures are tuning data**; round 7 (romaji, Latin-script Hindi, Romance and Dutch words through "
           "German, participle-narrowed class names) was tuned with them in view too (before it: top-1 76.7%, "
           "absent 93.7%)")


def main(argv: list[str] | None = None) -> int:
    return run_blind(argv, ROUND4, __doc__)


if __name__ == "__main__":
    raise SystemExit(main())
