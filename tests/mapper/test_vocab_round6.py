"""mapper.vocab round 6: foreign words read more fully through the dictionaries. A foreign article marks a foreign
phrase and is dropped ("het kussen"); a word English knows only as a rare noun naming nothing in the map ("lit") is
read as the foreign word it also is; of a word's translations, the one naming a class best answers, not the first
that names any; a foreign compound the dictionaries lack whole is read from its words ("mesa de cafe" is a coffee
table, "computer portatile" a laptop). The dictionaries here are small hand-made ones: the paths must not need
FreeDict."""
from __future__ import annotations

import pytest

from mapper.vocab import ClassMatcher
from mapper.vocab._bilingual import Bilingual

from .test_vocab import BEDROOM, LIVING, OFFICE

TRAVEL = ["person", "suitcase", "backpack", "bench", "umbrella"]


@pytest.fixture(scope="module")
def embedder():
    from mapper.embed import make_embedder

    return make_embedder("minilm")


@pytest.fixture(scope="module")
def dictionary():
    # Headwords as FreeDict lists them: slang and rare senses may come first ("reistas", Dutch for a travel bag, is
    # given a slang sense first here, as FreeDict gives "Koffer").
    return Bilingual({"kussen": ["kiss", "cushion", "pillow"], "lit": ["bed"], "reistas": ["dumbass", "suitcase"],
                      "mesa": ["table", "bench"], "cafe": ["coffee", "cafe"], "cama": ["bed"],
                      "matrimonio": ["marriage"], "portatile": ["portable"], "cartridge": ["lamp"],
                      "lamp": ["plant"]}, languages=("test",))


@pytest.fixture(scope="module")
def scenes(embedder, dictionary):
    return {name: ClassMatcher(labels, embedder=embedder, bilingual=dictionary)
            for name, labels in (("office", OFFICE), ("living", LIVING), ("bedroom", BEDROOM), ("travel", TRAVEL))}


def test_a_foreign_article_is_dropped_before_the_dictionary(scenes):
    m = scenes["bedroom"].match("het kussen")
    assert m.verdict == "matched" and m.classes[0] == "pillow"
    assert m.concept.rule == "translation"


def test_a_rare_english_noun_naming_nothing_here_is_read_as_a_foreign_word(scenes):
    # "lit" is WordNet's literature, no thing of the bedroom; French for bed.
    m = scenes["bedroom"].match("lit")
    assert m.verdict == "matched" and m.classes == ("bed",) and m.concept.rule == "translation"


def test_a_vocabulary_name_keeps_its_english_reading(scenes):
    # "lamp" is a name of the vocabulary: the (made-up) headword "lamp" -> plant is not read, here or where absent.
    assert scenes["office"].match("lamp").classes[0] == "lamp"
    m = ClassMatcher(TRAVEL + ["potted plant"], embedder=scenes["office"].embedder,
                     bilingual=scenes["office"].bilingual).match("lamp")
    assert m.verdict == "absent" and not m.classes


def test_the_translation_naming_a_class_best_answers_not_the_first(scenes):
    m = scenes["travel"].match("reistas")
    assert m.verdict == "matched" and m.classes[0] == "suitcase"


def test_a_romance_compound_is_read_modifier_first_from_its_words(scenes):
    m = scenes["living"].match("mesa de café")
    assert m.verdict == "matched" and m.classes == ("coffee table",)


def test_a_romance_compound_falls_back_on_its_head(scenes):
    m = scenes["bedroom"].match("cama de matrimonio")
    assert m.verdict == "matched" and m.classes[0] == "bed"


def test_a_noun_and_its_foreign_adjective_are_read_together(scenes):
    m = scenes["bedroom"].match("computer portatile")
    assert m.verdict == "matched" and m.classes[0] == "laptop"


def test_an_english_compound_is_not_composed_from_headwords(scenes):
    # Both words are English: "cartridge" -> lamp is never read, whatever a dictionary lists under it.
    m = scenes["office"].match("printer cartridge")
    assert "lamp" not in m.classes


def test_a_closed_germanic_compound_is_read_from_its_two_parts(embedder):
    words = Bilingual({"kaffee": ["coffee"], "tasse": ["cup", "mug"],
                       "wand": ["wall"], "tafel": ["chart", "board"]}, languages=("test",))
    room = ClassMatcher(["mug", "bowl", "kettle", "sofa", "coffee table"], embedder=embedder, bilingual=words)
    m = room.match("Kaffeetasse")
    assert m.verdict == "matched" and m.classes[0] == "mug" and m.concept.rule == "translation"
    # A split naming no class outright is a guess: no class, and no "absent" either (the map may hold it).
    m = room.match("Wandtafel")
    assert not m.classes and m.verdict == "unknown"
