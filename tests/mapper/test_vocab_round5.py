"""mapper.vocab round 5: WordNet 3.0 glosses and full synonym sets. A description ("the thing I check my reflection
in") finds the class whose glosses read like it; a broad head's clause must bear out the class it covers ("a
machine that makes coffee" is not the printer); a class named in a description's locative clause is not the thing
described; a modifier picks its head's sense ("phone charger" is the device, not WordNet's first sense, a horse)."""
from __future__ import annotations

import importlib.util
from pathlib import Path

import numpy as np
import pytest

from mapper.vocab import ClassMatcher, packaged_hierarchy
from mapper.vocab._bilingual import Bilingual
from mapper.vocab._regional import Regional
from mapper.vocab._matcher import gloss_vectors

from .test_vocab import BEDROOM, LIVING, OFFICE

# A dozen COCO classes: the whole 80 would embed ~1100 glosses (20 s here) for the same behaviour.
COCO = ["person", "horse", "bed", "couch", "suitcase", "backpack", "handbag", "cell phone", "laptop", "tv", "clock",
        "chair", "toilet", "sink"]

ROOT = Path(__file__).resolve().parents[2]


@pytest.fixture(scope="module")
def embedder():
    from mapper.embed import make_embedder

    return make_embedder("minilm")


@pytest.fixture(scope="module")
def matchers(embedder):
    # No FreeDict: the paths under test must work with the shipped data alone; no regional table either, so that
    # WordNet's own paths are what is tested ("loo" and "telly" are regional words as well).
    return {name: ClassMatcher(labels, embedder=embedder, bilingual=Bilingual.empty(), regional=Regional.empty())
            for name, labels in (("office", OFFICE), ("living", LIVING), ("bedroom", BEDROOM), ("coco", COCO))}


def test_packaged_wordnet_ships_glosses_and_full_synonym_sets():
    wn = packaged_hierarchy()
    sofa = wn.senses("sofa")[0]
    assert wn.gloss(sofa) == "an upholstered seat for more than one person"
    assert {"sofa", "couch", "lounge"} <= set(wn.lemmas(sofa))
    assert wn.lemmas(sofa)[0] == "sofa"
    tv = wn.senses("telly")[0]
    assert {"television receiver", "tv set", "telly", "goggle box"} <= set(wn.lemmas(tv))
    # Example sentences are dropped from the gloss; abstract senses ship none (a map holds things).
    assert '"' not in wn.gloss(tv) and wn.gloss(tv).startswith("an electronic device that receives")
    assert wn.gloss(wn.senses("justice")[0]) == ""          # an abstraction
    assert sum(bool(g) for g in wn.glosses) > 40000


def test_descendants_are_the_synsets_whose_ancestors_reach_back():
    wn = packaged_hierarchy()
    sofa = wn.senses("sofa")[0]
    kinds = wn.descendants(sofa, depth=2)
    assert set(wn.senses("divan")) & set(kinds)
    for k, d in kinds.items():
        assert wn.ancestors_reference(k, depth=d).get(sofa) == d
    assert all(sofa in wn.hyper[k] for k, d in kinds.items() if d == 1)


def test_make_vocab_keeps_the_definition_part_of_a_gloss():
    spec = importlib.util.spec_from_file_location("make_vocab", ROOT / "scripts" / "make_vocab.py")
    mv = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mv)
    assert mv.gloss_definition('a kitchen appliance for brewing coffee automatically; "the coffee maker is on"') \
        == "a kitchen appliance for brewing coffee automatically"
    assert mv.gloss_definition("(computer science) an output device that prints") == "an output device that prints"
    lic = mv.wordnet_license(Path("/usr/share/wordnet")) if Path("/usr/share/wordnet/data.noun").is_file() else None
    shipped = (ROOT / "mapper" / "vocab" / "data" / "WORDNET_LICENSE.md").read_text()
    assert "WordNet 3.0 Copyright 2006 by Princeton University" in shipped
    if lic is not None:
        assert lic == shipped


@pytest.mark.parametrize("scene,text,label", [
    ("bedroom", "the thing I check my reflection in", "mirror"),
    ("office", "where the books are kept", "bookshelf"),
    ("bedroom", "where I hang my clothes", "wardrobe"),
    ("coco", "something to sleep on", "bed"),
])
def test_a_description_finds_the_class_its_glosses_describe(matchers, scene, text, label):
    m = matchers[scene].match(text)
    assert m.verdict == "matched" and m.classes[0] == label, (text, m.verdict, m.classes)


def test_a_broad_head_takes_the_kind_its_clause_fits(matchers):
    m = matchers["living"].match("the single seat with arms")
    assert m.classes[0] == "armchair"          # "seat" covers the sofa too: the clause's "arms" is the armchair's
    m = matchers["living"].match("the long seat for three people")
    assert m.classes[0] == "sofa"


