"""The sweeps' process pool: results in order, errors raised, a killed worker never hangs it."""

from __future__ import annotations

import multiprocessing as mp
import os
import signal
import threading
import time

import pytest

from ethd_analysis.pool import check_workers, run_pool
from ethd_device.errors import ConfigError, EthdError


def _square_slowly(x: int) -> int:
    time.sleep(0.05 * (x % 3))
    return x * x


def _fail_on_three(x: int) -> int:
    if x == 3:
        raise ValueError('three')
    return x


def _sleep(x: float) -> float:
    time.sleep(x)
    return x


def test_results_in_item_order_with_progress():
    done = []
    assert run_pool(_square_slowly, list(range(7)), 2, done.append) == [
        x * x for x in range(7)]
    assert done == [1] * 7
    assert run_pool(_square_slowly, [], 2) == []
    assert not mp.active_children()


def test_a_workers_exception_is_raised_and_the_workers_are_gone():
    with pytest.raises(ValueError, match='three'):
        run_pool(_fail_on_three, list(range(6)), 2)
    assert not mp.active_children()


@pytest.mark.parametrize('workers', [0, -3, True, 1.5])
def test_bad_worker_counts_refused(workers):
    with pytest.raises(ConfigError, match='--workers'):
        check_workers(workers)
    assert check_workers(None) == (os.cpu_count() or 1)


def test_a_worker_killed_mid_run_does_not_hang_the_parent():
    def kill_one():
        time.sleep(0.5)
        kids = mp.active_children()
        if kids:
            os.kill(kids[0].pid, signal.SIGKILL)
    killer = threading.Thread(target=kill_one)
    killer.start()
    t0 = time.monotonic()
    with pytest.raises(EthdError, match='worker process died'):
        run_pool(_sleep, [0.3] * 20, 2)
    killer.join()
    assert time.monotonic() - t0 < 10.0
    assert not mp.active_children()
