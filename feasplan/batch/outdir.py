"""The output folder of a batch: one batch at a time, files whole or not at all.

:class:`OutputDir` holds an exclusive lock on ``DIR/.feasplan.lock`` (``fcntl.flock``,
released by the kernel when the process ends, however it ends) for as long as a batch
writes there; a second batch into the same folder is refused with
:class:`~feasplan.errors.OutputLocked` naming the holder. Taking the lock is also the
write test: no fixed probe file that two batches could race on.

Every file goes through :meth:`OutputDir.write` (a temporary file in the folder, then
``os.replace``), so a reader, a crash or an interrupt never sees half a file; a full disk
or a lost permission becomes one :class:`~feasplan.errors.OutputError`, and the files
written before stay intact.

File names come from problem names by :func:`file_stem`: safe characters only, bounded in
bytes (:data:`MAX_STEM_BYTES`), unique without regard to case.
"""

from __future__ import annotations

import errno
import hashlib
import json
import os
import tempfile

from ..errors import InvalidInput, OutputError, OutputLocked
from ..util.files import UMASK, write_atomic

__all__ = ["OutputDir", "file_stem", "write_atomic", "prepare_output", "MAX_STEM_BYTES", "LOCK_NAME", "SUMMARY_NAME",
           "OUTPUT_SUFFIXES"]

LOCK_NAME = ".feasplan.lock"
"""The lock file in the output folder (holds the batch's pid while it runs)."""

SUMMARY_NAME = "summary.csv"
"""The summary file in the output folder."""

MAX_STEM_BYTES = 150
"""A file stem is at most this many bytes of UTF-8 (file systems allow 255 per name; the
rest is room for suffixes such as ``.joint_trajectory.json`` and temporary prefixes). A
longer name is cut and given a hash of the whole name, so stems stay distinct."""

OUTPUT_SUFFIXES = (".json", ".csv", ".joint_trajectory.json", ".franka.csv", ".unverified.csv",
                   ".unverified.joint_trajectory.json", ".unverified.franka.csv", ".png", ".html")
"""Every file a problem may have in the folder, ``<stem><suffix>``: its result, its exports
(``.unverified.…`` with ``--export-unverified``), its plot and its page. A problem's files
are replaced as one set (:meth:`OutputDir.replace_set`)."""

RESERVED_STEMS = ("summary", "report")
"""Stems never given to a problem: ``summary.csv`` and the report's ``report.html`` are the batch's."""

_SAFE_PUNCTUATION = "-_.+"

def file_stem(name: str, used: set[str]) -> str:
    """A file stem for problem ``name``: letters, digits and ``-_.+`` (anything else becomes
    ``_``), at most :data:`MAX_STEM_BYTES` bytes, not starting with a dot, not one of
    :data:`RESERVED_STEMS` and not in ``used`` (compared case-insensitively; ``~2``, ``~3`` …
    appended), which it joins."""
    stem = "".join(c if (c.isalnum() or c in _SAFE_PUNCTUATION) else "_" for c in name).lstrip(".") or "problem"
    if len(stem.encode()) > MAX_STEM_BYTES:
        digest = hashlib.sha256(name.encode()).hexdigest()[:10]
        cut = stem.encode()[:MAX_STEM_BYTES - 11].decode(errors="ignore")
        stem = f"{cut}-{digest}"
    base, k = stem, 2
    while stem.lower() in used or stem.lower() in RESERVED_STEMS:
        stem, k = f"{base}~{k}", k + 1
    used.add(stem.lower())
    return stem


