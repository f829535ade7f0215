# Bevel-tip needle driven onto a sphere of radius rho about the origin: thesis 5.4.2.
name: needle_sphere
description: Needle tip driven onto the surface of a sphere of radius rho > 1/kappa (thesis 5.4.2).
group: SE3
parameters:
  kappa: 1/122    # 1/mm, needle curvature (1/kappa = 122 mm)
  rho: 200        # mm, sphere radius
  k: 0.0001       # 1/mm^3, gain of the reduced controller
time: insertion   # insertion length (mm) is time: v = 1
system:
  inputs:
    v: [0, 0, 1, kappa, 0, 0]     # insertion, mm/s (2.2)
    w: [0, 0, 0, 0, 0, 1]         # shaft rotation, rad/s
# the tip circle (radius 1/kappa) lies on the sphere: the centre seen from the body frame is
# at (-d, 1/kappa, 0) with d = sqrt(rho^2 - 1/kappa^2)
task: norm(R.T @ p - (-sqrt(rho**2 - 1/kappa**2) * e1 + (1/kappa) * e2))**2
