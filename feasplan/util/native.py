"""A casadi Function as native code: generated C, compiled once, cached on disk.

casadi's SX virtual machine runs an instruction in ~6 ns; the same expression compiled by a
C compiler runs ~5× faster (a UR5 servo cycle: 77 → 14 µs; 40 DOP853 steps of the UR5's
verification: 3.7 → 0.6 ms). The results are the same: the generated C performs the virtual
machine's operations in its order, and it is compiled with ``-ffp-contract=off`` (no fused
multiply-adds).

:func:`native_function` keys a library by the SHA-256 of the Function's serialization (the
expression itself: a changed robot or law is a new library), writes the C code, compiles it
with the system's C compiler (``$CC``, else ``cc`` or ``gcc``) into
``<cache>/<name>-<digest>.so`` and loads it with ``casadi.external``. The cache is
``$FEASPLAN_CACHE`` or ``~/.cache/feasplan``; a library is written whole (a temporary name,
then a rename), so concurrent processes never load half of one.

- ``wait=True`` (the online servo, started once and run for long) compiles now (~2 s for a
  6-joint cycle) and returns the library.
- ``wait=False`` (a plan's verification, where the compile would cost more than it saves on
  one plan) returns the library if it is there; else it starts the compile as a detached
  process (one per library: a lock file) and returns ``None`` — the caller keeps the
  virtual machine, and later plans, in this process (:class:`NativeWhenReady`) or the next,
  find the library.

``FEASPLAN_NATIVE=0`` turns native code off; without a compiler, or if compiling fails,
``None`` comes back and the virtual machine runs.
"""

from __future__ import annotations

import hashlib
import logging
import os
import shlex
import shutil
import subprocess
import tempfile
import time

import casadi as ca

__all__ = ["native_function", "cache_folder", "compiler", "enabled", "NativeWhenReady", "COMPILE_FLAGS",
           "COMPILE_TIMEOUT"]

COMPILE_FLAGS = ("-O2", "-ffp-contract=off", "-shared", "-fPIC")
"""The C compiler's flags."""

COMPILE_TIMEOUT = 120.0
"""A compile that takes longer than this [s] is abandoned (the virtual machine is kept); a
lock file older than this is stale."""

RECHECK_SECONDS = 1.0
"""How often :class:`NativeWhenReady` looks whether a background compile has finished [s]."""

_log = logging.getLogger(__name__)


def cache_folder() -> str:
    """Where compiled Functions are kept: ``$FEASPLAN_CACHE``, else ``~/.cache/feasplan``."""
    return os.environ.get("FEASPLAN_CACHE") or os.path.join(os.path.expanduser("~"), ".cache", "feasplan")


def enabled() -> bool:
    """Native code is allowed (``FEASPLAN_NATIVE`` is not ``0``)."""
    return os.environ.get("FEASPLAN_NATIVE", "1").strip() not in ("0", "false", "no", "off")


def compiler() -> str | None:
    """The C compiler to use (``$CC``, else ``cc`` or ``gcc`` on the PATH), or ``None``."""
    for name in (os.environ.get("CC"), "cc", "gcc"):
        if name and shutil.which(name):
            return name
    return None


def library_path(function: ca.Function) -> str:
    """Where ``function``'s library is (or would be) cached."""
    digest = hashlib.sha256(function.serialize().encode() + " ".join(COMPILE_FLAGS).encode()
                            + ca.__version__.encode()).hexdigest()[:24]
    return os.path.join(cache_folder(), f"{function.name()}-{digest}.so")


def _load(name: str, library: str) -> ca.Function | None:
    try:
        return ca.external(name, library)
    except RuntimeError as exc:
        _log.warning("loading %s failed (%s); casadi's virtual machine runs it", library, exc)
        return None


def _source(function: ca.Function, folder: str) -> str:
    """Write ``function``'s C code into ``folder``; its path."""
    generator = ca.CodeGenerator(f"{function.name()}.c", {"with_header": False})
    generator.add(function)
    generator.generate(folder + os.sep)
    return os.path.join(folder, f"{function.name()}.c")


