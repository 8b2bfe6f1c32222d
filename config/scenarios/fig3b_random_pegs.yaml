# Fig. 3(b) / Fig. 10: the randomised peg board of Section VI. The braided sleeve's isotropic
# friction keeps the snake from moving without the pegs. Pegs are placed at random (seeded)
# with at least 8 cm of free space between any two (the snake is 5 cm thick), none within
# 0.3 m of the start centroid or closer than 2 cm to the starting body. A trial ends after
# two minutes or when the front half of the snake has left the pegs' convex hull.
name: fig3b_random_pegs
description: randomised peg array, 6 pegs/m^2, seeded (Fig. 3b, Fig. 10)
robot: snake
seed: 0
duration: 120.0
stop_when_out_of_pegs: true
snake: {friction_mode: isotropic, friction: 0.2}
start:
  serpenoid: {amplitude: 1.0, spatial_frequency: 1.5, phase: 0.0, joints: odd}
  position: [0.0, 0.0]
  heading: 0.0
start_clearance: 0.02
terrain:
  - type: random_pegs
    region: [-0.8, -0.8, 2.2, 0.8]
    density: 6.0          # pegs per m^2
    radius: 0.02
    height: 0.2
    min_gap: 0.08         # free gap between pegs: snake diameter 0.05 + 0.03 margin
    keep_out: [[0.0, 0.0, 0.3]]
