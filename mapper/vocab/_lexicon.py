"""Word-level text handling of the vocabulary: normalisation, plurals, definitions' genus, spelling correction.

Everything here is pure string work (no embedder), shared by the build (class names) and the query (the text).
"""
from __future__ import annotations

import re
import unicodedata
from collections.abc import Iterable, Sequence

_PAREN = re.compile(r"\([^)]*\)")
_NON_WORD = re.compile(r"[^a-z0-9' ]+")
# Words a user puts around the thing itself ("where is the red mug?"): removed before any lookup.
_REQUEST_WORDS = ("please", "can you", "could you", "find", "find me", "show", "show me", "locate", "go to",
                  "take me to", "bring me", "where is", "where's", "wheres", "where are", "look for", "search for",
                  "get", "fetch", "i need", "i want", "the", "a", "an", "my", "our", "your", "some", "any", "that",
                  "this", "those", "these")
# Longest first, so "show me" is taken whole rather than "show" leaving "me".
_LEADING = re.compile(r"^(?:(?:" + "|".join(re.escape(w) for w in sorted(_REQUEST_WORDS, key=len, reverse=True))
                      + r")\s+)+")
_TRAILING = re.compile(r"(?:\s+(?:please|here|there|in the room|in here))+$")
# Post-modifiers: English noun phrases put the head before "of", "with", ... ("cup of coffee" -> "cup").
# Locative ones too: "the picture above the sofa" is a picture, the sofa only says where it is.
POST_MODIFIERS = ("of", "with", "for", "on", "in", "at", "near", "from", "by", "under", "next to", "behind",
                  "beside", "that", "which", "to", "filled with", "full of", "above", "below", "over", "beneath",
                  "underneath", "against", "inside", "outside", "along", "around", "across from", "opposite",
                  "between", "close to", "in front of", "on top of", "where", "who", "you", "i", "we", "the")
_POST = re.compile(r"\s(?:" + "|".join(sorted((re.escape(p) for p in POST_MODIFIERS), key=len, reverse=True))
                   + r")\s")
# Plain attribute words: they narrow an object ("small red mug" is a mug) but never change what it is.
ATTRIBUTES = frozenset("""
small big large little tiny huge giant tall short long wide narrow thin thick round square rectangular flat low high
red green blue yellow orange purple pink brown black white grey gray silver golden gold beige dark light bright
pale colourful colorful striped wooden wood metal metallic plastic glass leather fabric cloth steel iron paper
ceramic stone cardboard rubber woven wicker old new modern vintage antique empty full open closed broken clean
dirty soft hard comfy comfortable cozy cosy heavy portable electric digital folding padded upholstered shiny
left right front back far near nearest closest other second first main single double nice pretty ugly cheap
""".split())


def normalize(text: str) -> str:
    """Canonical phrase: lower case, accents folded, '_' '-' '/' as spaces, no punctuation, no leading article or
    request words, single spaces. "Where is the Office-Chair?" -> "office chair"; "el sofá" keeps "el sofa"."""
    t = text.lower().replace("_", " ").replace("-", " ").replace("/", " ")
    t = t.replace("\u2019", "'")
    if not t.isascii():
        # Accents off, not the letters with them ("sofá" is "sofa", not "sof"); ß is ss.
        t = "".join(ch for ch in unicodedata.normalize("NFKD", t.replace("\u00df", "ss"))
                    if not unicodedata.combining(ch))
    t = _NON_WORD.sub(" ", t)
    t = re.sub(r"'s\b", "", t).replace("'", "")
    t = re.sub(r"\s+", " ", t).strip()
    prev = None
    while prev != t:
        prev = t
        t = _LEADING.sub("", t).strip()
        t = _TRAILING.sub("", t).strip()
    return t


def surface_form(name: str) -> str:
    """A vocabulary name as a user would type it: "bow_(weapon)" -> "bow", "trash_can" -> "trash can"."""
    return normalize(_PAREN.sub(" ", name.replace("_", " ")))


def surface_forms(names: Iterable[str]) -> list[str]:
    """Distinct non-empty surface forms, first-seen order."""
    out: list[str] = []
    for n in names:
        f = surface_form(n)
        if f and f not in out:
            out.append(f)
    return out


_IRREGULAR = {"people": "person", "men": "man", "women": "woman", "children": "child", "mice": "mouse",
              "geese": "goose", "teeth": "tooth", "feet": "foot", "knives": "knife", "shelves": "shelf",
              "leaves": "leaf", "loaves": "loaf", "wolves": "wolf", "halves": "half", "dice": "die"}


# Words of a description that say nothing of the thing itself (function words, pronouns, light verbs).
CLAUSE_STOP = frozenset("""a an the of for with to in on at by from and or that which who where what whatever i you we
they he she it my your our their its me us them is are be been was were am can could will would do does did have has
had get gets got use uses used thing things something stuff one ones put keep keeps kept go goes this these those
there here when while into onto up down out off""".split())


