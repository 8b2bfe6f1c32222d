"""Which parameter changes the controller node takes while it runs, and what each one does.

A change of the loop around the controller (watchdog, envelope, queues, decimation) applies at
once. A change of what builds the controller (gains, forcing terms, limits, the shape) is
checked by building a controller from it, then reached over ``tuning_ramp_time`` through a
:class:`~shape_compliance.control.tuning.TuningRamp`, so the command does not jump. The rate is
fixed while a timer or deadline loop runs.
"""

from typing import Any, Dict, Mapping, Optional

from shape_compliance.params.configuration import SCHEMA
from shape_compliance.control.factory import build_controller
from shape_compliance.params.schema import ParameterError

#: The node's parameters about the loop around the controller; the others build it.
LOOP_PARAMETERS = frozenset((
    'rate', 'trigger', 'feedback_timeout_periods', 'watchdog_action', 'tuning_ramp_time',
    'diagnostics_period', 'max_amplitude', 'max_offset', 'max_spatial_frequency',
    'max_temporal_frequency', 'input_queue_depth', 'joint_states_qos', 'command_history_depth',
    'allow_extra_joints', 'thread_priority',
    'deadline_spin_us', 'shape_state_decimation', 'commands_array_decimation'))


class ParameterChanges:
    """The parameters in force, and the rule for changing them while the loop runs.

    :param config: every schema parameter's value in force.
    :param trigger: what ticks the loop ('timer', 'deadline': on its own period, so the rate
        cannot change under it; 'feedback': with each joint state).
    """

    def __init__(self, config: Mapping[str, Any], trigger: str) -> None:
        self.config: Dict[str, Any] = dict(config)
        self.trigger = trigger

    def refusal(self, changes: Mapping[str, Any]) -> Optional[str]:
        """Why `changes` cannot be taken now, or None when they can.

        :param changes: name -> new value, for schema parameters only.
        :return: the reason, naming the parameter.
        """
        try:
            changes = SCHEMA.validate(dict(changes))
        except ParameterError as exc:
            return str(exc)
        if 'rate' in changes and self.trigger != 'feedback':
            return f"rate is fixed while the loop runs (trigger '{self.trigger}')"
        if self.rebuilds(changes):
            try:
                build_controller({**self.config, **changes})
            except ValueError as exc:
                return str(exc)
        return None

    @staticmethod
    def rebuilds(changes: Mapping[str, Any]) -> bool:
        """Whether `changes` touch what builds the controller (a tuning ramp follows)."""
        return bool(set(changes) - LOOP_PARAMETERS)

    def take(self, changes: Mapping[str, Any]) -> Dict[str, Any]:
        """Put accepted `changes` in force.

        :param changes: name -> new value, as accepted by :meth:`refusal`.
        :return: the changes, validated (empty when none was a schema parameter).
        """
        changes = SCHEMA.validate(dict(changes))
        self.config = {**self.config, **changes}
        return changes
