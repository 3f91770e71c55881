"""The review page and the comparison page in a real headless browser: Debian's Chromium, driven by Playwright.

Each page loads without a console error or a page error and without any network request (every request
the browser makes is recorded: only file: and data: URLs), and its first screen (1280 x 800) shows the
station table; a screenshot of each is saved in the test's folder (its path printed: pytest -s). The
pages come from the tiny station's run (tiny_run), the two-robot station's (cell_run), and a run of the
tiny station in the scenarios base and paper compared (config compare). Skipped where Chromium or
Playwright is missing, unless CI is set (.ci/run installs Chromium).
"""

from __future__ import annotations

import os
import shutil
import subprocess
import sys
from pathlib import Path

import pandas as pd
import pytest

from runs import TEST_CONFIG, clone_run, write_overlay

from ecomotion.jobs.layout import PATHS
from ecomotion.results.columns import COMPARISON, COMPARISON_INPUTS

pytestmark = pytest.mark.slow
ROOT = Path(__file__).resolve().parents[2]
CHROMIUM = shutil.which("chromium") or "/usr/bin/chromium"
FLAGS = ["--headless", "--no-sandbox", "--disable-gpu", "--disable-quic", "--no-first-run",
         "--disable-background-networking", "--disable-component-update", "--disable-sync"]
SCREEN = {"width": 1280, "height": 800}


def _missing(what: str):
    if os.environ.get("CI"):
        pytest.fail(f"{what} is missing on CI (.ci/run installs Chromium; playwright is in the test extra)")
    pytest.skip(f"{what} is missing")


@pytest.fixture(scope="module")
def browser(tmp_path_factory):
    """Headless Chromium with a fresh profile (no browser of Playwright's own: it downloads none)."""
    if not Path(CHROMIUM).exists():
        _missing("chromium")
    try:
        from playwright.sync_api import sync_playwright
    except ImportError:
        _missing("playwright")
    with sync_playwright() as p:
        ctx = p.chromium.launch_persistent_context(str(tmp_path_factory.mktemp("chromium-profile")),
                                                   executable_path=CHROMIUM, headless=True, args=FLAGS,
                                                   viewport=SCREEN)
        yield ctx
        ctx.close()


def open_page(browser, path: Path, shot: Path):
    """The page loaded with every request and error recorded; asserts none went to the network and no
    error occurred, and saves a screenshot of the first screen."""
    page = browser.new_page()
    requests, errors = [], []
    page.on("request", lambda r: requests.append(r.url))
    page.on("console", lambda m: errors.append(f"console: {m.text}") if m.type == "error" else None)
    page.on("pageerror", lambda e: errors.append(f"page error: {e}"))
    page.goto(path.as_uri())
    page.wait_for_load_state("load")
    page.screenshot(path=str(shot))
    print(f"\nscreenshot of {path.name}: {shot}")
    assert not errors, errors
    assert requests and requests[0] == path.as_uri()
    assert all(u.startswith(("file:", "data:")) for u in requests), requests
    return page


def on_first_screen(page, selector: str) -> str:
    """The element's text; asserts it lies wholly within the first screen."""
    el = page.locator(selector)
    box = el.bounding_box()
    assert box is not None and box["y"] >= 0 and box["y"] + box["height"] <= SCREEN["height"], (selector, box)
    return el.inner_text()


def local_links(page) -> list[Path]:
    hrefs = page.eval_on_selector_all("a[href]", "els => els.map(e => e.href)")
    return [Path(h.removeprefix("file://")) for h in hrefs if h.startswith("file:") and "#" not in h]


def test_the_review_page_opens_on_the_station_table(browser, tiny_run, tmp_path):
    page = open_page(browser, tiny_run / "results" / "review.html", tmp_path / "review_tiny.png")
    text = on_first_screen(page, "#stations")
    station = pd.read_parquet(tiny_run / "results" / "tiny" / "base" / "report" / "station.parquet")
    for header in ("Station", "Cycle time optimised [s]", "Cycle time velocity tuned [s]", "Takt margin [s]", "Saving per cycle [s]", "Energy saving [kWh/year]",
                   "CO2 saving [t/year]"):
        assert header in text, header
    for _, r in station[station["method"] == "optimized"].iterrows():
        assert f"{r['cycle_time_s']:.2f}" in text  # the optimised cycle time of every weight
    assert "Dynamics: " + station["dynamics"].iloc[0] in page.inner_text("body")
    # every link to a result file resolves, but the Snakemake report's (`snakemake --report results/report.html`
    # writes it after the run; make run does)
    links = local_links(page)
    assert any(p.name == "seg00.png" for p in links)
    later = [tiny_run / "results" / "report.html"]
    assert [p for p in links if not p.exists() and p not in later] == [], "broken links"
    # the segments sort by a column on a click (smallest clearance first)
    table = page.locator("table.sortable").first
    table.locator("th", has_text="Smallest clearance [mm]").click()
    col = [h.strip() for h in table.locator("th").all_inner_texts()].index("Smallest clearance [mm]")
    values = [float(v) for v in table.locator(f"tr td:nth-child({col + 1})").all_inner_texts()]
    assert values == sorted(values) and len(values) == 3


