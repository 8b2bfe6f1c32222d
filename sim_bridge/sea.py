"""Series-elastic actuator (SEA) modules: a geared DC motor, a rubber spring, module firmware.

Pure numpy, no PyBullet and no ROS: the simulator feeds it joint (output) angles and
velocities and applies the spring torque it returns. All joints are handled at once with array
operations; nothing here loops over joints.

A module, as built (Rollinson et al., DSCC 2013; HEBI's firmware)::

    motor ─ gear train ─[θ_m: deflection sensor]─ rubber spring ─[θ_j: output encoder]─ link

Per joint (``δ = θ_m − θ_j`` the spring deflection, ``u`` the motor PWM in [−1, 1])::

    τ_s = k·δ + c·δ̇ + h·z                     spring on the link (z: hysteresis state)
    τ_m = clip(τ_max·(u − ω_m/ω_0), ±τ_max)     DC motor behind its gearbox, with back-EMF
    J_m·ω̇_m = τ_m − τ_s                         reflected rotor inertia
    effort = k·δ [+ bias + noise]               what the module reports (no hysteresis)

The firmware closes its loops on the **output** angle θ_j, after the spring
(``control_strategy``):

* ``strategy3`` (the SEA snake): one position PID into the PWM,
  ``u = Kp·e + Ki·∫e + Kd·ė``, ``e = θ_cmd − θ_j``. A rigid body holds its shape up to the
  torque limit; the spring gives transient compliance and torque sensing.
* ``strategy4`` (the Snake Monster): the position PID gives an effort target
  ``τ_t = Kp·e + Kd·ė`` and an inner torque loop on the deflection drives the PWM,
  ``u = FF·τ_t + Kp_τ·(τ_t − effort) + Kd_τ·(τ_t − effort)˙`` (low-pass filtered), so the
  output behaves as a virtual spring of stiffness Kp.
* ``motor_servo`` (this project's first model, kept for comparison): the **motor** angle is
  servoed kinematically to the command, ``θ̇_m = clip(K_m·(θ_cmd − θ_m), ±v_max)``; the
  output sags by τ/k under any load.

HEBI's PID gains act per firmware sample; the values here are in SI units, translated with a
1 kHz firmware loop (``Ki_SI = Ki·1000``, ``Kd_SI = Kd/1000``, an assumption about the
firmware rate). The README's simulator section lists every constant with its source.
"""

from dataclasses import dataclass
import math
from typing import Optional, Tuple, Union

import numpy as np

ArrayLike = Union[float, np.ndarray, list]

CONTROL_STRATEGIES = ('strategy3', 'strategy4', 'motor_servo')

# The modules' firmware loop period [s] (an assumption: HEBI's loops run at 1 kHz); the
# per-sample gains of the lab's scripts are translated to SI with it.
FIRMWARE_PERIOD = 1e-3

# Per-module stiffness spread of the 18-module Snake Monster's logs (2016-03-28): 7.0 to 22.7
# N·m/rad, median 10.1, 10 of 18 modules within 10.0-10.6. Only these summary figures are
# known, so the draw is a two-part log-normal fitted to them, relative to the median 10.1: a
# tight cluster around 10.3 (10/18 of the modules, σ = 1.5 %) and a wide part around 10.1
# (σ = 35 %), clipped to the logged range.
SPREAD_CLUSTER_SHARE = 10.0 / 18.0
SPREAD_CLUSTER_CENTRE = 10.3 / 10.1
SPREAD_CLUSTER_SIGMA = 0.015
SPREAD_WIDE_SIGMA = 0.35
SPREAD_RANGE = (7.0 / 10.1, 22.7 / 10.1)


