# Fig. 2 (Section IV-A): whole-body amplitude compliance of a static serpenoid (omega = 0).
# The world, the pushes included, is the scenario config/scenarios/fig2_push.yaml: balanced
# 'flatten' pushes on the three crests, on a smooth floor; the push interval the analysis
# reads is the scenario's.
controller: fig2_whole_body
scenario: fig2_push
duration: 7.0          # s simulated
control_rate: 200.0    # Hz
variants:
  - {label: whole-body serpenoid}
checks:
  min_drop: 0.05       # A_d must fall at least 5 % during the push
  recovery_s: 2.5      # and be back within 5 % of A_0 this long after release
