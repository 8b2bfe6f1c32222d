"""The node graph, described once: which executables run, with which parameters and names.

Plain Python and data, no ROS and no ``launch`` import, so that the launch files
(``launch/*.launch.py``, through :mod:`shape_compliance.ros_common.launch_actions`) and the
venv's process launcher (:mod:`shape_compliance.experiments.launch`, which the experiments'
nodes mode uses) start the very same nodes with the very same command lines.

A graph is a list of :class:`NodeEntry`, in start order. Two graphs are offered:

* :func:`simulation_graph`: recorder (``record``), gait planner (``planner_plan``),
  controller and the PyBullet bridge, for the snake or the hexapod;
* :func:`robot_graph`: the controller alone for a real robot, plus robot_state_publisher when
  a description is given, and optionally a ros2_control controller manager with its spawners.

Entries of other packages (robot_state_publisher, controller_manager) are ``optional``: a
launcher starts them only where their package is installed, and says so otherwise.
"""

from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Dict, List, Mapping, Optional, Sequence, Tuple, Union

import yaml

PACKAGE = 'shape_compliance'
#: Robot -> (bridge parameter file, default controller config), paths in config/.
ROBOTS: Dict[str, Tuple[str, str]] = {
    'snake': ('bridge/sim_snake.yaml', 'controllers/fig2_whole_body.yaml'),
    'hexapod': ('bridge/sim_hexapod.yaml', 'controllers/fig9_hexapod.yaml'),
}
#: ros2_control controllers file of each robot, in config/.
CONTROLLERS_FILES: Dict[str, str] = {
    'snake': 'ros2_control/snake_controllers.yaml',
    'hexapod': 'ros2_control/hexapod_controllers.yaml',
}
#: The forward_command_controller of the controllers files; it takes the controller's
#: ``~/commands`` (Float64MultiArray in joint_names order) on ``<name>/commands``, relative, so
#: that a namespace moves the controller manager and its controllers with the controller.
FORWARD_CONTROLLER = 'forward_position_controller'
FORWARD_COMMANDS = f'{FORWARD_CONTROLLER}/commands'
#: The controller's topics that are meant to be remapped, by the name the node uses.
CONTROLLER_INPUT = 'joint_states'
CONTROLLER_COMMANDS = '~/commands'
CONTROLLER_JOINT_COMMANDS = '~/joint_commands'
#: The bridge's command topic (its ``command_topic`` default) remapped to the controller's
#: ``~/joint_commands`` as the bridge beside it names it.
BRIDGE_COMMANDS_REMAP = ('joint_commands', 'shape_controller/joint_commands')
#: The controller's command history when a recorder takes its commands: 0.5 s at 200 Hz.
RECORDED_COMMAND_HISTORY = 100
#: The executable that holds several nodes in one process (:mod:`..ros_common.container`).
CONTAINER = 'node_container'
#: The key of the simulation graph's container entry (controller and bridge).
COMPOSED = 'composed'
#: The node class of each executable of ours a container can hold, as ``module:Class``: the
#: container loads it by name, as a component container loads a plugin.
COMPONENTS: Dict[str, str] = {
    'controller': 'shape_compliance.nodes.controller_node:ControllerNode',
    'sim_bridge': 'sim_bridge.bridge_node:SimBridgeNode',
}


@dataclass(frozen=True)
class NodeEntry:
    """One node of a graph: what to run and how to name and configure it.

    ``parameter_files`` are absolute paths or names relative to the package's ``config/``
    directory, applied in order and passed whole (this package's are keyed ``/**:``, the
    ros2_control files ``/**/<node>:``, so a namespace never hides them; see
    :mod:`.parameter_files`); ``parameters`` come after them and win. ``remappings`` are
    (from, to) pairs in the node's own names (``joint_states``, ``~/commands``).
    A container entry (:func:`compose`) runs ``composed``, each with its own files,
    parameters, remappings and namespace, in one process; it has none of its own.
    """

    key: str
    executable: str
    name: str
    package: str = PACKAGE
    namespace: str = ''
    parameter_files: Tuple[str, ...] = ()
    parameters: Mapping[str, Any] = field(default_factory=dict)
    remappings: Tuple[Tuple[str, str], ...] = ()
    arguments: Tuple[str, ...] = ()
    optional: bool = False
    composed: Tuple['NodeEntry', ...] = ()

    def parameter_paths(self, config_dir: Union[str, Path]) -> List[str]:
        """Return the parameter files as paths, relative names resolved in `config_dir`.

        :param config_dir: the package's config directory (source tree or installed share).
        :return: one path per file, in order.
        """
        return [str(config_path(f, config_dir)) for f in self.parameter_files]


