"""mapper.vocab round 8: descriptions read through what things are for (data/uses.tsv): "where we hang our jackets
by the door" is the coat rack, "the box that heats food in two minutes" the microwave."""
from __future__ import annotations

import pytest

from mapper.vocab import ClassMatcher, VocabularyFileError, packaged_vocabulary
from mapper.vocab._lexicon import stem
from mapper.vocab._uses import Uses, cue_stems, packaged_uses

from .test_vocab_round4 import COCO

OPEN_OFFICE = ["desk", "computer monitor", "keyboard", "computer mouse", "office chair", "mug", "cell phone", "stapler",
               "desk lamp", "bottle", "filing cabinet", "bookshelf", "cabinet", "printer", "whiteboard", "water cooler",
               "couch", "rug", "coffee table", "magazine", "potted plant", "trash can", "conference table", "chair",
               "laptop", "notebook", "coat rack", "curtain", "clock", "backpack"]
LIVING = ["sofa", "cushion", "coffee table", "tv stand", "tv", "guitar", "lamp", "plant", "bookshelf", "armchair",
          "side table", "vase", "picture"]
KITCHEN = ["refrigerator", "kitchen cabinet", "countertop", "stove", "towel", "microwave", "toaster oven", "toaster",
           "kettle", "mug", "sink", "bottle", "sponge"]
BEDROOM = ["bed", "pillow", "nightstand", "lamp", "wardrobe", "desk", "chair", "backpack", "laptop", "mirror"]


@pytest.fixture(scope="module")
def embedder():
    from mapper.embed import make_embedder

    return make_embedder("minilm")


def test_content_words_are_stemmed_and_function_words_dropped():
    assert cue_stems("Where I do the washing-up") == {"wash"}
    assert cue_stems("the dishes I boiled") == {"dish", "boil"}
    assert stem("leaves") == "leav" and stem("cup") == "cup"


def test_a_cue_word_few_things_list_weighs_more_than_one_many_list():
    uses = Uses({"office chair": frozenset({"sit", "swivel"}), "stool": frozenset({"sit", "perch"}),
                 "bench": frozenset({"sit", "park"})})
    assert uses.weight["swivel"] > uses.weight["sit"] > 0
    hits = uses.scores({"sit", "swivel"})
    assert [h.noun for h in hits] == ["office chair", "bench", "stool"]
    assert hits[0].words == {"sit", "swivel"} and hits[0].score == pytest.approx(
        uses.weight["sit"] + uses.weight["swivel"])


@pytest.mark.parametrize("body, expected", [("kettle\tboil water\textra\n", "line 2: expected"),
                                            ("kettle\t\n", "line 2: empty noun or no cue words"),
                                            ("kettle\tboil\nkettle\ttea\n", "line 3: 'kettle' is listed twice")])
def test_a_broken_uses_table_is_named(tmp_path, body, expected):
    path = tmp_path / "uses.tsv"
    path.write_text("# header\n" + body, encoding="utf-8")
    with pytest.raises(VocabularyFileError, match=expected) as info:
        Uses.load(path)
    assert str(path) in str(info.value)


def test_the_shipped_table_names_vocabulary_things_with_several_cues_each():
    uses, vocab = packaged_uses(), packaged_vocabulary()
    assert len(uses.cues) >= 500
    assert not [n for n in uses.cues if not vocab.lookup(n)]
    assert sum(len(w) >= 5 for w in uses.cues.values()) >= 0.95 * len(uses.cues)
    # its own name's words are cues too: a description's head says what kind of thing it is
    assert {"wash", "machine"} <= uses.cues["washing machine"]


@pytest.mark.parametrize("labels, text, label", [
    (OPEN_OFFICE, "where we hang our jackets by the door", "coat rack"),
    (OPEN_OFFICE, "the machine with the big upside-down water jug", "water cooler"),
    (KITCHEN, "the box that heats food in two minutes", "microwave"),
    (COCO, "the thing I cut paper with", "scissors"),
])
def test_a_description_finds_the_class_it_says_the_use_of(embedder, labels, text, label):
    m = ClassMatcher(labels, embedder=embedder)
    r = m.match(text)
    assert r.classes[:1] == (label,), (text, r.classes, r.concept)
    # the table is what finds it: without it the description finds nothing
    assert ClassMatcher(labels, embedder=embedder, uses=Uses.empty()).match(text).classes[:1] != (label,)


def test_the_place_of_a_described_thing_is_not_what_it_does(embedder):
    # "next to the keyboard" says where the thing is: the keyboard is not the thing, nor are its cue words read
    m = ClassMatcher(OPEN_OFFICE, embedder=embedder)
    assert m.match("the thing I click with next to the keyboard").classes[:1] == ("computer mouse",)


def test_of_the_classes_a_broad_head_covers_the_clause_picks_the_one_it_describes(embedder):
    # "seat" covers the sofa and the armchair; "for one person", "comfy" are the armchair's
    m = ClassMatcher(LIVING, embedder=embedder)
    assert m.match("the comfy seat for one person").classes[:1] == ("armchair",)
    assert ClassMatcher(LIVING, embedder=embedder, uses=Uses.empty()).match(
        "the comfy seat for one person").classes[:1] == ("sofa",)


def test_a_described_thing_no_class_is_answers_absent_and_names_it(embedder):
    # (a table's size sets its words' weights: other things, each with words of its own, make a real-sized one)
    others = {f"thing {i}": frozenset({f"cue{i}", "store"}) for i in range(300)}
    uses = Uses({"ironing board": frozenset({"iron", "shirt", "crease", "press"}),
                 "wardrobe": frozenset({"cloth", "hang", "store", "shirt"}), "bed": frozenset({"sleep", "lie"}),
                 **others})
    m = ClassMatcher(BEDROOM, embedder=embedder, uses=uses)
    r = m.match("something to iron my shirts on")
    assert r.classes == () and r.verdict == "absent"
    assert (r.concept.name, r.concept.rule) == ("ironing board", "use")
    # one shared word is not enough to say so
    assert uses.scores(cue_stems("something I iron with"))[0].words == {"iron"}
    assert m._used_class(m.resolver.resolve("something I iron with")) is None


def test_a_cue_tie_between_two_classes_answers_neither(embedder):
    others = {f"thing {i}": frozenset({f"cue{i}"}) for i in range(300)}
    tied = Uses({"office chair": frozenset({"sit", "work"}), "desk": frozenset({"sit", "work"}), **others})
    m = ClassMatcher(["desk", "office chair", "lamp"], embedder=embedder, uses=tied)
    assert m._used_class(m.resolver.resolve("what I sit on while I work")) is None
    ahead = Uses({"office chair": frozenset({"sit", "work", "swivel"}), "desk": frozenset({"work"}), **others})
    m = ClassMatcher(["desk", "office chair", "lamp"], embedder=embedder, uses=ahead)
    assert m.match("what I sit on while I work").classes == ("office chair",)


def test_a_natural_thing_before_a_head_makes_the_compound_its_own_kind(embedder):
    # a fruit is a natural object, not a made thing: "fruit basket" is no laundry basket
    m = ClassMatcher(["bed", "laundry basket", "lamp"], embedder=embedder)
    assert m._names_a_thing("fruit") and m._names_a_thing("stone") and not m._names_a_thing("kitchen")
    assert m.match("fruit basket").classes == ()
    assert m.match("wicker laundry basket").classes == ("laundry basket",)
