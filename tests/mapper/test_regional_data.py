"""mapper/vocab/data/regional.tsv: regional, colloquial and trade words -> the everyday (vocabulary) noun for the thing."""
from __future__ import annotations

from collections import Counter
from pathlib import Path

import pytest

from mapper.vocab import packaged_vocabulary

DATA = Path(__file__).resolve().parents[2] / "mapper" / "vocab" / "data" / "regional.tsv"
REGIONS = {"uk", "us", "in", "au", "ca", "nz", "ie", "za", "sg", "colloquial", "trade"}


def read_regional(path: Path = DATA) -> list[tuple[str, str, str, str]]:
    """(word, standard noun, region, section) for each data line; '#' lines name the section."""
    rows, section = [], ""
    for n, line in enumerate(path.read_text(encoding="utf-8").splitlines(), 1):
        if not line.strip():
            continue
        if line.startswith("#"):
            section = line.lstrip("#").strip()
            continue
        cols = line.split("\t")
        assert len(cols) == 3, f"line {n}: expected 3 tab-separated columns, got {len(cols)}: {line!r}"
        word, noun, region = cols
        assert region in REGIONS, f"line {n}: region {region!r} not in {sorted(REGIONS)}"
        assert word and noun and word == word.strip() and noun == noun.strip(), f"line {n}: empty or padded {line!r}"
        rows.append((word, noun, region, section))
    return rows


@pytest.fixture(scope="module")
def rows():
    return read_regional()


def test_header_says_provenance_and_licence():
    head = "\n".join(l for l in DATA.read_text(encoding="utf-8").splitlines()[:12] if l.startswith("#")).lower()
    assert "not from any benchmark" in head
    assert "cc0" in head


def test_enough_rows(rows):
    assert len(rows) >= 350


def test_no_duplicate_words(rows):
    dups = [w for w, c in Counter(w for w, *_ in rows).items() if c > 1]
    assert not dups, dups


def test_words_lower_case_and_short(rows):
    bad = [w for w, *_ in rows if w != w.lower() or not 1 <= len(w.split()) <= 4]
    assert not bad, bad
    assert not [n for _, n, *_ in rows if n != n.lower()]


def test_word_is_not_its_noun(rows):
    same = [w for w, n, *_ in rows if w == n]
    assert not same, same


def test_every_noun_is_known_to_the_vocabulary(rows):
    vocab = packaged_vocabulary()
    unknown = sorted({n for _, n, *_ in rows if not vocab.lookup(n)})
    assert not unknown, unknown


def test_grouped_under_sections(rows):
    assert all(s for *_, s in rows), "every row sits under a '#' section comment"
    assert len({s for *_, s in rows}) >= 10
