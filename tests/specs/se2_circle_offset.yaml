# Planar cart following a circle of radius rho about the point (2, -1), clockwise (5.3.2 moved
# off the origin; not in the thesis). The centre is written as numbers: with the centre as
# parameters cx, cy, reduce currently fails (see the xfails in tests/test_reduce.py).
name: se2_circle_offset
description: Planar cart following a circle of radius rho about the point (2, -1).
group: SE2
parameters:
  rho: 1.5        # circle radius, unit length
  k: 1            # 1/s, gain of the reduced controller
system:
  drift: [1, 0, 0]        # forward speed v = 1
  inputs:
    w: [0, 0, 1]          # turning rate, rad/s
# zero when the centre c = (2, -1), seen from the body frame, is at rho*e2
task: 0.5 * norm(rho * e2 - R.T @ (p - (2 * e1 - e2)))**2
