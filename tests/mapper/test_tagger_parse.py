"""parse_labels: whatever a chat model answers -> clean, de-duplicated labels; and the vocabulary tagger."""
from __future__ import annotations

import numpy as np
import pytest

from mapper._errors import InputError
from mapper.segment import VocabularyTagger, parse_labels


@pytest.mark.parametrize("reply,labels", [
    ('["chair", "table", "lamp"]', ["chair", "table", "lamp"]),
    ('```json\n["Office Chair", "potted_plant"]\n```', ["office chair", "potted plant"]),
    ('Sure! Here is the list:\n```\n["sofa", "tv"]\n```\nLet me know if you need more.', ["sofa", "tv"]),
    ('I can see these objects: ["desk", "monitor", "keyboard"]. Hope this helps!', ["desk", "monitor", "keyboard"]),
    ('{"objects": ["bed", "nightstand", "bed"]}', ["bed", "nightstand"]),
    ('{"count": 2, "items": [{"label": "fridge"}, {"name": "oven"}]}', ["fridge", "oven"]),
    ('{"result": {"note": "x"}, "labels": "cup, bowl and plate"}', ["cup", "bowl", "plate"]),
    ("chair, table, a lamp and the rug", ["chair", "table", "lamp", "rug"]),
    ("Objects in view:\n- Chair\n- Table.\n2. bookshelf\n* Chair", ["chair", "table", "bookshelf"]),
    ('[1] see note\n["window"]', ["window"]),                     # a non-label JSON value first
    ("[]", []),
    ("", []),
    ("I'm sorry, I cannot identify any objects in this picture.", []),
    ('["a very long description of a thing that is not a label at all", "door"]', ["door"]),
])
def test_parse_labels(reply, labels):
    assert parse_labels(reply) == labels


def test_parse_labels_limits_count():
    reply = "[" + ", ".join(f'"thing {i}"' for i in range(50)) + "]"
    assert parse_labels(reply, max_labels=5) == [f"thing {i}" for i in range(5)]


def test_vocabulary_tagger():
    t = VocabularyTagger(["Chair", "chair", " sofa ", "potted_plant"])
    assert t.tag(np.zeros((4, 4, 3), np.uint8)) == ["chair", "sofa", "potted plant"]
    t.check()
    with pytest.raises(InputError, match="empty"):
        VocabularyTagger([])
    with pytest.raises(InputError, match="single string"):
        VocabularyTagger("chair")


def test_parse_labels_plain_text_with_a_lead_in():
    assert parse_labels("Here are the objects I can see: chair, table and lamp.") == ["chair", "table", "lamp"]
