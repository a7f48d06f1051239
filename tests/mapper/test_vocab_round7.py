"""mapper.vocab round 7: Japanese and Hindi typed in Latin letters ("reizouko", "kitaab"), read through FreeDict's
jpn-eng (kana headwords, romanised) and eng-hin (read backwards, Devanagari romanised) dictionaries."""
from __future__ import annotations

import numpy as np
import pytest

from mapper.vocab import ClassMatcher
from mapper.vocab._bilingual import DEFAULT_DIR, Bilingual, installed_romanised, read_hindi, read_japanese
from mapper.vocab._hindi import latin_key
from mapper.vocab._kana import kana_to_romaji, parse_jpn_entry, romaji_key

from .test_vocab_round4 import COCO, write_dictd

HAVE_ROMANISED = {lang for lang, _, _ in installed_romanised(DEFAULT_DIR)}
needs = {lang: pytest.mark.skipif(lang not in HAVE_ROMANISED, reason=f"FreeDict {name} not installed (Debian "
                                  f"dict-freedict-{name}, `make install`); the matcher works without it")
         for lang, name in (("jpn", "jpn-eng"), ("hin", "eng-hin"))}

# Real jpn-eng entries' shapes (abridged): priority tags on the head line, a part of speech that holds until the
# next, a cross-reference glued to a gloss, a note's kind glued to its gloss.
NEKO = (" [ichi1]  [news1]  [nf07]  猫 /x/,  [ichi1] ねこ /nˈe̞ko̞/,  () ネコ /nˈe̞ko̞/\n"
        "1. (noun (common) (futsuumeishi))\ncat\n2. shamisen\n3. {猫車}\n         Note: abbreviationwheelbarrow\n")
GOMIBAKO = ("ゴミ箱 /x/, ごみばこ /ɡˌo̞mibˈäko̞/\n(noun (common) (futsuumeishi))\n"
            "{屑籠}garbage can, garbage box, rubbish bin (esp. indoors)\n")
KASA_HAT = " [news1]  [nf24]  笠 /x/,  [news1]  [nf24] かさ /kˈäsä/\n1. (noun (common) (futsuumeishi))\nconical hat\n"
KASA_UMBRELLA = " [ichi1]  [news1]  [nf11]  傘 /x/,  [ichi1]  [news1]  [nf11] かさ /kˈäsä/\n" \
                "(noun (common) (futsuumeishi))\numbrella, parasol\n"
KASANERU = " [ichi1]  重ねる /x/, かさねる /x/\n(Ichidan verb, transitive verb)\nto pile up, to heap up\n"
REIZOUKO = " [ichi1]  [news1]  [nf08]  冷蔵庫 /x/,  [ichi1] れいぞうこ /x/\n(noun (common) (futsuumeishi))\nrefrigerator\n"
HOCHIKISU = "ホチキス /x/, ホッチキス /x/\n(noun (common) (futsuumeishi))\n (named after the inventor)\nstapler\n"




@pytest.fixture()
def dictd(tmp_path):
    d = tmp_path / "dictd"
    d.mkdir()
    write_dictd(d, "jpn-eng", [("猫", NEKO), ("ねこ", NEKO), ("ネコ", NEKO), ("ごみばこ", GOMIBAKO), ("かさ", KASA_HAT),
                          ("かさ", KASA_UMBRELLA), ("かさねる", KASANERU), ("れいぞうこ", REIZOUKO),
                          ("ホチキス", HOCHIKISU), ("ホッチキス", HOCHIKISU)])
    write_dictd(d, "eng-hin", [("book", "book /bˈʊk/ <N>\n1. पुस्तक, किताब\n      \"I am reading a good book\"\n"),
                          ("book", "book /bˈʊk/ <VT>\n1. बुक~करना\n"),
                          ("chair", "chair /tʃˈeə/ <N>\n1. कुर्सी\n"),
                          ("banana", "banana /bənˈɑːnə/ <N>\n1. केला\n")])
    return d


@pytest.fixture(scope="module")
def embedder():
    from mapper.embed import make_embedder

    return make_embedder("minilm")


@pytest.mark.parametrize("kana, romaji", [("れいぞうこ", "reizouko"), ("ホッチキス", "hotchikisu"), ("ノート", "nooto"),
                                          ("しゃしん", "shashin"), ("ちゃわん", "chawan"), ("ジュース", "juusu"),
                                          ("ティッシュ", "tisshu"), ("でんしゃ", "densha"), ("ファイル", "fairu")])
def test_kana_romanises_in_hepburn(kana, romaji):
    assert kana_to_romaji(kana) == romaji


