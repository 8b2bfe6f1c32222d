"""Series-elastic actuator (SEA) modules: a geared DC motor, a rubber spring, module firmware.

Pure numpy, no PyBullet and no ROS: the simulator feeds it joint (output) angles and
velocities and applies the spring torque it returns. All joints are handled at once with array
operations; nothing here loops over joints.

A module, as built (Rollinson et al., DSCC 2013; HEBI's firmware)::

    motor ─ gear train ─[θ_m: deflection sensor]─ rubber spring ─[θ_j: output encoder]─ link

Per joint (``δ = θ_m − θ_j`` the spring deflection, ``u`` the motor PWM in [−1, 1], ``η`` the
gear efficiency)::

    τ_s = k·δ + c·δ̇ + h·z                      spring on the link (z: hysteresis state)
    τ_i = clip(τ_0·(u − ω_m/ω_0), ±τ_0)          the motor behind a lossless gear, τ_0 = τ_max/η
    τ_m = η·τ_i (motoring) or τ_i/η (braking)    the gear's losses, by the power's direction
    J_m·ω̇_m = τ_m − τ_s                          reflected rotor inertia
    effort = k·δ [+ bias + noise]                what the module reports (no hysteresis)

The firmware runs at ``firmware_rate``, sub-stepping inside each physics step (the link moves
at its step's velocity meanwhile), and closes its loops on the **output** angle θ_j, after the
spring. Each loop is a :class:`FirmwareLoop` in HEBI's order (target clip, target low-pass,
PID with the derivative on the error or on the measurement, feed-forward × target, output
clip, output low-pass); a NaN velocity or effort command switches its loop off
(``control_strategy``, wired as HEBI's Gazebo plugin wires them):

* ``strategy3`` (the SEA snake): ``u = clip(P + V + E, ±1)``, the position, velocity and
  effort loops' outputs, each clipped to ±1 PWM.
* ``strategy4`` (the Snake Monster): the position loop's output (N·m) plus the effort command
  is the effort loop's target; ``u = clip(E + V, ±1)``. The output behaves as a virtual
  spring of stiffness ``strategy4_kp``.
* ``motor_servo`` (this project's first model, kept for comparison): the **motor** angle is
  servoed kinematically to the command, ``θ̇_m = clip(K_m·(θ_cmd − θ_m), ±v_max)``; the
  output sags by τ/k under any load.

HEBI's gains act per firmware sample; the values here are in SI units, translated with
HEBI's 1 kHz loop (``Ki_SI = Ki·1000``, ``Kd_SI = Kd/1000``, a low-pass gain α per sample a
time constant ``−1 ms/ln(1 − α)``). docs/simulator.md lists every constant with its source.
"""

from dataclasses import dataclass
import math
from typing import Optional, Tuple, Union

import numpy as np

ArrayLike = Union[float, np.ndarray, list]

CONTROL_STRATEGIES = ('strategy3', 'strategy4', 'motor_servo')

# The rate HEBI's per-sample gains are given for [Hz] (an assumption: the modules' loops run at
# 1 kHz); the SI defaults below are translated with it.
HEBI_GAIN_RATE = 1000.0

# HEBI's SEA-snake module, hebi-matlab-examples kits/igor/tools/gains/setSEASnakeGains_Default.m
# (c847bd2): the supply, the gear train and the motor (36 V winding).
SUPPLY_VOLTAGE = 48.0  # V
GEAR_RATIO = 349.0
GEAR_EFFICIENCY = 0.75
WINDING_RESISTANCE = 69.9  # ohm
TORQUE_CONSTANT = 0.0374  # N m/A
SPEED_CONSTANT = 225.0  # rpm/V

_SPEED_CONSTANT_SI = SPEED_CONSTANT * 2.0 * math.pi / 60.0  # rad/s per V
#: Stall torque at the output at full PWM [N m] (6.72).
STALL_TORQUE = (SUPPLY_VOLTAGE / WINDING_RESISTANCE * TORQUE_CONSTANT * GEAR_RATIO
                * GEAR_EFFICIENCY)
#: No-load speed at the output at full PWM [rad/s] (3.24, 30.9 rpm).
NO_LOAD_SPEED = SUPPLY_VOLTAGE * _SPEED_CONSTANT_SI / GEAR_RATIO
#: The source's velocity feed-forward ffVel [PWM/(rad/s)].
VELOCITY_FEED_FORWARD = GEAR_RATIO / (_SPEED_CONSTANT_SI * SUPPLY_VOLTAGE)
#: The source's torque feed-forward ffTor [PWM/(N m)].
TORQUE_FEED_FORWARD = WINDING_RESISTANCE / (GEAR_RATIO * SUPPLY_VOLTAGE * TORQUE_CONSTANT
                                            * GEAR_EFFICIENCY)


