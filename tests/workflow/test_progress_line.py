"""The progress line through a real run (``--logger ecomotion``): on a terminal (a pseudo-terminal here) one
updating line and Snakemake's full log in its file; off a terminal the plain log, as without the plugin."""

from __future__ import annotations

import os
import pty
import select
import subprocess
import sys
import time

import pytest

from runs import TEST_CONFIG, clone_run

pytestmark = pytest.mark.slow
# the tiny station's three plans and their table, run again
ARGS = ["results/tiny/base/plan_summary.parquet", "--cores", "2", "--logger", "ecomotion", "--forcerun", "plan_path",
        "--configfile", TEST_CONFIG]


def on_a_terminal(cmd, cwd, timeout=600) -> tuple[int, str]:
    """Run ``cmd`` with stdout and stderr on a pseudo-terminal; (exit status, everything it wrote)."""
    master, slave = pty.openpty()
    p = subprocess.Popen(cmd, cwd=cwd, stdin=subprocess.DEVNULL, stdout=slave, stderr=slave,
                         env={**os.environ, "TERM": "xterm"})
    os.close(slave)
    out, end = b"", time.monotonic() + timeout
    while time.monotonic() < end:
        ready, _, _ = select.select([master], [], [], 0.5)
        if ready:
            try:
                chunk = os.read(master, 65536)
            except OSError:  # the other side closed
                break
            if not chunk:
                break
            out += chunk
        elif p.poll() is not None:
            break
    os.close(master)
    return p.wait(timeout=60), out.decode(errors="replace")


def newest_log(project):
    return max((project / ".snakemake" / "log").glob("*.snakemake.log"), key=lambda f: f.stat().st_mtime)


def test_one_updating_line_on_a_terminal_and_the_full_log_in_its_file(tiny_run, tmp_path):
    d = clone_run(tiny_run, tmp_path / "p")
    code, out = on_a_terminal([sys.executable, "-m", "snakemake", *ARGS], d)
    assert code == 0, out[-3000:]
    frames = [f.strip() for f in out.replace("\r\n", "\n").split("\r\x1b[K")]
    lines = [f for f in frames if f.startswith("ecomotion: ")]
    assert any("0/4 jobs" in f for f in lines) and any("about" in f and "left" in f for f in lines)
    last = lines[-1].splitlines()[0]  # what follows it (the end-of-run summary) starts on a line of its own
    assert last.startswith("ecomotion: 4/4 jobs (100%)") and last.endswith("done"), lines[-1]
    assert "Select jobs to execute" not in out and "Finished jobid" not in out  # the chatter is in the file
    assert "Complete log(s):" in out
    log = newest_log(d).read_text()
    assert log.count("Finished jobid") == 4 and "Select jobs to execute" in log


def test_the_plain_log_off_a_terminal(tiny_run, tmp_path):
    d = clone_run(tiny_run, tmp_path / "p")
    r = subprocess.run([sys.executable, "-m", "snakemake", *ARGS], cwd=d, capture_output=True, text=True)
    assert r.returncode == 0, r.stderr[-3000:]
    out = r.stdout + r.stderr
    assert out.count("Finished jobid") == 4 and "4 of 4 steps (100%) done" in out
    assert "\x1b[K" not in out and "ecomotion: 4/4" not in out
