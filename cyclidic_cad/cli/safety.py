"""What keeps the command line's promise "bad input: a clear error, exit 2, nothing written".

* :func:`handle_signals` — SIGINT, SIGTERM and SIGHUP raise :class:`Terminated` in the main
  thread (once: a second signal during the clean-up is ignored), so that the ``except`` and
  ``finally`` blocks of a build remove its staging folder and end its child processes; the
  command exits ``128 + signal`` (130, 143, 129).  Once the outcome is decided — the last file
  renamed into place (:func:`commit`, :func:`final_writes`) or the error reported
  (:func:`settle`) — a signal is only recorded: the complete outputs stay with exit 0, or the
  error with its status.  :func:`install_for_process` (the program's first step, before any heavy
  import) puts the handlers in place for the whole process and :func:`ignore_signals` (its last)
  leaves the signals ignored through the interpreter's shutdown.
* :func:`child_dies_with_parent` — a ``preexec_fn`` for :class:`subprocess.Popen` (Linux: the
  kernel sends SIGKILL to the child when the parent dies, even by SIGKILL).
* :func:`commit` — all-or-nothing move of staged files onto their targets: every target is
  checked first, files already there are kept aside and put back if a later move fails, and
  signals are held back while the files move.
* :func:`check_name` — a base name that is safe as a file name (every output name and the
  staging folder's) and as a STEP product name that OCCT reads back intact.
* :func:`check_targets` — refuse (exit 2) a target that is a directory or otherwise cannot be
  replaced, before any work starts.

>>> check_name("pavilion d'Angely")
"pavilion d'Angely"
>>> check_name("a/b")
Traceback (most recent call last):
...
cyclidic_cad.errors.CyclidicInputError: --name 'a/b': a name cannot contain '/'
"""
from __future__ import annotations

import contextlib
import errno
import os
import signal
import stat
import unicodedata

from ..errors import CyclidicInputError

__all__ = ["Terminated", "handle_signals", "received", "interrupted", "settle", "final_writes", "install_for_process",
           "ignore_signals", "child_dies_with_parent", "commit", "check_name",
           "check_targets", "OutputError", "os_error_is_input", "MAX_NAME_BYTES"]

SIGNALS = tuple(s for s in (getattr(signal, n, None) for n in ("SIGINT", "SIGTERM", "SIGHUP")) if s is not None)

#: longest base name in UTF-8 bytes: NAME.deviation.png and the staging folder .NAME.xxxxxxxx.part
#: must stay within the usual 255-byte limit of a file name
MAX_NAME_BYTES = 200


class Terminated(BaseException):
    """A termination signal arrived (``.signum``); the exit status is ``128 + signum``."""

    def __init__(self, signum: int):
        self.signum = int(signum)
        super().__init__(f"terminated by signal {self.signum}")

    @property
    def status(self) -> int:
        return 128 + self.signum


class OutputError(CyclidicInputError):
    """An output path that cannot be written or replaced (names the path)."""


#: ``received``: the first signal since the handlers were armed; ``armed``: a signal raises
#: :class:`Terminated` (the outcome is not decided yet); ``raised``: it did; ``process``: the
#: handlers are the program's own (:func:`install_for_process`) and stay in place
_state = {"received": None, "armed": False, "raised": False, "process": False}


def received() -> int | None:
    """The first termination signal received since :func:`handle_signals`, or None."""
    return _state["received"]


def interrupted() -> int | None:
    """The signal that raised :class:`Terminated` in this command (whatever a library turned the
    exception into on its way up: an ``ImportError``, an OCCT error), or None."""
    return _state["received"] if _state["raised"] else None


def _handler(signum, frame):
    if _state["received"] is None:
        _state["received"] = signum
    if not _state["armed"]:
        return  # the outcome is decided (or the clean-up runs): the signal changes nothing
    _state["armed"] = False
    _state["raised"] = True
    raise Terminated(signum)


