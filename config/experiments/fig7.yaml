# Fig. 7 (Section IV-C): the Fig. 6 torsional controller with the wave travelling (omega = 1)
# over a seeded rock pile, compliant vs the same gait held open loop (rigid), on the same
# pile per trial. Scenario config/scenarios/fig7_rock_pile.yaml (60 boxes and spheres under a
# 12 cm mound, 0.7 m in radius, ahead of the snake); controller
# config/controllers/fig7_torsional_rocks.yaml. Trial i uses pile seed (base seed + i) for both variants.
controller: fig7_torsional_rocks
scenario: fig7_rock_pile
trials: 3
duration: 60.0         # s simulated: ~9.5 wave periods; ~15 s wall per run on one core
control_rate: 200.0    # Hz
pose_rate: 20.0        # Hz
variants:              # the first is compared with the last (rigid)
  - {label: torsional compliance}
  - {label: no compliance, open_loop: true}
