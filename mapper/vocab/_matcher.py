"""Vocabulary-grounded matching of a text (a query, or a map's class name) to concepts, and of a query to classes.

resolve(text), in order, the first that finds something being the text's lexical concept:
  1. exact      the normalised phrase (case, plural, hyphen, punctuation, request words) is a name or synonym
  2. head       the phrase before a post-modifier or a locative clause ("cup of coffee" -> "cup", "the picture
                above the sofa" -> "picture", "the guitar leaning against the wall" -> "guitar"); a light noun
                ("place to sleep") resolves to nothing, the clause's wording decides
  3. spelling   each unknown word replaced by the nearest known word within 1-2 edits ("bakcpack")
  4. modifiers  the longest known suffix ("small red mug" -> "mug"); plain attributes (colour, size, material)
                keep full confidence, other modifiers ("marker board") only a weak one: they may change the thing
  5. embedding  cosine of the text with every name, synonym and definition (always added, weighted below)

ClassMatcher.match(query): each class holds its concepts (resolve(label)), their hypernyms (the definition's genus,
e.g. backpack -> bag, and a compound name's head, office chair -> chair) and its WordNet synsets (an LVIS
category's own, a tag's first senses) with their ancestors. A class scores the best of
  concept shared with the query                       * query concept's confidence,
  query concept is a hypernym of the class (bag)      * HYPERNYM_WEIGHT,
  class concept is a hypernym of the query (coffee table -> table) * HYPONYM_WEIGHT,
  WordNet: the query's synset is the class's, a kind of it up to WN_KIND_DEPTH levels down ("monstera" -> plant),
           or a broader word up to WN_BROAD_DEPTH levels up; an LVIS query by its own synset (LVIS names the sense)
  cosine(query, class label and synonyms)  -- only >= strict_text_score when both sides resolved lexically,
                                              so "armchair" does not land on "office chair" by wording
and is held back where the query names another thing:
  - a noun modifier's own object is no match ("desk fan" is a fan, not the desk); a modifier that is a thing of its
    own ("laptop bag", "umbrella stand") makes its own kind of the head, not every kind of it (the backpack);
  - WordNet files the query and the class side by side under one close parent (goat / sheep, dresser / wardrobe):
    an embedding neighbour is another thing unless very close, and wording must reach named_text_score;
  - a query naming an LVIS category takes an embedding neighbour's class only from named_embedding_score.
A description (a clause after the head) is read through WordNet's glosses: a class named in its locative clause is
not the thing ("the soft square thing on the couch"); a class its broad head covers ("seat", "machine") must fit its
clause (a content word shared with the class's own definition, or a gloss that close), else it is dropped ("a
machine that makes coffee" is no printer); a modified head's sense is the one whose gloss reads like the phrase
("phone charger"). Fallbacks when no class reaches accept_score: a word only WordNet knows whose gloss's genus is
a class's own name is that class ("loo": "a toilet that is connected to a sewer"); a description takes the class whose definition or
glosses (its synsets' and their kinds') are closest to the whole text (description_score, with a margin over the
next, a shared content word counting); a query whose words
are not real words, within 1-2 edits of one class's name, takes that class ("lamo" -> lamp, not lamb).
The verdict: "matched" when the best class reaches accept_score (every class within class_margin comes too);
"absent" when none does but the query resolved to a known concept (or a WordNet noun) with confidence (the map
has no such object, and the reply names it); "unknown" when neither (the caller may fall back to
open-vocabulary segmentation).
"""
from __future__ import annotations

import re
import threading
from collections.abc import Sequence
from dataclasses import dataclass, field

import numpy as np

from schemas.config import check_at_least, check_non_negative

from ._bilingual import Bilingual, installed_bilingual
from ._regional import Regional, packaged_regional
from ._uses import UseHit, Uses, cue_stems, packaged_uses
from ._brands import Brands, packaged_brands
from ._lexicon import (ATTRIBUTES, content_stems, edit_distance_reference, genus_of, normalize,
                       singular_candidates, split_head, stem)
from ._vectors import KIND_DEF, text_rows, vocabulary_vectors
from ._vocab import Vocabulary, packaged_vocabulary
from ._wordnet import NounHierarchy, packaged_hierarchy

HYPERNYM_WEIGHT = 0.85
_CLASS_SENSES = 3          # senses of a tag's name a class may denote
WN_SYNONYM = 0.95          # the query names a class's synset (a non-first sense: * WN_OTHER_SENSE)
WN_OTHER_SENSE = 0.96
WN_KIND = 0.92             # the query is a kind of a class, one level down; WN_KIND_STEP less per level
WN_KIND_STEP = 0.03
WN_KIND_DEPTH = 6          # ... at most this many levels (a seagull is a bird five levels down)
WN_BROAD = 0.80            # the query is a more general word for a class, one level up
WN_BROAD_STEP = 0.05
WN_BROAD_DEPTH = 3
WN_SIBLING_DEPTH = 2       # two synsets under one parent this close are two kinds of one thing
# Nouns that say nothing of what a thing is: "a place to sleep", "something to sit on" are described by the rest.
LIGHT_NOUNS = frozenset("place thing something stuff object item one device piece unit spot".split())
# Words that open a free relative clause, a description of a thing by what it does or where it is.
FREE_RELATIVES = frozenset("where what whatever which".split())
HYPONYM_WEIGHT = 0.75
# A description read through what things are for (`_uses`): the best thing's summed cue-word weights (an IDF over
# the table's ~640 things: a word only one thing lists weighs ~6) must reach USE_MIN_SCORE and lead the next
# thing that is another class by USE_MARGIN; the class it finds answers at USE_SCORE.
USE_MIN_SCORE = 5.0
USE_MARGIN = 1.0
USE_SCORE = 0.6
USE_ABSENT_WORDS = 2    # ... and a thing no class is makes the answer "absent" only on this many shared words
# Where a described thing is ("by the door", "at my desk", "on the wall"): a place, not what the thing does.
_PLACE_PHRASE = re.compile(r"\s(?:next to|close to|in front of|on top of|across from|on|in|at|near|by|under|behind|"
                           r"beside|above|below|over|beneath|underneath|against|inside|outside|opposite|between)"
                           r"\s(?:the|my|our|your|his|her|their|a|an)\s[a-z]+(?:\s(?!(?:and|or|that|which|where|"
                           r"i|we|you|to|for|with)\s)[a-z]+)?(?=\s)")
# A description is compared with the WordNet glosses of each class's synsets and of their kinds this many levels
# down ("a thing you sit on to watch tv" reads like a sofa's kind's gloss as much as the sofa's own), at most
# GLOSS_PER_CLASS of them per class, nearest levels first (a broad class, "person", has thousands of kinds).
GLOSS_KIND_DEPTH = 2
GLOSS_PER_CLASS = 150
GLOSS_KIND_DISCOUNT = 0.90   # a kind's gloss describes the class less closely than its own: this much per level
# A clause opening with one of these says where the thing is ("the bottle on the desk"), not what it is.
LOCATIVES = frozenset(("on", "in", "at", "near", "by", "under", "next to", "behind", "beside", "above", "below",
                       "over", "beneath", "underneath", "against", "inside", "outside", "along", "around",
                       "across from", "opposite", "between", "close to", "in front of", "on top of", "of"))
SENSES_IN_CONTEXT = 4      # a modified head's first senses that its modifier may choose between
SENSE_MARGIN = 0.05        # ... when another's gloss reads this much more like the phrase than the first's
SENSE_CLEAR = 0.45         # ... and at least this close to it
GLOSS_WORD_BONUS = 0.10    # a described thing's gloss sharing a content word of the description ("arms", "prints")
DESCRIPTION_FIT = 0.60     # a kind of a broad head fits a description this close without a shared word
GLOSS_WORDS_MAX = 3        # ... counted up to this many (a long gloss shares many words by its length alone)
TRANSLATION_WEIGHT = 0.95  # a dictionary translation is the word's meaning at one remove
TRANSLATION_SURE = 0.95    # a translation matching a class this well is taken without reading the others
# Articles of the languages the dictionaries cover ("la cama", "das Bett", "het bed"): before a word English does not
# know as a whole phrase, they mark it as foreign and are dropped (English's own are dropped by `normalize`).
FOREIGN_ARTICLES = frozenset("der die das den dem ein eine einen le la les l un une el los las il lo gli het een "
                             "uno".split())
# Words linking a Romance compound's head to its modifier, head first ("silla de oficina" is an office chair,
# "verre a vin" a wine glass, "sac de sport" a sports bag); accents are folded by `normalize` ("a" for "à").
COMPOUND_LINKS = frozenset("de di da do del della dello dei du des a al au aux".split())
COMPOSED_PER_WORD = 3      # translations of each word of a foreign compound combined
COMPOUND_PART_MIN = 3      # letters of each part of a closed foreign compound split in two
COMPOUND_PART_SENSES = 2   # ... and translations of each part combined
COMPOUND_SPLIT_SCORE = 0.90  # ... and a class it names this well, or nothing (no head alone: "salon table" is no sofa)
HEAD_ONLY_WEIGHT = 0.90    # a foreign compound read as its head's translation alone is the broader thing
SIBLING_WEIGHT = 0.70


@dataclass(frozen=True)
class MatchConfig:
    """Thresholds (cosines and confidences in [0, 1]); defaults were tuned on the tuning half of
    bench/bench_paraphrase.py with all-MiniLM-L6-v2."""

    accept_score: float = 0.60        # a class below this is not a match
    class_margin: float = 0.05        # classes within this of the best come too (near-synonyms, several instances)
    strict_text_score: float = 0.85   # wording alone must reach this when both sides are defined (LVIS) concepts
    named_text_score: float = 0.70    # ... and this when both resolved lexically but one is only a tag (RAM/map)
    understood_score: float = 0.80    # an embedding-only concept this close counts as understood (absent verdicts)
    class_concept_score: float = 0.92 # a class name with no defined concept also takes an embedding concept this close
    def_weight: float = 0.90          # a definition's cosine counts this much of a name's
    weak_modifier_score: float = 0.75 # confidence of a head noun behind a modifier that is not a plain attribute
    embedding_top: int = 5            # embedding concepts kept per text
    sibling_text_score: float = 0.55  # two kinds of one thing match when their wording is at least this close
    description_score: float = 0.50   # a described thing ("tall cabinet for clothes") is the class whose definition
    description_margin: float = 0.06  # is this close to the whole text, and this much closer than any other's
    named_embedding_score: float = 0.68  # a query naming an LVIS category takes an embedding neighbour's class
                                         # only this close ("mug" ~ cup 0.71; "faucet" ~ sink 0.65 is another thing)

    def __post_init__(self) -> None:
        check_non_negative(self)
        check_at_least(self, 1, "embedding_top")


