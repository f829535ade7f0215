# Distance (squared, in the plane of constant z) to the unit-radius helix x = cos(z/c),
# y = sin(z/c): zero on the helix. Interesting: the task is invariant under the screw motion
# "rotate about z by t, translate by c t along z" (a one-dimensional H that is neither a rotation
# nor a translation), and its invariants are NOT polynomials in (R, p): R^T p rotated back by
# p3/c. A polynomial-invariant search cannot find B.
name: se3_helix
description: Vehicle flying forward, driven onto the helix x = cos(z/c), y = sin(z/c).
group: SE3
parameters:
  c: 0.5          # m per rad, pitch of the helix
  k: 1            # 1/s, gain of the reduced controller
system:
  drift: [1, 0, 0, 0, 0, 0]     # forward speed 1 m/s along body x
  inputs:
    wy: [0, 0, 0, 0, 1, 0]      # pitch rate, rad/s
    wz: [0, 0, 0, 0, 0, 1]      # yaw rate, rad/s
task: (p[0]*cos(p[2]/c) + p[1]*sin(p[2]/c) - 1)**2 + (-p[0]*sin(p[2]/c) + p[1]*cos(p[2]/c))**2
