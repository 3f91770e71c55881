"""Per-instance kernels of the transcription compiled to machine code once and kept on disk.

The derivative kernels of :mod:`.transcription` (e.g. the Hessian of lambda^T f_ID
over one interval, some 10^4 SX operations) are evaluated hundreds of times per
solver iteration; casadi's SX virtual machine runs them about 20 times slower
than the same expressions compiled by a C compiler. :func:`compiled` returns a
compiled equivalent of a kernel (casadi ``jit`` with the shell compiler, the
binary embedded in the serialised Function), content-addressed by the
kernel's own serialised expression, so a kernel is compiled once per machine
and cache folder and then loads in milliseconds, whatever the problem size
or station that uses it. The values are those of the interpreted kernel
(tested to rounding). Without a C compiler on the machine the interpreted
kernel is returned: the same results, only slower.

The kernels live in one folder per user (:func:`kernel_folder`:
``$ECOMOTION_KERNEL_CACHE``, else ``$XDG_CACHE_HOME/ecomotion/kernels`` or
``~/.cache/ecomotion/kernels``), so every project copy, test run and scenario
on a machine (and every node of a cluster that shares the home folder) compiles
a kernel once; where that folder cannot be written, the solver cache's own.
casadi writes a loaded kernel's binary to a temporary file before opening it;
those files go to the system's temporary folder (:data:`JIT_DIRECTORY`), not
to the working directory, which is the project folder of every workflow job.
"""

from __future__ import annotations

import fcntl
import hashlib
import os
import pathlib
import shutil
import tempfile

import casadi as ca

#: compiler flags of the kernels; -O2 runs ~2.5x faster than -O1 for a compile of a few seconds more
FLAGS = ("-O2",)
#: kernels smaller than this (SX instructions) are not worth a compile. 100 compiled the rate, clearance and end
#: kernels too (0.87 of stud_welding's solve time), but every edit of a robot's dynamics compiles its kernels
#: again, and the fresh-clone test suite, which edits its tiny robots, took 105 s longer (docs/steps.md)
MIN_INSTRUCTIONS = 2000
#: where casadi puts the temporary shared objects of a compiled or loaded kernel (its default: the
#: working directory, where a killed job left ``tmp_casadi_compiler_shell*.so`` files behind). A fixed
#: folder, not $TMPDIR: the folder is stored in the kernel and is part of its key, and a cluster may give
#: every job its own $TMPDIR (every job would compile its kernels again)
JIT_DIRECTORY = "/tmp/" if os.path.isdir("/tmp") else os.path.join(tempfile.gettempdir(), "")


def kernel_folder(fallback: str | pathlib.Path) -> pathlib.Path:
    """Where compiled kernels are kept (see the module docstring); ``fallback`` if that is not writable."""
    env = os.environ.get("ECOMOTION_KERNEL_CACHE")
    if env:
        folder = pathlib.Path(env)
    else:
        base = os.environ.get("XDG_CACHE_HOME") or os.path.join(os.path.expanduser("~"), ".cache")
        folder = pathlib.Path(base) / "ecomotion" / "kernels"
    try:
        folder.mkdir(parents=True, exist_ok=True)
        if os.access(folder, os.W_OK):
            return folder
    except OSError:
        pass
    return pathlib.Path(fallback)


def compiler() -> str | None:
    """The C compiler casadi's shell compiler would use, or None if the machine has none."""
    return shutil.which(os.environ.get("CC", "gcc")) or shutil.which("cc")


def compiled(F: ca.Function, cache_dir: str | pathlib.Path | None) -> ca.Function:
    """A compiled equivalent of the SX Function F, loaded from or saved to cache_dir (see module doc)."""
    if cache_dir is None or F.n_instructions() < MIN_INSTRUCTIONS:
        return F
    cc = compiler()
    if cc is None:
        return F
    key = hashlib.sha256("\n".join([F.serialize(), " ".join(FLAGS), cc, ca.__version__, JIT_DIRECTORY]).encode()
                         ).hexdigest()
    path = pathlib.Path(cache_dir) / f"kernel_{F.name()}_{key[:24]}.casadi"
    path.parent.mkdir(parents=True, exist_ok=True)
    with open(path.with_suffix(".lock"), "w") as lock:  # jobs started together compile a kernel once
        fcntl.flock(lock, fcntl.LOCK_EX)
        G = _load(path, F)
        return G if G is not None else _compile(F, path, cc)


def _load(path: pathlib.Path, F: ca.Function) -> ca.Function | None:
    if path.exists():
        try:
            G = ca.FileDeserializer(str(path)).unpack()
            if isinstance(G, ca.Function) and G.n_in() == F.n_in() and G.n_out() == F.n_out():
                return G
        except Exception:  # corrupt or truncated: compile again
            pass
    return None


def _compile(F: ca.Function, path: pathlib.Path, cc: str) -> ca.Function:
    args = F.sx_in()
    G = ca.Function(F.name(), args, F.call(args), F.name_in(), F.name_out(),
                    {"jit": True, "compiler": "shell", "jit_serialize": "embed", "jit_temp_suffix": True,
                     "jit_options": {"compiler": cc, "flags": list(FLAGS), "verbose": False,
                                     "directory": JIT_DIRECTORY}})
    fd, tmp = tempfile.mkstemp(prefix=path.name + ".", suffix=".tmp", dir=path.parent)
    os.close(fd)
    try:
        s = ca.FileSerializer(tmp)
        s.pack(G)
        del s  # flushes and closes the file
        os.chmod(tmp, 0o644)  # mkstemp makes it 0600; the folder may be shared
        os.replace(tmp, path)
    finally:
        if os.path.exists(tmp):
            os.unlink(tmp)
    return G
