# A task that every element of SO(3) leaves unchanged: |R e1|^2 = 1 on the whole group (though
# it is not constant as a polynomial in R11..R33). reduce must refuse it with one line.
name: whole_group
description: Constant task on SO(3), |R e1|^2 (H = G); must be refused.
group: SO3
system:
  inputs:
    wx: [1, 0, 0]         # rad/s about body x
task: norm(R @ e1)**2
