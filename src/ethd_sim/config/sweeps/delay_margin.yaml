# The transport delay from the controller's output to the drive (delay.torque) from 0 to
# 20 ms under both laws, the paper's scenes: where the loop stops being stable shows as the
# peak force on the finger leaving the undelayed run's (the force limit, 8 N, still on).
name: delay_margin
description: torque transport delay 0-20 ms, both laws (stability margin of the loop)
key: delay.torque
values: [0.0, 0.001, 0.002, 0.003, 0.004, 0.005, 0.006, 0.008, 0.010, 0.015, 0.020]
laws: [switch, smooth]
