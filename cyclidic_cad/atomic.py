"""Atomic file output: write to a temporary file beside the target, then rename.

A reader (or a crash) never sees a half-written file.

>>> import os, tempfile
>>> from cyclidic_cad.atomic import atomic_path
>>> d = tempfile.mkdtemp()
>>> with atomic_path(os.path.join(d, "a.txt")) as tmp:
...     _ = open(tmp, "w").write("hello")
>>> open(os.path.join(d, "a.txt")).read(), sorted(os.listdir(d))
('hello', ['a.txt'])
>>> oct(os.stat(os.path.join(d, "a.txt")).st_mode & 0o077) != oct(0)   # readable by others as usual
True
"""
from __future__ import annotations

import contextlib
import errno
import os
import tempfile

__all__ = ["atomic_path", "atomic_write_text"]


@contextlib.contextmanager
def atomic_path(path, suffix: str | None = None):
    """Yield a temporary path in the target's directory; on success rename it onto ``path``,
    on any exception remove it and leave ``path`` untouched."""
    path = os.fspath(path)
    directory = os.path.dirname(os.path.abspath(path))
    ext = suffix if suffix is not None else os.path.splitext(path)[1]
    if os.path.isdir(path):
        raise IsADirectoryError(errno.EISDIR, "is a directory, cannot be replaced by a file", path)
    try:
        os.makedirs(directory, exist_ok=True)
        fd, tmp = tempfile.mkstemp(prefix="." + os.path.basename(path)[:200] + ".",
                                   suffix=ext + ".part" if not ext else ext, dir=directory)
    except OSError as exc:  # name the target, not the temporary file
        raise type(exc)(exc.errno, f"cannot write here ({exc.strerror})", path) from None
    os.close(fd)
    umask = os.umask(0)
    os.umask(umask)
    try:
        yield tmp
        os.chmod(tmp, 0o666 & ~umask)  # mkstemp makes 0600 files; give the usual permissions
        try:
            os.replace(tmp, path)
        except OSError as exc:
            raise type(exc)(exc.errno, f"cannot be replaced ({exc.strerror})", path) from None
    except BaseException:
        with contextlib.suppress(FileNotFoundError):
            os.remove(tmp)
        raise


def atomic_write_text(path, text: str) -> None:
    """Write ``text`` (UTF-8) to ``path`` atomically."""
    with atomic_path(path) as tmp:
        with open(tmp, "w", encoding="utf-8", newline="\n") as fh:
            fh.write(text)
