"""The live view: a WebSocket client subscribes to ShapeState and decodes what it receives."""

import json
import re
import struct
import time

import pytest
import rclpy
from rclpy.node import Node
from rclpy.serialization import deserialize_message
from shape_compliance_msgs.msg import ShapeState

from shape_compliance.experiments.launch import executable, ProcessGroup
from shape_compliance.live.foxglove_server import is_loopback, parse_address
from shape_compliance.recording.schema import message_definition

websockets_sync = pytest.importorskip('websockets.sync.client')

TOPIC = '/shape_controller/shape_state'


@pytest.mark.parametrize('text, expected', [
    ('8765', ('127.0.0.1', 8765)), ('0.0.0.0:9000', ('0.0.0.0', 9000)),
    ('[::1]:0', ('::1', 0)), ('localhost:8765', ('localhost', 8765))])
def test_addresses_default_to_this_machine(text, expected):
    assert parse_address(text) == expected


@pytest.mark.parametrize('text, words', [
    ('http', 'not a number'), ('1.2.3.4:70000', '[0, 65535]'), (':80', 'empty host'),
    ('::1:80', 'brackets')])
def test_bad_addresses_say_why(text, words):
    with pytest.raises(ValueError, match=re.escape(words)):
        parse_address(text)


def test_only_loopback_counts_as_private():
    assert is_loopback('127.0.0.1') and is_loopback('::1') and is_loopback('localhost')
    assert not is_loopback('0.0.0.0') and not is_loopback('192.168.1.5')


def _served_port(group):
    found = re.search(r'foxglove: serving ws://127\.0\.0\.1:(\d+)', group.log('foxglove'))
    return int(found.group(1)) if found else None


def test_a_websocket_client_subscribes_and_decodes_shape_state(ros_env, tmp_path):
    context = rclpy.Context()
    rclpy.init(context=context)
    node = Node('shape_state_source', context=context)
    pub = node.create_publisher(ShapeState, TOPIC, 10)
    sent = ShapeState(shape_family='windows', names=['A1', 'A2', 'A3'],
                      nominal=[1.0, 1.0, 1.0], desired=[0.9, 0.7, 1.0],
                      desired_velocity=[0.0, -0.1, 0.0], external_force=[0.5, 1.5, 0.0],
                      shape_force=[0.4, 1.4, -0.1], phase=1.25, feedback_stale=False)
    sent.header.stamp.sec = 12
    executor = rclpy.executors.SingleThreadedExecutor(context=context)
    executor.add_node(node)
    try:
        with ProcessGroup(ros_env, tmp_path) as group:
            group.start('foxglove', [executable('foxglove_view'), '--ros-args',
                                     '-p', 'port:=0', '-p', f'topics:=[{TOPIC}]'])
            deadline = time.monotonic() + 60.0
            while _served_port(group) is None and time.monotonic() < deadline:
                assert group.procs['foxglove'].poll() is None, group.log('foxglove')
                time.sleep(0.05)
            port = _served_port(group)
            assert port, group.log('foxglove')
            with websockets_sync.connect(f'ws://127.0.0.1:{port}',
                                         subprotocols=['foxglove.sdk.v1'],
                                         open_timeout=10) as ws:
                channel = None
                data = None
                deadline = time.monotonic() + 60.0
                while data is None and time.monotonic() < deadline:
                    pub.publish(sent)
                    executor.spin_once(timeout_sec=0.01)
                    try:
                        frame = ws.recv(timeout=0.05)
                    except TimeoutError:
                        continue
                    except EOFError:
                        pytest.fail(group.log('foxglove'))
                    if isinstance(frame, str):
                        message = json.loads(frame)
                        if message.get('op') == 'advertise':
                            for advertised in message['channels']:
                                if advertised['topic'] == TOPIC:
                                    channel = advertised
                                    ws.send(json.dumps({'op': 'subscribe', 'subscriptions': [
                                        {'id': 7, 'channelId': advertised['id']}]}))
                    elif frame[0] == 0x01:
                        # Message data: opcode, subscription id, log time (ns), payload.
                        subscription, _ = struct.unpack_from('<IQ', frame, 1)
                        assert subscription == 7
                        data = frame[13:]
        assert channel is not None, group.log('foxglove')
        assert data is not None, group.log('foxglove')
    finally:
        executor.shutdown()
        node.destroy_node()
        rclpy.shutdown(context=context)
    assert channel['encoding'] == 'cdr'
    assert channel['schemaName'] == 'shape_compliance_msgs/msg/ShapeState'
    assert channel['schemaEncoding'] == 'ros2msg'
    assert channel['schema'] == message_definition('shape_compliance_msgs/msg/ShapeState').text
    received = deserialize_message(bytes(data), ShapeState)
    assert received == sent


def test_the_shipped_layout_is_generated_and_shows_the_house_topics():
    import importlib.util
    import sys
    from pathlib import Path
    tools = Path(__file__).resolve().parent.parent.parent / 'tools'
    spec = importlib.util.spec_from_file_location('foxglove_layout', tools / 'foxglove_layout.py')
    module = importlib.util.module_from_spec(spec)
    sys.modules['foxglove_layout'] = module
    spec.loader.exec_module(module)
    assert module.LAYOUT.read_text(encoding='utf-8') == module.text(), \
        'stale: run python tools/foxglove_layout.py'
    text = module.LAYOUT.read_text(encoding='utf-8')
    values = re.findall(r'"value": "([^"]+)"', text)
    assert f'{TOPIC}.desired[0]' in values and f'{TOPIC}.shape_force[8]' in values
    assert '/joint_states.effort[17]' in values
    # Every field the plots read is one of ShapeState's or JointState's.
    fields = {v.split('[')[0] for v in values}
    assert fields == {f'{TOPIC}.desired', f'{TOPIC}.shape_force', '/joint_states.effort'}
    assert set(ShapeState.get_fields_and_field_types()) >= {'desired', 'shape_force'}
    assert '"panelType": "ThreeDee"' in text and '"/robot_description"' in text
