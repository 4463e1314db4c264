"""
Which finger estimate and which local scene model control step k uses: the one definition.

The headless runner, the lockstep graph and the real-time graph all follow it:

- **Finger**: a scan sampled at step j is delivered at step j + L (L = the sensing latency in
  steps, :func:`~ethd_device.ring_sensors.latency_ticks`); the estimator fuses it at its
  delivery step d and publishes the Kalman state valid at d (``ethd/finger``, stamped d).
  Step k uses the state of the newest delivery step d <= k, extrapolated to k by the
  controller.
- **Scene**: the virtual environment makes a local model for each finger state (stamped d,
  ``ethd/contact``). Step k uses the model of the newest delivery step d <= k - 1
  (:data:`MODEL_DELAY_STEPS` = 1): the model is made while the controller runs step d, so it
  is in before step d + 1 without the virtual environment ever being on the 1 kHz path. Inside
  its reach the model is the scene itself, so this one-step age costs no accuracy.

In lockstep the controller therefore waits, at step k, for the finger state stamped k when
:func:`finger_due` (k) and for the model stamped k - 1 when :func:`model_due` (k); in real
time it takes the newest of each that has come. Pure: no rclpy.
"""

from __future__ import annotations

from ethd_device.ring_sensors import scan_due

#: steps between the finger state a model is made for and the first step that uses it
MODEL_DELAY_STEPS = 1


def delivered(k: int, control_rate: float, sensor_rate: float, lag: int) -> bool:
    """
    True when a scan is delivered at step ``k`` (sampled at ``k - lag``).

    :param lag: the sensing latency in steps.
    """
    j = k - lag
    return j >= 0 and scan_due(j, control_rate, sensor_rate)


def finger_due(k: int, control_rate: float, sensor_rate: float, lag: int) -> bool:
    """True when step ``k`` uses a finger state made at ``k`` (a scan delivered at ``k``)."""
    return delivered(k, control_rate, sensor_rate, lag)


def model_due(k: int, control_rate: float, sensor_rate: float, lag: int) -> bool:
    """True when step ``k`` starts using the model made at ``k - MODEL_DELAY_STEPS``."""
    return delivered(k - MODEL_DELAY_STEPS, control_rate, sensor_rate, lag)
