"""Shared helper: each benchmark owns one section of bench/RESULTS.md, replaced atomically."""
from __future__ import annotations

import os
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


def load_average() -> str:
    """The 1/5/15-minute load average as "a/b/c" (printed beside every timing), or "n/a" where the OS has none."""
    try:
        return "/".join(f"{x:.2f}" for x in os.getloadavg())
    except OSError:
        return "n/a"


def publish(name: str, text: str, *, write: bool) -> str:
    """Print `text` and, if `write`, store it as the section `name` as it is (its own heading); returns it."""
    print(text)
    if write:
        write_section(name, text)
    return text


def emit_section(name: str, lines: list[str], write: bool) -> str:
    """Print the section `name` made of `lines` (under a `## name` heading) and, if `write`, store it; returns it."""
    return publish(name, f"## {name}\n\n" + "\n".join(lines) + "\n", write=write)
