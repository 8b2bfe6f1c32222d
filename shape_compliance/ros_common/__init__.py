"""ROS helpers every node of this project uses: spinning, exit codes, parameters from schemas.

Nodes (``shape_compliance.nodes``, ``sim_bridge.bridge_node``) import from here; nothing here
imports a node, the factory or the experiments (``container`` loads node classes by name).
"""
