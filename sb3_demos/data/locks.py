"""An exclusive lock on a file path that leaves no lock file behind.

POSIX ``flock`` on ``<path>``, removed by its holder before release: a waiter that then locks the
removed file sees that the path now names another file (or none) and locks again, so at most one
process holds the lock on the path at a time. A killed holder's lock is released by the OS; its
file stays until the next holder removes it. Where ``fcntl`` does not exist (Windows),
``filelock.FileLock`` is used (its lock file stays).
"""

from __future__ import annotations

import contextlib
import os
from collections.abc import Iterator
from pathlib import Path


@contextlib.contextmanager
def exclusive(path: str | Path) -> Iterator[None]:
    """Hold an exclusive lock on ``path`` (created if missing, removed on release).

    :param path: the lock file, e.g. ``demos/file.npz.lock``
    """
    try:
        import fcntl
    except ImportError:  # pragma: no cover - Windows
        from filelock import FileLock

        with FileLock(str(path)):
            yield
        return
    path = str(path)
    while True:
        fd = os.open(path, os.O_RDWR | os.O_CREAT, 0o666)
        try:
            fcntl.flock(fd, fcntl.LOCK_EX)
            try:
                current = os.fstat(fd).st_ino == os.stat(path).st_ino
            except FileNotFoundError:
                current = False
        except BaseException:
            os.close(fd)
            raise
        if current:
            break
        os.close(fd)  # the previous holder removed this file: lock the one the path names now
    try:
        yield
    finally:
        with contextlib.suppress(FileNotFoundError):
            os.unlink(path)
        os.close(fd)
