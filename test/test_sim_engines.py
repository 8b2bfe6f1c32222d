"""The physics engine is chosen by the bridge's ``engine`` parameter, a scenario or ``--set``."""

import pytest

from sim_bridge.plant_config import plant_from_parameters
from sim_bridge.simulator import SimConfig, SnakeSimulator
from sim_bridge.snake import SnakeParams


def test_the_bridge_parameter_and_a_scenario_choose_the_engine():
    plant = plant_from_parameters({'engine': 'mujoco'})
    assert plant.config.engine == 'mujoco'
    plant = plant_from_parameters({'scenario': 'fig3b_random_pegs', 'engine': 'mujoco'})
    assert plant.config.engine == 'mujoco'
    with plant.make_simulator() as sim:
        assert sim.engine.name == 'mujoco'
        sim.step(10)
    assert plant_from_parameters({}).config.engine == 'pybullet'
    with pytest.raises(ValueError, match='engine'):
        SimConfig(engine='ode')


def test_mujoco_refuses_what_it_does_not_model():
    with pytest.raises(ValueError, match='anisotropic'):
        SnakeSimulator(SimConfig(engine='mujoco',
                                 snake=SnakeParams(friction_mode='anisotropic')))
    with pytest.raises(ValueError, match='GUI'):
        SnakeSimulator(SimConfig(engine='mujoco', gui=True))


@pytest.mark.parametrize('name', ['fig2', 'fig5', 'fig6', 'fig7', 'fig9', 'fig10'])
def test_every_experiment_passes_set_engine_to_its_bridge(name):
    import importlib
    from shape_compliance.experiments.configs import experiment_config
    module = importlib.import_module(f'shape_compliance.experiments.{name}')
    cfg = dict(experiment_config(name), engine='mujoco')
    specs = module.specs(cfg, 0, 1)
    assert specs and all(spec.bridge['engine'] == 'mujoco' for spec in specs)
    assert all(plant_from_parameters(spec.bridge).config.engine == 'mujoco' for spec in specs)
    assert all('engine' not in spec.bridge for spec in module.specs(experiment_config(name), 0, 1))
