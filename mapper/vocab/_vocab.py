"""The concept vocabulary: LVIS v1 categories (names, synonyms, definitions) + Recognize-Anything tags.

Loaded from the package (mapper/vocab/data/concepts.json.gz, made by scripts/make_vocab.py), so nothing outside the
install is needed at build or query time.
"""
from __future__ import annotations

import functools
import gzip
import hashlib
import json
from dataclasses import dataclass
from importlib import resources
from pathlib import Path

from ._errors import VocabularyFileError
from ._lexicon import SpellIndex, normalize, singular_candidates, surface_variants


@dataclass(frozen=True)
class Concept:
    """One vocabulary concept. id: "lvis:<category id>", "ram:<tag>" or "map:<label>" (a map's own class name the
    vocabulary does not know); forms: normalised surface forms, name first; genus: the normalised head phrase of
    the definition (the more general thing, e.g. backpack -> "bag"), "" when unknown. From WordNet (names no LVIS
    category has): wn_synonyms (its synset's other lemmas, "telly" for tv), wn_kinds ((name, levels down): its
    hyponyms, "divan" for sofa), wn_general (its hypernyms' lemmas, "portable computer" for laptop)."""

    id: str
    name: str
    forms: tuple[str, ...]
    definition: str = ""
    genus: str = ""
    synset: str = ""
    wn_synonyms: tuple[str, ...] = ()
    wn_kinds: tuple[tuple[str, int], ...] = ()
    wn_general: tuple[str, ...] = ()


@dataclass(frozen=True)
class WordNetHit:
    """A concept a phrase names through WordNet: relation synonym | kind (the phrase is a kind of the concept) |
    general (the phrase is a more general word for it); depth: levels between them (0 for a synonym)."""

    index: int
    relation: str
    depth: int


