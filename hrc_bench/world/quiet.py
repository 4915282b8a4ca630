"""Silence PyBullet's C-level chatter on stdout (e.g. "No inertial data for link" on every G1 load)."""
from __future__ import annotations

import contextlib
import ctypes
import os
import sys

try:
    _libc = ctypes.CDLL(None)
except OSError:  # not a POSIX libc: C-level buffers cannot be flushed from here
    _libc = None


def _flush_c_stdout() -> None:
    """Flush C's stdio buffers: when stdout is a pipe, C output sits there until a flush."""
    if _libc is not None:
        _libc.fflush(None)


@contextlib.contextmanager
def quiet_stdout():
    """Redirect file descriptor 1 to /dev/null for the duration (C code writes there, not to sys.stdout)."""
    fd = 1  # the process's stdout descriptor, whatever object sys.stdout is now
    try:
        sys.stdout.flush()
    except (AttributeError, OSError, ValueError):
        pass
    _flush_c_stdout()
    try:
        saved = os.dup(fd)
    except OSError:  # no descriptor 1: nothing to silence
        yield
        return
    try:
        with open(os.devnull, "w") as devnull:
            os.dup2(devnull.fileno(), fd)
            yield
            _flush_c_stdout()  # what C buffered in here goes to /dev/null, not to the real stdout later
    finally:
        os.dup2(saved, fd)
        os.close(saved)
