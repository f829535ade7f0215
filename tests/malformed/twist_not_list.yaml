# expect: expected a twist
# field: system.inputs.w
name: cart_line
group: SE2
parameters:
  k: 1            # 1/s
system:
  drift: [1, 0, 0]
  inputs:
    w: 1
task: (1 - e1.T @ R.T @ e1) + 0.5 * (e2.T @ p)**2
