"""Japanese words typed in Latin letters ("reizouko", "gomibako", "hochikisu") -> English nouns, through FreeDict's
Japanese-English dictionary (Debian dict-freedict-jpn-eng, derived from JMdict; `make install` installs it).

That dictionary is indexed by kana, and people type Japanese in romaji, by more than one system and seldom with the
long vowels marked: "reizouko" / "reizōko" / "reizoko" are one word, "hotchikisu" / "hochikisu" too, as are Kunrei
"tokei" / "tukue" and Hepburn "tsukue". So each kana headword is romanised (Hepburn) and both it and the user's word
are reduced to one key (`romaji_key`) that folds the systems' and spellers' differences (shi/si, tsu/tu, ou/oo/o,
doubled consonants) and keeps what tells words apart (every vowel, y-glides, the moraic n).

Homophones share a key; their glosses are pooled with the entries JMdict marks as common (its priority tags: ichi,
news, spec, gai) first, so that "kasa" is an umbrella before it is bulk.
"""
from __future__ import annotations

import re

_HIRAGANA = (
    "あa いi うu えe おo かka きki くku けke こko さsa しshi すsu せse そso たta ちchi つtsu てte とto "
    "なna にni ぬnu ねne のno はha ひhi ふfu へhe ほho まma みmi むmu めme もmo やya ゆyu よyo "
    "らra りri るru れre ろro わwa ゐi ゑe をo んn がga ぎgi ぐgu げge ごgo ざza じji ずzu ぜze ぞzo "
    "だda ぢji づzu でde どdo ばba びbi ぶbu べbe ぼbo ぱpa ぴpi ぷpu ぺpe ぽpo ゔvu "
    "ぁa ぃi ぅu ぇe ぉo ゃya ゅyu ょyo ゎwa")
_MORA = {p[0]: p[1:] for p in _HIRAGANA.split()}
_SMALL_Y = {"ゃ": "a", "ゅ": "u", "ょ": "o"}
_SMALL_VOWEL = set("ぁぃぅぇぉ")
_SOKUON = "っ"
_CHOON = "ー"


def to_hiragana(text: str) -> str:
    """Katakana folded to hiragana (the long-vowel mark ー kept)."""
    return "".join(chr(ord(c) - 0x60) if "\u30a1" <= c <= "\u30f6" else c for c in text)


def is_kana(text: str) -> bool:
    return bool(text) and all(c in _MORA or c in (_SOKUON, _CHOON) or "\u30a1" <= c <= "\u30f6" for c in text)


def kana_to_romaji(text: str) -> str:
    """Hepburn romaji of a kana word ("れいぞうこ" -> "reizouko", "ホッチキス" -> "hotchikisu", "ノート" -> "nooto");
    "" when it holds anything but kana."""
    s = to_hiragana(text)
    out: list[str] = []
    double = False
    for c in s:
        if c == _SOKUON:
            double = True
            continue
        if c == _CHOON:
            if not out or out[-1][-1] not in "aeiou":
                return ""
            out.append(out[-1][-1])
            continue
        if c in _SMALL_Y and out and out[-1].endswith("i") and len(out[-1]) > 1:
            # kyo, sho, cho, ja: the i of the mora before becomes the glide
            base = out.pop()[:-1]
            out.append(base + ("" if base.endswith(("sh", "ch", "j")) else "y") + _SMALL_Y[c])
            continue
        if c in _SMALL_VOWEL and out and out[-1] in ("fu", "u", "te", "de", "tsu", "she", "je", "che", "vu"):
            # fa, wi, ti, di, tsa: foreign sounds spelt with a small vowel
            base = out.pop()
            out.append(base[:-1] + _MORA[c])
            continue
        r = _MORA.get(c)
        if r is None:
            return ""
        if double:
            r = ("t" + r) if r.startswith("ch") else (r[0] + r)
            double = False
        out.append(r)
    return "".join(out)


_KUNREI = ((r"tch", "ch"), (r"sh", "sy"), (r"ch", "ty"), (r"ts", "t"), (r"f", "h"), (r"j", "zy"), (r"dz", "z"),
           (r"(?<=[sztd])yi", "i"), (r"m(?=[bpm])", "n"), (r"([bcdfghjkmprstvwyz])\1", r"\1"),
           (r"ou", "o"), (r"oo", "o"), (r"uu", "u"), (r"aa", "a"), (r"ii", "i"), (r"ee", "e"))
_KUNREI_RE = [(re.compile(a), b) for a, b in _KUNREI]
_LATIN = re.compile(r"^[a-z' \-]+$")


def romaji_key(word: str) -> str:
    """The spelling-free key of a romaji word (lower case, accents already folded): Hepburn and Kunrei made one,
    long vowels and doubled consonants single ("hotchikisu", "hochikisu" -> "hotikisu"; "reizouko", "reizoko" ->
    "reizoko"; "nooto", "noto" -> "noto"); "" for anything that is not Latin letters."""
    w = word.lower().replace("'", "").replace("-", "").replace(" ", "")
    if not w or not _LATIN.match(w):
        return ""
    for pat, rep in _KUNREI_RE:
        w = pat.sub(rep, w)
    return w


_PRIORITY = re.compile(r"\[(?:ichi|news|spec|gai)([12])\]")
_CROSS_REF = re.compile(r"^\{[^}]*\}\s*")
_NOTE_KINDS = ("word usually written using kana alone", "abbreviation", "colloquialism", "archaism", "slang",
               "familiar language", "polite (teineigo) language", "honorific or respectful (sonkeigo) language",
               "humble (kenjougo) language", "obscure term", "obsolete term", "sensitive", "derogatory")
_PARENS = re.compile(r"\([^()]*\)")
_SENSE_NO = re.compile(r"^\d+\.\s*")


def parse_jpn_entry(body: str) -> tuple[int, list[str]]:
    """(the entry's frequency tier: 1 for a word JMdict ranks among its most common, 2 common, 3 neither; the English
    glosses of its noun senses in order) of one jpn-eng dictd entry.

    The entry: a head line of written forms (priority tags such as [ichi1] before a form), then senses: "N. (part
    of speech)" or a bare "(part of speech)" line (it holds for the senses after it until the next one), gloss
    lines of comma-separated English, "{...}" cross-references and "Note: KINDgloss" lines (the note's kind glued
    to a gloss: "Note: abbreviationnotebook, copy-book")."""
    lines = body.split("\n")
    tiers = [int(t) for t in _PRIORITY.findall(lines[0])]
    tier = min(tiers) if tiers else 3
    out: list[str] = []
    noun = True
    for raw in lines[1:]:
        s = _CROSS_REF.sub("", _SENSE_NO.sub("", raw.strip()))      # "{屑籠}garbage can": the gloss stays
        if not s:
            continue
        if s.startswith("Note:"):
            s = s[5:].strip()
            kind = next((k for k in _NOTE_KINDS if s.startswith(k)), None)
            if kind is None:
                continue
            s = s[len(kind):]
        elif s.startswith("("):
            if raw.strip()[:1].isdigit() or not raw.startswith(" "):
                # a part of speech: "(noun (common) (futsuumeishi))", "(Godan verb ...)"
                noun = s.startswith("(noun")
            continue
        if not noun:
            continue
        for part in _PARENS.sub(" ", _PARENS.sub(" ", s)).split(","):
            g = " ".join(part.split()).strip(" .;").lower()
            if g and g not in out and len(g.split()) <= 3:
                out.append(g)
    return tier, out
