"""Ctrl-C that always stops the console script.

The first SIGINT raises ``KeyboardInterrupt`` as Python's own handler does; the command line
turns it into one line and exit 130 (:func:`rths_design.cli.main.main`). A library the command
runs (a solver, a compiled kernel's wrapper) may catch and drop that exception with a bare
``except:``; the command would then run on. **Decision**: the handler also starts a grace
timer: a command still running :data:`GRACE_S` after the interrupt prints the same line and
leaves with status 130 at once (``os._exit``: no cleanup can be trusted in a process that lost
its interrupt; a temporary output file it leaves is removed by the next write of that file).
Installed only by the console script, never by :func:`main` called in-process.
"""

from __future__ import annotations

import os
import signal
import threading

__all__ = ["install", "GRACE_S"]

#: Seconds a command may run on after Ctrl-C before it is stopped.
GRACE_S = 5.0


def install(name: str):
    """Handle SIGINT in this process as the module docstring says; ``name`` is the command.

    Parameters
    ----------
    name : str
        The command, for the message.

    Returns
    -------
    callable
        Cancels the grace timer: called when the command has returned (interrupted or not),
        so that a slow exit is not cut short and the line is printed once; it returns whether a
        Ctrl-C came (a command that finished although a library swallowed it exits 130, not 0).
    """
    started = []

    def stop() -> None:
        os.write(2, f"rths-design{' ' + name if name else ''}: interrupted\n".encode())
        os._exit(130)

    def handler(signum, frame):
        if started and started[-1] is None:
            return                     # the command has returned: it is exiting with 130 already
        if not started:                # the first Ctrl-C
            timer = threading.Timer(GRACE_S, stop)
            timer.daemon = True
            timer.start()
            started.append(timer)
        raise KeyboardInterrupt

    signal.signal(signal.SIGINT, handler)

    def cancel() -> bool:
        came = bool(started)
        for timer in started:
            if timer is not None:
                timer.cancel()
        started.append(None)           # a later Ctrl-C (while exiting) is ignored
        return came
    return cancel
