"""The packaged brand table (mapper/vocab/data/brands.tsv): broad, well formed, every category a vocabulary name, and no
brand that is a plain everyday word of its own ("apple" stays the fruit)."""
from __future__ import annotations

import pytest

from mapper.vocab import packaged_vocabulary
from mapper.vocab._brands import packaged_brands

# Everyday English (and a few other languages') words that are also brand names: none may be a one-word brand row.
EVERYDAY_WORDS = """
apple dove shell tide corona jaguar puma mustang galaxy windows office blackberry chilly greyhound coach beats shark
ninja crest dawn fairy bounty sprite coke ring nest echo surface pixel envy spectre legion yoga pilot brother sharp
tiger boat noise hero titan citizen fossil guess gap vans converse fender mercury polo golf seat dodge ram civic
accord focus uno lay skittles snickers ivory dial glade lush dash joy mini smart pearl oasis swift alpha vision orbit
extra jordan delta vivo poco moto bata zara mesa
""".split()


@pytest.fixture(scope="module")
def table():
    return packaged_brands().table


def test_the_table_loads_and_is_broad(table):
    assert len(table) >= 900
    cats = [c for c in table.values() if c]
    for cat in ("laptop", "cell phone", "tablet", "monitor", "keyboard", "mouse", "printer", "water bottle", "backpack",
                "suitcase", "handbag", "refrigerator", "coffee maker", "vacuum cleaner", "tv", "shoe", "car",
                "motorcycle", "bicycle", "airplane", "guitar", "camera", "watch", "headphones", "speaker"):
        assert cats.count(cat) >= 5, cat
    assert "" in table.values()                       # makers of many kinds of things


def test_every_category_is_a_vocabulary_name(table):
    v = packaged_vocabulary()
    unknown = sorted(c for c in set(table.values()) if c and not v.lookup(c))
    assert not unknown, unknown


def test_no_one_word_brand_is_an_everyday_word(table):
    clash = sorted(b for b in table if " " not in b and b in EVERYDAY_WORDS)
    assert not clash, clash


def test_brands_are_normalised_and_short(table):
    from mapper.vocab._brands import MAX_BRAND_WORDS
    from mapper.vocab._lexicon import normalize

    for b in table:
        assert b == normalize(b) and 1 <= len(b.split()) <= MAX_BRAND_WORDS, b
    joined = [b.replace(" ", "") for b in table]
    assert len(joined) == len(set(joined))           # closed and open spellings are one name


@pytest.mark.parametrize("phrase, expected", [
    ("my galaxy tab", "tablet"),
    ("ThinkPad", "laptop"),
    ("lenovo thinkpad", "laptop"),
    ("iPhone 15", "cell phone"),
    ("the Galaxy S23", "cell phone"),
    ("pixel 8", "cell phone"),
    ("redmi note", "cell phone"),
    ("Air Max", "shoe"),
    ("stan smith", "shoe"),
    ("Stratocaster", "guitar"),
    ("les paul", "guitar"),
    ("boeing 737", "airplane"),
    ("Airbus A320", "airplane"),
    ("Samsonite", "suitcase"),
    ("red nalgene", "red water bottle"),
    ("Dyson V11", "vacuum cleaner"),
    ("ikea billy", "bookshelf"),
    ("xerox", "printer"),
    ("Oreo", "cookie"),
])
def test_rewrites(phrase, expected):
    hit = packaged_brands().rewrite(phrase)
    assert hit is not None and hit[0] == expected, (phrase, hit)


def test_a_maker_only_narrows_and_a_line_after_it_still_names_the_thing():
    b = packaged_brands()
    assert b.rewrite("adidas") is None
    assert b.rewrite("ikea billy bookcase")[0] == "bookcase"
    assert b.rewrite("samsung fridge")[0] == "fridge"
    assert b.rewrite("apple") is None and b.rewrite("a tide pod") is None
