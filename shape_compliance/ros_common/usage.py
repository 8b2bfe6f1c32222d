"""``--help`` for every node: its usage and its parameters, from its schema.

A node's ``main`` asks :func:`answer_command_line` first, before ``rclpy.init``: ``-h`` or
``--help`` prints the usage and the schema's parameters and exits 0 without starting
anything; an argument the node does not take is one line and exit code 2. ROS's own
arguments (``--ros-args ... [--]``) are left to ROS.
"""

import sys
from typing import List, Optional, Sequence, TextIO

from shape_compliance.params.schema import ParameterSchema

HELP = ('-h', '--help')


def user_arguments(argv: Sequence[str]) -> List[str]:
    """The arguments of a command line that are not ROS's (argv[0] dropped).

    :param argv: the command line, program name first.
    :return: what lies outside every ``--ros-args ... --`` block.
    """
    kept: List[str] = []
    in_ros = False
    for arg in list(argv)[1:]:
        if arg == '--ros-args':
            in_ros = True
        elif in_ros and arg == '--':
            in_ros = False
        elif not in_ros:
            kept.append(arg)
    return kept


def parameter_lines(schema: ParameterSchema) -> List[str]:
    """One paragraph per parameter: name, type, default, rules; then its description.

    :param schema: the node's schema.
    :return: the lines (``['  (none)']`` for a node without parameters).
    """
    lines = []
    for name in schema.names():
        spec = schema.spec(name)
        default = repr(list(spec.default) if spec.is_array else spec.default)
        if len(default) > 60:
            default = default[:56] + ' ...'
        rules = '; '.join(r for r in (spec.rules(), 'read-only' if spec.read_only else '')
                          if r)
        lines.append(f'  {name} ({spec.type}, default {default}'
                     f'{"; " + rules if rules else ""})')
        if spec.description:
            lines.append(f'      {" ".join(spec.description.split())}')
    return lines or ['  (none)']


def usage(program: str, summary: str, schema: ParameterSchema, extra: str = '') -> str:
    """The help text of a node.

    :param program: the executable's name.
    :param summary: what the node does, a few lines.
    :param schema: its parameters.
    :param extra: more text after the summary (topics, examples).
    :return: the text.
    """
    head = [f'usage: {program} [-h] [--ros-args [-p NAME:=VALUE] [--params-file FILE] '
            '[-r FROM:=TO] ...]', '', summary.strip()]
    if extra:
        head += ['', extra.strip('\n')]
    head += ['', f'parameters (ros2 param describe /{schema.namespace} NAME):']
    return '\n'.join(head + parameter_lines(schema)) + '\n'


def answer_command_line(argv: Optional[Sequence[str]], program: str, summary: str,
                        schema: ParameterSchema, extra: str = '',
                        out: TextIO = sys.stdout) -> Optional[int]:
    """Answer ``--help`` and refuse arguments the node does not take, before ROS starts.

    :param argv: the command line (default sys.argv).
    :param program: the executable's name.
    :param summary: what the node does.
    :param schema: its parameters.
    :param extra: more help text (topics).
    :param out: where the help goes.
    :return: 0 after printing the help, 2 after an unknown argument, None to go on.
    """
    args = user_arguments(sys.argv if argv is None else argv)
    if any(a in HELP for a in args):
        out.write(usage(program, summary, schema, extra))
        out.flush()
        return 0
    if args:
        print(f'{program}: error: unrecognized arguments: {" ".join(args)} (node parameters '
              f'go after --ros-args: -p NAME:=VALUE; see {program} --help)', file=sys.stderr,
              flush=True)
        return 2
    return None
