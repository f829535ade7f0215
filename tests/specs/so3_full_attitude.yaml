# Full attitude stabilisation to R = I with three body rate inputs: 3 - trace(R). Interesting: H
# is trivial on SO(3) (the task breaks every symmetry), so B is SO(3) itself, 9 coordinates with
# the orthogonality relations as constraints.
name: so3_full_attitude
description: Rigid body attitude to the identity with three body-rate inputs (H trivial).
group: SO3
parameters:
  k: 1            # 1/s, gain of the reduced controller
system:
  inputs:
    wx: [1, 0, 0]         # rad/s about body x
    wy: [0, 1, 0]         # rad/s about body y
    wz: [0, 0, 1]         # rad/s about body z
task: 3 - (R[0, 0] + R[1, 1] + R[2, 2])
