"""A job's script run by its rule's shell command, without Snakemake's script preamble.

A ``script:`` rule makes every job start with Snakemake's preamble: unpickling the job's ``snakemake``
object imports Snakemake itself (its shell, utils, logging and IO modules, tornado, tenacity), about
0.1 s of CPU before the script's first line (docs/performance.md, "What a job pays before its work").
A rule whose shell command is :func:`command` runs the same script with the same ``snakemake`` object
(``input``, ``output``, ``params``, ``log``, ``threads``, the parts our scripts use) made here from
what the command passes: its log, its threads, and two JSON texts, the job's named inputs and outputs and
its params (the rule's params ``files`` and ``job``, :func:`run_params`). Nothing here imports Snakemake.

Snakemake reruns a shell rule when its command's text changes, not when the script it runs does: the
rule's ``library`` param (:mod:`.code`) therefore holds the digest of the script's own code too.
"""

from __future__ import annotations

import json
import re
import sys
from pathlib import Path
from types import SimpleNamespace

SCRIPTS = Path(__file__).resolve().parents[2] / "scripts"  # workflow/scripts, beside the package
# The command's text is what Snakemake compares for its code trigger: no path of this machine in it. Its
# python is the Snakemake process's (workflow/rules/common.smk puts its folder first on the PATH).
_COMMAND = "python -m ecomotion.jobs.run {script} {{threads}} {{log:q}} {{params.files:q}} {{params.job:q}}"
_NAME = "[a-z_][a-z0-9_]*"  # a script's name
_PATTERN = re.compile(re.escape(_COMMAND.format(script="SCRIPT")).replace("SCRIPT", f"(?P<script>{_NAME})") + r"\Z")
_MAX_TEXT = 100_000  # Linux takes up to 128 KiB in one argument (MAX_ARG_STRLEN)


def command(script: str) -> str:
    """The shell command of a rule that runs ``workflow/scripts/<script>.py`` this way."""
    if not re.fullmatch(_NAME, script) or not (SCRIPTS / f"{script}.py").is_file():
        raise ValueError(f"no script {script}.py in {SCRIPTS}")
    return _COMMAND.format(script=script)


def python_first_on_path() -> None:
    """Put this process's Python first on the PATH its jobs inherit, as an activated environment has it: the
    ``python`` of :func:`command` is then the Snakemake process's (called when the workflow is read, so also by a
    SLURM job's Snakemake before its job runs). In a job with a conda environment Snakemake puts that
    environment's folder before it, and the job runs the environment's Python, as Snakemake picks it for a
    script."""
    import os

    folder = os.path.dirname(sys.executable)
    path = os.environ.get("PATH", "")
    if path.split(os.pathsep)[0] != folder:
        os.environ["PATH"] = folder + (os.pathsep + path if path else "")


def script_of(shellcmd: str | None) -> Path | None:
    """The script a rule's shell command runs, if it is a :func:`command`."""
    m = _PATTERN.match(shellcmd or "")
    return SCRIPTS / f"{m['script']}.py" if m else None


def _files(files) -> dict:
    """A Snakemake file list: its files in order, and where each named entry is (its index, or its slice
    where the entry is a list)."""
    return {"files": [str(f) for f in files], "names": {k: list(v) for k, v in files._names.items()}}


def run_params(**params) -> dict:
    """The rule's params ``job`` and ``files`` (``params: **run_params(...)``), the JSON texts :func:`main` reads.
    ``job``: the script's ``params``, each a value or a function of the wildcards (a param of the wildcards
    only, which Snakemake compares with the one recorded for its outputs: a change reruns the job); ``files``:
    the job's named inputs and outputs (a param derived from them, which Snakemake leaves to its input trigger)."""
    def job(wildcards):
        values = {k: (f(wildcards) if callable(f) else f) for k, f in params.items()}
        text = _text(values)
        back = json.loads(text)
        for k, v in values.items():  # a tuple, a number key: the script would get something else
            if back[k] != v:
                raise TypeError(f"param {k} of this job does not survive JSON unchanged: {v!r:.200}")
        return text

    def files(wildcards, input, output):
        return _text({"input": _files(input), "output": _files(output)})

    return {"job": job, "files": files}


def _text(value) -> str:
    text = json.dumps(value, separators=(",", ":"), allow_nan=False)
    if len(text) > _MAX_TEXT:
        raise ValueError(f"this job's files or params take {len(text):,} characters, more than one argument of "
                         f"a command line may ({_MAX_TEXT:,}): its rule should run its script by script:")
    return text


class Files(list):
    """The job's input or output files in order, each named entry also an attribute (a file, or a list of
    files where the entry is a list), as Snakemake's."""

    def __init__(self, d: dict):
        super().__init__(d["files"])
        for name, (start, end) in d["names"].items():
            setattr(self, name, self[start] if end is None else self[start:end])


def job_object(files: str, params: str, log: str, threads: int) -> SimpleNamespace:
    """The ``snakemake`` object a script reads, from :func:`run_params`' texts."""
    d = json.loads(files)
    return SimpleNamespace(input=Files(d["input"]), output=Files(d["output"]),
                           params=SimpleNamespace(**json.loads(params)), log=[log] if log else [], threads=threads)


def main(argv: list[str]) -> None:
    """``SCRIPT THREADS LOG FILES_JSON PARAMS_JSON``: SCRIPT a script's name in workflow/scripts, or the path
    of a ``.py`` file (a script edited by hand; the benchmark's probes)."""
    if len(argv) != 5:
        sys.exit("usage: python -m ecomotion.jobs.run SCRIPT THREADS LOG FILES_JSON PARAMS_JSON")
    script, threads, log, files, params = argv
    path = Path(script) if script.endswith(".py") else SCRIPTS / f"{script}.py"
    if not path.is_file():
        sys.exit(f"ecomotion.jobs.run: no script {path}")
    import runpy

    job = job_object(files, params, log, int(threads))
    runpy.run_path(str(path), init_globals={"snakemake": job}, run_name="__main__")


if __name__ == "__main__":
    main(sys.argv[1:])
