# The true finger radius from 4 to 11 mm under both laws; the switch law keeps assuming
# R_f = 7.5 mm (fig09's), the smooth law R_f,max = 11 mm (fig12's).
name: finger_radius
description: true finger radius 4-11 mm, switch law with R_f fixed at 7.5 mm, smooth law
key: finger.radius
values: [0.004, 0.005, 0.006, 0.007, 0.0075, 0.008, 0.009, 0.010, 0.011]
laws: [switch, smooth]
law_set:
  switch: [controller.finger_radius=0.0075]
  smooth: [controller.finger_radius_max=0.011]
