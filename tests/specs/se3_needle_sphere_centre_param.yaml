# needle_sphere (thesis 5.4.2) about a symbolic centre (cx, cy, cz). Interesting: symbolic
# parameters in the translation parts of H's twists AND in the input twist (kappa), three of them
# new, so the exact algebra must work over a field of parameters.
# kappa = 1, rho = 4 (lengths in curvature radii; the thesis has 1/122 mm and 200 mm), so the
# property tests' horizons of a few units (tests/test_reduce_properties.py) see the needle turn;
# the centre (3, -1, 2) is 3.7 from the origin, where those tests start: near the sphere.
name: se3_needle_sphere_centre_param
description: Needle tip driven onto a sphere of radius rho about the symbolic point (cx, cy, cz).
group: SE3
parameters:
  kappa: 1        # 1/length unit, needle curvature
  rho: 4          # length unit, sphere radius (> 1/kappa)
  cx: 3           # length unit, centre x
  cy: -1          # length unit, centre y
  cz: 2           # length unit, centre z
  k: 0.05         # gain of the reduced controller
time: insertion   # insertion length is time: v = 1
system:
  inputs:
    v: [0, 0, 1, kappa, 0, 0]     # insertion, length unit per s (2.2)
    w: [0, 0, 0, 0, 0, 1]         # shaft rotation, rad/s
task: norm(R.T @ (p - (cx * e1 + cy * e2 + cz * e3)) - (-sqrt(rho**2 - 1/kappa**2) * e1 + (1/kappa) * e2))**2
