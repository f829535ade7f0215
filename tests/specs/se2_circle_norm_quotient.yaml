# Circle following written with a norm and a quotient: distance term (|p| - rho)^2 and heading
# along the counter-clockwise tangent (-p2, p1)/|p|. Interesting: the task is not a polynomial in
# (R, p) (sqrt and division by |p|, singular at p = 0), so phi_B is not a polynomial in the
# polynomial invariants either; H is the rotations about the origin.
name: se2_circle_norm_quotient
description: Planar cart following the circle |p| = rho counter-clockwise (norm and quotient task).
group: SE2
parameters:
  rho: 1.5        # unit length, circle radius
  k: 1            # 1/s, gain of the reduced controller
system:
  drift: [1, 0, 0]        # forward speed v = 1
  inputs:
    w: [0, 0, 1]          # turning rate, rad/s
task: 0.5 * (norm(p) - rho)**2 + (1 - (R[1, 0] * p[0] - R[0, 0] * p[1]) / norm(p))
