# A test scenario like the thesis's Figure 4.5 (tests/test_planning.py, the benchmark): three
# polygon obstacles between the entry point and a 3 mm target; 1/kappa = 61 mm as there.
name: planner_fig45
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
  method: roadmap
  start: [0, 0, 0]
  bevel: 1
  target: {center: [18, 115], radius: 3}
  obstacles:
    - [[-3, 30], [12, 30], [12, 40], [-3, 40]]           # straight ahead of the entry
    - [[14, 60], [40, 60], [40, 72], [24, 72], [24, 84], [14, 84]]   # an L, not convex
    - [[-40, 70], [-4, 70], [0, 82], [-40, 82]]
  workspace: [[-60, 60], [0, 140]]
  replan_every: 10
  max_length: 200
  uncertainty: {kappa_std: 0.05, heading_std_deg: 1.0}
