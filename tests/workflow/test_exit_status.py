"""How a run ends: an incomplete station gives a summary and status 1 (unless allowed); a bad station
file gives one line and no job, whatever is wrong with it."""

import subprocess
import sys

import pytest

from runs import copy_project

pytestmark = pytest.mark.slow

CMD = [sys.executable, "-m", "snakemake", "--cores", "2", "--configfile", "config/test/config.yaml"]


def test_incomplete_station_ends_the_run_with_a_summary_and_status_1(tmp_path):
    d = copy_project(tmp_path)
    p = d / "stations" / "tiny" / "station.yaml"
    # the planner steps 0.5 mrad at a time for 20 ms: seg01 (over the wall) cannot be planned; the
    # other two segments are straight lines, certified without the planner
    p.write_text(p.read_text().replace("planner: {time_limit_s: 10.0}",
                                       "planner: {time_limit_s: 0.02, range_rad: 0.0005}"))
    r = subprocess.run(CMD, cwd=d, capture_output=True, text=True)
    out = r.stdout + r.stderr
    assert r.returncode == 1, out[-3000:]
    assert (d / "results" / "tiny" / "base" / "report" / "comparison.txt").exists()  # every job ran
    lines = [x for x in out.splitlines() if x.startswith("ecomotion:")]
    assert lines[0].startswith("ecomotion: incomplete: tiny/base: 1 of 3 segments have no trajectory: "
                               "seg01 (left -> right, 4 of 4 trajectories): planning failed: RRTConnect found "
                               "no collision-free path within its time limit of 0.02 s"), lines
    assert lines[1].startswith("ecomotion: 1 station incomplete (set allow_incomplete: true"), lines
    assert "Traceback" not in out

    # a sweep that expects failures: the same summary, status 0 (the report is redone so that the run
    # has something to do and ends through its end-of-run hook)
    r = subprocess.run(CMD + ["--config", "allow_incomplete=True", "--forcerun", "report_station"], cwd=d,
                       capture_output=True, text=True)
    out = r.stdout + r.stderr
    assert r.returncode == 0, out[-3000:]
    assert "ecomotion: incomplete: tiny/base: 1 of 3 segments" in out


def test_latin1_station_gives_one_line_and_no_job(tmp_path):
    d = copy_project(tmp_path)
    p = d / "stations" / "tiny" / "station.yaml"
    p.write_bytes(p.read_bytes().replace(b"name: tiny", "name: Tür".encode("latin-1")))
    r = subprocess.run(CMD, cwd=d, capture_output=True, text=True)
    out = r.stdout + r.stderr
    assert r.returncode != 0
    lines = [x for x in out.splitlines() if "ecomotion" in x]
    assert lines == ["ecomotion: bad station: stations/tiny/station.yaml: line 2, column 8: not UTF-8 text: "
                     "byte 0xFC at offset 99 is not valid UTF-8 (it looks like Latin-1 or Windows-1252 ('ü'); "
                     "save it as UTF-8)"], out[-3000:]
    assert "Traceback" not in out and "common.smk" not in out
    assert not (d / "results").exists()


@pytest.mark.parametrize("overlay, line", [
    ("stations: [tiny]\nscenario:\n  base: {}\n", "ecomotion: config: scenario: unknown key 'scenario' "
                                                   "(did you mean 'scenarios'?)"),
    ("stations: [tinny]\n", "ecomotion: config: stations[0]: no station 'tinny' in stations/ (did you mean 'tiny'?)"),
    ("stations: [tiny]\ncompare: [{station: tiny, a: base, b: papr}]\n",
     "ecomotion: config: compare[0].b: unknown scenario 'papr' (did you mean 'paper'?)"),
])
def test_a_mistyped_config_key_or_station_gives_one_line_and_no_job(tmp_path, overlay, line):
    """Not the schema validator's dump of the whole config schema (117 lines before): one line with a hint."""
    d = copy_project(tmp_path)
    (d / "config" / "typo.yaml").write_text(overlay)
    r = subprocess.run([sys.executable, "-m", "snakemake", "-n", "--configfile", "config/typo.yaml"], cwd=d,
                       capture_output=True, text=True)
    out = r.stdout + r.stderr
    assert r.returncode != 0 and line in out.splitlines(), out[-2000:]
    assert len(out.splitlines()) <= 4 and "Traceback" not in out and "Failed validating" not in out, out
