# The example planner's parameters, in generate_parameter_library's form. It has none: the
# plan comes from its command line (gait_planner --help). Declared from this file all the
# same, so that a parameter given to it by mistake is reported with the nearest known name.
gait_planner: {}
