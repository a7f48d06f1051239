"""The paraphrase benchmark on round 8's BLIND held-back set (issue 16).

    python -m bench.bench_paraphrase_blind7 [--no-results]

bench/_paraphrase_blind7.py was written by hand, and committed before any run, by an engineer who saw neither the
matcher (mapper/vocab), its data tables, nor the tables of the six earlier sets; a checker named which of its own
queries an earlier set already asks, and most of those were replaced (37 of 1089 rows still repeat one). A fifth of
its pairs are descriptions ("the thing I ...", "where we ..."), the kind round 8 works on, and it was written while
round 8's table of what things are for (mapper/vocab/data/uses.tsv) was being written by another helper, neither
seeing the other. Both halves (blind7-A, blind7-B) are held back. The evaluation is bench_paraphrase_blind's
(`BlindSet`); misses are counted but not named in RESULTS.md, so the set stays blind to whoever tunes the matcher.
"""
from __future__ import annotations

from . import _paraphrase_blind7 as _set
from .bench_paraphrase_blind import BlindSet, blind_queries, run_blind


def _earlier_than_round7() -> list[dict]:
    from .bench_paraphrase_blind6 import ROUND6

    return ROUND6.earlier() + blind_queries(ROUND6)


ROUND7 = BlindSet(
    section="bench_paraphrase_blind7", title="the blind held-back set of round 8 (issue 16)",
    source="bench/_paraphrase_blind7.py", pairs=_set.blind_pairs, probes=_set.blind_probes, half_of=_set.half_of,
    halves=("blind7-A", "blind7-B"), scene_labels=_set.SCENE_LABELS,
    scene_note="office, living, bedroom; kitchen, openoffice, apartment: the cluttered rooms, text step only; "
               "coco = all 80 COCO classes",
    earlier=_earlier_than_round7, list_misses=False)


def main(argv: list[str] | None = None) -> int:
    return run_blind(argv, ROUND7, __doc__)


if __name__ == "__main__":
    raise SystemExit(main())
