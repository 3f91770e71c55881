"""The library's layout as the README describes it: every module listed, each saying what it is, none too long."""

from __future__ import annotations

import ast
import re
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]
PACKAGE = ROOT / "workflow" / "ecomotion"
MAX_LINES = 410  # "no module over about 400 lines"


def modules() -> list[Path]:
    return sorted(p for p in PACKAGE.rglob("*.py") if "__pycache__" not in p.parts)


def readme_modules() -> dict[str, str]:
    """The README's module table: `name` (a file, or a folder ending in /) -> its row's text."""
    text = (ROOT / "README.md").read_text()
    section = text[text.index("### Library modules"):text.index("## The workflow")]
    return {m.group(1): m.group(2) for m in re.finditer(r"^\| `([a-z_]+(?:\.py|/))` \| (.+) \|$", section, re.M)}


def test_every_module_says_what_it_is_in_its_first_line():
    for p in modules():
        doc = ast.get_docstring(ast.parse(p.read_text()))
        assert doc and len(doc.splitlines()[0].split()) >= 4, f"{p.relative_to(ROOT)}: no first docstring line"


def test_no_module_is_much_over_400_lines():
    long = {str(p.relative_to(PACKAGE)): n for p in modules() if (n := len(p.read_text().splitlines())) > MAX_LINES}
    assert not long, long


def test_the_readme_lists_exactly_the_modules():
    listed = readme_modules()
    top = {p.name for p in PACKAGE.glob("*.py") if p.name != "__init__.py"}
    packages = {p.name + "/" for p in PACKAGE.iterdir() if (p / "__init__.py").exists()}
    assert set(listed) == top | packages, set(listed) ^ (top | packages)
    for pkg in packages:  # every module of a package is named in its row
        for p in (PACKAGE / pkg).glob("*.py"):
            if p.name != "__init__.py":
                assert f"`{p.stem}`" in listed[pkg], f"{pkg}{p.name} is not in the README's row of {pkg}"
