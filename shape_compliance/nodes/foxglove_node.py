"""The ``foxglove_view`` node: serve the running topics to Foxglove, live, without ROS there.

Usage::

    foxglove_view                                   # ws://127.0.0.1:8765, every topic
    foxglove_view --ros-args -p port:=0 -p topics:="['/shape_controller/shape_state']"
    foxglove_view --ros-args -p address:=0.0.0.0    # every interface: see below

Open Foxglove, "Open connection", Foxglove WebSocket, the printed address, and load the
layout ``share/shape_compliance/foxglove/shape_compliance.json``. Messages are taken off the
wire as raw CDR bytes and passed on unchanged with their ros2msg schemas, as the recorder
stores them; a topic costs nothing while no client is subscribed to it.

It listens on 127.0.0.1 unless ``address`` names another. There is no authentication:
anyone who can reach the port sees every served topic. Parameters:
``params/schemas/foxglove_view.yaml``.
"""

import sys
from typing import Any, Callable, Dict, List, Optional, Set

from rclpy.clock import Clock, ClockType
from rclpy.node import Node

from shape_compliance.live.foxglove_server import is_loopback, LiveServer
from shape_compliance.params.schema import load_schema
from shape_compliance.recording.bag_reader import get_message_type
from shape_compliance.recording.schema import DefinitionNotFoundError
from shape_compliance.ros_common.parameters import declare_parameters
from shape_compliance.ros_common.spin import run
from shape_compliance.ros_common.topics import subscription_qos, topics_to_take
from shape_compliance.ros_common.usage import answer_command_line

__all__ = ['FoxgloveView', 'main']

#: The node's parameters (params/schemas/foxglove_view.yaml).
SCHEMA = load_schema('foxglove_view')
HELP_SUMMARY = ('Serve the running topics to Foxglove over its WebSocket protocol (raw CDR '
                'with ros2msg schemas), on 127.0.0.1 unless address names another interface: '
                'anyone who can reach the port then sees every topic, unauthenticated.')
HELP_EXAMPLE = ('example: foxglove_view --ros-args -p port:=8765 '
                '-p topics:="[\'/shape_controller/shape_state\']"')
DISCOVERY_PERIOD = 0.25  # s, as the recorder's


def _absolute(topic: str) -> str:
    return topic if topic.startswith('/') else '/' + topic


class FoxgloveView(Node):
    """Subscribes to topics as raw bytes and hands them to a :class:`LiveServer`.

    :param kwargs: passed to ``rclpy.node.Node``.
    :raises ValueError: on invalid parameters, or when the server cannot listen.
    """

    def __init__(self, **kwargs) -> None:
        super().__init__('foxglove_view', **kwargs)
        params: Dict[str, Any] = declare_parameters(self, SCHEMA)
        host = params['address']
        try:
            self._server = LiveServer(host, params['port'])
        except RuntimeError as exc:
            raise ValueError(str(exc)) from None
        self._wanted: Optional[Set[str]] = {_absolute(t) for t in params['topics'] if t} or None
        self._include_hidden = params['include_hidden']
        self._served: Dict[str, object] = {}
        self._ignored: Set[str] = set()
        print(f'foxglove: serving {self._server.url}', flush=True)
        if not is_loopback(host):
            self.get_logger().warning(
                f'serving {host}: anyone who can reach port {self._server.port} sees every '
                'served topic; there is no authentication')
        # Steady-clock timers: with use_sim_time and no /clock yet a ROS-time timer never
        # fires, and no topic would be found.
        self.create_timer(DISCOVERY_PERIOD, self._discover,
                          clock=Clock(clock_type=ClockType.STEADY_TIME))
        self._discover()

    @property
    def server(self) -> LiveServer:
        """The WebSocket server."""
        return self._server

    def _discover(self) -> None:
        for name, type_name, publishers in topics_to_take(
                self, self._served, self._ignored, self._wanted, self._include_hidden,
                'serving'):
            self._serve(name, type_name, publishers)

    def _serve(self, name: str, type_name: str, publishers: list) -> None:
        try:
            message_type = get_message_type(type_name)
            self._server.add_topic(name, type_name)
        except (ValueError, DefinitionNotFoundError) as exc:
            # Foxglove cannot decode CDR without the definition: leave the topic out.
            self.get_logger().warning(f'not serving {name}: {exc}')
            self._ignored.add(name)
            return
        qos = subscription_qos([p.qos_profile for p in publishers])
        self._served[name] = self.create_subscription(
            message_type, name, self._forwarder(name), qos, raw=True)
        self.get_logger().info(f'serving {name} [{type_name}]')

    def _forwarder(self, topic: str) -> Callable[[bytes], None]:
        server = self._server
        clock = self.get_clock()

        def forward(data: bytes) -> None:
            if server.subscribed(topic):
                server.publish(topic, data, clock.now().nanoseconds)

        return forward

    def close(self) -> None:
        """Stop serving; safe to call more than once."""
        for subscription in self._served.values():
            self.destroy_subscription(subscription)
        self._served.clear()
        self._server.close()


def main(args: Optional[List[str]] = None) -> int:
    """Serve until SIGINT/SIGTERM.

    :param args: command line, default ``sys.argv``.
    :return: exit code: 0 on a clean stop (or after ``--help``), 2 if it could not start.
    """
    code = answer_command_line(args, 'foxglove_view', HELP_SUMMARY, SCHEMA, HELP_EXAMPLE)
    if code is not None:
        return code

    def finish(node: FoxgloveView) -> Optional[int]:
        node.close()
        return None

    return run(lambda stop: FoxgloveView(), args, on_stop=finish)


if __name__ == '__main__':
    sys.exit(main())
