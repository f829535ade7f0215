# needle_plane_parallel (thesis 5.4.1) turned about the world x axis by a symbolic angle a: the
# needle's body x axis is to point along (0, sin a, cos a). Interesting: H (all translations and
# the rotations about (0, sin a, cos a)) depends on the parameter a; kappa is a parameter in the
# input twist as in the thesis.
# kappa = 1/2 (a curvature radius of 2 length units) rather than the thesis's 1/122 mm, so the
# property tests' horizons of a few units (tests/test_reduce_properties.py) see the needle turn.
name: se3_needle_plane_tilted
description: Bevel-tip needle whose body x axis is driven to the direction (0, sin a, cos a).
group: SE3
parameters:
  kappa: 0.5      # 1/length unit, needle curvature
  a: 0.4          # rad, tilt of the target direction from the world z axis towards y
  k: 1            # 1/length unit, gain of the reduced controller
time: insertion   # insertion length is time: v = 1
system:
  inputs:
    v: [0, 0, 1, kappa, 0, 0]     # insertion, length unit per s (2.2)
    w: [0, 0, 0, 0, 0, 1]         # shaft rotation, rad/s
task: 1 - (sin(a) * e2 + cos(a) * e3).T @ R @ e1
