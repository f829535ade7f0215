# Kernel-based visual servoing, 2D translation (thesis 6.2.2, experiments 6.4.1).
# The camera translates parallel to a natural texture that fills its view; the controller sees
# only kernel measurements of the image. Run the 10 trials:
#   lie-reduce simulate derivations/kbvs_xy.yaml --study trials --json --save xy.npz
#   lie-reduce simulate derivations/kbvs_xy.yaml --study thesis     # the thesis's kernels
#   lie-reduce simulate derivations/kbvs_xy.yaml --study domain --save domain.npz
#   lie-reduce simulate derivations/kbvs_xy.yaml --study width --save width.npz
name: kbvs_xy
description: >
  Eye-in-hand camera on a 6-DOF kinematic robot (velocity inputs), moved in x and y parallel
  to a textured plane 60 cm away, servoed back to the goal view by kernel measurements.
group: SE3
parameters: {sigma: 70}     # px, the width of the default kernels (the kbvs_sweep study varies it)
system:
  inputs: {vx: [1, 0, 0, 0, 0, 0], vy: [0, 1, 0, 0, 0, 0], vz: [0, 0, 1, 0, 0, 0],
           wx: [0, 0, 0, 1, 0, 0], wy: [0, 0, 0, 0, 1, 0], wz: [0, 0, 0, 0, 0, 1]}
# the goal pose (what the reported errors measure; the controllers see only images)
task: 0.5 * dot(p, p) + (1 - e1.T @ R @ e1)
study:
  trials: {kind: kbvs, kernels: default}
  thesis: {kind: kbvs, kernels: thesis}
  # the thesis's kernels and its Jacobian of (6.7) as written, for an infinite image
  literal: {kind: kbvs, kernels: thesis, jacobian: infinite}
  # beyond the thesis: success rate against the initial offset per DOF, and the width trade-off
  domain: {kind: kbvs_domain, trials: 4, offsets: {vx: [4, 8, 12, 16, 20], vy: [4, 8, 12, 16, 20]}}
  width: {kind: kbvs_sweep, parameter: sigma, values: [35, 50, 70, 90, 110], trials: 4,
          initial: {position_cm: [14, 1]}}
kbvs:
  camera: {height: 480, width: 640, focal_px: 600}
  scene: {image: astronaut, width_cm: 110, depth_cm: 60}
  noise: 2.0                 # grey levels, Gaussian, on every frame and on the goal image
  dofs: [vx, vy]
  initial: {position_cm: [6.98, 0.72]}      # the thesis's offsets: 6.98 +- 0.72 cm
  kernels:
    # four compact 2-D Gaussians, sigma 70 px at (+-100, +-100) px
    g_pp: {domain: image, k: "exp(-((w1 - 100)**2 + (w2 - 100)**2) / (2 * sigma**2))"}
    g_pm: {domain: image, k: "exp(-((w1 - 100)**2 + (w2 + 100)**2) / (2 * sigma**2))"}
    g_mp: {domain: image, k: "exp(-((w1 + 100)**2 + (w2 - 100)**2) / (2 * sigma**2))"}
    g_mm: {domain: image, k: "exp(-((w1 + 100)**2 + (w2 + 100)**2) / (2 * sigma**2))"}
    # the thesis's: 1-D Gaussians, mu = -100 px, sigma = 70 px, constant along the other axis
    k_x: {domain: image, k: "exp(-(w1 + 100)**2 / (2 * 70**2)) / (sqrt(2 * pi) * 70)"}
    k_y: {domain: image, k: "exp(-(w2 + 100)**2 / (2 * 70**2)) / (sqrt(2 * pi) * 70)"}
  kernel_sets:
    default:
      - {kernels: [g_pp, g_pm, g_mp, g_mm], dofs: [vx, vy], rate: 0.25}
    thesis:
      - {kernels: [k_x], dofs: [vx], rate: 0.25}
      - {kernels: [k_y], dofs: [vy], rate: 0.25}
  stop: {position_cm: 0.02, hold: 3}
  steps: 200
  max_step: {position_cm: 1.0}
  success: {position_cm: 0.5}     # converged: stopped, and the final error at most this
  thesis: {initial_position_cm: [6.98, 0.72], final_position_cm: [0.31, 0.15]}
