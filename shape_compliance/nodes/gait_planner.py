"""An example planner: sends a timed sequence of gait goals to the controller.

    gait_planner --plan plan.yaml
    gait_planner --at 0 --amplitude 0.6 --temporal-frequency 1.0

A plan file is a YAML list of goals, each with `at` (seconds after start, on the node clock)
and any GaitGoal fields (offset, amplitude, spatial_frequency, temporal_frequency,
window_amplitudes, shape_family). Fields a goal leaves out keep the previous goal's value.
The planner reports the controller's answer to every goal and exits after the last one.
"""

import argparse
import posixpath
import sys
from typing import Any, Dict, List

import rclpy
from rclpy.node import Node
from rclpy.qos_overriding_options import QoSOverridingOptions
from shape_compliance_msgs.msg import GaitGoal, GaitGoalStatus
import yaml

from shape_compliance.parameter_schema import load_schema
from shape_compliance.ros_common.parameters import declare_parameters
from shape_compliance.ros_common.spin import run, StopFlag
from shape_compliance.ros_common.usage import parameter_lines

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
    """Sort goals by time and fill each one's missing fields from the one before."""
    known = set(DEFAULT_GOAL) | {'at'}
    previous = dict(DEFAULT_GOAL)
    plan = []
    for goal in sorted(goals, key=lambda g: float(g.get('at', 0.0))):
        unknown = set(goal) - known
        if unknown:
            raise ValueError(f'unknown goal fields {sorted(unknown)}')
        previous = {**previous, **goal, 'at': float(goal.get('at', 0.0))}
        plan.append(dict(previous))
    return plan


def to_message(goal: Dict[str, Any]) -> GaitGoal:
    """The GaitGoal message of one plan entry."""
    msg = GaitGoal(shape_family=str(goal['shape_family']),
                   window_amplitudes=[float(a) for a in goal['window_amplitudes']])
    for name in FIELDS:
        setattr(msg, name, float(goal[name]))
    return msg


class GaitPlanner(Node):
    """Publishes each goal of a plan at its time and logs the controller's answers."""

    def __init__(self, plan: List[Dict[str, Any]], topic: str, stop: StopFlag) -> None:
        super().__init__('gait_planner')
        # No parameters (the plan is on the command line); a stray one is still reported.
        declare_parameters(self, load_schema('gait_planner'))
        self._plan = list(plan)
        self._stop = stop
        self._pending = len(plan)
        self._pub = self.create_publisher(GaitGoal, topic, 10)
        # The status beside the goal topic ('gait_goal' alone: 'gait_goal_status').
        status_topic = posixpath.join(posixpath.dirname(topic), 'gait_goal_status')
        self.create_subscription(GaitGoalStatus, status_topic, self._on_status, 10,
                                 qos_overriding_options=QoSOverridingOptions
                                 .with_default_policies())
        self._start = None
        self.rejected = 0
        self.create_timer(0.01, self._on_timer)

    def _on_timer(self) -> None:
        now = self.get_clock().now()
        if self._start is None:
            if self._pub.get_subscription_count() == 0:
                return          # wait for the controller so the first goal is not lost
            self._start = now
        elapsed = (now - self._start).nanoseconds * 1e-9
        while self._plan and self._plan[0]['at'] <= elapsed:
            goal = self._plan.pop(0)
            msg = to_message(goal)
            msg.header.stamp = now.to_msg()
            self._pub.publish(msg)
            self.get_logger().info(f"t={elapsed:.2f}s goal {({k: goal[k] for k in FIELDS})}")

    def _on_status(self, msg: GaitGoalStatus) -> None:
        if msg.accepted:
            self.get_logger().info('goal accepted')
        else:
            self.rejected += 1
            self.get_logger().warning(f'goal rejected: {msg.reason}')
        self._pending -= 1
        if self._pending <= 0 and not self._plan:
            self._stop.set()


def main(argv=None) -> int:
    """Parse the plan from a file or the command line and run the planner."""
    argv = sys.argv if argv is None else argv
    epilog = '\n'.join(['parameters (--ros-args -p NAME:=VALUE):',
                        *parameter_lines(load_schema('gait_planner')),
                        'topics: pub TOPIC (GaitGoal), sub its sibling gait_goal_status '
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
            plan = complete_plan([{**goal, 'at': args.at}])
    except (OSError, ValueError, yaml.YAMLError) as exc:
        print(f'error: {exc}', file=sys.stderr)
        return 2
    code = run(lambda stop: GaitPlanner(plan, args.topic, stop), argv)
    sys.exit(code)


if __name__ == '__main__':
    main()
