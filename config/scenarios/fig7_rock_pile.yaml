# Fig. 7: locomotion over an unknown rock pile with torsional compliance and a travelling wave
# (config/controllers/fig7_torsional_rocks.yaml, omega = 1). A seeded heap of 60 boxes and spheres, 5 to
# 15 cm, under a mound 12 cm high and 0.7 m in radius, centred 0.5 m ahead of the snake.
name: fig7_rock_pile
description: seeded rock pile of boxes and spheres ahead of the snake (Fig. 7)
robot: snake
seed: 0
duration: 60.0
# Anisotropic (wheel-like) floor friction: the rock-pile runs of Section IV-C were without the
# braided sleeve of the peg experiments (Section VI). On an isotropic floor the serpenoid
# drifts backward and both variants slide off the pile's edge (docs/results/README.md).
snake: {friction_mode: anisotropic}
start:
  controller_config: ../controllers/fig7_torsional_rocks.yaml
  position: [-0.4, 0.0]
  heading: 0.0
terrain:
  - {type: rock_pile, center: [0.5, 0.0], radius: 0.7, height: 0.12, count: 60,
     size: [0.05, 0.15], shapes: [box, sphere], friction: 1.0}
