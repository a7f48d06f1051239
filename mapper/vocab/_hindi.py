"""Loose romanisation keys for Hindi: a Latin-script Hindi word ("kitaab") finds its Devanagari spelling (किताब).

Users type Hindi in Latin letters with no fixed spelling (aa/a, ee/i, oo/u, w/v, ph/f, chh/ch, single or doubled
consonants, schwa deletion: संतरा is "santra", not "santara"; ड़ as d or r; nasals as n, m or nothing), while the only
Hindi dictionary on the machine (FreeDict English->Hindi) is in Devanagari. So both sides meet in one loose key:
`latin_key` reduces a typed word; `devanagari_keys` romanises a Devanagari word into its few plausible Latin
spellings (medial schwas deleted as spoken, or kept after a nasal as often written; ड़ as d or r; ँ and a final ं
as n or nothing) and reduces each by the same `_reduce`. The key folds aspiration, vowel length, gemination and the
n/m of a nasal before p/b, but keeps vowel quality and the place of every consonant, so unrelated words stay apart.
"""
from __future__ import annotations

import functools
import itertools
import re
import unicodedata

_CONSONANTS = {
    "क": "k", "ख": "kh", "ग": "g", "घ": "gh", "ङ": "n", "च": "ch", "छ": "chh", "ज": "j", "झ": "jh", "ञ": "n",
    "ट": "t", "ठ": "th", "ड": "d", "ढ": "dh", "ण": "n", "त": "t", "थ": "th", "द": "d", "ध": "dh", "न": "n",
    "प": "p", "फ": "ph", "ब": "b", "भ": "bh", "म": "m", "य": "y", "र": "r", "ल": "l", "व": "v", "श": "sh",
    "ष": "sh", "स": "s", "ह": "h", "ळ": "l",
}
# Nukta letters after NFD (क़ -> क + ़), keyed by the base's romanisation; "R" is ड़/ढ़, spelt d or r by users.
_NUKTA_OF = {"k": "q", "kh": "kh", "g": "g", "j": "z", "ph": "f", "d": "R", "dh": "Rh", "y": "y"}
_SIGNS = {
    "ा": "aa", "ि": "i", "ी": "ii", "ु": "u", "ू": "uu", "ृ": "ri", "ॄ": "rii", "े": "e", "ै": "ai", "ो": "o",
    "ौ": "au", "ॅ": "e", "ॆ": "e", "ॉ": "o", "ॊ": "o", "ॢ": "li",
}
_VOWELS = {
    "अ": "a", "आ": "aa", "इ": "i", "ई": "ii", "उ": "u", "ऊ": "uu", "ऋ": "ri", "ॠ": "rii", "ऌ": "li", "ए": "e",
    "ऐ": "ai", "ओ": "o", "औ": "au", "ऍ": "e", "ऎ": "e", "ऑ": "o", "ऒ": "o",
}
VIRAMA, NUKTA, ANUSVARA, CHANDRABINDU, VISARGA = "\u094d", "\u093c", "\u0902", "\u0901", "\u0903"
_NASALS = ("n", "m")
_SEP = re.compile(r"[\s~\-]+")
_MAX_PHRASE_KEYS = 8    # a long phrase's variants multiply; its first few suffice to find it
_CH, _ASPIRATE, _LONG = re.compile(r"c+h+"), re.compile(r"([kgjtdbsr])h"), re.compile(r"(.)\1+")
_LABIAL_M, _FINAL_H = re.compile(r"m(?=[pb])"), re.compile(r"(?<=[aeiou])h\b")


def _reduce(s: str) -> str:
    """The loose key of a lower-case Latin spelling (both sides end here, so they agree by construction)."""
    s = s.replace("w", "v").replace("ph", "f").replace("z", "j").replace("q", "k")
    s = _ASPIRATE.sub(r"\1", _CH.sub("c", s))        # ch/chh, kh gh jh th dh bh sh rh: aspiration is not typed
    s = s.replace("ee", "i").replace("oo", "u").replace("ou", "au")
    s = _LONG.sub(r"\1", s).replace("iya", "ia")     # aa ii uu, doubled consonants; takiya / takia
    if "h" in s:
        s = _FINAL_H.sub("", s)                        # subah / suba
    return _LABIAL_M.sub("n", s) if "m" in s else s   # anusvara before a labial is typed m or n


