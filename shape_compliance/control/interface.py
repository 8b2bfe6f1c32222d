"""What a controller is to its callers: one tick's output and the interface every one offers.

The controller node, the experiment runner and the live tuning ramp drive a controller only
through :class:`Controller`; :class:`shape_compliance.control.controller.ShapeController` and
:class:`shape_compliance.control.cpg.CPGController` implement it, so either can stand behind the
node. Tunables are whole objects (dynamics, forcing, limits) that a caller swaps, never edits
in place: the controllers prepare their hot path again when one changes identity.
"""

from dataclasses import dataclass
from typing import Optional, Protocol, runtime_checkable, Union

import numpy as np

from shape_compliance.control.adaptation import NominalAdaptation
from shape_compliance.control.dynamics import ShapeSpaceAdmittance, ShapeSpaceDMP
from shape_compliance.control.forcing import ShapeForcing
from shape_compliance.gait import GaitParameters, NominalGait
from shape_compliance.control.limits import CommandLimits
from shape_compliance.shapes.base import ShapeFunction


@dataclass
class ControlOutput:
    """What one tick produced (arrays are the controller's own: copy to keep them)."""

    command: np.ndarray            # theta_d for every joint [rad]
    nominal: np.ndarray            # sigma_0
    desired: np.ndarray            # sigma_d
    desired_velocity: np.ndarray   # d sigma_d / dt
    external_force: np.ndarray     # J^T tau_ext
    shape_force: np.ndarray        # F_sigma
    phase: float                   # carrier phase [rad]


@runtime_checkable
class Controller(Protocol):
    """A compliant joint controller: measured efforts in, bounded joint commands out.

    Attributes a caller reads: ``shape`` (its parameters' names, windows), ``gait`` (the
    nominal gait, its goal ramp rates), ``n_joints``, ``sigma_0`` and ``sigma_d``, and
    ``rejected_commands`` (non-finite commands held back). Tunables a caller replaces whole:
    ``dynamics``, ``forcing``, ``limits``, ``adaptation`` (None where there is none).
    """

    shape: ShapeFunction
    gait: NominalGait
    n_joints: int
    dynamics: Union[ShapeSpaceDMP, ShapeSpaceAdmittance]
    forcing: ShapeForcing
    limits: CommandLimits
    adaptation: Optional[NominalAdaptation]

    @property
    def rejected_commands(self) -> int:
        """Commands refused because they were not finite (the previous one was held)."""

    @property
    def sigma_0(self) -> np.ndarray:
        """The nominal shape parameters now."""

    @property
    def sigma_d(self) -> np.ndarray:
        """The desired shape parameters now."""

    def step(self, dt: float, effort: Optional[np.ndarray]) -> ControlOutput:
        """Advance one control period.

        :param dt: period [s], > 0.
        :param effort: measured effort of every joint [N m]; None when feedback is missing.
        :return: the tick's output; `command` is finite and within the limits.
        """

    def start_from(self, positions: np.ndarray) -> None:
        """Take measured joint positions as the previous command (ignored if malformed).

        :param positions: measured angle of every joint [rad].
        """

    def reset(self) -> None:
        """Back on the nominal shape at the gait's phase, at rest, with no previous command."""

    def set_goal(self, goal: GaitParameters) -> None:
        """Ramp the nominal gait toward `goal` (validated by the caller's safety envelope).

        :param goal: the new nominal gait.
        """

    def nominal_command(self) -> np.ndarray:
        """The nominal joint command now, within the position limits.

        :return: joint angles [rad] of every joint, a new array.
        """
