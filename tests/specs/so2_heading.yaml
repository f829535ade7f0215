# A heading on SO(2) turned to the symbolic angle a: 1 - cos(theta - a). Interesting: the
# smallest group; H is trivial (any non-constant function on SO(2) breaks its only symmetry), so
# B is SO(2) itself with the constraint r1^2 + r2^2 = 1; the parameter a is in the task.
name: so2_heading
description: Turn a heading on SO(2) to the angle a (H trivial).
group: SO2
parameters:
  a: 1.1          # rad, target heading
  k: 1            # 1/s, gain of the reduced controller
system:
  inputs:
    w: [1]                # turning rate, rad/s
task: 1 - cos(a) * R[0, 0] - sin(a) * R[1, 0]
