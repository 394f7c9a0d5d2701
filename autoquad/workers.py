"""Worker processes of our own: started once, warm for every item, isolated from the caller.

    with Workers(2, "autoquad.batch:run_task") as pool:
        for key, status, value in pool.map({key: item, ...}):
            ...  # "ok": value = target(item); "crashed": a worker died on it twice (value None);
                 # "error": value = why the item could not go to or come back from a worker

Start: on Linux, a worker is forked from the caller when that is safe (the caller runs no other
Python thread: a fork copies only the calling thread, and a lock another thread held would stay
held in the child): it is warm at once, with every module the caller imported, in a few
milliseconds. Otherwise (other platforms, other threads, ``start="spawn"``) it is a fresh
interpreter (``sys.executable``) given the caller's ``sys.path``, which imports the target's
module (a quarter of a second for autoquad). Either way it runs only the target: it never runs
the caller's ``__main__`` (a forked worker has a copy, so it can also unpickle the caller's
classes), so a plain script calling a batch at top level, without an
``if __name__ == "__main__":`` guard, works. A forked worker ends with ``os._exit``: no handler
of the caller's runs in it.

Items and results travel as pickles in length-prefixed frames over two pipes per worker (what the
target prints goes to stderr):

    parent                                   worker
    (sys.path, target)  ------------------>  imports the target's module (fresh interpreter only)
                        <------------------  ("ready",)
    (key, pickle of item) ... at most DEPTH  runs target(item), one item at a time
                        <------------------  (key, status, value), one frame per item

The parent reads every worker's pipe in its own thread (a selector: no thread of ours runs beside
the caller's, so a replacement worker can be forked too).

Scheduling: the largest pickles go first (a fair guess at the longest tasks, so that no long one
is left for the end) and every worker has at most DEPTH items queued, so the work spreads evenly.

Crashes: when a worker dies, the item it was running gets one more try, alone in a fresh
worker; if that worker dies too, the item is "crashed". The items queued behind it go back to the
queue. A worker that dies before it is ready raises :class:`WorkerStartError`.

Interrupts: workers ignore SIGINT (Ctrl-C signals the whole process group), so the caller alone
gets the KeyboardInterrupt. Leaving the ``with`` block kills every worker at once: on an exception
or interrupt to stop them, otherwise because they are idle and their teardown would only cost time.
"""

from __future__ import annotations

import contextlib
import gc
import importlib
import os
import pickle
import queue
import selectors
import signal
import struct
import subprocess
import sys
import threading
import traceback
import warnings
from collections import deque

from .errors import AutoquadError, OptionError

__all__ = ["Workers", "WorkerStartError", "serve", "can_fork"]

DEPTH = 2
"""Items queued on a worker at once: the one it runs and the next, so that it never waits."""
HEADER = struct.Struct("<Q")
STARTS = ("fork", "spawn")

BOOT = """\
import signal, sys
signal.signal(signal.SIGINT, signal.SIG_IGN)
import pickle, struct
size, = struct.unpack("<Q", sys.stdin.buffer.read(8))
sys.path[:], target = pickle.loads(sys.stdin.buffer.read(size))
from autoquad.workers import serve
serve(target)
"""


class WorkerStartError(AutoquadError):
    """A worker process died before it was ready (its error is on the standard error stream)."""


def can_fork() -> bool:
    """Whether a worker can be forked from this process: Linux, the main thread, no other Python
    thread alive. (Threads of native libraries, e.g. OpenBLAS's, handle a fork themselves.)"""
    return (
        sys.platform.startswith("linux")
        and threading.current_thread() is threading.main_thread()
        and threading.active_count() == 1
    )


def _write_frame(stream, data: bytes) -> None:
    stream.write(HEADER.pack(len(data)) + data)
    stream.flush()


def _read_frame(stream) -> bytes | None:
    """The next frame of ``stream``, or None at its end."""
    head = stream.read(HEADER.size)
    if len(head) < HEADER.size:
        return None
    (size,) = HEADER.unpack(head)
    data = stream.read(size)
    return data if len(data) == size else None


