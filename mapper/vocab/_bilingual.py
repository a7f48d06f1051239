"""Foreign words -> English nouns, read from the FreeDict bilingual dictionaries installed on the machine.

A loan word or a word of another language ("silla", "Fernseher", "canapé") names a thing the English vocabulary
has; FreeDict's X->English dictionaries (Debian packages dict-freedict-spa-eng, -fra-eng, -deu-eng, -ita-eng,
-por-eng, -nld-eng; `make install` installs them) say which. They are GPL, so nothing of them is committed or
shipped: they are read from /usr/share/dictd (or $GOSLAM_FREEDICT_DIR) at first use and their noun translations
cached under the vocabulary cache ($XDG_CACHE_HOME/goslam/vocab/freedict-<digest>.json.gz, written atomically;
rebuilt when the dictionaries change). Without them the matcher works as before and `Bilingual.empty()` answers
nothing.

Two more languages come in Latin letters that no dictionary here is indexed by: Japanese romaji ("reizouko") through
FreeDict's Japanese->English dictionary, indexed by kana (`_kana`: both sides reduced to one romaji key), and Hindi
("kitaab", "kursi") through FreeDict's English->Hindi dictionary read backwards (`_hindi`: its Devanagari
translations and the user's spelling reduced to one loose key). Their tables are `romanised[lang]`, looked up by
key after the headwords.

The dictd files: NAME.index lines "headword TAB base64 offset TAB base64 length" into NAME.dict.dz (gzip); an
entry is "headword /ipa/ <pos>" then numbered sense lines of comma-separated translations, each maybe tagged
"<n>" (German) with [domain] / [Am.] notes; quoted example lines, "see:" and "Synonyms:" lines follow.
"""
from __future__ import annotations

import functools
import gzip
import hashlib
import json
import os
import re
from collections.abc import Iterable
from pathlib import Path

from . import _hindi, _kana
from ._errors import VocabularyFileError
from ._lexicon import normalize

_B64 = {c: i for i, c in enumerate("ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/")}
DEFAULT_DIR = Path("/usr/share/dictd")
LANGUAGES = ("spa", "fra", "deu", "ita", "por", "nld")   # read in this order: earlier ones' senses come first
MAX_TRANSLATIONS = 8
# Japanese homophones: the common entries' glosses, most frequent entry first, up to this many.
MAX_ROMANISED = 12
_FORMAT = "goslam-freedict-2"


def _b64(s: str) -> int:
    n = 0
    for c in s:
        n = n * 64 + _B64[c]
    return n


_POS = re.compile(r"<([^>]*)>")
_NOTE = re.compile(r"\[[^\]]*\]|\([^)]*\)")
_SENSE_NO = re.compile(r"^\d+\.\s*")
_OUTSIDE_TAGS_COMMA = re.compile(r",(?![^<]*>)")


def parse_entry(body: str) -> tuple[bool, list[str]]:
    """(is a noun entry, its English translations in order) of one dictd entry. An entry without a part of
    speech is taken as a possible noun; one whose head line names parts of speech counts only with "n"."""
    lines = body.split("\n")
    head_pos = [p.strip() for m in _POS.findall(lines[0]) for p in m.split(",")]
    noun = not head_pos or "n" in head_pos
    out: list[str] = []
    for line in lines[1:]:
        s = line.strip()
        if not s or s.startswith(('"', "see:", "Synonym", "Note", "{")) or line.startswith("      "):
            continue
        s = _SENSE_NO.sub("", s)
        for part in _OUTSIDE_TAGS_COMMA.split(s):      # "Schreibtisch <n, m>, Pult <n, n>": the tags' commas stay
            tags = _POS.findall(part)
            if tags and not any("n" in [p.strip() for p in t.split(",")] for t in tags):
                continue       # a verb or adjective sense of the translation
            w = normalize(_NOTE.sub(" ", _POS.sub(" ", part)).replace("\u2010", "-"))
            if w and w not in out and len(w.split()) <= 3:
                out.append(w)
    return noun, out


