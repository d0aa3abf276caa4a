"""closed_loop.fly's log (preallocated columns, one row per step) holds exactly what each step saw and sent,
and the run ends SETTLED_STEPS steps after the motors went off."""
import numpy as np

from quad_control.control.closed_loop import SETTLED_STEPS, fly_hop
from quad_control.control.config import controller_model, mission_config
from quad_control.control.flight import Phase
from quad_control.control.passivity import PController
from quad_control.control.tick import ControlTick
from quad_control.sim.simulator import QuadSimulator
from quad_control.vehicle import load_vehicle


def test_the_log_is_what_each_step_saw_and_sent(monkeypatch):
    seen = []
    step = ControlTick.step

    def recorded(self, state, t, wall=None):
        out = step(self, state, t, wall)
        ref = out.reference
        seen.append((t, state.position.copy(), state.euler[2], None if ref is None else ref.position.copy(),
                     None if ref is None else ref.yaw, out.thrust, tuple(out.torque), out.phase))
        return out

    monkeypatch.setattr(ControlTick, 'step', recorded)
    truth = load_vehicle()
    cfg = mission_config('passivity')
    law = PController(cfg, controller_model(cfg, vehicle=truth))
    with QuadSimulator(truth, world='arena', spawn_enu=(0.0, -9.0, 0.0)) as sim:
        log, _, _ = fly_hop(sim, law, cfg)
    n = len(seen)
    assert len(log.time) == len(log.phase) == n > 5000
    for column in (log.position, log.desired_position, log.torque):
        assert column.shape == (n, 3)
    np.testing.assert_array_equal(log.time, [s[0] for s in seen])
    np.testing.assert_array_equal(log.position, [s[1] for s in seen])
    np.testing.assert_array_equal(log.yaw, [s[2] for s in seen])
    tracked = np.array([s[3] is not None for s in seen])
    np.testing.assert_array_equal(log.desired_position[tracked], [s[3] for s in seen if s[3] is not None])
    np.testing.assert_array_equal(log.desired_yaw[tracked], [s[4] for s in seen if s[3] is not None])
    assert np.isnan(log.desired_position[~tracked]).all() and np.isnan(log.desired_yaw[~tracked]).all()
    assert (log.compute_time[~tracked] == 0.0).all() and (log.compute_time[tracked] > 0.0).all()
    np.testing.assert_array_equal(log.thrust, [s[5] for s in seen])
    np.testing.assert_array_equal(log.torque, [s[6] for s in seen])
    assert log.phase == [s[7] for s in seen]
    # Landed and switched off: the run ends once the motors have been off for SETTLED_STEPS steps, well before
    # the trajectory's duration plus fly_hop's 8 s margin.
    assert all(p is Phase.MOTORS_OFF for p in log.phase[-SETTLED_STEPS:])
    assert log.phase[-SETTLED_STEPS - 1] is not Phase.MOTORS_OFF
