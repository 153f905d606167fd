"""Rewrite a generated block of a Markdown file: the text between ``<!-- NAME:start -->``
and ``<!-- NAME:end -->``, so that measured numbers in the docs come from a script."""

from __future__ import annotations

import sys
from pathlib import Path

DOCS = Path(__file__).resolve().parents[1] / "docs"


def replace_block(path: Path, name: str, text: str) -> None:
    """Put ``text`` between the ``name`` markers of ``path`` (exits if they are missing)."""
    start, end = f"<!-- {name}:start -->", f"<!-- {name}:end -->"
    content = path.read_text()
    if start not in content or end not in content:
        sys.exit(f"{path}: no {start} … {end} block to replace")
    head, rest = content.split(start, 1)
    path.write_text(f"{head}{start}\n{text.rstrip()}\n{end}{rest.split(end, 1)[1]}")
    print(f"{path}: {name} block rewritten")
