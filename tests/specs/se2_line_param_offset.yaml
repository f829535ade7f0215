# cart_line (thesis 5.3.1) at a symbolic angle a AND a symbolic offset d: the cart follows the line
# {x : (-sin a, cos a) . x = d} in the direction (cos a, sin a). Interesting: the subgroup
# (translations along (cos a, sin a)) and the invariants depend on parameters through sin and cos,
# so the exact algebra must carry sin(a), cos(a) with sin^2 + cos^2 = 1.
name: se2_line_param_offset
description: Planar cart following the line at angle a and signed distance d from the origin.
group: SE2
parameters:
  a: 0.6          # rad, direction of the line
  d: 1.5          # unit length, signed distance of the line from the origin
  k: 1            # 1/s, gain of the reduced controller
system:
  drift: [1, 0, 0]        # forward speed v = 1
  inputs:
    w: [0, 0, 1]          # turning rate, rad/s
task: (1 - (cos(a) * e1 + sin(a) * e2).T @ R @ e1) + 0.5 * ((-sin(a) * e1 + cos(a) * e2).T @ p - d)**2
