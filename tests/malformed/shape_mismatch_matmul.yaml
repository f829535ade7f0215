# expect: inner sizes
# field: task
name: cart_line
group: SE2
parameters:
  k: 1            # 1/s
system:
  drift: [1, 0, 0]
  inputs:
    w: [0, 0, 1]
task: p @ p
