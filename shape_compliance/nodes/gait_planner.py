"""An example planner: sends a timed sequence of gait goals to the controller.

    gait_planner --plan plan.yaml
    gait_planner --at 0 --amplitude 0.6 --temporal-frequency 1.0
    gait_planner --set A2=0.3 --set phi1=-0.2 --service

A plan file is a YAML list of goals, each with `at` (seconds after start, on the node clock)
and any GaitGoal fields (offset, amplitude, spatial_frequency, temporal_frequency,
window_amplitudes, shape_family). Fields a goal leaves out keep the previous goal's value.
A goal with `set` (a mapping of ShapeGoal names to values, e.g. ``{A2: 0.3, phi1: -0.2}``)
is sent as a keyed ShapeGoal instead: its names are those of `set` and the GaitGoal fields
the entry itself gives, and the controller keeps the rest of the goal in force. With
``--service`` keyed goals go through the controller's SetGait service, else on its
~/shape_goal topic. The planner reports the controller's answer (code and reason) to every
goal and exits after the last one.
"""

import argparse
import posixpath
import sys
from typing import Any, Dict, List, Optional, Tuple

import rclpy
from rclpy.node import Node
from rclpy.qos_overriding_options import QoSOverridingOptions
from shape_compliance_msgs.msg import GaitGoal, GaitGoalStatus, ShapeGoal
from shape_compliance_msgs.srv import SetGait
import yaml

from shape_compliance.params.schema import load_schema
from shape_compliance.ros_common.parameters import declare_parameters
from shape_compliance.ros_common.spin import run, StopFlag
from shape_compliance.ros_common.usage import parameter_lines
from shape_compliance.supervision.goal_envelope import GoalCode
from shape_compliance.supervision.unanswered import UnansweredRequests

RESEND_AFTER_NS = 2_000_000_000   # a SetGait call unanswered this long is sent again
FIELDS = ('offset', 'amplitude', 'spatial_frequency', 'temporal_frequency')
DEFAULT_GOAL = {'offset': 0.0, 'amplitude': 0.8, 'spatial_frequency': 1.5,
                'temporal_frequency': 0.0, 'window_amplitudes': [], 'shape_family': ''}


def load_plan(path: str) -> List[Dict[str, Any]]:
    """Read and check a plan file.

    :param path: YAML file with a list of goals.
    :return: goals sorted by `at`, each complete (missing fields carried over).
    :raises ValueError: if the file is not a list of mappings with known fields.
    """
    with open(path, encoding='utf-8') as handle:
        raw = yaml.safe_load(handle)
    if not isinstance(raw, list) or not all(isinstance(g, dict) for g in raw):
        raise ValueError(f'{path}: a plan is a YAML list of goals (mappings)')
    return complete_plan(raw)


def complete_plan(goals: List[Dict[str, Any]]) -> List[Dict[str, Any]]:
    """Sort goals by time and fill each one's missing fields from the one before.

    A keyed goal (with `set`) is kept as given: the controller keeps what it leaves out.
    """
    known = set(DEFAULT_GOAL) | {'at', 'set'}
    previous = dict(DEFAULT_GOAL)
    plan = []
    for goal in sorted(goals, key=lambda g: float(g.get('at', 0.0))):
        unknown = set(goal) - known
        if unknown:
            raise ValueError(f'unknown goal fields {sorted(unknown)}')
        if 'set' in goal:
            if not isinstance(goal['set'], dict) or 'window_amplitudes' in goal:
                raise ValueError("'set' is a mapping of ShapeGoal names to values, without "
                                 "window_amplitudes beside it")
            if not goal['set'] and not any(k in goal for k in FIELDS):
                raise ValueError('a keyed goal needs at least one name')
            plan.append({**goal, 'at': float(goal.get('at', 0.0))})
            continue
        previous = {**previous, **goal, 'at': float(goal.get('at', 0.0))}
        plan.append(dict(previous))
    return plan


