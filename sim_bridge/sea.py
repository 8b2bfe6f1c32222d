"""Series-elastic actuator (SEA) model: a position-controlled motor behind a torsional spring.

Pure numpy, no PyBullet and no ROS: the simulator feeds it joint angles and velocities and
applies the torque it returns. All joints are handled at once with array operations.

Model per joint (``θ_m`` motor angle, ``θ_j`` output/joint angle, ``dt`` physics step)::

    θ̇_m = clip(K_m · (θ_cmd − θ_m), ±v_max)          motor position loop + speed limit
    θ_m ← clip(θ_m + θ̇_m·dt, θ_j ± τ_max / k)        stall: cannot wind the spring further
    τ   = clip(k·(θ_m − θ_j) + c·(θ̇_m − θ̇_j), ±τ_max)  torque applied to the link
    effort = k·(θ_m − θ_j) [+ bias + noise]           what the two encoders report

The damping acts on the deflection rate ``θ̇_m − θ̇_j`` because a rubber element dissipates
on its own deformation; a ``−c·θ̇_j`` term would instead brake every commanded motion. The
motor is modelled kinematically (an ideal inner velocity loop): it does not slow down under
load except at the stall limit, which is how a geared position servo behind a spring behaves.
"""

from dataclasses import dataclass
import math
from typing import Optional, Union

import numpy as np

ArrayLike = Union[float, np.ndarray, list]


@dataclass(frozen=True)
class SEAParams:
    """Parameters of one series-elastic module (the same for every joint).

    The values are estimates, not measurements: the paper's modules (Rollinson et al., the CMU
    SEA snake) have a natural-rubber torsional element and about 7 N·m peak torque. The
    stiffness is chosen soft enough that the loads of the experiments (friction, pushes of a
    few newtons, the weight of a cantilevered segment) deflect the spring by a visible
    0.02-0.3 rad, as in the paper's torque-from-deflection sensing.

    :param stiffness: spring stiffness k [N·m/rad].
    :param damping: damping c on the spring deflection rate [N·m·s/rad]. Applied explicitly,
        so ``c·dt / I`` of the lightest link must stay well below 2 (fine at >= 500 Hz).
    :param torque_limit: |spring torque| limit τ_max [N·m]; the motor stalls there.
    :param motor_gain: proportional gain K_m of the motor position loop [1/s].
    :param motor_max_velocity: motor speed limit v_max [rad/s].
    :param joint_limit: commands are clipped to ±joint_limit [rad].
    :param effort_noise_std: std of Gaussian noise added to the reported effort [N·m].
    :param effort_bias: constant offset added to the reported effort [N·m].
    :param effort_spike_probability: fault injection: probability per joint and reading that
        the reported effort carries a spike (an encoder glitch) [0..1].
    :param effort_spike_magnitude: size of a spike, added with a random sign [N·m].
    """

    stiffness: float = 8.0
    damping: float = 0.05
    torque_limit: float = 7.0
    motor_gain: float = 60.0
    motor_max_velocity: float = 3.0
    joint_limit: float = math.pi / 2
    effort_noise_std: float = 0.0
    effort_bias: float = 0.0
    effort_spike_probability: float = 0.0
    effort_spike_magnitude: float = 0.0

    def __post_init__(self) -> None:
        """Reject values that make the model meaningless."""
        positive = ('stiffness', 'torque_limit', 'motor_gain', 'motor_max_velocity',
                    'joint_limit')
        for name in positive:
            value = getattr(self, name)
            if not (math.isfinite(value) and value > 0.0):
                raise ValueError(f'SEAParams.{name} must be finite and > 0, got {value!r}')
        for name in ('damping', 'effort_noise_std', 'effort_spike_magnitude'):
            value = getattr(self, name)
            if not (math.isfinite(value) and value >= 0.0):
                raise ValueError(f'SEAParams.{name} must be finite and >= 0, got {value!r}')
        if not math.isfinite(self.effort_bias):
            raise ValueError('SEAParams.effort_bias must be finite')
        if not 0.0 <= self.effort_spike_probability <= 1.0:
            raise ValueError('SEAParams.effort_spike_probability must be in [0, 1]')