def stem(word: str) -> str:
    """A crude English stem, the same for every side it compares: plural, -ing and -ed endings dropped ("dishes" ->
    "dish", "boiling" -> "boil", "dried" -> "dry")."""
    for suf, rep in (("ies", "y"), ("ied", "y"), ("ing", ""), ("ed", ""), ("es", ""), ("s", "")):
        if word.endswith(suf) and len(word) - len(suf) >= 3:
            return word[:-len(suf)] + rep
    return word


def content_stems(text: str, stop: frozenset[str] = CLAUSE_STOP) -> frozenset[str]:
    """The stems of a text's content words (normalised; `stop` words and words of 2 letters or fewer left out):
    "where I do the washing-up" -> {"wash"}."""
    return frozenset(stem(w) for w in normalize(text).split() if w not in stop and len(w) > 2)


def singular_candidates(word: str) -> list[str]:
    """Possible singulars of an English word, most likely first (the caller keeps the one the lexicon knows)."""
    w = word
    out: list[str] = []
    if w in _IRREGULAR:
        out.append(_IRREGULAR[w])
    if len(w) > 3 and w.endswith("ies"):
        out.append(w[:-3] + "y")
    if len(w) > 3 and w.endswith("ves"):
        out += [w[:-3] + "f", w[:-3] + "fe"]
    if len(w) > 3 and w.endswith(("ses", "xes", "zes", "ches", "shes", "oes")):
        out.append(w[:-2])
    if len(w) > 2 and w.endswith("s") and not w.endswith(("ss", "us", "is")):
        out.append(w[:-1])
    return [c for c in dict.fromkeys(out) if c and c != w]


def surface_variants(phrase: str) -> list[str]:
    """The forms a normalised phrase is looked up under, in order: itself, the singulars of its last word, then (for
    several words) the words run together and that word's singulars ("night stands" -> "nightstand")."""
    words = phrase.split()
    if not words:
        return []
    out = [phrase] + [" ".join(words[:-1] + [s]) for s in singular_candidates(words[-1])]
    if len(words) > 1:
        joined = "".join(words)
        out += [joined] + singular_candidates(joined)
    return out


def split_head(phrase: str) -> tuple[str, str]:
    """(pre-head part, post-modifier part): "cup of coffee" -> ("cup", "of coffee"); no post-modifier -> (phrase, "")."""
    parts = _POST.split(f" {phrase} ", maxsplit=1)
    if len(parts) == 1 or not parts[0].strip():
        return phrase, ""
    pre = parts[0].strip()
    # A participle between the thing and its place describes the place ("the guitar leaning against the wall").
    words = pre.split()
    while len(words) > 1 and words[-1].endswith(("ing", "ed")) and len(words[-1]) >= 5:
        words.pop()
    return " ".join(words), phrase[len(pre):].strip()


_GENUS_SKIP = re.compile(r"^(?:a|an|the|any|one|some|various|several)\s+")
_GENUS_OF = re.compile(r"^(?:(?:piece|type|kind|sort|article|item|form|set|pair|unit|variety) of (?:a |an |the )?)+")
_GENUS_STOP = frozenset(POST_MODIFIERS[:17]) | {"that", "which", "who", "where", "used", "usually", "often", "typically",
                                           "having", "made", "designed", "consisting", "resembling", "carried",
                                           "worn", "or", "and", "enough", "such", "as", "like"}


def genus_of(definition: str, known: set[str] | frozenset[str]) -> str:
    """The genus of a one-line definition: the known phrase that heads its first noun phrase.

    "a bag carried by a strap on your back" -> "bag"; "a piece of furniture with a writing surface" -> "furniture";
    "an upholstered seat for more than one person" -> "seat"; "" when no known phrase heads it.
    """
    t = normalize(definition.split(";")[0].split(",")[0].split("(")[0])
    prev = None
    while prev != t:   # "a tall piece of furniture" -> "furniture"
        prev = t
        t = _GENUS_SKIP.sub("", t)
        t = _GENUS_OF.sub("", t)
        head = t.split(" ", 1)
        if len(head) == 2 and head[0] in ATTRIBUTES:
            t = head[1]
    words: list[str] = []
    for w in t.split():
        if w in _GENUS_STOP or (words and (w in ATTRIBUTES or (w.endswith(("ed", "ing")) and w not in known))):
            break
        words.append(w)
    # The longest known phrase ending at the chunk's last word, else the last known word in the chunk.
    for start in range(len(words)):
        cand = " ".join(words[start:])
        if cand in known:
            return cand
        sing = singular_candidates(words[-1]) if words else []
        for s in sing:
            cand2 = " ".join(words[start:-1] + [s])
            if cand2 in known:
                return cand2
    for w in reversed(words):
        if w in known:
            return w
    return ""


