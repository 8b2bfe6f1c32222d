"""Physics tests of the simulated SEA snake (PyBullet DIRECT, no ROS)."""

import numpy as np
import pytest

from sim_bridge.plant.sea import SEAParams
from sim_bridge.plant.simulator import (config_from_dict, Push, pushes_from_config, SimConfig,
                                        SnakeSimulator)
from sim_bridge.plant.snake import joint_names, SnakeParams, straight_body_positions
from sim_bridge.plant.terrain import Peg

G = 9.81
K = SEAParams().stiffness


QUIET = SEAParams(effort_noise_std=0.0)
# The push tests check where the hands push; on the first model's soft motor-angle servo the
# body gives way to a few newtons visibly (the real loop holds its shape, test_sim_plant.py).
SOFT = SEAParams(control_strategy='motor_servo', stiffness=8.0)


@pytest.fixture
def sim():
    s = SnakeSimulator(SimConfig(sea=QUIET))
    yield s
    s.close()


def c_shape(curvature: float = 0.25) -> np.ndarray:
    """All in-plane joints bent the same way: a C the head-tail chord cuts across."""
    q = np.zeros(18)
    q[0::2] = curvature
    return q


def test_structure(sim):
    assert sim.n_joints == 18 and sim.n_bodies == 19
    assert sim.joint_names == joint_names() == [f'joint_{i:02d}' for i in range(1, 19)]
    assert sim.client.getNumJoints(sim.engine.body) == 18
    _, axes = sim.joint_frames()
    # Odd joints (joint_01, ...) yaw about world z, even joints pitch about a horizontal axis.
    assert np.allclose(np.abs(axes[0::2, 2]), 1.0)
    assert np.allclose(axes[1::2, 2], 0.0)
    # The base pose is the head body's centre of mass, ahead of module 1's centre.
    module_1 = sim.base_pose()[0] - [SnakeParams().head_com_offset, 0.0, 0.0]
    com, _ = straight_body_positions(SnakeParams(), module_1)
    assert np.allclose(sim.link_positions(), com, atol=1e-6)
    assert sim.masses.sum() == pytest.approx(18 * 0.205 + 0.38)


def test_rest_stays_at_rest(sim):
    head0 = sim.base_pose()[0]
    sim.step(1000)
    q, qd, e = sim.joint_state()
    assert np.all(np.abs(q) < 1e-3)
    assert np.all(np.abs(qd) < 1e-2)
    assert np.all(np.abs(e) < 0.01)
    assert np.linalg.norm(sim.base_pose()[0] - head0) < 1e-3
    assert sim.time == pytest.approx(1.0)
    assert sim.time_ns == 1_000_000_000


def test_effort_is_spring_torque_exactly(sim):
    sim.set_command(c_shape(0.3))
    sim.step(137)
    q, _, e = sim.joint_state()
    assert np.array_equal(e, K * (sim.sea.motor_positions - q))


def test_constant_command_reached_within_one_second(sim):
    cmd = np.zeros(18)
    cmd[0::2] = 0.5 * np.sin(np.arange(9))
    sim.set_command(cmd)
    sim.step(1000)
    q, _, e = sim.joint_state()
    # The loop closes on the output: the joints are near the command (the integral term takes
    # the friction load off the rest over seconds), the springs carry the load.
    assert np.all(np.abs(q - cmd) < 0.04)
    assert np.allclose(sim.sea.motor_positions, q + e / K, atol=1e-9)


