# Peak speed of the approach to the wall, up to the paper's 0.45 m/s (the scenarios' own
# approach peaks at 0.083 m/s). approach_speed rescales the approach segment of the
# trajectory (the first moving one) and shifts the rest of the trajectory and the duration.
name: approach_speed
description: peak approach speed 0.05-0.45 m/s, both laws (fig09 and fig12 settings)
key: approach_speed
values: [0.05, 0.083, 0.15, 0.25, 0.35, 0.45]
laws: [switch, smooth]
