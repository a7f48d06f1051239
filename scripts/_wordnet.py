"""A reader of the WordNet 3.0 noun database files (Debian package `wordnet-base`: /usr/share/wordnet), for
scripts/make_vocab.py only: the shipped vocabulary carries what it derived, so nothing reads WordNet at run time.

Only what the vocabulary needs: a synset's lemmas, its hypernyms and hyponyms, and the synset an NLTK-style name
("sofa.n.01": lemma, part of speech, 1-based sense number) denotes.
"""
from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

DEFAULT_DIR = Path("/usr/share/wordnet")


@dataclass(frozen=True)
class Synset:
    offset: int
    lemmas: tuple[str, ...]          # "looking_glass" as "looking glass", lower case, in WordNet's order
    hypernyms: tuple[int, ...]       # '@' and '@i' pointers (offsets)
    hyponyms: tuple[int, ...]        # '~' and '~i'
    gloss: str


class NounNet:
    def __init__(self, root: Path = DEFAULT_DIR) -> None:
        data = root / "data.noun"
        index = root / "index.noun"
        if not data.is_file() or not index.is_file():
            raise FileNotFoundError(f"{root}: WordNet noun files missing (apt-get install wordnet-base)")
        self.synsets: dict[int, Synset] = {}
        for line in data.read_text(encoding="latin-1").splitlines():
            if line.startswith("  "):
                continue   # the licence header
            body, _, gloss = line.partition(" | ")
            f = body.split()
            offset, n = int(f[0]), int(f[3], 16)
            lemmas = tuple(self._clean(f[4 + 2 * i]) for i in range(n))
            p = 4 + 2 * n
            n_ptr = int(f[p])
            hyper, hypo = [], []
            for k in range(n_ptr):
                sym, off, pos = f[p + 1 + 4 * k], int(f[p + 2 + 4 * k]), f[p + 3 + 4 * k]
                if pos != "n":
                    continue
                if sym in ("@", "@i"):
                    hyper.append(off)
                elif sym in ("~", "~i"):
                    hypo.append(off)
            self.synsets[offset] = Synset(offset, lemmas, tuple(hyper), tuple(hypo), gloss.strip())
        self.senses: dict[str, tuple[int, ...]] = {}
        for line in index.read_text(encoding="latin-1").splitlines():
            if line.startswith("  "):
                continue
            f = line.split()
            n_syn, n_ptr = int(f[2]), int(f[3])
            self.senses[self._clean(f[0])] = tuple(int(o) for o in f[6 + n_ptr:6 + n_ptr + n_syn])

    @staticmethod
    def _clean(lemma: str) -> str:
        lemma = lemma.split("(")[0]        # adjective markers like "(a)" only appear in adj files; harmless
        return lemma.replace("_", " ").lower()

    def by_name(self, name: str) -> Synset | None:
        """'sofa.n.01' -> its synset; None when WordNet 3.0 has no such sense."""
        try:
            lemma, pos, num = name.rsplit(".", 2)
            senses = self.senses.get(self._clean(lemma), ())
            return self.synsets[senses[int(num) - 1]] if pos == "n" and int(num) <= len(senses) else None
        except (ValueError, IndexError, KeyError):
            return None

    def first_sense(self, word: str) -> Synset | None:
        s = self.senses.get(word)
        return self.synsets[s[0]] if s else None

    def ancestors(self, s: Synset, *, depth: int) -> dict[int, int]:
        """offset -> distance (1 = direct hypernym) of every hypernym within `depth` levels."""
        out: dict[int, int] = {}
        frontier = [s.offset]
        for d in range(1, depth + 1):
            nxt = []
            for o in frontier:
                for h in self.synsets[o].hypernyms:
                    if h not in out:
                        out[h] = d
                        nxt.append(h)
            frontier = nxt
        return out

    def descendants(self, s: Synset, *, depth: int) -> dict[int, int]:
        out: dict[int, int] = {}
        frontier = [s.offset]
        for d in range(1, depth + 1):
            nxt = []
            for o in frontier:
                for h in self.synsets[o].hyponyms:
                    if h not in out:
                        out[h] = d
                        nxt.append(h)
            frontier = nxt
        return out
