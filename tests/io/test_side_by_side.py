"""Plots drawn side by side: every task's result comes back in order, from its forked
child or from this process; a task that fails raises its error here."""

import os

import pytest

from aeroswarm.io.side_by_side import side_by_side


def test_the_results_come_back_in_order_and_the_children_ran_elsewhere():
    results = side_by_side([lambda: ("a", os.getpid()), lambda: ("b", os.getpid()), lambda: "c"])
    assert [results[0][0], results[1][0], results[2]] == ["a", "b", "c"]
    assert {results[0][1], results[1][1]}.isdisjoint({os.getpid()}) or not hasattr(os, "fork")
    assert side_by_side([]) == []


def test_a_task_that_fails_raises_its_error_here():
    def broken():
        raise ValueError("no plot")

    with pytest.raises(ValueError, match="no plot"):
        side_by_side([broken, lambda: 1])
