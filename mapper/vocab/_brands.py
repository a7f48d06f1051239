"""Brand and genericised product names -> the everyday noun (data/brands.tsv, hand-curated; see its header).

A brand alone names its kind of thing ("ThinkPad" is a laptop, "Samsonite" a suitcase); a brand before a noun only
narrows that noun ("the JanSport bag" is a bag, "my Stanley bottle" a bottle), like a plain attribute. A maker of
many kinds of things (empty category: "Adidas") is only the second.
"""
from __future__ import annotations

import functools
from importlib import resources
from pathlib import Path

from ._errors import VocabularyFileError
from ._lexicon import ATTRIBUTES, normalize
from ._tables import tsv_rows

MAX_BRAND_WORDS = 3


class Brands:
    """table: normalised brand -> category ("" for a maker of many kinds)."""

    def __init__(self, table: dict[str, str]) -> None:
        self.table = table
        # Closed and open spellings are one name ("hydroflask", "hydro flask").
        self._joined = {k.replace(" ", ""): k for k in table}

    @classmethod
    def load(cls, path: str | Path) -> "Brands":
        path = Path(path)
        table: dict[str, str] = {}
        for n, parts, line in tsv_rows(path):
            if len(parts) > 2:
                raise VocabularyFileError(path, f"line {n}: expected 'brand<TAB>category', got {line!r}")
            brand = normalize(parts[0])
            if not brand:
                raise VocabularyFileError(path, f"line {n}: empty brand")
            table[brand] = normalize(parts[1]) if len(parts) == 2 else ""
        return cls(table)

    def _brand_at(self, words: list[str], i: int) -> tuple[str, int] | None:
        for n in range(min(MAX_BRAND_WORDS, len(words) - i), 0, -1):
            cand = " ".join(words[i:i + n])
            key = cand if cand in self.table else self._joined.get(cand.replace(" ", ""))
            if key is not None:
                return key, n
        return None

    def rewrite(self, phrase: str) -> tuple[str, str] | None:
        """(the phrase as the thing it names, the brand) or None when it holds no brand: a brand followed by a
        noun is dropped ("jansport bag" -> "bag"); a brand alone, or with only attributes, becomes its category
        ("thinkpad" -> "laptop", "red nalgene" -> "red water bottle"); a maker alone is left as it is."""
        words = normalize(phrase).split()
        for i in range(len(words)):
            hit = self._brand_at(words, i)
            if hit is None:
                continue
            brand, n = hit
            rest = words[:i] + words[i + n:]
            if any(w not in ATTRIBUTES for w in words[i + n:]):
                return " ".join(rest), brand
            category = self.table[brand]
            if not category:
                return None
            return " ".join(words[:i] + category.split() + words[i + n:]), brand
        return None


@functools.lru_cache(maxsize=1)
def packaged_brands() -> Brands:
    """The table shipped in the package (mapper/vocab/data/brands.tsv)."""
    return Brands.load(Path(str(resources.files("mapper.vocab").joinpath("data/brands.tsv"))))
