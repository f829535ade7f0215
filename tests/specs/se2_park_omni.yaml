# An omnidirectional planar robot parking at the origin facing +x: the task breaks every symmetry
# of SE(2), so H is trivial and B is SE(2) itself (the degenerate case; not in the thesis).
name: se2_park_omni
description: Omnidirectional robot parking at the origin, heading along +x (H trivial).
group: SE2
parameters:
  k: 1            # 1/s, gain of the reduced controller
system:
  inputs:
    vx: [1, 0, 0]         # body-frame velocity, unit length per s
    vy: [0, 1, 0]
    w: [0, 0, 1]          # turning rate, rad/s
# zero at p = 0, R = I
task: 0.5 * norm(p)**2 + (1 - R[0, 0])
