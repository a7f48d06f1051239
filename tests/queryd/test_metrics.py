import numpy as np
import pytest

from queryd._eval import baseline2_boxes, box_iou, load_queries, score_query


def box(lo, hi):
    return (np.asarray(lo, float), np.asarray(hi, float))


def test_box_iou_known_values():
    assert box_iou([0, 0, 0], [1, 1, 1], [0, 0, 0], [1, 1, 1]) == pytest.approx(1.0)
    assert box_iou([0, 0, 0], [2, 1, 1], [1, 0, 0], [3, 1, 1]) == pytest.approx(1 / 3)
    assert box_iou([0, 0, 0], [1, 1, 1], [2, 2, 2], [3, 3, 3]) == 0.0


def test_greedy_matching_counts_each_target_once():
    t1, t2 = box([0, 0, 0], [1, 1, 1]), box([5, 0, 0], [6, 1, 1])
    # two returned boxes both on target 1: one TP, one FP; target 2 missed
    r = [box([0, 0, 0], [1, 1, 1]), box([0.1, 0, 0], [1.1, 1, 1])]
    tp, p, rec, iou = score_query(r, [t1, t2])
    assert tp == 1 and p == pytest.approx(0.5) and rec == pytest.approx(0.5)
    assert iou == pytest.approx((1.0 + 0.0) / 2)


def test_iou_threshold_is_a_quarter():
    t = box([0, 0, 0], [1, 1, 1])
    assert score_query([box([0.5, 0, 0], [1.5, 1, 1])], [t])[0] == 1     # IoU 1/3
    assert score_query([box([0.8, 0, 0], [1.8, 1, 1])], [t])[0] == 0     # IoU 0.11


def test_nothing_returned_scores_zero():
    assert score_query([], [box([0, 0, 0], [1, 1, 1])]) == (0, 0.0, 0.0, 0.0)


class GT:
    def __init__(self, id, label):
        self.id, self.label = id, label


def test_default_queries_one_per_label(tmp_path):
    gt = [GT(1, "chair"), GT(2, "chair"), GT(3, "sofa")]
    qs = load_queries(None, gt)
    assert [(q.text, q.targets) for q in qs] == [("chair", (1, 2)), ("sofa", (3,))]


def test_query_file_with_unknown_target_is_refused(tmp_path):
    p = tmp_path / "q.json"
    p.write_text('[{"text": "chair", "targets": [99]}]')
    with pytest.raises(Exception, match="unknown ground-truth ids"):
        load_queries(p, [GT(1, "chair")])


def test_baseline2_needs_the_label_in_the_words():
    class O:
        def __init__(self, label):
            self.label, self.bbox_min, self.bbox_max = label, np.zeros(3), np.ones(3)
    objs = [O("office chair"), O("sofa")]
    assert len(baseline2_boxes(objs, "office chair")) == 1
    assert len(baseline2_boxes(objs, "the grey sofa")) == 1
    assert baseline2_boxes(objs, "couch") == []
    assert baseline2_boxes(objs, "chair") == []
