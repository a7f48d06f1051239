"""Shared helper: each benchmark owns one section of bench/RESULTS.md, replaced atomically."""
from __future__ import annotations

import re
from pathlib import Path

from mapstore import write_bytes_atomic

RESULTS = Path(__file__).resolve().parent / "RESULTS.md"
HEADER = "# Benchmark results\n\nEach section is written by the benchmark it names (`python -m bench.NAME`); machine: see each section.\n"


def write_section(name: str, markdown: str) -> None:
    """Replace (or append) the section `name` of bench/RESULTS.md."""
    text = RESULTS.read_text() if RESULTS.exists() else HEADER
    block = f"<!-- {name} -->\n{markdown.rstrip()}\n<!-- /{name} -->"
    pattern = re.compile(rf"<!-- {re.escape(name)} -->.*?<!-- /{re.escape(name)} -->", re.S)
    text = pattern.sub(lambda _: block, text) if pattern.search(text) else text.rstrip() + "\n\n" + block + "\n"
    write_bytes_atomic(RESULTS, text.encode())
