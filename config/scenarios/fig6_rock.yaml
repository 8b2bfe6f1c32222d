# Fig. 6: the snake in its static planar wave (config/controllers/fig6_torsional.yaml, phi = 0) laid on a
# 10 cm rock that carries its middle; head and tail, ~0.3 m each, are cantilevered out.
# Torsional compliance then twists the windows so the body conforms to the rock.
name: fig6_rock
description: snake resting on a rock, head and tail cantilevered (Fig. 6)
robot: snake
seed: 0
duration: 5.0
snake: {friction_mode: isotropic, friction: 0.3}
start:
  controller_config: ../controllers/fig6_torsional.yaml
  position: [0.0, 0.0]
  heading: 0.0
  # z: on top of the rock (found from the terrain)
terrain:
  - {type: box, position: [0.0, -0.02, 0.05], size: [0.36, 0.3, 0.1], friction: 1.0}
