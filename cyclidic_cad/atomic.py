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

__all__ = ["atomic_path", "atomic_write_text", "writer_error"]

#: bytes appended to a file a library failed to write, to learn the file system's reason
PROBE_BYTES = 1 << 16
#: free space below which a writer's failure is put down to the file system being full (some
#: writers, OCCT's glTF writer, truncate what they wrote when a write fails, so the probe fits)
LOW_SPACE_BYTES = 64 << 20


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
    except BaseException as exc:
        with contextlib.suppress(FileNotFoundError):
            os.remove(tmp)
        if isinstance(exc, OSError) and exc.filename == tmp and exc.errno is not None:
            raise type(exc)(exc.errno, exc.strerror, path) from None  # name the target, not the temporary file
        raise


def atomic_write_text(path, text: str) -> None:
    """Write ``text`` (UTF-8) to ``path`` atomically."""
    with atomic_path(path) as tmp:
        with open(tmp, "w", encoding="utf-8", newline="\n") as fh:
            fh.write(text)


def writer_error(path, writer: str, written=None) -> OSError:
    """The error to raise when a library's writer (OCCT, rhino3dm: they return False, not a
    reason) failed to write the file ``written`` (default ``path``) meant for ``path``.

    The file system is asked why: :data:`PROBE_BYTES` are appended to ``written`` and synced.  If
    that fails too, its ``OSError`` (no space left, file too large, permission, read-only) is
    returned with ``path`` as its file name — the user's environment, which the command line
    reports as bad input; the probe is undone either way.  If the probe fits but less than
    :data:`LOW_SPACE_BYTES` are free, the error is "no space left" with the free space said.
    Otherwise the writer itself failed: a plain ``OSError`` saying so.

    >>> import tempfile
    >>> d = tempfile.mkdtemp()
    >>> str(writer_error(os.path.join(d, "a.brep"), "OCCT")).startswith("OCCT could not write")
    True
    >>> os.listdir(d)
    []
    """
    path = os.fspath(path)
    written = os.fspath(written) if written is not None else path
    existed = os.path.exists(written)
    size = os.path.getsize(written) if existed else 0
    try:
        with open(written, "ab") as fh:
            fh.write(b"\0" * PROBE_BYTES)
            fh.flush()
            os.fsync(fh.fileno())
    except OSError as exc:
        return type(exc)(exc.errno, exc.strerror, path)
    finally:
        with contextlib.suppress(OSError):
            if existed:
                os.truncate(written, size)
            else:
                os.remove(written)
    try:
        st = os.statvfs(os.path.dirname(os.path.abspath(written)))
        free = st.f_bavail * st.f_frsize
    except (OSError, AttributeError):
        free = None
    if free is not None and free < LOW_SPACE_BYTES:
        return OSError(errno.ENOSPC, f"{writer} could not write it with {free / 2**20:.1f} MiB free on its file "
                       "system (no space left?)", path)
    return OSError(f"{writer} could not write {path}")