@pytest.mark.parametrize("scene,text", [
    ("office", "a machine that makes coffee"),   # "machine" covers the printer; coffee is no part of it
    ("office", "the furniture you sleep on"),
    ("living", "a device for washing dishes"),
])
def test_a_description_of_an_absent_thing_answers_empty(matchers, scene, text):
    m = matchers[scene].match(text)
    assert m.verdict != "matched", (text, m.classes)
    assert not m.classes


def test_the_bedroom_bed_is_still_the_furniture_you_sleep_on(matchers):
    assert matchers["bedroom"].match("the furniture you sleep on").classes[0] == "bed"


def test_a_class_named_where_the_thing_is_is_not_the_thing(matchers):
    m = matchers["living"].match("the soft square thing on the couch")
    assert m.verdict == "matched" and m.classes[0] == "cushion"
    # ... but a question about a class names it, and a compound's own head is the thing.
    assert matchers["office"].match("where's the water bottle?").classes[0] == "water bottle"
    assert matchers["coco"].match("carry-on suitcase").classes[0] == "suitcase"


def test_a_modifier_picks_its_heads_sense(matchers):
    # WordNet's first "charger" is a horse; the phone's is the battery charger, which the map does not hold.
    m = matchers["coco"].match("phone charger")
    assert m.verdict != "matched", m.classes
    assert matchers["coco"].match("horse").classes[0] == "horse"


@pytest.mark.parametrize("text", ["settee", "davenport", "couch", "lounge", "divan"])
def test_wordnet_synonyms_and_kinds_find_the_sofa(matchers, text):
    m = matchers["living"].match(text)
    assert m.verdict == "matched" and m.classes[0] == "sofa", (text, m.classes)


def test_a_word_whose_gloss_names_a_class_as_its_genus_finds_it(matchers):
    # WordNet files "loo" (water closet) under the toilet *room*; its gloss says "a toilet that is connected to a
    # sewer": the fixture, a class here.
    m = matchers["coco"].match("loo")
    assert m.verdict == "matched" and m.classes == ("toilet",) and m.concept.rule == "wordnet-gloss"
    # A genus that is no class's own name ("stool": "a simple seat ...") finds nothing through this path.
    assert matchers["office"].match("loo").verdict != "matched"


def test_telly_is_a_wordnet_synonym_of_the_tv(matchers):
    m = matchers["living"].match("telly")
    assert m.classes[0] == "tv" and "wordnet-synonym" in m.concept.rule


class _CountingEmbedder:
    """The default embedder, counting the texts it is asked to embed."""

    def __init__(self, inner):
        self.inner, self.name, self.dim, self.texts = inner, "counting-" + inner.name, inner.dim, 0

    def embed(self, texts):
        self.texts += len(texts)
        return self.inner.embed(texts)


def test_class_glosses_are_embedded_once_per_process(embedder):
    spy = _CountingEmbedder(embedder)
    labels = ["mirror", "bed", "wardrobe"]
    a = ClassMatcher(labels, embedder=spy, bilingual=Bilingual.empty())
    before = spy.texts
    n = a.prepare_glosses()
    assert n > 3 and spy.texts - before == n          # every gloss embedded, once
    after_first = spy.texts
    b = ClassMatcher(labels, embedder=spy, bilingual=Bilingual.empty())
    built = spy.texts
    assert b.prepare_glosses() == n and spy.texts == built   # a second matcher reuses them
    assert built - after_first > 0                             # (its own class names it does embed)
    v = gloss_vectors(spy, [g for _, _, g in a.gloss_texts()[:2]])
    assert v.shape == (2, embedder.dim) and np.allclose(np.linalg.norm(v, axis=1), 1.0, atol=1e-3)


def test_a_hierarchy_file_without_glosses_is_refused_by_name(tmp_path):
    import gzip
    import json

    from mapper.vocab import VocabularyFileError
    from mapper.vocab._wordnet import NounHierarchy

    old = {"format": "goslam-wordnet", "version": 1, "names": ["entity"], "hyper": [[]], "senses": {"entity": [0]},
           "concept": {}}
    path = tmp_path / "wordnet.json.gz"
    path.write_bytes(gzip.compress(json.dumps(old).encode()))
    with pytest.raises(VocabularyFileError, match="wordnet.json.gz.*gloss"):
        NounHierarchy.load(path)
    path.write_bytes(gzip.compress(json.dumps({**old, "gloss": ["a", "b"]}).encode()))
    with pytest.raises(VocabularyFileError, match="2 glosses for 1 synsets"):
        NounHierarchy.load(path)
