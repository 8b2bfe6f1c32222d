"""A node's parameters, declared once in generate_parameter_library's YAML form.

One file per node names every parameter with its ``type``, ``default_value``,
``description``, ``read_only`` flag and ``validation`` rules; nested mappings give dotted
names (``sea: {stiffness: ...}`` is ``sea.stiffness``). This module reads such a file and
checks plain dicts against it, with no ROS import, so the core (the factory, the experiments)
and the nodes share one table. The nodes' ROS side is :mod:`shape_compliance.ros_common`.

Rules understood (generate_parameter_library's names): ``bounds<>``, ``gt<>``, ``gt_eq<>``,
``lt<>``, ``lt_eq<>``, ``one_of<>``, ``not_empty<>``, ``unique<>``, ``size_gt<>``,
``size_lt<>``, ``element_bounds<>``, ``lower_element_bounds<>``, ``upper_element_bounds<>``,
``subset_of<>``.

The experiment files (``config/experiments``), which are never ROS parameters, are described
in the same form with two additions of theirs: type ``yaml`` for a structured value (a list of
mappings, a nullable number) that its own module checks, and, as generate_parameter_library
allows, no ``default_value`` for a key the file must give (:meth:`ParameterSchema.complete`).
"""

import copy
from dataclasses import dataclass, field
import math
import numbers
from pathlib import Path
from typing import Any, Dict, Iterator, List, Mapping, Optional, Sequence, Tuple, Union

import yaml

#: Parameter types of generate_parameter_library and the element type of each.
TYPES: Dict[str, Tuple[str, bool]] = {
    'bool': ('bool', False), 'int': ('int', False), 'double': ('double', False),
    'string': ('string', False), 'bool_array': ('bool', True), 'int_array': ('int', True),
    'double_array': ('double', True), 'string_array': ('string', True),
    'yaml': ('yaml', False),
}
#: The default of a key that must be given (a spec without ``default_value``).
REQUIRED = type('Required', (), {'__repr__': lambda self: 'REQUIRED'})()

_SPEC_KEYS = {'type', 'default_value', 'description', 'read_only', 'validation'}
_RULES = {'bounds<>', 'gt<>', 'gt_eq<>', 'lt<>', 'lt_eq<>', 'one_of<>', 'not_empty<>',
          'unique<>', 'size_gt<>', 'size_lt<>', 'element_bounds<>', 'lower_element_bounds<>',
          'upper_element_bounds<>', 'subset_of<>'}
_ELEMENT_NAMES = {'bool': 'a bool', 'int': 'an integer', 'double': 'a double',
                  'string': 'a string', 'yaml': 'a YAML value'}


class ParameterError(ValueError):
    """A parameter value breaks a rule of its schema; the message is one line.

    :param name: the parameter.
    :param rule: the rule it breaks, in words (``must be in [1, 2000]``).
    :param value: the offending value.
    :param unknown: the schema has no parameter of this name.
    :param hint: for an unknown name, :meth:`ParameterSchema.did_you_mean`'s words.
    """

    def __init__(self, name: str, rule: str, value: Any = None, unknown: bool = False,
                 hint: str = '') -> None:
        self.name = name
        self.rule = rule
        self.value = value
        self.unknown = unknown
        self.hint = hint
        got = '' if value is None else f', got {_short(value)}'
        self.detail = f'{rule}{got}'
        super().__init__(f"parameter '{name}': {self.detail}")

    @property
    def parameter(self) -> str:
        """The parameter's name (as ``ConfigError.parameter``)."""
        return self.name


def _short(value: Any, limit: int = 60) -> str:
    text = repr(value)
    if hasattr(value, 'tolist'):
        text = repr(value.tolist())
    text = ' '.join(text.split())
    return text if len(text) <= limit else text[:limit - 3] + '...'


def _fmt(number: Any) -> str:
    return f'{number:g}' if isinstance(number, float) else repr(number)