class SeriesElasticActuators:
    """All SEA modules of a robot, stepped together.

    :param n_joints: number of joints.
    :param params: module parameters (shared by all joints).
    :param dt: physics time step [s].
    :param seed: seed of the effort-noise generator (``None``: nondeterministic).
    """

    def __init__(self, n_joints: int, params: SEAParams = SEAParams(), dt: float = 1e-3,
                 seed: Optional[int] = 0) -> None:
        if n_joints < 1:
            raise ValueError('n_joints must be >= 1')
        if not (dt > 0.0 and math.isfinite(dt)):
            raise ValueError('dt must be finite and > 0')
        if params.motor_gain * dt >= 1.0:
            # The discrete P loop overshoots (and at >= 2 diverges) beyond this.
            raise ValueError(f'motor_gain·dt = {params.motor_gain * dt:.3g} must be < 1')
        self.n = int(n_joints)
        self.params = params
        self.dt = float(dt)
        self._seed = seed
        self._rng = np.random.default_rng(seed)
        self._max_deflection = params.torque_limit / params.stiffness
        self._theta_m = np.zeros(self.n)
        self._omega_m = np.zeros(self.n)
        self._command = np.zeros(self.n)
        self._stalled: Optional[np.ndarray] = None

    def reset(self, motor_positions: Optional[np.ndarray] = None,
              seed: Optional[int] = None) -> None:
        """Put the motors at rest at ``motor_positions`` and command them to stay there.

        :param motor_positions: motor angles [rad]; zeros when ``None``.
        :param seed: new noise seed; the constructor's seed when ``None``.
        """
        theta = np.zeros(self.n) if motor_positions is None else self._vector(motor_positions)
        self._theta_m = theta.copy()
        self._omega_m = np.zeros(self.n)
        self._command = np.clip(theta, -self.params.joint_limit, self.params.joint_limit)
        self._rng = np.random.default_rng(self._seed if seed is None else seed)
        self._stalled = None

    def set_stalled(self, mask: Optional[np.ndarray]) -> None:
        """Fault injection: stalled motors stop where they are and ignore their commands.

        The spring still acts (a stalled gearbox holds the motor side), so the joint keeps
        reporting its deflection.

        :param mask: booleans, one per joint (True: stalled); ``None`` or all False: none.
        """
        if mask is None or not np.any(mask):
            self._stalled = None
            return
        mask = np.asarray(mask, dtype=bool).reshape(-1)
        if mask.shape != (self.n,):
            raise ValueError(f'expected {self.n} stall flags, got {mask.size}')
        self._stalled = mask.copy()

    @property
    def stalled(self) -> np.ndarray:
        """Which motors are stalled (a copy)."""
        return np.zeros(self.n, bool) if self._stalled is None else self._stalled.copy()

    def set_command(self, positions: ArrayLike) -> None:
        """Set the commanded motor angles, clipped to the joint limit.

        :param positions: commanded angles [rad], one per joint.
        :raises ValueError: on a wrong length or a non-finite value.
        """
        cmd = self._vector(positions)
        self._command = np.clip(cmd, -self.params.joint_limit, self.params.joint_limit)

    def update(self, joint_positions: np.ndarray, joint_velocities: np.ndarray) -> np.ndarray:
        """Advance the motors by one step and return the torque to apply to the joints.

        :param joint_positions: output angles θ_j at the start of the step [rad].
        :param joint_velocities: output velocities θ̇_j [rad/s].
        :return: joint torques [N·m], limited to ±torque_limit.
        """
        p = self.params
        omega = np.clip(p.motor_gain * (self._command - self._theta_m),
                        -p.motor_max_velocity, p.motor_max_velocity)
        theta_new = np.clip(self._theta_m + omega * self.dt,
                            joint_positions - self._max_deflection,
                            joint_positions + self._max_deflection)
        if self._stalled is not None:
            # A stalled motor does not move at all, not even to spare the spring.
            theta_new[self._stalled] = self._theta_m[self._stalled]
        # The rate the damper sees is the one the motor really achieved after the stall clip.
        self._omega_m = (theta_new - self._theta_m) / self.dt
        self._theta_m = theta_new
        tau = (p.stiffness * (theta_new - joint_positions)
               + p.damping * (self._omega_m - joint_velocities))
        return np.clip(tau, -p.torque_limit, p.torque_limit)

    def spring_torque(self, joint_positions: np.ndarray) -> np.ndarray:
        """Noise-free spring torque k·(θ_m − θ_j).

        :param joint_positions: output angles θ_j [rad].
        :return: spring torques [N·m].
        """
        return self.params.stiffness * (self._theta_m - joint_positions)

    def measured_effort(self, joint_positions: np.ndarray) -> np.ndarray:
        """Effort as the module reports it: spring torque plus sensor bias and noise.

        :param joint_positions: output angles θ_j [rad].
        :return: reported efforts [N·m].
        """
        effort = self.spring_torque(joint_positions)
        if self.params.effort_bias != 0.0:
            effort = effort + self.params.effort_bias
        if self.params.effort_noise_std > 0.0:
            effort = effort + self._rng.normal(0.0, self.params.effort_noise_std, self.n)
        if self.params.effort_spike_probability > 0.0:
            hit = self._rng.random(self.n) < self.params.effort_spike_probability
            sign = np.where(self._rng.random(self.n) < 0.5, -1.0, 1.0)
            effort = effort + hit * sign * self.params.effort_spike_magnitude
        return effort

    @property
    def motor_positions(self) -> np.ndarray:
        """Motor angles θ_m [rad] (a copy)."""
        return self._theta_m.copy()

    @property
    def motor_velocities(self) -> np.ndarray:
        """Motor velocities of the last step [rad/s] (a copy)."""
        return self._omega_m.copy()

    @property
    def command(self) -> np.ndarray:
        """Commanded angles after clipping [rad] (a copy)."""
        return self._command.copy()

    def _vector(self, values: ArrayLike) -> np.ndarray:
        arr = np.asarray(values, dtype=float).reshape(-1)
        if arr.shape != (self.n,):
            raise ValueError(f'expected {self.n} values, got {arr.size}')
        if not np.all(np.isfinite(arr)):
            raise ValueError('values must be finite')
        return arr
