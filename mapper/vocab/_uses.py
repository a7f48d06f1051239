"""What everyday things are for (data/uses.tsv, hand-curated; see its header): the words a description uses instead
of a name ("the thing I sit on at my desk", "where I do the washing-up", "the box that keeps the milk cold").

A description's content words (stemmed, function words left out) are scored against each listed thing's cue words,
each shared word weighted by how few things list it (an inverse document frequency: "sit" is shared by every seat,
"swivel" by one). The best-scoring thing is what the text describes; a map class is that thing when one of its
concepts is the thing's, and a described thing that no class of the map is makes the answer "absent".
"""
from __future__ import annotations

import functools
import math
from dataclasses import dataclass
from importlib import resources
from pathlib import Path

from ._errors import VocabularyFileError
from ._lexicon import CLAUSE_STOP, content_stems, normalize
from ._tables import tsv_rows

# A description's words that say nothing of the thing (`CLAUSE_STOP`), and a request's ("I need something to ...").
STOP = CLAUSE_STOP | frozenset("using so if then than just really very some any all need want like".split())


def cue_stems(text: str) -> frozenset[str]:
    """The stems of a text's content words, as the table's cues are read: "where I do the washing-up" -> {"wash"}."""
    return content_stems(text, STOP)


@dataclass(frozen=True)
class UseHit:
    """noun: the described thing (a vocabulary name); score: the summed weights of the cue words it shares with
    the text; words: those words (stems)."""

    noun: str
    score: float
    words: frozenset[str]


class Uses:
    """cues: normalised noun -> its cue words' stems; weight: stem -> inverse document frequency over the nouns."""

    def __init__(self, cues: dict[str, frozenset[str]]) -> None:
        self.cues = cues
        df: dict[str, int] = {}
        for words in cues.values():
            for w in words:
                df[w] = df.get(w, 0) + 1
        n = max(len(cues), 1)
        self.weight = {w: math.log((n + 1) / (k + 0.5)) for w, k in df.items()}
        self._by_word: dict[str, list[str]] = {}
        for noun, words in cues.items():
            for w in words:
                self._by_word.setdefault(w, []).append(noun)

    @classmethod
    def empty(cls) -> "Uses":
        return cls({})

    @classmethod
    def load(cls, path: str | Path) -> "Uses":
        path = Path(path)
        cues: dict[str, frozenset[str]] = {}
        for n, parts, line in tsv_rows(path):
            if len(parts) != 2:
                raise VocabularyFileError(path, f"line {n}: expected 'noun<TAB>cue, cue, ...', got {line!r}")
            noun = normalize(parts[0])
            words = frozenset().union(*(cue_stems(c) for c in parts[1].split(",")))
            if not noun or not words:
                raise VocabularyFileError(path, f"line {n}: empty noun or no cue words")
            # The thing's own name's words are cues too: a description's head says what kind of thing it is
            # ("the machine that washes clothes").
            words |= cue_stems(parts[0])
            if noun in cues:
                raise VocabularyFileError(path, f"line {n}: {noun!r} is listed twice")
            cues[noun] = words
        return cls(cues)

    def scores(self, words: frozenset[str] | set[str]) -> list[UseHit]:
        """Every listed thing sharing a cue word with `words` (stems), best first (ties by noun)."""
        shared: dict[str, set[str]] = {}
        for w in words:
            for noun in self._by_word.get(w, ()):
                shared.setdefault(noun, set()).add(w)
        hits = [UseHit(noun, sum(self.weight[w] for w in ws), frozenset(ws)) for noun, ws in shared.items()]
        return sorted(hits, key=lambda h: (-h.score, h.noun))


@functools.lru_cache(maxsize=1)
def packaged_uses() -> Uses:
    """The table shipped in the package (mapper/vocab/data/uses.tsv)."""
    return Uses.load(Path(str(resources.files("mapper.vocab").joinpath("data/uses.tsv"))))
