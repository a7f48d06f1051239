"""The WordNet 3.0 noun hierarchy shipped with the vocabulary (data/wordnet.json.gz, made by scripts/make_vocab.py).

It places a query word the concepts do not have ("monstera", "seagull", "settee") relative to a map's classes:
the same synset, a kind of a class's synset (its hypernym chain reaches the class), or a more general word for it
(the class's chain reaches the query). Synsets are indices into `names` / `hyper`; `senses(phrase)` returns a
phrase's noun senses most frequent first, with the vocabulary's plural and spacing variants.
"""
from __future__ import annotations

import functools
import gzip
import json
from importlib import resources
from pathlib import Path

from ._errors import VocabularyFileError
from ._lexicon import normalize, surface_variants

# How many levels of hypernyms ancestors() walks up, and caches, per synset (its default depth).
MAX_DEPTH = 12


class NounHierarchy:
    """names: (S,) first lemma per synset; hyper: (S,) hypernym lists; senses: lemma -> synsets in sense order;
    concept: concept id -> synset; gloss: (S,) each synset's gloss definition ("" where none ships: the synsets
    outside 'physical entity')."""

    def __init__(self, names: list[str], hyper: list[list[int]], senses: dict[str, list[int]],
                 concept: dict[str, int], gloss: list[str] | None = None) -> None:
        self.names = names
        self.hyper = hyper
        self.senses_of = senses
        self.concept = concept
        self.glosses = gloss if gloss is not None else [""] * len(names)
        if len(self.glosses) != len(names):
            raise ValueError(f"{len(self.glosses)} glosses for {len(names)} synsets")
        self._anc: dict[int, dict[int, int]] = {}
        self._hypo: list[list[int]] | None = None
        self._lemmas: list[list[str]] | None = None
        self.by_synset: dict[int, list[str]] = {}
        for cid, s in concept.items():
            self.by_synset.setdefault(s, []).append(cid)

    @classmethod
    def load(cls, path: str | Path) -> "NounHierarchy":
        path = Path(path)
        try:
            body = json.loads(gzip.decompress(path.read_bytes()))
        except (OSError, ValueError, EOFError) as exc:
            raise VocabularyFileError(path, f"cannot be read ({exc})") from None
        if not isinstance(body, dict) or body.get("format") != "goslam-wordnet":
            raise VocabularyFileError(path, "is not a goslam WordNet hierarchy (format 'goslam-wordnet')")
        try:
            return cls(list(body["names"]), [list(h) for h in body["hyper"]], dict(body["senses"]),
                       dict(body["concept"]), list(body["gloss"]))
        except (KeyError, TypeError) as exc:
            raise VocabularyFileError(path, f"is missing a field ({exc}; rerun scripts/make_vocab.py)") from None
        except ValueError as exc:
            raise VocabularyFileError(path, f"is malformed ({exc})") from None

    def senses(self, phrase: str) -> list[int]:
        """Noun synsets of the normalised phrase (then of singulars of its last word, then of it with its spaces
        removed), most frequent sense first; [] when WordNet has no such noun."""
        for c in surface_variants(normalize(phrase)):
            hit = self.senses_of.get(c)
            if hit:
                return list(hit)
        return []

    def ancestors(self, synset: int, *, depth: int = MAX_DEPTH) -> dict[int, int]:
        """synset -> levels up (1 = a direct hypernym) of every hypernym within `depth` levels (shortest path)."""
        hit = self._anc.get(synset)
        if hit is None:
            hit = {}
            frontier = [synset]
            for d in range(1, MAX_DEPTH + 1):
                nxt = []
                for o in frontier:
                    for h in self.hyper[o]:
                        if h not in hit:
                            hit[h] = d
                            nxt.append(h)
                frontier = nxt
                if not frontier:
                    break
            self._anc[synset] = hit
        return {s: d for s, d in hit.items() if d <= depth} if depth < MAX_DEPTH else hit

    def ancestors_reference(self, synset: int, *, depth: int = MAX_DEPTH) -> dict[int, int]:
        """The same by trying every synset's upward paths one at a time (slow; for tests)."""
        out: dict[int, int] = {}

        def walk(s: int, d: int) -> None:
            if d > depth:
                return
            for h in self.hyper[s]:
                if h not in out or out[h] > d:
                    out[h] = d
                walk(h, d + 1)

        walk(synset, 1)
        return out

    def name(self, synset: int) -> str:
        return self.names[synset]

    def gloss(self, synset: int) -> str:
        return self.glosses[synset]

    def lemmas(self, synset: int) -> list[str]:
        """Every lemma of the synset (its full synonym set, as queries are normalised), first lemma first."""
        if self._lemmas is None:
            lem: list[list[str]] = [[] for _ in self.names]
            for w, syns in self.senses_of.items():
                for s in syns:
                    lem[s].append(w)
            for s, ws in enumerate(lem):
                first = normalize(self.names[s])
                ws.sort(key=lambda w: (w != first, w))
            self._lemmas = lem
        return self._lemmas[synset]

    def hyponyms(self, synset: int) -> list[int]:
        """The synset's direct hyponyms (kinds of it), in index order."""
        if self._hypo is None:
            hypo: list[list[int]] = [[] for _ in self.names]
            for s, hs in enumerate(self.hyper):
                for h in hs:
                    hypo[h].append(s)
            self._hypo = hypo
        return self._hypo[synset]

    def descendants(self, synset: int, *, depth: int) -> dict[int, int]:
        """synset -> levels down (1 = a direct hyponym) of every kind of it within `depth` levels (shortest path)."""
        out: dict[int, int] = {}
        frontier = [synset]
        for d in range(1, depth + 1):
            nxt = []
            for o in frontier:
                for h in self.hyponyms(o):
                    if h not in out and h != synset:
                        out[h] = d
                        nxt.append(h)
            frontier = nxt
            if not frontier:
                break
        return out


@functools.lru_cache(maxsize=1)
def packaged_hierarchy() -> NounHierarchy:
    """The hierarchy shipped in the package (mapper/vocab/data/wordnet.json.gz)."""
    p = resources.files("mapper.vocab").joinpath("data/wordnet.json.gz")
    return NounHierarchy.load(Path(str(p)))
