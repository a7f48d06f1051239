"""mapper.vocab round 4: words of other languages (FreeDict translations), brand names, accents, and compounds that
name a thing of their own ("toilet paper" is not the toilet)."""
from __future__ import annotations

import gzip

import pytest

from mapper.vocab import ClassMatcher, VocabularyFileError, normalize
from mapper.vocab._bilingual import Bilingual, installed_dictionaries, parse_entry, read_dictd, DEFAULT_DIR
from mapper.vocab._brands import Brands, packaged_brands

from .test_vocab import BEDROOM, LIVING, OFFICE

COCO = ["person", "bicycle", "car", "motorcycle", "airplane", "bus", "train", "truck", "boat", "bird", "cat", "dog",
        "horse", "backpack", "umbrella", "handbag", "tie", "suitcase", "frisbee", "skis", "snowboard", "sports ball",
        "baseball bat", "baseball glove", "tennis racket", "bottle", "wine glass", "cup", "fork", "knife", "spoon",
        "bowl", "banana", "apple", "sandwich", "pizza", "donut", "cake", "chair", "couch", "potted plant", "bed",
        "dining table", "toilet", "tv", "laptop", "mouse", "remote", "keyboard", "cell phone", "microwave", "oven",
        "toaster", "sink", "refrigerator", "book", "clock", "vase", "scissors", "teddy bear", "hair drier",
        "toothbrush"]
HAVE_FREEDICT = bool(installed_dictionaries(DEFAULT_DIR))
needs_freedict = pytest.mark.skipif(not HAVE_FREEDICT, reason="FreeDict dictionaries not installed (Debian "
                                    "dict-freedict-*-eng, `make install`); the matcher works without them")


@pytest.fixture(scope="module")
def embedder():
    from mapper.embed import make_embedder

    return make_embedder("minilm")


@pytest.fixture(scope="module")
def small_dictionary():
    return Bilingual({"silla": ["chair"], "espejo": ["looking glass", "mirror"], "cama": ["sleeping place", "bed"],
                      "sofa": ["chair"], "lampara": ["lamp"], "elefante": ["elephant"]}, languages=("test",))


@pytest.fixture(scope="module")
def bedroom(embedder, small_dictionary):
    return ClassMatcher(BEDROOM, embedder=embedder, bilingual=small_dictionary)


@pytest.fixture(scope="module")
def living(embedder, small_dictionary):
    return ClassMatcher(LIVING, embedder=embedder, bilingual=small_dictionary)


@pytest.fixture(scope="module")
def coco(embedder):
    return ClassMatcher(COCO, embedder=embedder, bilingual=Bilingual.empty())


# -- accents --------------------------------------------------------------------------------------------------------
@pytest.mark.parametrize("raw, norm", [("sofá", "sofa"), ("Cojín", "cojin"), ("the Kleiderschränke", "kleiderschranke"),
                                       ("Fußball", "fussball"), ("café table", "cafe table")])
def test_normalize_folds_accents_instead_of_dropping_the_letters(raw, norm):
    assert normalize(raw) == norm


def test_an_accented_spelling_of_a_class_finds_it(living):
    assert living.match("el sofá").classes[:1] == ("sofa",) or living.match("sofá").classes[:1] == ("sofa",)


# -- FreeDict -------------------------------------------------------------------------------------------------------
def test_parse_entry_keeps_noun_translations_in_sense_order():
    noun, words = parse_entry("cama /kˈama/\n1. sleeping\u2010place, berth\n2. bed\n")
    assert noun and words == ["sleeping place", "berth", "bed"]
    noun, words = parse_entry('Stuhl /ʃtuːl/ <masc, n, sg>\nchair <n>, upright chair <n>, sit <v>\n'
                              '      "auf dem Stuhl"  - on the chair\n   Synonym: {Sessel}\n see: {Stühle}\n')
    assert noun and words == ["chair", "upright chair"]       # the verb, the example and the cross-references go
    noun, _ = parse_entry("laufen /laʊfən/ <v>\nrun <v>\n")
    assert not noun


