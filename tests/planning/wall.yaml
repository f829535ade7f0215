# A test scenario for the planner (tests/test_planning.py): a wall straight ahead of the entry
# point, a target behind it; 1/kappa = 61 mm as in the thesis's Figure 4.5.
name: planner_wall
group: SE3
parameters:
  kappa: 1/61     # 1/mm
time: insertion
chart: zyx_fixed
system:
  inputs:
    v: [0, 0, 1, kappa, 0, 0]
    w: [0, 0, 0, 0, 0, 1]
output: p[0]
task: (1 - e1.T @ R.T @ e1) + 0.5 * (e1.T @ p)**2
planner:
  method: shortest
  start: [0, 0, 0]
  bevel: 1
  target: {center: [0, 110], radius: 3}
  obstacles:
    - [[-6, 50], [6, 50], [6, 58], [-6, 58]]
  workspace: [[-50, 50], [-5, 130]]
  replan_every: 10
  max_length: 180
  uncertainty: {kappa_std: 0.05, heading_std_deg: 1.0}
  nodes: 4000
  seed: 1