@dataclass(frozen=True)
class ConceptHit:
    """concept_id, its name, confidence in [0, 1], and the rule that found it (exact | head | spelling |
    modifiers | weak-modifiers | embedding)."""

    concept_id: str
    name: str
    score: float
    rule: str

    def to_json(self) -> dict:
        return {"id": self.concept_id, "name": self.name, "score": round(float(self.score), 4), "rule": self.rule}


@dataclass(frozen=True)
class Resolution:
    """What a text was understood as: `concepts` best first; `lexical` the concepts found by rules 1-4;
    `understood` whether the text names a known concept confidently (absent verdicts rest on it)."""

    text: str
    normalized: str
    phrase: str                        # the part that resolved lexically ("" when none did)
    modifiers: tuple[str, ...]
    lexical: tuple[ConceptHit, ...]
    concepts: tuple[ConceptHit, ...]
    understood: bool

    @property
    def best(self) -> ConceptHit | None:
        return self.concepts[0] if self.concepts else None


@dataclass(frozen=True)
class ClassScore:
    label: str
    score: float
    via: str               # concept | hypernym | hyponym | text
    concept_id: str | None
    text_score: float


@dataclass(frozen=True)
class ClassMatch:
    """The answer for one query: verdict matched | absent | unknown; classes (best first, those within the margin);
    concept: what the query was understood as (None when nothing); ranked: every class's score, best first."""

    query: str
    verdict: str
    classes: tuple[str, ...]
    score: float | None
    concept: ConceptHit | None
    resolution: Resolution
    ranked: tuple[ClassScore, ...] = field(default_factory=tuple)

    @property
    def matched_class(self) -> str | None:
        return self.classes[0] if self.classes else None


@dataclass(frozen=True)
class _UseReading:
    """A description read through what things are for (`ClassMatcher._used_class`): entry, the class it is (None:
    a thing no class of the map is); hit, the uses table's thing."""

    entry: int | None
    hit: UseHit


class Resolver:
    """resolve(text) against one vocabulary with one embedder (vectors of the vocabulary's texts loaded once)."""

    def __init__(self, vocab: Vocabulary, embedder, *, config: MatchConfig = MatchConfig(),
                 vectors: np.ndarray | None = None) -> None:
        self.vocab = vocab
        self.embedder = embedder
        self.config = config
        rows = text_rows(vocab)
        self._rows_concept = rows.concept
        # Rows are grouped by concept (text_rows walks the concepts in order): a concept's best row is one
        # reduceat, not a scatter.
        self._row_starts = np.flatnonzero(np.r_[True, np.diff(rows.concept) != 0])
        self._row_owner = rows.concept[self._row_starts]
        self._rows_weight = np.where(rows.kind == KIND_DEF, config.def_weight, 1.0).astype(np.float32)
        self._vectors = vectors if vectors is not None else vocabulary_vectors(vocab, embedder)
        if self._vectors.shape[0] != len(rows.texts):
            raise ValueError(f"vocabulary vectors have {self._vectors.shape[0]} rows, expected {len(rows.texts)}")
        _ = vocab.spell    # built now, not on the first misspelt query

    def _hits(self, idx: list[int], score: float, rule: str) -> list[ConceptHit]:
        return [ConceptHit(self.vocab.concepts[i].id, self.vocab.concepts[i].name, score, rule) for i in idx]

    def _named(self, phrase: str, score: float, rule: str) -> list[ConceptHit]:
        """The concepts a phrase names: its vocabulary forms at `score`, then what WordNet relates it to (a synonym
        at 0.95 of it, a kind of a concept at 0.92 / 0.90 one / two levels down, a more general word at 0.80:
        below the 0.9 that makes a query 'understood', so a general word never yields 'absent')."""
        v = self.vocab
        out = self._hits(v.lookup(phrase), score, rule)
        if any(v.concept(h.concept_id).definition for h in out):
            return out     # an LVIS category's own name means that category, whatever else WordNet files it under
        seen = {h.concept_id for h in out}
        for w in v.lookup_wordnet(phrase):
            c = v.concepts[w.index]
            if c.id in seen:
                continue
            seen.add(c.id)
            f = {"synonym": 0.95, "kind": 0.92 if w.depth <= 1 else 0.90, "general": 0.80}[w.relation]
            out.append(ConceptHit(c.id, c.name, score * f, f"{rule}+wordnet-{w.relation}"))
        return out

    def lexical(self, text: str) -> tuple[str, tuple[str, ...], list[ConceptHit]]:
        """Rules 1-4: (phrase that resolved, modifiers, concepts)."""
        v = self.vocab
        p = normalize(text)
        if not p:
            return "", (), []
        hit = self._named(p, 1.0, "exact")
        if hit:
            return p, (), hit
        pre, _post = split_head(p)
        if _post and pre in LIGHT_NOUNS or p.split()[0] in FREE_RELATIVES:
            # "a place to sleep", "what I sit on": the clause says what it is (and "what" is no misspelt "wheat")
            return "", (), []
        if pre != p:
            hit = self._named(pre, 0.97, "head")
            if hit:
                return pre, (), hit
        words = pre.split()
        fixed = []
        edits = 0
        for w in words:
            if w in v.spell or w.isdigit() or w in ATTRIBUTES:
                fixed.append(w)
                continue
            near = v.spell.nearest(w)
            fixed.append(near[0] if near else w)
            edits = max(edits, near[1] if near else 0)
        spelled = " ".join(fixed)
        # Two edits are a guess ("clicker" -> "blinker"): enough to match a class, not to say the thing is absent.
        spelled_score = 0.92 if edits <= 1 else 0.86
        if spelled != pre:
            hit = self._named(spelled, spelled_score, "spelling")
            if hit:
                return spelled, (), hit
        for i in range(1, len(fixed)):
            phrase = " ".join(fixed[i:])
            typo = spelled_score if fixed[i:] != words[i:] else 1.0
            mods = tuple(fixed[:i])
            if all(m in ATTRIBUTES or m.isdigit() for m in mods):
                hit = self._named(phrase, 0.95 * typo, "modifiers")
            else:
                hit = self._named(phrase, self.config.weak_modifier_score * typo, "weak-modifiers")
            if hit:
                return phrase, mods, hit
        typo = spelled_score if spelled != pre else 1.0
        if len(fixed) == 1:
            split = v.split_closed_compound(fixed[0])
            if split is not None:   # "teaspoon" -> a kind of spoon ("tea" may change what it is: a weak modifier)
                return split[1], (split[0],), self._hits(v.lookup(split[1]),
                                                         self.config.weak_modifier_score * typo, "compound")
        return "", (), []

    def embedding(self, text: str, vec: np.ndarray | None = None) -> list[ConceptHit]:
        """Rule 5: the concepts whose names, synonyms or definitions are closest to the text (cosine)."""
        if vec is None:
            vec = np.asarray(self.embedder.embed([normalize(text) or text])[0], np.float32)
        # einsum, not BLAS: one matrix-vector product is too small to gain from BLAS threads, and on a busy
        # machine their hand-off cost 8-14 ms against einsum's ~2 ms (6.5k x 384, 2 shared cores).
        sims = np.einsum("ij,j->i", self._vectors, np.asarray(vec, np.float32)) * self._rows_weight
        best = np.full(len(self.vocab.concepts), -1.0, np.float32)
        if len(sims):
            best[self._row_owner] = np.maximum.reduceat(sims, self._row_starts)
            np.minimum(best, 1.0, out=best)    # (float32 rounding: an embedding hit must not outrank an exact one)
        k = min(self.config.embedding_top, len(best))
        if k == 0:
            return []
        top = np.argpartition(-best, k - 1)[:k]
        top = top[np.argsort(-best[top], kind="stable")]
        return [ConceptHit(self.vocab.concepts[i].id, self.vocab.concepts[i].name, float(best[i]), "embedding")
                for i in top if best[i] > 0]

    def resolve(self, text: str, *, vec: np.ndarray | None = None) -> Resolution:
        cfg = self.config
        phrase, mods, lex = self.lexical(text)
        emb = self.embedding(text, vec)
        merged: dict[str, ConceptHit] = {}
        for h in lex + emb:
            if h.concept_id not in merged or h.score > merged[h.concept_id].score:
                merged[h.concept_id] = h
        concepts = tuple(sorted(merged.values(), key=lambda h: -h.score))
        understood = any(h.score >= 0.9 for h in lex) or bool(emb and emb[0].score >= cfg.understood_score)
        return Resolution(text, normalize(text), phrase, mods, tuple(lex), concepts, understood)


_GLOSS_LOCK = threading.Lock()
_GLOSS_VECTORS: dict[tuple[str, str], np.ndarray] = {}   # (embedder name, gloss) -> unit vector, per process


def gloss_vectors(embedder, texts: Sequence[str]) -> np.ndarray:
    """(len(texts), D) embedder vectors of gloss texts, each embedded once per process and embedder (a daemon
    serving several maps, or a benchmark over several rooms, shares them)."""
    name = getattr(embedder, "name", type(embedder).__name__)
    with _GLOSS_LOCK:
        need = list(dict.fromkeys(t for t in texts if (name, t) not in _GLOSS_VECTORS))
    if need:
        vecs = np.asarray(embedder.embed(need), np.float32)
        with _GLOSS_LOCK:
            for t, v in zip(need, vecs):
                _GLOSS_VECTORS[(name, t)] = v
    if not texts:
        return np.zeros((0, int(getattr(embedder, "dim", 0) or 0)), np.float32)
    with _GLOSS_LOCK:
        return np.stack([_GLOSS_VECTORS[(name, t)] for t in texts])


