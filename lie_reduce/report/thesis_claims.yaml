# What the thesis (Kallem, "Vision-Based Control on Lie Groups with Application to Needle
# Steering") states for each bundled system: quotations, not results of ours. The report puts
# each beside the value at `ours` (a path into this run's JSON of reduce / design / codegen /
# studies) and compares them as `compare` says; `reason` is shown only where they differ.
#
#   compare: number (|ours - thesis| <= tolerance), exact (equal), expression (sympy: equal,
#            else equal up to the gain or a factor free of the state), conditions (the two
#            systems of inequalities agree on random samples of `sample`), equilibria
#   thesis:  a number, or expressions in the thesis's symbols; `substitute` maps them to ours,
#            and the spec's parameter values are put in where a number is compared
cart_line:
  - {what: dim H, section: "5.3.1", quote: "H = {translations along the x axis} ≅ R", thesis: 1, ours: reduce.subgroup.dim, compare: exact}
  - {what: dim B, section: "5.3.1", quote: "B := G/H ≅ S^1 × R", thesis: 2, ours: reduce.base.dim, compare: exact}
  - {what: holonomic constraint, section: "5.3.1", quote: "r1^2 + r2^2 = 1", thesis: ["r1**2 + r2**2 - 1"], ours: reduce.base.constraints, compare: expression}
  - {what: reduced drift, section: "(5.7)", quote: "r' = [0, 0, -r2] + [r2, -r1, 0] ω", thesis: ["0", "0", "-r2"], ours: reduce.reduced.drift, compare: expression}
  - {what: reduced input field, section: "(5.7)", quote: "r' = [0, 0, -r2] + [r2, -r1, 0] ω", thesis: ["r2", "-r1", "0"], ours: reduce.reduced.inputs.w, compare: expression}
  - {what: reconstruction, section: "(5.8)", quote: "x' = r1", thesis: ["r1"], ours: reduce.reconstruction.drift, compare: expression}
  - {what: controller, section: "(5.9)", quote: "ω = k r2 − r3", thesis: "k*r2 - r3", ours: reduce.controller.inputs.w, compare: expression}
  - {what: Lyapunov rate, section: "5.3.1", quote: "φ' = −k r2^2", thesis: "-k*r2**2", ours: reduce.controller.lyapunov_rate, compare: expression}
  - {what: equilibria, section: "5.3.1", quote: "r = [1 0 0] is stable and the other one is a saddle", thesis: [[[1, 0, 0], stable], [[-1, 0, 0], saddle]], ours: reduce.controller.equilibria, compare: equilibria}
cart_circle:
  - {what: dim H, section: "5.3.2", quote: "H = {(R, p) : p = 0} ≅ SO(2)", thesis: 1, ours: reduce.subgroup.dim, compare: exact}
  - {what: dim B, section: "5.3.2", quote: "B := SE(2)/SO(2) ≅ R^2", thesis: 2, ours: reduce.base.dim, compare: exact}
  - {what: reduced drift, section: "(5.10)", quote: "r' = [1, 0] + [[0, 1], [−1, 0]] r ω", thesis: ["1", "0"], ours: reduce.reduced.drift, compare: expression}
  - {what: reduced input field, section: "(5.10)", quote: "r' = [1, 0] + [[0, 1], [−1, 0]] r ω", thesis: ["r2", "-r1"], ours: reduce.reduced.inputs.w, compare: expression}
  - {what: reconstruction, section: "(5.11)", quote: "θ' = ω", thesis: ["1"], ours: reduce.reconstruction.inputs.w, compare: expression}
  - {what: controller, section: "(5.12)", quote: "ω = −(1 + r1 k)/ρ", thesis: "-(1 + r1*k)/rho", ours: reduce.controller.inputs.w, compare: expression,
     reason: "the tool's law is the thesis's with the gain k scaled by rho^2 (damping u = -a - k L_f phi_B on the spec's phi); the same at rho = 1"}
  - {what: Lyapunov rate, section: "5.3.2", quote: "φ' = −k r1^2", thesis: "-k*r1**2", ours: reduce.controller.lyapunov_rate, compare: expression}
  - {what: equilibria, section: "5.3.2", quote: "the invariant subset ... consists of only r = [0 ρ]", thesis: [[["0", "rho"], stable]], ours: reduce.controller.equilibria, compare: equilibria}
