"""The managed (lifecycle) controller node: configure, activate, deactivate, cleanup.

    unconfigured --configure--> inactive --activate--> active
    active --deactivate--> inactive --cleanup--> unconfigured

The parameters are declared when the node is made, so they can be listed, read and set
(checked against the schema) while it is unconfigured; configure builds the controller from
the values then in force and creates the topics; activate starts integrating from the next
joint state (the robot's measured posture becomes the previous command); deactivate stops
commanding; cleanup destroys the topics. A configuration error fails `configure` with its
reason logged.
"""

import sys
from typing import Optional

from rclpy.lifecycle import LifecycleNode, LifecycleState, TransitionCallbackReturn

from shape_compliance.params.configuration import SCHEMA
from shape_compliance.nodes.controller_runtime import ControllerRuntime, topics_help
from shape_compliance.ros_common.parameters import declare_parameters
from shape_compliance.ros_common.spin import run, StopFlag
from shape_compliance.ros_common.usage import answer_command_line

SUMMARY = ('The managed shape controller node (/shape_controller): commands only while\n'
           'active (ros2 lifecycle set /shape_controller configure, then activate).')


class LifecycleControllerNode(LifecycleNode):
    """A shape controller under lifecycle management."""

    def __init__(self, stop: Optional[StopFlag] = None) -> None:
        super().__init__('shape_controller')
        declare_parameters(self, SCHEMA)
        self.runtime: Optional[ControllerRuntime] = None

    def on_configure(self, state: LifecycleState) -> TransitionCallbackReturn:
        """Build the controller from the parameters and create the topics."""
        try:
            if self.runtime is None:
                self.runtime = ControllerRuntime(self, declared=True)
            self.runtime.create_interfaces(lifecycle=True)
        except ValueError as exc:
            self.get_logger().error(f'configure failed: {exc}')
            return TransitionCallbackReturn.FAILURE
        self.get_logger().info(f'configured: {self.runtime.family} shape controller')
        return TransitionCallbackReturn.SUCCESS

    def on_activate(self, state: LifecycleState) -> TransitionCallbackReturn:
        """Start commanding from the next joint state."""
        self.runtime.activate()
        self.get_logger().info('active')
        return super().on_activate(state)

    def on_deactivate(self, state: LifecycleState) -> TransitionCallbackReturn:
        """Stop commanding."""
        self.runtime.deactivate()
        self.get_logger().info('inactive')
        return super().on_deactivate(state)

    def on_cleanup(self, state: LifecycleState) -> TransitionCallbackReturn:
        """Destroy the topics."""
        self.runtime.destroy_interfaces()
        return TransitionCallbackReturn.SUCCESS

    def destroy_node(self) -> None:
        """Stop the control thread (if any) before the node's publishers go."""
        if self.runtime is not None:
            self.runtime.destroy_interfaces()
        super().destroy_node()

    def on_shutdown(self, state: LifecycleState) -> TransitionCallbackReturn:
        """Stop and release everything."""
        if self.runtime is not None:
            self.runtime.deactivate()
        return TransitionCallbackReturn.SUCCESS


def main(args=None) -> int:
    """Run the managed controller node until SIGINT/SIGTERM."""
    code = answer_command_line(args, 'controller_lifecycle', SUMMARY, SCHEMA, topics_help())
    if code is None:
        code = run(LifecycleControllerNode, args)
    if args is None:
        sys.exit(code)
    return code


if __name__ == '__main__':
    main()
