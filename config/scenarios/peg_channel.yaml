# A peg channel for the open-loop serpenoid (eta = 1.5, A = 1, omega = 1 as in Fig. 10): one
# row of pegs on either side of the centre line, each peg inside a bend of the starting wave
# (the body pushes off them as the wave travels back), and a wall of pegs on either side that
# keeps the snake from turning out of the channel. With isotropic friction the snake makes no
# progress without pegs. The pegs were placed for the first, soft model of the modules (there
# the open-loop wave went ~0.4 m forward in its first cycle); with the real position loop the
# rigid open-loop wave jams against them (-0.05 to +0.23 m per cycle for the rows shifted by
# up to 3 cm), and the compliant nine-window controller goes 0.21 m in two cycles.
name: peg_channel
description: slalom pegs inside the bends plus side walls, for the open-loop serpenoid
robot: snake
seed: 0
duration: 12.566370614359172   # two wave cycles at omega = 1
snake: {friction_mode: isotropic, friction: 0.2}
start:
  serpenoid: {amplitude: 1.0, spatial_frequency: 1.5, phase: 0.0, joints: odd}
  position: [0.0, 0.0]
  heading: 0.0
start_clearance: 0.0
terrain:
  # Inside the +y bends (crest x = 0.295 + 0.611 k) and the -y bends (x = -0.009 + 0.611 k).
  - {type: peg_grid, origin: [-1.538, 0.029], spacing: [0.611, 1.0], counts: [11, 1],
     radius: 0.02}
  - {type: peg_grid, origin: [-1.842, -0.062], spacing: [0.611, 1.0], counts: [11, 1],
     radius: 0.02}
  # Side walls, 0.18 m either side of the wave's centre line y = -0.017.
  - {type: peg_grid, origin: [-1.5, 0.163], spacing: [0.1, 1.0], counts: [55, 1],
     radius: 0.02}
  - {type: peg_grid, origin: [-1.5, -0.197], spacing: [0.1, 1.0], counts: [55, 1],
     radius: 0.02}
