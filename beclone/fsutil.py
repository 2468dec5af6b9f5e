"""Atomic file writes: a file is either its old self (or absent) or completely new, never half-written.

:func:`atomic_file` hands out a file object on a temporary file beside the target;
when the ``with`` block ends without an exception it is flushed to disk and moved
into place (``os.replace``), otherwise it is removed. :func:`write_atomic` writes
bytes or text that way; :class:`PendingFile` is the same for a file written over a longer time
(a game's trace, line by line), put in place by :meth:`PendingFile.commit`; :func:`staged_dir` stages
a folder that replaces an older one only once it is complete (:func:`replace_dir`). Every writer of
run folders, traces, pictures and reports goes through here. :func:`file_sha256` is the digest that
run folders, dataset manifests and packaged agents record of a file.
"""

from __future__ import annotations

import contextlib
import hashlib
import os
import shutil
import tempfile
from collections.abc import Iterator
from pathlib import Path
from typing import BinaryIO


class PendingFile:
    """A binary file (:attr:`file`) on a temporary file beside ``path``: :meth:`commit` flushes it to
    disk and moves it into place, :meth:`abort` removes it; until then ``path`` is as it was."""

    def __init__(self, path: str | os.PathLike):
        self.path = Path(path)
        self.path.parent.mkdir(parents=True, exist_ok=True)
        fd, tmp = tempfile.mkstemp(dir=self.path.parent, prefix=f".{self.path.name}.", suffix=".tmp")
        self.tmp = Path(tmp)
        self.file: BinaryIO = os.fdopen(fd, "wb")

    def commit(self) -> None:
        """Flush the file to disk and move it to ``path`` (once; an error removes it)."""
        if self.file.closed:
            return
        try:
            self.file.flush()
            os.fsync(self.file.fileno())
            self.file.close()
            os.replace(self.tmp, self.path)
        except BaseException:
            self.abort()
            raise

    def abort(self) -> None:
        """Remove the temporary file; ``path`` stays as it was."""
        self.file.close()
        self.tmp.unlink(missing_ok=True)


@contextlib.contextmanager
def atomic_file(path: str | os.PathLike) -> Iterator[BinaryIO]:
    """A binary file object whose content replaces ``path`` only once the block has finished."""
    pending = PendingFile(path)
    try:
        yield pending.file
    except BaseException:
        pending.abort()
        raise
    pending.commit()


def write_atomic(path: str | os.PathLike, data: bytes | str) -> None:
    """Write ``data`` to a temporary file beside ``path``, flush it to disk, then move it into place."""
    raw = data.encode("utf-8") if isinstance(data, str) else data
    with atomic_file(path) as f:
        f.write(raw)


@contextlib.contextmanager
def staged_dir(out: str | os.PathLike) -> Iterator[Path]:
    """A fresh folder beside ``out`` to fill; it replaces ``out`` (:func:`replace_dir`) only once the block has finished.

    On an exception the staged folder is removed and ``out`` is left as it was.
    """
    out = Path(out)
    out.parent.mkdir(parents=True, exist_ok=True)
    tmp = Path(tempfile.mkdtemp(prefix=f".{out.name}.", suffix=".partial", dir=out.parent))
    try:
        yield tmp
    except BaseException:
        shutil.rmtree(tmp, ignore_errors=True)
        raise
    replace_dir(tmp, out)


def replace_dir(tmp: str | os.PathLike, out: str | os.PathLike) -> None:
    """Move the finished folder ``tmp`` to ``out``, replacing an older ``out`` only once ``tmp`` is in place."""
    tmp, out = Path(tmp), Path(out)
    if out.exists():
        old = out.with_name(f".{out.name}.old-{os.getpid()}")
        os.replace(out, old)
        os.replace(tmp, out)
        shutil.rmtree(old, ignore_errors=True)
    else:
        os.replace(tmp, out)


def file_sha256(path: str | os.PathLike) -> str:
    """The SHA-256 of a file's bytes, as 64 hexadecimal digits."""
    h = hashlib.sha256()
    with open(path, "rb") as f:
        for block in iter(lambda: f.read(1 << 20), b""):
            h.update(block)
    return h.hexdigest()
