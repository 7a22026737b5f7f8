"""A casadi Function as native code: generated C, compiled once, cached on disk.

casadi's SX virtual machine runs an instruction in ~6 ns; the same expression compiled by a
C compiler runs ~5× faster (a UR5 servo cycle: 77 → 14 µs). :func:`native_function` writes
the Function's C code, compiles it with the system's C compiler (``$CC``, else ``cc``) into
``<cache>/<name>-<sha256 of the code>.so`` and loads it with ``casadi.external``. The cache is
``$FEASPLAN_CACHE`` or ``~/.cache/feasplan``; a library is written whole (a temporary name,
then a rename), so concurrent processes never load half of one. Without a compiler, or if
compiling fails, it returns ``None`` and the caller keeps the virtual machine.
"""

from __future__ import annotations

import hashlib
import logging
import os
import shutil
import subprocess
import tempfile

import casadi as ca

__all__ = ["native_function", "cache_folder", "compiler", "COMPILE_FLAGS", "COMPILE_TIMEOUT"]

COMPILE_FLAGS = ("-O2", "-shared", "-fPIC")
"""The C compiler's flags."""

COMPILE_TIMEOUT = 120.0
"""A compile that takes longer than this [s] is abandoned (the virtual machine is kept)."""

_log = logging.getLogger(__name__)


def cache_folder() -> str:
    """Where compiled Functions are kept: ``$FEASPLAN_CACHE``, else ``~/.cache/feasplan``."""
    return os.environ.get("FEASPLAN_CACHE") or os.path.join(os.path.expanduser("~"), ".cache", "feasplan")


def compiler() -> str | None:
    """The C compiler to use (``$CC``, else ``cc`` or ``gcc`` on the PATH), or ``None``."""
    for name in (os.environ.get("CC"), "cc", "gcc"):
        if name and shutil.which(name):
            return name
    return None


def native_function(function: ca.Function) -> ca.Function | None:
    """``function`` compiled to a shared library (cached), or ``None`` without a compiler."""
    cc = compiler()
    if cc is None:
        return None
    name = function.name()
    with tempfile.TemporaryDirectory() as work:
        source = os.path.join(work, f"{name}.c")
        cwd = os.getcwd()
        try:
            os.chdir(work)  # casadi writes the file where it runs
            function.generate(f"{name}.c", {"with_header": False})
        finally:
            os.chdir(cwd)
        with open(source, "rb") as fh:
            code = fh.read()
        digest = hashlib.sha256(code + " ".join(COMPILE_FLAGS).encode()).hexdigest()[:20]
        folder = cache_folder()
        library = os.path.join(folder, f"{name}-{digest}.so")
        if not os.path.exists(library):
            partial = os.path.join(folder, f".{name}-{digest}-{os.getpid()}.part")
            try:
                os.makedirs(folder, exist_ok=True)
                subprocess.run([cc, *COMPILE_FLAGS, source, "-o", partial], check=True, capture_output=True,
                               timeout=COMPILE_TIMEOUT)
                os.replace(partial, library)
            except (OSError, subprocess.SubprocessError) as exc:
                _log.warning("compiling %s failed (%s); casadi's virtual machine runs it", name, exc)
                return None
            finally:
                if os.path.exists(partial):
                    os.unlink(partial)
    try:
        return ca.external(name, library)
    except RuntimeError as exc:
        _log.warning("loading %s failed (%s); casadi's virtual machine runs it", library, exc)
        return None
