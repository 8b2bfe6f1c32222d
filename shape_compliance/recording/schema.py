"""Message definitions (MCAP schemas) for installed ROS 2 message types, as rosbag2 writes them.

rosbag2 (``rosbag2_cpp::LocalMessageDefinitionSource``) stores the *complete* definition of a
topic's type in the MCAP schema record, encoding ``ros2msg``: the raw text of the type's own
``.msg`` file (comments and all), then, for every type it depends on, recursively and each only
once, a line of 80 ``=``, a line ``MSG: pkg/Type`` and that type's raw ``.msg`` text. The
dependencies of one definition are visited in sorted order, depth first. This module reproduces
that byte for byte, so bags written here carry the same schema data as ``ros2 bag record``.

Two small deliberate differences, both for inputs rosbag2 cannot handle anyway: ``wstring`` counts
as a primitive (rosbag2 looks for a ``wstring.msg`` and falls back to IDL), and a package-relative
``Header`` resolves to ``std_msgs/Header`` when the package has no ``Header.msg`` of its own (the
ROS 1 convention; rosbag2 would fail to find ``pkg/Header``). When a type has no ``.msg`` file at
all, :func:`message_definition` falls back to the ``ros2idl`` encoding as rosbag2 does.
"""

from dataclasses import dataclass
import functools
import re
from typing import Callable, Optional, Set, Tuple

from shape_compliance.ros_common.resources import package_share_directory, ResourceNotFoundError

__all__ = [
    'DEFINITION_DELIMITER',
    'DefinitionNotFoundError',
    'MessageDefinition',
    'message_definition',
    'msg_definition_text',
    'normalize_type_name',
    'package_share_directory',
    'type_description_hash',
]

DEFINITION_DELIMITER = '=' * 80 + '\n'

# The same pattern rosbag2 uses: the first word of each line ("foo_msgs/Bar" in
# "foo_msgs/Bar[<=3] bar"); comment lines and bounded strings ("string<=10") never match.
_MSG_FIELD_TYPE_RE = re.compile(r'(?:^|\n)\s*([a-zA-Z0-9_/]+)(?:\[[^\]]*\])?\s+', re.ASCII)
_IDL_INCLUDE_RE = re.compile(r'(?:^|\n)#include\s+(?:"|<)([a-zA-Z0-9_/]+)\.idl(?:"|>)', re.ASCII)
_ROS_NAME = r'[a-zA-Z][a-zA-Z0-9_]*'
_TYPE_NAME_RE = re.compile(rf'^({_ROS_NAME})/(?:({_ROS_NAME})/)?({_ROS_NAME})$', re.ASCII)

_PRIMITIVE_TYPES = frozenset({
    'bool', 'byte', 'char', 'float32', 'float64', 'int8', 'uint8', 'int16', 'uint16',
    'int32', 'uint32', 'int64', 'uint64', 'string', 'wstring'})

# rosbag2's ROSBAG2_CPP_LOCAL_MESSAGE_DEFINITION_SOURCE_MAX_RECURSION_DEPTH.
_MAX_RECURSION_DEPTH = 50


class DefinitionNotFoundError(ResourceNotFoundError):
    """No installed definition file exists for a message type."""


@dataclass(frozen=True)
class MessageDefinition:
    """The complete definition of a message type, ready for an MCAP schema record.

    :param name: schema name, ``pkg/msg/Type``
    :param encoding: ``ros2msg`` or ``ros2idl``
    :param text: the concatenated definition text
    """

    name: str
    encoding: str
    text: str

    @property
    def data(self) -> bytes:
        """Return the definition text encoded as UTF-8, as stored in the schema record."""
        return self.text.encode('utf-8')


def normalize_type_name(type_name: str) -> str:
    """Return ``pkg/msg/Type`` for ``pkg/msg/Type`` or ``pkg/Type``.

    :param type_name: a message type name
    :return: the full type name, with its interface namespace
    :raises ValueError: if the name is not of either form
    """
    package, namespace, name = _split_type_name(type_name)
    return f'{package}/{namespace}/{name}'


def _split_type_name(type_name: str) -> Tuple[str, str, str]:
    match = _TYPE_NAME_RE.match(type_name)
    if match is None:
        raise ValueError(f'not a ROS message type name: {type_name!r}')
    package, namespace, name = match.groups()
    return package, namespace or 'msg', name


