"""The parts of our one-line errors: a station field's name from its key path, other libraries' text
folded to one line, and what C and C++ code writes to the process's stderr captured instead of
printed (urdfdom's multi-line "Error:" blocks)."""

from __future__ import annotations

import os
import sys
import tempfile
from contextlib import contextmanager


def field_name(path) -> str:
    """A key path as a station field: ('welds', 3, 'tcp', 'xyz') -> 'welds[3].tcp.xyz'."""
    out = ""
    for p in path:
        out += f"[{p}]" if isinstance(p, int) else (f".{p}" if out else str(p))
    return out or "(top level)"


def one_line(text, limit: int = 300) -> str:
    """A message from another library as one line (C++ and YAML errors span several)."""
    s = " ".join(str(text).split())
    return s if len(s) <= limit else s[:limit - 3] + "..."


@contextmanager
def captured_stderr(sink: list):
    """Capture what C and C++ code writes to file descriptor 2 (urdfdom, assimp) into ``sink``, so
    that a failure becomes one line of ours instead of several lines of theirs."""
    sys.stderr.flush()
    saved = os.dup(2)
    with tempfile.TemporaryFile() as buf:
        os.dup2(buf.fileno(), 2)
        try:
            yield
        finally:
            sys.stderr.flush()
            os.dup2(saved, 2)
            os.close(saved)
            buf.seek(0)
            sink.append(buf.read().decode("utf-8", "replace"))


def first_error(captured: list, fallback) -> str:
    """The first 'Error:' line of captured C++ output, else the exception's text."""
    for line in "".join(captured).splitlines():
        if line.strip().startswith("Error:"):
            return one_line(line.strip()[len("Error:"):])
    return one_line(fallback)