def _release_all_but(*keep: int) -> None:
    """In a forked worker: point every descriptor the caller had open but the standard streams and
    ``keep`` at /dev/null, so that it holds none of the caller's files, locks (an output folder's),
    or other workers' pipes (each worker sees the end of its own). The numbers stay taken: a
    stream object of the caller that still writes to one (a log file, a redirected sys.stderr)
    writes to /dev/null, never into a file this worker opens later under that number. The
    caller's objects are first frozen out of the garbage collector, so that none of them,
    collected here, closes a descriptor of this worker."""
    gc.freeze()
    null = os.open(os.devnull, os.O_RDWR)
    listing = "/proc/self/fd" if os.path.isdir("/proc/self/fd") else "/dev/fd"
    for fd in [int(name) for name in os.listdir(listing)]:  # its own descriptor too: harmless
        if fd > 2 and fd != null and fd not in keep:
            os.dup2(null, fd, inheritable=False)
    os.close(null)


def _describe(exc: BaseException) -> str:
    return f"{type(exc).__name__}: {exc}"


def serve(target: str, inbox=None, outbox=None) -> None:
    """The worker's loop: run ``target`` ("module:function") on every item read from ``inbox``
    (a binary stream; default stdin) until it ends, each reply a frame on ``outbox`` (default
    stdout, which then becomes stderr for whatever the target prints)."""
    module, name = target.split(":")
    function = getattr(importlib.import_module(module), name)
    if outbox is None:
        outbox = os.fdopen(os.dup(1), "wb")
        os.dup2(2, 1)  # what the target prints goes to stderr, not between the frames
    todo: queue.Queue = queue.Queue()
    threading.Thread(target=_drain, args=(inbox or sys.stdin.buffer, todo), daemon=True).start()
    try:
        _write_frame(outbox, pickle.dumps(("ready",)))
        while (frame := todo.get()) is not None:
            _write_frame(outbox, _reply(function, *pickle.loads(frame)))
    except BrokenPipeError:  # the parent is gone
        pass


def _drain(stream, todo: queue.Queue) -> None:
    """Reader thread of a worker: frames into ``todo`` as they come (the parent never waits to
    send), then None."""
    while (frame := _read_frame(stream)) is not None:
        todo.put(frame)
    todo.put(None)


def _reply(function, key, payload: bytes) -> bytes:
    """The frame of (key, status, pickled value) for one item; the value is pickled apart, so that
    the parent always reads which item a reply is for."""
    try:
        item = pickle.loads(payload)
    except Exception as exc:  # e.g. an instance of a class of the caller's __main__
        status, value = "error", f"cannot be read in a worker process: {_describe(exc)}"
    else:
        try:
            status, value = "ok", function(item)
        except Exception as exc:
            status, value = "error", f"failed in a worker process: {_describe(exc)}"
    try:
        data = pickle.dumps(value, protocol=pickle.HIGHEST_PROTOCOL)
    except Exception as exc:
        status, data = "error", pickle.dumps(f"its result cannot be sent back from a worker process: {_describe(exc)}")
    return pickle.dumps((key, status, data), protocol=pickle.HIGHEST_PROTOCOL)