class Vocabulary:
    """Concepts with their lookup structures: surface form -> concepts, known words, a spelling index."""

    def __init__(self, concepts: list[Concept], *, version: str, real_words: frozenset[str] = frozenset()) -> None:
        self.concepts = list(concepts)
        self.version = version
        self.real_words = frozenset(real_words)
        self.by_wordnet: dict[str, list[WordNetHit]] = {}
        for i, c in enumerate(self.concepts):
            for f in c.wn_synonyms:
                self.by_wordnet.setdefault(f, []).append(WordNetHit(i, "synonym", 0))
            for f, d in c.wn_kinds:
                self.by_wordnet.setdefault(f, []).append(WordNetHit(i, "kind", d))
            for f in c.wn_general:
                self.by_wordnet.setdefault(f, []).append(WordNetHit(i, "general", 1))
        self.by_id = {c.id: i for i, c in enumerate(self.concepts)}
        self.by_form: dict[str, list[int]] = {}
        for i, c in enumerate(self.concepts):
            for f in c.forms:
                self.by_form.setdefault(f, []).append(i)
        # Closed and open spellings of one compound ("hairdryer", "hair dryer") are one name.
        self.by_joined: dict[str, list[int]] = {}
        for f, idx in self.by_form.items():
            if " " in f:
                self.by_joined.setdefault(f.replace(" ", ""), []).extend(i for i in idx if i not in
                                                                         self.by_joined.get(f.replace(" ", ""), []))
        self.words: dict[str, int] = {}      # word -> rank (LVIS words first: they carry definitions)
        for c in self.concepts:
            for f in c.forms:
                for w in f.split():
                    self.words.setdefault(w, len(self.words))
        self._spell: SpellIndex | None = None

    @classmethod
    def from_concepts(cls, raw: list[dict], *, version: str, real_words: list[str] | None = None) -> "Vocabulary":
        return cls([Concept(r["id"], r["name"], tuple(r["forms"]), r.get("def", ""), r.get("genus", ""),
                            r.get("synset", ""), tuple(r.get("wn_syn", ())),
                            tuple((n, int(d)) for n, d in r.get("wn_kind", ())), tuple(r.get("wn_gen", ()))) for r in raw],
                   version=version, real_words=frozenset(real_words or ()))

    @classmethod
    def load(cls, path: str | Path) -> "Vocabulary":
        """A concepts.json.gz written by scripts/make_vocab.py."""
        path = Path(path)
        try:
            raw = path.read_bytes()
            body = json.loads(gzip.decompress(raw))
        except (OSError, ValueError, EOFError) as exc:
            raise VocabularyFileError(path, f"cannot be read ({exc})") from None
        if not isinstance(body, dict) or body.get("format") != "goslam-vocab" or not isinstance(
                body.get("concepts"), list):
            raise VocabularyFileError(path, "is not a goslam vocabulary (format 'goslam-vocab' with 'concepts')")
        version = hashlib.sha256(json.dumps(body, separators=(",", ":"), sort_keys=True).encode()).hexdigest()[:16]
        try:
            return cls.from_concepts(body["concepts"], version=version, real_words=body.get("real_words"))
        except (KeyError, TypeError, ValueError) as exc:
            raise VocabularyFileError(path, f"has a malformed concept entry ({exc})") from None

    @property
    def spell(self) -> SpellIndex:
        if self._spell is None:
            self._spell = SpellIndex(list(self.words), rank=self.words, real_words=self.real_words)
        return self._spell

    def __len__(self) -> int:
        return len(self.concepts)

    def concept(self, concept_id: str) -> Concept | None:
        i = self.by_id.get(concept_id)
        return None if i is None else self.concepts[i]

    def lookup(self, phrase: str) -> list[int]:
        """Concept indices whose surface form is the normalised phrase, trying singulars of its last word and the
        phrase with its spaces removed ("night stand" -> "nightstand", "back packs" -> "backpack")."""
        p = normalize(phrase)
        for cand in surface_variants(p):
            hit = self.by_form.get(cand)
            if hit:
                return list(hit)
        # A closed compound of a spaced name ("hairdryer" -> "hair dryer"): forms indexed with their spaces removed.
        for cand in [p.replace(" ", "")] + singular_candidates(p.replace(" ", "")) if p else []:
            hit = self.by_joined.get(cand)
            if hit:
                return list(hit)
        return []

    def lookup_ids(self, phrase: str) -> set[str]:
        """The ids of the concepts `lookup` finds for the phrase."""
        return {self.concepts[j].id for j in self.lookup(phrase)}

    def lookup_wordnet(self, phrase: str) -> list[WordNetHit]:
        """What WordNet says the phrase names (same plural and spacing variants as `lookup`), synonyms first, then
        kinds by depth, then general words."""
        for cand in surface_variants(normalize(phrase)):
            hit = self.by_wordnet.get(cand)
            if hit:
                order = {"synonym": 0, "kind": 1, "general": 2}
                return sorted(hit, key=lambda h: (order[h.relation], h.depth, h.index))
        return []

    def split_closed_compound(self, word: str) -> tuple[str, str] | None:
        """(modifier, head) of a one-word compound: a known word of >= 4 letters it ends in, after a known word of
        >= 3 ("houseplant" -> ("house", "plant"), "teaspoon" -> ("tea", "spoon")); the longest head wins."""
        for i in range(3, len(word) - 3):
            if word[:i] in self.words and word[i:] in self.words and self.by_form.get(word[i:]):
                return word[:i], word[i:]
        return None

    def with_map_classes(self, labels: list[str]) -> "Vocabulary":
        """This vocabulary plus a "map:<label>" concept for each class name it does not know as a whole phrase
        (so a map's own names, e.g. "tv stand", are concepts too)."""
        extra = [Concept(f"map:{normalize(l)}", normalize(l), (normalize(l),)) for l in dict.fromkeys(labels)
                 if normalize(l) and not self.lookup(l) and f"map:{normalize(l)}" not in self.by_id]
        if not extra:
            return self
        v = Vocabulary(self.concepts + extra, version=self.version, real_words=self.real_words)
        v._spell = None
        return v


@functools.lru_cache(maxsize=1)
def packaged_vocabulary() -> Vocabulary:
    """The vocabulary shipped in the package (mapper/vocab/data/concepts.json.gz)."""
    p = resources.files("mapper.vocab").joinpath("data/concepts.json.gz")
    return Vocabulary.load(Path(str(p)))
