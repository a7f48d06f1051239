"""mapper.vocab._hindi: Latin-script Hindi meets FreeDict's Devanagari through one loose key."""
from __future__ import annotations

import collections
import gzip
import re
from pathlib import Path

import pytest

from mapper.vocab._bilingual import _b64
from mapper.vocab._hindi import devanagari_keys, latin_key

# Typed word -> its Devanagari spelling, and the English headwords that mean it.
WORDS = {
    "kursi": ("कुर्सी", {"chair"}),
    "kitaab": ("किताब", {"book"}),
    "chashma": ("चश्मा", {"glasses", "spectacles", "eyeglasses"}),
    "joota": ("जूता", {"shoe"}),
    "kutta": ("कुत्ता", {"dog"}),
    "chhatri": ("छतरी", {"umbrella"}),
    "santra": ("संतरा", {"orange"}),
    "takiya": ("तकिया", {"pillow"}),
    "ghoda": ("घोड़ा", {"horse"}),
    "billi": ("बिल्ली", {"cat"}),
    "haathi": ("हाथी", {"elephant"}),
    "chammach": ("चम्मच", {"spoon"}),
    "gaay": ("गाय", {"cow"}),
    "palang": ("पलंग", {"bed"}),
    "tasveer": ("तस्वीर", {"picture"}),
    "kela": ("केला", {"banana"}),
    "gajar": ("गाजर", {"carrot"}),
    "chidiya": ("चिड़िया", {"bird"}),
    "patang": ("पतंग", {"kite"}),
    "chaaku": ("चाकू", {"knife"}),
    "tauliya": ("तौलिया", {"towel"}),
    "chulha": ("चूल्हा", {"stove", "oven", "hearth"}),
    "katori": ("कटोरी", {"bowl"}),
    "seb": ("सेब", {"apple"}),
    "almari": ("अलमारी", {"cupboard", "almirah", "wardrobe"}),
}


@pytest.mark.parametrize("latin", sorted(WORDS))
def test_typed_word_finds_its_devanagari(latin):
    dev = WORDS[latin][0]
    keys = devanagari_keys(dev)
    assert latin_key(latin) in keys, (latin, latin_key(latin), keys)
    assert 1 <= len(keys) <= 4          # built for every dictionary word: a handful, not a blow-up


@pytest.mark.parametrize("latin,dev", [
    ("santara", "संतरा"), ("santra", "सन्तरा"),            # half-nasal conjunct reads like the anusvara
    ("ghora", "घोड़ा"), ("chiriya", "चिड़िया"),               # ड़ typed d or r
    ("chasma", "चश्मा"), ("chashma", "चशमा"),               # aspiration; the dictionary's own variant spelling
    ("zindagi", "ज़िंदगी"), ("jindagi", "ज़िंदगी"), ("zindgi", "\u095bिंदगी"),   # z/j; precomposed nukta letter
    ("kitab", "किताब"), ("kitāb", "किताब"), ("tasweer", "तस्वीर"), ("choolha", "चूल्हा"),
    ("chamach", "चम्मच"), ("bili", "बिल्ली"), ("takia", "तकिया"), ("almaari", "अलमारी"),
    ("samajhna", "समझना"), ("dharm", "धर्म"), ("dharma", "धर्म"), ("chumban", "चुंबन"),
    ("chand", "चाँद"), ("gyan", "ज्ञान"), ("sandeh", "संदेह"),
])
def test_spelling_variants_meet(latin, dev):
    assert latin_key(latin) in devanagari_keys(dev)


# Unrelated words the key must keep apart: each pair differs in a vowel's quality, a vowel's presence or a
# consonant's place, which is what a Hindi reader hears as a different word; the key only folds length,
# aspiration, gemination and the optional schwa.
@pytest.mark.parametrize("latin,dev", [
    ("kela", "काला"),       # banana / black: e vs a
    ("kela", "कल"),         # banana / yesterday
    ("haathi", "हाथ"),      # elephant / hand: final vowel
    ("kutta", "काटा"),      # dog / cut: u vs a
    ("seb", "सब"),          # apple / all
    ("billi", "बैल"),       # cat / ox
    ("ghoda", "घड़ी"),      # horse / watch
    ("palang", "पतंग"),     # bed / kite: l vs t
    ("chhatri", "छाती"),    # umbrella / chest: tr vs t
    ("katori", "कठोर"),     # bowl / hard: final vowel
    ("gaay", "गया"),        # cow / went
    ("sona", "सेना"),       # gold / army
    ("dil", "दल"),          # heart / party
])
def test_unrelated_words_stay_apart(latin, dev):
    assert latin_key(latin) not in devanagari_keys(dev)


def test_wrong_script_gives_nothing():
    assert devanagari_keys("chair") == set()
    assert devanagari_keys("कुर्सी chair") == set()
    assert devanagari_keys("") == devanagari_keys(" ~ ") == set()
    assert devanagari_keys("१२३") == set()           # Devanagari digits, no word
    assert latin_key("कुर्सी") == latin_key("") == latin_key("stuhl2") == latin_key("стул") == ""


def test_tilde_phrases():
    keys = devanagari_keys("अध्यक्षता~निभाना")
    assert keys == devanagari_keys("अध्यक्षता निभाना")
    assert latin_key("adhyakshata nibhana") in keys
    assert latin_key("chaaku se maarna") in devanagari_keys("चाकू~से~मारना")
    assert latin_key("chaaku  se-maarna") == latin_key("chaaku se maarna")


DICT = Path("/usr/share/dictd/freedict-eng-hin")
_NOTES = re.compile(r"\{[^}]*\}|\[[^\]]*\]|\([^)]*\)")


def _noun_translations(index: Path, dz: Path) -> list[tuple[str, str]]:
    """(Devanagari translation, English headword) of every <N> entry of FreeDict English->Hindi."""
    data = gzip.decompress(dz.read_bytes())
    out = []
    for line in index.read_text(encoding="utf-8").splitlines():
        parts = line.split("\t")
        if len(parts) < 3 or parts[0].startswith("00database"):
            continue
        off = _b64(parts[1])
        lines = data[off:off + _b64(parts[2])].decode("utf-8", "replace").split("\n")
        if "<N>" not in lines[0]:
            continue
        for sense in lines[1:]:
            m = re.match(r"\d+\.\s*(.*)", sense)    # example lines start with spaces and a quote
            if m:
                out += [(t.strip(), parts[0]) for t in re.split(r"[,;]", _NOTES.sub(" ", m.group(1))) if t.strip()]
    return out


@pytest.mark.skipif(not Path(f"{DICT}.index").is_file() or not Path(f"{DICT}.dict.dz").is_file(),
                    reason="FreeDict English->Hindi is not installed (/usr/share/dictd/freedict-eng-hin.*)")
def test_reversed_freedict_finds_the_meaning():
    reverse: dict[str, set[str]] = collections.defaultdict(set)
    for dev, english in _noun_translations(Path(f"{DICT}.index"), Path(f"{DICT}.dict.dz")):
        keys = devanagari_keys(dev)
        assert len(keys) <= 8, (dev, keys)
        for k in keys:
            reverse[k].add(english)
    found = [w for w, (_, meaning) in WORDS.items() if reverse.get(latin_key(w), set()) & meaning]
    # The dictionary itself lacks the rest (2022 edition): orange is only नारंगी, bed only बिछौना, picture only
    # चित्र, bowl only कटोरा; so santra, palang, tasveer, katori cannot be found.
    assert len(found) >= 20, sorted(set(WORDS) - set(found))
