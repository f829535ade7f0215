# A vehicle flying forward at unit speed that must level its body z axis with the world z axis
# and hold altitude h, steering with roll and pitch rates (not in the thesis).
name: se3_attitude_altitude
description: Level the body z axis and hold the altitude h while flying forward.
group: SE3
parameters:
  h: 2            # m, target altitude
  k: 1            # 1/s, gain of the reduced controller
system:
  drift: [1, 0, 0, 0, 0, 0]     # forward speed 1 m/s along body x
  inputs:
    wx: [0, 0, 0, 1, 0, 0]      # roll rate, rad/s
    wy: [0, 0, 0, 0, 1, 0]      # pitch rate, rad/s
# zero when R e3 = e3 and p3 = h
task: (1 - e3.T @ R @ e3) + 0.5 * (e3.T @ p - h)**2
