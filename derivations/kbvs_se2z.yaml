# Kernel-based visual servoing: se2z (thesis Chapter 6). Run the 10 trials:
#   lie-reduce simulate derivations/kbvs_se2z.yaml --study trials --json --save se2z.npz
#   lie-reduce simulate derivations/kbvs_se2z.yaml --study thesis   # the thesis's kernels
name: kbvs_se2z
description: >
  The camera translates in x, y, z and rolls (6.4.5): the vector fields of (6.7), (6.10) and (6.14) added, depth and roll faster than x-y.
group: SE3
# px, the width of the default 2-D Gaussians: wider than on the natural texture of kbvs_xy,
# because the object moves as a whole and sigma = 70 px loses it beyond about 8 cm of y offset
parameters: {sigma: 130}
system:
  inputs: {vx: [1, 0, 0, 0, 0, 0], vy: [0, 1, 0, 0, 0, 0], vz: [0, 0, 1, 0, 0, 0],
           wx: [0, 0, 0, 1, 0, 0], wy: [0, 0, 0, 0, 1, 0], wz: [0, 0, 0, 0, 0, 1]}
# the goal pose (what the reported errors measure; the controllers see only images)
task: 0.5 * dot(p, p) + (1 - e1.T @ R @ e1)
study:
  trials: {kind: kbvs, kernels: default}
  thesis: {kind: kbvs, kernels: thesis}
kbvs:
  camera: {height: 480, width: 640, focal_px: 600}
  # the segmented scene of 6.3: an object (the camera-man texture cut to a horse silhouette)
  # on a black background, wholly in view, so that the FFT magnitude ignores x-y translation
  scene: {image: camera, mask: horse, object_width_cm: 25, floor: 60, depth_cm: 60}
  noise: 2.0                 # grey levels, Gaussian, on every frame and on the goal image
  fourier: {size: 640, threshold: 30}   # zero-padded square FFT; below 30 grey levels -> 0
  dofs: [vx, vy, vz, wz]
  initial: {position_cm: [8.94, 0.48], roll_deg: [12.01, 3.15]}      # the thesis's offsets (mean, std)
  kernels:
    g_pp: {domain: image, k: "exp(-((w1 - 100)**2 + (w2 - 100)**2) / (2 * sigma**2))"}
    g_pm: {domain: image, k: "exp(-((w1 - 100)**2 + (w2 + 100)**2) / (2 * sigma**2))"}
    g_mp: {domain: image, k: "exp(-((w1 + 100)**2 + (w2 - 100)**2) / (2 * sigma**2))"}
    g_mm: {domain: image, k: "exp(-((w1 + 100)**2 + (w2 + 100)**2) / (2 * sigma**2))"}
    k_x: {domain: image, k: "exp(-(w1 + 100)**2 / (2 * 70**2)) / (sqrt(2 * pi) * 70)"}
    k_y: {domain: image, k: "exp(-(w2 + 100)**2 / (2 * 70**2)) / (sqrt(2 * pi) * 70)"}
    k_z: {domain: fourier, k: "exp(-(v1**2 + v2**2) / 8)"}          # the thesis's, in bins
    # the pair g(r) cos 2phi, g(r) sin 2phi, g = (r/s)^2 exp(-r^2 / 2 s^2), s = 12 bins: its
    # phase turns by exactly 2 theta under a roll theta
    c_2: {domain: fourier, k: "(v1**2 - v2**2) / 144 * exp(-(v1**2 + v2**2) / 288)"}
    s_2: {domain: fourier, k: "2 * v1 * v2 / 144 * exp(-(v1**2 + v2**2) / 288)"}
    k_theta: {domain: fourier, k: "exp(-v1**2 / 8) + exp(-v2**2 / 8)"}   # the thesis's
  kernel_sets:
    default:
      - {kernels: [g_pp, g_pm, g_mp, g_mm], dofs: [vx, vy], rate: 0.15}
      - {kernels: [k_z], dofs: [vz], rate: 0.4}
      - {kernels: [c_2, s_2], dofs: [wz], rate: 0.3}
    thesis:
      - {kernels: [k_x], dofs: [vx], rate: 0.15}
      - {kernels: [k_y], dofs: [vy], rate: 0.15}
      - {kernels: [k_z], dofs: [vz], rate: 0.4}
      - {kernels: [k_theta], dofs: [wz], rate: 0.3}
  stop: {position_cm: 0.02, roll_deg: 0.05, hold: 3}
  steps: 300
  max_step: {position_cm: 1.0, roll_deg: 2.0}
  success: {position_cm: 0.5, roll_deg: 1.0}   # converged: stopped, and final errors at most these
  thesis: {initial_position_cm: [8.94, 0.48], initial_roll_deg: [12.01, 3.15],
           final_position_cm: [0.44, 0.21], final_roll_deg: [0.56, 0.39]}
