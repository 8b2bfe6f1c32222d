"""The controller node: joint efforts in, shape-compliant joint commands out.

Plumbing only (see :mod:`shape_compliance.nodes.controller_runtime` for the topics); the rule
lives in :class:`shape_compliance.control.controller.ShapeController`.
"""

import sys
import time
from typing import List, Optional

from rclpy.node import Node

from shape_compliance.params.configuration import SCHEMA
from shape_compliance.nodes.controller_runtime import ControllerRuntime, topics_help
from shape_compliance.ros_common.spin import run, StopFlag
from shape_compliance.ros_common.startup import process_started, StartupTimeline
from shape_compliance.ros_common.usage import answer_command_line

#: When the imports above were done (the start's first phase ends here).
_IMPORTED = time.monotonic()

SUMMARY = ('The shape controller node (/shape_controller): joint efforts in,\n'
           'shape-compliant joint commands out, integrating from its first joint state.')


class ControllerNode(Node):
    """A shape controller that runs from the moment it starts.

    :param stop: the process's stop flag: set when the control thread fails (a node
        container stops with it).
    :param cli_args: this node's own ROS arguments (in a node container; default: the
        process's).
    """

    def __init__(self, stop: Optional[StopFlag] = None,
                 cli_args: Optional[List[str]] = None) -> None:
        startup = StartupTimeline(process_started())
        startup.mark('interpreter and imports', _IMPORTED)
        super().__init__('shape_controller', cli_args=cli_args)
        startup.mark('rclpy and node')
        self.runtime = ControllerRuntime(
            self, None if stop is None else (lambda: stop.set(drain=False)))
        self.controller = self.runtime.controller
        startup.mark('parameters and controller')
        self.runtime.create_interfaces()
        startup.mark('entities')
        self.runtime.startup = startup
        self.runtime.activate()
        ctl = self.controller
        rt = self.runtime
        pace = 'on each joint state' if rt.lockstep else f'{1 / rt.period:g} Hz'
        self.get_logger().info(
            f'{rt.family} shape controller on {len(rt.joint_names)} joints '
            f'({ctl.shape.n_params} shape parameters), {pace} (trigger {rt.trigger})')

    def destroy_node(self) -> None:
        """Stop the control thread (if any) before the node's publishers go."""
        self.runtime.destroy_interfaces()
        super().destroy_node()


def _exit_code(node: ControllerNode) -> Optional[int]:
    return 1 if node.runtime.loop_error is not None else None


def main(args=None) -> int:
    """Run the controller node until SIGINT/SIGTERM."""
    code = answer_command_line(args, 'controller', SUMMARY, SCHEMA, topics_help())
    if code is None:
        code = run(ControllerNode, args, on_stop=_exit_code)
    if args is None:
        sys.exit(code)
    return code


if __name__ == '__main__':
    main()
