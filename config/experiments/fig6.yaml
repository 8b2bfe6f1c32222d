# Fig. 6 (Section IV-C, eqs. 17-18): independent torsional compliance in three static windows
# (W = 3, psi = pi/6, eta = 1.5, omega = 0, mu = pi/3, pi, 5 pi/3, A_k = 1, phi_k(0) = 0).
# Scenario config/scenarios/fig6_rock.yaml: the planar wave laid on a 10 cm box rock that
# carries its middle, head and tail (~0.3 m each) cantilevered out. Controller
# config/controllers/fig6_torsional.yaml (DMP, K = 10 per twist).
controller: fig6_torsional
scenario: fig6_rock
duration: 5.0          # s simulated (the paper's picture of the conformed body is at 3 s)
control_rate: 200.0    # Hz
pose_rate: 50.0        # Hz, body poses for the side view
final_window: 0.5      # s: the final pose is the mean over the last this many seconds
contact_tolerance: 0.005   # m: a module touches what is under it within this clearance
variants:              # the first is checked against the last (rigid)
  - {label: torsional compliance}
  - {label: no compliance, open_loop: true}
checks:
  # The compliant body's cantilevered modules (those not over the rock at t = 0) end at least
  # this much lower, on average, than the rigid body's: 10 % of the rock's height, well above
  # the sub-millimetre scatter of resting contacts. Chosen before any run.
  min_lowering: 0.01   # m
