"""
A process pool that stops on a signal: the sweeps' workers.

Each worker is a :class:`multiprocessing.Process` with a pipe of its own and no lock shared
with the others, so that a worker killed at any moment (a terminal's Ctrl-C or ``timeout``'s
SIGTERM reach the whole process group) can never leave the parent waiting. Workers ignore
SIGINT and die on SIGTERM; the parent alone decides: on KeyboardInterrupt (SIGINT, or SIGTERM
as ``ethd`` maps it) it stops every worker within :data:`STOP_WAIT` s and raises
:class:`PoolInterrupted` with the results finished so far. Pure module: no rclpy.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
import multiprocessing as mp
from multiprocessing.connection import Connection, wait
import os
import signal
from typing import Any

from ethd_device.errors import ConfigError, EthdError

#: s a stopped worker gets to exit after SIGTERM before SIGKILL
STOP_WAIT = 2.0
_SIGNALS = {signal.SIGINT, signal.SIGTERM}


class PoolInterrupted(KeyboardInterrupt):
    """The pool stopped on a signal; ``done`` maps item index to the finished result."""

    def __init__(self, done: dict[int, Any], total: int) -> None:
        """:param done: index -> result of the finished items. :param total: items asked."""
        super().__init__(f'{len(done)} of {total} runs finished')
        self.done = done
        self.total = total


def check_workers(workers: int | None) -> int:
    """
    The number of worker processes: ``workers``, or os.cpu_count() for None.

    :raises ConfigError: ``workers`` < 1.
    """
    if workers is None:
        return os.cpu_count() or 1
    if isinstance(workers, bool) or not isinstance(workers, int) or workers < 1:
        raise ConfigError(f'--workers {workers}: expected a number of processes >= 1')
    return workers


def _serve(conn: Connection, fn: Callable[[Any], Any]) -> None:
    """A worker: run ``fn`` on each (index, item) received; send (index, ok, value) back."""
    signal.signal(signal.SIGINT, signal.SIG_IGN)     # the parent decides on Ctrl-C
    signal.signal(signal.SIGTERM, signal.SIG_DFL)    # stopped: gone at once
    signal.pthread_sigmask(signal.SIG_UNBLOCK, _SIGNALS)
    while True:
        try:
            job = conn.recv()
        except (EOFError, OSError):   # the parent is gone
            return
        if job is None:
            return
        i, item = job
        try:
            reply = (i, True, fn(item))
        except Exception as exc:  # noqa: BLE001 - handed to the parent, raised there
            reply = (i, False, exc)
        try:
            conn.send(reply)
        except (TypeError, AttributeError, ValueError):  # an exception that does not pickle
            conn.send((i, False, EthdError(f'{type(reply[2]).__name__}: {reply[2]}')))
        except OSError:
            return


def _start(n: int, fn: Callable[[Any], Any]) -> list[tuple[mp.Process, Connection]]:
    """Start ``n`` workers; signals are blocked meanwhile so each starts with its own."""
    ctx = mp.get_context()
    old = signal.pthread_sigmask(signal.SIG_BLOCK, _SIGNALS)
    workers = []
    try:
        for _ in range(n):
            ours, theirs = ctx.Pipe()
            p = ctx.Process(target=_serve, args=(theirs, fn), daemon=True)
            p.start()
            theirs.close()
            workers.append((p, ours))
    finally:
        signal.pthread_sigmask(signal.SIG_SETMASK, old)
    return workers


def _stop(workers: list[tuple[mp.Process, Connection]]) -> None:
    """Stop every worker (SIGTERM, then SIGKILL after :data:`STOP_WAIT` s) and reap it."""
    for p, conn in workers:
        if p.is_alive():
            p.terminate()
        conn.close()
    for p, _ in workers:
        p.join(STOP_WAIT)
        if p.is_alive():
            p.kill()
            p.join(STOP_WAIT)


def run_pool(fn: Callable[[Any], Any], items: Sequence[Any], workers: int | None = None,
             progress: Callable[[int], None] | None = None,
             on_result: Callable[[int, Any], None] | None = None) -> list[Any]:
    """
    ``fn`` on every item in worker processes; the results in item order.

    :param fn: a top-level function (picklable).
    :param workers: processes (None: os.cpu_count()), at most one per item.
    :param progress: called with 1 after each finished item.
    :param on_result: called with (index, result) as each item finishes (before ``progress``).
    :raises ConfigError: ``workers`` < 1.
    :raises PoolInterrupted: a signal (KeyboardInterrupt) stopped it; the workers are gone.
    :raises Exception: the first exception of ``fn``, re-raised here (the workers are gone).
    """
    n = min(check_workers(workers), len(items))
    done: dict[int, Any] = {}
    if n == 0:
        return []
    pending = iter(enumerate(items))
    pool = _start(n, fn)
    idle = [conn for _, conn in pool]
    busy: dict[Connection, mp.Process] = {}
    procs = {conn: p for p, conn in pool}
    try:
        while True:
            while idle:
                job = next(pending, None)
                if job is None:
                    break
                conn = idle.pop()
                conn.send(job)
                busy[conn] = procs[conn]
            if not busy:
                break
            for conn in wait(list(busy), timeout=0.5):
                try:
                    i, ok, value = conn.recv()
                except (EOFError, OSError):
                    p = busy[conn]
                    p.join(STOP_WAIT)
                    raise EthdError(f'a worker process died (exit code {p.exitcode})'
                                    ) from None
                if not ok:
                    raise value
                done[i] = value
                del busy[conn]
                idle.append(conn)
                if on_result is not None:
                    on_result(i, value)
                if progress is not None:
                    progress(1)
    except KeyboardInterrupt:
        # a second Ctrl-C must not abandon the workers
        old = {sig: signal.signal(sig, signal.SIG_IGN) for sig in _SIGNALS}
        _stop(pool)
        for sig, handler in old.items():
            signal.signal(sig, handler)
        raise PoolInterrupted(done, len(items)) from None
    finally:
        _stop(pool)
    return [done[i] for i in range(len(items))]
