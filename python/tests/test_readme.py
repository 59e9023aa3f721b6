"""The README's Python example, run as a reader would run it: the printed
lines must be those the README says it prints (docs/guide/testing.md,
"Examples that run")."""

from __future__ import annotations

import contextlib
import io
import re
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]


def _blocks(text: str, info: str) -> list[str]:
    return re.findall(r"^```" + info + r"\n(.*?)^```", text, re.M | re.S)


def test_the_readme_python_example_prints_what_the_readme_says(tmp_path, monkeypatch):
    readme = (ROOT / "README.md").read_text()
    code = _blocks(readme, "python")
    assert len(code) == 1, "the README has one Python example"
    # what it prints: the ```text block right after the example
    after = readme.split(code[0], 1)[1]
    expected = _blocks(after, "text")[0]
    monkeypatch.chdir(tmp_path)
    out = io.StringIO()
    with contextlib.redirect_stdout(out):
        exec(compile(code[0], "README.md", "exec"), {})
    assert out.getvalue() == expected
