"""mapper.vocab: normalisation, lookup, spelling, genus, every resolution path and every class-matching path."""
from __future__ import annotations

import gzip
import json

import numpy as np
import pytest

from mapper.vocab import (ClassMatcher, SpellIndex, Vocabulary, VocabularyFileError, class_concepts_for,
                          edit_distance_reference, genus_of, normalize, packaged_vocabulary)

OFFICE = ["desk", "desktop monitor", "office chair", "whiteboard", "bookshelf", "backpack", "water bottle", "tablet",
          "plant", "lamp", "table", "trash bin", "cabinet", "printer"]
LIVING = ["sofa", "cushion", "coffee table", "tv stand", "tv", "guitar", "lamp", "plant", "bookshelf", "armchair",
          "side table", "vase", "picture"]
BEDROOM = ["bed", "pillow", "nightstand", "lamp", "wardrobe", "desk", "chair", "backpack", "sports bag",
           "water bottle", "laptop", "plant", "mirror", "laundry basket"]


@pytest.fixture(scope="module")
def embedder():
    from mapper.embed import make_embedder

    return make_embedder("minilm")


@pytest.fixture(scope="module")
def vocab():
    return packaged_vocabulary()


@pytest.fixture(scope="module")
def office(embedder):
    return ClassMatcher(OFFICE, embedder=embedder)


@pytest.fixture(scope="module")
def living(embedder):
    return ClassMatcher(LIVING, embedder=embedder)


@pytest.fixture(scope="module")
def bedroom(embedder):
    return ClassMatcher(BEDROOM, embedder=embedder)


@pytest.mark.parametrize("raw, norm", [
    ("Where is the Office-Chair?", "office chair"),
    ("  a   RED mug!! ", "red mug"),
    ("show me the trash_can please", "trash can"),
    ("my kid's backpack", "kid backpack"),
    ("T-shirt", "t shirt"),
])
def test_normalize(raw, norm):
    assert normalize(raw) == norm


def _ids(vocab, phrase):
    return {vocab.concepts[i].id for i in vocab.lookup(phrase)}


def test_lookup_folds_plural_spacing_and_closed_compounds(vocab):
    backpack = _ids(vocab, "backpack")
    assert backpack and _ids(vocab, "Knapsacks") == backpack and _ids(vocab, "back packs") == backpack
    assert _ids(vocab, "hairdryer") == _ids(vocab, "hair dryer") != set()
    assert _ids(vocab, "night stand") == _ids(vocab, "nightstand") != set()
    assert _ids(vocab, "shelves") == _ids(vocab, "shelf") != set()
    assert vocab.lookup("zxqv blorp") == []


def test_packaged_vocabulary_carries_lvis_synonyms_definitions_and_ram_tags(vocab):
    [backpack] = [vocab.concepts[i] for i in vocab.lookup("backpack")]
    assert backpack.id.startswith("lvis:") and {"knapsack", "rucksack", "haversack"} <= set(backpack.forms)
    assert backpack.definition.startswith("a bag") and backpack.genus == "bag"
    [wb] = [vocab.concepts[i] for i in vocab.lookup("whiteboard")]
    assert wb.id == "ram:whiteboard" and wb.definition == ""
    # A RAM tag that is an LVIS name is folded into that concept, not duplicated.
    assert len(vocab.lookup("sofa")) == 1 and vocab.concepts[vocab.lookup("sofa")[0]].id.startswith("lvis:")
    assert len(vocab) > 4000 and len(vocab.version) == 16


def test_a_corrupt_vocabulary_file_is_refused_naming_it(tmp_path):
    bad = tmp_path / "concepts.json.gz"
    bad.write_bytes(b"not gzip at all")
    with pytest.raises(VocabularyFileError, match="concepts.json.gz"):
        Vocabulary.load(bad)
    bad.write_bytes(gzip.compress(json.dumps({"format": "something else"}).encode()))
    with pytest.raises(VocabularyFileError, match="not a goslam vocabulary"):
        Vocabulary.load(bad)


@pytest.mark.parametrize("a, b, d", [("", "abc", 3), ("backpack", "backpack", 0), ("bakcpack", "backpack", 1),
                                     ("tabel", "table", 1), ("kitten", "sitting", 3), ("ca", "abc", 3)])
