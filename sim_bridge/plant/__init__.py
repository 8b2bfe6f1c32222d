"""The simulated robot with no ROS: SEA modules, the snake and hexapod models, terrain,
scenarios, the robots' descriptions and the physics engines behind the simulator.

The bridge node and its run state (pacing, commands, faults, metrics) are one level up.
"""
