"""bench_clutter's scoring pieces: the per-target greedy match agrees with the contract's scorer, the absent probes
name nothing in their rooms, and the failure reasons name what a user would see wrong with a box."""
from __future__ import annotations

from types import SimpleNamespace

import numpy as np

from bench.bench_clutter import ABSENT, greedy_matches, reason, size_class
from queryd._eval import IOU_TP, box_iou, score_query


def _box(lo, hi):
    return np.asarray(lo, float), np.asarray(hi, float)


def test_greedy_matches_give_the_contract_true_positives():
    rng = np.random.default_rng(3)
    for _ in range(50):
        targets = [_box(c, c + rng.uniform(0.1, 0.6, 3)) for c in rng.uniform(0, 2, (int(rng.integers(1, 5)), 3))]
        returned = [(lo + rng.normal(0, 0.1, 3), hi + rng.normal(0, 0.1, 3)) for lo, hi in targets]
        returned += [_box(c, c + 0.3) for c in rng.uniform(0, 2, (int(rng.integers(0, 3)), 3))]
        ious = np.array([[box_iou(*r, *t) for t in targets] for r in returned])
        tp = score_query(returned, targets)[0]
        matched = greedy_matches(ious, IOU_TP)
        assert len(matched) == tp and len(set(matched.values())) == tp
        assert all(ious[i, j] >= IOU_TP for j, i in matched.items())


def test_absent_probes_name_nothing_in_their_room():
    from mapper.sim import make_scene

    for scene, probes in ABSENT.items():
        labels = set(make_scene(scene).labels.values())
        assert len(probes) == 5 and not labels & set(probes), scene


def _gt(i, label, lo, hi):
    return SimpleNamespace(id=i, label=label, min=np.asarray(lo, float), max=np.asarray(hi, float))


def _obj(lo, hi):
    return SimpleNamespace(bbox_min=np.asarray(lo, float), bbox_max=np.asarray(hi, float))


def test_reasons_name_the_kind_of_failure():
    fridge = _gt(1, "refrigerator", (0, 0, 0), (0.8, 0.7, 1.95))
    cabinet = _gt(2, "kitchen cabinet", (0.8, 0, 0), (1.4, 0.6, 0.86))
    mug = _gt(3, "mug", (2, 2, 0.9), (2.08, 2.08, 1.0))
    gt = [fridge, cabinet, mug]
    top_cut = _box((0, 0, 0), (0.8, 0.7, 0.9))
    assert reason(fridge, [top_cut], [_obj(*top_cut)], gt, small=False) == "seen in part (top missing)"
    face = _box((0, 0.6, 0), (0.8, 0.7, 1.95))
    assert reason(fridge, [face], [_obj(*face)], gt, small=False) == "seen in part (one face, depth missing)"
    both = _box((0, 0, 0), (1.4, 0.7, 1.95))
    assert reason(cabinet, [both], [_obj(*both)], gt, small=False).startswith("merged with neighbour (refrigerator")
    assert reason(mug, [], [_obj(*top_cut)], gt, small=True).startswith("too small")
    assert reason(cabinet, [], [_obj(cabinet.min, cabinet.max)], gt, small=False) == "not returned (query)"
    assert size_class(0.11) == "small" and size_class(0.5) == "medium" and size_class(1.95) == "large"
