# Fig. 3(a): the snake in a structured (regular) peg array. A square grid, 0.2 m pitch, of
# 2 cm pegs; the snake starts in the nominal Fig. 10 wave (eta = 1.5, A = 1) along +x with its
# centroid at the origin; pegs that would touch the starting body are left out.
name: fig3a_peg_grid
description: regular peg array, 0.2 m square grid (Fig. 3a)
robot: snake
seed: 0
duration: 120.0
stop_when_out_of_pegs: true
snake: {friction_mode: isotropic, friction: 0.2}
start:
  serpenoid: {amplitude: 1.0, spatial_frequency: 1.5, phase: 0.0, joints: odd}
  position: [0.0, 0.0]
  heading: 0.0
start_clearance: 0.005
terrain:
  - {type: peg_grid, origin: [-1.5, -0.6], spacing: [0.2, 0.2], counts: [21, 7],
     radius: 0.02, height: 0.2}