class _Worker:
    """One worker process: ``send`` frames to it, ``take`` the frames it sent back."""

    def __init__(self, pid: int, to_worker: int, from_worker: int, proc: subprocess.Popen | None, solo: bool):
        self.pid, self.proc = pid, proc  # proc: the Popen of a fresh interpreter, None when forked
        self.to_worker, self.from_worker = to_worker, from_worker
        self.received = bytearray()
        self.queued: deque = deque()  # keys sent, in order; the first one is running
        self.ready = False
        self.solo = solo  # runs one retried item, alone, before any other
        self.returncode: int | None = None

    def send(self, data: bytes) -> None:
        """Write one frame (OSError when the worker is gone)."""
        view = memoryview(HEADER.pack(len(data)) + data)
        while view:
            view = view[os.write(self.to_worker, view) :]

    def take(self) -> list[bytes] | None:
        """The frames completed by one read of the worker's pipe, or None at its end."""
        have = len(self.received)
        need = HEADER.unpack_from(self.received)[0] + HEADER.size - have if have >= HEADER.size else 0
        chunk = os.read(self.from_worker, max(need, 1 << 16))
        if not chunk:
            return None
        self.received += chunk
        frames = []
        while len(self.received) >= HEADER.size:
            end = HEADER.size + HEADER.unpack_from(self.received)[0]
            if len(self.received) < end:
                break
            frames.append(bytes(self.received[HEADER.size : end]))
            del self.received[:end]
        return frames

    def kill(self) -> None:
        with contextlib.suppress(ProcessLookupError):
            os.kill(self.pid, signal.SIGKILL)

    def wait(self) -> int:
        if self.returncode is None:
            if self.proc is not None:
                self.returncode = self.proc.wait()
            else:
                self.returncode = os.waitstatus_to_exitcode(os.waitpid(self.pid, 0)[1])
        return self.returncode

    def close(self) -> None:
        for fd in (self.to_worker, self.from_worker):
            with contextlib.suppress(OSError):
                os.close(fd)


