# needle_sphere (thesis 5.4.2) about a symbolic centre (cx, cy, cz). Interesting: symbolic
# parameters in the translation parts of H's twists AND in the input twist (kappa), three of them
# new, so the exact algebra must work over a field of parameters.
name: se3_needle_sphere_centre_param
description: Needle tip driven onto a sphere of radius rho about the symbolic point (cx, cy, cz).
group: SE3
parameters:
  kappa: 1/122    # 1/mm, needle curvature
  rho: 200        # mm, sphere radius
  cx: 10          # mm, centre x
  cy: -5          # mm, centre y
  cz: 30          # mm, centre z
  k: 0.0001       # 1/mm^3, gain of the reduced controller
time: insertion   # insertion length (mm) is time: v = 1
system:
  inputs:
    v: [0, 0, 1, kappa, 0, 0]     # insertion, mm/s (2.2)
    w: [0, 0, 0, 0, 0, 1]         # shaft rotation, rad/s
task: norm(R.T @ (p - (cx * e1 + cy * e2 + cz * e3)) - (-sqrt(rho**2 - 1/kappa**2) * e1 + (1/kappa) * e2))**2