def test_kana_with_anything_else_has_no_romaji():
    assert kana_to_romaji("冷蔵庫") == "" and kana_to_romaji("ーあ") == ""


@pytest.mark.parametrize("spellings", [("reizouko", "reizōko", "reizoko", "reizooko"), ("hotchikisu", "hochikisu"),
                                       ("tsukue", "tukue"), ("shinbun", "shimbun", "sinbun"),
                                       ("jitensha", "zitensya"), ("chawan", "tyawan"), ("fuku", "huku")])
def test_the_romaji_systems_and_long_vowel_spellings_share_a_key(spellings):
    from mapper.vocab import normalize

    assert len({romaji_key(normalize(s)) for s in spellings}) == 1, spellings


@pytest.mark.parametrize("a, b", [("kasa", "kaza"), ("isu", "iso"), ("tori", "tora"), ("kami", "kame"),
                                  ("kyaku", "kiyaku"), ("hon", "hone")])
def test_romaji_keys_keep_vowels_glides_and_voicing_apart(a, b):
    assert romaji_key(a) != romaji_key(b)


def test_a_jpn_entry_gives_its_noun_glosses_and_its_frequency_tier():
    assert parse_jpn_entry(NEKO) == (1, ["cat", "shamisen", "wheelbarrow"])
    assert parse_jpn_entry(GOMIBAKO) == (3, ["garbage can", "garbage box", "rubbish bin"])
    assert parse_jpn_entry(KASANERU) == (1, [])          # a verb: no noun gloss
    assert parse_jpn_entry(HOCHIKISU) == (3, ["stapler"])   # an explanatory line is no gloss


def test_japanese_is_read_by_romaji_key_with_the_commoner_homophone_first(dictd):
    jp = read_japanese(dictd / "freedict-jpn-eng.index", dictd / "freedict-jpn-eng.dict.dz")
    assert jp[romaji_key("kasa")] == ["umbrella", "parasol", "conical hat"]     # 傘 (ichi1, nf11) before 笠 (nf24)
    assert jp[romaji_key("neko")] == ["cat", "shamisen", "wheelbarrow"]         # one entry under three headwords
    assert jp[romaji_key("hochikisu")] == ["stapler"] and jp[romaji_key("gomibako")][0] == "garbage can"
    assert romaji_key("kasaneru") not in jp


def test_hindi_is_read_backwards_from_english_nouns(dictd):
    hi = read_hindi(dictd / "freedict-eng-hin.index", dictd / "freedict-eng-hin.dict.dz")
    assert hi[latin_key("kitaab")] == ["book"] and hi[latin_key("kitab")] == ["book"]
    assert hi[latin_key("kursi")] == ["chair"] and hi[latin_key("kela")] == ["banana"]
    assert latin_key("buk karna") not in hi        # a verb sense


def test_romanised_dictionaries_load_cache_and_translate_after_the_headwords(dictd, tmp_path):
    cache = tmp_path / "cache"
    b = Bilingual.load(dictd, cache=cache)
    assert b and set(b.languages) == {"jpn", "hin"} and not b.table
    assert b.translate("Reizōko") == ["refrigerator"] and b.translate("kitaab") == ["book"]
    assert b.translate("kasa")[0] == "umbrella"
    assert b.translate("kasa", romanised=False) == []
    again = Bilingual.load(dictd, cache=cache)                     # from the cache
    assert again.romanised == b.romanised and len(list(cache.glob("freedict-*.json.gz"))) == 1


def test_romaji_and_hindi_words_match_the_map_class_they_name(embedder):
    words = Bilingual({}, romanised={"jpn": {romaji_key("reizouko"): ["refrigerator"],
                                             romaji_key("kasa"): ["umbrella", "parasol", "conical hat"],
                                             romaji_key("neko"): ["cat", "shamisen"]},
                                     "hin": {latin_key("kitaab"): ["book"], latin_key("kela"): ["banana"],
                                             latin_key("zebar"): ["pocket"]}})
    coco = ClassMatcher(COCO, embedder=embedder, bilingual=words)
    for text, label in (("reizouko", "refrigerator"), ("Reizōko", "refrigerator"), ("kasa", "umbrella"),
                        ("kitaab", "book"), ("kela", "banana")):
        m = coco.match(text)
        assert m.verdict == "matched" and m.classes[0] == label and m.concept.rule == "translation", text
    # A respelt English name keeps its reading before a loose key's ("zebar" is the zebra, not a pocket).
    zebra = ClassMatcher(COCO + ["zebra"], embedder=embedder, bilingual=words).match("zebar")
    assert zebra.classes[:1] == ("zebra",)
    # A Japanese word for a thing this map lacks finds no other thing.
    no_cat = ClassMatcher([c for c in COCO if c != "cat"], embedder=embedder, bilingual=words).match("neko")
    assert no_cat.verdict != "matched"