@dataclass(frozen=True)
class SEAParams:
    """Parameters of the SEA modules of a robot.

    Gains of ``strategy3`` are in PWM units (1 = full motor voltage), those of ``strategy4``'s
    position loop in N·m. The README's simulator section gives each value's source.

    :param control_strategy: 'strategy3', 'strategy4' or 'motor_servo' (see the module doc).
    :param stiffness: spring stiffness k of every module [N·m/rad].
    :param stiffnesses: explicit per-module stiffnesses [N·m/rad], one per joint; overrides
        ``stiffness`` and ``stiffness_spread`` when given.
    :param stiffness_spread: draw each module's stiffness, seeded, with the spread of the
        lab's logs around ``stiffness`` (the median).
    :param damping: damping c of the rubber on its deflection rate [N·m·s/rad]. Applied
        explicitly, so ``c·dt / I`` of the lightest link must stay well below 2.
    :param hysteresis_torque: half-height h of the rubber's hysteresis loop [N·m] (0: off).
    :param hysteresis_deflection: deflection over which the hysteresis torque builds up
        (Dahl model) [rad].
    :param torque_limit: peak motor torque τ_max at the output [N·m]; also the stall torque
        τ_stall at full PWM.
    :param no_load_speed: output speed ω_0 at full PWM without load [rad/s].
    :param motor_inertia: rotor and gear inertia reflected to the output J_m [kg·m²].
    :param strategy3_kp: strategy 3 position gain [PWM/rad].
    :param strategy3_ki: strategy 3 integral gain [PWM/(rad·s)].
    :param strategy3_kd: strategy 3 derivative gain [PWM·s/rad].
    :param strategy3_i_clamp: strategy 3 bound of the integral term [PWM].
    :param strategy4_kp: strategy 4 position gain, the virtual stiffness [N·m/rad].
    :param strategy4_kd: strategy 4 derivative gain [N·m·s/rad].
    :param strategy4_max_effort: bound of the effort target [N·m].
    :param torque_kp: strategy 4 torque-loop gain [PWM/(N·m)].
    :param torque_kd: strategy 4 torque-loop derivative gain [PWM·s/(N·m)].
    :param torque_ff: strategy 4 effort feed-forward [PWM/(N·m)].
    :param torque_lowpass: time constant of the torque loop's output filter [s] (0: off).
    :param motor_gain: motor_servo: gain K_m of the motor position loop [1/s].
    :param motor_max_velocity: motor_servo: motor speed limit v_max [rad/s].
    :param joint_limit: commands are clipped to ±joint_limit [rad].
    :param effort_noise_std: std of Gaussian noise on the reported effort [N·m].
    :param effort_bias: constant offset added to the reported effort [N·m].
    :param effort_spike_probability: fault injection: probability per joint and reading that
        the reported effort carries a spike (an encoder glitch) [0..1].
    :param effort_spike_magnitude: size of a spike, added with a random sign [N·m].
    """

    control_strategy: str = 'strategy3'
    stiffness: float = 10.0
    stiffnesses: Tuple[float, ...] = ()
    stiffness_spread: bool = False
    damping: float = 0.05
    hysteresis_torque: float = 0.0
    hysteresis_deflection: float = 0.02
    torque_limit: float = 7.0
    no_load_speed: float = 33.0 * 2.0 * math.pi / 60.0
    motor_inertia: float = 5e-4
    strategy3_kp: float = 5.0
    strategy3_ki: float = 2.0
    strategy3_kd: float = 1.0
    strategy3_i_clamp: float = 0.5
    strategy4_kp: float = 10.0
    strategy4_kd: float = 0.03
    strategy4_max_effort: float = 12.0
    torque_kp: float = 0.2
    torque_kd: float = 0.025
    torque_ff: float = 0.15
    torque_lowpass: float = 3.5e-3
    motor_gain: float = 60.0
    motor_max_velocity: float = 3.0
    joint_limit: float = math.pi / 2
    effort_noise_std: float = 0.001
    effort_bias: float = 0.0
    effort_spike_probability: float = 0.0
    effort_spike_magnitude: float = 0.0

    def __post_init__(self) -> None:
        """Reject values that make the model meaningless."""
        if self.control_strategy not in CONTROL_STRATEGIES:
            raise ValueError(f'SEAParams.control_strategy must be one of {CONTROL_STRATEGIES}, '
                             f'got {self.control_strategy!r}')
        positive = ('stiffness', 'torque_limit', 'no_load_speed', 'motor_inertia',
                    'hysteresis_deflection', 'motor_gain', 'motor_max_velocity',
                    'joint_limit', 'strategy4_max_effort')
        for name in positive:
            value = getattr(self, name)
            if not (math.isfinite(value) and value > 0.0):
                raise ValueError(f'SEAParams.{name} must be finite and > 0, got {value!r}')
        non_negative = ('damping', 'hysteresis_torque', 'strategy3_kp', 'strategy3_ki',
                        'strategy3_kd', 'strategy3_i_clamp', 'strategy4_kp', 'strategy4_kd',
                        'torque_kp', 'torque_kd', 'torque_ff', 'torque_lowpass',
                        'effort_noise_std', 'effort_spike_magnitude')
        for name in non_negative:
            value = getattr(self, name)
            if not (math.isfinite(value) and value >= 0.0):
                raise ValueError(f'SEAParams.{name} must be finite and >= 0, got {value!r}')
        object.__setattr__(self, 'stiffnesses', tuple(float(v) for v in self.stiffnesses))
        if not all(math.isfinite(v) and v > 0.0 for v in self.stiffnesses):
            raise ValueError('SEAParams.stiffnesses must be finite and > 0')
        if not math.isfinite(self.effort_bias):
            raise ValueError('SEAParams.effort_bias must be finite')
        if not 0.0 <= self.effort_spike_probability <= 1.0:
            raise ValueError('SEAParams.effort_spike_probability must be in [0, 1]')

    def module_stiffnesses(self, n_joints: int, seed: Optional[int] = 0) -> np.ndarray:
        """Stiffness of every module [N·m/rad]: explicit, drawn with the logged spread, or k.

        :param n_joints: number of modules.
        :param seed: seed of the draw (``stiffness_spread``); ``None``: nondeterministic.
        :return: array (n_joints,).
        :raises ValueError: when ``stiffnesses`` does not have one value per joint.
        """
        if self.stiffnesses:
            if len(self.stiffnesses) != n_joints:
                raise ValueError(f'SEAParams.stiffnesses needs {n_joints} values, '
                                 f'got {len(self.stiffnesses)}')
            return np.array(self.stiffnesses)
        if not self.stiffness_spread:
            return np.full(n_joints, self.stiffness)
        # A generator of its own, so the spread does not shift the sensor-noise sequence.
        rng = np.random.default_rng(None if seed is None else [int(seed), 0x5EA])
        cluster = rng.random(n_joints) < SPREAD_CLUSTER_SHARE
        sigma = np.where(cluster, SPREAD_CLUSTER_SIGMA, SPREAD_WIDE_SIGMA)
        centre = np.where(cluster, SPREAD_CLUSTER_CENTRE, 1.0)
        factor = np.clip(centre * np.exp(sigma * rng.standard_normal(n_joints)), *SPREAD_RANGE)
        return self.stiffness * factor


