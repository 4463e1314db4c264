"""
A grid of runs on an existing Dask cluster (``ethd sweep --scheduler tcp://HOST:PORT``).

The runs go to the cluster's scheduler as one task each (``Client.map``); their results come
back as they finish (``as_completed``), each handed to ``on_result`` at once, so that a sweep
stopped half-way keeps what is done. A worker lost mid-run loses only the runs it held: the
scheduler runs them again on another worker (up to its ``allowed-failures``, 3 by default,
then the run fails with ``KilledWorker``). The cluster is not ours: it is left running; on a
signal the sweep's tasks are cancelled and the client closes. The workers need this
environment (the same packages, the workspace installed). Pure module: no rclpy.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from typing import Any
import uuid

from ethd_device.errors import ConfigError, EthdError

#: s to wait for the scheduler to answer
CONNECT_TIMEOUT = 10.0


def _client(address: str) -> Any:
    """A client of the scheduler at ``address``; raises ConfigError naming it if none."""
    if not isinstance(address, str) or '://' not in address:
        raise ConfigError(f'--scheduler {address!r}: expected an address like '
                          'tcp://HOST:PORT')
    from distributed import Client
    try:
        return Client(address, timeout=CONNECT_TIMEOUT, set_as_default=False)
    except (OSError, TimeoutError) as exc:
        raise ConfigError(f'--scheduler {address}: no Dask scheduler answered within '
                          f'{CONNECT_TIMEOUT:g} s ({exc})') from None


def cluster_threads(address: str) -> int:
    """
    The worker threads of the cluster at ``address`` (what runs at once).

    :raises ConfigError: no scheduler answers, or it has no worker.
    """
    client = _client(address)
    try:
        n = sum(client.nthreads().values())
    finally:
        client.close()
    if n < 1:
        raise ConfigError(f'--scheduler {address}: the cluster has no worker (start one: '
                          f'dask worker {address} --nthreads 1)')
    return n


def run_on_cluster(fn: Callable[[Any], Any], items: Sequence[Any], address: str,
                   on_result: Callable[[int, Any], None]) -> None:
    """
    ``fn`` on every item on the cluster at ``address``; ``on_result(i, value)`` as each ends.

    :param fn: a top-level function (the workers import it).
    :param on_result: called in this process, in the order the runs finish.
    :raises ConfigError: no scheduler answers at ``address``.
    :raises KeyboardInterrupt: a signal: the sweep's tasks are cancelled, the client closed.
    :raises Exception: the first run that failed (its exception, raised on the worker), or
        :class:`~ethd_device.errors.EthdError` for a run whose workers kept dying.
    """
    if not items:
        return
    from distributed import as_completed
    client = _client(address)
    tag = uuid.uuid4().hex[:12]
    futures = []
    try:
        futures = client.map(fn, list(items), key=[f'ethd-run-{tag}-{i}'
                                                    for i in range(len(items))], pure=False)
        index = {f.key: i for i, f in enumerate(futures)}
        for fut in as_completed(futures, loop=client.loop):
            if fut.status != 'finished':
                exc = fut.exception()
                if type(exc).__name__ == 'KilledWorker':
                    raise EthdError(f'run {index[fut.key]}: its worker died each time it ran '
                                    f'({exc})') from None
                raise exc
            on_result(index[fut.key], fut.result())
            fut.release()
    finally:
        left = [f for f in futures if not f.done()]
        if left:  # stopped early: the scheduler forgets the sweep's runs (it answers first)
            client.cancel(left)
        client.close()


def map_on_cluster(fn: Callable[[Any], Any], items: Sequence[Any], address: str,
                   progress: Callable[[int], None] | None = None) -> list[Any]:
    """
    :func:`run_on_cluster` collected: the results in item order, as ``run_pool`` gives them.

    :param progress: called with 1 after each finished item.
    :raises PoolInterrupted: a signal stopped it; with the items finished so far.
    """
    from ethd_analysis.pool import PoolInterrupted
    done: dict[int, Any] = {}

    def finished(i: int, value: Any) -> None:
        done[i] = value
        if progress is not None:
            progress(1)
    try:
        run_on_cluster(fn, items, address, finished)
    except KeyboardInterrupt:
        raise PoolInterrupted(done, len(items)) from None
    return [done[i] for i in range(len(items))]