needle_plane_parallel:
  - {what: dim H, section: "5.4.1", quote: "H = SO(2) ⊛ R^3 ≅ SE(2) × R", thesis: 4, ours: reduce.subgroup.dim, compare: exact}
  - {what: dim B, section: "5.4.1", quote: "B := G/H = S^2", thesis: 2, ours: reduce.base.dim, compare: exact}
  - {what: holonomic constraint, section: "5.4.1", quote: "r1^2 + r2^2 + r3^2 = 1", thesis: ["r1**2 + r2**2 + r3**2 - 1"], ours: reduce.base.constraints, compare: expression}
  - {what: reduced drift, section: "(5.13)", quote: "r' = [0, κ r3, −κ r2] + [r2, −r1, 0] ω", thesis: ["0", "kappa*r3", "-kappa*r2"], ours: reduce.reduced.drift, compare: expression}
  - {what: reduced input field, section: "(5.13)", quote: "r' = [0, κ r3, −κ r2] + [r2, −r1, 0] ω", thesis: ["r2", "-r1", "0"], ours: reduce.reduced.inputs.w, compare: expression}
  - {what: controller, section: "(5.15)", quote: "ω = k r2", thesis: "k*r2", ours: reduce.controller.inputs.w, compare: expression}
  - {what: Lyapunov rate, section: "5.4.1", quote: "φ' = −k r2^2", thesis: "-k*r2**2", ours: reduce.controller.lyapunov_rate, compare: expression}
  - {what: equilibria, section: "5.4.1", quote: "r = [1 0 0] ... is stable, and the other equilibrium point unstable", thesis: [[[1, 0, 0], stable], [[-1, 0, 0], unstable]], ours: reduce.controller.equilibria, compare: equilibria}
needle_sphere:
  - {what: dim H, section: "5.4.2", quote: "H = SO(3)", thesis: 3, ours: reduce.subgroup.dim, compare: exact}
  - {what: dim B, section: "5.4.2", quote: "B := G/H = R^3", thesis: 3, ours: reduce.base.dim, compare: exact}
  - {what: reduced drift, section: "(5.16)", quote: "r' = [0, κ r3, 1 − κ r2] + [r2, −r1, 0] ω", thesis: ["0", "kappa*r3", "1 - kappa*r2"], ours: reduce.reduced.drift, compare: expression}
  - {what: reduced input field, section: "(5.16)", quote: "r' = [0, κ r3, 1 − κ r2] + [r2, −r1, 0] ω", thesis: ["r2", "-r1", "0"], ours: reduce.reduced.inputs.w, compare: expression}
  - {what: reconstruction, section: "(5.17)", quote: "R^−1 R' = κ ê1 + ê3 ω", thesis: ["kappa", "0", "0"], ours: reduce.reconstruction.drift, compare: expression}
  - {what: controller, section: "(5.18)", quote: "ω = −k(d r2 + ρ r1), d = sqrt(ρ^2 − ϱ^2), ϱ = 1/κ", thesis: "-k*(d*r2 + rho*r1)", substitute: {d: "sqrt(rho**2 - 1/kappa**2)"}, ours: reduce.controller.inputs.w, compare: expression,
     reason: "(5.18) prints rho where varrho = 1/kappa is needed: the thesis's own rate phi' = omega (d r2 + varrho r1) is -(d r2 + varrho r1)^2 only for omega = -(d r2 + varrho r1); with varrho the law is the tool's up to the gain"}
  - {what: Lyapunov rate, section: "5.4.2", quote: "φ' = ω(d r2 + ϱ r1) = −(d r2 + ϱ r1)^2", thesis: "-(d*r2 + r1/kappa)**2", substitute: {d: "sqrt(rho**2 - 1/kappa**2)"}, ours: reduce.controller.lyapunov_rate, compare: expression}
  - {what: equilibria, section: "5.4.2", quote: "makes the base variable r converge to [−d ϱ 0]", thesis: [[["-sqrt(rho**2 - 1/kappa**2)", "1/kappa", "0"], stable]], ours: reduce.controller.equilibria, compare: equilibria}