def test_edit_distance_reference(a, b, d):
    assert edit_distance_reference(a, b) == d


def test_spell_index_agrees_with_the_brute_force_twin(vocab):
    words = list(vocab.words)
    index = vocab.spell
    small = SpellIndex(words[:1500], rank={w: i for i, w in enumerate(words[:1500])})
    rng = np.random.default_rng(0)
    probes = []
    for w in rng.choice(words[:1500], 120, replace=False):
        w = str(w)
        i = int(rng.integers(0, len(w)))
        op = int(rng.integers(0, 3))
        probes.append(w[:i] + w[i + 1:] if op == 0 else w[:i] + "e" + w[i:] if op == 1
                      else w[:i] + "x" + w[i + 1:])
    for p in probes:
        assert small.nearest(p) == small.nearest_reference(p), p
    assert index.nearest("bakcpack") == ("backpack", 1)
    assert index.nearest("cat") in (("cat", 0), None) and index.nearest("qzt") is None   # short words: no typos


def test_genus_is_the_head_of_the_definition():
    known = {"bag", "furniture", "seat", "chair", "computer", "container"}
    assert genus_of("a bag carried by a strap on your back or shoulder", known) == "bag"
    assert genus_of("a tall piece of furniture that provides storage space", known) == "furniture"
    assert genus_of("an upholstered seat for more than one person", known) == "seat"
    assert genus_of("a portable computer small enough to use in your lap", known) == "computer"
    assert genus_of("with handle and usually cylindrical", known) == ""


# -- resolution paths ---------------------------------------------------------------------------------------------
@pytest.mark.parametrize("text, name, rule", [
    ("knapsack", "backpack", "exact"),
    ("cup of coffee", "cup", "head"),
    ("bakcpack", "backpack", "spelling"),
    ("small red mug", "mug", "modifiers"),
    ("marker board", "board", "weak-modifiers"),
    # "teaspoon" went through the compound rule until WordNet (round 2) named it a kind of spoon first.
    ("teaspoon", "spoon", "exact+wordnet-kind"),
    ("gardenchair", "chair", "compound"),
    # WordNet names the vocabulary lacks: a synonym of an LVIS category, a kind of one, a misspelt kind of one.
    ("telly", "television set", "exact+wordnet-synonym"),
    ("divan", "sofa", "exact+wordnet-kind"),
    ("looking glass", "mirror", "exact+wordnet-kind"),
    ("small red divan", "sofa", "modifiers+wordnet-kind"),
])
def test_resolve_lexical_paths(office, text, name, rule):
    res = office.resolver.resolve(text)
    assert res.lexical and res.lexical[0].name == name and res.lexical[0].rule == rule


def test_resolve_embedding_path(office, embedder):
    # "foliage" is no LVIS / RAM name; WordNet now names it (a synonym of the leaf tag), so the embedding path is
    # checked on the vocabulary without its WordNet names (the same rows and vectors).
    import dataclasses

    v = packaged_vocabulary()
    bare = Vocabulary([dataclasses.replace(c, wn_synonyms=(), wn_kinds=(), wn_general=()) for c in v.concepts],
                      version=v.version, real_words=v.real_words)
    no_wordnet = ClassMatcher(OFFICE, embedder=embedder, vocab=bare)
    res = no_wordnet.resolver.resolve("foliage")
    assert not res.lexical
    assert res.best.rule == "embedding" and res.best.name == "vegetation"
    assert no_wordnet.match("foliage").matched_class == "plant"
    assert office.match("foliage").matched_class == "plant"


# -- class matching paths (the issue's failures first) -------------------------------------------------------------
def test_issue_failures_at_the_text_step(office, bedroom):
    for q in ("knapsack", "rucksack", "Rucksacks"):
        m = office.match(q)
        assert (m.verdict, m.matched_class) == ("matched", "backpack"), q
    sofa = office.match("sofa")
    assert sofa.verdict == "absent" and sofa.classes == () and sofa.concept.name == "sofa"
    nb = office.match("notebook computer")
    assert "tablet" not in nb.classes and nb.verdict == "absent" and nb.concept.name == "laptop computer"
    assert bedroom.match("notebook computer").matched_class == "laptop"


