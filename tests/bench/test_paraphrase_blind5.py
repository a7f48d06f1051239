"""Round 5's blind paraphrase set (bench/_paraphrase_blind5.py) is usable as a held-back benchmark: big enough,
every intended class is a class of its scene, no absent probe is a present class, and the two halves are balanced."""
from __future__ import annotations

import re
from collections import Counter

from bench._paraphrase_blind5 import (PAIR_KINDS, PROBE_KINDS, SCENE_LABELS, blind_pairs, blind_probes, half_of)

SCENES = ("office", "living", "bedroom", "kitchen", "openoffice", "apartment", "coco")


def _norm(text: str) -> str:
    return re.sub(r"[\s\-_]+", " ", text.lower()).strip()


def test_the_set_is_big_enough_covers_every_scene_and_every_tag_is_known():
    pairs, probes = blind_pairs(), blind_probes()
    assert len(pairs) >= 700 and len(probes) >= 220
    assert {p.kind for p in pairs} == set(PAIR_KINDS) and {p.kind for p in probes} == set(PROBE_KINDS)
    assert {p.scene for p in pairs} == {p.scene for p in probes} == set(SCENES) == set(SCENE_LABELS)


def test_every_intended_class_is_a_class_of_its_scene():
    wrong = [p for p in blind_pairs() if p.intended_class not in SCENE_LABELS[p.scene]]
    assert not wrong


def test_no_probe_is_a_present_class():
    present = [p for p in blind_probes() if _norm(p.query) in {_norm(c) for c in SCENE_LABELS[p.scene]}]
    assert not present


def test_each_query_is_asked_once_per_scene():
    keys = Counter((r.scene, r.query.lower()) for r in [*blind_pairs(), *blind_probes()])
    assert not [k for k, n in keys.items() if n > 1]


def test_kinds_are_spread_over_the_classes():
    # not only famous classes: most classes of every scene are asked for, and by more than one kind
    pairs = blind_pairs()
    for scene, labels in SCENE_LABELS.items():
        kinds = {c: {p.kind for p in pairs if p.scene == scene and p.intended_class == c} for c in labels}
        assert sum(bool(k) for k in kinds.values()) >= 0.8 * len(labels), scene
        assert sum(len(k) >= 2 for k in kinds.values()) >= 0.6 * len(labels), scene


def test_scene_labels_are_the_simulator_and_coco_classes():
    from mapper.segment import COCO_CLASSES
    from mapper.sim import make_scene

    for scene in SCENES[:-1]:
        assert SCENE_LABELS[scene] == tuple(dict.fromkeys(o.label for o in make_scene(scene).objects)), scene
    assert SCENE_LABELS["coco"] == tuple(COCO_CLASSES) and len(COCO_CLASSES) == 80


def test_halves_are_fixed_by_the_text_and_balanced():
    assert half_of("office", "rucksack") == half_of("office", "rucksack")
    assert {half_of("coco", q) for q in ("bike", "doggo", "telly", "brolly", "sofa", "fridge")} == {"blind5-A",
                                                                                                   "blind5-B"}
    for rows in (blind_pairs(), blind_probes()):
        halves = Counter(half_of(r.scene, r.query) for r in rows)
        assert set(halves) == {"blind5-A", "blind5-B"} and min(halves.values()) >= 0.45 * len(rows)
        for scene in SCENES:
            per = Counter(half_of(r.scene, r.query) for r in rows if r.scene == scene)
            assert min(per["blind5-A"], per["blind5-B"]) >= 0.3 * sum(per.values()), scene


def test_the_runner_marks_halves_and_counts_queries_of_earlier_sets():
    from bench.bench_paraphrase_blind5 import ROUND5
    from bench.bench_paraphrase_blind import blind_queries, mark_seen

    rows = blind_queries(ROUND5)
    assert len(rows) == len(blind_pairs()) + len(blind_probes())
    assert {r["half"] for r in rows} == set(ROUND5.halves)
    n_seen = mark_seen(rows, ROUND5)
    assert 0 <= n_seen < len(rows) and n_seen == sum(r["seen"] for r in rows)


def test_loan_words_are_about_a_fifth_and_only_variants_spell_a_label():
    # round 4 had a third of loan words; this round keeps them to about a fifth. Only a variant (case, hyphen,
    # spacing) may be a label of its scene spelled another way; no query is a label as it stands.
    pairs = blind_pairs()
    share = sum(p.kind == "loanword" for p in pairs) / len(pairs)
    assert 0.15 <= share <= 0.25
    labels = {s: {_norm(c) for c in cs} for s, cs in SCENE_LABELS.items()}
    assert not [p for p in pairs if p.kind != "variant" and _norm(p.query) in labels[p.scene]]
    assert not [p for p in pairs if p.query in SCENE_LABELS[p.scene]]


def test_every_scene_has_probes_of_every_kind():
    probes = blind_probes()
    for scene in SCENES:
        assert {p.kind for p in probes if p.scene == scene} == set(PROBE_KINDS), scene