def settle() -> None:
    """The command's outcome is decided: from here a signal is recorded, not raised."""
    _state["armed"] = False


def _arm() -> None:
    _state.update(received=None, raised=False, armed=True)


def install_for_process() -> None:
    """The program's handlers, for the whole process (main thread only): armed at once, so that a
    signal during the imports and the argument parsing already ends the command cleanly."""
    import threading
    if threading.current_thread() is not threading.main_thread():
        return
    _state["process"] = True
    _arm()  # before the handlers: a signal the interpreter has already caught is raised, not lost
    for s in SIGNALS:
        signal.signal(s, _handler)


def ignore_signals() -> None:
    """The program's last step: the signals ignored through the interpreter's shutdown (which
    puts the default action back for any signal a Python function handles)."""
    settle()
    for s in SIGNALS:
        signal.signal(s, signal.SIG_IGN)


@contextlib.contextmanager
def handle_signals():
    """Within the block, SIGINT/SIGTERM/SIGHUP raise :class:`Terminated` (main thread only;
    elsewhere the block does nothing) until :func:`settle`.  The previous handlers are restored
    afterwards, unless :func:`install_for_process` put these in place for the program."""
    import threading
    if threading.current_thread() is not threading.main_thread():
        yield
        return
    if _state["process"]:
        _arm()
        try:
            yield
        finally:
            settle()
        return
    old = {}
    try:
        for s in SIGNALS:
            old[s] = signal.signal(s, _handler)
        _arm()
        yield
    finally:
        settle()
        for s, h in old.items():
            signal.signal(s, h)


@contextlib.contextmanager
def signals_held():
    """Hold SIGINT/SIGTERM/SIGHUP back for the block (they are delivered when it ends)."""
    if not hasattr(signal, "pthread_sigmask"):
        yield
        return
    old = signal.pthread_sigmask(signal.SIG_BLOCK, SIGNALS)
    try:
        yield
    finally:
        signal.pthread_sigmask(signal.SIG_SETMASK, old)


@contextlib.contextmanager
def final_writes():
    """The block writes a command's last outputs: signals are held back while it runs and the
    outcome is settled when it ends, so that a signal arriving meanwhile leaves the outputs in
    place with exit 0 (if the block raises, nothing is settled and the error goes on)."""
    with signals_held():
        yield
        settle()


def child_dies_with_parent():  # pragma: no cover - runs in the forked child
    """``preexec_fn``: ask Linux to SIGKILL this child when its parent dies (``PR_SET_PDEATHSIG``);
    also reset the termination signals to their defaults in the child."""
    for s in SIGNALS:
        signal.signal(s, signal.SIG_DFL)
    try:
        import ctypes
        libc = ctypes.CDLL(None, use_errno=True)
        libc.prctl(1, int(signal.SIGKILL), 0, 0, 0)  # PR_SET_PDEATHSIG = 1
    except (OSError, AttributeError):
        pass


# ---------------------------------------------------------------------- names
_FORBIDDEN = {"/": "'/'", "\\": "a backslash", "\0": "a NUL character"}


