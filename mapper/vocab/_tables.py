"""The hand-curated tables' file format (data/brands.tsv, data/regional.tsv, data/uses.tsv): UTF-8 lines of
tab-separated fields, '#' comment lines and blank lines between them."""
from __future__ import annotations

from pathlib import Path

from ._errors import VocabularyFileError


def tsv_rows(path: Path) -> list[tuple[int, list[str], str]]:
    """(line number, fields, the line) of each data line; an unreadable file raises VocabularyFileError naming it."""
    try:
        lines = path.read_text(encoding="utf-8").splitlines()
    except (OSError, UnicodeDecodeError) as exc:
        raise VocabularyFileError(path, f"cannot be read ({exc})") from None
    return [(n, line.split("\t"), line) for n, line in enumerate(lines, 1)
            if line.strip() and not line.startswith("#")]
