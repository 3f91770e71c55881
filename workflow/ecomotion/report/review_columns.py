"""The review page's column helpers: a row's value, its tooltip from the declared tables, its marks.

Shared by the page's station and line tables (review.py, review_lines.py); the meanings are results/columns.py's."""

from __future__ import annotations

import numpy as np

from .cycle_time import PARTS
from .html import Col, finite


def value(key):
    return lambda r: r.get(key)


def in_mm(key):
    return lambda r: 1e3 * r[key] if finite(r.get(key)) else np.nan


def bad_if_negative(key):
    return lambda r: "bad" if finite(r.get(key)) and r[key] < 0 else ""


def signed(fmt):
    return lambda v: format(float(v), "+" + fmt) if finite(v) else ""


def meaning(table, name):
    return table.meanings.get(name, "")


def declared(table, header: str, key: str, fmt=None, cls=None, **kw) -> Col:
    """A column showing the row's ``key`` of a declared table, its meaning (columns.py) as the tooltip."""
    return Col(header, value(key), fmt, meaning(table, key), cls, **kw)


def cycle_parts(r) -> dict:
    return {k: float(r[c]) for k, c in PARTS.items()}