def keyed(goal: Dict[str, Any]) -> Tuple[List[str], List[float]]:
    """The names and values of a keyed plan entry: its gait fields, then `set`.

    :param goal: a plan entry with `set`.
    :return: (names, values).
    """
    pairs = [(k, goal[k]) for k in FIELDS if k in goal] + list(goal['set'].items())
    return [str(k) for k, _ in pairs], [float(v) for _, v in pairs]


def to_message(goal: Dict[str, Any]):
    """The message of one plan entry: a ShapeGoal for a keyed entry, else a GaitGoal."""
    if 'set' in goal:
        names, values = keyed(goal)
        return ShapeGoal(shape_family=str(goal.get('shape_family', '')), names=names,
                         values=values)
    msg = GaitGoal(shape_family=str(goal['shape_family']),
                   window_amplitudes=[float(a) for a in goal['window_amplitudes']])
    for name in FIELDS:
        setattr(msg, name, float(goal[name]))
    return msg


class GaitPlanner(Node):
    """Publishes each goal of a plan at its time and logs the controller's answers."""

    def __init__(self, plan: List[Dict[str, Any]], topic: str, stop: StopFlag,
                 service: bool = False) -> None:
        super().__init__('gait_planner')
        # No parameters (the plan is on the command line); a stray one is still reported.
        declare_parameters(self, load_schema('gait_planner'))
        self._plan = list(plan)
        self._stop = stop
        self._pending = len(plan)
        self._pub = self.create_publisher(GaitGoal, topic, 10)
        # The keyed goal, the service and the status beside the goal topic ('gait_goal' alone:
        # 'shape_goal', 'set_gait', 'gait_goal_status').
        base = posixpath.dirname(topic)
        self._keyed_pub = self.create_publisher(ShapeGoal, posixpath.join(base, 'shape_goal'), 10)
        self._client = self.create_client(SetGait, posixpath.join(base, 'set_gait')) \
            if service else None
        # Answers to the service come as responses; the topic's answers only count without it.
        self.create_subscription(GaitGoalStatus, posixpath.join(base, 'gait_goal_status'),
                                 self._on_status, 10,
                                 qos_overriding_options=QoSOverridingOptions
                                 .with_default_policies())
        self._start = None
        self._unanswered = UnansweredRequests(RESEND_AFTER_NS)
        self.rejected = 0
        self.create_timer(0.01, self._on_timer)

    def _ready(self) -> bool:
        # Wait for the controller's endpoints the plan uses, so that no goal is lost.
        needs_topic = any('set' not in g for g in self._plan)
        needs_keyed = any('set' in g for g in self._plan)
        if needs_topic and self._pub.get_subscription_count() == 0:
            return False
        if needs_keyed and self._client is not None:
            return self._client.service_is_ready()
        return not needs_keyed or self._keyed_pub.get_subscription_count() > 0

    def _call(self, request: SetGait.Request, now_ns: int) -> None:
        future = self._client.call_async(request)
        self._unanswered.sent(future, request, now_ns)
        future.add_done_callback(self._on_response)

    def _on_timer(self) -> None:
        now = self.get_clock().now()
        for future, request in self._unanswered.overdue(now.nanoseconds):
            self._client.remove_pending_request(future)
            self.get_logger().warning(
                f'no answer to the SetGait call in {RESEND_AFTER_NS * 1e-9:g} s: sending it '
                'again')
            self._call(request, now.nanoseconds)
        if self._start is None:
            if not self._ready():
                return
            self._start = now
        elapsed = (now - self._start).nanoseconds * 1e-9
        while self._plan and self._plan[0]['at'] <= elapsed:
            goal = self._plan.pop(0)
            msg = to_message(goal)
            msg.header.stamp = now.to_msg()
            if isinstance(msg, ShapeGoal):
                shown = dict(zip(msg.names, msg.values))
                if self._client is not None:
                    self._call(SetGait.Request(goal=msg), now.nanoseconds)
                else:
                    self._keyed_pub.publish(msg)
            else:
                shown = {k: goal[k] for k in FIELDS}
                self._pub.publish(msg)
            self.get_logger().info(f't={elapsed:.2f}s goal {shown}')

    def _on_status(self, msg: GaitGoalStatus) -> None:
        from_service = self._client is not None and bool(msg.shape_goal.names)
        if not from_service:
            self._answer(msg.accepted, msg.code, msg.reason)

    def _on_response(self, future) -> None:
        if not self._unanswered.answered(future):
            return
        response: Optional[SetGait.Response] = future.result()
        if response is None:
            self._answer(False, GoalCode.MALFORMED, 'the SetGait call failed')
        else:
            self._answer(response.accepted, response.code, response.reason)

    def _answer(self, accepted: bool, code: int, reason: str) -> None:
        if accepted:
            self.get_logger().info('goal accepted')
        else:
            self.rejected += 1
            name = GoalCode(code).name if code in GoalCode._value2member_map_ else str(code)
            self.get_logger().warning(f'goal rejected ({name}): {reason}')
        self._pending -= 1
        if self._pending <= 0 and not self._plan:
            self._stop.set()


