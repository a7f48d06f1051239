"""The paraphrase benchmark on round 5's BLIND held-back set (issue 16).

    python -m bench.bench_paraphrase_blind5 [--no-results]

bench/_paraphrase_blind5.py was written by hand, and committed before any run, by an engineer who saw neither the
matcher (mapper/vocab), its vocabulary program, nor the tables of the four earlier sets (pairs, fresh, round 3's
and round 4's blind sets), all burnt by tuning or by a run. Both of its halves (blind5-A, blind5-B) are held back.
The evaluation is bench_paraphrase_blind's (`BlindSet`): the text step over round 4's seven scenes (the simulator's
three small rooms, its three cluttered rooms and coco), the engine step on the three small rooms' oracle maps, per
kind, per scene and per half, with the count of queries that an earlier set also asks. Misses are counted but not
named in RESULTS.md. Round 8 (descriptions, issue 16) was tuned on its misses: it is tuning data since then, and
round 8's held-back figures are bench_paraphrase_blind6's and bench_paraphrase_blind7's.
"""
from __future__ import annotations

from . import _paraphrase_blind5 as _set
from .bench_paraphrase_blind import BlindSet, blind_queries, run_blind


def _earlier_than_round5() -> list[dict]:
    from .bench_paraphrase_blind4 import ROUND4

    return ROUND4.earlier() + blind_queries(ROUND4)


ROUND5 = BlindSet(
    section="bench_paraphrase_blind5", title="the blind held-back set of round 5 (issue 16)",
    source="bench/_paraphrase_blind5.py", pairs=_set.blind_pairs, probes=_set.blind_probes, half_of=_set.half_of,
    halves=("blind5-A", "blind5-B"), scene_labels=_set.SCENE_LABELS,
    scene_note="office, living, bedroom; kitchen, openoffice, apartment: the cluttered rooms, text step only; "
               "coco = all 80 COCO classes",
    earlier=_earlier_than_round5, list_misses=False,
    status="both halves were held back through round 7 (top-1 83.2%, absent probes empty 90.5% then); round 8 "
           "(descriptions read through what things are for) tuned with its misses in view, so **these figures are "
           "tuning data**")


def main(argv: list[str] | None = None) -> int:
    return run_blind(argv, ROUND5, __doc__)


if __name__ == "__main__":
    raise SystemExit(main())
