# Bevel-tip needle whose tip circle is to become parallel to the y-z plane: thesis 5.4.1.
name: needle_plane_parallel
description: Needle tip driven to trace circles parallel to the y-z plane (thesis 5.4.1).
group: SE3
parameters:
  kappa: 1/122    # 1/mm, needle curvature (1/kappa = 122 mm)
  k: 0.05         # 1/mm, gain of the reduced controller
time: insertion   # insertion length (mm) is time: v = 1, the input w becomes rad per mm
system:
  inputs:
    v: [0, 0, 1, kappa, 0, 0]     # insertion, mm/s: moves along body z, bends about body x (2.2)
    w: [0, 0, 0, 0, 0, 1]         # shaft rotation, rad/s: turns the bevel about body z
# zero when the body x axis is the world x axis
task: 1 - e1.T @ R.T @ e1
