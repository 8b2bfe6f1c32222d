"""A Foxglove WebSocket server that passes ROS 2 messages on as their raw CDR bytes.

Each topic becomes one channel with message encoding ``cdr`` and, as its schema, the
``ros2msg`` definition text rosbag2 stores (:mod:`shape_compliance.recording.schema`), so
Foxglove decodes the messages exactly as it decodes a recorded bag's. Nothing here knows
ROS beyond those definition files: the caller hands in serialized messages.

The server listens on 127.0.0.1 unless an address is named. It has no authentication:
anyone who can reach the port sees every served topic.
"""

import ipaddress
from typing import Dict, Optional, Tuple

try:
    import foxglove
except ImportError:     # a Jazzy install without `pip install foxglove-sdk`: said at start
    foxglove = None

from shape_compliance.recording.schema import message_definition, normalize_type_name

__all__ = ['DEFAULT_HOST', 'DEFAULT_PORT', 'LiveServer', 'is_loopback', 'parse_address']

DEFAULT_HOST = '127.0.0.1'
#: Foxglove's default WebSocket port.
DEFAULT_PORT = 8765


def parse_address(text: str, default_host: str = DEFAULT_HOST) -> Tuple[str, int]:
    """Split ``[HOST:]PORT`` into host and port.

    :param text: ``8765``, ``0.0.0.0:8765``, ``[::1]:8765`` or ``localhost:8765``.
    :param default_host: the host when `text` names only a port.
    :return: (host, port); port 0 asks for any free port.
    :raises ValueError: naming what is wrong.
    """
    text = text.strip()
    host, sep, port = text.rpartition(':')
    if not sep:
        host, port = default_host, text
    elif host.startswith('[') and host.endswith(']'):
        host = host[1:-1]
    elif ':' in host:
        raise ValueError(f'{text!r}: write an IPv6 host in brackets, [::1]:PORT')
    if not host:
        raise ValueError(f'{text!r}: empty host before the port')
    try:
        number = int(port)
    except ValueError:
        raise ValueError(f'{text!r}: the port {port!r} is not a number') from None
    if not 0 <= number <= 65535:
        raise ValueError(f'{text!r}: the port must be in [0, 65535]')
    return host, number


def is_loopback(host: str) -> bool:
    """Whether `host` is reachable from this machine only.

    :param host: an IP address or a host name.
    :return: True for loopback addresses and ``localhost``.
    """
    if host == 'localhost':
        return True
    try:
        return ipaddress.ip_address(host).is_loopback
    except ValueError:
        return False


class LiveServer:
    """A running Foxglove WebSocket server with one ``cdr`` channel per added topic.

    :param host: address to listen on.
    :param port: port to listen on (0: any free port, see :attr:`port`).
    :param name: the server's name, shown by Foxglove.
    :raises RuntimeError: if the server cannot listen there (e.g. the port is taken), or
        foxglove-sdk is not installed.
    """

    def __init__(self, host: str = DEFAULT_HOST, port: int = DEFAULT_PORT,
                 name: str = 'shape_compliance') -> None:
        if foxglove is None:
            raise RuntimeError('the live view needs the foxglove-sdk package '
                               '(pip install foxglove-sdk)')
        # A context of its own, so that channels never reach another server or an MCAP sink
        # of the SDK's global context.
        self._context = foxglove.Context()
        self._channels: Dict[str, 'foxglove.Channel'] = {}
        try:
            self._server = foxglove.start_server(name=name, host=host, port=port,
                                                 context=self._context)
        except Exception as exc:    # the SDK raises its own error types from Rust
            raise RuntimeError(f'cannot serve Foxglove on {host}:{port}: {exc}') from exc
        self.host = host

    @property
    def port(self) -> int:
        """The port the server listens on."""
        return int(self._server.port)

    @property
    def url(self) -> str:
        """The WebSocket address to open in Foxglove."""
        host = f'[{self.host}]' if ':' in self.host else self.host
        return f'ws://{host}:{self.port}'

    @property
    def topics(self) -> Tuple[str, ...]:
        """The topics served."""
        return tuple(self._channels)

    def add_topic(self, topic: str, type_name: str, schema_text: Optional[str] = None) -> None:
        """Advertise `topic` with the ros2msg definition of `type_name`.

        :param topic: the topic name.
        :param type_name: ``pkg/msg/Type`` or ``pkg/Type``.
        :param schema_text: the definition text (default: looked up like rosbag2 does).
        :raises DefinitionNotFoundError: if the type has no installed definition.
        :raises ValueError: if the topic is already served.
        """
        if topic in self._channels:
            raise ValueError(f'{topic} is already served')
        name = normalize_type_name(type_name)
        if schema_text is None:
            definition = message_definition(name)
            encoding, data = definition.encoding, definition.data
        else:
            encoding, data = 'ros2msg', schema_text.encode('utf-8')
        schema = foxglove.Schema(name=name, encoding=encoding, data=data)
        self._channels[topic] = foxglove.Channel(topic, schema=schema, message_encoding='cdr',
                                                 context=self._context)

    def publish(self, topic: str, data: bytes, log_time_ns: Optional[int] = None) -> None:
        """Send one serialized message to every client subscribed to `topic`.

        :param topic: a served topic.
        :param data: the message's CDR bytes, as they came off the wire.
        :param log_time_ns: its time [ns] (default: now).
        """
        self._channels[topic].log(bytes(data), log_time=log_time_ns)

    def subscribed(self, topic: str) -> bool:
        """Whether a client is subscribed to `topic` (so that idle topics cost nothing)."""
        return self._channels[topic].has_sinks()

    def close(self) -> None:
        """Stop serving; safe to call more than once."""
        for channel in self._channels.values():
            channel.close()
        self._channels.clear()
        if self._server is not None:
            self._server.stop()
            self._server = None