@dataclass(frozen=True)
class ParameterSpec:
    """One parameter of a schema.

    ``bounds`` is the closed interval a number (or every element) must lie in, when the rules
    give both ends; ``choices`` the allowed values of ``one_of<>``; ``validation`` the rules
    as written.
    """

    name: str
    type: str
    default: Any
    description: str = ''
    read_only: bool = False
    validation: Mapping[str, Any] = field(default_factory=dict)

    @property
    def element_type(self) -> str:
        """Return the type of the value or of each element: bool, int, double or string."""
        return TYPES[self.type][0]

    @property
    def is_array(self) -> bool:
        """Return True for the ``*_array`` types."""
        return TYPES[self.type][1]

    @property
    def bounds(self) -> Optional[Tuple[float, float]]:
        """Return the closed interval of the value (or of every element), or None."""
        for key in ('bounds<>', 'element_bounds<>'):
            if key in self.validation:
                low, high = self.validation[key]
                return (low, high)
        return None

    @property
    def choices(self) -> Optional[Tuple[Any, ...]]:
        """Return the values ``one_of<>`` allows, or None."""
        if 'one_of<>' in self.validation:
            return tuple(self.validation['one_of<>'][0])
        return None

    def rules(self) -> str:
        """Return the schema's rules in words, ``; ``-separated (empty when there are none).

        Finiteness, which every double must have, goes without saying here.
        """
        return '; '.join(text for text, _ in self._rules() if not text.endswith('finite'))

    def check(self, value: Any, exact: bool = False) -> Any:
        """Check one value and return it in its schema type (ints as floats for doubles).

        :param value: the value.
        :param exact: an integer for a double is an error, as when ROS reads it.
        :return: the value, lists for arrays.
        :raises ParameterError: naming the parameter and the rule it breaks.
        """
        value = self._typed(value, exact)
        for text, ok in self._rules():
            if not ok(value):
                raise ParameterError(self.name, text, value)
        return value

    def _typed(self, value: Any, exact: bool) -> Any:
        kind = self.element_type
        if not self.is_array:
            return self._element(value, kind, exact, f'must be {_ELEMENT_NAMES[kind]}')
        if hasattr(value, 'tolist') and not isinstance(value, (str, bytes)):
            value = value.tolist()
        if not isinstance(value, (list, tuple)):
            raise ParameterError(self.name, f'must be a list of {kind}s', value)
        return [self._element(v, kind, exact, f'must be a list of {kind}s', value)
                for v in value]

    def _element(self, item: Any, kind: str, exact: bool, rule: str, whole: Any = None) -> Any:
        if kind == 'yaml':
            return item
        bad = ParameterError(self.name, rule, item if whole is None else whole)
        if kind == 'bool':
            if not isinstance(item, bool):
                raise bad
            return item
        if kind == 'string':
            if not isinstance(item, str):
                raise bad
            return item
        if isinstance(item, bool) or not isinstance(item, numbers.Real):
            raise bad
        if kind == 'int':
            if not isinstance(item, numbers.Integral):
                raise bad
            return int(item)
        if exact and isinstance(item, numbers.Integral):
            raise ParameterError(self.name, f'{rule} (write {int(item)}.0)',
                                 item if whole is None else whole)
        return float(item)

    def _rules(self) -> Iterator[Tuple[str, Any]]:
        # (text, predicate on the typed value); element rules apply to every element.
        every = (lambda ok: (lambda v: all(ok(x) for x in v))) if self.is_array else \
            (lambda ok: ok)
        each = 'every value ' if self.is_array else ''
        if self.element_type == 'double':
            # Every double of this project is finite: nan and inf would only poison the loop.
            yield f'{each}must be finite', every(math.isfinite)
        for key, args in self.validation.items():
            args = list(args) if isinstance(args, (list, tuple)) else \
                ([] if args is None else [args])
            if key in ('bounds<>', 'element_bounds<>'):
                lo, hi = args
                yield (f'{each}must be in [{_fmt(lo)}, {_fmt(hi)}]',
                       every(lambda x, lo=lo, hi=hi: lo <= x <= hi))
            elif key in ('gt_eq<>', 'lower_element_bounds<>'):
                yield f'{each}must be >= {_fmt(args[0])}', every(lambda x, a=args[0]: x >= a)
            elif key == 'gt<>':
                yield f'{each}must be > {_fmt(args[0])}', every(lambda x, a=args[0]: x > a)
            elif key in ('lt_eq<>', 'upper_element_bounds<>'):
                yield f'{each}must be <= {_fmt(args[0])}', every(lambda x, a=args[0]: x <= a)
            elif key == 'lt<>':
                yield f'{each}must be < {_fmt(args[0])}', every(lambda x, a=args[0]: x < a)
            elif key in ('one_of<>', 'subset_of<>'):
                options = tuple(args[0])
                words = ', '.join(repr(o) for o in options)
                if key == 'one_of<>':
                    yield f'must be one of {words}', (lambda v, o=options: v in o)
                else:
                    yield (f'every value must be one of {words}',
                           lambda v, o=options: all(x in o for x in v))
            elif key == 'not_empty<>':
                yield 'must not be empty', (lambda v: len(v) > 0)
            elif key == 'unique<>':
                yield 'values must be distinct', (lambda v: len(set(v)) == len(v))
            elif key == 'size_gt<>':
                yield (f'needs more than {args[0]} values', lambda v, n=args[0]: len(v) > n)
            elif key == 'size_lt<>':
                yield (f'needs fewer than {args[0]} values', lambda v, n=args[0]: len(v) < n)


