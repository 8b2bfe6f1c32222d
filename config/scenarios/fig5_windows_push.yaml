# Fig. 5 (Section IV-B): independent amplitude compliance in three static windows
# (config/controllers/fig5_windows.yaml) on a smooth floor. Each pushed window gets a balanced
# three-point bend in the ground plane: hands press its crest toward the body's axis and
# hold its flanks (the inflection points either side), fixed in the world at the start.
# Body b is module b + 1 (0 = head). In the nominal pose the crests under the windows are
# bodies 2-4, 8-10 and 14-16, the inflection points bodies 1, 6, 12 and 17; the end windows
# are held at the head and tail bodies 0 and 18 (a longer lever than bodies 1 and 17, like the
# middle one). From 2 s to 5 s the windows near the head and the middle are bent, from 6 s
# to 8 s those near the middle and the tail.
name: fig5_windows_push
description: three-point bends of the head and middle windows (2-5 s), then the middle and tail ones (6-8 s) (Fig. 5)
robot: snake
seed: 0
duration: 10.0
physics_rate: 1000.0
snake: {friction_mode: isotropic, friction: 0.05}
start:
  controller_config: ../controllers/fig5_windows.yaml
  position: [0.0, 0.0]
  heading: 0.0
pushes:
  - {mode: bend, links: [2, 3, 4], flanks: [0, 6], start: 2.0, end: 5.0, force: 8.0,
     ramp: 0.2, balance: true}
  - {mode: bend, links: [8, 9, 10], flanks: [6, 12], start: 2.0, end: 5.0, force: 8.0,
     ramp: 0.2, balance: true}
  - {mode: bend, links: [8, 9, 10], flanks: [6, 12], start: 6.0, end: 8.0, force: 8.0,
     ramp: 0.2, balance: true}
  - {mode: bend, links: [14, 15, 16], flanks: [12, 18], start: 6.0, end: 8.0, force: 8.0,
     ramp: 0.2, balance: true}
