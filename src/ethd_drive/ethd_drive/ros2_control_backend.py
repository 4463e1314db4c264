"""
The ``ros2_control`` backend: motors already behind ros2_control's controller manager.

Reads the joint states of a ``joint_state_broadcaster`` (parameter ``broadcaster_topic``,
default ``/joint_state_broadcaster/joint_states``: the broadcaster with ``use_local_topics:
true``, so that its topic is not the graph's ``joint_states``) and writes effort commands to a
``forward_command_controller`` (``effort_controllers/JointGroupEffortController`` is one) as
std_msgs/Float64MultiArray on ``/<controller>/commands``, one value per joint in the order of
``command_joints`` (the controller's ``joints`` parameter). ``hardware_joints`` names the
hardware's joints for the device's joint1 and joint2 (the broadcaster's names, matched by
name, not position).

Each broadcaster message is a cycle: it is republished on ``joint_states`` with the device's
joint names, its own stamp (the hardware's read) and as effort the set-point forwarded last
before it came (what the controller manager wrote in the cycle that ended); positions and
velocities as the hardware interface gives them, in rad and rad/s. A torque command is
forwarded at once, checked by the same gate as the canopen backend's (limits, calibration: the
device file's ``joint_limits`` and ``torque_limit``; a ros2_control device counts as
calibrated, its angles are the hardware interface's). A forward_command_controller holds its
last command for ever, so when the commands go stale (``torque_timeout``) the node sends zeros,
every ``torque_timeout / 2`` while they stay stale, and zeros when it stops. If the node is
killed the controller still holds the last command: give the hardware interface a watchdog of
its own.
"""

from __future__ import annotations

import math
import time
from typing import Any

from rclpy.qos import QoSProfile, ReliabilityPolicy
from sensor_msgs.msg import JointState
from std_msgs.msg import Float64MultiArray

from ethd_device.joints import JOINT_NAMES, by_name
from ethd_drive.backend import Hooks, Sample
from ethd_drive.device_file import DeviceFile
from ethd_ros.params import NodeParams, Param
from ethd_ros.qos import stream_qos
from ethd_ros.stamps import to_ns
from ethd_ros.wire import subscribe

PARAMS = [
    Param('controller', 'effort_controller', 'ros2_control backend: the '
          'forward_command_controller whose /<controller>/commands take the efforts',
          read_only=True),
    Param('command_joints', list(JOINT_NAMES), "ros2_control backend: the controller's joints "
          "in its order (the hardware's names)", length=2, read_only=True),
    Param('hardware_joints', list(JOINT_NAMES), "ros2_control backend: the hardware's names of "
          'joint1 and joint2', length=2, read_only=True),
    Param('broadcaster_topic', '/joint_state_broadcaster/joint_states', 'ros2_control '
          "backend: the joint_state_broadcaster's joint states", read_only=True),
]


class Ros2ControlBackend:
    """Joint states from a broadcaster, efforts to a forward_command_controller."""

    def __init__(self, node: Any, params: NodeParams, device: DeviceFile, hooks: Hooks
                 ) -> None:
        """Create the command publisher; the broadcaster is subscribed at :meth:`start`."""
        self.node = node
        self.hooks = hooks
        self.device = device
        self.params = params
        self.hw = tuple(params['hardware_joints'])
        order = tuple(params['command_joints'])
        if sorted(order) != sorted(self.hw):
            from ethd_device.errors import ConfigError
            raise ConfigError(f'command_joints {list(order)} must name the hardware_joints '
                              f"{list(self.hw)}, in the controller's order")
        self.index = [self.hw.index(n) for n in order]  # command slot -> device joint
        topic = f"/{params['controller'].strip('/')}/commands"
        # reliable: the forward_command_controller subscribes with the system default QoS
        # (reliable), which a best-effort writer would not match
        self.pub = node.create_publisher(Float64MultiArray, topic, QoSProfile(
            depth=10, reliability=ReliabilityPolicy.RELIABLE))
        self.sent = (0.0, 0.0)
        self.q = (math.nan, math.nan)
        self.samples = 0
        self.refused = 0
        self.stale_sent = 0
        self.stopped = ''
        self.topic = topic

    def start(self) -> None:
        """Subscribe the broadcaster and the torque commands; watch for stale commands."""
        subscribe(self.node, JointState, self.params['broadcaster_topic'], self._on_state,
                  stream_qos(False), local=False)
        subscribe(self.node, JointState, 'ethd/joint_torques', self._on_torque,
                  stream_qos(False), local=False)
        self.node.create_timer(self.device.torque_timeout / 2.0, self._watch)

    def _on_state(self, msg: Any) -> None:
        j = by_name(msg.name, msg.position, msg.velocity, (), expected=self.hw)
        if j.reason:
            self.refused += 1
            return
        self.q = j.position
        self.samples += 1
        self.hooks.publish(Sample(to_ns(msg.header.stamp), j.position, j.velocity, self.sent))

    def _on_torque(self, msg: Any) -> None:
        self.hooks.take(msg)
        self._forward()

    def _forward(self) -> None:
        dec = self.hooks.decide(self.q)
        self.stopped = dec.reason if dec.stop else ''
        tau = dec.torque
        self.pub.publish(Float64MultiArray(data=[float(tau[i]) for i in self.index]))
        self.sent = tau

    def _watch(self) -> None:
        dec = self.hooks.decide(self.q)
        if dec.stop:
            self.stopped = dec.reason
            self.stale_sent += 1
            self.pub.publish(Float64MultiArray(data=[0.0, 0.0]))
            self.sent = (0.0, 0.0)

    def status(self) -> dict[str, str]:
        """Samples, refused messages, stale zeros sent."""
        return {'samples': str(self.samples), 'refused_joint_states': str(self.refused),
                'stale_zeros_sent': str(self.stale_sent), 'commands_topic': self.topic,
                'stopped': self.stopped or 'no'}

    def close(self) -> None:
        """Zero effort before the node goes (the controller would hold the last one)."""
        try:
            for _ in range(3):
                self.pub.publish(Float64MultiArray(data=[0.0, 0.0]))
                time.sleep(0.005)
        except Exception:  # noqa: BLE001 - the context may be down already
            pass
