# A vehicle flying forward that must stay on the cylinder of radius rho about the world x axis
# while heading along +x. Interesting: H is two-dimensional and abelian (translations along x and
# rotations about the x axis), the task is quartic in p, and B (dim 4) has invariants of mixed
# degree in R and p.
name: se3_cylinder_x
description: Fly along +x on the cylinder of radius rho about the world x axis.
group: SE3
parameters:
  rho: 2          # m, cylinder radius
  k: 1            # 1/s, gain of the reduced controller
system:
  drift: [1, 0, 0, 0, 0, 0]     # forward speed 1 m/s along body x
  inputs:
    wy: [0, 0, 0, 0, 1, 0]      # pitch rate, rad/s
    wz: [0, 0, 0, 0, 0, 1]      # yaw rate, rad/s
task: (1 - e1.T @ R @ e1) + 0.25 * (p[1]**2 + p[2]**2 - rho**2)**2
