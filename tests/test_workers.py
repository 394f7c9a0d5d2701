"""autoquad.workers: items that cannot travel get a clear status, a worker that cannot start an error,
forked or fresh."""

import os
import sys
import threading

import pytest

from autoquad.errors import OptionError
from autoquad.workers import Workers, WorkerStartError, can_fork

STARTS = ["spawn", "fork"] if sys.platform.startswith("linux") else ["spawn"]


class Unreadable:
    """Pickles fine here; unpickling it anywhere calls int("not a number")."""

    def __reduce__(self):
        return int, ("not a number",)


@pytest.mark.parametrize("start", STARTS)
def test_every_item_gets_one_reply_whatever_fails(start):
    items = {
        "pid": "__import__('os').getpid()",
        "dies": "__import__('os')._exit(3)",  # kills its worker, then the fresh one it is retried in
        "sum": "1 + 1",
        "big": "sum(range(10**5))",
        "unsendable": lambda: 0,  # does not pickle here
        "unreadable": Unreadable(),  # does not unpickle there
        "unreturnable": "memoryview(b'x')",  # its result does not pickle there
        "raises": "1 / 0",
    }
    with Workers(2, "builtins:eval", start=start) as pool:
        replies = {key: (status, value) for key, status, value in pool.map(items)}
        assert len(pool._workers) == 2  # the dead ones replaced
    assert replies.keys() == items.keys()
    assert replies["dies"] == ("crashed", None) and replies["pid"][0] == "ok" and replies["pid"][1] != os.getpid()
    assert replies["sum"] == ("ok", 2) and replies["big"] == ("ok", sum(range(10**5)))
    expected = {
        "unsendable": "cannot be sent to a worker process",
        "unreadable": "cannot be read in a worker process: ValueError",
        "unreturnable": "its result cannot be sent back from a worker process: TypeError",
        "raises": "failed in a worker process: ZeroDivisionError",
    }
    for key, text in expected.items():
        assert replies[key][0] == "error" and replies[key][1].startswith(text), replies[key]


@pytest.mark.parametrize("start", STARTS)
def test_a_worker_that_cannot_start_is_an_error_not_a_crash_per_item(start):
    with pytest.raises(WorkerStartError, match="expected it to start, got exit code 1"):
        with Workers(1, "autoquad.no_such_module:run", start=start) as pool:
            list(pool.map({0: 1, 1: 2}))


def test_forks_only_where_safe_and_refuses_an_unknown_start():
    assert can_fork() == (sys.platform.startswith("linux") and threading.active_count() == 1)
    with pytest.raises(OptionError, match="start: expected one of fork, spawn"):
        Workers(1, "builtins:len", start="thread")


@pytest.mark.parametrize("start", STARTS)
def test_workers_hold_none_of_the_callers_files(tmp_path, start):
    lock = tmp_path / "lock"
    held = os.open(lock, os.O_RDWR | os.O_CREAT)  # e.g. the lock of an output folder
    probe = f"(lambda os: os.path.samestat(os.fstat({held}), os.stat({str(lock)!r})))(__import__('os'))"
    try:
        with Workers(2, "builtins:eval", start=start) as pool:
            replies = [(status, value) for _, status, value in pool.map({k: probe for k in range(4)})]
    finally:
        os.close(held)
    # forked: the number now names /dev/null; fresh: it names nothing
    assert all((status, value) == ("ok", False) or (status == "error" and "Bad file descriptor" in value)
               for status, value in replies), replies


CALLER_LOG = None  # a stream of the caller's (a redirected sys.stderr, a log file) that forked workers inherit


@pytest.mark.skipif("fork" not in STARTS, reason="workers are forked on Linux only")
def test_a_callers_stream_in_a_forked_worker_never_writes_into_the_workers_files(tmp_path):
    global CALLER_LOG
    CALLER_LOG = open(tmp_path / "caller.log", "w")
    output = tmp_path / "output.txt"
    code = (f"import sys\nf = open({str(output)!r}, 'w')\nlog = sys.modules[{__name__!r}].CALLER_LOG\n"
            "log.write('the caller logs'); log.flush(); f.close()")
    try:
        with Workers(1, "builtins:exec", start="fork") as pool:
            replies = list(pool.map({0: code}))
    finally:
        CALLER_LOG.close()
    assert [status for _, status, _ in replies] == ["ok"], replies
    assert output.read_text() == "" and (tmp_path / "caller.log").read_text() == ""
