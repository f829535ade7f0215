# needle_sphere (thesis 5.4.2) with the sphere's centre moved to c = (9, 0, 12), 15 mm off the
# origin. Interesting: a translated copy of a bundled task; H (rotations about the point c) has
# translation parts 9, 12 in its twists and the invariants are R^T (p - c).
name: se3_needle_sphere_offset
description: Needle tip driven onto a sphere of radius rho about the point (9, 0, 12).
group: SE3
parameters:
  kappa: 1/122    # 1/mm, needle curvature
  rho: 200        # mm, sphere radius
  k: 0.0001       # 1/mm^3, gain of the reduced controller
time: insertion   # insertion length (mm) is time: v = 1
system:
  inputs:
    v: [0, 0, 1, kappa, 0, 0]     # insertion, mm/s (2.2)
    w: [0, 0, 0, 0, 0, 1]         # shaft rotation, rad/s
task: norm(R.T @ (p - (9 * e1 + 12 * e3)) - (-sqrt(rho**2 - 1/kappa**2) * e1 + (1/kappa) * e2))**2