def _static_efforts(sim: SnakeSimulator, seconds: float, window: float = 0.5):
    n = int(round(seconds / sim.dt))
    w = int(round(window / sim.dt))
    sim.step(n - w)
    acc = []
    for _ in range(w // 10):
        sim.step(10)
        acc.append(sim.joint_state()[2])
    return np.mean(acc, axis=0)


def _expected_torques(sim: SnakeSimulator, forces: np.ndarray) -> np.ndarray:
    """−(moment about each joint axis of the forces on the bodies behind it)."""
    com = sim.link_positions()
    jpos, axes = sim.joint_frames()
    out = np.zeros(sim.n_joints)
    for j in range(sim.n_joints):
        r = com[j + 1:] - jpos[j]
        out[j] = -np.sum(np.cross(r, forces[j + 1:]) @ axes[j])
    return out


def test_cantilever_gravity_matches_lever_arm():
    cfg = SimConfig(snake=SnakeParams(n_joints=4), fixed_base=True, base_position=(0, 0, 0.5))
    with SnakeSimulator(cfg) as sim:
        effort = _static_efforts(sim, 2.0)
        forces = np.zeros((sim.n_bodies, 3))
        forces[:, 2] = -sim.masses * G
        expected = _expected_torques(sim, forces)
    pitch = [1, 3]  # joint_02 and joint_04 carry the weight
    assert np.all(expected[pitch] > 0.02)  # weight pushes the tail down, the spring holds up
    assert effort[pitch] == pytest.approx(expected[pitch], rel=0.05)
    assert np.all(np.abs(effort[[0, 2]]) < 1e-3)


def test_known_force_at_known_lever_arm():
    force = 0.6
    push = Push(links=[4], start=0.0, end=10.0, force=force, mode='world',
                direction=(0.0, 1.0, 0.0))
    cfg = SimConfig(snake=SnakeParams(n_joints=4), fixed_base=True, gravity=0.0,
                    base_position=(0, 0, 0.5), pushes=[push])
    with SnakeSimulator(cfg) as sim:
        effort = _static_efforts(sim, 3.0)
        forces = np.zeros((sim.n_bodies, 3))
        forces[4] = [0.0, force, 0.0]
        expected = _expected_torques(sim, forces)
        assert sim.external_force()[0] == pytest.approx(force)
    yaw = [0, 2]
    # +y on a tail that points to −x turns it clockwise, i.e. toward −θ: the effort is > 0.
    assert np.all(expected[yaw] > 0.05)
    assert effort[yaw] == pytest.approx(expected[yaw], rel=0.05)


def test_flatten_push_reduces_curvature_with_expected_sign():
    q0 = c_shape(0.25)
    push = Push(links=range(7, 12), start=0.5, end=2.0, force=1.5, mode='flatten', ramp=0.1)
    cfg = SimConfig(initial_joint_positions=q0, pushes=[push], sea=SOFT)
    with SnakeSimulator(cfg) as sim:
        sim.step(500)
        q_before = sim.joint_state()[0]
        sim.step(1000)
        q_push, _, e_push = sim.joint_state()
        total, per_push = sim.external_force()
        sim.step(600)
        after = sim.external_force()[0]
    mid = np.array([6, 8, 10])  # in-plane joints under the pushed bodies
    assert np.all(np.abs(q_push[mid]) < np.abs(q_before[mid]) - 0.03)
    # The environment pushes the joints toward 0, so the spring pulls toward the command.
    assert np.all(np.sign(e_push[mid]) == np.sign(q0[mid]))
    assert np.all(e_push[mid] > 0.2)
    assert total == pytest.approx(5 * 1.5) and per_push[0] == pytest.approx(total)
    assert after == 0.0


def _run(cfg: SimConfig, steps: int = 800):
    traj = []
    with SnakeSimulator(cfg) as sim:
        for k in range(steps // 20):
            if k == 10:
                sim.set_command(c_shape(0.4))
            sim.step(20)
            traj.append(np.concatenate(sim.joint_state() + (sim.link_positions().ravel(),)))
    return np.array(traj)


def test_same_config_gives_identical_trajectories():
    cfg = SimConfig(initial_joint_positions=c_shape(0.2), seed=7,
                    sea=SEAParams(effort_noise_std=0.02),
                    pushes=[Push(links=[5, 6], start=0.2, end=0.6, force=1.0)],
                    pegs=[Peg(-0.5, 0.12, 0.02)])
    a, b = _run(cfg), _run(cfg)
    assert np.array_equal(a, b)
    # And reset() really restarts.
    with SnakeSimulator(cfg) as sim:
        sim.step(300)
        sim.reset()
        sim2 = _run(cfg, 20)
        sim.step(20)
        assert np.array_equal(sim.joint_state()[0], sim2[0][:18])


def test_anisotropic_friction_allows_open_ground_progress():
    s = np.arange(9) * 2 * 0.064
    progress = {}
    for mode in ('isotropic', 'anisotropic'):
        with SnakeSimulator(SimConfig(snake=SnakeParams(friction_mode=mode))) as sim:
            start = sim.link_positions().mean(axis=0)
            for _ in range(250):
                cmd = np.zeros(18)
                cmd[0::2] = 0.7 * np.sin(2 * np.pi * 1.5 * s / 1.152 - 2 * np.pi * sim.time)
                sim.set_command(cmd)
                sim.step(10)
            progress[mode] = (sim.link_positions().mean(axis=0) - start)[0]
    # The wave asks 4.4 rad/s of the modules (no-load speed 3.24), so they lag it; the
    # strategy-3 stabiliser (Kd 1.5, docs/simulator.md) slows them further: 0.32 m in 2.5 s.
    assert progress['anisotropic'] > 0.25
    assert abs(progress['isotropic']) < 0.1


def test_pegs_block_the_body():
    # A peg just beside module 10: a world push into it must be stopped by the peg.
    peg = Peg(x=-0.576, y=0.06, radius=0.03)
    push = Push(links=[9], start=0.0, end=1.0, force=3.0, mode='world', direction=(0, 1, 0))
    with SnakeSimulator(SimConfig(pegs=[peg], pushes=[push])) as sim:
        sim.step(1000)
        y = sim.link_positions()[9, 1]
    assert y < 0.06 - 0.03 - 0.025 + 2e-3


def test_config_from_dict_and_push_parsing():
    cfg = config_from_dict({
        'physics_rate': 500.0,
        'sea': {'stiffness': 6.0},
        'snake': {'friction_mode': 'anisotropic'},
        'pushes': [{'links': 3, 'start': 1, 'end': 2, 'force': 1, 'mode': 'world',
                    'direction': [0, 0, -1]}],
        'pegs': [[0.1, 0.2, 0.03], {'x': 0.3, 'y': 0.0, 'radius': 0.02}],
    })
    assert cfg.physics_rate == 500.0 and cfg.sea.stiffness == 6.0
    assert cfg.snake.friction_mode == 'anisotropic'
    assert cfg.pushes[0].links == (3,) and cfg.pushes[0].scale(1.5) == 1.0
    assert cfg.pushes[0].scale(2.0) == 0.0
    assert cfg.pegs[1].radius == 0.02
    for bad in ({'sea': {'nope': 1}}, {'nope': 1}, {'pushes': [{'links': [1]}]},
                {'pushes': [{'links': [30], 'start': 0, 'end': 1, 'force': 1}]},
                {'initial_joint_positions': [0.0] * 3}, {'pegs': [[0, 0, -1]]}):
        with pytest.raises(ValueError):
            config_from_dict(bad)
    ramp = pushes_from_config([{'links': [1], 'start': 1, 'end': 2, 'force': 2, 'ramp': 0.5,
                                'line': 'principal', 'balance': True}])[0]
    assert ramp.line == 'principal' and ramp.balance and not cfg.pushes[0].balance
    with pytest.raises(ValueError):
        pushes_from_config([{'links': [1], 'start': 1, 'end': 2, 'force': 2, 'line': 'x'}])
    assert ramp.scale(1.25) == pytest.approx(0.5) and ramp.scale(1.9) == pytest.approx(0.2)


def test_bad_command_rejected_and_previous_kept(sim):
    sim.set_command(c_shape(0.1))
    with pytest.raises(ValueError):
        sim.set_command([np.nan] * 18)
    with pytest.raises(ValueError):
        sim.set_command([0.0] * 17)
    assert np.allclose(sim.sea.command, c_shape(0.1))


def test_balanced_forces_have_zero_net_force_and_moment():
    rng = np.random.default_rng(1)
    for n in (2, 3, 9):
        points = rng.normal(size=(n, 3))
        forces = rng.normal(size=(n, 3))
        out = SnakeSimulator._balanced(points, forces)
        d = points[:, :2] - points[:, :2].mean(axis=0)
        assert np.allclose(out[:, :2].sum(axis=0), 0.0, atol=1e-12)
        assert np.sum(d[:, 0] * out[:, 1] - d[:, 1] * out[:, 0]) == pytest.approx(0.0, abs=1e-12)
        assert np.array_equal(out[:, 2], forces[:, 2])


def _wave_push_run(**push_kw):
    q0 = np.zeros(18)
    q0[0::2] = 0.8 * np.sin(1.5 * np.linspace(0.0, 2 * np.pi, 9))
    crests = ([3, 4, 5], [9, 10, 11], [15, 16, 17])
    pushes = [Push(links=c, start=0.2, end=1.2, force=4.0, ramp=0.1, **push_kw) for c in crests]
    with SnakeSimulator(SimConfig(initial_joint_positions=q0, pushes=pushes, sea=SOFT)) as sim:
        head0 = sim.base_pose()[0]
        sim.step(1000)
        return q0, sim.joint_state()[0], np.linalg.norm(sim.base_pose()[0] - head0)


def test_balanced_principal_push_bends_without_shoving():
    _, _, slide = _wave_push_run()
    q0, q, slide_balanced = _wave_push_run(balance=True, line='principal')
    # Crest pushes of 4 N per module, ten times a module's friction, shove the whole snake
    # unless the hands balance each other.
    assert slide > 0.3
    assert slide_balanced < 0.1
    assert abs(q[8]) < abs(q0[8]) - 0.08  # the middle crest is flattened


def test_self_collision_keeps_a_tight_coil_from_interpenetrating():
    with SnakeSimulator(SimConfig(snake=SnakeParams(self_collision=True))) as sim:
        sim.set_command(c_shape(1.2))  # 1.7 turns in total: the tail would cross the head
        sim.step(2000)
        com = sim.link_positions()
    dist = np.linalg.norm(com[:, None] - com[None], axis=2)[np.triu_indices(19, 3)]
    assert dist.min() > 2 * SnakeParams().module_radius - 0.003


def _bend_run(pushes, steps=450):
    q0 = np.zeros(18)
    q0[0::2] = 0.8 * np.sin(1.5 * np.linspace(0.0, 2 * np.pi, 9))
    with SnakeSimulator(SimConfig(initial_joint_positions=q0, pushes=pushes, sea=SOFT)) as sim:
        head0 = sim.base_pose()[0]
        xy = sim.link_positions()[:, :2]
        sim.step(steps)
        return q0, xy, sim.joint_state()[0], np.linalg.norm(sim.base_pose()[0] - head0)


def test_a_bend_is_its_two_world_pushes_fixed_at_reset():
    crest, flanks = [9, 10, 11], [6, 14]
    timing = {'start': 0.1, 'end': 0.5, 'ramp': 0.1, 'balance': True}
    q0, xy, q, slide = _bend_run([Push(links=crest, flanks=flanks, force=4.0, mode='bend',
                                       **timing)])
    bend = np.s_[6:11:2]    # the in-plane joints between the flanks
    assert np.abs(q[bend]).sum() < np.abs(q0[bend]).sum() - 0.08   # the crest flattened
    assert slide < 0.02     # and the hands did not shove the body
    # The same hands written out: toward the principal axis of the pose at reset, along its
    # normal, on the crest; the other way on the flanks, sharing the crest's total force.
    masses = SnakeParams().body_masses
    d = xy - masses @ xy / masses.sum()
    _, vecs = np.linalg.eigh((d * masses[:, None]).T @ d)
    normal = np.array([-vecs[1, -1], vecs[0, -1]])
    toward = -np.sign(np.mean(d[crest] @ normal)) * normal
    world = [Push(links=crest, force=4.0, mode='world', direction=(*toward, 0.0), **timing),
             Push(links=flanks, force=4.0 * 3 / 2, mode='world', direction=(*-toward, 0.0),
                  **timing)]
    assert np.array_equal(_bend_run(world)[2], q)


def test_a_bend_needs_flanks_and_only_a_bend_has_them():
    with pytest.raises(ValueError, match='flanks'):
        Push(links=[9], start=0.0, end=1.0, force=1.0, mode='bend')
    with pytest.raises(ValueError, match='flanks'):
        pushes_from_config([{'links': [9], 'flanks': [6], 'start': 0, 'end': 1, 'force': 1}])
    with pytest.raises(ValueError, match='body indices'):
        SimConfig(pushes=[Push(links=[9], flanks=[19], start=0.0, end=1.0, force=1.0,
                               mode='bend')])
    # A straight body has no side to bend toward.
    with pytest.raises(ValueError, match='on the body axis'):
        SnakeSimulator(SimConfig(pushes=[Push(links=[9], flanks=[6, 12], start=0.0, end=1.0,
                                              force=1.0, mode='bend')]))
