# The SEA hexapod standing on flat ground in the nominal stance of config/fig9_hexapod.yaml,
# for as long as the bridge runs (the simulation launch's robot:=hexapod).
name: hexapod_stand
description: hexapod in its nominal stance on flat ground, no terrain, no end
robot: hexapod
seed: 0
duration: 0.0
start:
  controller_config: ../fig9_hexapod.yaml
  position: [0.0, 0.0]
  heading: 0.0