def _b64(n: int) -> str:
    chars = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/"
    out = ""
    while True:
        out = chars[n % 64] + out
        n //= 64
        if n == 0:
            return out


def write_dictd(directory, name: str, entries: list[tuple[str, str]]) -> None:
    """freedict-NAME.index and .dict.dz of (headword, entry body) pairs, in order (a headword may repeat)."""
    body, index = b"", []
    for head, text in entries:
        raw = text.encode()
        index.append(f"{head}\t{_b64(len(body))}\t{_b64(len(raw))}")
        body += raw
    (directory / f"freedict-{name}.index").write_text("00databaseinfo\tA\tB\n" + "\n".join(index) + "\n",
                                                      encoding="utf-8")
    (directory / f"freedict-{name}.dict.dz").write_bytes(gzip.compress(body))


def _write_dictd(directory, lang: str, entries: dict[str, str]) -> None:
    write_dictd(directory, f"{lang}-eng", list(entries.items()))


def test_dictd_files_are_read_cached_and_reread_when_they_change(tmp_path):
    d = tmp_path / "dictd"
    d.mkdir()
    _write_dictd(d, "spa", {"lámpara": "lámpara /lampaɾa/\nlamp\n", "silla": "silla /siʎa/\nchair\n"})
    assert read_dictd(d / "freedict-spa-eng.index", d / "freedict-spa-eng.dict.dz")["lampara"] == ["lamp"]
    cache = tmp_path / "cache"
    b = Bilingual.load(d, cache=cache)
    assert b.translate("Lámparas") == ["lamp"] and b.translate("sillas") == ["chair"] and b.languages == ("spa",)
    assert len(list(cache.glob("freedict-*.json.gz"))) == 1
    assert Bilingual.load(d, cache=cache).translate("silla") == ["chair"]      # from the cache
    _write_dictd(d, "spa", {"silla": "silla /siʎa/\nchair, seat\n"})
    assert Bilingual.load(d, cache=cache).translate("silla") == ["chair", "seat"]


def test_no_dictionaries_means_no_translations_and_a_broken_one_is_named(tmp_path):
    assert not Bilingual.load(tmp_path, cache=tmp_path / "c")
    (tmp_path / "freedict-spa-eng.index").write_text("silla\tA\tZ\n", encoding="utf-8")
    (tmp_path / "freedict-spa-eng.dict.dz").write_bytes(b"not gzip")
    with pytest.raises(VocabularyFileError, match="freedict-spa-eng.dict.dz"):
        Bilingual.load(tmp_path, cache=tmp_path / "c")


def test_a_foreign_word_matches_through_its_first_translation_that_names_a_class(bedroom):
    for text, label in (("silla", "chair"), ("espejo", "mirror"), ("cama", "bed")):
        m = bedroom.match(text)
        assert m.verdict == "matched" and m.classes[0] == label, text
        assert m.concept.rule == "translation"


def test_a_translation_of_an_absent_thing_is_absent_and_english_words_are_not_translated(bedroom, living):
    m = bedroom.match("elefante")
    assert m.verdict == "absent" and m.concept.name == "elephant"
    # "sofa" is an English word: the dictionary's "chair" never stands in for it.
    assert living.match("sofa").classes[:1] == ("sofa",)
    assert bedroom.match("sofa").verdict == "absent"


@needs_freedict
def test_installed_dictionaries_translate_spanish_and_german_words(embedder):
    living = ClassMatcher(LIVING, embedder=embedder)
    bedroom = ClassMatcher(BEDROOM, embedder=embedder)
    assert living.match("Fernseher").classes[:1] == ("tv",)
    assert bedroom.match("Kleiderschrank").classes[:1] == ("wardrobe",)
    assert bedroom.match("mochila").classes[:1] == ("backpack",)
    assert bedroom.match("almohada").classes[:1] == ("pillow",)


