# Planar cart (unicycle) following the world x axis in the positive direction: thesis 5.3.1.
name: cart_line
description: Planar cart following the x axis at unit forward speed (thesis 5.3.1).
group: SE2
parameters:
  k: 1            # 1/s, gain of the reduced controller
system:
  drift: [1, 0, 0]        # forward speed v = 1 along the body x axis (unit length per s)
  inputs:
    w: [0, 0, 1]          # turning rate, rad/s
# zero when the cart heads along +x on the x axis
task: (1 - e1.T @ R.T @ e1) + 0.5 * (e2.T @ p)**2
