"""The class step of the real engine on simulated maps (issue 16), the reply fields it adds, and eval's blame."""
from __future__ import annotations

import json
from importlib import resources

import numpy as np
import pytest

from ._oracle_map import build_oracle_map


@pytest.fixture(scope="module")
def office_engine(office_map):
    from queryd import QueryEngine

    eng = QueryEngine.from_map_dir(office_map, plan=False)
    yield eng
    eng.close()


@pytest.fixture(scope="module")
def bedroom_engine(tmp_path_factory, embedder):
    from queryd import QueryEngine

    path = build_oracle_map(tmp_path_factory.mktemp("maps") / "bedroom", scene="bedroom", embedder=embedder)
    eng = QueryEngine.from_map_dir(path, plan=False)
    yield eng
    eng.close()


def _labels(loc):
    return {h.label for h in loc.objects}


def test_knapsack_and_rucksack_find_the_backpack(office_engine, bedroom_engine):
    for eng in (office_engine, bedroom_engine):
        for q in ("knapsack", "rucksack"):
            loc = eng.localize(q)
            assert loc.verdict == "matched" and loc.matched_class == "backpack", q
            assert _labels(loc) == {"backpack"}, q


def test_sofa_in_the_office_is_absent_and_says_what_it_understood(office_engine):
    loc = office_engine.localize("sofa")
    assert loc.objects == [] and loc.matched_class is None and loc.verdict == "absent"
    assert loc.concept.name == "sofa" and loc.concept.concept_id.startswith("lvis:")


def test_notebook_computer_is_not_the_tablet(office_engine, bedroom_engine):
    loc = office_engine.localize("notebook computer")
    assert "tablet" not in _labels(loc) and loc.verdict == "absent"
    assert loc.concept.name == "laptop computer"
    assert _labels(bedroom_engine.localize("notebook computer")) == {"laptop"}


def test_a_modifier_does_not_pull_the_query_to_another_object(office_engine):
    assert _labels(office_engine.localize("office desk")) == {"desk"}
    assert _labels(office_engine.localize("the blue office chairs")) == {"office chair"}


def test_unknown_text_still_searches_the_keyframes(office_engine):
    # Not placed by the vocabulary: every keyframe is re-segmented with the text (the open-vocabulary fallback).
    loc = office_engine.localize("zxqv blorp")
    assert loc.verdict == "unknown" and loc.matched_class is None and "segment" in loc.timing_ms


def test_reply_carries_class_match_and_concept_and_validates(office_engine):
    import jsonschema

    from queryd import QueryRequest

    schema = json.loads(resources.files("schemas").joinpath("query_reply.schema.json").read_text())
    absent = office_engine.answer(QueryRequest("sofa", plan=False))
    jsonschema.validate(absent, schema)
    assert absent["matched_class"] is None and absent["objects"] == [] and absent["class_match"] == "absent"
    assert absent["concept"]["name"] == "sofa" and absent["concept"]["rule"] == "exact"
    found = office_engine.answer(QueryRequest("rucksack", plan=False))
    jsonschema.validate(found, schema)
    assert found["matched_class"] == "backpack" and found["class_match"] == "matched" and found["objects"]
    bad = dict(absent, class_match="maybe")
    with pytest.raises(jsonschema.ValidationError):
        jsonschema.validate(bad, schema)


def test_a_map_built_with_class_concepts_uses_them(tmp_path, embedder):
    """The build stores each class's concepts (config "class_concepts"); the engine matches through them."""
    from mapper.vocab import class_concepts_for, packaged_vocabulary
    from mapstore import open_map
    from queryd import QueryEngine

    path = build_oracle_map(tmp_path / "office", scene="office", embedder=embedder, frames=9, keyframe_every=3)
    m = open_map(path)
    stored = class_concepts_for([c.label for c in m.classes], embedder=embedder)
    # Rewrite the map's config the way a build writes it (MapWriter is the only writer: copy through it).
    from mapstore import MapWriter, Splats

    out = tmp_path / "office2"
    with MapWriter.create(out, intrinsics=m.intrinsics, source_log=None) as w:
        for k in m.keyframes:
            w.add_keyframe(frame_index=k.frame_index, stamp_ns=k.stamp_ns, world_from_camera=m.keyframe_pose(k.id),
                           rgb=m.keyframe_rgb(k.id), depth_m=m.keyframe_depth(k.id),
                           instances=m.keyframe_instances(k.id))
        sp = m.splats
        w.set_splats(Splats(means=np.asarray(sp.means), log_scales=np.asarray(sp.log_scales),
                            rotations=np.asarray(sp.rotations), colors=np.asarray(sp.colors),
                            opacities=np.asarray(sp.opacities), object_ids=np.asarray(sp.object_ids)))
        for o in m.objects:
            w.add_object(o)
        labels = [c.label for c in m.classes]
        w.set_classes(labels, embedder.embed(labels), embedder=embedder.name)
        w.set_config({**m.config, "class_concepts": stored})
    assert open_map(out).config["class_concepts"]["vocabulary"] == packaged_vocabulary().version
    eng = QueryEngine.from_map_dir(out, plan=False)
    try:
        assert eng.matcher.class_concepts() == stored["classes"]
        for label in labels:
            assert eng.localize(label).matched_class == label
    finally:
        eng.close()


class _Obj:
    def __init__(self, label, lo, hi):
        self.label, self.bbox_min, self.bbox_max = label, np.asarray(lo, float), np.asarray(hi, float)


def test_eval_blames_the_text_step_or_the_geometry():
    from queryd._eval import blame

    gt_label = {1: "backpack", 2: "tablet"}
    gt_box = {1: (np.zeros(3), np.ones(3)), 2: (np.full(3, 5.0), np.full(3, 6.0))}
    objects = [_Obj("backpack", [0, 0, 0], [1, 1, 1]), _Obj("tablet", [5, 5, 5], [6, 6, 6])]
    assert blame(("backpack",), (1,), objects, gt_label, gt_box, tp=1, returned=1) == ""
    assert blame(("tablet",), (1,), objects, gt_label, gt_box, tp=0, returned=1) == "text"     # wrong class
    assert blame((), (1,), objects, gt_label, gt_box, tp=0, returned=0) == "text"              # no class
    assert blame(("backpack",), (1,), objects, gt_label, gt_box, tp=0, returned=1) == "geometry"  # bad box
