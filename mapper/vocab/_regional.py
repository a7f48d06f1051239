"""Regional and colloquial words -> the common noun for the same thing (data/regional.tsv, hand-curated; see its
header): "holdall" is a duffel bag, "kitchen roll" a paper towel, "almirah" a wardrobe.

Most of these are no synonym in WordNet or LVIS ("tallboy" is a highboy there, "settee" first a bench), so the
lexicons alone file them under a near neighbour or nowhere. The word is read as its common noun when it is the
query's head, after attributes only ("the blue holdall" -> "blue duffel bag"); plurals fold to the singular.
"""
from __future__ import annotations

import functools
from importlib import resources
from pathlib import Path

from ._errors import VocabularyFileError
from ._lexicon import ATTRIBUTES, normalize, singular_candidates
from ._tables import tsv_rows

MAX_WORDS = 4
REGIONS = frozenset({"uk", "us", "in", "au", "ca", "nz", "ie", "za", "sg", "colloquial", "trade"})


class Regional:
    """table: normalised regional word -> normalised common noun."""

    def __init__(self, table: dict[str, str]) -> None:
        self.table = table
        # Open and closed spellings of a compound are one word ("waste basket", "wastebasket").
        self._joined = {k.replace(" ", ""): v for k, v in table.items()}

    @classmethod
    def empty(cls) -> "Regional":
        return cls({})

    @classmethod
    def load(cls, path: str | Path) -> "Regional":
        path = Path(path)
        table: dict[str, str] = {}
        for n, parts, line in tsv_rows(path):
            if len(parts) != 3 or parts[2].strip() not in REGIONS:
                raise VocabularyFileError(path, f"line {n}: expected 'word<TAB>noun<TAB>region', got {line!r}")
            word, noun = normalize(parts[0]), normalize(parts[1])
            if not word or not noun:
                raise VocabularyFileError(path, f"line {n}: empty word or noun")
            table.setdefault(word, noun)
        return cls(table)

    def _lookup(self, phrase: str) -> str | None:
        words = phrase.split()
        for cand in [phrase] + [" ".join(words[:-1] + [s]) for s in singular_candidates(words[-1])]:
            hit = self.table.get(cand) or self._joined.get(cand.replace(" ", ""))
            if hit is not None:
                return hit
        return None

    def rewrite(self, phrase: str) -> str | None:
        """The phrase with its regional head word as the common noun ("the hob" -> "stove", "red wheelie bin" ->
        "red trash can"), or None when its head is no regional word or something other than attributes precedes
        it ("bin liner" keeps its own reading: the regional word is not its head)."""
        words = normalize(phrase).split()
        for i in range(max(0, len(words) - MAX_WORDS), len(words)):
            if any(w not in ATTRIBUTES for w in words[:i]):
                continue
            noun = self._lookup(" ".join(words[i:]))
            if noun is not None:
                return " ".join(words[:i] + [noun])
        return None


@functools.lru_cache(maxsize=1)
def packaged_regional() -> Regional:
    """The table shipped in the package (mapper/vocab/data/regional.tsv)."""
    return Regional.load(Path(str(resources.files("mapper.vocab").joinpath("data/regional.tsv"))))