needle_planar: &chapter3
  - {what: dim H, section: "3.2", quote: "the fiber space of this bundle is SE(2)", thesis: 3, ours: reduce.subgroup.dim, compare: exact}
  - {what: dim B, section: "3.2", quote: "S^2 × R = SE(3)/SE(2)", thesis: 3, ours: reduce.base.dim, compare: exact}
  - {what: reduced chart drift, section: "(3.4)", quote: "r' = [sin r2, κ sin r3, −κ cos r3 tan r2] + [0, 0, 1] u", thesis: ["sin(r2)", "kappa*sin(r3)", "-kappa*cos(r3)*tan(r2)"], substitute: {r1: x, r2: beta, r3: gamma}, ours: reduce.chart.reduced.drift, compare: expression}
  - {what: reduced chart input field, section: "(3.4)", quote: "r' = [sin r2, κ sin r3, −κ cos r3 tan r2] + [0, 0, 1] u", thesis: ["0", "0", "1"], ours: reduce.chart.reduced.inputs.w, compare: expression}
  - {what: chart singular set, section: "3.2", quote: "singularities at β = ±π/2 that cause det J = cos β = 0", thesis: ["cos(beta)"], ours: reduce.chart.singular_set, compare: expression}
  - {what: linearising coordinates s, section: "(3.5)", quote: "s = [r1, sin r2, κ cos r2 sin r3]", thesis: ["r1", "sin(r2)", "kappa*cos(r2)*sin(r3)"], substitute: {r1: x, r2: beta, r3: gamma}, ours: design.feedback_linearization.coordinates, compare: expression}
  - {what: input transform ν, section: "(3.6)", quote: "ν = −κ^2 sin r2 + κ cos r2 cos r3 u", thesis: "-kappa**2*sin(r2) + kappa*cos(r2)*cos(r3)*u", substitute: {r2: beta, r3: gamma, u: w}, ours: design.feedback_linearization.nu, compare: expression}
  - {what: A of (3.7), section: "(3.7)", quote: "A = [[0, 1, 0], [0, 0, 1], [0, 0, 0]]", thesis: [[0, 1, 0], [0, 0, 1], [0, 0, 0]], ours: design.feedback_linearization.A, compare: exact}
  - {what: linearisation singular set, section: "3.3.2", quote: "singularities at β = ±π/2 ... the transformation from r to s also introduces singularities at γ = ±π/2", thesis: ["cos(beta)", "cos(gamma)"], ours: design.feedback_linearization.singular_set, compare: expression}
  - {what: bound on d of the region of attraction, section: "3.3.2", quote: "d < (1/2) min(1, 1/κ)", thesis: "Min(1, 1/kappa)/2", ours: design.region_of_attraction.d_bound, compare: number, tolerance: 1.0e-6,
     reason: "the ball ||s|| <= 2d must avoid the singular set |s3| = kappa cos(beta), which is kappa away from s = 0, so d < min(1, kappa)/2; with 1/kappa = 122 mm the thesis's bound is 0.5 and admits singular points"}
  - {what: "converged fraction of the 10,000-run grid", section: "3.4.1", quote: "We found that 98.56% of initial conditions converged to within ±1 mm", thesis: 0.9856, ours: studies.grid.converged_fraction, compare: number, tolerance: 0.002,
     reason: "a different observer-based controller: ours is an EKF on (x, beta, gamma) with the poles and nested saturation of the spec's design block; the thesis's Luenberger observer on s has gains it does not print (its own observer is the grid_thesis_observer study)"}
  - {what: "converged fraction with the thesis's observer on s (3.8)", section: "3.4.1", quote: "We found that 98.56% of initial conditions converged to within ±1 mm", thesis: 0.9856, ours: studies.grid_thesis_observer.converged_fraction, compare: number, tolerance: 0.002,
     reason: "the thesis does not print its observer gains; with LQG gains for the +-1 mm noise (process densities from 1e-10 to 1e-6 tried, 1e-8 best) the s-observer seeded at zero pitch and roll loses the branch of the inverse map at 90 degrees of roll in many runs (the EKF keeps it: the grid study)"}
  - {what: diverged runs of the grid, section: "3.4.1", quote: "the remaining 144 runs ... did not diverge", thesis: 0, ours: studies.grid.diverged, compare: exact}
  - {what: diverged runs with kappa off by 20 %, section: "3.4.1", quote: "using an incorrect value of κ (up to 20% error) ... the controller always converged, albeit slower", thesis: 0, ours: studies.kappa.diverged, compare: exact,
     reason: "some runs end beyond 3 mm (see the kappa study's groups); the thesis used its own observer and gains"}
  - {what: open loop of Figure 3.4 leaves the plane, section: "3.4.1, Figure 3.4", quote: "without any feedback control ... it rapidly diverged from the desired plane", thesis: 1, ours: studies.figure3_4.groups.open_loop.diverged, compare: exact}
  - {what: closed loop of Figure 3.4 reaches the plane, section: "3.4.1, Figure 3.4", quote: "our observer-based controller drove the needle to the desired plane within about 5 cm", thesis: 1, ours: studies.figure3_4.groups.closed_loop.converged, compare: exact}