def lowpass_time_constant(alpha: float, rate: float = HEBI_GAIN_RATE) -> float:
    """Time constant [s] of HEBI's low-pass of gain ``alpha`` per sample at ``rate`` [Hz].

    :param alpha: HEBI's filter gain in (0, 1] (1: no filter).
    :param rate: sample rate [Hz].
    :return: the time constant (0 for alpha 1).
    """
    return 0.0 if alpha >= 1.0 else -1.0 / (rate * math.log(1.0 - alpha))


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

    Gains of the loops that drive the PWM are in PWM units (1 = full motor voltage), those of
    ``strategy4``'s position loop in N·m. docs/simulator.md gives each value's source.

    :param control_strategy: 'strategy3', 'strategy4' or 'motor_servo' (see the module doc).
    :param firmware_rate: the firmware's loop rate [Hz]; physics steps are sub-stepped at it
        (physics_rate must divide it, or exceed it: then the firmware runs every step).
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
    :param torque_limit: stall torque τ_max at the output at full PWM [N·m].
    :param no_load_speed: output speed ω_0 at full PWM without load [rad/s].
    :param gear_efficiency: η of the gear train: the output gets η of the motor's torque when
        the motor drives, and the load must supply 1/η of it to drive the motor (1: lossless).
    :param motor_inertia: rotor and gear inertia reflected to the output J_m [kg·m²].
    :param strategy3_kp: strategy 3 position gain [PWM/rad].
    :param strategy3_ki: strategy 3 integral gain [PWM/(rad·s)].
    :param strategy3_kd: strategy 3 derivative gain, on the error [PWM·s/rad]. HEBI's
        default is 0; 1.5 is this model's stabiliser (docs/simulator.md: without it the
        output loop oscillates for link inertias above about 0.01 kg·m², whatever the gear
        friction, rotor inertia and rubber damping within their ranges).
    :param strategy3_i_clamp: strategy 3 bound of the integral term [PWM].
    :param strategy4_kp: strategy 4 position gain, the virtual stiffness [N·m/rad].
    :param strategy4_kd: strategy 4 derivative gain, on the error [N·m·s/rad].
    :param strategy4_max_effort: strategy 4 bound of the position loop's output [N·m].
    :param velocity_kp: velocity-loop gain [PWM/(rad/s)].
    :param velocity_ki: velocity-loop integral gain [PWM/rad].
    :param velocity_i_clamp: velocity-loop bound of the integral term [PWM].
    :param velocity_ff: velocity-loop feed-forward [PWM/(rad/s)].
    :param velocity_dead_zone: velocity errors within ± this count as zero [rad/s].
    :param velocity_lowpass: time constant of the velocity loop's output filter [s] (0: off).
    :param torque_kp: effort-loop gain [PWM/(N·m)].
    :param torque_kd: effort-loop derivative gain, on the measured effort [PWM·s/(N·m)].
    :param torque_ff: effort-loop feed-forward [PWM/(N·m)].
    :param torque_dead_zone: effort errors within ± this count as zero [N·m].
    :param torque_lowpass: time constant of the effort loop's output filter [s] (0: off).
    :param torque_d_on_error: the effort loop's derivative on the error instead of the
        measured effort. HEBI's firmware differentiates the measurement (False); True is a
        stabiliser for strategy 4 with the Snake Monster's slow torque loop, whose stance
        rocks without it (docs/simulator.md).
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
    firmware_rate: float = 1000.0
    stiffness: float = 10.0
    stiffnesses: Tuple[float, ...] = ()
    stiffness_spread: bool = False
    damping: float = 0.05
    hysteresis_torque: float = 0.0
    hysteresis_deflection: float = 0.02
    torque_limit: float = STALL_TORQUE
    no_load_speed: float = NO_LOAD_SPEED
    gear_efficiency: float = GEAR_EFFICIENCY
    motor_inertia: float = 4e-3
    strategy3_kp: float = 5.0
    strategy3_ki: float = 2.0
    strategy3_kd: float = 1.5
    strategy3_i_clamp: float = 0.5
    strategy4_kp: float = 10.0
    strategy4_kd: float = 30.0 / HEBI_GAIN_RATE
    strategy4_max_effort: float = 12.0
    velocity_kp: float = 0.1
    velocity_ki: float = 0.0001 * HEBI_GAIN_RATE
    velocity_i_clamp: float = 0.2
    velocity_ff: float = VELOCITY_FEED_FORWARD
    velocity_dead_zone: float = 0.01
    velocity_lowpass: float = lowpass_time_constant(0.5)
    torque_kp: float = 0.75
    torque_kd: float = 1.0 / HEBI_GAIN_RATE
    torque_ff: float = TORQUE_FEED_FORWARD
    torque_dead_zone: float = 0.01
    torque_lowpass: float = lowpass_time_constant(0.15)
    torque_d_on_error: bool = False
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
        positive = ('firmware_rate', 'stiffness', 'torque_limit', 'no_load_speed',
                    'motor_inertia', 'hysteresis_deflection', 'motor_gain',
                    'motor_max_velocity', 'joint_limit', 'strategy4_max_effort')
        for name in positive:
            value = getattr(self, name)
            if not (math.isfinite(value) and value > 0.0):
                raise ValueError(f'SEAParams.{name} must be finite and > 0, got {value!r}')
        non_negative = ('damping', 'hysteresis_torque', 'strategy3_kp', 'strategy3_ki',
                        'strategy3_kd', 'strategy3_i_clamp', 'strategy4_kp', 'strategy4_kd',
                        'velocity_kp', 'velocity_ki', 'velocity_i_clamp', 'velocity_ff',
                        'velocity_dead_zone', 'velocity_lowpass', 'torque_kp', 'torque_kd',
                        'torque_ff', 'torque_dead_zone', 'torque_lowpass',
                        'effort_noise_std', 'effort_spike_magnitude')
        for name in non_negative:
            value = getattr(self, name)
            if not (math.isfinite(value) and value >= 0.0):
                raise ValueError(f'SEAParams.{name} must be finite and >= 0, got {value!r}')
        if not 0.0 < self.gear_efficiency <= 1.0:
            raise ValueError(f'SEAParams.gear_efficiency must be in (0, 1], '
                             f'got {self.gear_efficiency!r}')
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


