"""The parts of our one-line errors: field names, other libraries' text, captured stderr.

A station field's name from its key path, other libraries' text folded to one line, and what C and
C++ code writes to the process's stderr captured instead of printed (urdfdom's multi-line "Error:"
blocks)."""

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


def did_you_mean(name: str, known, what: str, limit: int | None = None) -> str:
    """The hint of an unknown name: the nearest known one, or the known ones (at most ``limit``) after ``what``."""
    import difflib  # only for a bad name: a job that reads good input does not load it

    known = list(known)
    close = difflib.get_close_matches(name, known, n=1)
    if close:
        return f"did you mean '{close[0]}'?"
    shown = known if limit is None else known[:limit]
    return f"{what}: {', '.join(shown)}{' ...' if len(shown) < len(known) else ''}"


def schema_problem(e) -> tuple[str, str, str | None]:
    """(field, reason, hint) of the first jsonschema error of a file: an unknown key with the nearest allowed
    one, a missing required key, or the validator's message (with the expected type)."""
    if e.validator == "additionalProperties":
        allowed = list(e.schema.get("properties", {}).keys())
        extra = [k for k in e.instance if k not in allowed]
        if extra:
            return (field_name(list(e.absolute_path) + [extra[0]]), f"unknown key '{extra[0]}'",
                    did_you_mean(extra[0], allowed, "allowed keys"))
    if e.validator == "required":
        missing = e.message.split("'")[1] if "'" in e.message else e.message
        return field_name(list(e.absolute_path) + [missing]), "required key is missing", None
    return (field_name(e.absolute_path), one_line(e.message)[:200],
            f"expected {e.validator_value}" if e.validator == "type" else None)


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