needle_robust:
  - {what: robust coordinates s̄, section: "(3.10)", quote: "s̄ = [r1, sin r2, cos r2 sin r3]", thesis: ["r1", "sin(r2)", "cos(r2)*sin(r3)"], substitute: {r1: x, r2: beta, r3: gamma}, ours: design.routh_hurwitz.normal_form.coordinates, compare: expression}
  - {what: A of (3.11), section: "(3.11)", quote: "A_s̄ = [[0, 1, 0], [0, 0, κ], [0, −κ, 0]]", thesis: [["0", "1", "0"], ["0", "0", "kappa"], ["0", "-kappa", "0"]], ours: design.routh_hurwitz.normal_form.A, compare: expression}
  - {what: characteristic polynomial, section: "(3.12)", quote: "λ^3 + K3 λ^2 + (κ^2 + K2 κ) λ + K1 κ = 0", thesis: "lam**3 + K3*lam**2 + (kappa**2 + K2*kappa)*lam + K1*kappa", ours: design.routh_hurwitz.polynomial, compare: expression}
  - {what: Routh-Hurwitz conditions, section: "(3.13)", quote: "K1 > 0, K3 > 0, K2 > K1/K3 − κ", thesis: ["K1 > 0", "K3 > 0", "K2 > K1/K3 - kappa"], ours: design.routh_hurwitz.conditions, compare: conditions, sample: {K1: [-1, 1], K2: [-1, 1], K3: [-1, 1], kappa: [0.0001, 0.1]}}
  - {what: gains robust over the interval, section: "3.5", quote: "K̄ can be chosen such that it satisfies (3.13) with κ ← κ_max", thesis: ["K1 > 0", "K3 > 0", "K2 > K1/K3 - kappa_max"], substitute: {kappa_max: "12/1220"}, ours: design.routh_hurwitz.robust.gain_region, compare: conditions, sample: {K1: [0, 0.2], K2: [0, 1], K3: [0, 1]},
     reason: "K2 > K1/K3 - kappa is hardest to meet at the smallest kappa, so the conditions must hold at kappa_min = 0.8/122: gains chosen at kappa_max fail inside the interval"}
  - {what: bound on d of the region of attraction, section: "3.3.2", quote: "d < (1/2) min(1, 1/κ)", thesis: "Min(1, 1/kappa)/2", ours: design.region_of_attraction.d_bound, compare: number, tolerance: 1.0e-6,
     reason: "the ball ||s|| <= 2d must avoid the singular set |s3| = kappa cos(beta), which is kappa away from s = 0, so d < min(1, kappa)/2; with 1/kappa = 122 mm the thesis's bound is 0.5 and admits singular points"}
