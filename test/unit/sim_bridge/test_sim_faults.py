"""Fault injection in the plant: effort noise and spikes, stalls; the faults' configuration.

The bridge's faults (dropped and delayed joint states, restart) are run in-process in
test_sim_bridge_run.py.
"""

import math

import numpy as np
import pytest

from sim_bridge.faults import (BridgeFaults, bridge_faults_from_config, Stall,
                               stalls_from_config, StallSchedule)
from sim_bridge.plant.sea import SEAParams, SeriesElasticActuators
from sim_bridge.plant.simulator import SimConfig, SnakeSimulator


def test_effort_spikes_are_seeded_with_the_given_rate_and_size():
    p = SEAParams(effort_spike_probability=0.1, effort_spike_magnitude=3.0, effort_noise_std=0.0)
    q = np.zeros(18)
    a = SeriesElasticActuators(18, p, seed=5)
    b = SeriesElasticActuators(18, p, seed=5)
    ea = np.array([a.measured_effort(q) for _ in range(500)])
    eb = np.array([b.measured_effort(q) for _ in range(500)])
    assert np.array_equal(ea, eb)
    assert set(np.unique(ea)) == {-3.0, 0.0, 3.0}
    assert np.mean(ea != 0.0) == pytest.approx(0.1, abs=0.015)
    assert np.mean(ea[ea != 0.0] > 0) == pytest.approx(0.5, abs=0.08)
    # Off by default, and no draw from the noise generator when off.
    off = SeriesElasticActuators(18, SEAParams(effort_noise_std=0.0), seed=5)
    assert np.array_equal(off.measured_effort(q), np.zeros(18))
    with pytest.raises(ValueError):
        SEAParams(effort_spike_probability=1.5)


def test_effort_noise_std():
    sea = SeriesElasticActuators(18, SEAParams(effort_noise_std=0.1), seed=1)
    e = np.array([sea.measured_effort(np.zeros(18)) for _ in range(300)])
    assert e.std() == pytest.approx(0.1, rel=0.05) and abs(e.mean()) < 0.005


def test_stalled_joint_stops_following_commands_then_recovers():
    stall = Stall(joint=2, start=0.2, end=0.6)
    with SnakeSimulator(SimConfig(stalls=[stall])) as sim:
        cmd = np.full(18, 0.4)
        sim.set_command(cmd)
        sim.step(200)
        frozen = sim.sea.motor_positions
        assert 0.0 < frozen[2] < 0.4  # on its way when it seizes
        sim.step(350)
        motor = sim.sea.motor_positions
        assert motor[2] == frozen[2] and sim.sea.stalled[2] and sim.sea.stalled.sum() == 1
        assert sim.joint_state()[0][0] > 0.3  # the others went on
        sim.step(600)
        assert not sim.sea.stalled.any()
        assert sim.joint_state()[0][2] == pytest.approx(0.4, abs=0.05)
        # reset() forgets the stall state and starts the schedule again.
        sim.reset()
        sim.set_command(cmd)
        sim.step(300)
        assert sim.sea.stalled[2]


def test_fault_configuration_is_checked():
    assert not BridgeFaults().any and BridgeFaults(delay_ticks=2).any
    for bad in ({'drop_probability': -0.1}, {'delay_ticks': -1}, {'restart_at': math.nan},
                {'nope': 1}):
        with pytest.raises(ValueError):
            bridge_faults_from_config(bad)
    assert stalls_from_config([{'joint': 'b', 'start': 1.0}], ['a', 'b'])[0].joint == 1
    for bad in ([{'joint': 'x', 'start': 0}], [{'joint': 0, 'start': 2, 'end': 1}],
                [{'joint': 0}], [{'joint': 0, 'start': 0, 'when': 1}]):
        with pytest.raises(ValueError):
            stalls_from_config(bad, ['a'])
    with pytest.raises(ValueError):
        StallSchedule([Stall(18, 0.0)], 18)
    with pytest.raises(ValueError):
        SimConfig(stalls=[Stall(18, 0.0)])
