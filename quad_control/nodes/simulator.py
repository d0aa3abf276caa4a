"""The Simulator node: the Hummingbird in PyBullet, stepped at 1 ms (replaces Gazebo, RotorS, the ned_plugin and
the WindPlugin; docs/ROS_API.md lists its topics and parameters).

Publishes the state after every step (:mod:`quad_control.ros.sim_outputs`), subscribes
/hummingbird/command/wrenchNED (geometry_msgs/Wrench: force.z = u_T, torque = tau^b FRD) and flies the
commands of the one controller it paired with (:mod:`quad_control.sim.commands`), in lockstep
(:mod:`quad_control.sim.stepping`): each step waits, at most ``~lockstep_timeout`` wall seconds, for the
command answering the last odometry. A controller silent or sending bad commands for
``~controller_lost_time`` of simulated time is declared lost: the simulator's own failsafe descends and stops
the motors (:mod:`quad_control.sim.failsafe`). Faults are published on /hummingbird/fault.

Refused at start, with one FATAL line and exit status 1: a bad parameter (its name), an unknown or malformed
world (the file and the problem), bad wind parameters, a GUI without a display, and a world with nothing under
the spawn point (unless ``~ground`` adds a plane).
"""
import functools
import gc
import os
import threading
import time

import rospy
from geometry_msgs.msg import Wrench
from rosgraph.names import ns_join

from quad_control.ground import wind_warning
from quad_control.ros import topics
from quad_control.ros.wire.clock import drop_clock
from quad_control.ros.graph import GraphProbe
from quad_control.ros.lidar_output import LidarOutput
from quad_control.ros.node import NodeError
from quad_control.ros.params import ParameterError, load_config
from quad_control.ros.sim_outputs import SimulatorOutputs
from quad_control.sim.collisions import CollisionMonitor
from quad_control.sim.commands import CommandLimits, CommandPairing, Fault, Source, fault_text
from quad_control.sim.failsafe import MOTORS_OFF, FailsafeDescent
from quad_control.sim.lockstep import LockstepGate
from quad_control.sim.pacing import Pacer
from quad_control.sim.render import ChaseCamera
from quad_control.sim.settings import SimulatorConfig
from quad_control.sim.simulator import QuadSimulator
from quad_control.sim.stepping import Mode, SteppingRunner
from quad_control.sim.viewer import ViewerOptions
from quad_control.sim.wind import WindConfig, WindConfigError
from quad_control.vehicle import load_vehicle
from quad_control.world import WorldError


def read_config():
    """The node's :class:`SimulatorConfig` and the wind force (3,) world ENU [N]; NodeError naming the bad one."""
    try:
        config = load_config(SimulatorConfig).validate()
        wind = load_config(WindConfig, namespace=topics.WIND_NAMESPACE).force_enu()
    except (ParameterError, WindConfigError, ValueError) as err:
        raise NodeError(f'{err}; nothing is simulated') from None
    if config.gui and not os.environ.get('DISPLAY'):
        raise NodeError('parameter gui is true, but there is no X display (DISPLAY is not set)')
    return config, wind


def make_simulator(cfg, wind):
    """The simulator core on the configured world, refused when nothing is under the spawn point."""
    try:
        viewer = ViewerOptions(cfg.gui_rate, cfg.gui_follow, ChaseCamera(*cfg.gui_camera))
        sim = QuadSimulator(load_vehicle(), world=cfg.world, spawn_enu=cfg.spawn, wind_enu=wind, dt=cfg.dt,
                            gui=cfg.gui, substeps=cfg.substeps, spawn_yaw=cfg.spawn_yaw, viewer=viewer)
    except (WorldError, ValueError, RuntimeError) as err:
        raise NodeError(f'world {cfg.world!r}: {err}') from None
    if cfg.ground:
        sim.add_ground_plane()
    if sim.body_below() is None:
        sim.close()
        raise NodeError(f'world {cfg.world!r} has nothing under the spawn point {cfg.spawn} (ENU): the UAV would '
                        f'fall forever; add a ground to the world or set the parameter ground to true')
    if sim.ground_bodies and cfg.spawn[2] <= 1e-3 and cfg.settle_time > 0:
        sim.settle(cfg.settle_time)
    return sim