@dataclass(frozen=True)
class LaunchArgument:
    """An argument of a launch file (``name:=value``); every value is a string there."""

    name: str
    default: str
    description: str
    choices: Tuple[str, ...] = ()


_BOOLS = ('true', 'false')

SIMULATION_ARGUMENTS: Tuple[LaunchArgument, ...] = (
    LaunchArgument('robot', 'snake', 'Simulated robot', tuple(ROBOTS)),
    LaunchArgument('controller_config', '',
                   "Controller parameter file: a path or a name in config/ (default: the "
                   "robot's, fig2_whole_body or fig9_hexapod)"),
    LaunchArgument('bridge_config', '',
                   "sim_bridge parameter file (default: the robot's, "
                   'config/bridge/sim_snake.yaml or config/bridge/sim_hexapod.yaml)'),
    LaunchArgument('use_sim_time', 'true', 'Controller, recorder and planner on /clock',
                   _BOOLS),
    LaunchArgument('record', 'false', 'Also run the recorder', _BOOLS),
    LaunchArgument('bag', '', 'Bag directory of the recorder (default runs/<time>)'),
    LaunchArgument('planner_plan', '', 'Also run gait_planner with this plan file'),
    LaunchArgument('lockstep', 'false',
                   'Bridge in lockstep with the controller (one command per joint state)',
                   _BOOLS),
    LaunchArgument('composed', 'false',
                   f'Controller and bridge as nodes of one process ({CONTAINER}: one context, '
                   'one executor)', _BOOLS),
    LaunchArgument('namespace', '', 'Namespace of every node'),
)

ROBOT_ARGUMENTS: Tuple[LaunchArgument, ...] = (
    LaunchArgument('controller_config', '',
                   'Controller parameter file: a path or a name in config/ (required: the '
                   "robot's joint names and gains)"),
    LaunchArgument('description', '',
                   'URDF file of the robot; given, robot_state_publisher publishes it and TF'),
    LaunchArgument('use_sim_time', 'false', 'Run on /clock', _BOOLS),
    LaunchArgument('lifecycle', 'false', 'Run the managed controller (controller_lifecycle)',
                   _BOOLS),
    LaunchArgument('joint_states', '',
                   'Topic of the joint states with efforts (default joint_states)'),
    LaunchArgument('commands', '',
                   'Topic of the Float64MultiArray commands (default ~/commands; '
                   f'{FORWARD_COMMANDS} with ros2_control:=true)'),
    LaunchArgument('joint_commands', '',
                   'Topic of the JointState commands (default ~/joint_commands)'),
    LaunchArgument('ros2_control', 'false',
                   'Also start ros2_control_node and spawn joint_state_broadcaster and '
                   f'{FORWARD_CONTROLLER} (needs a description with a <ros2_control> block)',
                   _BOOLS),
    LaunchArgument('robot', 'snake', 'Which controllers file ros2_control uses',
                   tuple(CONTROLLERS_FILES)),
    LaunchArgument('controllers_file', '',
                   "ros2_control controllers file (default: the robot's in "
                   'config/ros2_control/)'),
    LaunchArgument('namespace', '', 'Namespace of every node'),
)


