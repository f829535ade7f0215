# Planar cart following a circle of radius rho about the origin, clockwise: thesis 5.3.2.
name: cart_circle
description: Planar cart following a circle of radius rho at unit forward speed (thesis 5.3.2).
group: SE2
parameters:
  rho: 1          # circle radius, unit length
  k: 1            # 1/s, gain of the reduced controller
system:
  drift: [1, 0, 0]        # forward speed v = 1
  inputs:
    w: [0, 0, 1]          # turning rate, rad/s
# zero when the circle's centre is at rho*e2 in the body frame
task: 0.5 * norm(rho * e2 - R.T @ p)**2