class ParameterSchema:
    """The parameters of one node, read from generate_parameter_library's YAML form.

    :param namespace: the top-level key (the generated library's name).
    :param specs: the parameters in file order.
    """

    def __init__(self, namespace: str, specs: Sequence[ParameterSpec]) -> None:
        self.namespace = namespace
        self._specs: Dict[str, ParameterSpec] = {s.name: s for s in specs}

    @classmethod
    def from_file(cls, path: Union[str, Path]) -> 'ParameterSchema':
        """Read a schema file.

        :param path: the YAML file.
        :return: the schema.
        :raises ValueError: if the file is not a schema (with the file and the entry).
        """
        with open(path, encoding='utf-8') as handle:
            # libyaml's loader where built (the same safe resolver, several times faster):
            # every node reads its schema at each start.
            data = yaml.load(handle, Loader=getattr(yaml, 'CSafeLoader', yaml.SafeLoader))
        try:
            return cls.from_mapping(data)
        except ValueError as exc:
            raise ValueError(f'{path}: {exc}') from None

    @classmethod
    def from_mapping(cls, data: Mapping[str, Any]) -> 'ParameterSchema':
        """Build a schema from the parsed YAML (one top-level key, the namespace).

        :param data: ``{namespace: {name: spec or nested mapping}}``.
        :return: the schema.
        :raises ValueError: naming the first malformed entry.
        """
        if not isinstance(data, Mapping) or len(data) != 1:
            raise ValueError('a schema has exactly one top-level key, its namespace')
        namespace, body = next(iter(data.items()))
        specs: List[ParameterSpec] = []
        _collect(body or {}, '', specs)
        return cls(str(namespace), specs)

    def names(self) -> List[str]:
        """Return every parameter name (dotted for nested ones), in file order."""
        return list(self._specs)

    def __contains__(self, name: object) -> bool:
        return name in self._specs

    def defaults(self) -> Dict[str, Any]:
        """Return a fresh dict of every parameter's default, by dotted name (none for a key
        that must be given)."""
        return {name: list(s.default) if s.is_array else copy.deepcopy(s.default)
                for name, s in self._specs.items() if s.default is not REQUIRED}

    def complete(self, values: Mapping[str, Any]) -> Dict[str, Any]:
        """Nested values checked and completed with the defaults, nested as they came.

        A mapping under a name that groups parameters (``checks: {min_drop: 0.1}``) is read
        as its dotted names; a parameter of type ``yaml`` is taken whole.

        :param values: nested (or dotted) values, as a YAML file holds them.
        :return: every parameter, nested.
        :raises ParameterError: naming an unknown key (and the nearest known one), a bad
            value, or a key that must be given and is not.
        """
        flat: Dict[str, Any] = {}
        self._flatten(values, '', flat)
        checked = self.validate(flat)
        for name, spec in self._specs.items():
            if spec.default is REQUIRED and name not in checked:
                raise ParameterError(name, 'must be given')
        nested: Dict[str, Any] = {}
        for name, value in {**self.defaults(), **checked}.items():
            *groups, leaf = name.split('.')
            node = nested
            for group in groups:
                node = node.setdefault(group, {})
            node[leaf] = value
        return nested

    def _flatten(self, values: Mapping[str, Any], prefix: str, out: Dict[str, Any]) -> None:
        for key, value in values.items():
            name = prefix + str(key)
            if name in self._specs or not any(n.startswith(name + '.') for n in self._specs):
                out[name] = value
            elif value is None:
                continue  # an empty group: its defaults
            elif isinstance(value, Mapping):
                self._flatten(value, name + '.', out)
            else:
                raise ParameterError(name, 'must be a mapping of its keys', value)

    def spec(self, name: str) -> ParameterSpec:
        """Return one parameter's spec.

        :param name: the dotted name.
        :raises KeyError: with the nearest known name, if any.
        """
        try:
            return self._specs[name]
        except KeyError:
            raise KeyError(f"no parameter '{name}'{self.did_you_mean(name)}") from None

    def did_you_mean(self, name: str) -> str:
        """Return ``; did you mean 'x'?`` for the nearest known name, or '' if none is close.

        :param name: an unknown name.
        :return: the words to append to a message.
        """
        near = self.nearest(name)
        return f"; did you mean '{near}'?" if near else ''

    def nearest(self, name: str) -> Optional[str]:
        """Return the known name closest to a misspelt one, or None if none is close.

        :param name: an unknown name.
        :return: the nearest known name.
        """
        # Here, not at the top: only a wrong name needs it, and every node start would pay.
        import difflib
        # A misspelling often keeps the word the real name ends in (control_rate -> rate).
        close = difflib.get_close_matches(name, self._specs, n=1, cutoff=0.6)
        if close:
            return close[0]
        tails = [n for n in self._specs if name.endswith('_' + n) or name.startswith(n + '_')]
        return max(tails, key=len) if tails else None

    def validate(self, values: Mapping[str, Any], exact: bool = False) -> Dict[str, Any]:
        """Check values against the schema; unknown names are an error.

        :param values: parameter values by dotted name (a subset is fine).
        :param exact: integers for doubles are errors, as when ROS reads them.
        :return: the values in their schema types (lists for arrays, floats for doubles).
        :raises ParameterError: naming the first bad parameter and the rule it breaks.
        """
        checked = {}
        for name, value in values.items():
            if name not in self._specs:
                hint = self.did_you_mean(name)
                raise ParameterError(name, 'unknown parameter' + hint, unknown=True, hint=hint)
            checked[name] = self._specs[name].check(value, exact)
        return checked

    def markdown_table(self) -> str:
        """Return the parameters as a Markdown table (name, type, default, rules, text)."""
        rows = ['| parameter | type | default | rules | description |',
                '|---|---|---|---|---|']
        for s in self._specs.values():
            flags = ('read-only' if s.read_only else '') or \
                ('must be given' if s.default is REQUIRED else '')
            rules = '; '.join(r for r in (s.rules().replace('|', '\\|'), flags) if r)
            default = '' if s.default is REQUIRED else \
                _short(list(s.default) if s.is_array else s.default, 40).replace('|', '\\|')
            text = ' '.join(s.description.split()).replace('|', '\\|')
            default = f'`{default}`' if default else ''
            rows.append(f'| `{s.name}` | {s.type} | {default} | {rules} | {text} |')
        return '\n'.join(rows) + '\n'


