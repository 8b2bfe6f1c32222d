# Fig. 2: whole-body amplitude compliance of a static serpenoid (omega = 0, A = 0.8,
# eta = 1.5, config/controllers/fig2_whole_body.yaml). From 1 s to 3.5 s hands press the three crests
# toward the body's axis (balanced: no net force or yaw moment, so the snake is bent, not
# shoved); on a smooth floor (friction 0.05).
name: fig2_push
description: crest pushes on a static serpenoid, 1 s to 3.5 s (Fig. 2)
robot: snake
seed: 0
duration: 7.0
snake: {friction_mode: isotropic, friction: 0.05}
start:
  controller_config: ../controllers/fig2_whole_body.yaml
  position: [0.0, 0.0]
  heading: 0.0
pushes:
  - {links: [3, 4, 5], start: 1.0, end: 3.5, force: 8.0, mode: flatten, ramp: 0.2,
     balance: true, line: principal}
  - {links: [9, 10, 11], start: 1.0, end: 3.5, force: 8.0, mode: flatten, ramp: 0.2,
     balance: true, line: principal}
  - {links: [15, 16, 17], start: 1.0, end: 3.5, force: 8.0, mode: flatten, ramp: 0.2,
     balance: true, line: principal}