def read_dictd(index_path: Path, dict_path: Path) -> dict[str, list[str]]:
    """Folded headword -> English noun translations of one dictionary (multi-word headwords kept, up to 3 words)."""
    out: dict[str, list[str]] = {}
    for head, _, body in _dictd_entries(index_path, dict_path):
        key = normalize(head)
        if not key or len(key.split()) > 3:
            continue
        noun, words = parse_entry(body)
        if not noun or not words:
            continue
        have = out.setdefault(key, [])
        have.extend(w for w in words if w not in have)
    return {k: v[:MAX_TRANSLATIONS] for k, v in out.items()}


def _dictd_entries(index_path: Path, dict_path: Path) -> Iterable[tuple[str, int, str]]:
    """(headword, offset, entry body) of every entry of a dictd dictionary, in index order."""
    data = gzip.decompress(dict_path.read_bytes())
    with open(index_path, encoding="utf-8") as f:
        for line in f:
            parts = line.rstrip("\n").split("\t")
            if len(parts) < 3 or parts[0].startswith("00database"):
                continue
            off, length = _b64(parts[1]), _b64(parts[2])
            yield parts[0], off, data[off:off + length].decode("utf-8", "replace")


_NF = re.compile(r"\[nf(\d\d)\]")


def read_japanese(index_path: Path, dict_path: Path, *, max_tier: int = 3) -> dict[str, list[str]]:
    """Romaji key -> English noun glosses of jpn-eng's entries (those of frequency tier <= max_tier), by their kana
    headwords. Homophones ("kasa": a conical hat, an umbrella, bulk) pool their glosses, the commonest entry first
    (JMdict's priority tier, then its nfXX rank)."""
    by_key: dict[str, list[tuple[int, int, list[str]]]] = {}
    seen: set[tuple[str, int]] = set()
    for head, off, body in _dictd_entries(index_path, dict_path):
        if not _kana.is_kana(head):
            continue
        key = _kana.romaji_key(_kana.kana_to_romaji(head))
        if not key or (key, off) in seen:
            continue
        seen.add((key, off))
        tier, glosses = _kana.parse_jpn_entry(body)
        if tier > max_tier or not glosses:
            continue
        nf = _NF.search(body.split("\n", 1)[0])
        by_key.setdefault(key, []).append((tier, int(nf.group(1)) if nf else 99, off, glosses))
    out: dict[str, list[str]] = {}
    for key, entries in by_key.items():
        words: list[str] = []
        for *_, glosses in sorted(entries):
            words.extend(g for g in glosses if g not in words)
        out[key] = words[:MAX_ROMANISED]
    return out


def read_hindi(index_path: Path, dict_path: Path) -> dict[str, list[str]]:
    """Loose Latin key -> English nouns, from eng-hin read backwards: every Devanagari translation of an English
    noun entry stands for that noun, under each key of its plausible Latin spellings."""
    out: dict[str, list[str]] = {}
    for head, _, body in _dictd_entries(index_path, dict_path):
        english = normalize(head)
        if not english or len(english.split()) > 3:
            continue
        first, _, rest = body.partition("\n")
        if "<N>" not in first:
            continue
        for line in rest.split("\n"):
            s = line.strip()
            if not s or line.startswith("      ") or s.startswith('"'):
                continue
            for word in _SENSE_NO.sub("", s).split(","):
                for key in _hindi.devanagari_keys(word.strip()):
                    have = out.setdefault(key, [])
                    if english not in have:
                        have.append(english)
    return {k: v[:MAX_TRANSLATIONS] for k, v in out.items()}


# The Latin-script languages read through another script: (language, dictionary, reader, the user's word -> key).
ROMANISED = (("jpn", "jpn-eng", read_japanese, _kana.romaji_key),
             ("hin", "eng-hin", read_hindi, _hindi.latin_key))