@dataclass(frozen=True)
class LoopGains:
    """The gains of one firmware loop, in SI units (HEBI's fields, per second not per sample).

    :param kp: proportional gain [output/target unit].
    :param ki: integral gain [output/(target unit·s)].
    :param kd: derivative gain [output·s/target unit].
    :param i_clamp: bound of the integral term [output unit].
    :param feed_forward: output per unit of (filtered) target.
    :param dead_zone: errors within ± this count as zero (for P, I and D alike).
    :param d_on_error: the derivative of the error (True) or of the measurement only (False:
        a target step gives no kick).
    :param target_limit: the target is clipped to ± this.
    :param target_lowpass: time constant of the target's low-pass [s] (0: off).
    :param output_limit: the output is clipped to ± this, before its low-pass.
    :param output_lowpass: time constant of the output's low-pass [s] (0: off).
    """

    kp: float = 0.0
    ki: float = 0.0
    kd: float = 0.0
    i_clamp: float = math.inf
    feed_forward: float = 0.0
    dead_zone: float = 0.0
    d_on_error: bool = True
    target_limit: float = math.inf
    target_lowpass: float = 0.0
    output_limit: float = math.inf
    output_lowpass: float = 0.0


class FirmwareLoop:
    """One control loop of HEBI's firmware for all joints, in HEBI's order.

    Per sample: target clip, target low-pass, error dead zone, PID (the derivative on the
    error or on the measurement), feed-forward × target, output clip, output low-pass. A NaN
    target switches the joint's loop off: its output is 0 and its state is cleared, so that it
    starts afresh from the next finite target.

    :param n: number of joints.
    :param gains: the loop's gains.
    :param period: the firmware's sample period [s].
    """

    def __init__(self, n: int, gains: LoopGains, period: float) -> None:
        self.n = int(n)
        self.gains = gains
        self.period = float(period)
        self._target_gain = _filter_gain(period, gains.target_lowpass)
        self._output_gain = _filter_gain(period, gains.output_lowpass)
        self.reset()

    def reset(self) -> None:
        """Every joint's loop off, its state cleared."""
        self._on = np.zeros(self.n, bool)
        self._steady = False  # every joint's loop on at the last sample
        self._target = np.zeros(self.n)
        self._integral = np.zeros(self.n)
        self._output = np.zeros(self.n)

    @property
    def active(self) -> np.ndarray:
        """Which joints' loops ran at the last sample (a copy)."""
        return self._on.copy()

    def update(self, target: np.ndarray, measured: np.ndarray,
               measured_rate: np.ndarray) -> np.ndarray:
        """One firmware sample.

        :param target: the loop's command per joint (NaN: off).
        :param measured: what the loop closes on.
        :param measured_rate: its time derivative (the modules estimate it; the D term uses
            it instead of a one-sample difference, which lags by half a sample).
        :return: the loop's output per joint (0 where off).
        """
        g = self.gains
        nan = np.isnan(target)
        if not nan.any() and self._steady:
            on = kept = self._on
            steady = True
        else:
            on = ~nan
            if not on.any():
                if self._on.any():
                    self.reset()
                return self._output
            # ``kept``: joints whose loop ran at the last sample too; a loop switched on starts
            # at its target, its output filter from 0, its integral from 0.
            kept = self._on & on
            steady = bool(kept.all())
        clipped = _clip(target if steady else np.where(on, target, 0.0), g.target_limit)
        filtered = clipped
        if self._target_gain < 1.0:
            filtered = self._target + self._target_gain * (clipped - self._target)
            if not steady:
                filtered = np.where(kept, filtered, clipped)
        error = filtered - measured
        if g.kd > 0.0:
            d_error = -measured_rate
            if g.d_on_error:
                rate = (filtered - self._target) / self.period
                d_error = d_error + (rate if steady else np.where(kept, rate, 0.0))
        if g.dead_zone > 0.0:
            inside = np.abs(error) <= g.dead_zone
            error = np.where(inside, 0.0, error)
            if g.kd > 0.0:
                d_error = np.where(inside, 0.0, d_error)
        raw = g.kp * error
        if g.ki > 0.0:
            integral = _clip(self._integral + g.ki * self.period * error, g.i_clamp)
            self._integral = integral if steady else np.where(on, integral, 0.0)
            raw = raw + self._integral
        if g.kd > 0.0:
            raw = raw + g.kd * d_error
        if g.feed_forward > 0.0:
            raw = raw + g.feed_forward * filtered
        raw = _clip(raw, g.output_limit)
        output = raw
        if self._output_gain < 1.0:
            output = self._output + self._output_gain * (raw - self._output)
        if not steady:
            output = np.where(on, output, 0.0)
        self._output = output
        self._target = filtered
        self._on = on
        self._steady = steady
        return output


