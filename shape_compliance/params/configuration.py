"""The controller's configuration: its keys, their defaults, and the error that names one.

The keys are the controller node's parameter names
(``shape_compliance/params/schemas/controller.yaml``). Every builder of the
core reads a configuration completed here (:func:`with_defaults`) and reports what is wrong
with :class:`ConfigError`, naming the parameter.
"""

from typing import Any, Dict, Mapping

from shape_compliance.gait import GaitParameters
from shape_compliance.params.schema import load_schema, ParameterError, ParameterSchema


class ConfigError(ValueError):
    """A configuration value is missing, malformed or inconsistent; names the parameter."""

    def __init__(self, parameter: str, message: str) -> None:
        super().__init__(f"parameter '{parameter}': {message}")
        self.parameter = parameter


#: The controller node's parameters: names, defaults and single-field rules (ranges, choices).
#: The builders read the controller's keys; the node's loop keys (rate, watchdog, goal
#: envelope, ...) pass through unread.
SCHEMA: ParameterSchema = load_schema('controller')

#: Defaults of every key, from :data:`SCHEMA`.
DEFAULTS: Dict[str, Any] = SCHEMA.defaults()


def with_defaults(config: Mapping[str, Any]) -> Dict[str, Any]:
    """Return `config` checked against :data:`SCHEMA` and completed with :data:`DEFAULTS`.

    :param config: parameter values by name.
    :return: a new dict with every key of DEFAULTS (lists for arrays, floats for doubles).
    :raises ConfigError: an unknown key (with the nearest known one) or a value that breaks
        its schema rule.
    """
    try:
        checked = SCHEMA.validate(config)
    except ParameterError as exc:
        raise ConfigError(exc.name, exc.rule + ('' if exc.value is None else
                                                f', got {exc.value!r}')) from None
    merged = SCHEMA.defaults()
    merged.update(checked)
    return merged


def gait_from_config(cfg: Mapping[str, Any]) -> GaitParameters:
    """The nominal gait given by the configuration.

    Torsional windows' configured twists travel in it, so that a planner's goal ramps from
    them and keeps them when it names none.
    """
    twists = cfg.get('window_twists', ()) if cfg.get('shape_family') == 'torsional_windows' \
        else ()
    return GaitParameters(float(cfg['offset']), float(cfg['amplitude']),
                          float(cfg['spatial_frequency']), float(cfg['temporal_frequency']),
                          tuple(float(a) for a in cfg['window_amplitudes']),
                          tuple(float(t) for t in twists))
