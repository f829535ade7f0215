# Under-actuated point stabilisation with heading: a unicycle (v, w inputs, no drift) to p = 0,
# R = I. Interesting: H is trivial on SE(2) and the system is the classic one with no smooth
# stabilising feedback (Brockett), so a damping controller on phi_B can at best reach the set
# where the inputs do not decrease phi.
name: se2_unicycle_pose
description: Unicycle driven to the origin heading along +x (H trivial, Brockett's example).
group: SE2
parameters:
  k: 1            # 1/s, gain of the reduced controller
system:
  inputs:
    v: [1, 0, 0]          # forward speed, unit length per s
    w: [0, 0, 1]          # turning rate, rad/s
task: 0.5 * norm(p)**2 + (1 - R[0, 0])
