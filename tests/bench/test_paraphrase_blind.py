"""The blind paraphrase set (bench/_paraphrase_blind.py) is usable as a held-back benchmark: big enough, every
intended class is a class of its scene, and no absent probe names a class that is present."""
from __future__ import annotations

import re
from collections import Counter

from bench._paraphrase_blind import (PAIR_KINDS, PROBE_KINDS, SCENE_LABELS, blind_pairs, blind_probes, half_of)


def _norm(text: str) -> str:
    return re.sub(r"[\s\-_]+", " ", text.lower()).strip()


def test_the_set_is_big_enough_and_every_tag_is_known():
    pairs, probes = blind_pairs(), blind_probes()
    assert len(pairs) >= 320 and len(probes) >= 160
    assert {p.kind for p in pairs} <= set(PAIR_KINDS) and {p.kind for p in probes} <= set(PROBE_KINDS)
    assert {p.scene for p in pairs} == {p.scene for p in probes} == set(SCENE_LABELS)


def test_every_intended_class_is_a_class_of_its_scene():
    wrong = [p for p in blind_pairs() if p.intended_class not in SCENE_LABELS[p.scene]]
    assert not wrong


def test_no_probe_names_a_present_class():
    present = [p for p in blind_probes() if _norm(p.query) in {_norm(c) for c in SCENE_LABELS[p.scene]}]
    assert not present


def test_each_query_is_asked_once_per_scene():
    # case only: "white board" and "white-board" are different things to type, both asked on purpose
    keys = Counter((r.scene, r.query.lower()) for r in [*blind_pairs(), *blind_probes()])
    assert not [k for k, n in keys.items() if n > 1]


def test_scene_labels_are_the_simulator_and_coco_classes():
    from mapper.segment import COCO_CLASSES
    from mapper.sim import make_scene

    for scene in ("office", "living", "bedroom"):
        assert set(SCENE_LABELS[scene]) == {o.label for o in make_scene(scene).objects}, scene
    assert SCENE_LABELS["coco"] == tuple(COCO_CLASSES) and len(COCO_CLASSES) == 80


def test_halves_are_fixed_by_the_text_and_both_are_sizeable():
    pairs = blind_pairs()
    assert half_of("office", "rucksack") == half_of("office", "rucksack")
    halves = Counter(half_of(p.scene, p.query) for p in pairs)
    assert set(halves) == {"blind-A", "blind-B"} and min(halves.values()) >= 0.4 * len(pairs)