def firmware_loops(params: 'SEAParams', n: int, period: float
                   ) -> Tuple[FirmwareLoop, FirmwareLoop, FirmwareLoop]:
    """The position, velocity and effort loops of ``params``' strategy (3 or 4).

    :param params: the modules.
    :param n: number of joints.
    :param period: the firmware's sample period [s].
    :return: (position, velocity, effort) loops.
    """
    p = params
    if p.control_strategy == 'strategy3':
        position = LoopGains(kp=p.strategy3_kp, ki=p.strategy3_ki, kd=p.strategy3_kd,
                             i_clamp=p.strategy3_i_clamp, output_limit=1.0)
    else:
        position = LoopGains(kp=p.strategy4_kp, kd=p.strategy4_kd,
                             output_limit=p.strategy4_max_effort)
    velocity = LoopGains(kp=p.velocity_kp, ki=p.velocity_ki, i_clamp=p.velocity_i_clamp,
                         feed_forward=p.velocity_ff, dead_zone=p.velocity_dead_zone,
                         output_limit=1.0, output_lowpass=p.velocity_lowpass)
    effort = LoopGains(kp=p.torque_kp, kd=p.torque_kd, feed_forward=p.torque_ff,
                       dead_zone=p.torque_dead_zone, d_on_error=p.torque_d_on_error,
                       output_limit=1.0, output_lowpass=p.torque_lowpass)
    return (FirmwareLoop(n, position, period), FirmwareLoop(n, velocity, period),
            FirmwareLoop(n, effort, period))


def firmware_substeps(params: 'SEAParams', dt: float) -> int:
    """Firmware samples per physics step of ``dt``: firmware_rate·dt, at least 1.

    :param params: the modules.
    :param dt: physics step [s].
    :return: the number of samples.
    :raises ValueError: when the physics step is not a whole number of firmware periods.
    """
    ratio = dt * params.firmware_rate
    if ratio <= 1.0 + 1e-9:
        return 1
    n = int(round(ratio))
    if abs(ratio - n) > 1e-6 * ratio:
        raise ValueError(f'physics_rate ({1.0 / dt:g} Hz) must divide sea.firmware_rate '
                         f'({params.firmware_rate:g} Hz) or exceed it')
    return n