@dataclass(frozen=True)
class _ClassEntry:
    label: str
    concepts: frozenset[str]          # its own concepts
    hypernyms: dict                   # concept id -> weight (1.0 first level, 0.9 second)
    lexical: bool
    defined: bool                     # one of its concepts has a definition (an LVIS category)
    heads: frozenset[str]             # compound-name heads ("office chair" -> chair), for sibling matches
    synsets: frozenset[int] = frozenset()   # its WordNet noun synsets
    ancestors: dict = field(default_factory=dict)   # synset -> levels above one of its synsets


class ClassMatcher:
    """Matches query texts to a map's class labels through shared concepts and text similarity (module doc).

    labels: the map's class names; class_concepts: label -> concept ids stored with the map at build time
    (`class_concepts_for`); a label without stored concepts is resolved here; class_vectors: (C, D) unit rows in the
    embedder's space, row i = labels[i] (the map's class index, which a backend with synonyms builds from the name
    and its synonyms), counted with the wording; bilingual, regional, uses: the foreign-word, regional-word and
    what-things-are-for tables (None: the machine's FreeDict dictionaries and the packaged tables; `.empty()` turns
    one off). Thread-safe after construction.
    """

    def __init__(self, labels: Sequence[str], *, embedder, vocab: Vocabulary | None = None,
                 config: MatchConfig = MatchConfig(), class_concepts: dict[str, list[str]] | None = None,
                 vectors: np.ndarray | None = None, class_vectors: np.ndarray | None = None,
                 hierarchy: NounHierarchy | None = None, bilingual: Bilingual | None = None,
                 regional: Regional | None = None, uses: Uses | None = None) -> None:
        base = vocab or packaged_vocabulary()
        # None: the machine's FreeDict dictionaries, read at the first foreign word (not at build).
        self._bilingual = bilingual
        self._regional = regional
        self._uses = uses
        self._use_classes: dict[str, tuple[tuple[int, ...], tuple[int, ...]]] | None = None   # `_uses_entries`
        self.wordnet = hierarchy or packaged_hierarchy()
        self.labels = list(dict.fromkeys(labels))
        self.vocab = base.with_map_classes(self.labels)
        if vectors is not None and self.vocab is not base:
            extra = [c for c in self.vocab.concepts[len(base.concepts):]]
            vectors = np.concatenate([vectors, np.asarray(embedder.embed([c.name for c in extra]), np.float32)])
        elif vectors is None and self.vocab is not base:
            base_vecs = vocabulary_vectors(base, embedder)
            extra = self.vocab.concepts[len(base.concepts):]
            vectors = np.concatenate([base_vecs, np.asarray(embedder.embed([c.name for c in extra]), np.float32)])
        self.config = config
        self.embedder = embedder
        self.resolver = Resolver(self.vocab, embedder, config=config, vectors=vectors)
        self._lock = threading.Lock()
        self._hyper_cache: dict[tuple[str, str | None], dict[str, float]] = {}
        self._thing_roots: tuple[set[int], set[int]] | None = None
        self.entries: list[_ClassEntry] = []
        texts: list[list[str]] = []
        stored = class_concepts or {}
        for label in self.labels:
            ids = [i for i in stored.get(label, []) if self.vocab.concept(i) is not None]
            if ids:
                own, lexical = frozenset(ids), True
            else:
                own, lexical = self._class_concepts(label)
            hyper: dict[str, float] = dict(self._wordnet_hypernyms(label)) if not ids else {}
            for cid in own:
                for h, w in self._hypernyms(cid, label).items():
                    if h not in own:
                        hyper[h] = max(hyper.get(h, 0.0), w)
            # Defined: the name itself is an LVIS category (concepts added by meaning or spelling do not count).
            defined = any(self.vocab.concept(c).definition for c in own
                          if self.vocab.lookup(label) and self.vocab.concepts[self.vocab.lookup(label)[0]].id == c)
            heads = frozenset(self.vocab.concepts[j].id for cid in own
                              for j in (self._compound_heads(self.vocab.concept(cid).name)
                                        + self._compound_heads(normalize(label))
                                        + (self.vocab.lookup(self.vocab.concept(cid).genus)
                                           if self.vocab.concept(cid).genus else [])))
            synsets = self._class_synsets(label, own)
            anc: dict[int, int] = {}
            for sy in synsets:
                for a, d in self.wordnet.ancestors(sy).items():
                    anc[a] = min(anc.get(a, d), d)
            self.entries.append(_ClassEntry(label, own, hyper, lexical, defined, heads, synsets, anc))
            forms = [normalize(label)]
            for cid in sorted(own):
                c = self.vocab.concept(cid)
                forms += [f for f in c.forms if f not in forms]
            texts.append(forms[:6])
        flat = [t for ts in texts for t in ts]
        vecs = np.asarray(embedder.embed(flat), np.float32) if flat else np.zeros((0, embedder.dim), np.float32)
        owner = [i for i, ts in enumerate(texts) for _ in ts]
        if class_vectors is not None and len(labels) == len(self.labels):
            cv = np.asarray(class_vectors, np.float32)
            if cv.shape == (len(self.labels), vecs.shape[1]):
                vecs = np.concatenate([vecs, cv])
                owner += list(range(len(self.labels)))
        self._text_vecs = np.ascontiguousarray(vecs)
        # Names a misspelt query may be of: each class's label and its concepts' first forms.
        self._class_forms = [list(dict.fromkeys([normalize(e.label)] + [f for c in sorted(e.concepts)
                                                                        for f in self.vocab.concept(c).forms[:3]]))
                             for e in self.entries]
        # Each class's definition rows in the vocabulary's vectors (its LVIS categories' one-line definitions).
        rows = text_rows(self.vocab)
        def_rows = {int(c): [] for c in ()}
        for r in np.flatnonzero(rows.kind == KIND_DEF):
            def_rows.setdefault(int(rows.concept[r]), []).append(int(r))
        self._def_rows = [np.asarray(sorted(r for cid in e.concepts for r in def_rows.get(self.vocab.by_id[cid], ())),
                                     np.int64) for e in self.entries]
        self._text_owner = np.asarray(owner, np.int64)
        self._gloss: tuple[np.ndarray, np.ndarray] | None = None    # (G, D) vectors, (G,) entry index; lazy

    # -- class side ----------------------------------------------------------------------------------------------
    def _class_concepts(self, label: str) -> tuple[frozenset[str], bool]:
        own, named = self._class_own_concepts(label)
        # "potted plant", "framed picture": a name the vocabulary lacks, a head narrowed by attributes or by a
        # participle (an "-ed" word that is no noun), is still its head's thing ("paper towel", a name of its own,
        # is not a towel).
        words = normalize(label).split()
        own_name = any(not self.vocab.concepts[j].id.startswith("map:") for j in self.vocab.lookup(label))
        for i in range(1, len(words) if not own_name else 1):
            if not all(w in ATTRIBUTES or (w.endswith("ed") and not self.wordnet.senses(w)) for w in words[:i]):
                break
            head = self.vocab.lookup(" ".join(words[i:]))
            if head:
                return own | {self.vocab.concepts[j].id for j in head}, True
        return own, named

    def _class_own_concepts(self, label: str) -> tuple[frozenset[str], bool]:
        res = self.resolver.resolve(label)
        emb = [h.concept_id for h in res.concepts if h.rule == "embedding"
               and h.score >= self.config.class_concept_score][:1]
        # What WordNet files a class name under ("hot dog": a kind of sandwich) is more general than the class,
        # not the class itself: those are its hypernyms (_wordnet_hypernyms), only synonyms are its own.
        lex = [h.concept_id for h in res.lexical if not h.rule.endswith(("wordnet-kind", "wordnet-general"))]
        if lex and not any(self.vocab.concept(c).definition for c in lex):
            # A bare tag or a name the vocabulary lacks ("hair drier"): its own concept, and a defined one that
            # close in meaning or one typo away in spelling ("hair dryer").
            # A name WordNet knows ("tablet") is no misspelling of a defined one ("table").
            respelt = [] if self.vocab.lookup_wordnet(label) else self._defined_spelling_variants(label)
            return frozenset(lex + emb + respelt), True
        if lex:
            return frozenset(lex), True
        return frozenset(emb), False

    def _class_synsets(self, label: str, own: frozenset[str]) -> frozenset[int]:
        """The WordNet synsets a class denotes: an LVIS category's own synset (LVIS names the sense); for a tag or
        a map's own name, the first noun senses of its name (a tag names no sense: "plant" is a factory first)."""
        wn = self.wordnet
        out: set[int] = set()
        for cid in own:
            if cid.startswith("lvis:") and cid in wn.concept:
                out.add(wn.concept[cid])
        if not out:
            for name in [normalize(label)] + sorted(self.vocab.concept(c).name for c in own):
                out.update(wn.senses(name)[:_CLASS_SENSES])
                if out:
                    break
        return frozenset(out)

    def _wordnet_hypernyms(self, label: str) -> dict[str, float]:
        """Concepts a class name is a WordNet kind of -> hypernym weight (1.0 one level up, 0.9 two)."""
        out: dict[str, float] = {}
        for h in self.resolver.lexical(label)[2]:
            if h.rule.endswith("wordnet-kind"):
                out[h.concept_id] = max(out.get(h.concept_id, 0.0), 1.0 if h.score >= 0.92 else 0.9)
        return out

    def _defined_spelling_variants(self, label: str) -> list[str]:
        """Defined concepts whose name is the label with one word respelt within its typo allowance."""
        words = normalize(label).split()
        out: list[str] = []
        for i, w in enumerate(words):
            for alt, dist in self.vocab.spell.neighbours(w):
                if dist == 0:
                    continue
                for j in self.vocab.lookup(" ".join(words[:i] + [alt] + words[i + 1:])):
                    c = self.vocab.concepts[j]
                    if c.definition and c.id not in out:
                        out.append(c.id)
        return out

    def _hypernyms(self, cid: str, label: str | None = None) -> dict[str, float]:
        """Concepts more general than `cid` -> weight: the head of a compound name ("office chair" -> chair,
        "houseplant" -> plant) and its definition's genus (backpack -> bag) at 1.0, their own genus at 0.9."""
        key = (cid, label)
        hit = self._hyper_cache.get(key)
        if hit is not None:
            return hit
        out: dict[str, float] = {}
        c = self.vocab.concept(cid)
        if c is not None:
            first: list[int] = []
            for name in list(c.forms[:1]) + ([normalize(label)] if label else []):
                first += self._compound_heads(name)
            if c.genus:
                first += self.vocab.lookup(c.genus)
            for j in first:
                out[self.vocab.concepts[j].id] = 1.0
            for j in first:
                g2 = self.vocab.concepts[j].genus
                heads2 = self.vocab.lookup(g2) if g2 else []
                for k in heads2 + self._compound_heads(self.vocab.concepts[j].name):
                    out.setdefault(self.vocab.concepts[k].id, 0.9)
            out.pop(cid, None)
        with self._lock:
            self._hyper_cache[key] = out
        return out

    def _compound_heads(self, name: str) -> list[int]:
        """The head of a compound name: the longest known proper suffix of an open compound ("coffee table" ->
        table) or, for one word, a known word of >= 4 letters it ends in after a known word ("houseplant" ->
        plant, "whiteboard" -> board)."""
        words = name.split()
        for i in range(1, len(words)):
            hit = self.vocab.lookup(" ".join(words[i:]))
            if hit:
                return hit
        if len(words) == 1:
            split = self.vocab.split_closed_compound(words[0])
            if split is not None:
                return self.vocab.lookup(split[1])
        return []

    def class_concepts(self) -> dict[str, list[str]]:
        """label -> its concept ids, for storing with the map (`class_concepts_for`)."""
        return {e.label: sorted(e.concepts) for e in self.entries}

    # -- query side ----------------------------------------------------------------------------------------------
    def _query_synsets(self, res: Resolution) -> tuple[list[int], tuple[str, ...]]:
        """(the query's WordNet senses, most frequent first; the noun modifiers before its head, () when the
        senses are the whole phrase's or only plain attributes precede the head).

        The thing itself is the phrase before any relative or locative clause ("the guitar leaning against the
        wall" -> guitar); a whole phrase WordNet knows is one name ("hot water bottle"); otherwise its head is the
        longest known suffix ("laptop bag" -> bag), a kind of that head unless every modifier is a plain
        attribute ("small green plant" is a plant)."""
        wn = self.wordnet
        pre = split_head(res.normalized)[0]
        words = pre.split()
        for cand in dict.fromkeys([pre, res.phrase]):
            if cand and wn.senses(cand):
                if cand == pre or not pre.endswith(" " + cand):
                    return wn.senses(cand), ()     # the whole phrase (or its respelling)
                return wn.senses(cand), self._noun_modifiers(words[:len(words) - len(cand.split())])
        for i in range(1, len(words)):
            sub = " ".join(words[i:])
            if wn.senses(sub):
                return wn.senses(sub), self._noun_modifiers(words[:i])
        return [], ()

    def _senses_in_context(self, senses: list[int], vec: np.ndarray) -> list[int]:
        """A modified head's senses with the one whose gloss reads most like the whole phrase first ("phone
        charger": the device for charging batteries, not WordNet's first sense, the horse; "pizza cutter": the
        cutting implement, not the boat): a modifier is the context that picks the sense. Only the first
        SENSES_IN_CONTEXT physical senses (those with a gloss) compete."""
        glossed = [s for s in senses[:SENSES_IN_CONTEXT] if self.wordnet.gloss(s)]
        if not glossed or (len(glossed) < 2 and glossed[0] == senses[0]):
            return senses
        sims = gloss_vectors(self.embedder, [self.wordnet.gloss(s) for s in glossed]) @ np.asarray(vec, np.float32)
        best = glossed[int(np.argmax(sims))]
        if best == senses[0]:
            return senses
        # A physical sense before an abstract first one ("fig" the figure); between two physical ones, only a
        # clear reading (SENSE_CLEAR) that beats the first by SENSE_MARGIN ("ceiling fan" reads as neither).
        if senses[0] in glossed and (float(np.max(sims)) < SENSE_CLEAR or
                                     float(np.max(sims)) - float(sims[glossed.index(senses[0])]) < SENSE_MARGIN):
            return senses
        return [best] + [s for s in senses if s != best]

    def _gloss_genus_class(self, senses: list[int]) -> tuple[int, str] | None:
        """A word WordNet alone knows, defined as a kind of a class: its first sense's gloss names the class as its
        genus ("loo": "a toilet that is connected to a sewer"), where WordNet's hierarchy files it elsewhere (under
        the toilet room). Only a genus that is a class's own name or form counts (a broader genus, "seat", is no
        class). Returns (entry index, the word's synset name) or None."""
        if not senses or not self.wordnet.gloss(senses[0]):
            return None
        genus = genus_of(self.wordnet.gloss(senses[0]), self.vocab.by_form)
        if not genus:
            return None
        forms = {genus} | set(singular_candidates(genus))
        hits = [i for i, e in enumerate(self.entries)
                if forms & ({normalize(e.label)} | {f for c in e.concepts for f in self.vocab.concept(c).forms})]
        return (hits[0], self.wordnet.name(senses[0])) if len(hits) == 1 else None

    def _names_a_thing(self, phrase: str) -> bool:
        """Whether a word's most frequent noun sense is an object one can point at (a made thing, a food, a living
        thing, a natural object such as a fruit or a stone; not a room or place): "makeup", "espresso", "cat" are;
        "night", "bedside", "kitchen" are not."""
        wn = self.wordnet
        if self._thing_roots is None:
            self._thing_roots = ({wn.senses(w)[0] for w in ("artifact", "food", "organism", "natural object")
                                  if wn.senses(w)},
                                 {wn.senses(w)[0] for w in ("structure",) if wn.senses(w)})
        things, places = self._thing_roots
        senses = wn.senses(phrase)
        if not senses:
            return False
        anc = wn.ancestors(senses[0])
        return bool(things & anc.keys()) and not (places & anc.keys())

    @staticmethod
    def _noun_modifiers(mods: list[str]) -> tuple[str, ...]:
        return () if all(m in ATTRIBUTES or m.isdigit() for m in mods) else tuple(
            m for m in mods if m not in ATTRIBUTES and not m.isdigit())

    def _wordnet_score(self, e: _ClassEntry, senses: list[int], kind_of_head: bool) -> tuple[float, str]:
        """How the query's senses relate to a class through the hierarchy: (score, via) with via concept (the
        same synset), hyponym (the query is a kind of the class) or hypernym (a more general word for it)."""
        best = (0.0, "none")
        for rank, sy in enumerate(senses):
            sense_w = 1.0 if rank == 0 else WN_OTHER_SENSE
            if sy in e.synsets:
                cand = (WN_SYNONYM * sense_w * (self.config.weak_modifier_score if kind_of_head else 1.0),
                        "hyponym" if kind_of_head else "concept")
                best = max(best, cand)
                continue
            anc = self.wordnet.ancestors(sy, depth=WN_KIND_DEPTH if rank == 0 else 1)
            up = min((anc[c] for c in e.synsets if c in anc), default=None)
            if up is not None:
                s = (WN_KIND - WN_KIND_STEP * (up - 1)) * sense_w
                best = max(best, (s * (self.config.weak_modifier_score if kind_of_head else 1.0), "hyponym"))
            # A broad word finds the class it covers; a modified head ("laptop bag") is a kind of the broad thing,
            # not every kind of it (a backpack is a bag, not a laptop bag).
            if rank == 0 and not kind_of_head and e.ancestors.get(sy, 99) <= WN_BROAD_DEPTH:
                best = max(best, (WN_BROAD - WN_BROAD_STEP * (e.ancestors[sy] - 1), "hypernym"))
        return best

    def _heads_related(self, a: str, b: str) -> bool:
        """Two head nouns name the same or nearly the same thing: equal (up to a plural), or one of the first two
        senses of one is within two hypernym levels of one of the other's ("flask" / "bottle", "cabinet" / "stand"
        under furniture)."""
        if a == b or b in singular_candidates(a) or a in singular_candidates(b):
            return True
        wn = self.wordnet
        sa, sb = wn.senses(a)[:2], wn.senses(b)[:2]
        for x in sa:
            up_x = set(wn.ancestors(x, depth=2)) | {x}
            for y in sb:
                if up_x & (set(wn.ancestors(y, depth=2)) | {y}):
                    return True
        return False

    def _modifier_guard(self, e: _ClassEntry, best: tuple, t: float, q_mods: list[str], q_head: str,
                        res: Resolution) -> tuple:
        """A query "M H" (modifier M, head H) names a kind of H, not what M names, nor another H:
        - the class is M's own object ("printer paper" / printer, "ski poles" / skis, "bird cage" / bird): no match;
        - the class shares M but its head is unrelated to H ("sports shoes" / sports bag, "wine rack" / wine glass):
          only wording closer than strict_text_score;
        - the class is M' H with M' a sibling of M (`_contrast`: "baseball bat" for "cricket bat"): no match.
        `best` is the class's (score, via, concept) so far; returns it or the guarded one."""
        if best[1] == "concept" and self._concept_rule(res, best[2] or "").split("+")[0] in ("exact", "head",
                                                                                           "spelling"):
            return best    # the whole phrase is a name of the class's own concept ("remote control", "tv set")
        if any(e.ancestors.get(sy, 99) <= WN_BROAD_DEPTH for sy in self.wordnet.senses(q_head)[:2]):
            return best    # the class is a kind of the head ("tablet computer": a tablet is a computer)
        label_words = normalize(e.label).split()
        label = " ".join(label_words)
        mod = " ".join(q_mods)
        strict = self.config.strict_text_score
        text_only = (t, "text", None) if t >= strict else (0.0, "none", None)
        forms = {label} | set(singular_candidates(label))

        def plural_of(w: str) -> set[str]:
            return {w, w + "s", w + "es"}
        if plural_of(mod) & forms or (len(label_words) == 1 and plural_of(q_mods[-1]) & forms) or any(
                self.vocab.concepts[j].id in e.concepts for j in self.vocab.lookup(mod)):
            return (0.0, "none", None)
        if len(label_words) > 1 and set(label_words[:-1]) & set(q_mods) and \
                not self._heads_related(q_head, label_words[-1]):
            return best if best[0] >= strict and best[1] == "text" else text_only
        if len(q_mods) == 1 and len(label_words) == 2 and label_words[0] != q_mods[0] and \
                self._heads_related(q_head, label_words[1]) and self._contrast(q_mods[0], label_words[0]):
            return (0.0, "none", None)
        return best

    def _contrast(self, a: str, b: str) -> bool:
        """Two modifiers that are kinds of one thing (WordNet's first senses under one parent, at most two levels
        up from each: "cricket" / "baseball", "badminton" / "tennis") make two contrasting kinds of the head: a
        cricket bat is not a baseball bat."""
        wn = self.wordnet
        sa, sb = wn.senses(a)[:1], wn.senses(b)[:1]
        if not sa or not sb or sa == sb:
            return False
        return bool(set(wn.ancestors(sa[0], depth=WN_SIBLING_DEPTH)) & set(wn.ancestors(sb[0], depth=WN_SIBLING_DEPTH)))

    def _is_description(self, res: Resolution) -> bool:
        """A text that describes a thing rather than naming it: a clause after the head ("place to sleep",
        "cabinet for clothes") or a head that says nothing of what it is ("something", "a thing"); a name with
        a clause in it ("chest of drawers") is a name."""
        words = res.normalized.split()
        if not words or self.vocab.lookup(res.normalized) or self.wordnet.senses(res.normalized):
            return False   # punctuation only ("%") normalises to nothing: nothing to describe
        if words[0] in FREE_RELATIVES:
            return True    # a free relative clause: "where I hang my clothes", "what I sit on"
        pre, post = split_head(res.normalized)
        return bool(post) or bool(pre) and pre.split()[-1] in LIGHT_NOUNS

    def gloss_texts(self) -> list[tuple[int, int, str]]:
        """(entry index, levels down, gloss) a description is compared with: the WordNet gloss definitions of each class's
        synsets and of their kinds down to GLOSS_KIND_DEPTH levels (at most GLOSS_PER_CLASS per class)."""
        wn = self.wordnet
        out: list[tuple[int, int, str]] = []
        for i, e in enumerate(self.entries):
            syns = dict.fromkeys(sorted(e.synsets), 0)
            for sy in sorted(e.synsets):
                kinds = sorted((d, k) for k, d in wn.descendants(sy, depth=GLOSS_KIND_DEPTH).items())
                for d, k in kinds[:GLOSS_PER_CLASS]:
                    syns.setdefault(k, d)
            glosses: dict[str, int] = {}
            for sy, d in syns.items():
                if wn.gloss(sy):
                    glosses.setdefault(wn.gloss(sy), d)
            out += [(i, d, g) for g, d in list(glosses.items())[:GLOSS_PER_CLASS]]
        return out

    def prepare_glosses(self) -> int:
        """Embeds the classes' glosses, and files the uses table's things under the classes, now (else at the
        first description); returns how many glosses there are."""
        self._uses_entries()
        return len(self._gloss_index()[1])

    def _gloss_index(self) -> tuple[np.ndarray, np.ndarray]:
        """((G, D) gloss vectors, each scaled by GLOSS_KIND_DISCOUNT per level down; (G,) entry index)."""
        if self._gloss is None:
            rows = self.gloss_texts()
            vecs = gloss_vectors(self.embedder, [g for _, _, g in rows]).reshape(len(rows), -1)
            weight = np.asarray([GLOSS_KIND_DISCOUNT ** d for _, d, _ in rows], np.float32)
            owner = np.asarray([i for i, _, _ in rows], np.int64)
            with self._lock:
                self._gloss = (np.ascontiguousarray(vecs * weight[:, None]), owner)
        return self._gloss

    def _own_gloss_stems(self, i: int) -> set[str]:
        """Content-word stems of a class's own definitions: its LVIS definitions and its synsets' glosses (not
        its kinds': a broad class's kinds' glosses hold most words)."""
        e = self.entries[i]
        texts = [self.vocab.concept(c).definition for c in e.concepts] + [self.wordnet.gloss(sy) for sy in e.synsets]
        return set().union(*(content_stems(t) for t in texts if t)) if any(texts) else set()

    def _description_fit(self, res: Resolution, vec: np.ndarray) -> tuple[np.ndarray, list[int], set[str]]:
        """(each class's description cosine: the best of its LVIS definitions' and its glosses' (-1 when it has
        none); each class's count of the description's content words its own definitions share; those words)."""
        V = self.resolver._vectors
        sims = np.asarray([float(np.max(V[r] @ vec)) if len(r) else -1.0 for r in self._def_rows], np.float32)
        gv, owner = self._gloss_index()
        if len(owner):
            np.maximum.at(sims, owner, gv @ np.asarray(vec, np.float32))
        pre, post = split_head(res.normalized)
        head = set(pre.split()[-1:]) if pre and res.normalized.split()[0] not in FREE_RELATIVES else set()
        words = content_stems(res.normalized) - {stem(w) for w in head}
        shared = [len(words & self._own_gloss_stems(i)) if words else 0 for i in range(len(self.entries))]
        return sims, shared, words

    def _fit_description(self, ranked: list[ClassScore], res: Resolution, vec: np.ndarray) -> list[ClassScore] | None:
        """A description whose head is a broad word ("the seat with arms", "a machine that makes coffee") names a
        kind of it that the clause fits: among the classes the head covers (`_broad_reading`, accepted), the one whose
        own definition shares a content word of the description (GLOSS_WORD_BONUS each, GLOSS_WORDS_MAX at most) or whose
        glosses are DESCRIPTION_FIT close, best first. Returns `ranked` with that class first, unchanged when the
        top class has no definition to judge it by, or None when every one has and none fits (the thing
        described is not here)."""
        cfg = self.config
        cands = [c for c in ranked if self._broad_reading(c, res) and c.score >= cfg.accept_score]
        sims, shared, _words = self._description_fit(res, vec)
        idx = {e.label: i for i, e in enumerate(self.entries)}
        if sims[idx[ranked[0].label]] <= -1.0:
            return ranked
        fits: dict[str, float] = {}
        judged = True
        for c in cands:
            i = idx[c.label]
            if sims[i] <= -1.0:
                judged = False
            elif shared[i] or sims[i] >= DESCRIPTION_FIT:
                fits[c.label] = float(sims[i]) + GLOSS_WORD_BONUS * min(shared[i], GLOSS_WORDS_MAX)
        if not fits:
            return ranked if not judged else None
        best = max(fits, key=lambda k: (fits[k], k == ranked[0].label))
        if best == ranked[0].label:
            return ranked
        moved = next(c for c in ranked if c.label == best)
        return [ClassScore(best, ranked[0].score, "definition", moved.concept_id, moved.text_score)] + \
            [c for c in ranked if c.label != best]

    def _broad_reading(self, c: ClassScore, res: Resolution) -> bool:
        """The class matched through a broad head (it is a kind of what the head names) or through a WordNet
        synonym of one of the head's senses ("machine" is also a car): readings a description's clause must bear
        out, where the head's own name for the class needs none."""
        return c.via == "hypernym" or (c.via == "concept" and "wordnet" in self._concept_rule(res, c.concept_id or ""))

    def _descriptive_clause(self, res: Resolution) -> bool:
        """The text is a head with a clause saying what the thing is or does ("the seat with arms", "a machine
        that makes coffee", "the bag I carry on my back"), not only where it is ("the bottle on the desk")."""
        if not self._is_description(res):
            return False
        words = res.normalized.split()
        if words[0] in FREE_RELATIVES:
            return True
        _pre, post = split_head(res.normalized)
        return bool(post) and not any(post == l or post.startswith(l + " ") for l in LOCATIVES)

    def _mentioned(self, res: Resolution) -> set[int]:
        """Entries a description names beside the thing it describes: a class whose name (or one of its concepts'
        forms) is in the clause after the head ("the soft square thing on the couch", "the cabinet under the tv")
        is where the described thing is, not the thing; one the head itself names is the thing. Only after a head
        that names a thing (a light noun, or a noun with a physical sense): "where's the remote?" asks for the
        remote, and in "carry-on suitcase" the suitcase is the thing."""
        pre, post = split_head(res.normalized)
        if not post or post.startswith("of ") or not pre:
            return set()   # "slice of pizza", "pair of skis": what follows "of" may be the thing itself
        head = pre.split()[-1]
        if head not in LIGHT_NOUNS and not any(self.wordnet.gloss(sy) for sy in self.wordnet.senses(head)[:_CLASS_SENSES]):
            return set()
        post_words = f" {post} "
        pre_words = f" {pre} "
        out: set[int] = set()
        for i, e in enumerate(self.entries):
            forms = {normalize(e.label)} | {f for c in e.concepts for f in self.vocab.concept(c).forms[:4]}
            forms |= {f for sy in e.synsets for f in self.wordnet.lemmas(sy)[:4]}
            forms = {v for f in forms if f for v in [f] + [f + "s", f + "es"]}
            if any(f" {f} " in post_words for f in forms) and not any(f" {f} " in pre_words for f in forms):
                out.add(i)
        return out

    def _described_class(self, vec: np.ndarray, res: Resolution, *,
                         exclude: set[int] = frozenset()) -> tuple[int, float] | None:
        """(entry index, cosine) of the class whose LVIS definition or WordNet glosses (its synsets' and their
        kinds') are closest to the whole text, when it reaches description_score and leads every other class by
        description_margin; classes the text names beside the described thing (`_mentioned`), and `exclude`
        (entry indices), are left out; else None. A shared content word adds GLOSS_WORD_BONUS (GLOSS_WORDS_MAX at most)."""
        cfg = self.config
        if not self.entries:
            return None
        sims, shared, _words = self._description_fit(res, vec)
        sims = np.where(sims > -1.0, sims + GLOSS_WORD_BONUS * np.minimum(np.asarray(shared, np.float32), GLOSS_WORDS_MAX), sims)
        for i in self._mentioned(res) | set(exclude):
            sims[i] = -1.0
        order = np.argsort(-sims, kind="stable")
        best = float(sims[order[0]])
        second = float(sims[order[1]]) if len(order) > 1 else -1.0
        if best >= cfg.description_score and best - second >= cfg.description_margin:
            return int(order[0]), best
        return None

    @staticmethod
    def _concept_rule(res: Resolution, concept_id: str) -> str:
        return next((h.rule for h in res.concepts if h.concept_id == concept_id), "")

    def _typo_of_class(self, res: Resolution) -> tuple[str, int] | None:
        """A class whose name (or a form of its concept) the whole query is a misspelling of, within 1 edit from 4
        letters, 2 from 8 ("lamo", "trash bni"); None when the query is a real word or no single class is close."""
        q = res.normalized
        if len(q) < 4 or self.wordnet.senses(q) or self.vocab.lookup(q):
            return None
        k = 1 if len(q) < 8 else 2
        hits: dict[int, int] = {}
        for i, e in enumerate(self.entries):
            for f in self._class_forms[i]:
                if abs(len(f) - len(q)) <= k:
                    d = edit_distance_reference(q, f)
                    if d <= k:
                        hits[i] = min(hits.get(i, d), d)
        if not hits:
            return None
        best = min(hits.values())
        winners = [i for i, d in hits.items() if d == best]
        return (self.entries[winners[0]].label, best) if len(winners) == 1 else None

    @property
    def brands(self) -> Brands:
        return packaged_brands()

    @property
    def uses(self) -> Uses:
        if self._uses is None:
            self._uses = packaged_uses()
        return self._uses

    def _uses_entries(self) -> dict[str, tuple[tuple[int, ...], tuple[int, ...]]]:
        """Each thing of the uses table -> (the entries it may be: a concept in common, or the class is more
        general: "dining table" is a table; the entries that are a kind of it: "oven" over a microwave). The
        second kind is no rival thing for a description to be, nor the class it found."""
        if self._use_classes is None:
            out: dict[str, tuple[tuple[int, ...], tuple[int, ...]]] = {}
            for noun in self.uses.cues:
                ids = self.vocab.lookup_ids(noun)
                broader = {g for cid in ids for g, w in self._hypernyms(cid).items() if w >= 1.0}
                out[noun] = (tuple(i for i, e in enumerate(self.entries) if ids & e.concepts)
                             or tuple(i for i, e in enumerate(self.entries) if broader & e.concepts),
                             tuple(i for i, e in enumerate(self.entries) if ids & set(e.hypernyms)))
            self._use_classes = out
        return self._use_classes

    def _used_class(self, res: Resolution, *, exclude: set[int] = frozenset()) -> _UseReading | None:
        """A description read through what things are for (`_uses`): the class when the thing
        whose cue words the description shares most (USE_MIN_SCORE at least, USE_MARGIN ahead of any thing that is
        another class, and no less than any thing no class is) is a class of the map; the thing alone (entry None)
        when it is no class, shares USE_ABSENT_WORDS words or more and scores USE_MARGIN above every class (the described
        thing is absent); else None. Words of a place ("by the door", "at my desk") and classes the text names
        beside the thing (`_mentioned`) are left out."""
        words = cue_stems(_PLACE_PHRASE.sub(" ", f" {res.normalized} "))
        hits = self.uses.scores(words)
        if not hits:
            return None
        owners = self._uses_entries()
        mentioned = self._mentioned(res) | set(exclude)
        best_class: dict[int, UseHit] = {}
        best_absent: UseHit | None = None
        for h in hits:
            may_be, kinds = owners.get(h.noun, ((), ()))
            if not may_be and not kinds:
                best_absent = best_absent or h
            for i in may_be:
                if i not in mentioned and i not in best_class:
                    best_class[i] = h
        ranked = sorted(best_class.items(), key=lambda kv: (-kv[1].score, kv[0]))
        top = ranked[0] if ranked else None
        second = ranked[1][1].score if len(ranked) > 1 else 0.0
        if top is not None and top[1].score >= USE_MIN_SCORE and top[1].score - second >= USE_MARGIN \
                and (best_absent is None or best_absent.score <= top[1].score):
            return _UseReading(*top)
        if best_absent is not None and best_absent.score >= USE_MIN_SCORE and \
                len(best_absent.words) >= USE_ABSENT_WORDS and \
                best_absent.score - (top[1].score if top else 0.0) >= USE_MARGIN:
            return _UseReading(None, best_absent)
        return None

    @property
    def regional(self) -> Regional:
        if self._regional is None:
            self._regional = packaged_regional()
        return self._regional

    @property
    def bilingual(self) -> Bilingual:
        if self._bilingual is None:
            self._bilingual = installed_bilingual()
        return self._bilingual

    def _is_english(self, phrase: str) -> bool:
        """The phrase is a word or name the English lexicons know (a vocabulary form, a WordNet noun, a real word)."""
        return bool(self.vocab.lookup(phrase) or self.wordnet.senses(phrase)
                    or all(w in self.vocab.real_words for w in phrase.split()))

    def match(self, text: str, *, vec: np.ndarray | None = None) -> ClassMatch:
        """The query's classes (module doc); a word of another language that English does not know ("silla",
        "Fernseher", "handy"), or knows only as a rare noun naming nothing in the map ("mesa", "tapis"), is matched
        through its dictionary translations (`_bilingual`), a foreign article dropped ("la cama"): the translation
        that matches a class best answers (dictionary order breaking ties), rule "translation". A foreign compound
        the dictionaries lack whole is read from its words' translations (`_composed_readings`)."""
        m = self._match(text, vec=vec)
        q = m.resolution.normalized
        branded = self.brands.rewrite(q) if q else None
        # A common noun of English (a WordNet noun: "thermos", "chesterfield") keeps its own reading first; a brand
        # only a tag list knows ("iphone") is the brand.
        common = bool(self.wordnet.senses(q))
        if branded is not None and branded[0] and (m.verdict != "matched" or not common):
            # A brand names its kind of thing, or only narrows the noun after it (`_brands`): the rewritten
            # phrase answers when it matches, an English reading the vocabulary knows otherwise.
            bm = self._match(branded[0])
            if bm.verdict == "matched" or not self._is_english(q):
                c = bm.concept
                concept = ConceptHit(c.concept_id, c.name, c.score, f"brand+{c.rule}") if c else None
                return ClassMatch(text, bm.verdict, bm.classes, bm.score, concept, m.resolution, bm.ranked)
        regional = self.regional.rewrite(q) if q else None
        # A word that named a class outright, or that the vocabulary already reads as the common noun's own concept
        # ("fridge"), is answered as it is.
        read_as_is = m.concept is not None and (
            (m.verdict == "matched" and m.concept.rule == "exact")
            or (m.verdict != "unknown" and regional is not None
                and m.concept.concept_id in self.vocab.lookup_ids(regional)))
        if regional is not None and not read_as_is:
            # A regional word ("holdall", "kitchen roll", "the hob") is its common noun: that reading answers
            # unless the word named a class outright; it says "absent" only where the word found no class at all.
            rm = self._match(regional)
            if rm.verdict == "matched" or (rm.verdict == "absent" and m.verdict != "matched"):
                c = rm.concept
                concept = ConceptHit(c.concept_id, c.name, c.score, f"regional+{c.rule}") if c else None
                return ClassMatch(text, rm.verdict, rm.classes, rm.score, concept, m.resolution, rm.ranked)
        if not q or len(q.split()) > 3:
            return m
        words = q.split()
        # "la cama", "das Bett": a foreign article before words English does not know as a phrase.
        article = len(words) > 1 and words[0] in FOREIGN_ARTICLES and not self._is_english(q)
        if article:
            q, words = " ".join(words[1:]), words[1:]
        english = not article and self._is_english(q)
        if m.verdict == "matched" and (english or (m.concept is not None
                                                   and m.concept.rule in ("exact", "head", "modifiers"))):
            return m
        # A word English knows only as a rare WordNet noun or a real word ("mesa", "persona", "cortina", "tapis"),
        # naming no thing of this map, may be a word of another language that does: its translations are read too.
        # A vocabulary name ("lamp", "lion") keeps its English reading.
        if english and (m.verdict == "matched" or self.vocab.lookup(q)):
            return m
        # The weaker readings: one through German is not for an English word ("rug" is no Dutch back), and neither it
        # nor a romaji or Hindi key's reading for a respelt class name ("zebar", "diinng table"); a word respelt
        # into some other thing the class is only related to ("kuma" ~ puma ~ cat) may still be foreign.
        respelt = (m.verdict == "matched" and m.concept is not None and m.concept.rule == "spelling"
                   and (m.concept.name == normalize(m.classes[0]) or m.concept.concept_id in
                        self.vocab.lookup_ids(m.classes[0])))
        readings = [(t, 1.0) for t in self.bilingual.translate(q, pivot=not (respelt or english),
                                                                romanised=not respelt)]
        composed = not readings and not english and not respelt and (len(words) > 1 or m.verdict != "matched")
        if composed:
            readings = self._composed_readings(words)
        if not readings:
            return m
        # A split of one word is a guess: it answers only where its reading names a class outright.
        floor = COMPOUND_SPLIT_SCORE if composed and len(words) == 1 else 0.0
        best, absent = None, None
        vecs = self._reading_vectors([t for t, _ in readings])
        for i, (t, w) in enumerate(readings):
            if best is not None and w < 1.0:
                break      # a compound's head alone only when no reading of the whole compound names a class
            tm = self._match(t, vec=vecs(i))
            if tm.verdict == "matched" and (tm.score or 0.0) >= floor:
                # Every translation is a sense of the word: the one naming a class best answers ("Koffer" is a
                # suitcase before it is a fool), the dictionary's order breaking ties.
                weighted = (tm.score or 0.0) * w
                if best is None or weighted > best[0]:
                    best = (weighted, tm)
                if (tm.score or 0.0) >= TRANSLATION_SURE:
                    break
            elif tm.verdict == "absent" and absent is None and not composed:
                absent = tm        # (a reading pieced together from words is no ground to say "absent")
        if best is not None:
            score, tm = best
            c = tm.concept
            concept = ConceptHit(c.concept_id, c.name, c.score * TRANSLATION_WEIGHT, "translation") if c else None
            return ClassMatch(text, "matched", tm.classes, score * TRANSLATION_WEIGHT, concept, m.resolution,
                              tm.ranked)
        if m.verdict == "matched" or absent is None or (english and m.verdict == "absent"):
            return m       # a respelt word that is also some language's headword keeps its English reading
        c = absent.concept
        concept = ConceptHit(c.concept_id, c.name, c.score * TRANSLATION_WEIGHT, "translation") if c else None
        return ClassMatch(text, "absent", (), m.score, concept, m.resolution, m.ranked)

    def _reading_vectors(self, texts: list[str]):
        """i -> the embedding of texts[i]: the first alone (it often answers), the rest in one batch when asked for,
        since a foreign word's readings are many (a compound's, 20 and more) and one call per text cost ~5 ms each."""
        vecs: dict[int, np.ndarray] = {}

        def vec(i: int) -> np.ndarray:
            if i not in vecs:
                batch = [i] if i == 0 else list(range(i, len(texts)))
                out = self.embedder.embed([normalize(texts[j]) or texts[j] for j in batch])
                for j, v in zip(batch, out):
                    vecs[j] = np.asarray(v, np.float32)
            return vecs[i]

        return vec

    def _composed_readings(self, words: list[str]) -> list[tuple[str, float]]:
        """English readings of a foreign compound the dictionaries lack as a whole, from its words' translations
        (each word's first COMPOSED_PER_WORD, or the word itself where English knows it: "surf", "stop"), weighted:
        head LINK modifier ("silla de oficina", "verre a vin") -> "modifier head" ("office chair", "wine glass"),
        then, only when none of those names a class, the head alone at HEAD_ONLY_WEIGHT ("cama de casal" is at
        least a bed); a noun and its adjective ("ordinateur portable") -> "adjective noun" either way round; one
        word not known whole (only when its English reading names no class) -> "modifier head" from its two parts
        (Germanic closed compounds), taken only where it names a class outright (COMPOUND_SPLIT_SCORE)."""
        def tr(w: str) -> list[str]:
            out = list(self.bilingual.translate(w)[:COMPOSED_PER_WORD])
            if self._is_english(w) and w not in out:
                out.append(w)
            return out

        if len(words) == 1:
            # A Germanic closed compound, head last ("Schreibtischlampe", "wasmand"): a modifier and a head the
            # dictionaries know, a linking s / e / n between them dropped, a Dutch diminutive's -je too.
            w = words[0]
            out: list[tuple[str, float]] = []
            for i in range(COMPOUND_PART_MIN, len(w) - COMPOUND_PART_MIN + 1):
                mod, head = w[:i], w[i:]
                th = self.bilingual.translate(head)[:COMPOUND_PART_SENSES] or (
                    self.bilingual.translate(head[:-2])[:COMPOUND_PART_SENSES] if head.endswith("je") else [])
                if not th:
                    continue
                tm = self.bilingual.translate(mod)[:COMPOUND_PART_SENSES] or (
                    self.bilingual.translate(mod[:-1])[:COMPOUND_PART_SENSES] if mod[-1] in "sen" else [])
                if not tm:
                    continue
                out += [(f"{a} {b}", 1.0) for b in th for a in tm]
                if len(out) >= 2 * COMPOUND_PART_SENSES ** 2:
                    break
            return out
        if len(words) == 3 and words[1] in COMPOUND_LINKS:
            heads, mods = tr(words[0]), tr(words[2])
            return [(f"{mo} {h}", 1.0) for h in heads for mo in mods] + [(h, HEAD_ONLY_WEIGHT) for h in heads]
        if len(words) == 2 and not all(self._is_english(w) for w in words):
            # ... only with a word English does not know: "desk fan", "tv remote" are English compounds
            a, b = tr(words[0]), tr(words[1])
            return [(f"{y} {x}", 1.0) for x in a for y in b] + [(f"{x} {y}", 1.0) for x in a for y in b]
        return []

    def _match(self, text: str, *, vec: np.ndarray | None = None) -> ClassMatch:
        cfg = self.config
        if vec is None:
            vec = np.asarray(self.embedder.embed([normalize(text) or text])[0], np.float32)
        res = self.resolver.resolve(text, vec=vec)
        text_sim = np.full(len(self.entries), -1.0, np.float32)
        if len(self._text_owner):
            np.maximum.at(text_sim, self._text_owner,
                          np.einsum("ij,j->i", self._text_vecs, np.asarray(vec, np.float32)))
            # A cosine of unit vectors is at most 1; float32 rounding can give 1.0000001, which would outrank an
            # exact concept (score 1.0) with mere wording and send the class through the wording guards.
            np.minimum(text_sim, 1.0, out=text_sim)
        wn = self.wordnet
        q_senses, noun_mods = self._query_synsets(res)
        if noun_mods:
            q_senses = self._senses_in_context(q_senses, vec)
        kind_of_head = bool(noun_mods)
        # "laptop bag", "umbrella stand": the modifier is a thing of its own, so the compound is its own kind of
        # the head, not any other kind of it a map holds (a backpack, a tv stand).
        mod_ids = self.vocab.lookup_ids(" ".join(noun_mods)) if kind_of_head else set()
        mod_is_thing = kind_of_head and (any(self.vocab.concept(c).definition for c in mod_ids)
                                         or self._names_a_thing(" ".join(noun_mods)))
        # The query names a WordNet noun as a whole (not just its head): what it is, is known.
        wn_named = bool(q_senses) and not kind_of_head
        # A compound known as a whole name ("desk phone", "ink cartridge") is no more its first word's object than
        # an unknown compound is: a class its modifier names is not it.
        whole_words = split_head(res.normalized)[0].split()
        # So is a compound the vocabulary itself names ("toilet paper" is toilet tissue, "mouse pad" a mousepad,
        # "bird cage" a birdcage): a thing of its own, not the thing its first word names.
        compound_mod_ids: set[str] = set()
        whole_known = bool(self.vocab.lookup(" ".join(whole_words))) and any(
            h.rule == "exact" and h.score >= 1.0 for h in res.lexical)
        if (wn_named or whole_known) and len(whole_words) > 1:
            compound_mod_ids = self.vocab.lookup_ids(" ".join(whole_words[:-1]))
        elif (wn_named or whole_known) and len(whole_words) == 1:
            split = self.vocab.split_closed_compound(whole_words[0])
            if split is not None:
                compound_mod_ids = self.vocab.lookup_ids(split[0])
        compound_mod_ids -= {h.concept_id for h in res.lexical}
        # An LVIS category (disjoint from the others by construction) takes another category's class only when
        # the embedding puts them this close; a word only WordNet knows ("foliage") leans on the embedding more.
        q_named_category = any(self.vocab.concept(h.concept_id).definition for h in res.lexical if h.score >= 0.9)
        lexical_query = any(h.score >= 0.9 for h in res.lexical)
        # A confidently named thing relates to classes through its own concepts; the embedding's neighbours may
        # still name a class directly ("closet" ~ wardrobe) but not through the hierarchy ("sofa" ~ furniture).
        graph = res.lexical if lexical_query else res.concepts
        # ... nor, below the strict score, stand in for the thing the query named ("goat" ~ sheep 0.63).
        named_concepts = [h for h in res.concepts if (h.rule != "embedding"
                          or not q_named_category or h.score >= cfg.named_embedding_score)
                          # a kind of a head is not every thing the head's broader word covers
                          and not (kind_of_head and h.rule.endswith("wordnet-general"))]
        q_hyper: dict[str, tuple[float, str]] = {}     # concepts more general than the query's
        for h in graph:
            for g, w in self._hypernyms(h.concept_id).items():
                s = h.score * w
                if g not in q_hyper or s > q_hyper[g][0]:
                    q_hyper[g] = (s, h.concept_id)
        confident = [h for h in res.lexical if h.score >= 0.9]
        q_defined = any(self.vocab.concept(h.concept_id).definition for h in confident)
        # Sibling matches only between tags without definitions: LVIS categories are disjoint by construction
        # ("armchair" is not an "office chair"), RAM tags overlap ("swivel chair", "office chair").
        q_heads: dict[str, float] = {}
        for h in res.lexical:
            c = self.vocab.concept(h.concept_id)
            for j in (self._compound_heads(c.name) + self._compound_heads(res.phrase or res.normalized)
                      + (self.vocab.lookup(c.genus) if c.genus else [])):
                q_heads[self.vocab.concepts[j].id] = max(q_heads.get(self.vocab.concepts[j].id, 0.0), h.score)
        # An LVIS category relates to classes through its definition (its genus) and its synset's names; a word
        # the categories lack, or a tag without a definition ("monstera", "cactus"), through WordNet's hierarchy.
        q_lvis = any(self.vocab.concept(h.concept_id).definition and h.rule in ("exact", "head", "spelling",
                                                                                 "modifiers") for h in confident)
        # Any sense of the word itself may be a class's synset: "closet" is LVIS's cupboard and WordNet's wardrobe.
        word_senses = wn.senses(split_head(res.normalized)[0]) if not kind_of_head else []
        if q_lvis:
            # LVIS names the sense: its synset, not the word's most frequent sense ("banana" is first the plant).
            q_senses = list(dict.fromkeys(wn.concept[h.concept_id] for h in confident
                                          if h.concept_id in wn.concept and h.concept_id.startswith("lvis:")))
            kind_of_head = False
        placed = bool(q_senses)
        # The query as modifier(s) + head noun ("toilet brush", "sports shoes"), plain attributes left out.
        q_mods = [w for w in whole_words[:-1] if w not in ATTRIBUTES and not w.isdigit()]
        q_head = whole_words[-1] if whole_words else ""
        ranked = []
        for i, e in enumerate(self.entries):
            t = float(text_sim[i])
            best = (0.0, "none", None)
            for h in named_concepts:
                if h.concept_id in e.concepts and h.score > best[0]:
                    best = (h.score, "concept", h.concept_id)
            below = False     # the class is a kind of the query's head ("bag" -> backpack)
            for h in graph:
                w = e.hypernyms.get(h.concept_id)
                below = below or bool(w)
                if w and h.score * w * HYPERNYM_WEIGHT > best[0] and not mod_is_thing:
                    best = (h.score * w * HYPERNYM_WEIGHT, "hypernym", h.concept_id)
            for cid in e.concepts:
                if cid in q_hyper and q_hyper[cid][0] * HYPONYM_WEIGHT > best[0]:
                    best = (q_hyper[cid][0] * HYPONYM_WEIGHT, "hyponym", q_hyper[cid][1])
            # WordNet files the two side by side, under one parent at most two levels up: two kinds of one thing
            # ("goat" / sheep, "dresser" / wardrobe, "hot water bottle" / water bottle), so a neighbour in wording
            # or embedding is another thing unless worded almost alike. (Kin further apart, "kitten" / cat, WordNet
            # files by another facet: there the embedding still speaks.)
            wn_apart = False
            if placed and e.synsets:
                s, via = self._wordnet_score(e, q_senses, kind_of_head)
                if s == 0 and any(sy in e.synsets for sy in word_senses):
                    s, via = WN_SYNONYM * WN_OTHER_SENSE, "concept"
                wn_apart = s == 0 and not kind_of_head and any(
                    e.ancestors.get(a, 99) <= WN_SIBLING_DEPTH
                    for a, d in wn.ancestors(q_senses[0], depth=WN_SIBLING_DEPTH).items())
                if s > best[0]:
                    best = (s, via, next((h.concept_id for h in res.lexical), None))
                # The whole phrase is its own name ("hot water bottle"): what its last words name ("water bottle"),
                # or what the embedding puts near it, is not what it is.
                if wn_apart and best[1] == "concept" and best[2] is not None and best[0] < cfg.strict_text_score \
                        and not self._concept_rule(res, best[2]).startswith(("exact", "head", "spelling")):
                    best = (0.0, "none", None)
            if t >= cfg.sibling_text_score and not (e.defined or q_defined):
                # Two kinds of the same thing ("swivel chair", "office chair"), when their wording agrees too.
                for g in e.heads:
                    if g in q_heads and q_heads[g] * SIBLING_WEIGHT > best[0]:
                        best = (q_heads[g] * SIBLING_WEIGHT, "sibling", g)
            if lexical_query and e.lexical:
                gate = cfg.strict_text_score if (q_defined and e.defined) else cfg.named_text_score
            elif kind_of_head:
                # A kind of a known head ("night table", "desk fan"): a class that is that head or a kind of it may
                # match on wording; any other class (the desk the fan stands on) only on very close wording.
                below = below or any(e.ancestors.get(sy, 99) <= WN_BROAD_DEPTH for sy in q_senses[:1])
                # The modifier's own object (the desk under "desk fan") is no match; nor, when the modifier is a
                # thing of its own ("laptop bag"), another kind of the head (a backpack) or anything else.
                # ... unless that object is itself a kind of the head ("tablet pc": the tablet is a computer).
                pulled = (bool(mod_ids & e.concepts) or normalize(e.label) == " ".join(noun_mods)) and not below
                if pulled:
                    best = (0.0, "none", None)
                gate = (cfg.strict_text_score if pulled or (mod_is_thing and best[0] == 0 and not below)
                        or (mod_is_thing and below) else cfg.accept_score)
            elif wn_apart:
                gate = cfg.named_text_score
            else:
                gate = cfg.accept_score
            if t >= gate and t > best[0]:
                best = (t, "text", None)
            if compound_mod_ids & e.concepts and best[1] != "concept" or (
                    compound_mod_ids & e.concepts and self._concept_rule(res, best[2] or "") == "embedding"):
                best = (0.0, "none", None) if t < cfg.strict_text_score else (t, "text", None)
            if q_mods and best[0] > 0 and not below:
                best = self._modifier_guard(e, best, t, q_mods, q_head, res)
            ranked.append(ClassScore(e.label, float(best[0]), best[1], best[2], t))
        # Ties (two classes sharing a concept) go to the closer wording.
        ranked.sort(key=lambda c: (-(c.score + 0.05 * max(c.text_score, 0.0)), c.label))
        if ranked and self._is_description(res):
            # "a thing you sit on to watch tv": the tv is where the described thing is used, not the thing.
            mentioned = {self.entries[i].label for i in self._mentioned(res)}
            if mentioned:
                ranked = [c if c.label not in mentioned else ClassScore(c.label, 0.0, "none", None, c.text_score)
                          for c in ranked]
                ranked.sort(key=lambda c: (-(c.score + 0.05 * max(c.text_score, 0.0)), c.label))
        top = ranked[0] if ranked else None
        unfit: set[int] = set()   # classes a broad head covers that its description does not fit
        if top is not None and top.score >= cfg.accept_score and self._broad_reading(top, res) \
                and self._descriptive_clause(res):
            fitted = self._fit_description(ranked, res, vec)
            if fitted is None:
                unfit = {self.labels.index(c.label) for c in ranked
                         if self._broad_reading(c, res) and c.score >= cfg.accept_score}
                ranked = [c if not (self._broad_reading(c, res) and c.score >= cfg.accept_score)
                          else ClassScore(c.label, 0.0, "none", None, c.text_score) for c in ranked]
                ranked.sort(key=lambda c: (-(c.score + 0.05 * max(c.text_score, 0.0)), c.label))
            else:
                ranked = fitted
            top = ranked[0]
        if top is not None and top.score >= cfg.accept_score and self._descriptive_clause(res):
            # "the comfy seat for one person": of the classes the head reads as, the one the clause says the use
            # of (`_uses`) is the thing.
            used = self._used_class(res, exclude=unfit)
            if used is not None and used.entry is not None and self.entries[used.entry].label != top.label:
                moved = next(c for c in ranked if c.label == self.entries[used.entry].label)
                if moved.score >= cfg.accept_score:
                    ranked = [ClassScore(moved.label, top.score, "use", moved.concept_id, moved.text_score)] + \
                        [c for c in ranked if c.label != moved.label]
                    top = ranked[0]
        # A word the vocabulary does not know, respelt: a class name that close is the likelier word in this map
        # ("lamo" is a lamp here, not a lamb).
        respelt = any(h.rule.startswith("spelling") or h.score < 0.95 for h in res.lexical)
        if (top is None or top.score < cfg.accept_score) and self._is_description(res):
            desc = self._described_class(vec, res, exclude=unfit)
            if desc is not None:
                i, score = desc
                ranked = [ClassScore(self.entries[i].label, score, "definition", None, float(text_sim[i]))] + \
                    [c for c in ranked if c.label != self.entries[i].label]
                concept = next((h for h in res.concepts if h.concept_id in self.entries[i].concepts), res.best)
                return ClassMatch(text, "matched", (self.entries[i].label,), score, concept, res, tuple(ranked))
            used = self._used_class(res, exclude=unfit)
            if used is not None:
                noun = used.hit.noun
                if used.entry is None:
                    # The text describes a thing this map holds none of ("something to iron shirts on").
                    concept = ConceptHit(f"use:{noun}", noun, USE_SCORE, "use")
                    return ClassMatch(text, "absent", (), None if top is None else top.score, concept, res,
                                      tuple(ranked))
                e = self.entries[used.entry]
                ranked = [ClassScore(e.label, USE_SCORE, "use", None, float(text_sim[used.entry]))] + \
                    [c for c in ranked if c.label != e.label]
                concept = next((h for h in res.concepts if h.concept_id in e.concepts), None) or \
                    ConceptHit(f"use:{noun}", noun, USE_SCORE, "use")
                return ClassMatch(text, "matched", (e.label,), USE_SCORE, concept, res, tuple(ranked))
        typo = self._typo_of_class(res) if (respelt or not (lexical_query or kind_of_head)) else None
        if typo is not None and (top is None or top.score < cfg.accept_score or top.label != typo[0]):
            label, dist = typo
            score = 0.92 if dist <= 1 else 0.86
            ranked = [ClassScore(label, score, "spelling", None, float(text_sim[self.labels.index(label)]))] + \
                [c for c in ranked if c.label != label]
            concept = ConceptHit(f"map:{normalize(label)}", label, score, "spelling")
            return ClassMatch(text, "matched", (label,), score, concept, res, tuple(ranked))
        if top is not None and top.score >= cfg.accept_score:
            floor = max(cfg.accept_score, top.score - cfg.class_margin)
            classes = tuple(c.label for c in ranked if c.score >= floor)
            concept = next((h for h in res.concepts if h.concept_id == top.concept_id), res.best)
            return ClassMatch(text, "matched", classes, top.score, concept, res, tuple(ranked))
        genus = self._gloss_genus_class(q_senses) if wn_named and not res.lexical else None
        if genus is not None:
            i, name = genus
            score = WN_KIND * WN_OTHER_SENSE
            ranked = [ClassScore(self.entries[i].label, score, "gloss-genus", None, float(text_sim[i]))] + \
                [c for c in ranked if c.label != self.entries[i].label]
            concept = ConceptHit(f"wordnet:{name}", name, score, "wordnet-gloss")
            return ClassMatch(text, "matched", (self.entries[i].label,), score, concept, res, tuple(ranked))
        understood = res.understood or wn_named or bool(unfit) or (kind_of_head and bool(res.lexical or q_senses))
        verdict = "absent" if understood else "unknown"
        concept = res.lexical[0] if res.lexical else None
        if concept is None and q_senses:
            name = wn.name(q_senses[0])
            concept = ConceptHit(f"wordnet:{name}", name, 0.9, "wordnet")
        concept = concept or res.best
        return ClassMatch(text, verdict, (), None if top is None else top.score, concept, res, tuple(ranked))


def class_concepts_for(labels: Sequence[str], *, embedder, vocab: Vocabulary | None = None) -> dict:
    """What a map stores about its classes (config key "class_concepts"): the vocabulary version and, per label,
    the concept ids the build resolved it to. Old maps without it are resolved when queryd loads them."""
    m = ClassMatcher(labels, embedder=embedder, vocab=vocab)
    return {"vocabulary": (vocab or packaged_vocabulary()).version, "classes": m.class_concepts()}