@pytest.mark.parametrize("matcher, text, label, via", [
    ("office", "garbage can", "trash bin", "concept"),      # a synonym of the class's concept
    ("office", "bag", "backpack", "hypernym"),               # backpack's definition: "a bag carried by ..."
    ("living", "throw pillow", "cushion", "hyponym"),        # a throw pillow is a pillow, a pillow a cushion
    ("office", "swivel chair", "office chair", "sibling"),   # two kinds of chair, worded alike
    ("office", "drinking bottle", "water bottle", "text"),   # no concept, close wording
])
def test_class_matching_paths(request, matcher, text, label, via):
    m = request.getfixturevalue(matcher).match(text)
    assert m.verdict == "matched" and m.matched_class == label
    assert m.ranked[0].via == via


def test_modifiers_do_not_pull_the_query_to_another_object(office):
    assert office.match("office desk").classes == ("desk",)
    assert office.match("blue office chair").matched_class == "office chair"


def test_absent_and_unknown_verdicts(office, living):
    for q in ("refrigerator", "giraffe", "bed", "small red mug"):
        m = office.match(q)
        assert m.verdict == "absent" and not m.classes, q
    assert living.match("office chair").verdict == "absent"     # an armchair is not an office chair
    m = office.match("zxqv blorp")
    assert m.verdict == "unknown" and not m.classes


def test_stored_class_concepts_are_used(embedder, vocab):
    laptop = vocab.concepts[vocab.lookup("laptop computer")[0]].id
    m = ClassMatcher(["tablet"], embedder=embedder, class_concepts={"tablet": [laptop]})
    assert m.match("notebook computer").matched_class == "tablet"
    stored = class_concepts_for(["backpack", "tv stand"], embedder=embedder)
    assert stored["vocabulary"] == vocab.version
    assert stored["classes"]["backpack"] == [vocab.concepts[vocab.lookup("backpack")[0]].id]
    assert stored["classes"]["tv stand"][0].startswith(("map:", "ram:"))


class _TrigramEmbedder:
    """A stand-in for another text encoder: hashed character trigrams (another embedding space, cheap)."""

    name = "trigram-test"
    dim = 64

    def embed(self, texts):
        out = np.zeros((len(texts), self.dim), np.float32)
        for i, t in enumerate(texts):
            t = f"  {t} "
            for j in range(len(t) - 2):
                out[i, hash(t[j:j + 3]) % self.dim] += 1.0
        n = np.linalg.norm(out, axis=1, keepdims=True)
        return out / np.where(n > 0, n, 1.0)


def test_another_embedder_computes_its_vectors_once_and_caches_them(tmp_path, monkeypatch, vocab):
    from mapper.vocab import _vectors

    monkeypatch.setenv("XDG_CACHE_HOME", str(tmp_path))
    emb = _TrigramEmbedder()
    v1 = _vectors.vocabulary_vectors(vocab, emb)
    cached = list((tmp_path / "goslam" / "vocab").glob("*.npz"))
    assert len(cached) == 1 and v1.shape == (len(_vectors.text_rows(vocab).texts), emb.dim)
    monkeypatch.setattr(_vectors, "compute_vectors", lambda *a, **k: pytest.fail("recomputed"))
    v2 = _vectors.vocabulary_vectors(vocab, emb)
    assert np.max(np.abs(v1 - v2)) < 0.02
    m = ClassMatcher(OFFICE, embedder=emb, vocab=vocab)
    assert m.match("rucksack").matched_class == "backpack" and m.match("sofa").verdict == "absent"


def test_shipped_minilm_vectors_are_the_embedder_s(vocab, embedder):
    from mapper.vocab._vectors import text_rows, vocabulary_vectors

    rows = text_rows(vocab)
    shipped = vocabulary_vectors(vocab, embedder)
    pick = np.linspace(0, len(rows.texts) - 1, 12).astype(int)
    fresh = embedder.embed([rows.texts[i] for i in pick])
    assert np.min(np.sum(fresh * shipped[pick], axis=1)) > 0.99


