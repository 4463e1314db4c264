"""The motors of a real device: CiA 402 drives over CANopen, ros2_control, emulated drives."""
