"""The annotations backend: detections from simulator instance masks, and the prompt matching rule."""
from __future__ import annotations

import numpy as np
import pytest

from mapper._errors import InputError
from mapper.segment import AnnotationsSegmenter, Detection, LabelMatcher, Segmenter, make_segmenter

H, W = 24, 32


@pytest.fixture(scope="module")
def minilm():
    from mapper.embed import MiniLMEmbedder

    return MiniLMEmbedder()


def _scene(labels_by_id: dict[int, str], tiny: int | None = None):
    """Instances: id k fills a 4-column band starting at column 4 (k - 1); `tiny` gets 3 pixels only."""
    inst = np.zeros((H, W), np.uint16)
    for k in labels_by_id:
        if k == tiny:
            inst[0, 30:33] = k
        else:
            inst[4:20, 4 * (k - 1):4 * (k - 1) + 4] = k
    rgb = np.zeros((H, W, 3), np.uint8)
    return rgb, inst, dict(labels_by_id)


def _labels(dets):
    return sorted(d.label for d in dets)


def test_one_detection_per_present_instance():
    rgb, inst, labels = _scene({1: "office chair", 2: "sofa", 3: "table", 5: "lamp"}, tiny=5)
    inst[10, 20] = 7                          # an id with no label, below min_pixels
    inst[0:5, 24:29] = 8                      # an id with no label, 25 pixels
    seg = AnnotationsSegmenter(min_pixels=20)
    assert isinstance(seg, Segmenter) and seg.name == "annotations"
    dets = seg.segment(rgb, instances=inst, labels=labels)
    assert [d.instance_id for d in dets] == [1, 2, 3, 8]         # 0 = none, 5 and 7 too small
    assert [d.label for d in dets] == ["office chair", "sofa", "table", "object 8"]
    d = dets[1]
    assert isinstance(d, Detection) and d.score == 1.0 and d.mask.shape == (H, W) and d.mask.dtype == bool
    np.testing.assert_array_equal(d.mask, inst == 2)
    np.testing.assert_array_equal(d.box_xyxy, [3.5, 3.5, 7.5, 19.5])     # cols 4..7, rows 4..19, edges
    assert d.pixel_count == 64
    # Labels given with string keys (as JSON decodes them) work too.
    assert _labels(seg.segment(rgb, instances=inst, labels={"2": "sofa"})) == ["object 1", "object 3", "object 8",
                                                                            "sofa"]


def test_prompts_match_by_meaning(minilm):
    rgb, inst, labels = _scene({1: "office chair", 2: "sofa", 3: "table", 4: "potted plant"})
    seg = AnnotationsSegmenter(embedder=minilm)
    assert _labels(seg.segment(rgb, instances=inst, labels=labels, prompts=["swivel chair"])) == ["office chair"]
    assert _labels(seg.segment(rgb, instances=inst, labels=labels, prompts=["couch"])) == ["sofa"]
    assert _labels(seg.segment(rgb, instances=inst, labels=labels, prompts=["The Sofa"])) == ["sofa"]
    assert seg.segment(rgb, instances=inst, labels=labels, prompts=["giraffe"]) == []
    assert seg.segment(rgb, instances=inst, labels=labels, prompts=["spaceship"]) == []
    assert _labels(seg.segment(rgb, instances=inst, labels=labels, prompts=["couch", "plant pot"])) == [
        "potted plant", "sofa"]
    assert seg.segment(rgb, instances=inst, labels=labels, prompts=[]) == []


def test_exact_label_wins_over_its_relatives(minilm):
    rgb, inst, labels = _scene({1: "office chair", 2: "chair", 3: "sofa", 4: "armchair"})
    seg = AnnotationsSegmenter(embedder=minilm)
    assert _labels(seg.segment(rgb, instances=inst, labels=labels, prompts=["office chair"])) == ["office chair"]
    # No exact label: the best one's family (chair ~ office chair 0.87), not the merely related (armchair, sofa).
    assert _labels(seg.segment(rgb, instances=inst, labels=labels, prompts=["swivel chair"])) == ["chair",
                                                                                                  "office chair"]


class TableEmbedder:
    """Hand-made unit vectors, so the thresholds of the rule are tested exactly."""

    name, dim = "table", 3

    def __init__(self, vectors):
        self.vectors = {k: np.asarray(v, np.float32) / np.linalg.norm(v) for k, v in vectors.items()}
        self.calls = 0

    def embed(self, texts):
        self.calls += 1
        return np.stack([self.vectors[t] for t in texts])


def _vec(angle_deg, z=0.0):
    a = np.deg2rad(angle_deg)
    return [np.cos(a), np.sin(a), z]


