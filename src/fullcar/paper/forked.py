"""Work beside the reproduction: a function run in a forked process while this one goes on, its result sent back.

``fullcar paper``'s other operating conditions, its estimation cost and its
step with limits need nothing of the headline run, so each starts at once in a
forked process, and half of the headline's files are written by another
(:mod:`fullcar.paper.output`): the two cores finish sooner. Elsewhere than Linux (no
``fork``), or when the forked process fails (an exception, a crash, a result
that cannot be pickled), the function runs in this process when its result is
asked for: the numbers are the same, computed by the same code, and an error
is raised here with its traceback.
"""

from __future__ import annotations

import multiprocessing
import os
import signal
import sys
from collections.abc import Callable

__all__ = ["beside"]


def _child(function, args, send, parent: int) -> None:
    # The parent turns SIGTERM and SIGINT into exceptions; here they must end the process at once: at its exit
    # the parent terminates this one, which, left to handle the signal, could block sending to a pipe no one reads.
    signal.signal(signal.SIGTERM, signal.SIG_DFL)
    signal.signal(signal.SIGINT, signal.SIG_DFL)
    # A parent killed outright (SIGKILL) terminates nothing: the kernel sends SIGTERM here when it dies.
    try:
        import ctypes

        ctypes.CDLL(None, use_errno=True).prctl(1, int(signal.SIGTERM))  # PR_SET_PDEATHSIG
    except (OSError, AttributeError):
        pass
    if os.getppid() != parent:  # it died before the request
        os._exit(1)
    try:
        send.send((function(*args),))
    except BaseException:  # this process's caller computes it itself, and so raises the error with its traceback
        send.send(None)
    finally:
        send.close()


def beside(function: Callable, *args) -> Callable[[], object]:
    """Start ``function(*args)`` in a forked process (on Linux); the returned callable waits for its result.

    Parameters
    ----------
    function : callable
        Work that needs nothing this process computes after the call. Its
        result comes back by pickling; files it writes must be written whole
        again if it runs a second time (the fallback runs it here).
    *args
        Its arguments.

    Returns
    -------
    callable
        ``finish()``: the result of ``function(*args)``, from the forked
        process, or computed here if there is none or it failed.

    Examples
    --------
    >>> import math
    >>> from fullcar.paper.forked import beside
    >>> finish = beside(math.hypot, 3.0, 4.0)
    >>> finish()
    5.0
    """
    if not sys.platform.startswith("linux"):
        return lambda: function(*args)
    context = multiprocessing.get_context("fork")
    receive, send = context.Pipe(duplex=False)
    process = context.Process(target=_child, args=(function, args, send, os.getpid()), daemon=True)
    process.start()
    send.close()

    def finish():
        try:
            done = receive.recv()
        except EOFError:  # the process died without sending
            done = None
        finally:
            receive.close()
            process.join()
        return function(*args) if done is None else done[0]

    return finish
