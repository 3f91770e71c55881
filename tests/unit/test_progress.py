"""The progress line: its estimate from made-up log records on a made-up clock, and the logger plugin that
draws it (on a pretend terminal, and standing aside where there is none)."""

from __future__ import annotations

import io
import logging
import sys
from types import SimpleNamespace

import pytest

from ecomotion.jobs.progress import Progress, clock_text, shows


class Clock:
    def __init__(self):
        self.t = 100.0

    def __call__(self):
        return self.t


def rec(event=None, msg=None, level=logging.INFO, **extra):
    r = logging.makeLogRecord({"msg": msg, "levelno": level, "levelname": logging.getLevelName(level), **extra})
    if event is not None:
        r.event = event
    return r


def run_info(**per_rule):
    return rec("run_info", stats={**per_rule, "total": sum(per_rule.values())})


def test_the_estimate_weights_the_jobs_left_by_their_rules_mean_time():
    clock = Clock()
    p = Progress(clock)
    p.update(run_info(plan=2, solve=2, report=1))
    assert p.line().startswith("ecomotion: 0/5 jobs (0%), 0:00 elapsed, estimating the time left")
    # two jobs side by side: plan 1 takes 2 s, plan 2 takes 4 s
    p.update(rec("job_info", jobid=1, rule_name="plan"))
    p.update(rec("job_info", jobid=2, rule_name="plan"))
    clock.t += 2
    p.update(rec("job_finished", job_id=1))
    p.update(rec("progress", done=1, total=5))
    clock.t += 2
    p.update(rec("job_finished", job_id=2))
    p.update(rec("progress", done=2, total=5))
    # work done 6 s in 4 s of wall time; left: 2 solves and a report at the mean of all jobs (3 s): 9 s of work
    assert p.remaining_s() == pytest.approx(9 * 4 / 6)
    # a solve takes 10 s: the other solve is counted at 10 s, the report at the mean of all (16 / 3 s)
    p.update(rec("job_info", jobid=3, rule_name="solve"))
    clock.t += 10
    p.update(rec("job_finished", job_id=3))
    p.update(rec("progress", done=3, total=5))
    assert p.remaining_s() == pytest.approx((10 + 16 / 3) * 14 / 16)
    # a running job counts with what is left of its rule's mean
    p.update(rec("job_info", jobid=4, rule_name="solve"))
    clock.t += 4
    assert p.remaining_s() == pytest.approx((6 + 16 / 3) * 18 / 20)
    line = p.line()
    assert "3/5 jobs (60%), 0:18 elapsed, about 0:10 left; running 1: solve" in line
    assert len(p.line(width=30)) == 30
    p.update(rec("job_finished", job_id=4))
    p.update(rec("job_info", jobid=5, rule_name="report"))
    p.update(rec("job_finished", job_id=5))
    p.update(rec("progress", done=5, total=5))
    assert p.finished and p.remaining_s() == 0 and p.line().endswith("elapsed, done")


def test_jobs_a_checkpoint_adds_count_at_the_mean_and_failures_are_counted():
    clock = Clock()
    p = Progress(clock)
    p.update(run_info(a=1))
    p.update(rec("job_info", jobid=1, rule_name="a"))
    clock.t += 3
    p.update(rec("job_finished", job_id=1))
    p.update(rec("progress", done=1, total=4))  # the DAG grew by three jobs
    assert p.remaining_s() == pytest.approx(3 * 3.0)
    p.update(rec("job_info", jobid=2, rule_name="b"))
    p.update(rec("job_error", jobid=2, level=logging.ERROR, msg="Error in rule b"))
    assert "1 failed" in p.line() and not p.running


def test_what_is_printed_above_the_line():
    assert shows(rec(level=logging.WARNING, msg="careful"))
    assert shows(rec("job_error", level=logging.ERROR))
    assert shows(rec(msg="Complete log(s): /x/.snakemake/log/a.snakemake.log"))
    assert not shows(rec(msg="Select jobs to execute..."))
    assert not shows(rec("job_info", jobid=1, rule_name="a"))
    assert clock_text(3725.4) == "1:02:05" and clock_text(59.6) == "1:00"


class Terminal(io.StringIO):
    def isatty(self):
        return True


def handler(monkeypatch, stream):
    from snakemake_logger_plugin_ecomotion import LogHandler

    monkeypatch.setattr(sys, "stderr", stream)
    monkeypatch.setenv("TERM", "xterm")
    return LogHandler(SimpleNamespace(stdout=False, dryrun=False), None)


def test_the_plugin_draws_one_line_and_prints_errors_above_it(monkeypatch):
    term = Terminal()
    h = handler(monkeypatch, term)
    assert h.writes_to_stream and not h.writes_to_file
    h.setFormatter(logging.Formatter("%(message)s"))
    h.emit(run_info(a=2))
    h.emit(rec("job_info", jobid=1, rule_name="a"))
    h.emit(rec(msg="Select jobs to execute..."))
    h.emit(rec(level=logging.ERROR, msg="Error in rule a"))
    h.emit(rec("job_finished", job_id=1))
    h.emit(rec("progress", done=1, total=2))
    h.emit(rec("progress", done=2, total=2))
    h.close()
    out = term.getvalue()
    assert "Select jobs" not in out
    assert "\r\x1b[K" in out and "\nError in rule a\n" in out.replace("\r\x1b[K", "\n")
    assert out.rstrip("\n").split("\r\x1b[K")[-1] == "ecomotion: 2/2 jobs (100%), 0:00 elapsed, done"
    assert out.endswith("done\n")


def test_the_plugin_stands_aside_off_a_terminal(monkeypatch):
    pipe = io.StringIO()
    h = handler(monkeypatch, pipe)
    assert not h.writes_to_stream  # Snakemake keeps its own stream handler: the plain log
    h.emit(run_info(a=1))
    h.emit(rec("progress", done=1, total=1))
    h.close()
    assert pipe.getvalue() == ""


def test_snakemake_finds_the_plugin():
    from snakemake_interface_logger_plugins.registry import LoggerPluginRegistry

    from snakemake_logger_plugin_ecomotion import LogHandler

    assert LoggerPluginRegistry().get_plugin("ecomotion").log_handler is LogHandler
