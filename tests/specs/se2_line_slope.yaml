# Planar cart following the line y = m x + b in the direction of increasing x (5.3.1 turned and
# shifted; the subgroup H, translations along (1, m), depends on the parameter m; not in the thesis).
name: se2_line_slope
description: Planar cart following the line y = m x + b towards increasing x.
group: SE2
parameters:
  m: 0.75         # slope of the line (dimensionless)
  b: 0.5          # intercept, unit length
  k: 1            # 1/s, gain of the reduced controller
system:
  drift: [1, 0, 0]        # forward speed v = 1
  inputs:
    w: [0, 0, 1]          # turning rate, rad/s
# zero when the heading R e1 is (1, m)/|(1, m)| and p is on the line (distance (p2 - m p1 - b)/|(1, m)|)
task: (1 - (e1 + m * e2).T @ R @ e1 / sqrt(1 + m**2)) + 0.5 * (p[1] - m * p[0] - b)**2 / (1 + m**2)