def check_name(name: str, parameter: str = "name", option: str = "--name", step: bool = True) -> str:
    """Return ``name`` if it can be the base name of every output file and the STEP product
    name, else raise :class:`CyclidicInputError` naming what is wrong: no control characters,
    no ``/``, backslash or NUL, not starting with ``.`` or ``-``, at most :data:`MAX_NAME_BYTES`
    bytes in UTF-8, no surrogates, and (``step``) nothing OCCT's STEP reader misreads
    (:func:`cyclidic_cad.occ.step.step_name_problem`: an apostrophe followed by ``,`` or ``)``
    ends the string there with "Incorrect Syntax")."""
    def bad(why):
        shown = repr(name) if len(str(name)) <= 60 else repr(name[:40]) + f"... ({len(name)} characters)"
        return CyclidicInputError(f"{option} {shown}: {why}", parameter=parameter)
    if not isinstance(name, str) or not name.strip():
        raise bad("a name must not be empty")
    for ch, what in _FORBIDDEN.items():
        if ch in name:
            raise bad(f"a name cannot contain {what}")
    for i, ch in enumerate(name):
        cat = unicodedata.category(ch)
        if cat in ("Cc", "Cs", "Co", "Cn") or (cat == "Cf" and ch != "\u200d"):
            raise bad(f"a name cannot contain the control character U+{ord(ch):04X} (at position {i})")
    if name != name.strip():
        raise bad("a name cannot start or end with white space")
    if name.startswith((".", "-")):
        raise bad("a name cannot start with '.' or '-'")
    n = len(name.encode("utf-8"))
    if n > MAX_NAME_BYTES:
        raise bad(f"a name is limited to {MAX_NAME_BYTES} bytes in UTF-8 (this one has {n}): the file names add "
                  "extensions and must stay within 255 bytes")
    if step:
        from ..occ.step import step_name_problem
        why = step_name_problem(name)
        if why:
            raise bad(f"{why} cannot be read back from STEP by OpenCascade's reader")
    return name


# ---------------------------------------------------------------------- targets and moves
def _replaceable(path: str) -> str | None:
    """Why ``path`` cannot be replaced by a file (None if it can: absent, or a file/symlink)."""
    try:
        st = os.lstat(path)
    except FileNotFoundError:
        return None
    if stat.S_ISDIR(st.st_mode):
        return "exists and is a directory"
    if not (stat.S_ISREG(st.st_mode) or stat.S_ISLNK(st.st_mode)):
        return "exists and is not a regular file"
    return None


def check_targets(paths, parameter: str = "out") -> None:
    """Raise :class:`OutputError` for the first of ``paths`` that cannot be replaced by a file."""
    for p in paths:
        why = _replaceable(p)
        if why:
            raise OutputError(f"{p}: {why}; nothing was written (remove it or choose another --out/--name)",
                              parameter=parameter)


def commit(moves, aside_dir: str) -> None:
    """Move every ``(staged, target)`` of ``moves`` into place, all or nothing.

    Targets are checked first (:func:`check_targets`); an existing target file is moved into
    ``aside_dir`` before its replacement arrives, and if any move fails every moved file is
    removed and every kept-aside file put back before the error propagates.  Termination signals
    are held back during the moves."""
    moves = list(moves)
    check_targets([t for _, t in moves])
    done = []  # (target, aside path or None, new file in place)
    with signals_held():
        try:
            for i, (src, dst) in enumerate(moves):
                aside = None
                if os.path.lexists(dst):
                    aside = os.path.join(aside_dir, f".aside.{i}")
                    os.replace(dst, aside)
                done.append([dst, aside, False])
                os.replace(src, dst)
                done[-1][2] = True
            settle()  # every file is in place: a signal held back now changes nothing
        except BaseException:
            for dst, aside, placed in reversed(done):
                with contextlib.suppress(OSError):
                    if placed:
                        os.remove(dst)
                    if aside is not None:
                        os.replace(aside, dst)
            raise


#: OSError numbers that mean "this path cannot be used" (the user's environment, not a bug)
_INPUT_ERRNOS = {getattr(errno, n) for n in ("EACCES", "EPERM", "EROFS", "ENOSPC", "EDQUOT", "ENOENT", "ENOTDIR",
                                             "EISDIR", "ENAMETOOLONG", "EEXIST", "EFBIG", "ELOOP", "EMLINK",
                                             "ENXIO", "ETXTBSY", "EBUSY") if hasattr(errno, n)}


def os_error_is_input(exc: OSError) -> bool:
    """Is ``exc`` about a path the user gave (permissions, space, missing folder...)?"""
    return isinstance(exc, OSError) and exc.errno in _INPUT_ERRNOS