class SeriesElasticActuators:
    """All SEA modules of a robot, stepped together.

    :param n_joints: number of joints.
    :param params: module parameters.
    :param dt: physics time step [s]; the firmware sub-steps it at ``params.firmware_rate``.
    :param seed: seed of the effort noise and of the stiffness draw (``None``:
        nondeterministic).
    """

    def __init__(self, n_joints: int, params: SEAParams = SEAParams(), dt: float = 1e-3,
                 seed: Optional[int] = 0) -> None:
        if n_joints < 1:
            raise ValueError('n_joints must be >= 1')
        if not (dt > 0.0 and math.isfinite(dt)):
            raise ValueError('dt must be finite and > 0')
        self.substeps = firmware_substeps(params, dt)
        self.period = dt / self.substeps
        if params.control_strategy == 'motor_servo' and params.motor_gain * self.period >= 1.0:
            # The discrete P loop overshoots (and at >= 2 diverges) beyond this.
            raise ValueError(f'motor_gain·dt = {params.motor_gain * self.period:.3g} must '
                             'be < 1')
        self.n = int(n_joints)
        self.params = params
        self.dt = float(dt)
        self._seed = seed
        self.stiffness = params.module_stiffnesses(self.n, seed)
        self._max_deflection = params.torque_limit / self.stiffness
        # The motor behind a lossless gear: its stall torque and back-EMF damping [N·m·s/rad].
        self._ideal_stall = params.torque_limit / params.gear_efficiency
        self._emf = self._ideal_stall / params.no_load_speed
        self._loops = None if params.control_strategy == 'motor_servo' else \
            firmware_loops(params, self.n, self.period)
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
        self._velocity_command = np.full(self.n, math.nan)
        self._effort_command = np.full(self.n, math.nan)
        self._velocity_on = self._effort_on = False
        self._zeros = np.zeros(self.n)
        self._rng = np.random.default_rng(self._seed if seed is None else seed)
        self._stalled = None
        self._hysteresis = np.zeros(self.n)
        self._last_deflection = np.zeros(self.n)
        if self._loops is not None:
            for loop in self._loops:
                loop.reset()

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

    def set_command(self, positions: ArrayLike, velocities: Optional[ArrayLike] = None,
                    efforts: Optional[ArrayLike] = None) -> None:
        """Set the commanded output angles (clipped to the joint limit), velocities, efforts.

        As on the modules, a NaN velocity or effort (or none given) switches that loop off.
        ``motor_servo`` follows the positions only.

        :param positions: commanded angles [rad], one per joint.
        :param velocities: commanded output velocities [rad/s] (NaN: off), or ``None``: off.
        :param efforts: commanded efforts [N·m] (NaN: off), or ``None``: off.
        :raises ValueError: on a wrong length, a non-finite angle or an infinite velocity or
            effort; nothing is changed then.
        """
        cmd = self._vector(positions)
        extra = []
        for values in (velocities, efforts):
            if values is None:
                extra.append(np.full(self.n, math.nan))
                continue
            arr = self._vector(values, allow_nan=True)
            extra.append(arr)
        self._command = np.clip(cmd, -self.params.joint_limit, self.params.joint_limit)
        self._velocity_command, self._effort_command = extra
        self._velocity_on = not np.all(np.isnan(extra[0]))
        self._effort_on = not np.all(np.isnan(extra[1]))
        if self._loops is not None:
            if not self._velocity_on:
                self._loops[1].reset()
            if not self._effort_on and self.params.control_strategy == 'strategy3':
                self._loops[2].reset()

    def update(self, joint_positions: np.ndarray, joint_velocities: np.ndarray) -> np.ndarray:
        """Advance the modules by one physics step and return the torque their springs apply.

        The firmware and the motor run ``substeps`` samples meanwhile, the output moving at
        ``joint_velocities``; the torque returned is the springs' mean over the step.

        :param joint_positions: output angles θ_j at the start of the step [rad].
        :param joint_velocities: output velocities θ̇_j [rad/s].
        :return: joint torques [N·m].
        """
        q, qd = joint_positions, joint_velocities
        if self.substeps == 1:
            return self._sample(q, qd)
        total = np.zeros(self.n)
        for i in range(self.substeps):
            total += self._sample(q + qd * (i * self.period), qd)
        return total / self.substeps

    def _sample(self, q: np.ndarray, qd: np.ndarray) -> np.ndarray:
        """One firmware sample: the motor's next angle, then the spring's torque on the link."""
        if self._loops is None:
            theta_new = self._servo_motor(q)
        else:
            theta_new = self._drive_motor(q, qd)
        if self._stalled is not None:
            # A stalled motor does not move at all, not even to spare the spring.
            theta_new[self._stalled] = self._theta_m[self._stalled]
        # The rate the damper sees is the one the motor really achieved.
        self._omega_m = (theta_new - self._theta_m) / self.period
        self._theta_m = theta_new
        return self._spring(q, qd)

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
        return np.clip(self._theta_m + omega * self.period,
                       q - self._max_deflection, q + self._max_deflection)

    def _drive_motor(self, q: np.ndarray, qd: np.ndarray) -> np.ndarray:
        """strategy3/4: the firmware's loops on the output, PWM into the geared DC motor."""
        position, velocity, effort_loop = self._loops
        effort = self.stiffness * (self._theta_m - q)
        # Positions are always finite, so the position loop always runs; the loops whose
        # commands are all NaN are off (and were reset when they were switched off).
        drive = position.update(self._command, q, qd)
        if self.params.control_strategy == 'strategy4':
            # HEBI's Gazebo plugin: the effort loop's target is the position loop's output
            # plus the effort command; the PWM its output plus the velocity loop's.
            if self._effort_on:
                drive = drive + np.where(np.isnan(self._effort_command), 0.0,
                                         self._effort_command)
            drive = effort_loop.update(drive, effort, self.stiffness * (self._omega_m - qd))
        elif self._effort_on:
            drive = drive + effort_loop.update(self._effort_command, effort,
                                               self.stiffness * (self._omega_m - qd))
        if self._velocity_on:
            drive = drive + velocity.update(self._velocity_command, qd, self._zeros)
        pwm = _clip(drive, 1.0)
        spring = self._spring_torque(effort, qd)
        return self._theta_m + self._motor_velocity(pwm, spring) * self.period

    def _motor_velocity(self, pwm: np.ndarray, spring: np.ndarray) -> np.ndarray:
        """The rotor's velocity after one sample: J ω̇ = τ_m(u, ω) − τ_s, implicit in ω.

        τ_m is η·τ_i while the motor drives (τ_i·ω >= 0) and τ_i/η while the load drives it;
        between the two the gear holds (ω = 0), like friction that grows with the load.
        """
        p = self.params
        inertia = p.motor_inertia / self.period
        stall, emf = self._ideal_stall, self._emf
        free = inertia * self._omega_m - spring

        def branch(factor: float) -> Tuple[np.ndarray, np.ndarray]:
            # The lossless motor's torque, limited to its stall torque (the drive's current
            # limit), through the gear's factor: ω and the motor's power sign.
            w = (free + factor * stall * pwm) / (inertia + factor * emf)
            ideal = stall * pwm - emf * w
            over = np.abs(ideal) > stall
            if over.any():
                ideal = _clip(ideal, stall)
                w = np.where(over, (free + factor * ideal) / inertia, w)
            return w, ideal * w

        omega, power = branch(p.gear_efficiency)
        driving = power >= 0.0
        if p.gear_efficiency == 1.0 or driving.all():
            return omega
        braked, power = branch(1.0 / p.gear_efficiency)
        return np.where(driving, omega, np.where(power <= 0.0, braked, 0.0))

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
        """Motor velocities of the last sample [rad/s] (a copy)."""
        return self._omega_m.copy()

    @property
    def command(self) -> np.ndarray:
        """Commanded angles after clipping [rad] (a copy)."""
        return self._command.copy()

    @property
    def velocity_command(self) -> np.ndarray:
        """Commanded velocities [rad/s], NaN where that loop is off (a copy)."""
        return self._velocity_command.copy()

    @property
    def effort_command(self) -> np.ndarray:
        """Commanded efforts [N·m], NaN where that loop is off (a copy)."""
        return self._effort_command.copy()

    def _vector(self, values: ArrayLike, allow_nan: bool = False) -> np.ndarray:
        arr = np.asarray(values, dtype=float).reshape(-1)
        if arr.shape != (self.n,):
            raise ValueError(f'expected {self.n} values, got {arr.size}')
        bad = np.isinf(arr) if allow_nan else ~np.isfinite(arr)
        if np.any(bad):
            raise ValueError('values must be finite' + (' or NaN' if allow_nan else ''))
        return arr
