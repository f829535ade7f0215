# A vehicle flying forward at unit speed that must follow the world x axis in the +x direction,
# steering with pitch and yaw rates (not in the thesis).
name: se3_line_follow
description: Follow the world x axis at unit forward speed with pitch and yaw rates.
group: SE3
parameters:
  k: 1            # 1/s, gain of the reduced controller
system:
  drift: [1, 0, 0, 0, 0, 0]     # forward speed 1 m/s along body x
  inputs:
    wy: [0, 0, 0, 0, 1, 0]      # pitch rate, rad/s
    wz: [0, 0, 0, 0, 0, 1]      # yaw rate, rad/s
# zero when the heading R e1 is e1 and the position is on the x axis
task: (1 - e1.T @ R @ e1) + 0.5 * (p[1]**2 + p[2]**2)
