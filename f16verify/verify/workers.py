"""Worker processes of parallel runs (cases, campaign members, the worst-case search).

Three rules, so that an interrupt or a kill never leaves work running:

* a worker ignores SIGINT (a Ctrl-C in a terminal reaches the whole process group: the parent
  alone decides what happens, no worker prints a ``KeyboardInterrupt`` traceback) and takes
  SIGTERM with its default action (the parent's own SIGTERM handler is not inherited);
* a worker dies with its parent, whatever signal killed the parent (SIGKILL included): on
  Linux ``prctl(PR_SET_PDEATHSIG, SIGKILL)``, elsewhere a thread that watches ``os.getppid()``;
* on an exception in the parent (``KeyboardInterrupt`` above all), :func:`worker_pool` cancels
  the queued work and terminates the workers at once instead of waiting for them.
"""
from __future__ import annotations

import ctypes
import os
import signal
import sys
import threading
import time
from collections.abc import Iterator
from concurrent.futures import ProcessPoolExecutor
from contextlib import contextmanager

from ..processes import alive as _alive

PR_SET_PDEATHSIG = 1  # linux/prctl.h
WATCH_INTERVAL = 0.5  # [s] how often the fallback thread looks at the parent
STOP_GRACE = 1.0  # [s] a terminated worker's time to end before it is killed



def _watch_parent(ppid: int, owner: int) -> None:
    """End this process as soon as its parent ``ppid`` is gone (it is re-parented) or ``owner`` ended."""
    while os.getppid() == ppid and _alive(owner):
        time.sleep(WATCH_INTERVAL)
    os._exit(1)


def die_with_parent(owner: int) -> str:
    """Make this process end when its parent ends; returns how: ``"prctl"`` or ``"watch"``.

    ``owner`` is the pid of the process that made the pool: the parent itself (start method fork),
    or the parent of a fork server (which ends with its owner, and so its children with it).
    """
    ppid = os.getppid()
    if sys.platform.startswith("linux"):
        try:
            libc = ctypes.CDLL(None, use_errno=True)
            ok = libc.prctl(PR_SET_PDEATHSIG, int(signal.SIGKILL), 0, 0, 0) == 0
        except (OSError, AttributeError):
            ok = False
        if ok:
            if os.getppid() != ppid or not _alive(owner):  # the parent died before the request took effect
                os._exit(1)
            return "prctl"
    threading.Thread(target=_watch_parent, args=(ppid, owner), name="f16verify-parent-watch", daemon=True).start()
    return "watch"


def init_worker(owner: int) -> None:
    """The initializer of every worker process (see the module docstring); ``owner``: the pool's process."""
    signal.signal(signal.SIGINT, signal.SIG_IGN)
    signal.signal(signal.SIGTERM, signal.SIG_DFL)
    die_with_parent(owner)
    one_kernel_thread()


def one_kernel_thread() -> None:
    """Parallel kernels (a campaign's batch) of this process run on one thread: the pool's processes
    share the cores already, and two workers with a thread per core each slowed a campaign down
    twofold (measured, S5-5: 2.9 -> 6.7 s)."""
    from .._jit import NO_JIT

    if not NO_JIT:
        import numba

        numba.set_num_threads(1)


def stop_pool(pool: ProcessPoolExecutor, grace: float = STOP_GRACE) -> None:
    """Cancel the queued work of ``pool`` and end its workers now (SIGTERM, SIGKILL after ``grace`` s)."""
    processes = list((getattr(pool, "_processes", None) or {}).values())  # no public accessor in 3.11-3.13
    pool.shutdown(wait=False, cancel_futures=True)
    for p in processes:
        if p.is_alive():
            p.terminate()
    deadline = time.monotonic() + grace
    for p in processes:
        p.join(max(0.0, deadline - time.monotonic()))
        if p.is_alive():
            p.kill()
            p.join(grace)


@contextmanager
def worker_pool(jobs: int) -> Iterator[ProcessPoolExecutor]:
    """A process pool of ``jobs`` workers set up by :func:`init_worker`.

    On a normal exit it waits for its work like ``with ProcessPoolExecutor()``; when the body raises
    (``KeyboardInterrupt`` included) the pool is stopped at once (:func:`stop_pool`) and the
    exception goes on.
    """
    pool = ProcessPoolExecutor(max_workers=jobs, initializer=init_worker, initargs=(os.getpid(),))
    try:
        yield pool
    except BaseException:
        stop_pool(pool)
        raise
    pool.shutdown(wait=True)
