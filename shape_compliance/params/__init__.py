"""Parameters: the schemas (generate_parameter_library's form), their loader, the controller's
configuration and the node parameter files. No ROS here.
"""
