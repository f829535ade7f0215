# Planar cart following the line through the origin at angle a to the x axis, in the direction
# (cos a, sin a) (5.3.1 rotated; the subgroup depends on the parameter a; not in the thesis).
name: se2_line_angle
description: Planar cart following the line through the origin at angle a.
group: SE2
parameters:
  a: 0.6          # rad, direction of the line
  k: 1            # 1/s, gain of the reduced controller
system:
  drift: [1, 0, 0]        # forward speed v = 1
  inputs:
    w: [0, 0, 1]          # turning rate, rad/s
# zero when the heading R e1 is (cos a, sin a) and p lies on the line
task: (1 - (cos(a) * e1 + sin(a) * e2).T @ R @ e1) + 0.5 * ((-sin(a) * e1 + cos(a) * e2).T @ p)**2
