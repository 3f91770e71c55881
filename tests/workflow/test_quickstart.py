"""The README's quick start, run as a new user would: from a clean checkout, with the README's own text.

The repository is cloned (its committed state) into a temporary directory; the station file is written exactly as
the quick start's YAML block shows it (to the path on its first line), the quick start's snakemake command is run
as written (with this Python's snakemake and the clone's library), and the table it prints is compared with the
table the quick start shows: the same lines with the same words, rows (energy weight and method), columns and
statuses (the failed and fallback counts, exactly), and every number within a stated tolerance. So an edit to the
README's station, command or table, or a change of the code that changes the result, fails here.
"""

from __future__ import annotations

import math
import os
import re
import shlex
import shutil
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]
pytestmark = pytest.mark.slow

# Tolerances of the shown numbers: a percentage within 5 points, any other decimal within 5 % (and at least
# 0.02 in its last shown unit: the table rounds to 0.01); whole numbers (counts) and energy weights exactly.
PCT_POINTS = 5.0
REL = 0.05
ABS = 0.02
NUMBER = re.compile(r"[+-]?\d+(?:\.\d+)?(?:e[+-]\d+)?%?")


def quickstart(readme: str) -> str:
    m = re.search(r"<!-- --8<-- \[start:quickstart\] -->\n(.*)<!-- --8<-- \[end:quickstart\] -->", readme, re.S)
    assert m, "README.md has no quick start between its snippet markers"
    return m.group(1)


def blocks(text: str, lang: str) -> list[str]:
    return re.findall(rf"^```{lang}\n(.*?)^```", text, re.S | re.M)


def station_block(qs: str) -> tuple[str, str]:
    """(path, content) of the quick start's station file: the YAML block whose first line names its path."""
    found = [(m.group(1), b) for b in blocks(qs, "yaml") if (m := re.match(r"# (stations/[\w-]+/station\.yaml)", b))]
    assert len(found) == 1, "the quick start shows one station file, its path on its first line"
    return found[0]


def command(qs: str) -> list[str]:
    lines = [ln for b in blocks(qs, "sh") for ln in b.splitlines() if ln.startswith(".venv/bin/snakemake ")]
    assert len(lines) == 1, "the quick start runs one snakemake command"
    return [sys.executable, "-m", "snakemake", *shlex.split(lines[0])[1:]]


def shown_table(qs: str) -> str:
    tables = blocks(qs, "text")
    assert len(tables) == 1, "the quick start shows one result table"
    return tables[0]


def skeleton(line: str) -> str:
    """The line with every number replaced by #, runs of blanks by one: its words, columns and units."""
    return " ".join(NUMBER.sub("#", line).split())


def _close(shown: str, got: str) -> bool:
    if "%" in shown:
        return "%" in got and abs(float(shown[:-1]) - float(got[:-1])) <= PCT_POINTS
    if "." not in shown:  # a count, or an energy weight such as 1e-08
        return float(shown) == float(got)
    a, b = float(shown), float(got)
    return math.isclose(a, b, rel_tol=REL, abs_tol=ABS)


def differences(shown: str, got: str) -> list[str]:
    """What differs between the shown table and the printed one, beyond the tolerances (empty: they agree)."""
    s_lines = [ln for ln in shown.strip().splitlines() if ln.strip()]
    g_lines = [ln for ln in got.strip().splitlines() if ln.strip()]
    if [skeleton(ln) for ln in s_lines] != [skeleton(ln) for ln in g_lines]:
        return ["the lines differ beyond their numbers:", *s_lines, "--- printed:", *g_lines]
    out = []
    for s_ln, g_ln in zip(s_lines, g_lines):
        for s_num, g_num in zip(NUMBER.findall(s_ln), NUMBER.findall(g_ln)):
            if not _close(s_num, g_num):
                out.append(f"{s_num} shown, {g_num} printed, in: {g_ln.strip()}")
    return out


def test_the_comparison_of_tables_is_strict_where_it_should_be():
    row = "   0e+00  optimized          1.33 s (-21.2%)    179.0%   9.73 kJ (+55.7%)       0         0"
    assert differences(row, row) == []
    assert differences(row, row.replace("1.33 s", "1.36 s").replace("179.0%", "175.1%")) == []  # within tolerance
    assert differences(row, row.replace("1.33 s", "1.43 s"))  # 7.5 %
    assert differences(row, row.replace("(-21.2%)", "(-14.0%)"))  # 7.2 points
    assert differences(row, row[:-1] + "1")  # a fallback
    assert differences(row, row.replace("optimized", "velocity_tuned"))
    assert differences(row, row.replace("0e+00", "1e-08"))
    assert differences(row + "\n" + row, row)  # a row missing


def test_the_readme_quick_start_runs_from_a_clean_checkout_and_prints_its_table(tmp_path):
    if shutil.which("git") is None or not (ROOT / ".git").exists():
        pytest.fail(f"the quick start test clones the repository: {ROOT} is no git checkout (or git is missing)")
    clone = tmp_path / "clone"
    subprocess.run(["git", "clone", "-q", str(ROOT), str(clone)], check=True)
    qs = quickstart((clone / "README.md").read_text())
    path, content = station_block(qs)
    assert not (clone / path).exists(), f"{path} is in the repository: the quick start writes a new station"
    (clone / path).parent.mkdir(parents=True)
    (clone / path).write_text(content)

    env = {**os.environ, "PYTHONPATH": str(clone / "workflow")}  # the clone's library, not this checkout's
    r = subprocess.run(command(qs), cwd=clone, capture_output=True, text=True, env=env, timeout=1800)
    assert r.returncode == 0, r.stdout[-3000:] + r.stderr[-3000:]

    station = path.split("/")[1]
    printed = (clone / "results" / station / "base" / "report" / "comparison.txt").read_text()
    assert printed.strip() in r.stdout, "the run prints the station's comparison at its end"
    assert differences(shown_table(qs), printed) == []
