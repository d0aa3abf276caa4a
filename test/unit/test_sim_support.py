"""Collision onsets, wall-clock pacing, the lockstep gate, wind and the node's configuration."""
import threading
import time

import numpy as np
import pytest

from quad_control.sim.collisions import CollisionMonitor
from quad_control.sim.lockstep import LockstepGate
from quad_control.sim.pacing import Pacer, Pacing
from quad_control.sim.settings import SimulatorConfig
from quad_control.sim.wind import WindConfig, WindConfigError


def test_landing_and_resting_on_the_ground_are_not_collisions():
    monitor = CollisionMonitor({'ground_plane'}, impact_speed=1.0)
    assert monitor.update(0.000, [], 0.3) == []
    assert monitor.update(0.001, ['ground_plane'], 0.0) == []
    assert monitor.update(0.002, ['ground_plane'], 0.0) == []
    assert monitor.count == 0


def test_fast_ground_impact_and_any_wall_contact_are_collisions_once():
    monitor = CollisionMonitor({'ground_plane'}, impact_speed=1.0, release_time=0.05)
    monitor.update(0.000, [], 3.0)
    assert monitor.update(0.001, ['ground_plane'], 0.5) == ['ground_plane']
    assert monitor.update(0.002, ['ground_plane', 'wall_east'], 0.5) == ['wall_east']
    # Contact flicker shorter than the release time is the same collision; a later contact is a new one.
    assert monitor.update(0.010, ['wall_east'], 0.5) == []
    assert monitor.update(0.200, ['wall_east'], 0.5) == ['wall_east']
    assert monitor.count == 3


def test_pacer_keeps_simulated_time_to_the_wall_clock():
    now = [100.0]
    slept = []

    def sleep(seconds):
        slept.append(seconds)
        now[0] += seconds

    pacer = Pacer(0.5, clock=lambda: now[0], sleep=sleep)
    assert pacer.mode is Pacing.REAL_TIME
    pacer.restart(0.0)
    for k in range(1, 11):
        now[0] += 0.0005  # half a millisecond of work per step
        pacer.pace(k * 1e-3)
    # rtf 0.5: 10 ms of simulated time take 20 ms of wall time.
    assert now[0] - 100.0 == pytest.approx(0.020)
    assert sum(slept) == pytest.approx(0.015)


def test_pacer_restarts_after_a_long_stall_and_rtf_zero_never_sleeps():
    now = [0.0]
    pacer = Pacer(1.0, clock=lambda: now[0], sleep=lambda s: pytest.fail('must not sleep'), max_lag=0.1)
    pacer.restart(0.0)
    now[0] = 5.0  # stalled for 5 s while simulating 1 ms
    assert pacer.pace(0.001) == 0.0
    fast = Pacer(0.0, sleep=lambda s: pytest.fail('must not sleep'))
    assert fast.mode is Pacing.AS_FAST_AS_POSSIBLE and fast.pace(10.0) == 0.0
    with pytest.raises(ValueError, match='rtf'):
        Pacer(-1.0)


def test_lockstep_gate_gives_the_step_to_the_answer():
    gate = LockstepGate(timeout=1.0, initial='off')
    assert gate.deliver('stray') is False  # nothing armed: not an answer
    gate.arm()
    assert gate.deliver('answer') is True
    assert gate.deliver('second') is False  # only the first command after the odometry answers it
    assert gate.command == 'second'
    assert gate.expire(poll=0.01) is False and gate.missed == 0
    # A handshake waits for the answer itself: one from another thread ends the wait early.
    gate.arm()
    threading.Timer(0.01, gate.deliver, args=('late enough',)).start()
    start = time.monotonic()
    assert gate.answered(0.5) is True
    assert time.monotonic() - start < 0.4 and gate.missed == 0
    gate.arm()
    assert gate.answered(0.01) is False and gate.missed == 0  # unanswered, not counted, disarmed
    assert gate.deliver('stray') is False


def test_lockstep_gate_expires_once_with_the_last_command_and_counts_it():
    now = [0.0]
    gate = LockstepGate(timeout=0.05, initial='off', clock=lambda: now[0])
    gate.deliver('hover')
    gate.arm()

    def late_clock():
        now[0] += 0.03
        return now[0]

    gate._clock = late_clock
    assert gate.expire(poll=1.0) is True
    assert gate.missed == 1 and gate.command == 'hover'
    assert gate.deliver('late hover') is False  # 30 ms after the deadline, by the clock above
    assert gate.max_lateness == pytest.approx(0.03)
    assert gate.command == 'late hover'
    assert gate.expire(poll=0.0) is False  # the step was claimed by the first expire
    with pytest.raises(ValueError, match='lockstep_timeout'):
        LockstepGate(0.0)


def test_lockstep_gate_poll_ends_before_the_deadline_and_disarm_claims_the_step():
    gate = LockstepGate(timeout=10.0)
    gate.arm()
    assert gate.expire(poll=0.01) is False and gate.missed == 0
    assert gate.disarm() is True and gate.disarm() is False
    assert gate.deliver('after') is False


def test_wind_force_follows_table_1_1():
    assert np.all(WindConfig(fx=1.0).force_enu() == 0.0)  # disabled by default
    np.testing.assert_array_equal(WindConfig(enabled=True, fx=1.0, fz=-0.5, model='hummingbird',
                                             link='base_link').force_enu(), [1.0, 0.0, -0.5])
    with pytest.raises(WindConfigError, match='wind/model'):
        WindConfig(enabled=True, fx=1.0, model='firefly').force_enu()
    with pytest.raises(WindConfigError, match='wind/link'):
        WindConfig(enabled=True, fx=1.0, link='rotor_9').force_enu()
    with pytest.raises(WindConfigError, match='finite'):
        WindConfig(enabled=True, fx=float('nan')).force_enu()


def test_simulator_config_defaults_and_validation():
    config = SimulatorConfig().validate()
    assert (config.world, config.spawn, config.gui, config.rtf, config.lockstep) == \
        ('arena', [0.0, -9.0, 0.0], False, 1.0, True)
    with pytest.raises(ValueError, match='spawn'):
        SimulatorConfig(spawn=[0.0, 1.0]).validate()
    with pytest.raises(ValueError, match='tf_rate'):
        SimulatorConfig(tf_rate=0.0).validate()
    with pytest.raises(ValueError, match='clock_rate'):
        SimulatorConfig(clock_rate=-5.0).validate()
    with pytest.raises(ValueError, match='rtf'):
        SimulatorConfig(rtf=-1.0).validate()
    with pytest.raises(ValueError, match='wait_for_nodes'):
        SimulatorConfig(wait_for_nodes='mission_monitor').validate()
    with pytest.raises(ValueError, match='wait_for_nodes'):
        SimulatorConfig(wait_for_nodes=['mission_monitor', '']).validate()
    with pytest.raises(ValueError, match='wait_for_nodes_timeout'):
        SimulatorConfig(wait_for_nodes_timeout=0.0).validate()


def test_simulator_config_refuses_each_bad_fault_parameter():
    config = SimulatorConfig().validate()
    assert (config.controller_lost_time, config.failsafe_descent_speed, config.ground) == (0.25, 0.3, False)
    with pytest.raises(ValueError, match='parameter spawn must be'):
        SimulatorConfig(spawn='abc').validate()
    with pytest.raises(ValueError, match='parameter controller_lost_time must be > 0'):
        SimulatorConfig(controller_lost_time=0.0).validate()
    with pytest.raises(ValueError, match='parameter failsafe_descent_speed'):
        SimulatorConfig(failsafe_descent_speed=5.0).validate()