@needs["jpn"]
def test_the_installed_japanese_dictionary_names_everyday_things():
    b = Bilingual.load(DEFAULT_DIR)
    for word, english in (("reizouko", "refrigerator"), ("hochikisu", "stapler"), ("kasa", "umbrella"),
                          ("tokei", "clock"), ("megane", "glasses"), ("densha", "train"), ("jitensha", "bicycle")):
        assert english in b.translate(word)[:4], word


@needs["hin"]
def test_the_installed_hindi_dictionary_names_everyday_things():
    b = Bilingual.load(DEFAULT_DIR)
    for word, english in (("kursi", "chair"), ("kitaab", "book"), ("kutta", "dog"), ("chhatri", "umbrella"),
                          ("kela", "banana"), ("gajar", "carrot")):
        assert english in b.translate(word), word


# -- through German -------------------------------------------------------------------------------------------------
def test_a_translation_line_keeps_its_words_apart_from_their_tags():
    from mapper.vocab._bilingual import parse_entry

    assert parse_entry("escritorio /eskɾitˈoɾjo/ <n, m>\nSchreibtisch <n, m>, Pult <n, n>\n") == (
        True, ["schreibtisch", "pult"])
    assert parse_entry("mando /mˈando/ <n, m>\n1. Kommando <n, n>\n2. befehlen <v>\n") == (True, ["kommando"])


def test_words_the_small_dictionaries_lack_are_read_through_german(tmp_path):
    d = tmp_path / "dictd"
    d.mkdir()
    write_dictd(d, "deu-eng", [("Schreibtisch", "Schreibtisch <n, m>\ndesk, writing table\n"),
                          ("Kühlschrank", "Kühlschrank <n, m>\nrefrigerator, fridge\n")])
    write_dictd(d, "spa-eng", [("silla", "silla /siʎa/\nchair\n")])
    write_dictd(d, "spa-deu", [("escritorio", "escritorio <n, m>\nSchreibtisch <n, m>\n"),
                          ("nevera", "nevera <n, f>\nKühlschrank <n, m>\n"), ("silla", "silla <n, f>\nStuhl <n, m>\n")])
    b = Bilingual.load(d, cache=tmp_path / "cache")
    assert b.translate("escritorio") == ["desk", "writing table"] and b.translate("neveras")[0] == "refrigerator"
    assert b.translate("escritorio", pivot=False) == [] and b.translate("silla") == ["chair"]
    assert "spa-deu" in b.languages
    again = Bilingual.load(d, cache=tmp_path / "cache")
    assert again.pivot == b.pivot


def test_an_english_word_is_not_read_through_a_weaker_reading(embedder):
    from .test_vocab import OFFICE

    words = Bilingual({"rug": ["back", "bookshelf"], "escritorio": ["desk", "writing table"]},
                      pivot={"rug": ["back", "bookshelf"], "escritorio": ["desk", "writing table"]})
    office = ClassMatcher(OFFICE, embedder=embedder, bilingual=words)
    assert office.match("rug").verdict != "matched"          # a rug, which the office lacks: not a Dutch back
    m = office.match("escritorio")
    assert m.verdict == "matched" and m.classes[0] == "desk"


# -- a class name narrowed by a participle --------------------------------------------------------------------------
def test_a_class_name_narrowed_by_a_participle_is_its_heads_thing(embedder):
    coco = ClassMatcher(COCO, embedder=embedder, bilingual=Bilingual.empty())
    assert "potted plant" in COCO
    for text in ("houseplant", "a houseplant"):
        m = coco.match(text)
        assert m.verdict == "matched" and m.classes[0] == "potted plant", text
    # ... but a name of its own ("paper towel") is not its head's thing: a towel is the towel.
    kitchen = ClassMatcher(["towel", "paper towel", "sink", "kettle"], embedder=embedder, bilingual=Bilingual.empty())
    for text in ("tea towel", "towel", "hand towel"):
        assert kitchen.match(text).classes[:1] == ("towel",), text


# -- a foreign word's readings are embedded in one batch --------------------------------------------------------------
class _OneByOne:
    """The reference twin of batching: every text embedded in a call of its own; counts the calls."""

    def __init__(self, inner, *, batch: bool) -> None:
        self.inner, self.batch, self.calls = inner, batch, 0
        self.name, self.dim = ("counting-" if batch else "one-by-one-") + inner.name, inner.dim

    def embed(self, texts):
        self.calls += 1 if self.batch else max(len(texts), 1)
        if self.batch:
            return self.inner.embed(texts)
        return np.concatenate([np.asarray(self.inner.embed([t]), np.float32) for t in texts]) if texts else \
            self.inner.embed(texts)


