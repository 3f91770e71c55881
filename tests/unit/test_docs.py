"""The documentation: the README is a short front page, and docs/ builds as a site strictly and offline.

`make docs` runs ``mkdocs build --strict`` (mkdocs.yml); here the same build goes into a temporary directory, so
that a broken link or anchor, a page left out of the nav or a missing snippet fails the test suite, and the
built pages are searched for anything they would load from the network. The README's quick start is run by
tests/workflow/test_quickstart.py.
"""

from __future__ import annotations

import importlib.util
import os
import re
import subprocess
import sys
from pathlib import Path

import pytest
import yaml

ROOT = Path(__file__).resolve().parents[2]
README = ROOT / "README.md"

# A tag that makes the browser fetch: a script, a stylesheet or font (<link href>), an image, a frame, media.
FETCHING_TAG = re.compile(r"<(script|link|img|iframe|source|video|audio|embed|object)\b[^>]*>", re.I)
NETWORK_URL = re.compile(r"""\b(?:src|href|data)\s*=\s*["']?((?:https?:)?//[^"'\s>]+)""", re.I)
CSS_NETWORK = re.compile(r"""(?:@import\s+(?:url\()?|url\()\s*["']?((?:https?:)?//[^"')\s]+)""", re.I)


def test_readme_is_a_front_page():
    """At most about 300 lines, the two commands as they were, a quick start, and links to docs pages that
    exist (mkdocs checks the links inside docs/, not the README's)."""
    text = README.read_text()
    assert len(text.splitlines()) <= 300
    assert "make run    # creates .venv" in text and "make test   # creates .venv" in text
    assert "## Quick start" in text
    links = re.findall(r"\]\((docs/[^)#]+)(?:#[^)]*)?\)", text)
    assert len(links) >= 10
    for link in links:
        assert (ROOT / link).is_file(), f"README links to {link}, which does not exist"


def test_every_docs_page_is_in_the_nav():
    nav = yaml.safe_load((ROOT / "mkdocs.yml").read_text())["nav"]
    listed = {next(iter(entry.values())) for entry in nav}
    assert listed == {p.name for p in (ROOT / "docs").glob("*.md")}


def test_the_comparison_of_two_scenarios_is_shown_on_a_built_in_example():
    """docs/compare.md: make compare on stud_welding, with its measured per-weight table."""
    text = (ROOT / "docs" / "compare.md").read_text()
    assert "make compare" in text
    shown = re.search(r"^stud_welding: scenario base against paper \(A = base, B = paper\): \d+ inputs differ\n"
                      r"((?:  c_e .*\n)+)", text, re.M)
    assert shown, "the comparison's output on stud_welding"
    rows = shown.group(1).splitlines()
    assert len(rows) == 8 and all(re.search(r"cycle [\d.]+ -> [\d.]+ s, travel [+-]", r) for r in rows)


def _network_fetches(site: Path) -> list[str]:
    found = []
    for page in site.rglob("*.html"):
        html = page.read_text(errors="replace")
        for tag in FETCHING_TAG.finditer(html):
            if tag.group(1).lower() == "link" and not re.search(r"rel=\"?(stylesheet|preload|icon|modulepreload|"
                                                                r"preconnect|dns-prefetch)", tag.group(0), re.I):
                continue  # <link rel="canonical"> and the like fetch nothing
            found += [f"{page.name}: {u}" for u in NETWORK_URL.findall(tag.group(0))]
        if 'class="mermaid"' in html:  # Material fetches mermaid from unpkg for a diagram
            found.append(f"{page.name}: a mermaid diagram")
    for css in site.rglob("*.css"):
        found += [f"{css.name}: {u}" for u in CSS_NETWORK.findall(css.read_text(errors="replace"))]
    return found


def test_docs_build_strictly_and_load_nothing_from_the_network(tmp_path):
    """Skipped where mkdocs is not installed (an environment without the docs extra), except in CI (the variable
    CI set), where make venv installs it and its absence fails."""
    if importlib.util.find_spec("mkdocs") is None or importlib.util.find_spec("material") is None:
        why = "mkdocs / mkdocs-material not installed (the docs extra: pip install -c requirements.lock -e '.[docs]')"
        if os.environ.get("CI"):
            pytest.fail(why)
        pytest.skip(why)
    site = tmp_path / "site"
    env = {**os.environ, "NO_MKDOCS_2_WARNING": "1"}
    r = subprocess.run([sys.executable, "-m", "mkdocs", "build", "--strict", "--config-file", "mkdocs.yml",
                        "--site-dir", str(site)], cwd=ROOT, capture_output=True, text=True, env=env)
    assert r.returncode == 0, r.stdout[-3000:] + r.stderr[-3000:]
    assert "WARNING" not in r.stderr, r.stderr[-3000:]
    pages = {p.name for p in site.glob("*.html")}
    assert {"index.html", "architecture.html", "compare.html", "troubleshooting.html"} <= pages
    index = (site / "index.html").read_text()
    assert "stations/my_station/station.yaml" in index, "the README's quick start, included in the home page"
    assert _network_fetches(site) == []


def test_the_network_check_finds_what_it_should(tmp_path):
    """The check above on pages that do fetch: a script, a Google font, a CSS import; a plain link does not."""
    (tmp_path / "a.html").write_text('<script src="https://unpkg.com/x"></script><a href="https://example.org">x</a>'
                                     '<link rel="stylesheet" href="//fonts.googleapis.com/css?family=Roboto">'
                                     '<link rel="canonical" href="https://example.org/a">')
    (tmp_path / "b.css").write_text('@import url("https://fonts.example/x.css"); a{background:url(img/x.png)}')
    assert _network_fetches(tmp_path) == ["a.html: https://unpkg.com/x", "a.html: //fonts.googleapis.com/css?family=Roboto",
                                          "b.css: https://fonts.example/x.css"]
