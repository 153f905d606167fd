"""The README's Python snippets run as printed (in a temporary folder)."""

from __future__ import annotations

import re
from pathlib import Path

import pytest

README = Path(__file__).resolve().parents[1] / "README.md"
SNIPPETS = re.findall(r"```python\n(.*?)```", README.read_text(), flags=re.DOTALL)


def test_the_readme_has_python_snippets():
    assert len(SNIPPETS) >= 2


@pytest.mark.parametrize("code", SNIPPETS, ids=[f"snippet{k + 1}" for k in range(len(SNIPPETS))])
def test_a_readme_snippet_runs(code, tmp_path, monkeypatch, capsys):
    monkeypatch.chdir(tmp_path)
    exec(compile(code, f"README snippet in {README.name}", "exec"), {"__name__": "readme"})
    assert not list(Path.cwd().glob("runs"))  # the API writes nothing unless asked to
