"""A rosbags typestore with ROS 2 Jazzy's types and the ethd_msgs definitions."""

from __future__ import annotations

from functools import lru_cache
from pathlib import Path

from rosbags.typesys import Stores, get_types_from_msg, get_typestore
from rosbags.typesys.store import Typestore

from ethd_device.paths import package_data

ETHD_MSGS = ('SceneObject', 'ProximityScan', 'FingerState', 'ContactState', 'ControllerState',
             'FingerTruth')


def msg_dir() -> Path:
    """Directory of the ethd_msgs .msg files (installed share, else the source tree)."""
    source = Path(__file__).resolve().parents[2] / 'ethd_msgs' / 'msg'
    return package_data('ethd_msgs', 'msg', source)


@lru_cache(maxsize=1)
def typestore() -> Typestore:
    """The Jazzy typestore with ethd_msgs registered."""
    store = get_typestore(Stores.ROS2_JAZZY)
    types = {}
    for name in ETHD_MSGS:
        text = (msg_dir() / f'{name}.msg').read_text()
        types.update(get_types_from_msg(text, f'ethd_msgs/msg/{name}'))
    store.register(types)
    return store


def warm(typename: str) -> None:
    """
    Generate the (de)serializers of ``typename`` and of its fields' types now.

    rosbags generates them on a type's first use: 10-120 ms (``ControllerState``: 116 ms here).
    A node that meets that cost on its first message starts the real-time chain late (its first
    outputs come tens of milliseconds after their inputs); a node warms each of its types while
    it starts instead.
    """
    typestore().get_msgdef(typename)
