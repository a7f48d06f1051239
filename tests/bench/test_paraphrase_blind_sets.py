"""The blind paraphrase sets of rounds 4 to 8 (bench/_paraphrase_blind4.py ... bench/_paraphrase_blind7.py) are usable as held-back benchmarks: big enough, every intended class is a class of its
scene, no absent probe is a present class, and the two halves are balanced."""
from __future__ import annotations

import dataclasses
import importlib
import re
from collections import Counter

import pytest

SCENES = ("office", "living", "bedroom", "kitchen", "openoffice", "apartment", "coco")


@dataclasses.dataclass(frozen=True)
class _Set:
    data: str             # the module of the tables
    runner: str           # the bench module and its BlindSet
    spec: str
    halves: tuple[str, str]
    min_pairs: int
    min_probes: int

    def module(self):
        return importlib.import_module(self.data)


SETS = [_Set("bench._paraphrase_blind4", "bench.bench_paraphrase_blind4", "ROUND4", ("blind4-A", "blind4-B"), 600, 250),
        _Set("bench._paraphrase_blind5", "bench.bench_paraphrase_blind5", "ROUND5", ("blind5-A", "blind5-B"), 700, 220),
        _Set("bench._paraphrase_blind6", "bench.bench_paraphrase_blind6", "ROUND6", ("blind6-A", "blind6-B"), 600, 200),
        _Set("bench._paraphrase_blind7", "bench.bench_paraphrase_blind7", "ROUND7", ("blind7-A", "blind7-B"), 700, 280)]
by_round = pytest.mark.parametrize("blind", SETS, ids=lambda s: s.halves[0][:-2])


def _norm(text: str) -> str:
    return re.sub(r"[\s\-_]+", " ", text.lower()).strip()


@by_round
def test_the_set_is_big_enough_covers_every_scene_and_every_tag_is_known(blind):
    m = blind.module()
    pairs, probes = m.blind_pairs(), m.blind_probes()
    assert len(pairs) >= blind.min_pairs and len(probes) >= blind.min_probes
    assert {p.kind for p in pairs} == set(m.PAIR_KINDS) and {p.kind for p in probes} == set(m.PROBE_KINDS)
    assert {p.scene for p in pairs} == {p.scene for p in probes} == set(SCENES) == set(m.SCENE_LABELS)


@by_round
def test_every_intended_class_is_a_class_of_its_scene(blind):
    m = blind.module()
    assert not [p for p in m.blind_pairs() if p.intended_class not in m.SCENE_LABELS[p.scene]]


@by_round
def test_no_probe_is_a_present_class(blind):
    m = blind.module()
    assert not [p for p in m.blind_probes() if _norm(p.query) in {_norm(c) for c in m.SCENE_LABELS[p.scene]}]


@by_round
def test_each_query_is_asked_once_per_scene(blind):
    m = blind.module()
    keys = Counter((r.scene, r.query.lower()) for r in [*m.blind_pairs(), *m.blind_probes()])
    assert not [k for k, n in keys.items() if n > 1]


@by_round
def test_kinds_are_spread_over_the_classes(blind):
    # not only famous classes: most classes of every scene are asked for, and by more than one kind
    m = blind.module()
    pairs = m.blind_pairs()
    for scene, labels in m.SCENE_LABELS.items():
        kinds = {c: {p.kind for p in pairs if p.scene == scene and p.intended_class == c} for c in labels}
        assert sum(bool(k) for k in kinds.values()) >= 0.8 * len(labels), scene
        assert sum(len(k) >= 2 for k in kinds.values()) >= 0.6 * len(labels), scene


@by_round
def test_scene_labels_are_the_simulator_and_coco_classes(blind):
    from mapper.segment import COCO_CLASSES
    from mapper.sim import make_scene

    labels = blind.module().SCENE_LABELS
    for scene in SCENES[:-1]:
        assert labels[scene] == tuple(dict.fromkeys(o.label for o in make_scene(scene).objects)), scene
    assert labels["coco"] == tuple(COCO_CLASSES) and len(COCO_CLASSES) == 80


