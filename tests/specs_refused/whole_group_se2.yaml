# A task that every element of SE(2) leaves unchanged: dot(R^T e1, R^T e1) = 1 on the whole
# group, plus 0 * p[0]. reduce must refuse it with one line.
name: whole_group_se2
description: Constant task on SE(2) (H = G); must be refused.
group: SE2
system:
  drift: [1, 0, 0]
  inputs:
    w: [0, 0, 1]          # rad/s
task: dot(R.T @ e1, R.T @ e1) + 0 * p[0]
