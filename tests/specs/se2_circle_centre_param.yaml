# cart_circle (thesis 5.3.2) about a symbolic centre (cx, cy) (tests/specs/se2_circle_offset.yaml
# has the centre as numbers). Interesting: H is the rotations about the point (cx, cy), a twist
# whose translation part is made of parameters; the invariants are R^T (p - c).
name: se2_circle_centre_param
description: Planar cart following a circle of radius rho about the symbolic point (cx, cy).
group: SE2
parameters:
  rho: 1.5        # unit length, circle radius
  cx: 2           # unit length, centre x
  cy: -1          # unit length, centre y
  k: 0.3          # 1/s, gain of the reduced controller (as the property tests use for
                  # se2_circle_offset: with k = 1 some starts settle on the wrong side)
system:
  drift: [1, 0, 0]        # forward speed v = 1
  inputs:
    w: [0, 0, 1]          # turning rate, rad/s
task: 0.5 * norm(rho * e2 - R.T @ (p - (cx * e1 + cy * e2)))**2
