"""A node's parameter file: one section keyed ``/**:``, read and written. No ROS here.

Every parameter file of this package configures one node, and is keyed ``/**:`` rather than
by the node's name: rcl matches ``/**`` against every node, whatever its name and namespace,
so the file reaches a node that a parent launch file puts under a namespace
(``PushRosNamespace``) or renames, where a ``/shape_controller:`` section would silently be
skipped and the node would start on its defaults. A file is given to one node (a process's
``--params-file``, a composed node's own ``--ros-args``), so the wildcard never reaches
another one.
"""

from pathlib import Path
from typing import Any, Dict, Mapping, Union

import numpy as np
import yaml

#: The key of a node's parameter file: every node, under any namespace.
ALL_NODES = '/**'


def read_parameter_file(path: Union[str, Path]) -> Dict[str, Any]:
    """The parameters of a node's parameter file.

    :param path: the YAML file.
    :return: its ``ros__parameters``, nested as in the file.
    :raises ValueError: when the file is not one ``/**:`` section with ``ros__parameters``
        (naming what it holds instead).
    """
    with open(path, encoding='utf-8') as handle:
        data = yaml.safe_load(handle)
    keys = sorted(data) if isinstance(data, Mapping) else []
    if keys != [ALL_NODES] or not isinstance(data[ALL_NODES], Mapping) \
            or not isinstance(data[ALL_NODES].get('ros__parameters'), Mapping):
        raise ValueError(f"{path}: a node's parameter file holds one section "
                         f"'{ALL_NODES}: {{ros__parameters: ...}}' (it reaches the node under "
                         f'any namespace), found {keys or type(data).__name__}')
    return dict(data[ALL_NODES]['ros__parameters'])


def write_parameter_file(path: Union[str, Path], params: Mapping[str, Any]) -> Path:
    """Write a node's parameter file (numpy values as plain numbers and lists).

    :param path: the file to write.
    :param params: the parameters, flat or nested.
    :return: `path`.
    """
    clean = {str(k): plain(v) for k, v in params.items()}
    Path(path).write_text(yaml.safe_dump({ALL_NODES: {'ros__parameters': clean}}),
                          encoding='utf-8')
    return Path(path)


def plain(value: Any) -> Any:
    """Numpy values to plain Python (floats stay floats, so ROS types them as doubles)."""
    if isinstance(value, Mapping):
        return {k: plain(v) for k, v in value.items()}
    if isinstance(value, np.ndarray):
        value = value.tolist()
    if isinstance(value, (list, tuple)):
        return [plain(v) for v in value]
    if isinstance(value, np.generic):
        return value.item()
    return value