# -- spelling ---------------------------------------------------------------------------------------------------
def edit_distance_reference(a: str, b: str) -> int:
    """Optimal-string-alignment (Damerau-Levenshtein with adjacent transpositions) distance; the slow, obvious DP."""
    d = [[0] * (len(b) + 1) for _ in range(len(a) + 1)]
    for i in range(len(a) + 1):
        d[i][0] = i
    for j in range(len(b) + 1):
        d[0][j] = j
    for i in range(1, len(a) + 1):
        for j in range(1, len(b) + 1):
            cost = 0 if a[i - 1] == b[j - 1] else 1
            d[i][j] = min(d[i - 1][j] + 1, d[i][j - 1] + 1, d[i - 1][j - 1] + cost)
            if i > 1 and j > 1 and a[i - 1] == b[j - 2] and a[i - 2] == b[j - 1]:
                d[i][j] = min(d[i][j], d[i - 2][j - 2] + 1)
    return d[len(a)][len(b)]


def max_typos(word: str, *, real_words: frozenset[str] | set[str] = frozenset()) -> int:
    """Typos forgiven in a word the vocabulary does not know: none under 4 letters (too many real words are that
    close), 1 up to 6; from 7 letters 2 ("bycicle", "elefant"), except for a real English word (WordNet's lemmas,
    `real_words`): "photocopier" is no typo of "photographer", it is a word the vocabulary lacks."""
    if len(word) >= 7 and word in real_words:
        return 0
    return 0 if len(word) < 4 else 1 if len(word) < 7 else 2


def _reach(word: str) -> int:
    """Edits a known word may be reached by: the most any query word of a similar length is forgiven."""
    return 0 if len(word) < 4 else 1 if len(word) < 7 else 2


def _deletes(word: str, depth: int) -> set[str]:
    out = {word}
    frontier = {word}
    for _ in range(depth):
        frontier = {w[:i] + w[i + 1:] for w in frontier for i in range(len(w))}
        out |= frontier
    return out


class SpellIndex:
    """Nearest known word within `max_typos` edits, via a symmetric-deletion index (SymSpell's idea): two words
    within k edits share a string reachable from both by <= k deletions. Candidates are verified with the exact
    distance, so the answer equals `nearest_reference` (tests compare them)."""

    def __init__(self, words: Sequence[str], *, rank: dict[str, int] | None = None,
                 real_words: frozenset[str] | set[str] = frozenset()) -> None:
        self.words = list(dict.fromkeys(w for w in words if w))
        self.real_words = frozenset(real_words)
        self._set = set(self.words)
        # Lower rank wins a tie (the build ranks LVIS words, which carry definitions, first).
        self._rank = rank or {w: i for i, w in enumerate(self.words)}
        self._index: dict[str, list[str]] = {}
        for w in self.words:
            k = _reach(w)
            if k == 0:
                continue
            for d in _deletes(w, k):
                self._index.setdefault(d, []).append(w)

    def __contains__(self, word: str) -> bool:
        return word in self._set

    def nearest(self, word: str) -> tuple[str, int] | None:
        """(known word, distance) closest to `word` within max_typos(word), ties by rank; None when none is."""
        if word in self._set:
            return word, 0
        k = max_typos(word, real_words=self.real_words)
        if k == 0:
            return None
        cands: set[str] = set()
        for d in _deletes(word, k):
            cands.update(self._index.get(d, ()))
        return self._best(word, cands)

    def neighbours(self, word: str) -> list[tuple[str, int]]:
        """Every known word within the forgiven typos of `word` (itself included when known), closest first."""
        k = max_typos(word, real_words=self.real_words)
        cands: set[str] = set()
        for d in _deletes(word, k):
            cands.update(self._index.get(d, ()))
        out = [(word, 0)] if word in self._set else []
        for c in cands:
            kk = min(k, _reach(c))
            if c != word and kk and abs(len(c) - len(word)) <= kk:
                dist = edit_distance_reference(word, c)
                if dist <= kk:
                    out.append((c, dist))
        return sorted(out, key=lambda x: (x[1], self._rank[x[0]], x[0]))

    def _best(self, word: str, cands) -> tuple[str, int] | None:
        best = None
        for c in cands:
            # Forgiven typos: the stricter of the two words' allowances ("tabel" -> "table", not "bagel").
            k = min(max_typos(word, real_words=self.real_words), _reach(c))
            if k == 0 or abs(len(c) - len(word)) > k:
                continue
            dist = edit_distance_reference(word, c)
            if dist <= k and (best is None or (dist, self._rank[c], c) < best):
                best = (dist, self._rank[c], c)
        return (best[2], best[0]) if best else None

    def nearest_reference(self, word: str) -> tuple[str, int] | None:
        """The same answer by comparing against every known word."""
        if word in self._set:
            return word, 0
        if max_typos(word, real_words=self.real_words) == 0:
            return None
        return self._best(word, self.words)
