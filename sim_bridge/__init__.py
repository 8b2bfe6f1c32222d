"""Series-elastic robots on PyBullet or MuJoCo: SEA modules, robot models and the bridge."""
