# needle_plane_parallel (thesis 5.4.1) rotated so that the target direction of the body x axis is
# the rational unit vector n = (1, 2, 2)/3 rather than e1. Interesting: a rotated copy of a bundled
# SE(3) task whose subgroup (translations and rotations about n) has no coordinate-axis description.
# kappa = 1/2 (a curvature radius of 2 length units) rather than the thesis's 1/122 mm, so the
# property tests' horizons of a few units (tests/test_reduce_properties.py) see the needle turn.
name: se3_needle_plane_rational
description: Bevel-tip needle whose body x axis is driven to the direction (1, 2, 2)/3.
group: SE3
parameters:
  kappa: 0.5      # 1/length unit, needle curvature
  k: 1            # 1/length unit, gain of the reduced controller
time: insertion   # insertion length is time: v = 1
system:
  inputs:
    v: [0, 0, 1, kappa, 0, 0]     # insertion, length unit per s (2.2)
    w: [0, 0, 0, 0, 0, 1]         # shaft rotation, rad/s
task: 1 - (1/3 * e1 + 2/3 * e2 + 2/3 * e3).T @ R @ e1
