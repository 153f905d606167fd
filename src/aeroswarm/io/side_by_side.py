"""A run's plots drawn side by side: each but the last in a forked copy of the process.

A flock's maps, its measures and its GIF take about a second each and share nothing
but the recording in memory, which a forked process sees without a copy. Each task
but the last runs in a child (``os.fork``: the imports and the recording come with
it; it sends back what the task returns through a pipe), the last one here, so on two
cores the plots take as long as the longest. A task whose child fails (or where there
is no ``fork``) runs again here, so its error is raised as usual. A process with other
Python threads (the GUI's server) runs every task here: a fork copies only the thread
that forks, and a lock another thread holds would never be released in the child.
"""

from __future__ import annotations

import contextlib
import os
import pickle
import threading
from collections.abc import Callable
from typing import Any


def side_by_side(tasks: list[Callable[[], Any]]) -> list[Any]:
    """What each of ``tasks`` returns, in order; all but the last run in forked children."""
    forks = hasattr(os, "fork") and threading.active_count() == 1
    children = [_fork(task) for task in tasks[:-1]] if forks else []
    last = tasks[-1]() if tasks else None
    results = [_collect(child, task) for child, task in zip(children, tasks, strict=False)]
    results += [task() for task in tasks[len(children) : -1]]
    return [*results, last] if tasks else []


def _fork(task: Callable[[], Any]) -> tuple[int, int] | None:
    read, write = os.pipe()
    try:
        pid = os.fork()
    except OSError:
        os.close(read)
        os.close(write)
        return None
    if pid == 0:  # the child: run the task, send its result, end without cleaning up
        code = 1
        with contextlib.suppress(BaseException):
            os.close(read)
            data = pickle.dumps(task())
            with os.fdopen(write, "wb") as pipe:
                pipe.write(data)
            code = 0
        os._exit(code)
    os.close(write)
    return pid, read


def _collect(child: tuple[int, int] | None, task: Callable[[], Any]) -> Any:
    if child is None:
        return task()
    pid, read = child
    with os.fdopen(read, "rb") as pipe:
        data = pipe.read()
    _, status = os.waitpid(pid, 0)
    if os.waitstatus_to_exitcode(status) != 0 or not data:
        return task()  # raises here what it raised there
    return pickle.loads(data)
