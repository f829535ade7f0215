# expect: expected a number or a constant expression
# field: parameters.k
name: cart_line
group: SE2
parameters:
  k: fast
system:
  drift: [1, 0, 0]
  inputs:
    w: [0, 0, 1]
task: (1 - e1.T @ R.T @ e1) + 0.5 * (e2.T @ p)**2
