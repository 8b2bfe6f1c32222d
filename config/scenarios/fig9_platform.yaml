# Fig. 9: the anti-compliant hexapod (config/controllers/fig9_hexapod.yaml) standing in its nominal stance;
# at 2 s the platform under its left feet (legs 1, 3, 5) rises 5 cm within 0.3 s.
name: fig9_platform
description: hexapod with a platform under its left feet rising 5 cm at 2 s (Fig. 9)
robot: hexapod
seed: 0
duration: 8.0
start:
  controller_config: ../controllers/fig9_hexapod.yaml
  position: [0.0, 0.0]
  heading: 0.0
terrain:
  - {type: platform, center: [0.0, 0.3358], size: [0.45, 0.14], thickness: 0.2,
     initial_height: 0.0, height: 0.05, start: 2.0, end: 2.3}
