"""
The ``canopen`` backend: the device file's two CiA 402 drives, their SYNC the graph's clock.

The node's side of :class:`ethd_drive.canopen_master.CanopenMaster`: it connects and
configures the drives, enables them when the graph is ready, and runs the SYNC cycle on a
thread of its own (SCHED_FIFO with the node's ``loop_priority``, as the sim's loop).
"""

from __future__ import annotations

import statistics
from typing import Any

from ethd_drive.backend import Hooks
from ethd_drive.canopen_master import CanopenMaster
from ethd_drive.device_file import DeviceFile
from ethd_ros.params import NodeParams, Param

PARAMS = [
    Param('bus_port', 0, "canopen backend: the udp_loopback port (0: the device file's); "
          'ethd up gives each ROS domain its own', lo=0, hi=65535, read_only=True),
    Param('connect_timeout', 30.0, 's, canopen backend: how long to wait for the drives to '
          'answer at start-up', lo=0.1, hi=120.0, read_only=True),
]


def m_reactions(status: dict[str, str]) -> str:
    """The reaction times of a status, 'emcy 1.2 ms, ...' ('none')."""
    out = [f"{k[len('reaction_'):-3]} {v} ms" for k, v in status.items()
           if k.startswith('reaction_')]
    return ', '.join(out) or 'none'


class CanopenBackend:
    """CiA 402 drives over CANopen (see the module's text)."""

    def __init__(self, node: Any, params: NodeParams, device: DeviceFile, hooks: Hooks
                 ) -> None:
        """Connect to the bus and configure the drives (raises DriveError if they fail)."""
        self.hooks = hooks
        self.log = node.get_logger().info
        self.master = CanopenMaster(device, params['bus_port'], node.get_logger().warning)
        self.master.connect(params['connect_timeout'])
        node.get_logger().info(
            f'canopen: {len(self.master.links)} drives on {device.interface} {device.channel} '
            f'configured (CST, RPDO 1: 0x6040+0x6071, TPDO 1: 0x6041+0x6064, TPDO 2: '
            f'0x606C+0x6077, SYNC every {device.sync_period * 1e3:g} ms)')

    def start(self) -> None:
        """Enable both drives, start the SYNC cycle."""
        self.master.enable()
        self.master.start(self.hooks.decide, self.hooks.publish)

    def status(self) -> dict[str, str]:
        """The drives' states, faults, the bus round trip, the cycle's losses."""
        m = self.master
        out = {'cycles': str(m.cycles), 'tpdo_missed': str(m.missed),
               'periods_lost': str(m.overruns), 'stopped': m.stopped_reason or 'no'}
        if m.rtt:
            rtt = sorted(m.rtt[-1000:])
            out['sync_to_tpdo_p50_ms'] = f'{statistics.median(rtt) * 1e3:.3f}'
            out['sync_to_tpdo_p99_ms'] = f'{rtt[int(0.99 * (len(rtt) - 1))] * 1e3:.3f}'
        for link in m.links:
            n = link.joint.name
            out[f'{n}_state'] = link.state
            out[f'{n}_error_code'] = f'0x{link.error_code:04X}'
            out[f'{n}_fault'] = link.fault or link.comm_fault or 'none'
        for what, s in m.reaction.items():
            out[f'reaction_{what.replace(" ", "_")}_ms'] = f'{s * 1e3:.2f}'
        return out

    def close(self) -> None:
        """Quick stop and disable the drives, release the bus; the cycle's summary."""
        self.master.close()
        st = self.status()
        self.log(f"canopen: {st['cycles']} SYNCs, {st['tpdo_missed']} without all their TPDOs, "
                 f"{st['periods_lost']} periods lost; SYNC -> last TPDO p50 "
                 f"{st.get('sync_to_tpdo_p50_ms', '-')} ms, p99 "
                 f"{st.get('sync_to_tpdo_p99_ms', '-')} ms; reactions {m_reactions(st)}")