def _installed(directory: Path, names: Iterable[tuple[str, str]]) -> list[tuple[str, Path, Path]]:
    """(language, index, dict.dz) of each (language, dictionary name) whose two files are present, in order."""
    found = []
    for lang, name in names:
        idx, dz = directory / f"freedict-{name}.index", directory / f"freedict-{name}.dict.dz"
        if idx.is_file() and dz.is_file():
            found.append((lang, idx, dz))
    return found


def installed_dictionaries(directory: Path) -> list[tuple[str, Path, Path]]:
    """(language, index, dict.dz) of each FreeDict X->English dictionary present, in LANGUAGES order."""
    return _installed(directory, ((lang, f"{lang}-eng") for lang in LANGUAGES))


# Languages whose X->English dictionary is small but whose X->German one is not: read through German too.
PIVOTED = ("spa", "fra", "ita", "por", "nld")
PIVOT_SENSES = 3       # the first German translations of a word, and the first English ones of each


def pivoted(foreign: dict[str, list[str]], german: dict[str, list[str]]) -> dict[str, list[str]]:
    """Foreign word -> English nouns through German: its first German translations' first English ones
    ("escritorio" -> Schreibtisch -> desk). A German word deu-eng lacks drops out."""
    out: dict[str, list[str]] = {}
    for word, via in foreign.items():
        english: list[str] = []
        for g in via[:PIVOT_SENSES]:
            english.extend(e for e in german.get(g, ())[:PIVOT_SENSES] if e not in english)
        if english:
            out[word] = english[:MAX_TRANSLATIONS]
    return out


def installed_pivots(directory: Path) -> list[tuple[str, Path, Path]]:
    """(language, index, dict.dz) of each FreeDict X->German dictionary of PIVOTED present."""
    return _installed(directory, ((lang, f"{lang}-deu") for lang in PIVOTED))


def installed_romanised(directory: Path) -> list[tuple[str, Path, Path]]:
    """(language, index, dict.dz) of each dictionary of ROMANISED present."""
    return _installed(directory, ((lang, name) for lang, name, _, _ in ROMANISED))