class SimulatorNode:
    """Owns the simulator core, the ROS interfaces and the stepping runner (``options``: unused, no options)."""

    def __init__(self, options=None):
        self.config, wind = read_config()
        cfg = self.config
        self.sim = make_simulator(cfg, wind)
        vehicle = self.sim.vehicle
        self.exit_status = 0
        self.pacer = Pacer(cfg.rtf)
        self.collisions = CollisionMonitor(self.sim.ground_bodies, impact_speed=cfg.impact_speed)
        self.limits = CommandLimits.from_allocation(self.sim.allocation.matrix, self.sim.allocation.max_rotor_thrust)
        self.failsafe = FailsafeDescent(vehicle.mass, vehicle.inertia, descent_speed=cfg.failsafe_descent_speed)
        # This node is the clock: reading its own 1 kHz /clock back would only cost CPU.
        self.out = SimulatorOutputs(int(round(cfg.dt * 1e9)), max(1, int(round(1.0 / (cfg.tf_rate * cfg.dt)))),
                                    max(1, int(round(1.0 / (cfg.clock_rate * cfg.dt)))), drop_clock())
        self.pairing = CommandPairing(self.out.odometry_readers)
        # The LIDAR (~lidar): this thread records the pose after each published odometry, a process casts.
        self.lidar = LidarOutput.create(cfg, self.sim, self.out, self._lidar_fault)
        self.runner = SteppingRunner(
            LockstepGate(cfg.lockstep_timeout, initial=MOTORS_OFF), step=self._step,
            publish=self._publish if self.lidar else functools.partial(self.out.publish, self.sim, self.collisions),
            connected=self._controller_connected,
            is_shutdown=rospy.is_shutdown, failsafe=self._failsafe_command, on_fault=self._fault,
            lockstep=cfg.lockstep, lost_steps=max(1, int(round(cfg.controller_lost_time / cfg.dt))), dt=cfg.dt)
        self.command_sub = rospy.Subscriber(topics.WRENCH_NED, Wrench, self._on_command, queue_size=10,
                                            tcp_nodelay=True)
        self._thread = None
        self._closed = False
        self._close_lock = threading.Lock()
        rospy.loginfo('Simulator: world %s, UAV at %s (ENU), yaw %.3f rad (ENU), wind %s N, rtf %g, lockstep %s, '
                      'controller lost after %g s', cfg.world, cfg.spawn, cfg.spawn_yaw, wind.tolist(), cfg.rtf,
                      cfg.lockstep, cfg.controller_lost_time)
        warning = wind_warning(vehicle, wind) if len(vehicle.feet) else None  # the controllers refuse no feet
        if warning is not None:
            rospy.logwarn('Simulator: %s', warning)

    # ----------------------------------------------------------------- callbacks of the runner
    def _step(self, command):
        thrust, torque = command
        self.sim.step(thrust, torque)
        self.pacer.pace(self.sim.time)

    def _publish(self):
        self.out.publish(self.sim, self.collisions)
        self.lidar.step()

    def _failsafe_command(self):
        return self.failsafe.command(self.sim.state(), bool(self.sim.contacts()))

    def _controller_connected(self):
        """A controller both publishes commands and reads the odometry."""
        return self.command_sub.get_num_connections() > 0 and self.out.odom_ned_pub.get_num_connections() > 0

    def _fault(self, fault, detail):
        if self.runner.mode is Mode.STOPPED or rospy.is_shutdown():
            return
        if fault is not Fault.FOREIGN_COMMAND:
            detail = f'controller {self.pairing.paired}: {detail}'
        self.out.publish_fault(fault_text(fault, detail))

    def _lidar_fault(self, text):
        if not rospy.is_shutdown():
            self.out.publish_fault(fault_text(Fault.LIDAR_FAILED, text))

    def _on_command(self, msg):
        callerid = msg._connection_header.get('callerid', '?')
        source, first = self.pairing.classify(callerid)
        if source is Source.PAIRED:
            if first:
                rospy.loginfo('Simulator: flying the commands of %s', callerid)
            command = (msg.force.z, (msg.torque.x, msg.torque.y, msg.torque.z))
            self.runner.on_command(command, self.limits.problem(*command))
        elif first and source is Source.FOREIGN:
            self._fault(Fault.FOREIGN_COMMAND, f'commands from {callerid} on {topics.WRENCH_NED} ignored: the '
                                               f'simulator flies those of {self.pairing.paired}')
        elif first:
            rospy.logwarn('Simulator: commands from %s ignored: it does not read %s, so it is not a controller',
                          callerid, topics.ODOMETRY_NED)

    # ----------------------------------------------------------------- start-up and stepping
    def _stopping(self):
        return rospy.is_shutdown() or self.runner.mode is Mode.STOPPED

    def _wait_for_controller(self):
        """Hold t = 0 until a command publisher and an odometry subscriber are connected."""
        rospy.loginfo('Simulator: waiting for a controller on %s', topics.WRENCH_NED)
        while not self._stopping():
            if self._controller_connected():
                rospy.loginfo('Simulator: controller connected, starting')
                return
            time.sleep(0.01)

    def _wait_for_nodes(self, poll=0.05, report=5.0):
        """Hold t = 0 until every node of ``~wait_for_nodes`` receives all the topics it subscribes to (an
        observer that connects late would miss the flight's first messages; see quad_control.ros.graph)."""
        cfg = self.config
        nodes = [ns_join(rospy.get_namespace(), n) for n in cfg.wait_for_nodes]
        probe = GraphProbe(rospy.get_name(), nodes, required=[self.out.odom_ned_pub.resolved_name],
                           served=self.out.served)
        rospy.loginfo('Simulator: waiting for %s to receive their topics', ', '.join(nodes))
        start = last_report = time.monotonic()
        while not self._stopping():
            missing = probe.missing()
            if not missing:
                rospy.loginfo('Simulator: %s listening after %.2f s', ', '.join(nodes), time.monotonic() - start)
                return
            now = time.monotonic()
            if now - start > cfg.wait_for_nodes_timeout:
                rospy.logwarn('Simulator: starting without waiting any longer (wait_for_nodes_timeout %.0f s): %s',
                              cfg.wait_for_nodes_timeout, '; '.join(missing))
                return
            if now - last_report > report:
                last_report = now
                rospy.logwarn('Simulator: still holding t = 0: %s', '; '.join(missing))
            time.sleep(poll)

    def _stepping(self):
        cfg, runner = self.config, self.runner
        if cfg.wait_for_nodes:
            self._wait_for_nodes()
        answered = False
        if cfg.wait_for_controller:
            self._wait_for_controller()
            if cfg.lockstep:
                answered = runner.handshake()
        self.pacer.restart(self.sim.time)
        runner.start(answered)
        runner.run()

    def _stepping_thread(self):
        try:
            self._stepping()
        except Exception as err:  # a fault of the simulation itself: end the node, loudly
            rospy.logfatal('Simulator: stepping failed at t = %.3f s: %s: %s', self.sim.time, type(err).__name__,
                           err)
            self.exit_status = 1
            rospy.signal_shutdown(f'stepping failed: {err}')

    def spin(self):
        """Step in a thread of its own until shutdown: rospy's signal handler runs its shutdown hook in the main
        thread, which must not be the one holding the step lock."""
        # Everything allocated so far lives as long as the node: keep it out of the collector's full passes,
        # whose pauses would otherwise stall the lockstep now and then.
        gc.freeze()
        self._thread = threading.Thread(target=self._stepping_thread, name='stepping', daemon=True)
        self._thread.start()
        while self._thread.is_alive() and not rospy.is_shutdown():
            self._thread.join(0.2)
        self.shutdown()

    def shutdown(self):
        """Stop stepping (waits for the step in progress), report, release PyBullet; idempotent."""
        with self._close_lock:
            if self._closed:
                return
            self._closed = True
        self.runner.stop()
        if self._thread is not None and self._thread is not threading.current_thread():
            self._thread.join(2.0)
        self.command_sub.unregister()
        sim, runner, gate = self.sim, self.runner, self.runner.gate
        self.out.sync_rostime()
        rospy.loginfo('Simulator: stopped at t = %.3f s after %d steps (%d missed lockstep deadlines, late answers '
                      'up to %.3f s after them; %d bad commands; %d collisions)', sim.time, sim.steps, gate.missed,
                      gate.max_lateness, runner.bad_commands, self.collisions.count)
        if self.lidar:
            self.lidar.close()
            rospy.loginfo('Simulator: %s', self.lidar.report())
        sim.close()
