# The SEA hexapod standing on flat ground in the nominal stance of config/controllers/fig9_hexapod.yaml,
# for an hour (the simulation launch's robot:=hexapod).
name: hexapod_stand
description: hexapod in its nominal stance on flat ground, no terrain
robot: hexapod
seed: 0
duration: 3600.0   # an hour; the bridge's duration parameter overrides it
start:
  controller_config: ../controllers/fig9_hexapod.yaml
  position: [0.0, 0.0]
  heading: 0.0
