"""Helpers of the tests that start ``ethd`` commands as processes of their own."""

import os
from pathlib import Path
import time

import pytest


def group_alive(pgid: int) -> bool:
    """True while a process of group ``pgid`` runs."""
    try:
        os.killpg(pgid, 0)
    except ProcessLookupError:
        return False
    return True


def unwritable(tmp_path: Path, name: str) -> Path:
    """A path nothing can be written to (under /sys as root, who writes through file modes)."""
    if os.geteuid() == 0:
        if not Path('/sys').is_dir():
            pytest.skip('no /sys to stand for a read-only file system')
        return Path('/sys') / name
    ro = tmp_path / 'ro'
    ro.mkdir()
    ro.chmod(0o555)
    return ro / 'out'


def wait_until(pred, seconds: float) -> bool:
    """Ask ``pred()`` every 10 ms for up to ``seconds``; whether it held."""
    end = time.monotonic() + seconds
    while time.monotonic() < end:
        if pred():
            return True
        time.sleep(0.01)
    return False