def _clip(values: np.ndarray, bound: float) -> np.ndarray:
    """``values`` limited to ±bound (np.clip costs several times more on 18 values)."""
    return np.minimum(np.maximum(values, -bound), bound)


def _filter_gain(dt: float, time_constant: float) -> float:
    """Gain of a discrete first-order low-pass (1: no filter)."""
    return 1.0 - math.exp(-dt / time_constant) if time_constant > 0.0 else 1.0


class SeriesElasticActuators:
    """All SEA modules of a robot, stepped together.

    :param n_joints: number of joints.
    :param params: module parameters.
    :param dt: physics time step [s].
    :param seed: seed of the effort noise and of the stiffness draw (``None``:
        nondeterministic).
    """

    def __init__(self, n_joints: int, params: SEAParams = SEAParams(), dt: float = 1e-3,
                 seed: Optional[int] = 0) -> None:
        if n_joints < 1:
            raise ValueError('n_joints must be >= 1')
        if not (dt > 0.0 and math.isfinite(dt)):
            raise ValueError('dt must be finite and > 0')
        if params.control_strategy == 'motor_servo':
            if params.motor_gain * dt >= 1.0:
                # The discrete P loop overshoots (and at >= 2 diverges) beyond this.
                raise ValueError(f'motor_gain·dt = {params.motor_gain * dt:.3g} must be < 1')
        elif dt > FIRMWARE_PERIOD * (1.0 + 1e-9):
            # Slower, the loops on the output feed the light links' spring mode back late
            # enough to make it ring (the tail cap's joint chatters at 500 Hz).
            raise ValueError(f'{params.control_strategy} runs the firmware loop once per '
                             f'physics step: physics_rate must be >= {1.0 / FIRMWARE_PERIOD:g} '
                             f'Hz, got {1.0 / dt:g} Hz')
        self.n = int(n_joints)
        self.params = params
        self.dt = float(dt)
        self._seed = seed
        self.stiffness = params.module_stiffnesses(self.n, seed)
        self._max_deflection = params.torque_limit / self.stiffness
        # Back-EMF damping of the motor at the output [N·m·s/rad], taken implicitly.
        self._emf = params.torque_limit / params.no_load_speed
        self._lowpass = _filter_gain(dt, params.torque_lowpass)
        self._stalled: Optional[np.ndarray] = None
        self.reset()

    def reset(self, motor_positions: Optional[np.ndarray] = None,
              seed: Optional[int] = None) -> None:
        """Put the modules at rest, springs relaxed at ``motor_positions``, holding there.

        :param motor_positions: motor (and output) angles [rad]; zeros when ``None``.
        :param seed: new noise seed; the constructor's seed when ``None``.
        """
        theta = np.zeros(self.n) if motor_positions is None else self._vector(motor_positions)
        self._theta_m = theta.copy()
        self._omega_m = np.zeros(self.n)
        self._command = np.clip(theta, -self.params.joint_limit, self.params.joint_limit)
        self._rng = np.random.default_rng(self._seed if seed is None else seed)
        self._stalled = None
        self._integral = np.zeros(self.n)
        self._hysteresis = np.zeros(self.n)
        self._pwm = np.zeros(self.n)
        # For the firmware's derivative terms (the torque error has none before the first step).
        self._last_command = self._command
        self._last_torque_error: Optional[np.ndarray] = None
        self._last_deflection = np.zeros(self.n)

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
        """Set the commanded output angles, clipped to the joint limit.

        :param positions: commanded angles [rad], one per joint.
        :raises ValueError: on a wrong length or a non-finite value.
        """
        cmd = self._vector(positions)
        self._command = np.clip(cmd, -self.params.joint_limit, self.params.joint_limit)

    def update(self, joint_positions: np.ndarray, joint_velocities: np.ndarray) -> np.ndarray:
        """Advance the modules by one step and return the torque their springs apply.

        :param joint_positions: output angles θ_j at the start of the step [rad].
        :param joint_velocities: output velocities θ̇_j [rad/s].
        :return: joint torques [N·m].
        """
        if self.params.control_strategy == 'motor_servo':
            theta_new = self._servo_motor(joint_positions)
        else:
            theta_new = self._drive_motor(joint_positions, joint_velocities)
        if self._stalled is not None:
            # A stalled motor does not move at all, not even to spare the spring.
            theta_new[self._stalled] = self._theta_m[self._stalled]
        # The rate the damper sees is the one the motor really achieved.
        self._omega_m = (theta_new - self._theta_m) / self.dt
        self._theta_m = theta_new
        return self._spring(joint_positions, joint_velocities)

    def _spring(self, q: np.ndarray, qd: np.ndarray) -> np.ndarray:
        """Torque of the rubber on the link, advancing the hysteresis state."""
        p = self.params
        deflection = self._theta_m - q
        if p.hysteresis_torque > 0.0:
            # Dahl model: z follows the deflection's direction over hysteresis_deflection.
            step = deflection - self._last_deflection
            z = self._hysteresis + step / p.hysteresis_deflection * (
                1.0 - self._hysteresis * np.sign(step))
            self._hysteresis = np.clip(z, -1.0, 1.0)
        self._last_deflection = deflection
        return self._spring_torque(self.stiffness * deflection, qd)

    def _spring_torque(self, effort: np.ndarray, qd: np.ndarray) -> np.ndarray:
        """τ_s = k·δ + c·δ̇ + h·z, from the sensed part k·δ (``effort``)."""
        p = self.params
        tau = effort + p.damping * (self._omega_m - qd)
        if p.hysteresis_torque > 0.0:
            tau = tau + p.hysteresis_torque * self._hysteresis
        return tau

    def _servo_motor(self, q: np.ndarray) -> np.ndarray:
        """motor_servo: kinematic motor angle servo with a speed limit and a stall stop."""
        p = self.params
        omega = np.clip(p.motor_gain * (self._command - self._theta_m),
                        -p.motor_max_velocity, p.motor_max_velocity)
        return np.clip(self._theta_m + omega * self.dt,
                       q - self._max_deflection, q + self._max_deflection)

    def _drive_motor(self, q: np.ndarray, qd: np.ndarray) -> np.ndarray:
        """strategy3/4: firmware loops on the output angle, PWM into the DC motor model."""
        p, dt = self.params, self.dt
        error = self._command - q
        # The derivative of the error: the command's rate over the step minus the output's
        # velocity now (a one-step difference of the output too would lag by half a step,
        # enough to make the light links' spring mode ring at 500 Hz).
        d_error = (self._command - self._last_command) / dt - qd
        self._last_command = self._command
        deflection = self._theta_m - q
        effort = self.stiffness * deflection
        if p.control_strategy == 'strategy3':
            self._integral = _clip(self._integral + p.strategy3_ki * error * dt,
                                   p.strategy3_i_clamp)
            pwm = p.strategy3_kp * error + self._integral + p.strategy3_kd * d_error
        else:
            target = _clip(p.strategy4_kp * error + p.strategy4_kd * d_error,
                           p.strategy4_max_effort)
            torque_error = target - effort
            d_torque = np.zeros(self.n) if self._last_torque_error is None else \
                (torque_error - self._last_torque_error) / dt
            self._last_torque_error = torque_error
            raw = p.torque_ff * target + p.torque_kp * torque_error + p.torque_kd * d_torque
            self._pwm = self._pwm + self._lowpass * (raw - self._pwm)
            pwm = self._pwm
        pwm = _clip(pwm, 1.0)
        spring = self._spring_torque(effort, qd)
        # J ω̇ = τ_max (u − ω/ω_0) − τ_s, back-EMF implicit; then the peak-torque limit.
        inertia = p.motor_inertia
        drive = p.torque_limit * pwm
        omega = (inertia * self._omega_m + dt * (drive - spring)) / (inertia + dt * self._emf)
        motor_torque = drive - self._emf * omega
        over = np.abs(motor_torque) > p.torque_limit
        if over.any():
            limited = _clip(motor_torque, p.torque_limit)
            omega = np.where(over, self._omega_m + dt * (limited - spring) / inertia, omega)
        return self._theta_m + omega * dt

    def spring_torque(self, joint_positions: np.ndarray) -> np.ndarray:
        """Noise-free torque sensed from the deflection, k·(θ_m − θ_j).

        :param joint_positions: output angles θ_j [rad].
        :return: spring torques [N·m].
        """
        return self.stiffness * (self._theta_m - joint_positions)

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
