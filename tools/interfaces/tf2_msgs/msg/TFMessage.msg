# The /tf and /tf_static message of ROS 2's tf2_msgs, field for field, for the PyPI venv only.
geometry_msgs/TransformStamped[] transforms