needle_observer:
  - {what: "asymptotic observer without noise: every error goes to zero", section: "4.3, Figure 4.3", quote: "The estimation errors converge to zero in all the six degrees of freedom", thesis: true, ours: studies.figure4_3.all_below_tolerance_at_end, compare: exact}
  - {what: "asymptotic observer with +-1 mm noise: errors stay bounded", section: "4.3, Figure 4.4", quote: "The estimation errors converge to zero in all the six degrees of freedom with a low steady-state variance", thesis: true, ours: studies.figure4_4.bounded, compare: exact}
needle_obstacles:
  - {what: "the integrated loop reaches the target", section: "4.5, Figure 4.5", quote: "With the integrated planning and control, the target is successfully reached by the needle", thesis: 1.0, ours: studies.integrated.reached_fraction, compare: number, tolerance: 0.1,
     reason: "the thesis shows one trial (reached: 1 of 1); ours is the fraction of noisy runs with random out-of-plane start errors and curvature that end inside the target, and within 0.1 of 1 is the issue's 90 % criterion"}
  - {what: "the integrated loop enters no obstacle", section: "4.5, Figure 4.5", quote: "The workspace has polygon obstacles shown in the figure as dark regions", thesis: 0, ours: studies.integrated.collided, compare: exact}
diffdrive_circle:
  - {what: mass matrix M of the shape dynamics, section: "(5.25)", quote: "M = [[J_w + m ρ_w²/4 + J ρ_w²/(4w²), m ρ_w²/4 − J ρ_w²/(4w²)], [m ρ_w²/4 − J ρ_w²/(4w²), J_w + m ρ_w²/4 + J ρ_w²/(4w²)]]", thesis: [["J_w + m*rho_w**2/4 + J*rho_w**2/(4*w**2)", "m*rho_w**2/4 - J*rho_w**2/(4*w**2)"], ["m*rho_w**2/4 - J*rho_w**2/(4*w**2)", "J_w + m*rho_w**2/4 + J*rho_w**2/(4*w**2)"]], ours: reduce.shape.mass_matrix, compare: expression}
  - {what: reconstruction (body velocity from the wheel rates), section: "(5.26)", quote: "g^{-1} ġ with ς̇1 = ρ_w/2 (σ̇1 + σ̇2) forward and ς̇2 = ρ_w/(2w) (σ̇1 − σ̇2) angular", thesis: ["rho_w/2*(sigma1_dot + sigma2_dot)", "0", "rho_w/(2*w)*(sigma1_dot - sigma2_dot)"], ours: reduce.shape.reconstruction.twist, compare: expression}
  - {what: "the robot converges to the circle", section: "5.5.3, Figure 5.4(B)", quote: "Initially the robot is away from the desired circle but with the application of the controller, it follows the circle", thesis: 1.0, ours: studies.random.converged_fraction, compare: number, tolerance: 0.0}
