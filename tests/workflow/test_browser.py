"""The review page and the comparison page in a real headless browser: Debian's Chromium, driven by Playwright.

Each page loads without a console error or a page error and without any network request (every request
the browser makes is recorded: only file: and data: URLs), and its first screen (1280 x 800) shows the
station table; a screenshot of each is saved in the test's folder (its path printed: pytest -s). The
pages come from the tiny station's run (tiny_run), the two-robot station's (cell_run), and a run of the
tiny station in the scenarios base and paper compared (config compare). The 3D playback pages of the tiny
station and of the two-robot station play there too: drawn (a canvas that is not blank), the play control
runs the time, two times of the motion look different, the velocity-tuned motion switches in. So do the
pages of issue 26's stations, stud_welding and fig4_cell (both robots), built from the real station files
(robot, tool, cell; no workflow run: theirs take too long) with a short motion per robot
(tests/playback_scenes.py): the IRB 6640 drawn from its URDF visuals, and the pixels that change between
two times lie where the robots' joints are on the screen. Skipped where Chromium or Playwright is missing,
unless CI is set (.ci/run installs Chromium).
"""

from __future__ import annotations

import os
import shutil
import subprocess
import sys
from pathlib import Path

import numpy as np
import pandas as pd
import pytest

from playback_scenes import short_playback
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


def _playback_facts(page_path: Path) -> dict:
    import re

    text = page_path.read_text()
    data = re.search(r'<script id="playback-data" type="application/json">(.*?)</script>', text, re.S).group(1)
    return __import__("json").loads(data)["facts"]


def _canvas_shot(page, path: Path):
    from PIL import Image

    page.locator("#meshcat-pane canvas").screenshot(path=str(path))
    return np.asarray(Image.open(path).convert("RGB"), dtype=np.int16)


def test_the_playback_covers_the_whole_cycle(tiny_run, cell_run):
    """Each playback page's motions last the cycle of the station's table (travel, approach, depart and the
    welds' process times: all but the fixed time), and a cell's page the coordinated cycle."""
    station = pd.read_parquet(tiny_run / "results" / "tiny" / "base" / "report" / "station.parquet")
    for _, r in station.iterrows():
        page = tiny_run / PATHS["playback_station"]["html"].format(station="tiny", scenario="base",
                                                                    ce=f"{r['c_e']:g}")
        facts = _playback_facts(page)
        assert facts["variants"][r["method"]]["duration_s"] == pytest.approx(r["cycle_time_s"] - r["fixed_time_s"],
                                                                             abs=1e-6)
    cell = pd.read_parquet(cell_run / "results" / "tiny_cell" / "base" / "cell" / "cell.parquet")
    for _, r in cell[cell["robot"] == "cell"].iterrows():
        page = cell_run / PATHS["playback_cell"]["html"].format(cell="tiny_cell", scenario="base", ce=f"{r['c_e']:g}")
        facts = _playback_facts(page)
        assert facts["robots"] == ["left", "right"] and facts["cell"]
        assert facts["variants"]["optimized"]["duration_s"] == pytest.approx(r["finish_s"], abs=0.011)


@pytest.mark.parametrize("run", ["tiny_run", "cell_run"])
def test_the_playback_plays_in_the_browser(browser, run, request, tmp_path):
    """The page loads from disk with no request beyond file: and data: and no error; its canvas is drawn; the
    play control advances the time; two times of the motion look different; the variants switch."""
    root = request.getfixturevalue(run)
    pages = sorted((root / "results").glob("*/base/playback/ce*.html")) + \
        sorted((root / "results").glob("*/base/cell/ce*/playback.html"))
    assert pages, "no playback page"
    path = pages[-1]
    page = open_page(browser, path, tmp_path / f"playback_{run}_t0.png")
    page.wait_for_function("() => window.viewer && viewer.animator.duration > 0")
    duration = page.evaluate("() => viewer.animator.duration")
    assert duration == pytest.approx(next(iter(_playback_facts(path)["variants"].values()))["duration_s"], rel=1e-6)
    first = _canvas_shot(page, tmp_path / f"playback_{run}_canvas0.png")
    assert len(np.unique(first.reshape(-1, 3), axis=0)) > 200, "the canvas is blank"
    # scrub to the middle of the cycle (meshcat's time slider calls seek): the robots stand elsewhere
    page.evaluate(f"() => {{ viewer.animator.seek({duration / 2}); viewer.animator.display_progress({duration / 2}); }}")
    page.wait_for_timeout(300)
    middle = _canvas_shot(page, tmp_path / f"playback_{run}_canvas1.png")
    changed = np.abs(first - middle).sum(axis=2) > 30
    assert changed.mean() > 0.002, "the robot did not move between two times"
    print(f"\nscreenshots of {path.name}: {tmp_path}")
    # meshcat's play control (its Animations folder) runs the clock
    page.evaluate("() => { viewer.animator.reset(); }")
    page.locator(".dg li.function .property-name", has_text="play").first.click()
    page.wait_for_timeout(800)
    t = page.evaluate("() => viewer.animator.time")
    assert 0 < t <= duration
    assert page.locator("#readout").inner_text().startswith("t = ")
    assert page.locator("#readout").inner_text() != "t = 0.00 s"
    # the velocity-tuned motion switches in (its own duration) and the time is kept
    page.locator("#variants input[value='velocity_tuned']").check()
    page.wait_for_timeout(200)
    assert "velocity tuned" in page.locator("#readout").inner_text()
    assert page.evaluate("() => viewer.animator.duration") == pytest.approx(
        _playback_facts(path)["variants"]["velocity_tuned"]["duration_s"], rel=1e-6)
    page.screenshot(path=str(tmp_path / f"playback_{run}_tuned.png"))


