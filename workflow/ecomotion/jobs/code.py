"""The digest of the library code a job runs: its script's imports of the package, followed transitively.

Snakemake reruns a job when its rule or its script changes, not when a module of the package the script
imports does. Each rule therefore has a param ``library``: :func:`library_digest` of its script, a digest
of every module of the package the script imports, directly or through other modules (every ``import``
statement anywhere in a module counts, the ones inside functions too, so the closure is never smaller
than what runs). A module enters by its syntax tree without docstrings (:func:`_code`), so that editing a
comment or a docstring reruns nothing and any other edit reruns exactly the jobs whose scripts reach the
module. The package is the one this process imports, which is the one the jobs import (the same
environment).
"""

from __future__ import annotations

import ast
import hashlib
import json
import os
from functools import lru_cache
from pathlib import Path

PACKAGE = Path(__file__).resolve().parents[1]  # the ecomotion package
RUNNER = "jobs.run"  # the module that runs a shell rule's script (.run), in the package
_FORMAT = b"code-2\0"  # the cached records' format (their imports: every candidate name, not resolved)


def _module_name(f: Path, package: Path) -> str:
    rel = f.relative_to(package.parent).with_suffix("")
    parts = list(rel.parts)
    if parts[-1] == "__init__":
        parts.pop()
    return ".".join(parts)


def _imports(tree: ast.AST, name: str, is_package: bool, package: Path) -> set[str]:
    """The dotted names in the package that ``tree`` (module ``name``) imports, with every package on the
    way and every imported name (it may be a submodule): which of them are modules is decided when the
    closure is taken (:func:`closure`), against the files as they are then."""
    out = set()
    here = name if is_package else name.rpartition(".")[0]
    for node in ast.walk(tree):
        if isinstance(node, ast.Import):
            targets = [a.name for a in node.names]
        elif isinstance(node, ast.ImportFrom):
            if node.level:
                base = here.split(".")[:len(here.split(".")) - (node.level - 1)]
                mod = ".".join(base + ([node.module] if node.module else []))
            else:
                mod = node.module or ""
            targets = [mod] + [f"{mod}.{a.name}" for a in node.names]  # a name may be a submodule
        else:
            continue
        for t in targets:
            parts = t.split(".")
            if parts[0] == package.name:
                out |= {".".join(parts[:k]) for k in range(1, len(parts) + 1)}
    return out


def _code(tree: ast.Module) -> str:
    """The module's syntax tree without its docstrings, as text."""
    for node in ast.walk(tree):
        if isinstance(node, (ast.Module, ast.ClassDef, ast.FunctionDef, ast.AsyncFunctionDef)):
            body = node.body
            if body and isinstance(body[0], ast.Expr) and isinstance(getattr(body[0], "value", None), ast.Constant) \
                    and isinstance(body[0].value.value, str):
                node.body = body[1:] or [ast.Pass()]
    return ast.dump(tree, annotate_fields=False, include_attributes=False)


def _job_part(tree: ast.Module) -> ast.Module:
    """A script without the standalone branch of its ``if "snakemake" in globals(): ... else: ...`` (the
    job runs the first branch; the second runs the script by hand, jobs/standalone.py)."""
    def guard(node):
        t = getattr(node, "test", None)
        return (isinstance(node, ast.If) and isinstance(t, ast.Compare) and isinstance(t.left, ast.Constant)
                and t.left.value == "snakemake")
    body = [ast.If(test=n.test, body=n.body, orelse=[]) if guard(n) else n for n in tree.body]
    return ast.Module(body=body, type_ignores=[])


