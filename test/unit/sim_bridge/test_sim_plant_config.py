"""One plant per set of bridge parameters, for the node and for fast mode alike."""

from dataclasses import fields
import math
from pathlib import Path

import pytest

from sim_bridge.faults import BridgeFaults, Stall
from sim_bridge.plant_config import (bridge_defaults, flat_parameters, plant_from_parameters,
                                     ROBOT_DEFAULT)
from sim_bridge.plant.scenarios import load_scenario
from sim_bridge.plant.sea import SEAParams
from sim_bridge.plant.simulator import config_from_dict, SimConfig
from sim_bridge.plant.snake import SnakeParams
from shape_compliance.params.files import read_parameter_file

CONFIG = Path(__file__).resolve().parents[3] / 'config'


def test_schema_defaults_are_the_dataclasses_and_the_config_file():
    defaults = bridge_defaults()
    sea = {k.split('.', 1)[1]: v for k, v in defaults.items() if k.startswith('sea.')}
    assert set(sea) == {f.name for f in fields(SEAParams)}
    for name, value in sea.items():
        expected = getattr(SEAParams(), name)
        expected = list(expected) if isinstance(expected, tuple) else expected
        assert value == (ROBOT_DEFAULT if name == 'control_strategy' else expected), name
    for key, value in defaults.items():
        if key.startswith('snake.'):
            assert value == getattr(SnakeParams(), key.split('.', 1)[1]), key
    assert flat_parameters(read_parameter_file(CONFIG / 'bridge/sim_snake.yaml')) == defaults


def test_defaults_give_the_default_snake_resting_on_the_ground():
    plant = plant_from_parameters({})
    r = SnakeParams().module_radius
    assert plant.config == SimConfig(initial_joint_positions=(0.0,) * 18,
                                     base_position=(0.0, 0.0, r + 5e-4))
    assert plant.faults == BridgeFaults() and plant.duration == 0.0
    assert plant.robot == 'snake' and plant.scenario is None and plant.joint_names[0] == 'joint_01'


def test_flat_and_nested_parameters_give_the_same_plant():
    nested = {'seed': -1, 'base_pose': [0.5, -0.2, 1.0], 'physics_rate': 2000.0,
              'pegs': '[[-0.3, 0.1, 0.02]]', 'sea': {'stiffness': 7.0},
              'snake': {'friction': 0.3}, 'pushes': [{'links': [3], 'start': 0, 'end': 1,
                                                      'force': 1.0}]}
    flat = flat_parameters(nested)
    assert flat['sea.stiffness'] == 7.0 and 'sea' not in flat
    cfg = plant_from_parameters(flat).config
    assert cfg == plant_from_parameters(nested).config
    assert cfg.seed == 0 and cfg.sea.stiffness == 7.0 and cfg.snake.friction == 0.3
    assert cfg.base_position == (0.5, -0.2, SnakeParams().module_radius + 5e-4)
    assert cfg.base_yaw == 1.0 and cfg.physics_rate == 2000.0 and len(cfg.pegs) == 1
    assert cfg == config_from_dict({
        'seed': 0, 'physics_rate': 2000.0, 'sea': {'stiffness': 7.0},
        'snake': {'friction': 0.3}, 'pegs': [[-0.3, 0.1, 0.02]],
        'pushes': nested['pushes'], 'initial_joint_positions': [0.0] * 18,
        'base_position': cfg.base_position, 'base_yaw': 1.0})


def test_bad_parameters_are_named():
    for params, match in (({'fixed_base': True}, "'fixed_base': not a parameter"),
                          ({'sea': {'stifness': 7.0}}, "'sea.stifness'"),
                          ({'pushes': '[a: b: c]'}, "'pushes': not valid YAML"),
                          ({'pegs': '{x: 1}'}, "'pegs': must be a YAML list"),
                          ({'base_pose': [0.0, 0.0]}, "'base_pose'"),
                          ({'base_pose': [0.0, math.nan, 0.0]}, "'base_pose'"),
                          ({'fault.stall_joint': 'joint_99'}, "'fault.stall_joint'"),
                          ({'scenario': 'no_such_scenario'}, "'scenario'"),
                          ({'scenario': 'fig9_platform', 'snake.friction': 0.1},
                           'snake.* parameters')):
        with pytest.raises(ValueError, match=match):
            plant_from_parameters(params)


def test_a_scenario_with_overrides_faults_and_a_stall():
    plant = plant_from_parameters({'scenario': 'fig3b_random_pegs', 'seed': 3,
                                   'sea.stiffness': 23.0, 'physics_rate': 2000.0,
                                   'pegs': '[[0, 0, 0.1]]', 'fault.delay_ticks': 2,
                                   'fault.stall_joint': 'joint_02', 'fault.stall_start': 1.0})
    sc = load_scenario('fig3b_random_pegs', seed=3)
    assert plant.scenario.name == sc.name and plant.ignored == ('pegs',)
    assert plant.config.pegs == sc.config.pegs  # the scenario's pegs, not the parameter's
    assert plant.config.sea.stiffness == 23.0 and plant.config.physics_rate == 2000.0
    assert plant.config.stalls[-1] == Stall(1, 1.0, math.inf)
    assert plant.faults.delay_ticks == 2 and plant.duration == sc.duration
    # seed -1: the scenario's own seed; the hexapod keeps its firmware unless one is named.
    assert plant_from_parameters({'scenario': 'fig3b_random_pegs'}).config.seed == \
        load_scenario('fig3b_random_pegs').config.seed
    hexapod = plant_from_parameters({'scenario': 'fig9_platform', 'duration': 0.5})
    assert hexapod.robot == 'hexapod' and hexapod.duration == 0.5
    assert hexapod.config.sea.control_strategy == 'strategy4'
    assert hexapod.joint_names[:2] == ['leg1_yaw', 'leg1_pitch1']
