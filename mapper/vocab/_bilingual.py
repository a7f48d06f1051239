"""Foreign words -> English nouns, read from the FreeDict bilingual dictionaries installed on the machine.

A loan word or a word of another language ("silla", "Fernseher", "canapé") names a thing the English vocabulary
has; FreeDict's X->English dictionaries (Debian packages dict-freedict-spa-eng, -fra-eng, -deu-eng, -ita-eng,
-por-eng, -nld-eng; `make install` installs them) say which. They are GPL, so nothing of them is committed or
shipped: they are read from /usr/share/dictd (or $GOSLAM_FREEDICT_DIR) at first use and their noun translations
cached under the vocabulary cache ($XDG_CACHE_HOME/goslam/vocab/freedict-<digest>.json.gz, written atomically;
rebuilt when the dictionaries change). Without them the matcher works as before and `Bilingual.empty()` answers
nothing.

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

from ._errors import VocabularyFileError
from ._lexicon import normalize

_B64 = {c: i for i, c in enumerate("ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/")}
DEFAULT_DIR = Path("/usr/share/dictd")
LANGUAGES = ("spa", "fra", "deu", "ita", "por", "nld")   # read in this order: earlier ones' senses come first
MAX_TRANSLATIONS = 8
_FORMAT = "goslam-freedict-1"


def _b64(s: str) -> int:
    n = 0
    for c in s:
        n = n * 64 + _B64[c]
    return n


_POS = re.compile(r"<([^>]*)>")
_NOTE = re.compile(r"\[[^\]]*\]|\([^)]*\)")
_SENSE_NO = re.compile(r"^\d+\.\s*")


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
        for part in s.split(","):
            tags = _POS.findall(part)
            if tags and not any("n" in [p.strip() for p in t.split(",")] for t in tags):
                continue       # a verb or adjective sense of the translation
            w = normalize(_NOTE.sub(" ", _POS.sub(" ", part)).replace("\u2010", "-"))
            if w and w not in out and len(w.split()) <= 3:
                out.append(w)
    return noun, out


def read_dictd(index_path: Path, dict_path: Path) -> dict[str, list[str]]:
    """Folded headword -> English noun translations of one dictionary (multi-word headwords kept, up to 3 words)."""
    data = gzip.decompress(dict_path.read_bytes())
    out: dict[str, list[str]] = {}
    with open(index_path, encoding="utf-8") as f:
        for line in f:
            parts = line.rstrip("\n").split("\t")
            if len(parts) < 3 or parts[0].startswith("00database"):
                continue
            key = normalize(parts[0])
            if not key or len(key.split()) > 3:
                continue
            off, length = _b64(parts[1]), _b64(parts[2])
            noun, words = parse_entry(data[off:off + length].decode("utf-8", "replace"))
            if not noun or not words:
                continue
            have = out.setdefault(key, [])
            have.extend(w for w in words if w not in have)
    return {k: v[:MAX_TRANSLATIONS] for k, v in out.items()}


def installed_dictionaries(directory: Path) -> list[tuple[str, Path, Path]]:
    """(language, index, dict.dz) of each FreeDict X->English dictionary present, in LANGUAGES order."""
    found = []
    for lang in LANGUAGES:
        idx, dz = directory / f"freedict-{lang}-eng.index", directory / f"freedict-{lang}-eng.dict.dz"
        if idx.is_file() and dz.is_file():
            found.append((lang, idx, dz))
    return found


class Bilingual:
    """translate(phrase) -> English noun phrases, most likely first, from every installed dictionary."""

    def __init__(self, table: dict[str, list[str]], *, languages: Iterable[str] = ()) -> None:
        self.table = table
        self.languages = tuple(languages)

    @classmethod
    def empty(cls) -> "Bilingual":
        return cls({})

    def __bool__(self) -> bool:
        return bool(self.table)

    def translate(self, phrase: str) -> list[str]:
        """The phrase (accents folded), then the singulars a Romance or Germanic plural suggests ("sillas",
        "lámparas", "Stühle" is its own headword in FreeDict)."""
        p = normalize(phrase)
        if not p:
            return []
        for cand in (p, p[:-1] if p.endswith("s") else "", p[:-2] if p.endswith("es") else ""):
            if cand and cand in self.table:
                return list(self.table[cand])
        return []

    @classmethod
    def load(cls, directory: str | Path | None = None, *, cache: Path | None = None) -> "Bilingual":
        """The installed dictionaries, through the cache; empty when none is installed."""
        d = Path(directory or os.environ.get("GOSLAM_FREEDICT_DIR") or DEFAULT_DIR)
        found = installed_dictionaries(d)
        if not found:
            return cls.empty()
        h = hashlib.sha256(_FORMAT.encode())
        for lang, idx, dz in found:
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
                    return cls(body["table"], languages=body["languages"])
            except (OSError, ValueError, EOFError, KeyError):
                pass      # a damaged cache is rebuilt below
        table: dict[str, list[str]] = {}
        for lang, idx, dz in found:
            try:
                part = read_dictd(idx, dz)
            except (OSError, ValueError, EOFError) as exc:
                raise VocabularyFileError(dz, f"cannot be read as a dictd dictionary ({exc})") from None
            for k, v in part.items():
                have = table.setdefault(k, [])
                have.extend(w for w in v if w not in have)
        langs = [lang for lang, _, _ in found]
        try:
            from mapstore import write_bytes_atomic

            path.parent.mkdir(parents=True, exist_ok=True)
            write_bytes_atomic(path, gzip.compress(json.dumps({"format": _FORMAT, "languages": langs,
                                                               "table": table}).encode(), 6))
        except OSError:
            pass      # a read-only home only costs the next start the same read
        return cls(table, languages=langs)


@functools.lru_cache(maxsize=1)
def installed_bilingual() -> Bilingual:
    """The machine's FreeDict dictionaries (empty when none is installed): read once per process."""
    return Bilingual.load()