def test_the_review_page_of_a_cell(browser, cell_run, tmp_path):
    page = open_page(browser, cell_run / "results" / "review.html", tmp_path / "review_cell.png")
    assert "tiny_cell.left" in on_first_screen(page, "#stations")
    cells = on_first_screen(page, "#cells")
    assert "tiny_cell / base" in cells and "Closest robots [mm]" in cells
    assert page.locator("img[alt^='Gantt chart of tiny_cell']").count() == 1


@pytest.fixture(scope="module")
def compared(tiny_run, tmp_path_factory):
    """The tiny station's run with the paper's model beside base, compared (config compare); the paper's model
    at the first weight only (half the jobs), so that the other weight is one side's only."""
    d = clone_run(tiny_run, tmp_path_factory.mktemp("compare") / "p")
    paper = {"drives": {"rotor_inertia": False, "friction": False}, "torque_rate": {"enabled": False},
             "energy_weights": [0.0]}
    overlay = write_overlay(d, "compare", {"scenarios": {"paper": paper},
                                           "compare": [{"station": "tiny", "a": "base", "b": "paper"}]})
    r = subprocess.run([sys.executable, "-m", "snakemake", "--cores", "2", "--configfile", TEST_CONFIG, overlay],
                       cwd=d, capture_output=True, text=True)
    assert r.returncode == 0, r.stdout[-3000:] + r.stderr[-3000:]
    return d


def test_two_scenarios_compared(browser, compared, tiny_run, tmp_path):
    files = {k: compared / PATHS["compare_scenarios"][k].format(station="tiny", scenario_a="base", scenario_b="paper")
             for k in ("table", "inputs", "html")}
    cmp, inputs = pd.read_parquet(files["table"]), pd.read_parquet(files["inputs"])
    assert list(cmp.columns) == COMPARISON.names and list(inputs.columns) == COMPARISON_INPUTS.names
    cyc = cmp[cmp["segment"] == -1]
    assert len(cyc) == 4 and len(cmp) == 4 + 3 * 4  # per weight and method the cycle and its three segments
    base = pd.read_parquet(compared / "results" / "tiny" / "base" / "report" / "station.parquet")
    paper = pd.read_parquet(compared / "results" / "tiny" / "paper" / "report" / "station.parquet")
    assert set(paper["c_e"]) == {0.0}
    for side, st in (("a", base), ("b", paper)):
        got = cyc.set_index(["c_e", "method"])[f"{side}_cycle_time_s"].dropna()
        assert got.to_dict() == pytest.approx(st.set_index(["c_e", "method"])["cycle_time_s"].to_dict())
    # the weight only A swept: B's side missing, in the cycle and every segment
    only_a = cmp[cmp["c_e"] == 1e-8]
    assert len(only_a) == 2 * 4 and set(only_a["b_status"]) == {"missing"} and only_a["status_changed"].all()
    # a scenario changes settings only: the robot, tool and cell and their files are the same
    items = set(inputs["item"])
    assert {"overrides.torque_rate.enabled", "definition.settings.torque_rate.enabled", "settings.dynamics",
            "overrides.energy_weights", "definition.settings.energy_weights"} <= items
    assert all(i.startswith(("overrides.", "definition.settings.", "settings.")) for i in items), items
    dyn = inputs.set_index("item").loc["settings.dynamics"]
    assert dyn["a"] != dyn["b"]
    page = open_page(browser, files["html"], tmp_path / "comparison.png")
    assert "torque_rate" in on_first_screen(page, "#inputs")
    review = open_page(browser, compared / "results" / "review.html", tmp_path / "review_compared.png")
    assert files["html"] in local_links(review)
    # the same comparison by hand, on the two result trees
    out = tmp_path / "by_hand"
    r = subprocess.run([sys.executable, str(ROOT / "workflow" / "scripts" / "compare_scenarios.py"),
                        str(tiny_run / "results"), str(compared / "results"), "--station", "tiny",
                        "--scenario", "base", "--scenario-b", "paper", "--out", str(out)],
                       capture_output=True, text=True)
    assert r.returncode == 0, r.stdout[-2000:] + r.stderr[-2000:]
    pd.testing.assert_frame_equal(pd.read_parquet(out / "comparison.parquet"), cmp)
    pd.testing.assert_frame_equal(pd.read_parquet(out / "inputs.parquet"), inputs)
    print(r.stdout)
