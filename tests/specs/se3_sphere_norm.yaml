# A vehicle flying forward onto the sphere |p| = rho about the origin, written with a norm.
# Interesting: H is all of SO(3) acting about the origin (dim 3), the task is not polynomial
# (sqrt), and it ignores the heading, so B (dim 3) carries R^T p while phi only needs |p|.
name: se3_sphere_norm
description: Fly onto the sphere of radius rho about the origin (norm task).
group: SE3
parameters:
  rho: 3          # m, sphere radius
  k: 1            # 1/s, gain of the reduced controller
system:
  drift: [1, 0, 0, 0, 0, 0]     # forward speed 1 m/s along body x
  inputs:
    wy: [0, 0, 0, 0, 1, 0]      # pitch rate, rad/s
    wz: [0, 0, 0, 0, 0, 1]      # yaw rate, rad/s
task: 0.5 * (norm(p) - rho)**2
