# Fig. 5: independent amplitude compliance in three static windows (config/controllers/fig5_windows.yaml).
# From 2 s to 5 s forces near the head and the middle (the crests under windows 1 and 2),
# from 6 s to 8 s near the middle and the tail (windows 2 and 3). Each pair is balanced, as
# two hands pressing toward the body's axis.
name: fig5_windows_push
description: pushes near head and middle (2-5 s), then middle and tail (6-8 s) (Fig. 5)
robot: snake
seed: 0
duration: 10.0
snake: {friction_mode: isotropic, friction: 0.05}
start:
  controller_config: ../controllers/fig5_windows.yaml
  position: [0.0, 0.0]
  heading: 0.0
pushes:
  - {links: [3, 4, 5], start: 2.0, end: 5.0, force: 6.0, mode: flatten, ramp: 0.2,
     balance: true, line: principal}
  - {links: [9, 10, 11], start: 2.0, end: 5.0, force: 6.0, mode: flatten, ramp: 0.2,
     balance: true, line: principal}
  - {links: [9, 10, 11], start: 6.0, end: 8.0, force: 6.0, mode: flatten, ramp: 0.2,
     balance: true, line: principal}
  - {links: [15, 16, 17], start: 6.0, end: 8.0, force: 6.0, mode: flatten, ramp: 0.2,
     balance: true, line: principal}