def native_function(function: ca.Function, *, wait: bool = True, library: str | None = None) -> ca.Function | None:
    """``function`` as a cached shared library, or ``None`` (see the module docstring);
    ``library``: its :func:`library_path`, if the caller has it already."""
    if not enabled():
        return None
    cc = compiler()
    if cc is None:
        return None
    name = function.name()
    library = library or library_path(function)
    if os.path.exists(library):
        return _load(name, library)
    folder = os.path.dirname(library)
    try:
        os.makedirs(folder, exist_ok=True)
    except OSError as exc:
        _log.warning("no cache folder %s (%s); casadi's virtual machine runs %s", folder, exc, name)
        return None
    if wait:
        with tempfile.TemporaryDirectory() as work:
            partial = f"{library}.{os.getpid()}.part"
            try:
                subprocess.run([cc, *COMPILE_FLAGS, _source(function, work), "-o", partial], check=True,
                               capture_output=True, timeout=COMPILE_TIMEOUT)
                os.replace(partial, library)
            except (OSError, subprocess.SubprocessError) as exc:
                _log.warning("compiling %s failed (%s); casadi's virtual machine runs it", name, exc)
                return None
            finally:
                if os.path.exists(partial):
                    os.unlink(partial)
        return _load(name, library)
    _compile_in_background(function, cc, library)
    return None


def _compile_in_background(function: ca.Function, cc: str, library: str) -> None:
    """Start one detached compile of ``function`` into ``library`` (a lock file keeps it to one
    process; it outlives this one, so a short run still leaves the library for the next)."""
    lock = f"{library}.lock"
    try:
        if time.time() - os.path.getmtime(lock) < COMPILE_TIMEOUT:
            return  # being compiled
        os.unlink(lock)  # stale
    except OSError:
        pass
    try:
        fd = os.open(lock, os.O_CREAT | os.O_EXCL | os.O_WRONLY, 0o644)
        os.close(fd)
    except OSError:
        return
    try:
        work = tempfile.mkdtemp(prefix=".build-", dir=os.path.dirname(library))
        source = _source(function, work)
        partial = os.path.join(work, "library.part")
        command = (f"timeout {int(COMPILE_TIMEOUT)} {shlex.quote(cc)} {' '.join(COMPILE_FLAGS)} "
                   f"{shlex.quote(source)} -o {shlex.quote(partial)} && mv -f {shlex.quote(partial)} "
                   f"{shlex.quote(library)}; rm -rf {shlex.quote(work)} {shlex.quote(lock)}")
        subprocess.Popen(["sh", "-c", command], stdin=subprocess.DEVNULL, stdout=subprocess.DEVNULL,
                         stderr=subprocess.DEVNULL, start_new_session=True, close_fds=True)
    except OSError as exc:
        _log.warning("could not start compiling %s (%s)", function.name(), exc)
        try:
            os.unlink(lock)
        except OSError:
            pass


class NativeWhenReady:
    """A Function that runs as native code once its library exists, in casadi's virtual machine
    until then (the library compiled in the background, :func:`native_function` with
    ``wait=False``). :meth:`current` is the one to call now; it looks for the library at most
    every :data:`RECHECK_SECONDS`."""

    def __init__(self, function: ca.Function) -> None:
        self.function = function
        self.native, self._library = None, None
        if enabled():  # the expression is serialized and hashed once
            library = library_path(function)
            self.native = native_function(function, wait=False, library=library)
            self._library = None if self.native is not None else library
        self._checked = time.monotonic()

    def current(self) -> ca.Function:
        """The native Function if it is ready, else the virtual machine's."""
        if self.native is None and self._library is not None and time.monotonic() - self._checked > RECHECK_SECONDS:
            self._checked = time.monotonic()
            if os.path.exists(self._library):
                self.native = _load(self.function.name(), self._library)
                self._library = None
        return self.native if self.native is not None else self.function