def test_the_map_s_class_vectors_count_with_the_wording(embedder):
    """A backend that embeds a class from its name and synonyms (the map's class index) is heard."""
    vec = embedder.embed(["backpack"])
    assert ClassMatcher(["zorb"], embedder=embedder).match("backpack").matched_class is None
    assert ClassMatcher(["zorb"], embedder=embedder, class_vectors=vec).match("backpack").matched_class == "zorb"
    # a wrong shape is ignored, not trusted
    assert ClassMatcher(["zorb"], embedder=embedder, class_vectors=vec[:, :10]).match("backpack").classes == ()


def test_two_edit_typos_from_seven_letters_but_never_for_a_real_word(office):
    spell = office.vocab.spell
    assert spell.nearest("bycicle") == ("bicycle", 2)      # two edits, 7 letters
    assert spell.nearest("elefant")[0] == "elephant"
    # A real English word the vocabulary lacks is left alone rather than "fixed" into another word.
    assert "photocopier" in office.vocab.real_words
    assert spell.nearest("photocopier") is None
    assert spell.nearest_reference("photocopier") is None
    assert spell.nearest("bycicle") == spell.nearest_reference("bycicle")


def test_wordnet_names_the_vocabulary_lacks_find_the_class(embedder):
    from mapper.vocab import ClassMatcher

    living = ClassMatcher(["sofa", "armchair", "tv", "picture", "coffee table"], embedder=embedder)
    assert living.match("divan").classes[:1] == ("sofa",)
    assert living.match("fauteuil").classes[:1] == ("armchair",)
    assert living.match("telly").classes[:1] == ("tv",)
    # A more general word names nothing here: with the whole noun hierarchy (round 3) the matcher can tell that no
    # class is a portable computer or a kind of one, so the verdict is "absent" (it was "unknown" while only one
    # WordNet level was known and a general word might have covered a present class).
    res = living.match("portable computer")
    assert res.verdict == "absent" and res.classes == ()
    bedroom = ClassMatcher(["bed", "laptop", "mirror"], embedder=embedder)
    assert bedroom.match("portable computer").classes[:1] == ("laptop",)
    assert bedroom.match("looking glass").classes[:1] == ("mirror",)
    # A class name that WordNet files under a more general word keeps its own meaning ("hot dog" is no sandwich).
    coco = ClassMatcher(["sandwich", "hot dog"], embedder=embedder)
    assert coco.match("sandwich").classes[:1] == ("sandwich",)
    assert coco.match("frankfurter").classes[:1] == ("hot dog",)


# -- round 3: the WordNet noun hierarchy, head nouns, near-but-absent things, class-name typos, locative clauses ----
COCO_SOME = ["person", "bird", "cat", "dog", "sheep", "cow", "handbag", "sink", "truck", "car", "bus", "chair",
             "couch", "bench", "toothbrush", "pizza", "carrot", "traffic light"]


@pytest.fixture(scope="module")
def coco(embedder):
    return ClassMatcher(COCO_SOME, embedder=embedder)


def test_packaged_wordnet_hierarchy_closure_agrees_with_its_reference_twin():
    from mapper.vocab import packaged_hierarchy

    wn = packaged_hierarchy()
    assert len(wn.names) > 80000
    for word in ("fern", "seagull", "monstera", "settee", "wheelchair", "pickup truck"):
        for sy in wn.senses(word)[:2]:
            assert wn.ancestors(sy) == wn.ancestors_reference(sy), word
            assert wn.ancestors(sy, depth=2) == wn.ancestors_reference(sy, depth=2), word
    # Lemmas are keyed as queries are normalised: "hot-water bottle" is asked as "hot water bottle".
    assert wn.senses("hot water bottle") and wn.senses("Hot-Water Bottles") == wn.senses("hot water bottle")
    assert wn.senses("zxqv") == []


@pytest.mark.parametrize("matcher, text, label", [
    ("office", "monstera", "plant"),        # liana > vine > vascular plant > plant: four levels down
    ("office", "succulent", "plant"),       # a tag with no definition, placed by WordNet
    ("living", "fern", "plant"),
    ("coco", "seagull", "bird"),            # five levels down
    ("coco", "pickup", "truck"),            # the word's first sense is the pickup truck
    ("living", "settee", "sofa"),           # a non-first sense, one level down
])
def test_a_kind_of_a_class_found_through_the_wordnet_hierarchy(request, matcher, text, label):
    m = request.getfixturevalue(matcher).match(text)
    assert m.verdict == "matched" and m.matched_class == label, (text, m.classes)
    assert m.ranked[0].via in ("hyponym", "concept")