def test_matching_rule_thresholds_exactly():
    # cos(prompt, label) = cos of the angle between them.
    emb = TableEmbedder({"query": _vec(0), "a": _vec(50), "b": _vec(60), "c": _vec(-70), "d": _vec(120)})
    m = LabelMatcher(emb, match_threshold=0.55, family_threshold=0.80)
    r = m.match("query", ["a", "b", "c", "d", "a"])
    # s(a) = 0.643 best, s(b) = 0.5 < 0.55 out; s(c) = 0.342 out; s(d) < 0.
    assert r.rule == "semantic" and r.labels == ("a",) and r.best_score == pytest.approx(np.cos(np.deg2rad(50)))
    # b above the match threshold and within the family (cos(a, b) = cos 10 deg) joins; c above the threshold but far
    # from a (cos 120 deg) does not.
    r = LabelMatcher(emb, match_threshold=0.3, family_threshold=0.8).match("query", ["a", "b", "c"])
    assert r.labels == ("a", "b")
    assert set(r.scores) == {"a", "b", "c"}
    r = LabelMatcher(emb, match_threshold=0.3, family_threshold=-1.0).match("query", ["a", "b", "c"])
    assert r.labels == ("a", "b", "c")                                   # best first
    r = LabelMatcher(emb, match_threshold=0.7).match("query", ["a", "b"])
    assert r.rule == "none" and r.labels == ()
    # Exact (normalised) equality never consults the embedder.
    calls = emb.calls
    assert LabelMatcher(emb).match(" A.", ["a", "b"]).rule == "exact" and emb.calls == calls
    # Label embeddings are cached across frames.
    m.match("query", ["a", "b"])
    calls = emb.calls
    m.match("query", ["b", "a"])
    assert emb.calls == calls



def test_head_noun_backoff_only_when_the_whole_prompt_matches_nothing():
    from mapper.segment._annotations import head_noun

    assert head_noun("Throw pillow") == "pillow"
    assert head_noun("cup of coffee") == "cup"
    assert head_noun("the chair next to the desk") == "chair"
    assert head_noun("sofa") == "sofa"
    emb = TableEmbedder({"throw pillow": _vec(120), "pillow": _vec(0), "cushion": _vec(30), "sports bag": _vec(200),
                         "bag": _vec(10), "backpack": _vec(-60), "fire truck": _vec(90), "truck": _vec(100)})
    m = LabelMatcher(emb, match_threshold=0.55)
    r = m.match("throw pillow", ["cushion", "backpack"])
    assert r.labels == ("cushion",) and "head noun 'pillow'" in r.rule
    # The whole prompt matched: no back-off, even though its head noun would find more.
    r = m.match("sports bag", ["sports bag", "backpack"])
    assert r.labels == ("sports bag",) and r.rule == "exact"
    # The head noun matches nothing either: no match, and the full prompt's scores are reported.
    r = m.match("fire truck", ["cushion", "backpack"])
    assert r.labels == () and r.rule == "none"


def test_head_noun_backoff_with_minilm(minilm):
    m = LabelMatcher(minilm, match_threshold=0.45)
    assert m.match("throw pillow", ["cushion", "sofa", "armchair", "vase"]).labels == ("cushion",)
    assert m.match("fire truck", ["tv", "bookshelf", "plant", "sofa"]).labels == ()

def test_without_embedder_only_exact_labels_match():
    rgb, inst, labels = _scene({1: "office chair", 2: "sofa"})
    seg = AnnotationsSegmenter()
    assert _labels(seg.segment(rgb, instances=inst, labels=labels, prompts=["Office-Chair"])) == ["office chair"]
    assert seg.segment(rgb, instances=inst, labels=labels, prompts=["couch"]) == []


def test_bad_inputs_are_clear_errors():
    rgb, inst, labels = _scene({1: "sofa"})
    seg = AnnotationsSegmenter()
    with pytest.raises(InputError, match="instance"):
        seg.segment(rgb, labels=labels)
    with pytest.raises(InputError, match="instances"):
        seg.segment(rgb, instances=inst[:, :10], labels=labels)
    with pytest.raises(InputError, match="rgb"):
        seg.segment(rgb.astype(np.float32), instances=inst, labels=labels)
    with pytest.raises(InputError, match="min_pixels"):
        AnnotationsSegmenter(min_pixels=0)


def test_make_segmenter_annotations_and_none(minilm):
    seg = make_segmenter("annotations", {"min_pixels": 70, "annotations": {"match_threshold": 0.9}}, embedder=minilm)
    assert seg.min_pixels == 70 and seg.matcher.match_threshold == 0.9 and seg.matcher.embedder is minilm
    rgb, inst, labels = _scene({1: "sofa"})
    assert seg.segment(rgb, instances=inst, labels=labels) == []        # 64 px < 70
    # The build's own keys in [segment] pass through.
    assert make_segmenter("annotations", {"segmenter": "annotations", "embedder": "minilm", "min_pixels": 5}).min_pixels == 5
    none = make_segmenter("none", None)
    assert none.name == "none" and none.segment(rgb, instances=inst, labels=labels) == []
    with pytest.raises(InputError, match="unknown segmenter 'sam'"):
        make_segmenter("sam", None)
    with pytest.raises(InputError, match=r"unknown key 'min_pixel'"):
        make_segmenter("annotations", {"min_pixel": 3})
    with pytest.raises(InputError, match=r"\[segment.annotations\] min_pixels: expected an integer"):
        make_segmenter("annotations", {"annotations": {"min_pixels": "many"}})
    with pytest.raises(InputError, match="vocabulary"):
        make_segmenter("grounded", {"grounded": {"detector": "x.onnx", "tokenizer": "v.txt"}})
    with pytest.raises(InputError, match="detector.*not set"):
        make_segmenter("grounded", {"grounded": {"vocabulary": ["chair"]}})
