# cart_line (thesis 5.3.1) turned by the rational angle with cos = 3/5, sin = 4/5 and moved to pass
# through the point (2, -1): the cart follows the line through (2, -1) in the direction (3/5, 4/5).
# Interesting: a rotated AND translated copy of a bundled task with exact rational data; H is the
# translations along (3, 4), so B's coordinates must mix p with R and with the offset.
name: se2_line_moved
description: Planar cart following the line through (2, -1) in the direction (3/5, 4/5).
group: SE2
parameters:
  k: 1            # 1/s, gain of the reduced controller
system:
  drift: [1, 0, 0]        # forward speed v = 1
  inputs:
    w: [0, 0, 1]          # turning rate, rad/s
# zero when the heading R e1 is (3/5, 4/5) and the signed distance n . (p - c) to the line is 0,
# with the normal n = (-4/5, 3/5) and c = (2, -1)
task: (1 - (3/5 * e1 + 4/5 * e2).T @ R @ e1) + 0.5 * ((-4/5 * e1 + 3/5 * e2).T @ (p - (2 * e1 - e2)))**2
