"""Files written whole or not at all."""

from __future__ import annotations

import os
import tempfile

__all__ = ["write_atomic", "UMASK"]

UMASK = os.umask(0)
"""The process umask, read once (files are created with mode 0666 & ~UMASK)."""
os.umask(UMASK)


def write_atomic(path: str, data: bytes) -> None:
    """Write ``data`` to ``path`` whole or not at all (mode as for a plain file: 0666 & ~umask);
    the temporary file is removed on any error or interrupt."""
    folder = os.path.dirname(os.path.abspath(path))
    fd, tmp = tempfile.mkstemp(dir=folder, prefix=".tmp-", suffix=".part")
    try:
        os.fchmod(fd, 0o666 & ~UMASK)
        with os.fdopen(fd, "wb") as fh:
            fh.write(data)
        os.replace(tmp, path)
    except BaseException:
        if os.path.exists(tmp):
            os.unlink(tmp)
        raise
