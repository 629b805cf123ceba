"""Local worker processes that end with their parent and stop at once when told (the pools of
bifurcation, sweep and reproduce).

``WorkerPool`` is a concurrent.futures.ProcessPoolExecutor whose workers

* ignore SIGINT: Ctrl-C reaches the whole foreground process group, and only the parent acts on
  it (one line, exit code 130), instead of a traceback from every worker;
* end when the parent ends, however it ends (SIGTERM, SIGKILL, a crash): on Linux the kernel sends
  them SIGKILL when it dies (prctl PR_SET_PDEATHSIG), and everywhere a watchdog thread ends a
  worker whose parent is gone (checked every WATCHDOG_S seconds);
* are stopped, not waited for, when the ``with`` block is left by an exception (a failed task,
  Ctrl-C, SIGTERM): queued tasks are cancelled, every worker gets SIGTERM, then SIGKILL after
  limits.WORKER_STOP_TIMEOUT_S, and is reaped; the parent never joins an idle worker forever.
  Leaving it normally waits for the tasks, as the executor does. A worker that dies under a task
  (the kernel's out-of-memory killer, a signal) ends the block with a one-line SimulationError,
  not the executor's BrokenProcessPool.
"""

from __future__ import annotations

import concurrent.futures as cf
import contextlib
import ctypes
import os
import signal
import sys
import threading
import time
from collections.abc import Callable
from types import TracebackType
from typing import Any

from .errors import SimulationError
from .limits import WORKER_STOP_TIMEOUT_S

WATCHDOG_S = 1.0
_PR_SET_PDEATHSIG = 1  # linux/prctl.h
# glibc mallopt parameters (malloc.h) and the values keep_freed_memory sets
_M_TRIM_THRESHOLD, _M_TOP_PAD, _M_MMAP_THRESHOLD = -1, -2, -3
MMAP_THRESHOLD = 32 * 2**20  # glibc's largest on 64-bit: arrays up to this size come from the heap
TRIM_THRESHOLD = 512 * 2**20  # freed heap memory kept for reuse up to this much
TOP_PAD = 64 * 2**20  # the heap grows by at least this much at a time


def keep_freed_memory() -> bool:
    """Let glibc keep freed memory for reuse instead of giving it back to the system at once.

    The heavy jobs allocate and free the same large arrays (saved states, mesh histories: 1-15 MB
    each) at every operating point; by default glibc maps each one afresh and unmaps it when freed,
    so every point pays the page faults of its arrays again (on this project's 2-core virtual
    machine about 5 us per 4 KiB page: 7-12 % of a bifurcation's CPU time, benchmarks/README.md).
    With arrays up to MMAP_THRESHOLD taken from the heap and up to TRIM_THRESHOLD of freed heap
    kept, they are reused. Set in the worker processes and by the command-line tool (the process
    then keeps up to TRIM_THRESHOLD more resident than it uses); a library caller's own process is
    left alone. Returns whether the settings took (False off glibc)."""
    if not sys.platform.startswith("linux"):
        return False
    try:
        libc = ctypes.CDLL(None)
        mallopt = libc.mallopt
    except (OSError, AttributeError):
        return False
    return all(bool(mallopt(param, value)) for param, value in (
        (_M_MMAP_THRESHOLD, MMAP_THRESHOLD), (_M_TRIM_THRESHOLD, TRIM_THRESHOLD), (_M_TOP_PAD, TOP_PAD)))


def _watch(parent: int) -> None:
    while True:
        time.sleep(WATCHDOG_S)
        if os.getppid() != parent:
            os._exit(1)


def _init_worker(parent: int) -> None:
    """The initializer of every worker (see the module docstring)."""
    signal.signal(signal.SIGINT, signal.SIG_IGN)
    signal.signal(signal.SIGTERM, signal.SIG_DFL)  # not the parent's handler, inherited through fork
    if sys.platform.startswith("linux"):
        with contextlib.suppress(OSError, AttributeError):
            ctypes.CDLL(None, use_errno=True).prctl(_PR_SET_PDEATHSIG, signal.SIGKILL, 0, 0, 0)
    if os.getppid() != parent:  # the parent died before the request took effect
        os._exit(1)
    keep_freed_memory()
    threading.Thread(target=_watch, args=(parent,), daemon=True, name="epicycle-parent-watchdog").start()


class WorkerPool:
    """A process pool for ``with`` blocks (module docstring); submit() as the executor's."""

    def __init__(self, max_workers: int) -> None:
        self._pool = cf.ProcessPoolExecutor(max_workers=max_workers, initializer=_init_worker,
                                            initargs=(os.getpid(),))

    def submit(self, fn: Callable[..., Any], /, *args: Any, **kwargs: Any) -> cf.Future:
        return self._pool.submit(fn, *args, **kwargs)

    def cancel_queued(self) -> None:
        """Cancel every task not yet started; the running ones go on."""
        self._pool.shutdown(wait=False, cancel_futures=True)

    def stop(self) -> None:
        """Cancel what is queued and end every worker now (SIGTERM, then SIGKILL), reaping them."""
        try:
            previous = signal.signal(signal.SIGINT, signal.SIG_IGN)  # a second Ctrl-C cannot cut this short
        except ValueError:  # not the main thread
            previous = None
        try:
            procs = list((getattr(self._pool, "_processes", None) or {}).values())
            self._pool.shutdown(wait=False, cancel_futures=True)
            for p in procs:
                with contextlib.suppress(Exception):
                    p.terminate()
            deadline = time.monotonic() + WORKER_STOP_TIMEOUT_S
            for p in procs:
                with contextlib.suppress(Exception):
                    p.join(max(0.0, deadline - time.monotonic()))
            for p in procs:
                with contextlib.suppress(Exception):
                    if p.is_alive():
                        p.kill()
                        p.join(1.0)
        finally:
            if previous is not None:
                signal.signal(signal.SIGINT, previous)

    def __enter__(self) -> WorkerPool:
        return self

    def __exit__(self, kind: type[BaseException] | None, value: BaseException | None,
                 tb: TracebackType | None) -> None:
        if kind is None:
            self._pool.shutdown(wait=True)
            return
        self.stop()
        if issubclass(kind, cf.process.BrokenProcessPool):
            raise SimulationError("a worker process ended abruptly (killed by a signal, or by the system for "
                                  "lack of memory)") from None
