"""A run's progress as one line: jobs done of all, the time elapsed, and an estimate of the time left.

:class:`Progress` follows Snakemake's log records by their ``event`` attribute (``run_info``: the
jobs per rule; ``job_info``: a job starts; ``job_finished``; ``job_error``; ``progress``: done and
total), and :meth:`Progress.line` says where the run is::

    ecomotion: 12/30 jobs (40%), 0:45 elapsed, about 1:05 left; running 2: solve_ocp x2

The estimate is the work left times the wall time per unit of work so far. A job's work is the mean
duration of the finished jobs of its rule (of all finished jobs, for a rule none of whose jobs has
finished yet); the wall time per unit of work is the time since the first job started over the work
done and under way, so that jobs run side by side count as they ran. Plain Python on the records (no
Snakemake here): the logger plugin ``snakemake_logger_plugin_ecomotion`` draws the line on the terminal.
"""

from __future__ import annotations

import logging
import time
from collections import Counter, defaultdict

# INFO messages without an event that the line lets through (the rest of Snakemake's chatter is in its log file)
SHOWN_INFO = ("Nothing to be done", "Complete log", "Will exit after finishing", "Shutting down")
ERROR_EVENTS = {"job_error", "group_error", "error"}


def clock_text(s: float) -> str:
    """Seconds as h:mm:ss (or m:ss below an hour)."""
    s = int(round(max(s, 0.0)))
    h, rest = divmod(s, 3600)
    m, sec = divmod(rest, 60)
    return f"{h}:{m:02d}:{sec:02d}" if h else f"{m}:{sec:02d}"


def event_of(record: logging.LogRecord) -> str:
    e = getattr(record, "event", None)
    return str(e.value if hasattr(e, "value") else e) if e is not None else ""


def shows(record: logging.LogRecord) -> bool:
    """Whether a record is printed above the progress line: warnings, errors, and a few messages."""
    if record.levelno >= logging.WARNING or event_of(record) in ERROR_EVENTS:
        return True
    return not event_of(record) and isinstance(record.msg, str) and record.msg.startswith(SHOWN_INFO)


class Progress:
    """The state of a run, from its log records (:meth:`update`), and its progress line (:meth:`line`)."""

    def __init__(self, clock=time.monotonic):
        self.clock = clock
        self.started = clock()
        self.first_job: float | None = None
        self.total = 0
        self.done = 0
        self.failed = 0
        self.per_rule: Counter = Counter()  # jobs of each rule in the run
        self.done_per_rule: Counter = Counter()
        self.durations: dict[str, list[float]] = defaultdict(list)
        self.running: dict[int, tuple[str, float]] = {}  # job id -> (rule, start)

    @property
    def finished(self) -> bool:
        return self.total > 0 and self.done >= self.total

    def update(self, record: logging.LogRecord) -> None:
        now, event = self.clock(), event_of(record)
        if event == "run_info":
            stats = dict(getattr(record, "stats", {}) or {})
            self.total = max(self.total, int(stats.pop("total", sum(stats.values()))))
            self.per_rule = Counter({str(k): int(v) for k, v in stats.items()})
        elif event == "job_info":
            self.running[int(record.jobid)] = (str(record.rule_name), now)
            self.first_job = now if self.first_job is None else self.first_job
        elif event == "job_finished":
            rule, start = self.running.pop(int(record.job_id), (None, now))
            if rule is not None:
                self.durations[rule].append(now - start)
                self.done_per_rule[rule] += 1
        elif event == "job_error":
            if self.running.pop(int(getattr(record, "jobid", -1)), None) is not None:
                self.failed += 1
        elif event == "progress":
            self.done, self.total = int(record.done), int(record.total)

    def _mean(self, rule: str, overall: float) -> float:
        d = self.durations.get(rule)
        return sum(d) / len(d) if d else overall

    def remaining_s(self) -> float | None:
        """The estimated wall time left [s]; None before the first job has finished."""
        n = sum(len(d) for d in self.durations.values())
        if not n or self.first_job is None:
            return None
        if self.finished:
            return 0.0
        now = self.clock()
        overall = sum(sum(d) for d in self.durations.values()) / n
        work_done = sum(sum(d) for d in self.durations.values())
        ages = {j: now - t for j, (_, t) in self.running.items()}
        in_progress = sum(ages.values())
        running_per_rule = Counter(rule for rule, _ in self.running.values())
        waiting = {r: max(c - self.done_per_rule[r] - running_per_rule[r], 0) for r, c in self.per_rule.items()}
        left = sum(c * self._mean(r, overall) for r, c in waiting.items())
        left += sum(max(self._mean(rule, overall) - ages[j], 0.0) for j, (rule, _) in self.running.items())
        unknown = self.total - self.done - len(self.running) - sum(waiting.values())  # jobs a checkpoint added
        left += max(unknown, 0) * overall
        wall_per_work = (now - self.first_job) / max(work_done + in_progress, 1e-9)
        return left * wall_per_work

    def line(self, width: int = 100) -> str:
        """The progress line, at most ``width`` characters."""
        elapsed = clock_text(self.clock() - self.started)
        if not self.total:
            return f"ecomotion: building the DAG of jobs, {elapsed} elapsed"[:width]
        pct = 100 * self.done // self.total
        text = f"ecomotion: {self.done}/{self.total} jobs ({pct}%), {elapsed} elapsed"
        left = self.remaining_s()
        if self.finished:
            text += ", done"
        elif left is None:
            text += ", estimating the time left"
        else:
            text += f", about {clock_text(left)} left"
        if self.failed:
            text += f", {self.failed} failed"
        if self.running and not self.finished:
            rules = Counter(rule for rule, _ in self.running.values())
            text += f"; running {len(self.running)}: " + ", ".join(
                r + (f" x{c}" if c > 1 else "") for r, c in rules.most_common())
        return text if len(text) <= width else text[: max(width - 3, 0)] + "..."
