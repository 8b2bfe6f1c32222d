"""The rules around the control loop, free of ROS: what the nodes decide besides the shape.

- :mod:`.input_gate`: which joint states are integrated (names, lengths, finite efforts);
- :mod:`.watchdog`: stale feedback, and what the loop does about it;
- :mod:`.goal_envelope`: which planner goals are accepted;
- :mod:`.tick_clock`: the step of each tick, and time going backwards;
- :mod:`.deadline`: when each tick of a control thread is due, and its overruns;
- :mod:`.loop_health`: the diagnostics of the loop, as values and a level.

Time is injected (integer nanoseconds on the node's clock), so each rule is tested in-process.
"""
