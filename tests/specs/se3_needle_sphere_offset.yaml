# needle_sphere (thesis 5.4.2) with the sphere's centre moved to c = (9, 0, 12), 15 units off the
# origin. Interesting: a translated copy of a bundled task; H (rotations about the point c) has
# translation parts 9, 12 in its twists and the invariants are R^T (p - c).
# kappa = 1, rho = 15 (lengths in curvature radii; the thesis has 1/122 mm and 200 mm), so the
# property tests' horizons of a few units (tests/test_reduce_properties.py) see the needle turn;
# rho = |c| puts the origin, where those tests start, on the sphere.
name: se3_needle_sphere_offset
description: Needle tip driven onto a sphere of radius rho about the point (9, 0, 12).
group: SE3
parameters:
  kappa: 1        # 1/length unit, needle curvature
  rho: 15         # length unit, sphere radius (> 1/kappa)
  k: 0.01         # gain of the reduced controller
time: insertion   # insertion length is time: v = 1
system:
  inputs:
    v: [0, 0, 1, kappa, 0, 0]     # insertion, length unit per s (2.2)
    w: [0, 0, 0, 0, 0, 1]         # shaft rotation, rad/s
task: norm(R.T @ (p - (9 * e1 + 12 * e3)) - (-sqrt(rho**2 - 1/kappa**2) * e1 + (1/kappa) * e2))**2
