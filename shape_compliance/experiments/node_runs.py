"""Nodes mode: one experiment run through the real nodes in lockstep, as the demo does it.

recorder (use_sim_time) -> controller (trigger:=feedback, use_sim_time) -> bridge
(lockstep, wait_for_subscribers:=2), each its own process on a private ROS domain, or
(``composed``) the recorder in one process and controller and bridge as nodes of another
(``node_container``: one context, one executor); the bridge exits after its ``duration``
(and with it the container) and the others are stopped. The bag is then read back into a
:class:`shape_compliance.experiments.trace.Trace`, so the figure modules analyse a nodes run
exactly like a fast one.
"""

import contextlib
from dataclasses import dataclass
from pathlib import Path
import time
from typing import Any, Dict, Mapping, Optional

import numpy as np

from shape_compliance.experiments.launch import (lease_domain, private_ros_env, ProcessGroup,
                                                 wait_for)
from shape_compliance.experiments.run_spec import RunSpec
from shape_compliance.experiments.trace import ShortRecording, Trace, truncate
from shape_compliance.ros_common.graph import COMPOSED, simulation_graph
from shape_compliance.params.files import write_parameter_file

SHAPE_STATE = '/shape_controller/shape_state'
BODY_POSES = '/sim/body_poses'
#: What a bag needs to show the robot in Foxglove or RViz: its description and frames.
DESCRIPTION_TOPICS = ['/robot_description', '/tf', '/tf_static']
TOPICS = ['/joint_states', '/clock', SHAPE_STATE, '/shape_controller/joint_commands',
          BODY_POSES, '/sim/external_force', *DESCRIPTION_TOPICS, '/sim/pegs']
#: The bridge's recorded topics besides /joint_states: the recorder finds them only once the
#: bridge runs, so the bridge waits for their subscriptions before its first tick.
BRIDGE_TOPICS = ('/clock', BODY_POSES, '/sim/external_force', *DESCRIPTION_TOPICS)
#: The controller's recorded topics.
CONTROLLER_TOPICS = tuple(t for t in TOPICS if t.startswith('/shape_controller'))


@dataclass
class NodesRun:
    """Where a nodes run left its files and how it ended."""

    bag: Path
    logs: Path
    codes: Dict[str, Optional[int]]
    wall: float

    @property
    def ok(self) -> bool:
        """True when every process exited with 0."""
        return all(code == 0 for code in self.codes.values())


def run_nodes(controller_yaml: Path, bridge_params: Mapping[str, Any], out: Path,
              control_rate: float = 200.0, domain: Optional[int] = None,
              timeout: Optional[float] = None, watchers: int = 0,
              composed: bool = False) -> NodesRun:
    """Run controller, bridge and recorder in lockstep until the bridge's duration.

    :param controller_yaml: the controller's parameter file.
    :param bridge_params: ``/sim_bridge`` parameters (mode and waiting are set here).
    :param out: run directory (bag/, logs/, sim_bridge.yaml).
    :param control_rate: the controller's rate parameter [Hz] (the bridge's publish rate).
    :param domain: ROS domain id (default: one leased for the run, :func:`lease_domain`).
    :param timeout: wall seconds to wait for the bridge (default 20 x duration, >= 120).
    :param watchers: other subscribers of /joint_states on the domain (a live view): the
        bridge counts subscribers before its first tick, so it must count these too, or it
        could start before the controller listens.
    :param composed: controller and bridge as nodes of one process (graph entry
        ``composed``; its exit code stands for both).
    :return: what happened.
    :raises RuntimeError: when the recorder does not start.
    """
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    params = dict(bridge_params)
    params.update(mode='lockstep', publish_rate=float(control_rate),
                  lockstep_timeout=float(params.get('lockstep_timeout', 5.0)))
    duration = float(params['duration'])
    bridge_yaml = write_parameter_file(out / 'sim_bridge.yaml', params)
    bag = out / 'bag'
    # Composed, the controller starts with the bridge: the bridge also waits for the
    # recorder to take the controller's topics, so that a bag starts at tick 0 either way.
    wait_topics = BRIDGE_TOPICS + (CONTROLLER_TOPICS if composed else ())
    # The simulation launch's graph, in lockstep and recorded: the same nodes and arguments.
    graph = {entry.key: entry for entry in simulation_graph(
        controller_config=str(controller_yaml), bridge_config=str(bridge_yaml),
        use_sim_time=True, record=True, bag=str(bag), record_topics=TOPICS, lockstep=True,
        control_rate=float(control_rate), wait_for_topics=wait_topics, watchers=watchers,
        composed=composed)}
    bridge = COMPOSED if composed else 'sim_bridge'
    others = ['recorder'] if composed else ['controller', 'recorder']
    started = time.monotonic()
    with contextlib.ExitStack() as held:
        domain = held.enter_context(lease_domain()) if domain is None else int(domain)
        with ProcessGroup(private_ros_env(domain), out / 'logs') as group:
            group.start_entry(graph['recorder'])
            recorder = group.procs['recorder']
            if not wait_for(lambda: bag.exists() or recorder.poll() is not None, 30):
                raise RuntimeError('the recorder did not start; see ' + str(out / 'logs'))
            if recorder.poll() is not None:
                raise RuntimeError('the recorder exited:\n' + group.log('recorder'))
            if not composed:
                group.start_entry(graph['controller'])
                lines = [f'subscribed to {t}' for t in CONTROLLER_TOPICS]
                wait_for(lambda: all(line in group.log('recorder') for line in lines), 30)
            group.start_entry(graph[bridge])
            limit = timeout if timeout is not None else max(120.0, 20.0 * duration)
            code = group.wait(bridge, timeout=limit)
            codes: Dict[str, Optional[int]] = dict(group.stop(others))
            if code is None:
                group.stop([bridge])
            codes[bridge] = code
    return NodesRun(bag, out / 'logs', codes, time.monotonic() - started)