def _name_value(item: str) -> Tuple[str, float]:
    name, sep, value = item.partition('=')
    if not sep or not name:
        raise ValueError(f'--set {item!r}: expected NAME=VALUE')
    try:
        return name, float(value)
    except ValueError:
        raise ValueError(f'--set {item!r}: {value!r} is not a number') from None


def main(argv=None) -> int:
    """Parse the plan from a file or the command line and run the planner."""
    argv = sys.argv if argv is None else argv
    epilog = '\n'.join(['parameters (--ros-args -p NAME:=VALUE):',
                        *parameter_lines(load_schema('gait_planner')),
                        'topics: pub TOPIC (GaitGoal) and its siblings shape_goal (ShapeGoal), '
                        'set_gait (SetGait, with --service), sub gait_goal_status '
                        '(GaitGoalStatus);', 'relative names resolve in the namespace.'])
    parser = argparse.ArgumentParser(prog='gait_planner', description=__doc__.split('\n\n')[0],
                                     epilog=epilog,
                                     formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument('--plan', help='YAML plan file (a list of goals with "at" [s])')
    parser.add_argument('--topic', default='shape_controller/gait_goal',
                        help='the controller\'s goal topic (default %(default)s)')
    parser.add_argument('--at', type=float, default=0.0,
                        help='time of a goal given by the options below [s]')
    for name in FIELDS:
        parser.add_argument('--' + name.replace('_', '-'), type=float,
                            help=f'GaitGoal.{name}')
    parser.add_argument('--window-amplitudes', type=float, nargs='*',
                        help='GaitGoal.window_amplitudes [rad]')
    parser.add_argument('--shape-family', default=None, help='GaitGoal.shape_family')
    parser.add_argument('--set', action='append', metavar='NAME=VALUE',
                        help='a keyed goal (ShapeGoal) entry; repeat for several names')
    parser.add_argument('--service', action='store_true',
                        help='send keyed goals through the SetGait service')
    args = parser.parse_args(rclpy.utilities.remove_ros_args(argv)[1:])
    try:
        if args.plan:
            plan = load_plan(args.plan)
        else:
            goal = {k: getattr(args, k) for k in FIELDS if getattr(args, k) is not None}
            if args.window_amplitudes is not None:
                goal['window_amplitudes'] = args.window_amplitudes
            if args.shape_family is not None:
                goal['shape_family'] = args.shape_family
            if args.set:
                goal['set'] = dict(_name_value(item) for item in args.set)
            plan = complete_plan([{**goal, 'at': args.at}])
    except (OSError, ValueError, yaml.YAMLError) as exc:
        print(f'error: {exc}', file=sys.stderr)
        return 2
    code = run(lambda stop: GaitPlanner(plan, args.topic, stop, args.service), argv)
    sys.exit(code)


if __name__ == '__main__':
    main()