def test_a_foreign_phrases_readings_batched_answer_as_one_by_one(embedder):
    words = Bilingual({"feu": ["fire", "light", "lamp", "blaze"], "rouge": ["red", "blusher", "rouge"],
                       "mesa": ["table", "plateau"], "comedor": ["dining room", "eater", "diner"]})
    labels = COCO + ["traffic light"]
    batched, single = _OneByOne(embedder, batch=True), _OneByOne(embedder, batch=False)
    a = ClassMatcher(labels, embedder=batched, bilingual=words)
    b = ClassMatcher(labels, embedder=single, bilingual=words)
    for text in ("feu rouge", "mesa de comedor"):
        before_a, before_b = batched.calls, single.calls
        ma, mb = a.match(text), b.match(text)
        assert (ma.verdict, ma.classes) == (mb.verdict, mb.classes), text
        assert ma.score == pytest.approx(mb.score, abs=1e-4), text
        # every reading (up to 2 x 4 x 3 of them) took a call of its own one by one; batched, two
        assert batched.calls - before_a + 10 <= single.calls - before_b, text
    assert a.match("mesa de comedor").classes[:1] == ("dining table",)


# -- regional words ---------------------------------------------------------------------------------------------------
def test_a_regional_head_word_is_read_as_its_common_noun():
    from mapper.vocab._regional import Regional

    r = Regional({"holdall": "duffel bag", "hob": "stove", "wheelie bin": "trash can", "trainers": "sneakers",
                  "wastebasket": "trash can"})
    assert r.rewrite("the hob") == "stove" and r.rewrite("holdalls") == "duffel bag"
    assert r.rewrite("waste basket") == "trash can" and r.rewrite("wheeliebin") == "trash can"   # open or closed
    assert r.rewrite("red wheelie bin") == "red trash can" and r.rewrite("trainers") == "sneakers"
    assert r.rewrite("hob cleaner") is None and r.rewrite("kitchen hob") is None      # not the head, or narrowed


def test_a_broken_regional_table_is_named(tmp_path):
    from mapper.vocab import VocabularyFileError
    from mapper.vocab._regional import Regional

    bad = tmp_path / "regional.tsv"
    bad.write_text("# header\nholdall\tduffel bag\tmars\n", encoding="utf-8")
    with pytest.raises(VocabularyFileError, match="line 2"):
        Regional.load(bad)


def test_the_shipped_regional_words_find_the_map_class(embedder):
    from .test_vocab import BEDROOM

    bedroom = ClassMatcher(BEDROOM, embedder=embedder, bilingual=Bilingual.empty())
    kitchen = ClassMatcher(["refrigerator", "stove", "paper towel", "towel", "sink", "kettle", "trash can"],
                           embedder=embedder, bilingual=Bilingual.empty())
    for matcher, text, label in ((bedroom, "almirah", "wardrobe"), (kitchen, "the hob", "stove"),
                                 (kitchen, "kitchen roll", "paper towel"), (kitchen, "dustbin", "trash can")):
        m = matcher.match(text)
        assert m.verdict == "matched" and m.classes[0] == label, text
        assert m.concept.rule.startswith("regional+") or m.concept.rule == "exact", text
    # a regional word names its thing, not a neighbour the map has: a cooker hood is no stove
    assert kitchen.match("extractor fan").classes[:1] != ("stove",)


class _RoundedUp:
    """An embedder whose unit vectors come out a hair long, as float32 rounding can leave them on some builds."""

    def __init__(self, inner) -> None:
        self.inner, self.name, self.dim = inner, inner.name + "+rounded", inner.dim

    def embed(self, texts):
        return self.inner.embed(texts) * np.float32(1.0000003)


def test_a_cosine_rounded_past_one_does_not_outrank_an_exact_name(embedder):
    # "microwave oven" is LVIS's microwave oven, a concept of the class "microwave". On one machine its wording
    # (cosine 1.0000001 with itself) outranked that exact concept, and then the modifier guard ("microwave" is the
    # compound's modifier) dropped the class: the query answered "absent" in a map with a microwave.
    m = ClassMatcher(COCO, embedder=_RoundedUp(embedder))
    r = m.match("microwave oven")
    assert r.classes == ("microwave",) and r.concept.rule == "exact", (r.classes, r.concept)
