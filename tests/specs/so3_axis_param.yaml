# Rigid body pointing its body z axis at the world direction (0, sin a, cos a), with one rate
# input about body x and one about the body axis (0, sin a, cos a). Interesting: the symbolic
# parameter a is in the task AND in an input twist; H is the rotations about (0, sin a, cos a).
name: so3_axis_param
description: Point the body z axis at (0, sin a, cos a) with rate inputs about x and a tilted axis.
group: SO3
parameters:
  a: 0.5          # rad, tilt
  k: 1            # 1/s, gain of the reduced controller
system:
  inputs:
    wx: [1, 0, 0]                 # rad/s about body x
    wt: [0, sin(a), cos(a)]       # rad/s about the body axis (0, sin a, cos a)
task: 1 - (sin(a) * e2 + cos(a) * e3).T @ R @ e3