class Bilingual:
    """translate(phrase) -> English noun phrases, most likely first, from every installed dictionary."""

    def __init__(self, table: dict[str, list[str]], *, languages: Iterable[str] = (),
                 romanised: dict[str, dict[str, list[str]]] | None = None,
                 pivot: dict[str, list[str]] | None = None) -> None:
        self.table = table
        self.romanised = romanised or {}
        # readings a word has only through German (`pivoted`); `table` holds them too, after its language's own
        self.pivot = pivot or {}
        self.languages = tuple(languages) + tuple(lang for lang in self.romanised if lang not in languages)

    @classmethod
    def empty(cls) -> "Bilingual":
        return cls({})

    def __bool__(self) -> bool:
        return bool(self.table) or any(self.romanised.values())

    def translate(self, phrase: str, *, pivot: bool = True, romanised: bool = True) -> list[str]:
        """The phrase (accents folded), then the singulars a Romance or Germanic plural suggests ("sillas",
        "lámparas", "Stühle" is its own headword in FreeDict), with its readings through German unless `pivot` is
        False; then, unless `romanised` is False, its readings as romaji and as Hindi (a loose key)."""
        p = normalize(phrase)
        if not p:
            return []
        out: list[str] = []
        for cand in (p, p[:-1] if p.endswith("s") else "", p[:-2] if p.endswith("es") else ""):
            if cand and cand in self.table:
                out = list(self.table[cand])
                if not pivot and cand in self.pivot:
                    out = [w for w in out if w not in self.pivot[cand]]
                break
        # A word may be romaji or Hindi as well ("kasa" is an umbrella, "kela" a banana): their readings follow.
        for lang, _, _, key_of in ROMANISED if romanised else ():
            table = self.romanised.get(lang)
            hits = table.get(key_of(p), ()) if table else ()
            out.extend(w for w in hits if w not in out)
        return out

    @classmethod
    def load(cls, directory: str | Path | None = None, *, cache: Path | None = None) -> "Bilingual":
        """The installed dictionaries, through the cache; empty when none is installed."""
        d = Path(directory or os.environ.get("GOSLAM_FREEDICT_DIR") or DEFAULT_DIR)
        found = installed_dictionaries(d)
        found_romanised = installed_romanised(d)
        found_pivots = installed_pivots(d) if any(lang == "deu" for lang, _, _ in found) else []
        if not found and not found_romanised:
            return cls.empty()
        h = hashlib.sha256(_FORMAT.encode())
        # The readers' code is part of the table: a new reading of the same dictionaries rebuilds the cache.
        for module in (__file__, _kana.__file__, _hindi.__file__):
            h.update(Path(module).read_bytes())
        for lang, idx, dz in (found + [(f"{lang}-romanised", i, z) for lang, i, z in found_romanised]
                              + [(f"{lang}-deu", i, z) for lang, i, z in found_pivots]):
            st = dz.stat()
            h.update(f"{lang}|{idx.stat().st_size}|{st.st_size}|{int(st.st_mtime)}".encode())
        if cache is None:
            from ._vectors import cache_dir

            cache = cache_dir()
        path = cache / f"freedict-{h.hexdigest()[:16]}.json.gz"
        if path.is_file():
            try:
                body = json.loads(gzip.decompress(path.read_bytes()))
                if body.get("format") == _FORMAT:
                    return cls(body["table"], languages=body["languages"], romanised=body["romanised"],
                               pivot=body["pivot"])
            except (OSError, ValueError, EOFError, KeyError):
                pass      # a damaged cache is rebuilt below
        def read(idx: Path, dz: Path, reader=read_dictd) -> dict[str, list[str]]:
            try:
                return reader(idx, dz)
            except (OSError, ValueError, EOFError) as exc:
                raise VocabularyFileError(dz, f"cannot be read as a dictd dictionary ({exc})") from None

        parts = {lang: read(idx, dz) for lang, idx, dz in found}
        direct: dict[str, set[str]] = {}
        for part in parts.values():
            for k, v in part.items():
                direct.setdefault(k, set()).update(v)
        # A language's own translations of a word, then its German pivot's, then the next language's.
        for lang, idx, dz in found_pivots:
            own = parts.setdefault(lang, {})
            for k, v in pivoted(read(idx, dz), parts["deu"]).items():
                have = own.setdefault(k, [])
                have.extend(w for w in v if w not in have)
        order = {lang: i for i, lang in enumerate(LANGUAGES)}
        table: dict[str, list[str]] = {}
        for lang in sorted(parts, key=order.__getitem__):
            for k, v in parts[lang].items():
                have = table.setdefault(k, [])
                have.extend(w for w in v if w not in have)
        pivot = {k: only for k, v in table.items() if (only := [w for w in v if w not in direct.get(k, ())])}
        readers = {lang: reader for lang, _, reader, _ in ROMANISED}
        romanised: dict[str, dict[str, list[str]]] = {}
        for lang, idx, dz in found_romanised:
            romanised[lang] = read(idx, dz, readers[lang])
        langs = list(parts) + [f"{lang}-deu" for lang, _, _ in found_pivots] + list(romanised)
        try:
            from mapstore import write_bytes_atomic

            path.parent.mkdir(parents=True, exist_ok=True)
            write_bytes_atomic(path, gzip.compress(json.dumps({"format": _FORMAT, "languages": langs, "table": table,
                                                               "pivot": pivot, "romanised": romanised}).encode(), 6))
        except OSError:
            pass      # a read-only home only costs the next start the same read
        return cls(table, languages=langs, romanised=romanised, pivot=pivot)


@functools.lru_cache(maxsize=1)
def installed_bilingual() -> Bilingual:
    """The machine's FreeDict dictionaries (empty when none is installed): read once per process."""
    return Bilingual.load()