def trace_from_bag(bag: Path, meta: Optional[Dict[str, Any]] = None) -> Trace:
    """Read a nodes run's bag into a :class:`Trace` (ShapeState and body poses).

    A bag cut off by a crash is read up to its last complete record. Pose samples whose body
    count differs from the first one's (a malformed message) are left out.

    :param bag: bag directory.
    :param meta: run description to attach.
    :return: the trace, sorted by stamp; no pose samples when the bag has none.
    :raises ShortRecording: one line naming the bag, when it cannot be read or holds no
        ShapeState.
    """
    from mcap.exceptions import McapError
    from shape_compliance.recording.bag_reader import read_bag
    rows: Dict[str, list] = {k: [] for k in ('t', 'nominal', 'desired', 'external',
                                             'shape_force', 'phase')}
    pose_t, positions, orientations = [], [], []
    names = []
    try:
        for topic, msg, _ in read_bag(bag, [SHAPE_STATE, BODY_POSES]):
            stamp = msg.header.stamp.sec + 1e-9 * msg.header.stamp.nanosec
            if topic == SHAPE_STATE:
                names = list(msg.names)
                rows['t'].append(stamp)
                rows['nominal'].append(np.asarray(msg.nominal))
                rows['desired'].append(np.asarray(msg.desired))
                rows['external'].append(np.asarray(msg.external_force))
                rows['shape_force'].append(np.asarray(msg.shape_force))
                rows['phase'].append(msg.phase)
            elif not positions or len(msg.poses) == len(positions[0]):
                pose_t.append(stamp)
                positions.append([(p.position.x, p.position.y, p.position.z)
                                  for p in msg.poses])
                orientations.append([(p.orientation.x, p.orientation.y, p.orientation.z,
                                      p.orientation.w) for p in msg.poses])
    except (OSError, McapError) as exc:
        raise ShortRecording(f'{bag}: unreadable bag ({exc})') from None
    if not rows['t']:
        raise ShortRecording(f'{bag}: no {SHAPE_STATE} messages')
    arrays = {k: np.asarray(v, dtype=float) for k, v in rows.items()}
    order = np.argsort(arrays['t'], kind='stable')
    arrays = {k: v[order] for k, v in arrays.items()}
    pose_t = np.asarray(pose_t, dtype=float)
    porder = np.argsort(pose_t, kind='stable')
    bodies = len(positions[0]) if positions else 0
    pos = np.asarray(positions, dtype=float).reshape(len(pose_t), bodies, 3)[porder]
    orn = np.asarray(orientations, dtype=float).reshape(len(pose_t), bodies, 4)[porder]
    info = dict(meta or {})
    info.setdefault('bag', str(bag))
    info.setdefault('duration', float(arrays['t'][-1]))
    return Trace(names=names, pose_t=pose_t[porder], positions=pos, orientations=orn,
                 meta=info, **arrays)


def run_spec(spec: RunSpec, run_dir: Path, domain: Optional[int] = None,
             watchers: int = 0, composed: bool = False) -> Trace:
    """Run one experiment spec through the nodes and read its bag back.

    The controller gets the spec's controller parameters as its parameter file, the bridge
    ``spec.bridge`` with the spec's duration. A spec with an early-stop rule runs its whole
    duration (the bridge has no such rule) and its trace is cut where the rule fires, which is
    the same trial because nothing after that moment affects what came before.

    :param spec: the run spec (``bridge``: the snake's parameters, or a ``scenario`` and
        ``seed``).
    :param run_dir: directory for the bag, logs and parameter files.
    :param domain: ROS domain id.
    :param watchers: other subscribers of /joint_states on the domain (see :func:`run_nodes`).
    :param composed: controller and bridge as nodes of one process (see :func:`run_nodes`).
    :return: the trace (meta: exit codes, wall time, bag path).
    """
    run_dir = Path(run_dir)
    run_dir.mkdir(parents=True, exist_ok=True)
    controller_yaml = write_parameter_file(run_dir / 'controller.yaml',
                                           spec.controller_parameters())
    bridge = dict(spec.bridge, duration=float(spec.duration), pose_rate=float(spec.pose_rate))
    result = run_nodes(controller_yaml, bridge, run_dir, float(spec.control_rate), domain,
                       watchers=watchers, composed=composed)
    meta = spec.meta()
    meta.update(mode='nodes', wall=result.wall, codes=dict(result.codes), bag=str(result.bag),
                composed=bool(composed))
    trace = trace_from_bag(result.bag, meta)
    if spec.stop is not None:
        for t, pos in zip(trace.pose_t, trace.positions):
            if spec.stop(t, pos):
                trace = truncate(trace, float(t))
                trace.meta['stopped_early'] = True
                break
    return trace
