# Fig. 2 (Section IV-A): whole-body amplitude compliance of a static serpenoid (omega = 0).
# The scenario is the demo's (shape_compliance.experiments.demo.write_bridge_params):
# balanced 'flatten' pushes on the three crests from push_start to push_end.
controller: fig2_whole_body
duration: 7.0          # s simulated
control_rate: 200.0    # Hz
physics_rate: 1000.0   # Hz (the demo's)
push_start: 1.0        # s
push_end: 3.5          # s
force: 8.0             # N per pushed module
friction: 0.05         # isotropic floor friction (smooth floor)
checks:
  min_drop: 0.05       # A_d must fall at least 5 % during the push
  recovery_s: 2.5      # and be back within 5 % of A_0 this long after release
