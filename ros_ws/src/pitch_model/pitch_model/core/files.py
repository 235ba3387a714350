"""Atomic file writes: the content goes to a temporary name beside the target, is flushed to
disk, then renamed onto the target. A crash, a full disk or Ctrl-C leaves nothing under the
final name (and an earlier file there untouched)."""
from __future__ import annotations

import contextlib
import os
import pathlib
import threading
from typing import Callable, Iterator


def partial_path(path: str | os.PathLike) -> pathlib.Path:
    """A temporary name beside ``path``, hidden, of this process and thread alone."""
    path = pathlib.Path(path)
    return path.with_name(f".{path.name}.{os.getpid()}.{threading.get_ident()}.partial")


def publish(partial: str | os.PathLike, path: str | os.PathLike) -> pathlib.Path:
    """Flush the finished file ``partial`` to disk and rename it onto ``path``; return ``path``."""
    with open(partial, "rb") as stream:
        os.fsync(stream.fileno())
    os.replace(partial, path)
    return pathlib.Path(path)


@contextlib.contextmanager
def replacing(path: str | os.PathLike) -> Iterator[pathlib.Path]:
    """Yield a temporary path beside ``path`` for a writer that takes a file name; when the
    block ends, :func:`publish` it onto ``path``; on any failure remove it and raise."""
    partial = partial_path(path)
    try:
        yield partial
        publish(partial, path)
    except BaseException:
        with contextlib.suppress(OSError):
            partial.unlink()
        raise


def write_atomically(path: str | os.PathLike, write: Callable) -> pathlib.Path:
    """Call ``write(stream)`` on a new binary file and put it at ``path`` atomically; return ``path``."""
    with replacing(path) as partial:
        with open(partial, "wb") as stream:
            write(stream)
    return pathlib.Path(path)


def write_text_atomically(path: str | os.PathLike, text: str) -> pathlib.Path:
    """:func:`write_atomically` of a UTF-8 text."""
    return write_atomically(path, lambda stream: stream.write(text.encode("utf-8")))
