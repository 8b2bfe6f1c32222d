"""PyBullet stand-in for series-elastic robots: SEA modules, robot models and the bridge node."""
