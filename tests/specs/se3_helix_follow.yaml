# se3_helix plus a heading term: the body x axis is to point along the helix's unit tangent
# (-sin(z/c), cos(z/c), c)/sqrt(1 + c^2). Interesting: the same screw symmetry now acts on R too,
# so B has dimension 5 with non-polynomial invariants mixing R and p; a following task whose
# zero set is the helix traversed at unit speed.
name: se3_helix_follow
description: Vehicle flying forward along the helix x = cos(z/c), y = sin(z/c), heading tangent.
group: SE3
parameters:
  c: 0.5          # m per rad, pitch of the helix
  k: 1            # 1/s, gain of the reduced controller
system:
  drift: [1, 0, 0, 0, 0, 0]     # forward speed 1 m/s along body x
  inputs:
    wy: [0, 0, 0, 0, 1, 0]      # pitch rate, rad/s
    wz: [0, 0, 0, 0, 0, 1]      # yaw rate, rad/s
task: (p[0]*cos(p[2]/c) + p[1]*sin(p[2]/c) - 1)**2 + (-p[0]*sin(p[2]/c) + p[1]*cos(p[2]/c))**2 + (1 - (-sin(p[2]/c) * e1 + cos(p[2]/c) * e2 + c * e3).T @ R @ e1 / sqrt(1 + c**2))