class Workers:
    """``jobs`` worker processes running ``target`` ("module:function") on pickled items.

    start  "fork", "spawn" (a fresh interpreter) or None: fork where :func:`can_fork` says it is
           safe, else spawn
    """

    def __init__(self, jobs: int, target: str, start: str | None = None):
        if start is not None and start not in STARTS:
            raise OptionError(f"start: expected one of {', '.join(STARTS)} or None, got {start!r}")
        self.jobs, self.target, self.start = jobs, target, start
        self._workers: list[_Worker] = []
        self._selector = selectors.DefaultSelector()
        self._events: deque = deque()

    def __enter__(self) -> Workers:
        try:
            for _ in range(self.jobs):
                self._start(solo=False)
        except BaseException:
            self.__exit__(None, None, None)
            raise
        return self

    def __exit__(self, exc_type, exc, tb) -> None:
        """Kill the workers: idle once every item has its reply (the reply is sent after the
        item's work is done), and to be stopped at once on an exception or interrupt."""
        for w in self._workers:
            w.kill()
        for w in self._workers:
            w.wait()
            w.close()
        self._workers.clear()
        self._selector.close()

    def _start(self, solo: bool) -> _Worker:
        """A new worker, ignoring SIGINT from its first instruction (inherited from here when this
        is the main thread, else set by BOOT)."""
        main = threading.current_thread() is threading.main_thread()
        handler = signal.getsignal(signal.SIGINT) if main else None
        fork = self.start == "fork" or (self.start is None and can_fork())
        to_worker, from_worker = os.pipe(), os.pipe()  # (read, write) each
        if handler is not None:
            signal.signal(signal.SIGINT, signal.SIG_IGN)
        try:
            if fork:
                pid, proc = self._fork(to_worker[0], from_worker[1]), None
            else:
                proc = subprocess.Popen([sys.executable, "-c", BOOT], stdin=to_worker[0], stdout=from_worker[1])
                pid = proc.pid
        except BaseException:
            for fd in (*to_worker, *from_worker):
                os.close(fd)
            raise
        finally:
            if handler is not None:
                signal.signal(signal.SIGINT, handler)
        os.close(to_worker[0])
        os.close(from_worker[1])
        w = _Worker(pid, to_worker[1], from_worker[0], proc, solo)
        self._workers.append(w)
        self._selector.register(w.from_worker, selectors.EVENT_READ, w)
        if proc is not None:
            w.send(pickle.dumps((list(sys.path), self.target)))
        return w

    def _fork(self, inbox: int, outbox: int) -> int:
        """Fork a worker serving the target on the pipes ``inbox`` and ``outbox``; its process id."""
        for stream in (sys.stdout, sys.stderr):  # or the child would write their buffers again
            with contextlib.suppress(Exception):
                stream.flush()
        with warnings.catch_warnings():  # Python 3.12+ warns of native threads, e.g. OpenBLAS's
            warnings.simplefilter("ignore", DeprecationWarning)
            pid = os.fork()
        if pid:
            return pid
        code = 1
        try:  # the worker
            signal.signal(signal.SIGINT, signal.SIG_IGN)  # already ignored when forked from the main thread
            _release_all_but(inbox, outbox)
            os.dup2(2, 1)  # what the target prints goes to stderr
            serve(self.target, os.fdopen(inbox, "rb"), os.fdopen(outbox, "wb"))
            code = 0
        except BaseException:
            traceback.print_exc()
        finally:
            os._exit(code)

    def _next_event(self):
        """(worker, message) of the next frame any worker sent, or (worker, None) at its end."""
        while not self._events:
            for selected, _ in self._selector.select(timeout=0.25):  # a timeout keeps the wait interruptible
                w = selected.data
                frames = w.take()
                if frames is None:
                    self._selector.unregister(w.from_worker)
                    self._events.append((w, None))
                    continue
                self._events.extend((w, _message(frame)) for frame in frames)
        return self._events.popleft()

    def _send(self, w: _Worker, key, payload: bytes) -> None:
        w.queued.append(key)
        try:
            w.send(pickle.dumps((key, payload), protocol=pickle.HIGHEST_PROTOCOL))
        except OSError:  # the worker died; its end of the pipe tells
            pass

    def _feed(self, todo: deque, retry: deque, payloads: dict) -> None:
        for w in self._workers:
            if w.solo:
                if not w.queued and retry:
                    self._send(w, (key := retry.popleft()), payloads[key])
                continue
            while todo and len(w.queued) < DEPTH:
                self._send(w, (key := todo.popleft()), payloads[key])

    def map(self, items: dict):
        """Yield (key, status, value) once for every item of ``items`` ({key: item}), in any order."""
        payloads = {}
        for key, item in items.items():
            try:
                payloads[key] = pickle.dumps(item, protocol=pickle.HIGHEST_PROTOCOL)
            except Exception as exc:
                yield key, "error", f"cannot be sent to a worker process: {_describe(exc)}"
        todo = deque(sorted(payloads, key=lambda k: -len(payloads[k])))
        retry: deque = deque()
        tries: dict = {}
        left = len(payloads)
        while left:
            self._feed(todo, retry, payloads)
            w, message = self._next_event()
            if message is None:
                self._workers.remove(w)
                w.wait()
                w.close()
                if not w.ready:
                    how = "forked from this process" if w.proc is None else f"command {sys.executable} -c ..."
                    raise WorkerStartError(
                        f"worker process: expected it to start, got exit code {w.returncode} before it "
                        f"was ready (its error is printed above; {how})"
                    )
                if w.queued:
                    culprit = w.queued.popleft()
                    todo.extendleft(reversed(w.queued))
                    tries[culprit] = tries.get(culprit, 0) + 1
                    if tries[culprit] == 1:
                        retry.append(culprit)
                    else:
                        left -= 1
                        yield culprit, "crashed", None
                self._start(solo=bool(retry))
            elif message[0] == "ready":
                w.ready = True
            else:
                key, status, value = message
                w.queued.popleft()
                w.solo = w.solo and bool(retry)
                left -= 1
                yield key, status, value


def _message(frame: bytes) -> tuple:
    """A frame of a worker: ("ready",) or (key, status, value), its value unpickled."""
    message = pickle.loads(frame)
    if len(message) == 3:
        key, status, data = message
        try:
            message = (key, status, pickle.loads(data))
        except Exception as exc:
            message = (key, "error", f"its result cannot be read back from a worker process: {_describe(exc)}")
    return message
