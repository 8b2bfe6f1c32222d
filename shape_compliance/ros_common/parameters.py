"""Declare a node's parameters from its schema (:mod:`shape_compliance.params.schema`).

Every entry becomes a ROS parameter with a descriptor (description, range, read-only); the
values in force are checked against the schema's rules, so a bad value stops the node at start
with one :class:`~shape_compliance.params.schema.ParameterError` line, and a set at run time
is refused with the same words.
"""

from typing import Any, Callable, Dict, Iterable, List

from rcl_interfaces.msg import (FloatingPointRange, IntegerRange, ParameterDescriptor,
                                SetParametersResult)
from rclpy.exceptions import (InvalidParameterTypeException, InvalidParameterValueException,
                              ParameterException, ParameterUninitializedException)
from rclpy.node import Node
from rclpy.parameter import Parameter

from shape_compliance.params.schema import ParameterError, ParameterSchema, ParameterSpec

#: Schema type -> ROS parameter type.
ROS_TYPES: Dict[str, Parameter.Type] = {
    'bool': Parameter.Type.BOOL, 'int': Parameter.Type.INTEGER,
    'double': Parameter.Type.DOUBLE, 'string': Parameter.Type.STRING,
    'bool_array': Parameter.Type.BOOL_ARRAY, 'int_array': Parameter.Type.INTEGER_ARRAY,
    'double_array': Parameter.Type.DOUBLE_ARRAY, 'string_array': Parameter.Type.STRING_ARRAY,
}

#: Parameters rclpy itself declares on every node; not the schema's to know.
ROS_OWN = ('use_sim_time', 'start_type_description_service')


def descriptor(spec: ParameterSpec) -> ParameterDescriptor:
    """The ROS descriptor of one schema entry.

    :param spec: the entry.
    :return: description (with the rules ROS cannot express), range, read-only flag.
    """
    text = spec.description
    rules = spec.rules()
    if rules:
        text = f'{text} ({rules})' if text else rules
    desc = ParameterDescriptor(name=spec.name, type=ROS_TYPES[spec.type].value,
                               description=text, read_only=spec.read_only)
    bounds = spec.bounds
    if bounds is not None and spec.element_type == 'double' and not spec.is_array:
        desc.floating_point_range = [FloatingPointRange(from_value=float(bounds[0]),
                                                        to_value=float(bounds[1]))]
    elif bounds is not None and spec.element_type == 'int' and not spec.is_array:
        desc.integer_range = [IntegerRange(from_value=int(bounds[0]), to_value=int(bounds[1]))]
    return desc


def received_overrides(node: Node) -> Dict[str, Any]:
    """The parameter values given to the node (command line, parameter files), by name.

    rclpy keeps them in ``Node._parameter_overrides`` (since Foxy); without it, an empty dict:
    the values are then checked after declaring, and only unknown names go unreported.

    :param node: the node.
    :return: name -> value (None for an override whose type ROS could not tell, ``[]``).
    """
    overrides = getattr(node, '_parameter_overrides', None)
    if not isinstance(overrides, dict):
        return {}
    return {name: param.value for name, param in overrides.items()}


def unknown_overrides(schema: ParameterSchema, overrides: Iterable[str]) -> List[str]:
    """Overrides the node does not have, each with the nearest known name.

    :param schema: the node's schema.
    :param overrides: the names given to the node.
    :return: one sentence per unknown name.
    """
    lines = []
    for name in overrides:
        if name in schema or name in ROS_OWN or name.startswith('qos_overrides.'):
            continue
        lines.append(f"parameter '{name}' is not a parameter of this node, ignored"
                     f'{schema.did_you_mean(name)}')
    return lines


def plain_value(value: Any) -> Any:
    """A parameter value as plain Python: ROS arrays and tuples become lists.

    :param value: the value rclpy gives.
    :return: the same value, lists for sequences.
    """
    return value.tolist() if hasattr(value, 'tolist') else \
        list(value) if isinstance(value, (list, tuple)) else value


def declare_parameters(node: Node, schema: ParameterSchema) -> Dict[str, Any]:
    """Declare every schema entry on `node` and return the values in force, checked.

    Warns about overrides the node does not have, naming the nearest known parameter; an
    integer given for a double is taken as that double. Installs a set-parameters check built
    from the same schema.

    :param node: the node.
    :param schema: its parameters.
    :return: name -> value (lists for arrays, floats for doubles).
    :raises ParameterError: the first bad value, naming the parameter and the rule.
    """
    overrides = received_overrides(node)
    for line in unknown_overrides(schema, overrides):
        node.get_logger().warning(line)
    store = getattr(node, '_parameter_overrides', {})
    integers = (Parameter.Type.INTEGER, Parameter.Type.INTEGER_ARRAY)
    for name, value in overrides.items():
        if name not in schema or value is None:
            continue
        spec = schema.spec(name)
        checked = spec.check(plain_value(value))
        if spec.element_type == 'double' and store[name].type_ in integers:
            # ROS would refuse 500 for a double; take it as 500.0, as a reader would.
            store[name] = Parameter(name, ROS_TYPES[spec.type], checked)
    for name in schema.names():
        spec = schema.spec(name)
        default = ROS_TYPES[spec.type] if spec.is_array and not spec.default else \
            (list(spec.default) if spec.is_array else spec.default)
        try:
            node.declare_parameter(name, default, descriptor(spec))
        except InvalidParameterTypeException:
            raise ParameterError(name, f'must be of type {spec.type}',
                                 overrides.get(name)) from None
        except InvalidParameterValueException:
            raise ParameterError(name, spec.rules() or 'rejected', overrides.get(name)) \
                from None
        except ParameterException as exc:
            raise ParameterError(name, str(exc).split(':')[0]) from None
    values = parameter_values(node, schema)
    node.add_on_set_parameters_callback(set_parameters_check(schema))
    return values


def parameter_values(node: Node, schema: ParameterSchema) -> Dict[str, Any]:
    """The values in force of a node's declared schema parameters, checked.

    :param node: the node, its parameters declared by :func:`declare_parameters`.
    :param schema: its parameters.
    :return: name -> value (lists for arrays, floats for doubles; the default where unset).
    :raises ParameterError: the first bad value, naming the parameter and the rule.
    """
    values = {}
    for name in schema.names():
        spec = schema.spec(name)
        try:
            value = node.get_parameter(name).value
        except ParameterUninitializedException:
            value = None
        if value is None:
            value = list(spec.default) if spec.is_array else spec.default
        values[name] = spec.check(plain_value(value))
    return values


def set_parameters_check(schema: ParameterSchema
                         ) -> Callable[[List[Parameter]], SetParametersResult]:
    """An on-set-parameters callback that refuses values against the schema's rules.

    :param schema: the node's parameters.
    :return: the callback (for ``Node.add_on_set_parameters_callback``).
    """

    def check(params: List[Parameter]) -> SetParametersResult:
        for param in params:
            if param.name not in schema:
                continue
            try:
                schema.spec(param.name).check(plain_value(param.value))
            except ParameterError as exc:
                return SetParametersResult(successful=False, reason=str(exc))
        return SetParametersResult(successful=True)

    return check