def parse_arguments(specs: Sequence[LaunchArgument],
                    values: Mapping[str, str]) -> Dict[str, Any]:
    """Check launch argument values and type them (``true``/``false`` become bools).

    :param specs: the launch file's arguments.
    :param values: name -> value as given (missing ones take their default).
    :return: name -> value.
    :raises ValueError: naming an unknown argument or a value not among the choices.
    """
    known = {s.name: s for s in specs}
    unknown = sorted(set(values) - set(known))
    if unknown:
        raise ValueError(f'unknown launch argument {unknown[0]!r}; arguments: '
                         f"{', '.join(known)}")
    typed: Dict[str, Any] = {}
    for spec in specs:
        value = str(values.get(spec.name, spec.default)).strip()
        if spec.choices and value.lower() not in spec.choices and value not in spec.choices:
            raise ValueError(f"launch argument '{spec.name}' must be one of "
                             f"{', '.join(spec.choices)}, got {value!r}")
        typed[spec.name] = value.lower() == 'true' if spec.choices == _BOOLS else value
    return typed


#: The folders of config/ that hold node parameter files, looked in for a bare name.
PARAMETER_FOLDERS = ('controllers', 'bridge')


def config_path(name: str, config_dir: Union[str, Path]) -> Path:
    """A parameter file: a path as given when it exists or is absolute, else in `config_dir`.

    :param name: a path, a path in config/ (``controllers/fig2_whole_body.yaml``), or a file
        name or stem in one of its :data:`PARAMETER_FOLDERS` (``fig2_whole_body``).
    :param config_dir: the package's config directory.
    :return: the path (not checked to exist when none of the candidates does).
    """
    path = Path(name).expanduser()
    if path.is_absolute() or path.is_file():
        return path
    if path.suffix not in ('.yaml', '.yml'):
        path = path.with_name(path.name + '.yaml')
    candidates = [Path(config_dir) / path] + [Path(config_dir) / folder / path
                                              for folder in PARAMETER_FOLDERS]
    return next((c for c in candidates if c.is_file()), candidates[0])


def simulation_graph(robot: str = 'snake', controller_config: str = '',
                     bridge_config: str = '', use_sim_time: bool = True, record: bool = False,
                     bag: str = '', record_topics: Sequence[str] = (), planner_plan: str = '',
                     lockstep: bool = False, control_rate: Optional[float] = None,
                     wait_for_topics: Sequence[str] = (), namespace: str = '',
                     watchers: int = 0, composed: bool = False) -> List[NodeEntry]:
    """The simulation: [recorder], [gait planner], controller, bridge, in start order.

    :param robot: 'snake' or 'hexapod' (picks the default parameter files).
    :param controller_config: the controller's parameter file ('' = the robot's).
    :param bridge_config: the bridge's parameter file ('' = the robot's).
    :param use_sim_time: controller, recorder and planner follow the bridge's /clock.
    :param record: run the recorder.
    :param bag: the recorder's output ('' = its default).
    :param record_topics: what the recorder records (empty: everything).
    :param planner_plan: a plan file for gait_planner ('' = no planner).
    :param lockstep: the controller steps once per joint state and the bridge waits for it;
        the bridge also waits for the controller's (and the recorder's) subscriptions.
    :param control_rate: the controller's ``rate`` [Hz] (None: its file's).
    :param wait_for_topics: with lockstep, topics the bridge waits to have a subscriber.
    :param namespace: namespace of every node.
    :param watchers: with lockstep, other subscribers of the joint states the bridge waits
        for (a live view), so that it cannot start before the controller listens.
    :param composed: controller and bridge as nodes of one process, in one entry
        (:data:`COMPOSED`, see :func:`compose`) in the place of theirs.
    :return: the entries.
    :raises ValueError: for an unknown robot.
    """
    if robot not in ROBOTS:
        raise ValueError(f"robot must be one of {', '.join(ROBOTS)}, got {robot!r}")
    bridge_file, controller_file = ROBOTS[robot]
    sim_time = {'use_sim_time': True} if use_sim_time else {}
    graph = []
    if record:
        params: Dict[str, Any] = dict(sim_time)
        if bag:
            params['output'] = str(bag)
        if record_topics:
            params['topics'] = list(record_topics)
        graph.append(NodeEntry('recorder', 'recorder', 'recorder', namespace=namespace,
                               parameters=params))
    if planner_plan:
        graph.append(NodeEntry('gait_planner', 'gait_planner', 'gait_planner',
                               namespace=namespace, parameters=dict(sim_time),
                               arguments=('--plan', str(planner_plan))))
    # Nothing in a simulation reads the ros2_control array (the bridge takes ~/joint_commands):
    # not publishing it is one topic less in every tick.
    controller: Dict[str, Any] = dict(sim_time, commands_array_decimation=0)
    if lockstep:
        # One joint state per command: a sample lost to best effort would stall the step.
        controller.update(trigger='feedback', joint_states_qos='reliable')
    if record:
        # The recorder keeps every command even when it falls behind for a while.
        controller['command_history_depth'] = RECORDED_COMMAND_HISTORY
    if control_rate is not None:
        controller['rate'] = float(control_rate)
    graph.append(NodeEntry('controller', 'controller', 'shape_controller', namespace=namespace,
                           parameter_files=(controller_config or controller_file,),
                           parameters=controller))
    # The bridge has the joint angles and the ground truth: in simulation it publishes every
    # transform itself, whether or not robot_state_publisher is installed.
    bridge: Dict[str, Any] = {'tf.link_transforms': 'bridge'}
    if lockstep:
        # The controller's subscription, and the recorder's: a recorded run starts at tick 0.
        bridge.update(mode='lockstep', wait_for_subscribers=1 + int(record) + int(watchers))
        if wait_for_topics:
            bridge['wait_for_topics'] = ' '.join(wait_for_topics)
    graph.append(NodeEntry('sim_bridge', 'sim_bridge', 'sim_bridge', namespace=namespace,
                           parameter_files=(bridge_config or bridge_file,), parameters=bridge,
                           remappings=(BRIDGE_COMMANDS_REMAP,)))
    if composed:
        # The controller first: its subscription exists before the bridge's first tick.
        graph[-2:] = [compose(graph[-2:])]
    return graph


