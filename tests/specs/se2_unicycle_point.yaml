# Under-actuated point stabilisation: a unicycle (speed v and turning rate w, no drift) reaching
# the origin, heading free. Interesting: H is the rotations about the origin; with no drift
# Brockett's condition fails for the full pose, but here only the distance is asked for.
name: se2_unicycle_point
description: Unicycle driven to the origin, heading free (under-actuated point stabilisation).
group: SE2
parameters:
  k: 1            # 1/s, gain of the reduced controller
system:
  inputs:
    v: [1, 0, 0]          # forward speed, unit length per s
    w: [0, 0, 1]          # turning rate, rad/s
task: 0.5 * norm(p)**2