@lru_cache(maxsize=None)
def _parsed(f: Path, package: Path, cache: Path | None = None) -> tuple[str, frozenset]:
    """A module file's code digest (of :func:`_code`) and the package modules it imports (a script's: those
    of its job, :func:`_job_part`). With ``cache``, both are kept in a small file named by the digest of the
    file's bytes and name there, so a Snakemake process parses only the modules that changed."""
    inside = f.is_relative_to(package)
    name = _module_name(f, package) if inside else "__script__"
    raw = f.read_bytes()
    key = hashlib.sha256(_FORMAT + name.encode() + b"\0" + raw).hexdigest()[:24]
    record = cache / f"{key}.json" if cache is not None else None
    if record is not None and record.is_file():
        try:
            d = json.loads(record.read_text())
            return d["code"], frozenset(d["imports"])
        except (OSError, ValueError, KeyError):
            pass
    tree = ast.parse(raw, filename=str(f))
    deps = frozenset(_imports(tree if inside else _job_part(tree), name, f.name == "__init__.py", package))
    digest = hashlib.sha256(_code(tree).encode()).hexdigest()
    if record is not None:
        try:
            record.parent.mkdir(parents=True, exist_ok=True)
            tmp = record.with_suffix(f".{os.getpid()}.tmp")
            tmp.write_text(json.dumps({"code": digest, "imports": sorted(deps)}))
            os.replace(tmp, record)
        except OSError:
            pass
    return digest, deps


def _modules(package: Path) -> dict[str, Path]:
    """Every module of the package by its dotted name (``x.py`` before ``x/__init__.py``, as Python finds
    it): one walk of the folder instead of two file tests per imported name."""
    out: dict[str, Path] = {}
    for f in sorted(package.rglob("*.py")):
        name = _module_name(f, package)
        if f.name == "__init__.py":
            out.setdefault(name, f)
        else:
            out[name] = f
    return out


def closure(script: str | Path, package: Path = PACKAGE, cache: Path | None = None,
            modules: dict[str, Path] | None = None, also: tuple[str, ...] = ()) -> list[str]:
    """The package's modules a script runs (sorted names): its imports, followed transitively.
    ``modules``: :func:`_modules` of the package, if already taken; ``also``: modules that run with it
    (dotted names: their packages and imports are followed too)."""
    modules = _modules(package) if modules is None else modules
    _, todo = _parsed(Path(script).resolve(), package, cache)
    seen: set[str] = set()
    todo = set(todo) | {".".join(m.split(".")[:k]) for m in also for k in range(1, m.count(".") + 2)}
    while todo:
        m = todo.pop()
        f = modules.get(m)
        if f is None or m in seen:  # an imported name that is no module (a function, a class)
            continue
        seen.add(m)
        todo |= set(_parsed(f, package, cache)[1]) - seen
    return sorted(seen)


def library_digest(script: str | Path, package: Path = PACKAGE, cache: Path | None = None,
                   modules: dict[str, Path] | None = None, run: bool = False) -> str:
    """A digest (16 hex digits) of the code of every package module ``script`` runs (:func:`closure`);
    ``cache``: a folder for the modules' parsed records (:func:`_parsed`). ``run``: the script is run by
    :mod:`.run` (a shell rule, which Snakemake does not rerun when the script changes): the digest also
    covers the script's own code and the runner's modules."""
    modules = _modules(package) if modules is None else modules
    h = hashlib.sha256()
    also = (f"{package.name}.{RUNNER}",) if run else ()
    for m in closure(script, package, cache, modules, also):
        h.update(m.encode() + b"\0" + _parsed(modules[m], package, cache)[0].encode() + b"\0")
    if run:
        h.update(b"__script__\0" + _parsed(Path(script).resolve(), package, cache)[0].encode())
    return h.hexdigest()[:16]


def code_store() -> Path:
    """Where the modules' parsed records are kept: the derived-data store's ``code/`` (results/.cache/code
    unless ``ECOMOTION_CACHE_DIR`` names another folder, :func:`ecomotion.robot.store.cache_dir`), which
    projects sharing that folder share, since the records are keyed by each file's bytes."""
    from ..robot.store import cache_dir

    return cache_dir() / "code"


def track_library_code(rules, cache: Path | None = None) -> None:
    """Give every Snakemake rule with a script (``script:``, or a shell command of :mod:`.run`) the param
    ``library``: :func:`library_digest` of its script, so that an edit of a module reruns exactly the jobs
    that run it (called once the rules are defined)."""
    from .run import script_of

    modules = _modules(PACKAGE)
    for r in rules:
        if "library" in r.params._names:
            continue
        if r.script:
            script = r.basedir.join(r.script).get_path_or_uri(secret_free=True)
            r.set_params(library=library_digest(script, cache=cache, modules=modules))
        elif (script := script_of(r.shellcmd)) is not None:
            r.set_params(library=library_digest(script, cache=cache, modules=modules, run=True))