@functools.lru_cache(maxsize=None)
def _definition_file_text(package: str, namespace: str, name: str, extension: str) -> str:
    try:
        path = package_share_directory(package) / namespace / f'{name}{extension}'
    except ResourceNotFoundError as exc:
        raise DefinitionNotFoundError(str(exc)) from None
    try:
        # newline='' keeps the file's bytes: rosbag2 stores the text unaltered.
        with open(path, encoding='utf-8', newline='') as stream:
            return stream.read()
    except FileNotFoundError:
        raise DefinitionNotFoundError(f'no definition file {path}') from None


def _msg_dependencies(text: str, package: str) -> Set[str]:
    dependencies = set()
    for match in _MSG_FIELD_TYPE_RE.finditer(text):
        field_type = match.group(1)
        if field_type in _PRIMITIVE_TYPES:
            continue
        if '/' in field_type:
            dependencies.add(field_type)
        elif field_type == 'Header' and not _has_msg(package, 'Header'):
            dependencies.add('std_msgs/Header')
        else:
            dependencies.add(f'{package}/{field_type}')
    return dependencies


def _has_msg(package: str, name: str) -> bool:
    try:
        _definition_file_text(package, 'msg', name, '.msg')
    except DefinitionNotFoundError:
        return False
    return True


def _idl_dependencies(text: str, package: str) -> Set[str]:
    return set(_IDL_INCLUDE_RE.findall(text))


def _full_text(root: str, extension: str, keyword: str,
               dependencies: Callable[[str, str], Set[str]]) -> str:
    seen: Set[str] = set()

    def append_recursive(type_name: str, depth: int) -> str:
        if depth <= 0:
            raise RecursionError(f'reached max recursion depth resolving definition of {root}')
        package, namespace, name = _split_type_name(type_name)
        text = _definition_file_text(package, namespace, name, extension)
        result = text
        for dependency in sorted(dependencies(text, package)):
            if dependency not in seen:
                seen.add(dependency)
                result += '\n' + DEFINITION_DELIMITER + f'{keyword}: {dependency}\n'
                result += append_recursive(dependency, depth - 1)
        return result

    return append_recursive(root, _MAX_RECURSION_DEPTH)


@functools.lru_cache(maxsize=None)
def msg_definition_text(type_name: str) -> str:
    """Return the ``ros2msg`` schema text of an installed message type, as rosbag2 writes it.

    :param type_name: ``pkg/msg/Type`` or ``pkg/Type``
    :return: the type's ``.msg`` text followed by those of all its dependencies
    :raises DefinitionNotFoundError: if the type, or one it depends on, has no ``.msg`` file
    :raises ValueError: if ``type_name`` is not a message type name
    """
    return _full_text(normalize_type_name(type_name), '.msg', 'MSG', _msg_dependencies)


@functools.lru_cache(maxsize=None)
def message_definition(type_name: str) -> MessageDefinition:
    """Return the complete definition of a message type for an MCAP schema record.

    ``ros2msg`` when ``.msg`` files exist for the type and all its dependencies, otherwise
    ``ros2idl`` (every definition, the root's included, preceded by ``IDL: pkg/msg/Type``),
    like rosbag2.

    :param type_name: ``pkg/msg/Type`` or ``pkg/Type``
    :return: schema name, encoding and text
    :raises DefinitionNotFoundError: if neither form of definition is installed
    :raises ValueError: if ``type_name`` is not a message type name
    """
    full_name = normalize_type_name(type_name)
    try:
        return MessageDefinition(full_name, 'ros2msg', msg_definition_text(full_name))
    except DefinitionNotFoundError:
        pass
    text = DEFINITION_DELIMITER + f'IDL: {full_name}\n'
    text += _full_text(full_name, '.idl', 'IDL', _idl_dependencies)
    return MessageDefinition(full_name, 'ros2idl', text)


@functools.lru_cache(maxsize=None)
def type_description_hash(type_name: str) -> Optional[str]:
    """Return the RIHS01 type hash rosidl generated for a type, or None if unavailable.

    :param type_name: ``pkg/msg/Type`` or ``pkg/Type``
    :return: ``RIHS01_<hex>``, as rosbag2 stores it in ``type_description_hash``
    """
    import json
    full_name = normalize_type_name(type_name)
    package, namespace, name = _split_type_name(full_name)
    try:
        text = _definition_file_text(package, namespace, name, '.json')
        for entry in json.loads(text).get('type_hashes', []):
            if entry.get('type_name') == full_name:
                return entry.get('hash_string')
    except (DefinitionNotFoundError, ValueError, AttributeError):
        pass
    return None