def _collect(body: Mapping[str, Any], prefix: str, specs: List[ParameterSpec]) -> None:
    if not isinstance(body, Mapping):
        raise ValueError(f"'{prefix.rstrip('.')}' is not a mapping")
    for key, value in body.items():
        name = prefix + str(key)
        if not isinstance(value, Mapping):
            raise ValueError(f"'{name}' is not a mapping")
        if 'type' in value and not isinstance(value['type'], Mapping):
            specs.append(_spec(name, value))
        else:
            _collect(value, name + '.', specs)


def _spec(name: str, entry: Mapping[str, Any]) -> ParameterSpec:
    extra = set(entry) - _SPEC_KEYS
    if extra:
        raise ValueError(f"'{name}': unknown key {sorted(extra)[0]!r}")
    kind = entry['type']
    if kind not in TYPES:
        raise ValueError(f"'{name}': unknown type {kind!r}")
    validation = dict(entry.get('validation') or {})
    unknown = set(validation) - _RULES
    if unknown:
        raise ValueError(f"'{name}': unknown validation {sorted(unknown)[0]!r}")
    spec = ParameterSpec(name, kind, None, str(entry.get('description', '')).strip(),
                         bool(entry.get('read_only', False)), validation)
    if 'default_value' not in entry:
        return ParameterSpec(name, kind, REQUIRED, spec.description, spec.read_only,
                             validation)
    try:
        default = spec.check(entry['default_value'])
    except ParameterError as exc:
        raise ValueError(f"'{name}': the default breaks its own rule: {exc}") from None
    return ParameterSpec(name, kind, tuple(default) if spec.is_array else default,
                         spec.description, spec.read_only, validation)


#: Where the nodes' schema files are installed (package data).
SCHEMA_DIR = Path(__file__).resolve().parent / 'schemas'
_LOADED: Dict[str, ParameterSchema] = {}


def flat_parameters(params: Mapping[str, Any]) -> Dict[str, Any]:
    """Nested mappings of parameters as ROS names them: ``{'sea': {'k': 1}}`` -> ``sea.k``.

    :param params: flat or nested parameters.
    :return: flat parameters.
    """
    out: Dict[str, Any] = {}
    for key, value in params.items():
        if isinstance(value, Mapping):
            for sub, inner in flat_parameters(value).items():
                out[f'{key}.{sub}'] = inner
        else:
            out[str(key)] = value
    return out


def load_schema(node: str) -> ParameterSchema:
    """Return the schema of one of this package's nodes (read once, then cached).

    :param node: the file's stem in :data:`SCHEMA_DIR`: controller, gait_planner, recorder.
    :return: the schema.
    """
    if node not in _LOADED:
        schema = ParameterSchema.from_file(SCHEMA_DIR / f'{node}.yaml')
        for spec in schema._specs.values():
            # A ROS parameter has a type ROS knows and a value before anyone sets it.
            if spec.type == 'yaml' or spec.default is REQUIRED:
                raise ValueError(f'{node}.yaml: {spec.name!r}: a node parameter needs a ROS '
                                 'type and a default_value')
        _LOADED[node] = schema
    return _LOADED[node]