# -- brands ---------------------------------------------------------------------------------------------------------
def test_brand_rewrite_rules():
    b = Brands({"thinkpad": "laptop", "hydro flask": "water bottle", "adidas": ""})
    assert b.rewrite("my ThinkPad") == ("laptop", "thinkpad")
    assert b.rewrite("red thinkpad") == ("red laptop", "thinkpad")          # attributes stay
    assert b.rewrite("the thinkpad charger") == ("charger", "thinkpad")     # a noun after it: it only narrows
    assert b.rewrite("hydroflask") == ("water bottle", "hydro flask")       # closed spelling
    assert b.rewrite("adidas") is None and b.rewrite("adidas bag") == ("bag", "adidas")
    assert b.rewrite("desk lamp") is None


def test_packaged_brand_table_is_broad_and_well_formed(tmp_path):
    table = packaged_brands().table
    cats = [c for c in table.values() if c]
    assert len(table) >= 150
    for cat in ("laptop", "cell phone", "water bottle", "backpack", "suitcase", "refrigerator"):
        assert cats.count(cat) >= 4, cat        # many brands per category, not one per benchmark query
    bad = tmp_path / "b.tsv"
    bad.write_text("a\tb\tc\n", encoding="utf-8")
    with pytest.raises(VocabularyFileError, match="line 1"):
        Brands.load(bad)


def test_a_brand_names_its_kind_and_an_english_word_keeps_its_meaning(embedder, coco):
    bedroom = ClassMatcher(BEDROOM, embedder=embedder, bilingual=Bilingual.empty())
    office = ClassMatcher(OFFICE, embedder=embedder, bilingual=Bilingual.empty())
    assert bedroom.match("ThinkPad").classes[:1] == ("laptop",)
    assert bedroom.match("ThinkPad").concept.rule.startswith("brand")
    assert office.match("my Nalgene").classes[:1] == ("water bottle",)
    assert coco.match("MacBook").classes[:1] == ("laptop",)                 # not the book its last letters spell
    assert coco.match("Samsonite").classes[:1] == ("suitcase",)
    assert coco.match("apple").classes[:1] == ("apple",)                    # the fruit: no brand table entry
    assert coco.match("iPhone").classes[:1] == ("cell phone",)              # a tag-list word, not a common noun


# -- compounds that name their own thing ------------------------------------------------------------------------
@pytest.mark.parametrize("text, not_class", [("toilet paper", "toilet"), ("mouse pad", "mouse"),
                                             ("bird cage", "bird"), ("bird feeder", "bird"), ("ski poles", "skis"),
                                             ("wine rack", "wine glass")])
def test_a_compound_naming_its_own_thing_is_not_its_modifier_s_class(coco, text, not_class):
    m = coco.match(text)
    assert not_class not in m.classes and m.verdict != "matched", (text, m.classes)


def test_the_modifier_s_object_and_a_class_sharing_only_the_modifier_are_no_match(embedder):
    office = ClassMatcher(OFFICE, embedder=embedder, bilingual=Bilingual.empty())
    bedroom = ClassMatcher(BEDROOM, embedder=embedder, bilingual=Bilingual.empty())
    assert office.match("printer paper").verdict != "matched"
    assert bedroom.match("sports shoes").verdict != "matched"
    # ... while a compound that is a name of the class, or a related head, still finds it.
    assert bedroom.match("laundry bin").classes[:1] == ("laundry basket",)


def test_compounds_that_name_the_class_itself_still_match(coco):
    for text, label in (("remote control", "remote"), ("microwave oven", "microwave"), ("tv set", "tv")):
        assert coco.match(text).classes[:1] == (label,), text


def test_a_sibling_modifier_makes_a_contrasting_kind(coco, embedder):
    # badminton and tennis are two games under one parent: a badminton racket is not the tennis racket.
    assert "tennis racket" not in coco.match("badminton racket").classes
    assert coco.match("tennis racquet").classes[:1] == ("tennis racket",)


@pytest.mark.parametrize("text", ["%", "?!", "---", "  "])
def test_a_text_of_punctuation_only_matches_nothing_and_does_not_raise(bedroom, text):
    """The query daemon's fuzz found `text=%` raising IndexError in the description check."""
    m = bedroom.match(text)
    assert m.verdict != "matched" and m.classes == ()
