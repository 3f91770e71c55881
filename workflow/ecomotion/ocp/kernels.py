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
"""

from __future__ import annotations

import hashlib
import os
import pathlib
import shutil
import tempfile

import casadi as ca

#: compiler flags of the kernels; -O2 runs ~2.5x faster than -O1 for a compile of a few seconds more
FLAGS = ("-O2",)
#: kernels smaller than this (SX instructions) are not worth a compile
MIN_INSTRUCTIONS = 2000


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
    key = hashlib.sha256("\n".join([F.serialize(), " ".join(FLAGS), cc, ca.__version__]).encode()).hexdigest()
    path = pathlib.Path(cache_dir) / f"kernel_{F.name()}_{key[:24]}.casadi"
    if path.exists():
        try:
            G = ca.FileDeserializer(str(path)).unpack()
            if isinstance(G, ca.Function) and G.n_in() == F.n_in() and G.n_out() == F.n_out():
                return G
        except Exception:  # corrupt or truncated: compile again below
            pass
    args = F.sx_in()
    G = ca.Function(F.name(), args, F.call(args), F.name_in(), F.name_out(),
                    {"jit": True, "compiler": "shell", "jit_serialize": "embed", "jit_temp_suffix": True,
                     "jit_options": {"compiler": cc, "flags": list(FLAGS), "verbose": False}})
    path.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(prefix=path.name + ".", suffix=".tmp", dir=path.parent)
    os.close(fd)
    try:
        s = ca.FileSerializer(tmp)
        s.pack(G)
        del s  # flushes and closes the file
        os.replace(tmp, path)
    finally:
        if os.path.exists(tmp):
            os.unlink(tmp)
    return G
