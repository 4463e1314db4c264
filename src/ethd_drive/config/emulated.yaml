# The device file of the emulated drives (ethd up --drive canopen): two CiA 402 drives on the
# emulated bus (udp_loopback: IPv4 multicast pinned to the loopback interface). A template for
# a real device too: copy it, set bus.interface/channel (e.g. socketcan / can0), the node ids,
# your motors' data and calibrate (ethd drive calibrate). Keys and ranges: docs/real-device.md.
description: the paper's five-bar, two RE-35-class motors, 1,000-line encoders, 10:1 capstans
bus:
  interface: udp_loopback
  channel: 239.74.163.2
  port: 43113
  bitrate: 1000000
sync_period: 0.001        # s: SYNC at 1 kHz, the drives' cycle and the graph's clock
torque_timeout: 0.02      # s: a torque command older than this -> quick stop, then disabled
heartbeat:
  producer: 0.02          # s, the master's and the drives' heartbeat period
  consumer: 0.1           # s, a heartbeat missing this long -> quick stop, then disabled
master_node_id: 127
joints:
  joint1:
    node_id: 1
    eds: builtin          # the built-in CiA 402 object dictionary (or an EDS file's path)
    counts_per_rev: 4000  # 1,000 lines, x4 quadrature
    gear_ratio: 10.0      # motor turns per joint turn
    direction: 1
    torque_constant: 0.0302   # N.m/A (example: check your motor's data sheet)
    rated_current: 3.3        # A: rated torque 0.0997 N.m (0x6076)
    velocity_unit: counts_per_s
    joint_limits: [0.2, 2.94] # rad
    torque_limit: 4.0         # N.m at the joint
    offset: 1.5707963267948966  # rad at count 0 (written by ethd drive calibrate)
  joint2:
    node_id: 2
    eds: builtin
    counts_per_rev: 4000
    gear_ratio: 10.0
    direction: -1
    torque_constant: 0.0302
    rated_current: 3.3
    velocity_unit: counts_per_s
    joint_limits: [0.2, 2.94]
    torque_limit: 4.0
    offset: 1.5707963267948966
calibration:
  pose: [1.5707963267948966, 1.5707963267948966]   # rad: the pose the device is calibrated in
  date: emulated