@by_round
def test_halves_are_fixed_by_the_text_and_balanced(blind):
    m = blind.module()
    a, b = blind.halves
    assert m.half_of("office", "rucksack") == m.half_of("office", "rucksack")
    assert {m.half_of("coco", q) for q in ("bike", "doggo", "telly", "brolly", "sofa", "fridge")} == {a, b}
    for rows in (m.blind_pairs(), m.blind_probes()):
        halves = Counter(m.half_of(r.scene, r.query) for r in rows)
        assert set(halves) == {a, b} and min(halves.values()) >= 0.45 * len(rows)
        for scene in SCENES:
            per = Counter(m.half_of(r.scene, r.query) for r in rows if r.scene == scene)
            assert min(per[a], per[b]) >= 0.3 * sum(per.values()), scene


@by_round
def test_the_runner_marks_halves_and_counts_queries_of_earlier_sets(blind):
    from bench.bench_paraphrase_blind import blind_queries, mark_seen

    m = blind.module()
    spec = getattr(importlib.import_module(blind.runner), blind.spec)
    rows = blind_queries(spec)
    assert len(rows) == len(m.blind_pairs()) + len(m.blind_probes())
    assert {r["half"] for r in rows} == set(spec.halves) == set(blind.halves)
    n_seen = mark_seen(rows, spec)
    assert 0 <= n_seen < len(rows) and n_seen == sum(r["seen"] for r in rows)


def test_round5_keeps_loan_words_to_about_a_fifth_and_only_variants_spell_a_label():
    # round 4 had a third of loan words; round 5 keeps them to about a fifth. Only a variant (case, hyphen,
    # spacing) may be a label of its scene spelled another way; no query is a label as it stands.
    from bench._paraphrase_blind5 import SCENE_LABELS, blind_pairs

    pairs = blind_pairs()
    share = sum(p.kind == "loanword" for p in pairs) / len(pairs)
    assert 0.15 <= share <= 0.25
    labels = {s: {_norm(c) for c in cs} for s, cs in SCENE_LABELS.items()}
    assert not [p for p in pairs if p.kind != "variant" and _norm(p.query) in labels[p.scene]]
    assert not [p for p in pairs if p.query in SCENE_LABELS[p.scene]]


def test_round5_has_probes_of_every_kind_in_every_scene():
    from bench._paraphrase_blind5 import PROBE_KINDS, blind_probes

    probes = blind_probes()
    for scene in SCENES:
        assert {p.kind for p in probes if p.scene == scene} == set(PROBE_KINDS), scene


def test_round6_keeps_loan_words_to_about_a_quarter_has_every_probe_kind_and_only_variants_spell_a_label():
    from bench._paraphrase_blind6 import PROBE_KINDS, SCENE_LABELS, blind_pairs, blind_probes

    pairs, probes = blind_pairs(), blind_probes()
    assert 0.2 <= sum(p.kind == "loanword" for p in pairs) / len(pairs) <= 0.3
    labels = {s: {_norm(c) for c in cs} for s, cs in SCENE_LABELS.items()}
    assert not [p for p in pairs if p.kind != "variant" and _norm(p.query) in labels[p.scene]]
    for scene in SCENES:
        assert {p.kind for p in probes if p.scene == scene} == set(PROBE_KINDS), scene


def test_round8_is_a_fifth_descriptions_and_keeps_repeats_of_earlier_sets_few():
    from bench._paraphrase_blind7 import blind_pairs
    from bench.bench_paraphrase_blind import blind_queries, mark_seen
    from bench.bench_paraphrase_blind7 import ROUND7

    pairs = blind_pairs()
    assert 0.15 <= sum(p.kind == "description" for p in pairs) / len(pairs) <= 0.25
    rows = blind_queries(ROUND7)
    assert mark_seen(rows, ROUND7) <= 0.05 * len(rows)