def test_an_lvis_category_is_placed_by_its_own_sense_not_the_word_s_first(office):
    # WordNet's first sense of "banana" is the plant; LVIS's banana is the fruit: no plant in the office is one.
    m = office.match("banana")
    assert m.verdict == "absent" and m.concept.name == "banana"


@pytest.mark.parametrize("matcher, text, modifier_class", [
    ("office", "desk fan", "desk"),                # the fan on the desk is a fan
    ("office", "whiteboard marker", "whiteboard"),
    ("office", "laptop bag", "backpack"),          # a laptop bag is a bag, but not the backpack
    ("living", "umbrella stand", "tv stand"),      # a stand, but not the tv's
    ("living", "lamp table", "lamp"),
])
def test_a_modifier_names_another_thing_and_does_not_pull_the_query(request, matcher, text, modifier_class):
    m = request.getfixturevalue(matcher).match(text)
    assert modifier_class not in m.classes, (text, m.classes)
    assert m.verdict == "absent" and m.concept is not None


def test_a_kind_of_a_present_head_still_matches_it(office, living, bedroom):
    assert office.match("standing desk").matched_class == "desk"
    assert living.match("couch pillow").matched_class == "cushion"    # a pillow (of the couch), not the couch
    assert bedroom.match("gaming chair").matched_class == "chair"


@pytest.mark.parametrize("text, near", [("goat", "sheep"), ("wallet", "handbag"), ("faucet", "sink"),
                                        ("traffic cone", "traffic light")])
def test_a_known_thing_near_a_present_one_is_absent_and_named(coco, text, near):
    m = coco.match(text)
    assert m.verdict == "absent" and not m.classes, (text, m.classes)
    assert near not in m.classes and m.concept is not None and m.concept.name


def test_two_kinds_filed_under_one_close_parent_are_two_things(bedroom):
    m = bedroom.match("dresser")        # chest of drawers and wardrobe: both furniture, one level up
    assert m.verdict == "absent" and "wardrobe" not in m.classes


@pytest.mark.parametrize("matcher, text, label", [
    ("bedroom", "lamo", "lamp"),         # the vocabulary's nearest word is "lamb"; the map holds a lamp
    ("office", "trash bni", "trash bin"),
    ("coco", "piza", "pizza"),
    ("coco", "carot", "carrot"),
])
def test_a_misspelt_class_name_finds_the_class(request, matcher, text, label):
    m = request.getfixturevalue(matcher).match(text)
    assert m.verdict == "matched" and m.matched_class == label and m.ranked[0].via == "spelling", text


def test_a_real_word_is_not_respelt_into_a_class(bedroom, coco):
    assert bedroom.match("lamb").verdict == "absent"     # one edit from lamp, but a word of its own
    assert coco.match("cart").matched_class != "car"


@pytest.mark.parametrize("text, label", [
    ("the picture above the sofa", "picture"),
    ("the guitar leaning against the wall", "guitar"),
    ("small table next to the sofa", None),     # a table: which one is the embedding's call, never the sofa
])
def test_a_locative_clause_says_where_not_what(living, text, label):
    m = living.match(text)
    assert "sofa" not in m.classes[:1]
    if label is not None:
        assert m.matched_class == label


@pytest.mark.parametrize("text, label, via", [
    ("place to sleep", "bed", "text"),                   # "place" is no thing: the clause's wording decides
    ("tall cabinet for clothes", "wardrobe", "definition"),   # no cabinet here; the wardrobe's definition says it
])
def test_a_description_finds_the_class_whose_definition_it_paraphrases(bedroom, text, label, via):
    m = bedroom.match(text)
    assert m.verdict == "matched" and m.matched_class == label and m.ranked[0].via == via, m.classes


def test_a_name_with_a_clause_in_it_is_a_name_not_a_description(bedroom):
    m = bedroom.match("chest of drawers")     # WordNet's dresser: no desk, no wardrobe in it
    assert m.verdict == "absent" and not m.classes