def compose(entries: Sequence[NodeEntry], key: str = COMPOSED) -> NodeEntry:
    """One container entry that runs `entries` as nodes of one process, in this order.

    :param entries: nodes of this package whose executable is in :data:`COMPONENTS`.
    :param key: the container's key (its process and log name).
    :return: the entry (executable :data:`CONTAINER`).
    :raises ValueError: for a node a container cannot hold, or one with non-ROS arguments
        (a node's class takes only its ROS arguments).
    """
    for entry in entries:
        if entry.package != PACKAGE or entry.executable not in COMPONENTS:
            raise ValueError(f'{entry.key}: a container holds only '
                             f"{', '.join(COMPONENTS)}, not {entry.executable}")
        if entry.arguments or entry.composed:
            raise ValueError(f'{entry.key}: a composed node takes ROS arguments only')
    return NodeEntry(key, CONTAINER, key, composed=tuple(entries))


def robot_state_publisher(description: str, use_sim_time: bool = False,
                          namespace: str = '') -> NodeEntry:
    """robot_state_publisher with a URDF file's text as ``robot_description``.

    Started only where robot_state_publisher is installed (a Jazzy install, not the venv).

    :param description: the URDF file.
    :param use_sim_time: follow /clock.
    :param namespace: its namespace.
    :return: the entry.
    :raises OSError: when the file cannot be read.
    """
    text = Path(description).expanduser().read_text(encoding='utf-8')
    params: Dict[str, Any] = {'robot_description': text}
    if use_sim_time:
        params['use_sim_time'] = True
    return NodeEntry('robot_state_publisher', 'robot_state_publisher', 'robot_state_publisher',
                     package='robot_state_publisher', namespace=namespace, parameters=params,
                     optional=True)


