"""Errors of the bag tools."""

from __future__ import annotations

from pathlib import Path

from ethd_device.errors import EthdError


class BagError(EthdError):
    """A bag cannot be read or lacks what is needed; the message says which."""


def bag_error(path: str | Path, what: str, exc: Exception) -> BagError:
    """
    A one-line error naming the bag, what is wrong, and rosbags' first line about it.

    :param what: what is wrong, e.g. 'truncated or corrupted'.
    :param exc: the exception rosbags raised.
    :return: the error to raise.
    """
    detail = str(exc).splitlines()[0] if str(exc) else 'no detail'
    return BagError(f'{path}: {what} ({type(exc).__name__}: {detail})')
