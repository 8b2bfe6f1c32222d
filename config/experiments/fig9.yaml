# Fig. 9 (Section V): the anti-compliant hexapod (F = F_g - J^T tau_ext, joint torques only)
# on a platform that rises under its left feet. Scenario config/scenarios/fig9_platform.yaml
# (platform 5 cm up from 2.0 s to 2.3 s; the figure reads its times from there), controller
# config/controllers/fig9_hexapod.yaml.
controller: fig9_hexapod
scenario: fig9_platform
duration: 8.0          # s simulated
control_rate: 200.0    # Hz
settle_after: 4.0      # s: the roll is compared from here to the end
calibrate_gravity: true   # F_g from an open-loop stance on flat ground (0 s to 1.95 s) ...
calibration_skip: 1.0     # ... averaged after this settling time [s]
variants:              # the first is checked against the last (rigid)
  - {label: anti-compliant}
  - {label: anti-compliant K/10, overrides: {stiffness: [1.0]}}
  - {label: no compliance, open_loop: true}
checks:
  max_roll_ratio: 0.5  # compliant |roll| at most half the rigid body's