def _rendered(page, path: Path) -> np.ndarray:
    """What the viewer renders (its WebGL canvas alone, without the page's panel and meshcat's controls over
    it), saved as a PNG and returned as RGB."""
    import base64
    import io

    from PIL import Image

    url = page.evaluate("() => viewer.capture_image()")
    path.write_bytes(base64.b64decode(url.split(",", 1)[1]))
    return np.asarray(Image.open(io.BytesIO(path.read_bytes())).convert("RGB"), dtype=np.int16)


def _screen_points(page, paths: list[str]) -> np.ndarray:
    """(len(paths), 2): the pixels of the canvas where the origins of the scene's nodes ``paths`` are drawn."""
    return np.array(page.evaluate("""(paths) => {
        const el = viewer.renderer.domElement;
        return paths.map(p => {
            const v = viewer.scene_tree.find(p.split("/").filter(x => x)).object
                .getWorldPosition(new MeshCat.THREE.Vector3()).project(viewer.camera);
            return [(v.x + 1) / 2 * el.clientWidth, (1 - v.y) / 2 * el.clientHeight];
        });
    }""", paths))


@pytest.mark.parametrize("station,robots", [("stud_welding", [None]), ("fig4_cell", ["left", "right"])])
def test_a_real_station_plays_in_the_browser(browser, station, robots, tmp_path):
    """A station of issue 26, built from its file with a short motion per robot: the page loads with no
    request beyond file: and data: and no error, draws, and two times of the motion differ where the robots
    are (every changed pixel near a robot's joints on the screen, each robot's surroundings changed)."""
    html = tmp_path / f"{station}.html"
    facts = short_playback(ROOT / "stations" / station, robots, html, tmp_path / f"{station}.mcap")
    names = [r or "robot" for r in robots]
    assert facts["robots"] == names
    for name in names:  # the IRB 6640 as its URDF shows it: every link from its visuals
        assert facts["drawn"][name] == {"visual_links": ["base_link"] + [f"link_{k}" for k in range(1, 7)],
                                        "collision_links": []}
    page = open_page(browser, html, tmp_path / f"{station}_first_screen.png")
    page.wait_for_function("() => window.viewer && viewer.animator.duration > 0")
    duration = page.evaluate("() => viewer.animator.duration")
    assert duration == pytest.approx(facts["variants"]["optimized"]["duration_s"], rel=1e-6)
    joints = {n: [f"/robots/{n}/joint_{k}" for k in range(1, 7)] for n in names}
    first = _rendered(page, tmp_path / f"{station}_t0.png")
    assert len(np.unique(first.reshape(-1, 3), axis=0)) > 200, "the canvas is blank"
    at = {n: _screen_points(page, joints[n]) for n in names}
    t = 0.45 * duration  # every robot on its way out (the second one starts later)
    page.evaluate(f"() => {{ viewer.animator.seek({t}); viewer.animator.display_progress({t}); }}")
    page.wait_for_timeout(300)
    later = _rendered(page, tmp_path / f"{station}_t1.png")
    print(f"\nscreenshots of {station}: {tmp_path}")
    changed = np.argwhere(np.abs(first - later).sum(axis=2) > 30)[:, ::-1]  # (x, y) of every changed pixel
    assert len(changed) > 0.002 * first.shape[0] * first.shape[1], "the robots did not move between two times"
    # where each robot is on the screen: its joints at both times, and its size there (their spread)
    points = {n: np.vstack([at[n], _screen_points(page, joints[n])]) for n in names}
    size = {n: float(np.ptp(p, axis=0).max()) for n, p in points.items()}
    dist = {n: np.linalg.norm(changed[:, None, :] - p[None, :, :], axis=2).min(axis=1) for n, p in points.items()}
    print({n: f"{size[n]:.0f} px" for n in names}, f"{len(changed)} pixels changed")
    assert np.mean(np.any([dist[n] < size[n] for n in names], axis=0)) > 0.98, "pixels changed away from the robots"
    for n in names:  # each robot's own surroundings changed
        assert 50 < size[n] and np.sum(dist[n] < 0.5 * size[n]) > 500, n
