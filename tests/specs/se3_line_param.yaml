# A vehicle reaching the line through the origin along d = (0, sin a, cos a), a symbolic angle:
# the task is the squared distance |p - (p . d) d|^2 / 2 to the line, with no heading term.
# Interesting: the parameter a enters H (translations along d and rotations about d) through sin
# and cos; B has dimension 4 with invariants of R and p.
name: se3_line_param
description: Fly to the line through the origin along (0, sin a, cos a).
group: SE3
parameters:
  a: 0.7          # rad, tilt of the line from the world z axis towards y
  k: 1            # 1/s, gain of the reduced controller
system:
  drift: [1, 0, 0, 0, 0, 0]     # forward speed 1 m/s along body x
  inputs:
    wy: [0, 0, 0, 0, 1, 0]      # pitch rate, rad/s
    wz: [0, 0, 0, 0, 0, 1]      # yaw rate, rad/s
task: 0.5 * norm(p - dot(p, sin(a) * e2 + cos(a) * e3) * (sin(a) * e2 + cos(a) * e3))**2
