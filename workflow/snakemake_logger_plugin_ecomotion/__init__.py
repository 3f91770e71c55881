"""Snakemake logger plugin ``ecomotion``: one updating progress line on the terminal (``--logger ecomotion``).

Snakemake finds it by its module name (``snakemake_logger_plugin_<name>`` on the path, a package of this
project's distribution). On a terminal the line shows the jobs done of all, the time elapsed and an
estimate of the time left (:mod:`ecomotion.jobs.progress`), redrawn every second and on every job;
warnings and errors are printed above it in Snakemake's own format. Snakemake's full log goes to its
log file ``.snakemake/log/<date>.snakemake.log`` as without the plugin. Where the output is not a
terminal (CI, a pipe, a file) or in a dry run, the plugin stands aside and Snakemake logs as usual.
"""

from __future__ import annotations

import os
import shutil
import sys
import threading
from dataclasses import dataclass
from logging import LogRecord

from snakemake_interface_logger_plugins.base import LogHandlerBase
from snakemake_interface_logger_plugins.settings import LogHandlerSettingsBase

from ecomotion.jobs.progress import Progress, shows

CLEAR = "\r\033[K"


def interactive(stream) -> bool:
    """A terminal that can redraw a line (not a pipe, a file or a dumb terminal)."""
    return bool(getattr(stream, "isatty", None) and stream.isatty()) and os.environ.get("TERM") != "dumb"


@dataclass
class LogHandlerSettings(LogHandlerSettingsBase):
    """No settings: the line needs none."""


class LogHandler(LogHandlerBase):
    def __post_init__(self) -> None:
        self.stream = sys.stdout if getattr(self.common_settings, "stdout", False) else sys.stderr
        self.live = interactive(self.stream) and not getattr(self.common_settings, "dryrun", False)
        self.progress = Progress()
        self._lock = threading.RLock()
        self._drawn = False
        self._closed = False
        self._stop = threading.Event()
        self._ticker: threading.Thread | None = None

    @property
    def writes_to_stream(self) -> bool:
        return self.live  # else Snakemake keeps its own stream handler: the plain log

    @property
    def writes_to_file(self) -> bool:
        return False

    @property
    def has_filter(self) -> bool:
        return False

    @property
    def has_formatter(self) -> bool:
        return False

    @property
    def needs_rulegraph(self) -> bool:
        return False

    def _width(self) -> int:
        return max(shutil.get_terminal_size((100, 24)).columns - 1, 20)

    def _draw(self) -> None:
        self.stream.write(CLEAR + self.progress.line(self._width()))
        self._drawn = True
        if self.progress.finished:  # the last line stays; what follows (the end-of-run summary) starts below
            self.stream.write("\n")
            self._drawn = False
            self._stop.set()
        self.stream.flush()

    def _tick(self) -> None:
        while not self._stop.wait(1.0):
            with self._lock:
                if not self._closed and not self.progress.finished:
                    self._draw()

    def emit(self, record: LogRecord) -> None:
        if not self.live or self._closed:
            return
        try:
            with self._lock:
                self.progress.update(record)
                if shows(record):
                    text = self.format(record)
                    if text and text != "None":
                        self.stream.write((CLEAR if self._drawn else "") + text.rstrip("\n") + "\n")
                        self._drawn = False
                if not self._stop.is_set():
                    self._draw()
            if self._ticker is None and not self._stop.is_set():
                self._ticker = threading.Thread(target=self._tick, name="ecomotion-progress", daemon=True)
                self._ticker.start()
        except Exception:
            self.handleError(record)

    def close(self) -> None:
        self._stop.set()
        with self._lock:
            if self.live and self._drawn and not self._closed:
                self.stream.write("\n")
                self.stream.flush()
            self._closed = True
        super().close()