# Chapter 6, kernel-based visual servoing. Each set: 10 trials from random starts drawn with the
# thesis's mean and standard deviation of the initial error (kbvs.initial). The initial-error
# tolerance is 3 standard deviations of the mean of 10 such draws (3 std / sqrt(10)); the
# final-error tolerance is the thesis's own standard deviation.
kbvs_xy:
  - {what: "trials that converged, the tool's kernels (four 2-D Gaussians)", section: "6.4.1", quote: "We conducted 10 trials with random initial positions ... In all the trials, the position converged to the goal position", thesis: 10, ours: studies.trials.converged, compare: exact}
  - {what: "trials that converged, the thesis's kernels K_x, K_y", section: "6.4.1", quote: "In all the trials, the position converged to the goal position", thesis: 10, ours: studies.thesis.converged, compare: exact,
     reason: "the trials not counted ended within 0.1 mm of the goal without the stopping rule firing in the spec's 200 frames: the error read from the 1-D kernels' measurement did not stay below stop.position_cm = 0.02 cm for 3 frames; the thesis stops on a threshold of the kernel measurement itself (0.1) that it does not relate to a distance"}
  - {what: "trials that converged, the thesis's kernels with (6.7)'s Jacobian for an infinite image", section: "(6.7), 6.4.1", quote: "In all the trials, the position converged to the goal position", thesis: 10, ours: studies.literal.converged, compare: exact}
  - {what: "mean initial position error (cm)", section: "6.4.1", quote: "the mean initial position error was 6.98 cm with a standard deviation of 0.72cm", thesis: 6.98, ours: studies.trials.initial_error.position_cm.mean, compare: number, tolerance: 0.68,
     reason: &draws "the starts are drawn from the thesis's mean and standard deviation; the mean of 10 draws lies outside 3 standard deviations of its own spread"}
  - {what: "mean final position error (cm), the tool's kernels", section: "6.4.1", quote: "with a mean position error of 0.31cm and standard deviation of 0.15cm", thesis: 0.31, ours: studies.trials.final_error.position_cm.mean, compare: number, tolerance: 0.15,
     reason: &simulated "lower than the thesis's: a simulated pinhole camera on an exact kinematic robot (g <- g exp(u^) every frame) has none of the positioning error, lens distortion or lighting change of the thesis's robot and camera, and a trial stops when the error read from the kernel measurement stays below kbvs.stop (0.02 cm, 0.05 deg) for 3 frames; the thesis stops on a threshold of the measurement itself that it does not relate to a distance"}
  - {what: "mean final position error (cm), the thesis's kernels", section: "6.4.1", quote: "with a mean position error of 0.31cm and standard deviation of 0.15cm", thesis: 0.31, ours: studies.thesis.final_error.position_cm.mean, compare: number, tolerance: 0.15, reason: *simulated}
kbvs_depth:
  - {what: "trials that converged, K_z (the tool's kernel is the thesis's)", section: "6.4.2", quote: "We conducted 10 trials with random initial positions ... In all the trials, the position converged to the goal position", thesis: 10, ours: studies.trials.converged, compare: exact}
  - {what: "mean initial depth error (cm)", section: "6.4.2", quote: "the mean initial position error was 8.02cm with a standard deviation of 4.52cm", thesis: 8.02, ours: studies.trials.initial_error.position_cm.mean, compare: number, tolerance: 4.29, reason: *draws}
  - {what: "mean final depth error (cm)", section: "6.4.2", quote: "with a mean position error of 0.06cm and standard deviation of 0.065cm", thesis: 0.06, ours: studies.trials.final_error.position_cm.mean, compare: number, tolerance: 0.065, reason: *simulated}
kbvs_roll:
  - {what: "trials that converged, the tool's kernel pair g(r) cos 2phi, g(r) sin 2phi", section: "6.4.3", quote: "We conducted 10 trials with random initial positions ... In all the trials, the position converged to the goal position", thesis: 10, ours: studies.trials.converged, compare: exact}
  - {what: "trials that converged, the thesis's kernel K_theta", section: "6.4.3", quote: "In all the trials, the position converged to the goal position", thesis: 10, ours: studies.thesis.converged, compare: exact,
     reason: &cross "the cross-shaped K_theta = exp(-v1^2/8) + exp(-v2^2/8) has strips two FFT bins wide, so its measurement is dominated by the object's straight edges and is flat, or of the wrong slope, near the goal: trials stall or stop where the measurement matches the goal's about 9-14 deg away (see the study's rows; the tool's pair turns its phase by exactly 2 theta under a roll)"}
  - {what: "mean initial roll error (deg)", section: "6.4.3", quote: "the mean initial position error was 12.67° with a standard deviation of 1.51°", thesis: 12.67, ours: studies.trials.initial_error.roll_deg.mean, compare: number, tolerance: 1.43, reason: *draws}
  - {what: "mean final roll error (deg), the tool's kernels", section: "6.4.3", quote: "with a mean position error of 0.52° and standard deviation of 0.53°", thesis: 0.52, ours: studies.trials.final_error.roll_deg.mean, compare: number, tolerance: 0.53, reason: *simulated}
  - {what: "mean final roll error (deg), the thesis's kernel", section: "6.4.3", quote: "with a mean position error of 0.52° and standard deviation of 0.53°", thesis: 0.52, ours: studies.thesis.final_error.roll_deg.mean, compare: number, tolerance: 0.53, reason: *cross}