def latin_key(word: str) -> str:
    """The loose key of a Latin-script word or phrase; "" when empty or not in Latin letters."""
    s = "".join(c for c in unicodedata.normalize("NFKD", word.lower()) if not unicodedata.combining(c))
    s = _SEP.sub(" ", s.replace("'", "").replace("\u2019", "")).strip()
    return _reduce(s) if re.fullmatch(r"[a-z]+(?: [a-z]+)*", s) else ""


def _units(word: str) -> list[list]:
    """[consonant or None, vowel (None: inherent a, "": virama), nasal ("", "n", or "N": n or nothing)] units."""
    units: list[list] = []
    for ch in unicodedata.normalize("NFD", word.replace("ज्ञ", "ग्य")):   # ज्ञ is said and typed "gy"
        last = units[-1] if units else None
        if ch in _CONSONANTS:
            units.append([_CONSONANTS[ch], None, ""])
        elif ch in _VOWELS:
            units.append([None, _VOWELS[ch], ""])
        elif ch in _SIGNS:
            if last and last[0] and last[1] is None:
                last[1] = _SIGNS[ch]
            else:
                units.append([None, _SIGNS[ch], ""])
        elif ch == NUKTA and last and last[0]:
            last[0] = _NUKTA_OF.get(last[0], last[0])
        elif ch == VIRAMA and last and last[0]:
            last[1] = ""
        elif ch in (ANUSVARA, CHANDRABINDU, "\u0900") and last and last[1] != "":   # U+0900: inverted ँ
            last[2] = "n" if ch == ANUSVARA else "N"
        # VISARGA, avagraha, digits, danda: users do not type them (दुःख is "dukh"), so they are dropped
    if units and units[-1][2] == "n":
        units[-1][2] = "N"                       # final ं: "hain" / "hai", "gehun" / "gehu"
    return units


def _deletions(units: list[list], spare_after_nasal: bool) -> set[int]:
    """Indices of inherent vowels left unspoken: the final one, and medial ones in V C _ C V, right to left so
    that a deletion protects its left neighbour (समझना samajhna, not samjhna)."""
    inherent = [u[0] is not None and u[1] is None and not u[2] for u in units]
    last = len(units) - 1
    drop = {last} if last > 0 and inherent[last] else set()
    for i in range(last - 1, 0, -1):
        if not inherent[i] or units[i + 1][0] is None or units[i + 1][1] == "" or i + 1 in drop:
            continue
        j = i - 1
        half_nasal = units[j][1] == "" and units[j][0] in _NASALS and j > 0
        if spare_after_nasal and (half_nasal or units[j][2]):
            continue
        j -= half_nasal                          # सन्तरा reads like संतरा: santra
        if units[j][1] != "" and j not in drop:
            drop.add(i)
    return drop


def _schwas(units: list[list]) -> set[frozenset[int]]:
    """The readings to spell: schwa deletion; keeping a schwa after a nasal, as spelling often does (zindagi
    beside santra); keeping a final a after a cluster (dharm / dharma)."""
    readings = {frozenset(_deletions(units, spare)) for spare in (False, True)}
    last = len(units) - 1
    if last > 0 and units[last - 1][1] == "" and units[last][1] is None and not units[last][2]:
        readings |= {r - {last} for r in readings}
    return readings


def _spellings(units: list[list]) -> set[str]:
    out = set()
    for drop in _schwas(units):
        s = "".join((u[0] or "") + ("" if i in drop else "a" if u[1] is None else u[1]) + u[2]
                    for i, u in enumerate(units))
        for r, n in itertools.product({"d", "r"} if "R" in s else {""}, {"n", ""} if "N" in s else {""}):
            out.add(s.replace("R", r).replace("N", n))
    return out


def _is_devanagari(word: str) -> bool:
    return all("\u0900" <= c <= "\u097f" or c in "\u200c\u200d" for c in word) and \
        any(c in _CONSONANTS or c in _VOWELS for c in unicodedata.normalize("NFD", word))


@functools.lru_cache(maxsize=1 << 16)
def _word_keys(word: str) -> tuple[str, ...]:
    return tuple(sorted({_reduce(s) for s in _spellings(_units(word))}))


def devanagari_keys(word: str) -> set[str]:
    """The loose keys of a Devanagari word or phrase (words split by spaces, '~' or '-'); empty when not Devanagari."""
    words = [w for w in _SEP.split(word) if w]
    if not words or not all(_is_devanagari(w) for w in words):
        return set()
    per_word = [_word_keys(w) for w in words]
    return {" ".join(c) for c in itertools.islice(itertools.product(*per_word), _MAX_PHRASE_KEYS)}
