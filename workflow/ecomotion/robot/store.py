"""A content-addressed store on disk for what is slow to derive and fixed by its inputs.

Convex covers of robot meshes and self-collision matrices: ``<cache dir>/<kind>/<key>.<ext>``, written
under a temporary name and renamed, so that parallel jobs computing the same entry never read a
half-written one.

The folder is ``$ECOMOTION_CACHE_DIR`` if set, else ``results/.cache`` below the working directory
(the workflow's own cache, beside the step (iii) solvers). Keys hash every input and the source of
the code that derives the entry (:func:`source_digest`), so a code change never reads a stale entry.
"""

from __future__ import annotations

import hashlib
import json
import os
import tempfile
from pathlib import Path

import numpy as np

PACKAGE_DIR = Path(__file__).resolve().parents[1]  # the ecomotion package


def cache_dir() -> Path:
    return Path(os.environ.get("ECOMOTION_CACHE_DIR", "results/.cache"))


def source_digest(*modules: str) -> str:
    """sha256 (16 hex digits) of the source of the named ecomotion modules (paths in the package)."""
    h = hashlib.sha256()
    for name in modules:
        h.update(name.encode())
        h.update((PACKAGE_DIR / name).read_bytes())
    return h.hexdigest()[:16]


def file_digest(path: str | Path) -> str:
    """sha256 (hex) of a file's bytes, read 1 MiB at a time: the part of a key that names the file an entry is
    derived from (a mesh), whatever its name or folder."""
    h = hashlib.sha256()
    with open(path, "rb") as f:
        for chunk in iter(lambda: f.read(1 << 20), b""):
            h.update(chunk)
    return h.hexdigest()


def key_of(*parts) -> str:
    """sha256 (24 hex digits) of JSON-serialisable parts (numpy arrays by their bytes and shape)."""
    h = hashlib.sha256()
    for p in parts:
        if isinstance(p, np.ndarray):
            a = np.ascontiguousarray(p)
            h.update(f"{a.dtype}{a.shape}".encode())
            h.update(a.tobytes())
        else:
            h.update(json.dumps(p, sort_keys=True, default=str, separators=(",", ":")).encode())
    return h.hexdigest()[:24]


def path_of(kind: str, key: str, ext: str) -> Path:
    return cache_dir() / kind / f"{key}.{ext}"


def _atomic_write(path: Path, write) -> None:
    try:
        path.parent.mkdir(parents=True, exist_ok=True)
        fd, tmp = tempfile.mkstemp(dir=path.parent, prefix=f".{path.name}.")
        with os.fdopen(fd, "wb") as f:
            write(f)
        os.replace(tmp, path)
    except OSError:  # a read-only or full disk only costs the time to derive it again
        pass


def load_json(kind: str, key: str) -> dict | None:
    p = path_of(kind, key, "json")
    try:
        return json.loads(p.read_text())
    except (OSError, ValueError):
        return None


def save_json(kind: str, key: str, value: dict) -> Path:
    p = path_of(kind, key, "json")
    _atomic_write(p, lambda f: f.write(json.dumps(value, indent=1, sort_keys=True).encode()))
    return p


def load_arrays(kind: str, key: str) -> list[np.ndarray] | None:
    p = path_of(kind, key, "npz")
    try:
        with np.load(p) as z:
            return [z[f"a{i}"] for i in range(len(z.files))]
    except (OSError, ValueError, KeyError):
        return None


def save_arrays(kind: str, key: str, arrays: list[np.ndarray]) -> Path:
    p = path_of(kind, key, "npz")
    _atomic_write(p, lambda f: np.savez(f, **{f"a{i}": a for i, a in enumerate(arrays)}))
    return p