kbvs_xyz:
  - {what: "trials that converged, the tool's kernels (2-D Gaussians and K_z)", section: "6.4.4", quote: "We conducted 10 trials and in all of them the robot converged to the goal", thesis: 10, ours: studies.trials.converged, compare: exact}
  - {what: "trials that converged, the thesis's kernels K_x, K_y, K_z", section: "6.4.4", quote: "We conducted 10 trials and in all of them the robot converged to the goal", thesis: 10, ours: studies.thesis.converged, compare: exact,
     reason: &false_goal "trials not counted stopped far from the goal (about 17 cm in x-y), where the three measurements equal the goal's: the 1-D kernels, constant along the other axis, see a texture that fills the view and has other poses with the goal's measurement; the tool's 2-D Gaussians, vanishing at the image border, did not stop there (the trials study)"}
  - {what: "mean initial position error (cm)", section: "6.4.4", quote: "The initial position difference from the goal location in these 10 trials has a mean of 8.74cm with a standard deviation of 0.75cm", thesis: 8.74, ours: studies.trials.initial_error.position_cm.mean, compare: number, tolerance: 0.71, reason: *draws}
  - {what: "mean final position error (cm), the tool's kernels", section: "6.4.4", quote: "with a mean position error of 0.46cm and standard deviation of 0.2cm", thesis: 0.46, ours: studies.trials.final_error.position_cm.mean, compare: number, tolerance: 0.2, reason: *simulated}
  - {what: "mean final position error (cm), the thesis's kernels", section: "6.4.4", quote: "with a mean position error of 0.46cm and standard deviation of 0.2cm", thesis: 0.46, ours: studies.thesis.final_error.position_cm.mean, compare: number, tolerance: 0.2, reason: *false_goal}
kbvs_se2z:
  - {what: "trials that converged, the tool's kernels", section: "6.4.5", quote: "We conducted 10 trials and in all of the trials the robot converged to the goal", thesis: 10, ours: studies.trials.converged, compare: exact}
  - {what: "trials that converged, the thesis's kernels K_x, K_y, K_z, K_theta", section: "6.4.5", quote: "We conducted 10 trials and in all of the trials the robot converged to the goal", thesis: 10, ours: studies.thesis.converged, compare: exact, reason: *cross}
  - {what: "mean initial position error (cm)", section: "6.4.5", quote: "a mean of 8.94cm with a standard deviation of 0.48cm in the translational DOFs", thesis: 8.94, ours: studies.trials.initial_error.position_cm.mean, compare: number, tolerance: 0.46, reason: *draws}
  - {what: "mean initial roll error (deg)", section: "6.4.5", quote: "a mean of 12.01° with standard deviation of 3.15° in the roll DOF", thesis: 12.01, ours: studies.trials.initial_error.roll_deg.mean, compare: number, tolerance: 2.99, reason: *draws}
  - {what: "mean final position error (cm), the tool's kernels", section: "6.4.5", quote: "a mean position error of 0.44cm with standard deviation of 0.21cm", thesis: 0.44, ours: studies.trials.final_error.position_cm.mean, compare: number, tolerance: 0.21, reason: *simulated}
  - {what: "mean final roll error (deg), the tool's kernels", section: "6.4.5", quote: "mean roll error 0.56° with standard deviation of 0.39° in roll DOF", thesis: 0.56, ours: studies.trials.final_error.roll_deg.mean, compare: number, tolerance: 0.39, reason: *simulated}
  - {what: "mean final roll error (deg), the thesis's kernels", section: "6.4.5", quote: "mean roll error 0.56° with standard deviation of 0.39° in roll DOF", thesis: 0.56, ours: studies.thesis.final_error.roll_deg.mean, compare: number, tolerance: 0.39, reason: *cross}
