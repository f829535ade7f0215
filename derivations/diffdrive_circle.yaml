# Differential-drive robot following a circle of radius rho about the origin, clockwise:
# thesis 5.5.3. The kinematics on SE(2) are not given: they are derived from the Lagrangian
# and the no-slip constraints of the 'mechanics:' block (Lagrangian reduction, 5.5.1), then
# reduced by the task (5.3.2) and backstepped to wheel torques.
name: diffdrive_circle
description: Differential-drive robot following a circle of radius rho, wheel torques as inputs (thesis 5.5.3).
group: SE2
parameters:
  m: 1            # kg, mass of the robot
  J: 0.5          # kg m^2, inertia of the robot about its vertical axis
  J_w: 0.05       # kg m^2, inertia of each wheel about its axle
  rho_w: 0.2      # m, wheel radius
  w: 0.5          # m, half the distance between the wheels
  rho: 1          # m, circle radius
  k: 1            # 1/s, gain of the kinematic (reduced) controller
  k_b: 2          # 1/s, gain of the backstepping
mechanics:
  shape: [sigma1, sigma2]          # wheel angles (rad); velocities sigma1_dot, sigma2_dot
  body_velocity: [vx, vy, omega]   # g^-1 dg/dt, translation first: m/s, m/s, rad/s
  kinetic_energy: 0.5*m*(vx**2 + vy**2) + 0.5*J*omega**2 + 0.5*J_w*(sigma1_dot**2 + sigma2_dot**2)
  constraints:                     # each = 0: the wheels roll without slipping
    - vy                                   # no sideways slip
    - vx + w*omega - rho_w*sigma1_dot      # wheel 1, on the right (body y = -w)
    - vx - w*omega - rho_w*sigma2_dot      # wheel 2, on the left (body y = +w)
  torques: [tau1, tau2]            # N m, motor torques on sigma1, sigma2
  nominal: {vx: 1}                 # the kinematic law holds the forward speed at 1 m/s
  gain: k_b
# zero when the circle's centre is at rho*e2 in the body frame
task: 0.5 * norm(rho * e2 - R.T @ p)**2
study:
  random:
    kind: mechanics_random
    runs: 100
    horizon: 40                    # s
    position_range: 3              # m, initial x, y uniform in [-3, 3]
    speed_range: 10                # rad/s, initial wheel speeds uniform in [-10, 10]
    tolerance: 1e-3                # converged: phi_B and |nu - phi_kin|^2/2 below this at the end
