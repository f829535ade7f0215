# Kernel-based visual servoing: depth (thesis Chapter 6). Run the 10 trials:
#   lie-reduce simulate derivations/kbvs_depth.yaml --study trials --json --save depth.npz
#   lie-reduce simulate derivations/kbvs_depth.yaml --study thesis   # the thesis's kernels
name: kbvs_depth
description: >
  The camera moves along its optical axis (6.2.3, 6.4.2), servoed by (6.10) on the magnitude of the FFT.
group: SE3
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
  dofs: [vz]
  initial: {position_cm: [8.02, 4.52]}      # the thesis's offsets (mean, std)
  kernels:
    k_z: {domain: fourier, k: "exp(-(v1**2 + v2**2) / 8)"}          # the thesis's, in bins
  kernel_sets:
    default:
      - {kernels: [k_z], dofs: [vz], rate: 0.3}
    thesis:
      - {kernels: [k_z], dofs: [vz], rate: 0.3}
  stop: {position_cm: 0.02, roll_deg: 0.05, hold: 3}
  steps: 300
  max_step: {position_cm: 1.0, roll_deg: 2.0}
  success: {position_cm: 0.5, roll_deg: 1.0}   # converged: stopped, and final errors at most these
  thesis: {initial_position_cm: [8.02, 4.52], final_position_cm: [0.06, 0.065]}
