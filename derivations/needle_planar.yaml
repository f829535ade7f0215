# Bevel-tip needle driven into the y-z plane, measured by its tip's x: thesis Chapter 3.
name: needle_planar
description: Needle tip stabilised to the y-z plane from tip-position measurements (thesis Ch. 3).
group: SE3
parameters:
  kappa: 1/122    # 1/mm, needle curvature (1/kappa = 122 mm)
  k: 0.05         # 1/mm, gain of the reduced controller
time: insertion   # insertion length (mm) is time: v = 1, u = w/v in rad per mm (3.4)
chart: zyx_fixed  # q = (x, y, z, alpha, beta, gamma), R = Rx(alpha) Ry(beta) Rz(gamma) (3.2)
system:
  inputs:
    v: [0, 0, 1, kappa, 0, 0]     # insertion, mm/s (2.2)
    w: [0, 0, 0, 0, 0, 1]         # shaft rotation, rad/s
output: p[0]      # mm, the tip's distance from the y-z plane, measured by stereo imaging
# zero when the tip is in the y-z plane and its circle lies in it (body x = world x)
task: (1 - e1.T @ R.T @ e1) + 0.5 * (e1.T @ p)**2
design:
  step: 1                 # mm of insertion per sample (zero-order hold on u)
  poles: [-12*kappa, -24*kappa, -36*kappa]   # 1/mm, of A - BK: x slowest, then pitch, roll
  # nested saturation: the demanded pitch (s2 = sin beta) at most 5 degrees, so the approach
  # is slow enough to brake with the curvature really available (kappa study, plant 20 %
  # below: 16-18 kappa poles without it 6 of 10,000 diverged, with it and these poles none)
  demand_limits: [null, sin(5*pi/180), null]
  observer: ekf           # ekf on (x, beta, gamma), or luenberger on s (thesis 3.8)
  observer_poles: [-30*kappa, -31*kappa, -32*kappa]   # 1/mm, Luenberger fallback/ROA
  noise: 1                # mm, tip measurement noise bound (uniform +-noise)
  input_limit: 0.5        # rad/mm, |u| saturation
  s_limit: 0.95           # fraction of the invertible range kept for demanded states
  ekf_initial_std: [3, 10*pi/180, 30*pi/180]   # mm, rad, rad: the spread of the start grid
  ekf_process_std: [1e-2, 2e-2, 4e-2]          # mm, rad, rad per mm (covers a 20 % kappa error)
  ekf_substeps: 1         # integrator steps per 1 mm in the EKF model
  ekf_integrator: midpoint   # RK2: on the grid as good as RK4 (99.51 % vs 99.52 %), half the trig calls
study:                    # lie-reduce simulate (issue 6): the campaigns of 3.4, 120 mm each
  grid: {x0: [-3, 3], pitch_deg: [-10, 10], roll_deg: [-30, 30], levels: 10, repeats: 10}
  kappa: {kind: kappa, controller_kappa_ratio: [1.2, 0.8], vary: plant}   # plant kappa off
  kappa_redesign: {kind: kappa, controller_kappa_ratio: [1.2, 0.8], vary: controller}
  figure3_4: {kind: single, start: [-3, 2, 15], loops: [open, closed]}
  # the second design: the thesis's Luenberger observer on s (3.8) with the same controller
  grid_thesis_observer: {kind: grid, design: {observer: luenberger}}
  # the hardware of 3.4.2: a rotary stage that is rate limited and whose tip lags the base
  sluggish: {kind: grid, hardware: {rotary_stage: {rate_limit: 0.35, torsion_lag: 3}}}
  gaussian: {kind: grid, hardware: {tracker: {distribution: gaussian, noise: 0.5774}}}  # var 1/3
hardware:                 # lie-reduce simulate: the simulated insertion device and tip tracker
  tracker: {distribution: uniform}   # noise: the design's (+-1 mm, uniform)
  rotary_stage: {}                   # rate_limit (rad/mm), torsion_lag (mm): none by default
