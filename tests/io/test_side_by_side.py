"""Plots drawn side by side: every task's result comes back in order, from its forked
child or from this process; a task that fails raises its error here."""

import os
import subprocess
import sys
import threading

import pytest

from aeroswarm.io.side_by_side import side_by_side

# In a fresh interpreter (one thread, so side_by_side forks): which processes ran what.
_PROBE = """
import os
from aeroswarm.io.side_by_side import side_by_side
results = side_by_side([lambda: ("a", os.getpid()), lambda: ("b", os.getpid()), lambda: "c"])
print(results[0][0], results[1][0], results[2], results[0][1] != os.getpid(),
      results[1][1] != os.getpid())
"""


@pytest.mark.skipif(not hasattr(os, "fork"), reason="no os.fork: every task runs here")
def test_the_results_come_back_in_order_and_the_children_ran_elsewhere():
    output = subprocess.run(
        [sys.executable, "-c", _PROBE], check=True, capture_output=True, text=True
    ).stdout.split()
    assert output == ["a", "b", "c", "True", "True"]
    assert side_by_side([]) == []


def test_with_other_threads_every_task_runs_here():
    """A fork copies only the calling thread: with another one alive nothing forks."""
    stop = threading.Event()
    other = threading.Thread(target=stop.wait)
    other.start()
    try:
        results = side_by_side([lambda: os.getpid(), lambda: os.getpid()])
    finally:
        stop.set()
        other.join()
    assert results == [os.getpid(), os.getpid()]


def test_a_task_that_fails_raises_its_error_here():
    def broken():
        raise ValueError("no plot")

    with pytest.raises(ValueError, match="no plot"):
        side_by_side([broken, lambda: 1])
