# Rigid body (SO(3)) pointing its body z axis at the world z axis with two rate inputs about
# its body x and y axes, while spinning freely about body z at a constant rate (not in the thesis).
name: so3_point_axis
description: Point the body z axis at the world z axis with roll and pitch rate inputs.
group: SO3
parameters:
  spin: 0.7       # rad/s, constant spin about the body z axis (drift)
  k: 1            # 1/s, gain of the reduced controller
system:
  drift: [0, 0, spin]
  inputs:
    wx: [1, 0, 0]         # rad/s about body x
    wy: [0, 1, 0]         # rad/s about body y
# zero when the body z axis R e3 equals the world z axis e3
task: 1 - e3.T @ R @ e3
