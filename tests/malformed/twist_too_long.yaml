# expect: a twist on SE2 has 3 entries
# field: system.drift
name: cart_line
group: SE2
parameters:
  k: 1            # 1/s
system:
  drift: [1, 0, 0, 0]
  inputs:
    w: [0, 0, 1]
task: (1 - e1.T @ R.T @ e1) + 0.5 * (e2.T @ p)**2