class OutputDir:
    """An output folder, locked for one batch (a context manager).

    Args:
        path: the folder (created, with its parents).

    Raises:
        InvalidInput: the folder cannot be created or written.
        OutputLocked: another live batch holds its lock.
    """

    def __init__(self, path: str) -> None:
        self.path = os.path.abspath(path)
        self._lock_fd: int | None = None
        try:
            os.makedirs(self.path, exist_ok=True)
            # O_NOFOLLOW: a symlink planted as the lock is refused, never followed and truncated
            fd = os.open(os.path.join(self.path, LOCK_NAME), os.O_RDWR | os.O_CREAT | os.O_NOFOLLOW,
                         0o666 & ~UMASK)
        except OSError as err:
            if err.errno == errno.ELOOP:
                raise InvalidInput(f"--out {path!r}: {LOCK_NAME} is a symbolic link; feasplan does not follow "
                                   "it (remove it, or choose another folder)", field="out") from None
            raise InvalidInput(f"--out {path!r} is not a writable folder: {err.strerror or err}",
                               field="out") from None
        import fcntl

        try:
            fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
        except OSError:
            holder = os.pread(fd, 64, 0).decode(errors="replace").strip() or "unknown"
            os.close(fd)
            raise OutputLocked(f"--out {path!r} is in use by another feasplan batch (pid {holder}); "
                               "wait for it to finish or choose another folder", field="out") from None
        try:
            os.ftruncate(fd, 0)
            os.pwrite(fd, str(os.getpid()).encode(), 0)
        except OSError as err:  # a full disk: one message, not a traceback
            os.close(fd)
            raise OutputError(_os_message(self.path, LOCK_NAME, err)) from None
        self._lock_fd = fd

    def __enter__(self) -> OutputDir:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()

    def close(self) -> None:
        """Release the lock (the lock file stays: removing it would race a waiting batch)."""
        if self._lock_fd is not None:
            try:
                os.ftruncate(self._lock_fd, 0)
            except OSError:
                pass
            os.close(self._lock_fd)
            self._lock_fd = None

    def file(self, name: str) -> str:
        """The path of ``name`` in the folder."""
        return os.path.join(self.path, name)

    def write(self, name: str, data: bytes) -> None:
        """``DIR/name`` ← ``data``, whole or not at all.

        Raises:
            OutputError: the folder stopped taking files (full disk, quota, permissions).
        """
        try:
            write_atomic(self.file(name), data)
        except OSError as err:
            raise OutputError(_os_message(self.path, name, err)) from None

    def remove(self, name: str) -> None:
        """Remove ``DIR/name`` if it is there."""
        try:
            os.unlink(self.file(name))
        except FileNotFoundError:
            pass
        except OSError as err:
            raise OutputError(_os_message(self.path, name, err)) from None

    def replace_set(self, stem: str, files: list[tuple[str, bytes]]) -> None:
        """Replace every file of problem ``stem`` (:data:`OUTPUT_SUFFIXES`) by ``files``
        (``(name, data)``, the JSON first): the old JSON goes first, then the old files
        the new set does not have (a stale export never sits beside a new result), then
        the new files, the JSON last (a JSON on disk means its set is complete)."""
        names = {name for name, _ in files}
        self.remove(stem + ".json")
        for suffix in OUTPUT_SUFFIXES:
            if stem + suffix not in names:
                self.remove(stem + suffix)
        for name, data in (*files[1:], *files[:1]):
            self.write(name, data)

    def remove_set(self, stem: str) -> None:
        """Remove every file of problem ``stem`` (:data:`OUTPUT_SUFFIXES`), the JSON first."""
        for suffix in OUTPUT_SUFFIXES:
            self.remove(stem + suffix)

    def result_stems(self) -> list[str]:
        """The stems of the feasplan results in the folder: ``<stem>.json`` documents that
        carry ``feasplan_version`` and ``summary`` (other JSON files are not ours)."""
        stems = []
        try:
            names = os.listdir(self.path)
        except OSError as err:
            raise OutputError(_os_message(self.path, ".", err)) from None
        for name in sorted(names):
            if not name.endswith(".json") or name.endswith(".joint_trajectory.json") or name.startswith("."):
                continue
            if os.path.islink(self.file(name)):
                continue
            doc = self.read_json(name)
            if doc is not None and "feasplan_version" in doc and "summary" in doc:
                stems.append(name[:-len(".json")])
        return stems

    def read_json(self, name: str) -> dict | None:
        """``DIR/name`` as a JSON object, or ``None`` if it is missing or unreadable."""
        try:
            with open(self.file(name), "rb") as fh:
                doc = json.loads(fh.read())
        except (OSError, ValueError):
            return None
        return doc if isinstance(doc, dict) else None


def prepare_output(out_dir: str) -> str:
    """Create ``out_dir`` and check it takes files (a uniquely named probe: no race with
    another process); its absolute path. For outputs without a batch lock (the bench).

    Raises:
        InvalidInput: with the reason.
    """
    try:
        os.makedirs(out_dir, exist_ok=True)
        fd, probe = tempfile.mkstemp(dir=out_dir, prefix=".feasplan-probe-")
        os.close(fd)
        os.unlink(probe)
    except OSError as err:
        raise InvalidInput(f"--out {out_dir!r} is not a writable folder: {err.strerror or err}",
                           field="out") from None
    return os.path.abspath(out_dir)


def _os_message(folder: str, name: str, err: OSError) -> str:
    if err.errno in (errno.ENOSPC, errno.EDQUOT):
        what = "the disk is full" if err.errno == errno.ENOSPC else "the disk quota is exceeded"
        return (f"cannot write {name} into {folder}: {what}; the results written before are intact "
                "(rerun with --resume once there is room)")
    return f"cannot write {name} into {folder}: {err.strerror or err}"

