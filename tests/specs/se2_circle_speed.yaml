# cart_circle (thesis 5.3.2) moved to the centre (-1, 2), with the forward speed a parameter v in
# the drift twist. Interesting: a symbolic parameter in the system (the reduced drift carries v)
# and a translated copy of a bundled task; H is the rotations about (-1, 2).
name: se2_circle_speed
description: Planar cart at forward speed v following a circle of radius rho about (-1, 2).
group: SE2
parameters:
  v: 0.8          # unit length per s, forward speed
  rho: 1          # unit length, circle radius
  k: 1            # 1/s, gain of the reduced controller
system:
  drift: [v, 0, 0]        # forward speed v
  inputs:
    w: [0, 0, 1]          # turning rate, rad/s
task: 0.5 * norm(rho * e2 - R.T @ (p - (-1 * e1 + 2 * e2)))**2