def robot_graph(controller_config: str, description: str = '', use_sim_time: bool = False,
                lifecycle: bool = False, joint_states: str = '', commands: str = '',
                joint_commands: str = '', ros2_control: bool = False, robot: str = 'snake',
                controllers_file: str = '', namespace: str = '') -> List[NodeEntry]:
    """A real robot: the controller, [robot_state_publisher], [ros2_control and spawners].

    :param controller_config: the controller's parameter file (required).
    :param description: a URDF file ('' = no robot_state_publisher).
    :param use_sim_time: follow /clock.
    :param lifecycle: run controller_lifecycle instead of controller.
    :param joint_states: remap the controller's input ('' = joint_states).
    :param commands: remap ``~/commands`` ('' = keep; with ros2_control the forward
        controller's topic).
    :param joint_commands: remap ``~/joint_commands`` ('' = keep).
    :param ros2_control: start ros2_control_node with the controllers file and spawn
        joint_state_broadcaster and the forward controller.
    :param robot: whose controllers file (snake, hexapod).
    :param controllers_file: the controllers file ('' = the robot's).
    :param namespace: namespace of every node.
    :return: the entries.
    :raises ValueError: without a controller config, or for an unknown robot.
    """
    if not controller_config:
        raise ValueError('the robot graph needs controller_config:=FILE (the robot\'s joint '
                         'names and gains; e.g. fig2_whole_body for the SEA snake)')
    if robot not in CONTROLLERS_FILES:
        raise ValueError(f"robot must be one of {', '.join(CONTROLLERS_FILES)}, got {robot!r}")
    if ros2_control and not commands:
        commands = FORWARD_COMMANDS
    remaps = tuple((a, b) for a, b in ((CONTROLLER_INPUT, joint_states),
                                       (CONTROLLER_COMMANDS, commands),
                                       (CONTROLLER_JOINT_COMMANDS, joint_commands)) if b)
    sim_time = {'use_sim_time': True} if use_sim_time else {}
    exe = 'controller_lifecycle' if lifecycle else 'controller'
    graph = [NodeEntry('controller', exe, 'shape_controller', namespace=namespace,
                       parameter_files=(controller_config,), parameters=dict(sim_time),
                       remappings=remaps)]
    if description:
        graph.append(robot_state_publisher(description, use_sim_time, namespace))
    if ros2_control:
        controllers = controllers_file or CONTROLLERS_FILES[robot]
        # The whole file: the controllers read their own sections of it. Jazzy's controller
        # manager subscribes the relative robot_description, robot_state_publisher's topic.
        graph.append(NodeEntry('ros2_control_node', 'ros2_control_node', 'controller_manager',
                               package='controller_manager', namespace=namespace,
                               parameter_files=(controllers,), parameters=dict(sim_time),
                               optional=True))
        for name in ('joint_state_broadcaster', FORWARD_CONTROLLER):
            graph.append(NodeEntry(f'spawner_{name}', 'spawner', f'spawner_{name}',
                                   package='controller_manager', namespace=namespace,
                                   arguments=(name, '--controller-manager', 'controller_manager'),
                                   optional=True))
    return graph


def parameter_text(value: Any) -> str:
    """A parameter value as ROS reads it after ``-p name:=`` (YAML, one line).

    :param value: bool, number, string or list of them.
    :return: the text.
    """
    text = yaml.safe_dump(value, default_flow_style=True, width=1 << 30).strip()
    return text[:-3].strip() if text.endswith('...') else text


def ros_arguments(entry: NodeEntry, parameter_files: Sequence[str]) -> List[str]:
    """The command line after the executable: its arguments, then ``--ros-args ...``.

    :param entry: the node.
    :param parameter_files: its parameter files as paths (see
        :meth:`NodeEntry.parameter_paths`).
    :return: the arguments.
    """
    args = list(entry.arguments) + ['--ros-args', '-r', f'__node:={entry.name}']
    if entry.namespace:
        args += ['-r', f'__ns:=/{entry.namespace.strip("/")}']
    for path in parameter_files:
        args += ['--params-file', str(path)]
    for name, value in entry.parameters.items():
        args += ['-p', f'{name}:={parameter_text(value)}']
    for source, target in entry.remappings:
        args += ['-r', f'{source}:={target}']
    return args


def container_arguments(entry: NodeEntry, config_dir: Union[str, Path]) -> List[str]:
    """The command line of a container after the executable: one ``--node`` part per node.

    :param entry: a container entry (:func:`compose`).
    :param config_dir: the package's config directory (for the nodes' parameter files).
    :return: the arguments (``--node module:Class --ros-args ...`` per node).
    """
    args: List[str] = []
    for node in entry.composed:
        args += ['--node', COMPONENTS[node.executable],
                 *ros_arguments(node, node.parameter_paths(config_dir))]
    return args
