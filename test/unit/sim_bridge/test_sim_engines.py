"""The two physics engines behind one simulator: where they must agree and where they differ.

What does not depend on the contact model must agree across PyBullet and MuJoCo: the masses
and inertias of the description, the statics of a cantilever and the efforts the modules
report (within 5 %), the stiffness identified from load steps (within 2 %), a serpenoid's
joint tracking on a free floor and a push's effect on A_d in Fig. 2. Where the contact model
decides, the tests state the difference that was measured (docs/simulator.md, Two engines).
"""

import numpy as np
import pytest

from sim_bridge.plant.hexapod import HexapodConfig, hexapod_description, HexapodSimulator
from sim_bridge.plant.physics import ENGINES
from sim_bridge.plant_config import plant_from_parameters
from sim_bridge.plant.sea import SEAParams
from sim_bridge.plant.simulator import Push, SimConfig, SnakeSimulator
from sim_bridge.plant.snake import snake_description, SnakeParams
from sim_bridge.plant.terrain import Peg

G = 9.81
QUIET = SEAParams(effort_noise_std=0.0)
SHORT = SnakeParams(n_joints=4)


def _static_efforts(sim, seconds: float, window: float = 0.5) -> np.ndarray:
    sim.step(int(round((seconds - window) / sim.dt)))
    acc = []
    for _ in range(int(round(window / sim.dt)) // 10):
        sim.step(10)
        acc.append(sim.joint_state()[2])
    return np.mean(acc, axis=0)


def _expected_torques(sim, forces: np.ndarray) -> np.ndarray:
    """−(moment about each joint axis of the forces on the bodies behind it)."""
    com = sim.link_positions()
    jpos, axes = sim.joint_frames()
    return np.array([-np.sum(np.cross(com[j + 1:] - jpos[j], forces[j + 1:]) @ axes[j])
                     for j in range(sim.n_joints)])


def _cantilever(engine: str, force: float = 0.0):
    """Efforts of the 4-joint cantilever under its weight or (weightless) a push at the tail."""
    push = Push(links=[4], start=0.0, end=10.0, force=force, mode='world',
                direction=(0.0, 1.0, 0.0))
    cfg = SimConfig(snake=SHORT, fixed_base=True, base_position=(0, 0, 0.5), sea=QUIET,
                    engine=engine, gravity=G if force == 0.0 else 0.0,
                    pushes=[push] if force else [])
    with SnakeSimulator(cfg) as sim:
        effort = _static_efforts(sim, 2.0 if force == 0.0 else 3.0)
        forces = np.zeros((sim.n_bodies, 3))
        if force:
            forces[4] = [0.0, force, 0.0]
        else:
            forces[:, 2] = -sim.masses * G
        deflection = sim.sea.motor_positions - sim.joint_state()[0]
        return effort, _expected_torques(sim, forces), deflection


@pytest.mark.parametrize('robot', ['snake', 'hexapod'])
def test_both_engines_read_back_the_descriptions_masses_and_inertias(robot):
    for engine in ENGINES:
        if robot == 'snake':
            sim, desc = SnakeSimulator(SimConfig(engine=engine)), snake_description()
        else:
            sim, desc = HexapodSimulator(HexapodConfig(engine=engine)), hexapod_description()
        with sim:
            for b, link in enumerate(desc.links):
                mass, inertia = sim.engine.body_dynamics(b)
                assert mass == pytest.approx(link.mass, rel=1e-12), (engine, link.name)
                assert inertia == pytest.approx(link.inertia, rel=1e-9), (engine, link.name)


def test_cantilever_statics_and_reported_efforts_agree_within_5_percent():
    gravity = {e: _cantilever(e) for e in ENGINES}
    pushed = {e: _cantilever(e, force=0.6) for e in ENGINES}
    for engine in ENGINES:
        effort, expected, _ = gravity[engine]
        assert effort[[1, 3]] == pytest.approx(expected[[1, 3]], rel=0.05), engine
        assert np.all(np.abs(effort[[0, 2]]) < 1e-3), engine
        effort, expected, _ = pushed[engine]
        assert effort[[0, 2]] == pytest.approx(expected[[0, 2]], rel=0.05), engine
    for case in (gravity, pushed):
        a, b = (case[e][0] for e in ENGINES)
        loaded = np.abs(a) > 0.02
        assert loaded.sum() == 2
        assert b[loaded] == pytest.approx(a[loaded], rel=0.05)


def test_stiffness_identified_from_load_steps_agrees_within_2_percent():
    """As in the lab: step the load, read the deflection from the two encoders, fit k."""
    fits = {}
    for engine in ENGINES:
        torques, deflections = [], []
        for force in (0.3, 0.6, 0.9, 1.2):
            _, expected, deflection = _cantilever(engine, force)
            torques.append(expected[0])
            deflections.append(deflection[0])
        fits[engine] = float(np.polyfit(deflections, torques, 1)[0])
        assert fits[engine] == pytest.approx(QUIET.stiffness, rel=0.02), engine
    assert fits['mujoco'] == pytest.approx(fits['pybullet'], rel=0.02)


def _serpenoid(engine: str, seconds: float = 3.0) -> np.ndarray:
    """Joint angles of a travelling wave on the open floor (no pegs), from 1 s on."""
    cfg = SimConfig(engine=engine, sea=QUIET)
    s = np.arange(9) * 2 * cfg.snake.module_length
    out = []
    with SnakeSimulator(cfg) as sim:
        while sim.time < seconds:
            cmd = np.zeros(sim.n_joints)
            cmd[0::2] = 0.7 * np.sin(2 * np.pi * 1.5 * s / 1.152 - sim.time)
            sim.set_command(cmd)
            sim.step(5)
            if sim.time > 1.0:
                out.append(np.concatenate([sim.joint_state()[0], cmd]))
    return np.array(out)


def test_free_serpenoid_joint_tracking_agrees():
    runs = {e: _serpenoid(e) for e in ENGINES}
    errors = {e: r[:, :18] - r[:, 18:] for e, r in runs.items()}
    rms = {e: float(np.sqrt(np.mean(err[:, 0::2] ** 2))) for e, err in errors.items()}
    # The modules lag the wave (it asks more than their no-load speed) by the same in both.
    assert rms['pybullet'] > 0.05
    assert rms['mujoco'] == pytest.approx(rms['pybullet'], rel=0.05)
    # Joint by joint, the two engines' angles stay within 0.01 rad (measured: 0.005).
    assert np.max(np.abs(runs['mujoco'][:, 0:18:2] - runs['pybullet'][:, 0:18:2])) < 0.01
    # The pitch joints carry the body on the floor: MuJoCo's soft contact lets them give
    # (measured: 1.7 mrad against PyBullet's 0.06 mrad).
    assert np.max(np.abs(errors['mujoco'][:, 1::2])) < 0.005


def test_the_standing_hexapod_holds_the_same_stance_in_both():
    """Static friction holds the feet in both (MuJoCo needs its no-slip solver for it)."""
    from sim_bridge.plant.scenarios import load_scenario, resolve_scenario_path
    scenario = load_scenario(resolve_scenario_path('hexapod_stand'))
    stance = {}
    for engine in ENGINES:
        with scenario.make_simulator(engine=engine) as sim:
            sim.set_command(scenario.config.initial_joint_positions)
            sim.step(4000)
            centre = sim.base_pose()[0]
            spread = np.linalg.norm(sim.foot_positions()[:, :2] - centre[:2], axis=1).mean()
            stance[engine] = (spread, centre[2], sim.joint_state()[2][1::3])
    (spread_b, z_b, e_b), (spread_m, z_m, e_m) = stance['pybullet'], stance['mujoco']
    # Measured: feet 0.3451 and 0.3450 m out, body at 0.2748 and 0.2741 m, pitch-1 efforts
    # -0.264 and -0.259 N m.
    assert spread_m == pytest.approx(spread_b, abs=1e-3)
    assert z_m == pytest.approx(z_b, abs=2e-3)
    assert e_m == pytest.approx(e_b, rel=0.05)


@pytest.mark.slow
def test_a_push_lowers_a_d_in_fig2_alike_in_both_engines(tmp_path):
    from shape_compliance.experiments.runner import run_experiment
    drops = {}
    for engine in ENGINES:
        rows = run_experiment('fig2', 'fast', output=tmp_path / engine, jobs=1,
                              overrides={'engine': engine}, log=lambda _: None)
        assert rows[0]['check'] == 'PASS', (engine, rows)
        drops[engine] = float(rows[0]['value'].rstrip(' %'))
    # Measured: 40.2 % (PyBullet) and 40.5 % (MuJoCo), both back within 5 % in 0.8 s.
    assert drops['mujoco'] == pytest.approx(drops['pybullet'], rel=0.05)


def test_axial_sliding_obeys_coulomb_in_both_with_bullets_link_damping():
    """Expected to differ: PyBullet damps every link (0.04 /s), MuJoCo does not.

    A straight snake pushed along its axis slides s = (F/m − μg) t²/2 (0.42 m in 1 s here).
    Measured: MuJoCo 0.4200 m (within 0.2 % of Coulomb), PyBullet 0.4122 m (1.7 % short).
    """
    slid = {}
    for engine in ENGINES:
        push = Push(links=list(range(19)), start=0.0, end=1.0, force=0.6, mode='world',
                    direction=(1.0, 0.0, 0.0))
        with SnakeSimulator(SimConfig(engine=engine, sea=QUIET, pushes=[push])) as sim:
            x0 = sim.link_positions()[:, 0].mean()
            sim.step(1000)
            slid[engine] = sim.link_positions()[:, 0].mean() - x0
            theory = 0.5 * (19 * 0.6 / sim.masses.sum() - 0.2 * G)
    assert slid['mujoco'] == pytest.approx(theory, rel=0.005)
    assert slid['pybullet'] == pytest.approx(theory, rel=0.03)
    assert slid['pybullet'] < slid['mujoco']


def test_peg_contact_stops_the_body_in_both_with_different_forces():
    """Expected to differ: the peg's normal force (hard against soft contact).

    Module 10 pushed into a peg with 3 N for 1 s: both stop it at the peg's surface (within
    0.1 mm here); the reported normal force was 3.23 N in PyBullet, 3.16 N in MuJoCo.
    """
    peg = Peg(x=-0.576, y=0.06, radius=0.03)
    push = Push(links=[9], start=0.0, end=1.0, force=3.0, mode='world', direction=(0, 1, 0))
    touching = 0.06 - 0.03 - SnakeParams().module_radius
    forces = {}
    for engine in ENGINES:
        with SnakeSimulator(SimConfig(pegs=[peg], pushes=[push], engine=engine)) as sim:
            sim.step(1000)
            assert sim.link_positions()[9, 1] == pytest.approx(touching, abs=2e-3), engine
            on_peg = [c for c in sim.engine.contacts() if c.other == 'peg']
            assert on_peg and all(c.index == 0 and c.normal[1] < -0.9 for c in on_peg)
            forces[engine] = sum(c.normal_force for c in on_peg)
    for engine in ENGINES:
        assert 2.0 < forces[engine] < 4.5, forces
    assert forces['mujoco'] != pytest.approx(forces['pybullet'], rel=1e-3)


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
    module = importlib.import_module(f'shape_compliance.experiments.figures.{name}')
    cfg = dict(experiment_config(name), engine='mujoco')
    specs = module.specs(cfg, 0, 1)
    assert specs and all(spec.bridge['engine'] == 'mujoco' for spec in specs)
    assert all(plant_from_parameters(spec.bridge).config.engine == 'mujoco' for spec in specs)
    assert all('engine' not in spec.bridge for spec in module.specs(experiment_config(name), 0, 1))
