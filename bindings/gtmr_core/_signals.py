"""SIGINT and SIGTERM held for a moment (docs/model.md section 11, "Writing and interruption").

A signal that arrives inside :func:`held` takes effect when the block ends, through the
handler that was installed before. Used where an exception raised by a signal handler would
be lost or would leave a step half done: forking worker processes (an exception inside an
at-fork hook is printed and dropped, so Ctrl-C would be swallowed) and renaming a run's
outputs over their targets (all of them or none).
"""

from __future__ import annotations

import contextlib
import os
import signal
import threading
from collections.abc import Iterator

STOP_SIGNALS = (signal.SIGINT, signal.SIGTERM)


@contextlib.contextmanager
def held() -> Iterator[None]:
    """Defer SIGINT and SIGTERM to the end of the block (main thread only: elsewhere no handler
    can be installed, and Python runs handlers in the main thread anyway)."""
    if threading.current_thread() is not threading.main_thread():
        yield
        return
    owner = os.getpid()
    arrived: list = []

    def record(signum: int, frame: object) -> None:
        if os.getpid() != owner:
            # A process forked inside the block that has not set its own handlers yet: the
            # signal is for it (a pool terminating its workers), so act as the default would.
            signal.signal(signum, signal.SIG_DFL)
            os.kill(os.getpid(), signum)
            return
        arrived.append(signum)

    previous = {}
    try:
        for s in STOP_SIGNALS:
            if signal.getsignal(s) is not None:  # None: installed outside Python, cannot restore
                previous[s] = signal.signal(s, record)
        yield
    finally:
        for s, handler in previous.items():
            signal.signal(s, handler)
        for s in dict.fromkeys(arrived):
            signal.raise_signal(s)  # the restored handler runs now (and may raise)
