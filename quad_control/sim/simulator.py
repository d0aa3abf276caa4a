"""The PyBullet simulator core: the Hummingbird in an SDF world, stepped at 1 ms (docs/ROS_API.md, Simulator).

One :meth:`QuadSimulator.step` takes a wrench command (total thrust u_T >= 0 and body torques tau^b, FRD, as
the controller publishes them on /hummingbird/command/wrenchNED), allocates it to rotor speeds
(:mod:`quad_control.sim.allocation`), lags the rotors (:mod:`quad_control.sim.motors`), and applies the wrench
the lagged rotors actually produce, plus the wind force, for one physics step.

PyBullet works in world ENU with the body frame FLU; :meth:`QuadSimulator.state` reports world NED / body
FRD. The UAV is one rigid body (the URDF's fixed rotor links merged into the base) whose mass and inertia are
set from the :class:`~quad_control.vehicle.VehicleModel`, so that the simulated body is exactly the model the
rest of the package reads. The net rotor wrench ``A (k_f w^2)`` is the sum of each rotor thrust acting at its
arm plus the drag torques; it is applied at the centre of mass in the world frame, rotated with the attitude at
the start of the step (two PyBullet calls per step). PyBullet's default damping is switched off.

With ``gui`` a window shows the flight: :mod:`quad_control.sim.viewer` mirrors the pose into a GUI client in
another process, so that rendering never stalls a step.

PyBullet integrates with semi-implicit Euler, whose position error under a constant acceleration a is
``a t dt_sub / 2``; ``substeps`` sub-steps per 1 ms step keep free fall within 0.5 mm after 1 s at 10 sub-steps
(the step is cheap: the external wrench is held over the sub-steps, as a zero-order hold of the command).
"""
import math
import os
from collections.abc import Sequence
from typing import Any

import numpy as np
import pybullet

from quad_control.sim.allocation import RotorAllocation
from quad_control.sim.motors import MotorModel
from quad_control.sim.viewer import GuiViewer, ViewerOptions
from quad_control.state import RigidBodyState
from quad_control.types import ArrayLike, FloatArray, Vector3, VectorLike
from quad_control.vehicle import GRAVITY, VehicleModel

RawState = tuple[Sequence[float], Sequence[float], Sequence[float], Sequence[float], Sequence[float]]
"""PyBullet's state as tuples of floats: position (3,), quaternion (4,), rotation (9,), velocity (3,), angular
velocity (3,) (see :meth:`QuadSimulator.raw_enu`)."""

_WORLD_FRAME = pybullet.WORLD_FRAME

DEFAULT_SUBSTEPS = 10
"""PyBullet sub-steps per physics step (see the module docstring)."""
PLANE_PAIR_OFF = 0.25
"""Gap [m] between the UAV's bounding sphere and a horizontal ground plane above which their collision pair is
switched off: Bullet tests a plane (its bounding box is infinite) against every shape of the UAV at each
sub-step, wherever the UAV is (about 15 us of a 1 ms step). No contact exists at that distance (Bullet keeps
contacts within 0.02 m), so the flight is the same; the pair is switched on again below
:data:`PLANE_PAIR_ON`, several steps before any contact can form."""
PLANE_PAIR_ON = 0.15
"""Gap [m] below which a switched-off plane pair is switched on again (see :data:`PLANE_PAIR_OFF`)."""
CONTACT_GAP = 0.1
"""Gap [m] between the UAV's bounding sphere and every static world body (a box's bounding box, a horizontal
plane's height) beyond which :meth:`QuadSimulator.contacts` answers "none" without asking Bullet: Bullet keeps
contact points within its 0.02 m breaking threshold only. The query is 3 us of a 1 ms step (one answer per step
for the collision monitor); the gap is computed again only once the UAV has moved by the clearance it had
beyond this gap, so in free flight a contact check costs one distance test."""


class QuadSimulator:
    """The quadrotor in a PyBullet world.

    Parameters
    ----------
    vehicle : VehicleModel
        The true vehicle (mass, inertia, rotors, motors).
    world : None | str
        None for empty space (no ground), or a world name in ``worlds/`` (``'arena'``) or a path to an SDF world.
    spawn_enu : (3,) world ENU position [m] of the bottom of the UAV's bounding box (z = 0: on the ground).
    wind_enu : (3,) constant force [N] in world ENU applied at the centre of mass every step (table 1.1).
    dt : physics step [s].
    gui : open a PyBullet GUI window that shows the flight (:mod:`quad_control.sim.viewer`: a process of its
        own mirroring the pose; the physics is the headless engine's either way, bit for bit).
    substeps : PyBullet sub-steps per step.
    viewer : how the GUI draws (rate, camera following the UAV, initial camera); None: the defaults.
    """

    def __init__(self, vehicle: VehicleModel, world: str | None = None,
                 spawn_enu: ArrayLike = (0.0, -9.0, 0.0), wind_enu: ArrayLike = (0.0, 0.0, 0.0), dt: float = 1e-3,
                 gui: bool = False, substeps: int = DEFAULT_SUBSTEPS, spawn_yaw: float = 0.0,
                 viewer: ViewerOptions | None = None) -> None:
        spawn = np.asarray(spawn_enu, dtype=float)
        if spawn.shape != (3,) or not np.all(np.isfinite(spawn)):
            raise ValueError(f'spawn must be 3 finite numbers [x, y, z] (world ENU, m), got {spawn_enu!r}')
        if not (np.isfinite(dt) and dt > 0) or int(substeps) < 1:
            raise ValueError(f'dt must be positive and substeps >= 1, got dt={dt!r}, substeps={substeps!r}')
        if not np.isfinite(spawn_yaw):
            raise ValueError(f'spawn_yaw must be a finite angle [rad], got {spawn_yaw!r}')
        self.spawn_yaw = float(spawn_yaw)
        self.vehicle = vehicle
        self.dt = float(dt)
        self.allocation = RotorAllocation(vehicle)
        self.motors = MotorModel(vehicle.time_constant_up, vehicle.time_constant_down, dt,
                                 vehicle.max_rotor_speed)
        self.wind_enu: Vector3 = np.zeros(3)
        self.set_wind(wind_enu)
        self.time = 0.0
        self.steps = 0
        self.saturated = False
        self._asleep = False
        if gui and not os.environ.get('DISPLAY'):
            # PyBullet's GUI ends the whole process when it cannot reach an X server: refuse first.
            raise RuntimeError('the PyBullet GUI needs an X display, and DISPLAY is not set')
        self.viewer: GuiViewer | None = None
        self._client = pybullet.connect(pybullet.DIRECT)
        if self._client < 0:
            raise RuntimeError('cannot start PyBullet DIRECT')
        try:
            self._setup(world, spawn, substeps)
            if gui:
                # Rendering in the physics client would stall every step: the window mirrors the pose instead.
                self.viewer = GuiViewer(world, self.vehicle.urdf_path,
                                        lambda: (self.time, self._position_enu, self._quaternion), viewer)
        except Exception:
            self.close()
            raise

    def _setup(self, world: str | None, spawn: Vector3, substeps: int) -> None:
        client = self._client
        pybullet.setGravity(0.0, 0.0, -GRAVITY, physicsClientId=client)
        pybullet.setPhysicsEngineParameter(fixedTimeStep=self.dt, numSubSteps=int(substeps),
                                           physicsClientId=client)
        self.world_bodies: dict[int, str] = {}
        self.ground_bodies: set[str] = set()
        # Horizontal ground planes: [body id, height (ENU z) [m], pair switched on] (see PLANE_PAIR_OFF).
        self._planes: list[list[Any]] = []
        # Static bodies' bounding boxes ((low, high) world ENU) and whether contacts() may skip its query.
        self._boxes: list[tuple[Sequence[float], Sequence[float]]] = []
        self._contacts_bounded = True
        if world is not None:
            # Imported here: the world loader is only needed with a world.
            from quad_control.world import parse_sdf, resolve_world, spawn_in_pybullet
            models = parse_sdf(resolve_world(world))
            self.world_bodies = spawn_in_pybullet(models, client)
            grounds = {m.name for m in models if m.shapes and all(s.kind == 'plane' for s in m.shapes)}
            self.ground_bodies = {name for name in self.world_bodies.values() if name in grounds}
            # spawn_in_pybullet creates one body per shape, in order.
            shapes = [shape for model in models for shape in model.shapes]
            for body, shape in zip(self.world_bodies, shapes, strict=True):
                if shape.kind == 'plane' and np.allclose(shape.rotation @ np.asarray(shape.size), (0.0, 0.0, 1.0)):
                    self._planes.append([body, float(shape.position[2]), True])
            self._boxes = [pybullet.getAABB(body, -1, physicsClientId=client)
                           for body, shape in zip(self.world_bodies, shapes, strict=True) if shape.kind != 'plane']
            # Contacts are known far from the world only when nothing moves but the UAV and every plane is a
            # horizontal ground (see CONTACT_GAP).
            self._contacts_bounded = (all(model.static for model in models)
                                      and sum(s.kind == 'plane' for s in shapes) == len(self._planes))
        self._uav = pybullet.loadURDF(self.vehicle.urdf_path, [0.0, 0.0, 0.0], useFixedBase=False,
                                      flags=pybullet.URDF_MERGE_FIXED_LINKS, physicsClientId=client)
        inertia = np.asarray(self.vehicle.inertia, dtype=float)
        if np.max(np.abs(inertia - np.diag(np.diag(inertia)))) > 1e-9:
            raise ValueError('the simulator needs an inertia that is diagonal in the body frame')
        # The friction anchor stops the solver's creep of a UAV resting on the ground (0.07 mm and 0.02 deg of yaw
        # in 10 s without it). The body frame FRD and FLU share their inertia diagonal (a rotation by pi about x).
        pybullet.changeDynamics(self._uav, -1, mass=self.vehicle.mass, localInertiaDiagonal=list(np.diag(inertia)),
                                linearDamping=0.0, angularDamping=0.0, frictionAnchor=1, physicsClientId=client)
        low_corner, high_corner = pybullet.getAABB(self._uav, -1, physicsClientId=client)
        low = low_corner[2]
        com = pybullet.getBasePositionAndOrientation(self._uav, physicsClientId=client)[0]
        self._com_above_bottom = com[2] - low
        # A sphere about the centre of mass holding the UAV's shapes in any attitude.
        self._radius = float(max(np.linalg.norm(np.subtract(corner, com)) for corner in (low_corner, high_corner)))
        self._spawn_com = spawn + np.array([0.0, 0.0, self._com_above_bottom])
        self.reset()

    # ------------------------------------------------------------------ control
    def reset(self, spawn_enu: ArrayLike | None = None, rotor_speeds: ArrayLike | None = None) -> None:
        """Put the UAV back at rest at the spawn point (or ``spawn_enu``, bottom of the UAV), level, heading
        ``spawn_yaw`` (ENU)."""
        if spawn_enu is not None:
            spawn = np.asarray(spawn_enu, dtype=float)
            if spawn.shape != (3,) or not np.all(np.isfinite(spawn)):
                raise ValueError(f'spawn must be 3 finite numbers [x, y, z] (world ENU, m), got {spawn_enu!r}')
            self._spawn_com = spawn + np.array([0.0, 0.0, self._com_above_bottom])
        half = 0.5 * self.spawn_yaw
        pybullet.resetBasePositionAndOrientation(self._uav, self._spawn_com.tolist(),
                                                 [0.0, 0.0, math.sin(half), math.cos(half)],
                                                 physicsClientId=self._client)
        pybullet.resetBaseVelocity(self._uav, [0.0, 0.0, 0.0], [0.0, 0.0, 0.0], physicsClientId=self._client)
        self.motors.reset(rotor_speeds)
        self.time = 0.0
        self.steps = 0
        self.saturated = False
        self._asleep = False
        self._read_state()
        self._clear_contact_bound()

    def settle(self, duration: float) -> None:
        """Let the UAV come to rest with its motors off for ``duration`` [s], then restart the clock at 0.

        A UAV spawned on the ground first sinks into its contact for a few steps: settling makes every flight
        start from the same resting state, whenever its trajectory arrives.
        """
        for _ in range(int(round(duration / self.dt))):
            self.step(0.0, (0.0, 0.0, 0.0))
        self.time = 0.0
        self.steps = 0
        # At rest: the body sleeps (its state is frozen) until the first non-zero command.
        self._asleep = self.speed < 1e-3 and not np.any(self.motors.speeds)

    def set_wind(self, wind_enu: ArrayLike) -> None:
        """Set the constant wind force (3,) [N], world ENU."""
        wind = np.asarray(wind_enu, dtype=float)
        if wind.shape != (3,) or not np.all(np.isfinite(wind)):
            raise ValueError(f'wind force must be 3 finite numbers (world ENU, N), got {wind_enu!r}')
        self.wind_enu = wind.copy()
        self._wind = wind.tolist()

    def set_rotor_speeds(self, speeds: ArrayLike) -> None:
        """Set the rotor speeds (4,) [rad/s] directly, e.g. to start a test in hover."""
        self.motors.reset(speeds)

    @property
    def rotor_speeds(self) -> FloatArray:
        """Current (lagged) rotor speeds (4,) [rad/s], in the vehicle's rotor order."""
        return self.motors.speeds

    def step(self, thrust: float, torque_frd: VectorLike) -> None:
        """Advance one physics step under a wrench command.

        Parameters
        ----------
        thrust : total thrust u_T [N] (>= 0; values outside the rotors' range are clipped, see ``saturated``).
        torque_frd : (3,) body torque tau^b, body FRD [N m].

        Raises ValueError (before touching the state) when the command is not finite. The hot path uses plain
        floats: numpy's per-call overhead on 3- and 4-element arrays would cost more than PyBullet's step.
        """
        if len(torque_frd) != 3:
            raise ValueError(f'torque must have 3 components (body FRD, N m), got {torque_frd!r}')
        tx, ty, tz = torque_frd
        if self._asleep:
            if thrust == 0.0 and tx == 0.0 and ty == 0.0 and tz == 0.0:
                # Settled on the ground with the motors off: the contact solver would only add round-off
                # (1e-13 m per step), which would make a flight depend on when its first command came.
                self.steps += 1
                self.time = self.steps * self.dt
                return
            self._asleep = False
        commanded, self.saturated = self.allocation.speeds(float(thrust), float(tx), float(ty), float(tz))
        thrust_now, tx, ty, tz = self.allocation.speeds_to_wrench_list(self.motors.step(commanded))
        # Body FLU -> world ENU (row-major 3x3); the thrust is along body +z_FLU, FRD -> FLU flips y and z.
        r = self._rotation_enu
        ty, tz = -ty, -tz
        wind = self._wind
        force = (r[2] * thrust_now + wind[0], r[5] * thrust_now + wind[1], r[8] * thrust_now + wind[2])
        torque = (r[0] * tx + r[1] * ty + r[2] * tz, r[3] * tx + r[4] * ty + r[5] * tz,
                  r[6] * tx + r[7] * ty + r[8] * tz)
        client, uav = self._client, self._uav
        if self._planes:
            self._switch_plane_pairs()
        # The client id is passed by position on the per-step calls: PyBullet's keyword parsing costs about
        # 0.1 us per call (bench/README.md, bench_campaign.py).
        pybullet.applyExternalForce(uav, -1, force, self._position_enu, _WORLD_FRAME, client)
        pybullet.applyExternalTorque(uav, -1, torque, _WORLD_FRAME, client)
        pybullet.stepSimulation(client)
        self.steps += 1
        self.time = self.steps * self.dt
        self._read_state()

    def _switch_plane_pairs(self) -> None:
        """Switch the UAV's collision pair with each ground plane off far above it, on near it
        (:data:`PLANE_PAIR_OFF`)."""
        bottom = self._position_enu[2] - self._radius
        for plane in self._planes:
            body, height, on = plane
            gap = bottom - height
            if on and gap > PLANE_PAIR_OFF or not on and gap < PLANE_PAIR_ON:
                plane[2] = not on
                pybullet.setCollisionFilterPair(self._uav, body, -1, -1, int(not on), physicsClientId=self._client)

    def _read_state(self) -> None:
        client, uav = self._client, self._uav
        self._position_enu, self._quaternion = pybullet.getBasePositionAndOrientation(uav, client)
        self._velocity_enu, self._omega_world = pybullet.getBaseVelocity(uav, client)
        self._rotation_enu = pybullet.getMatrixFromQuaternion(self._quaternion)

    # ------------------------------------------------------------------ state
    def state_enu(self) -> RigidBodyState:
        """The state in world ENU with the body frame FLU (a new :class:`RigidBodyState`), as PyBullet has it."""
        rotation = np.reshape(self._rotation_enu, (3, 3))
        return RigidBodyState(position=np.array(self._position_enu), velocity=np.array(self._velocity_enu),
                              rotation=rotation, angular_velocity=rotation.T @ np.array(self._omega_world))

    def state(self) -> RigidBodyState:
        """The state in world NED with the body frame FRD (a new :class:`RigidBodyState`): the controllers'."""
        return self.state_enu().to_ned()

    def raw_enu(self) -> RawState:
        """PyBullet's state after the last step, as tuples of floats (the nodes' fast path).

        Returns ``(position (3,) world ENU [m], quaternion (x, y, z, w) body FLU -> world ENU, rotation (9,)
        row-major, velocity (3,) world ENU [m/s], angular velocity (3,) world ENU [rad/s])``.
        """
        return self._position_enu, self._quaternion, self._rotation_enu, self._velocity_enu, self._omega_world

    @property
    def speed(self) -> float:
        """Norm of the linear velocity [m/s]."""
        vx, vy, vz = self._velocity_enu
        return (vx * vx + vy * vy + vz * vz) ** 0.5

    def add_ground_plane(self, name: str = 'ground_plane') -> None:
        """Add an infinite static ground plane z = 0 (ENU), e.g. when the requested world cannot be loaded."""
        shape = pybullet.createCollisionShape(pybullet.GEOM_PLANE, physicsClientId=self._client)
        body = pybullet.createMultiBody(baseMass=0.0, baseCollisionShapeIndex=shape, physicsClientId=self._client)
        self.world_bodies[body] = name
        self.ground_bodies.add(name)
        self._planes.append([body, 0.0, True])
        self._clear_contact_bound()
        if self.viewer is not None:
            self.viewer.add_ground_plane()

    def body_below(self, depth: float = 1000.0) -> str | None:
        """Name of the first world body straight below the UAV's spawn point (a ray ``depth`` [m] down from
        the bottom of the UAV, which it skips), or None when nothing is there: the UAV would fall forever."""
        x, y, z = (float(v) for v in self._spawn_com - np.array([0.0, 0.0, self._com_above_bottom]))
        start = z + 1e-3
        for _ in range(8):  # the UAV's own shapes are skipped one hit at a time
            body, _, fraction, point, _ = pybullet.rayTest([x, y, start], [x, y, z - depth],
                                                           physicsClientId=self._client)[0]
            if body < 0:
                return None
            if body != self._uav:
                return self.world_bodies.get(body, f'body_{body}')
            start = point[2] - 1e-6
        return None

    def contacts(self) -> list[str]:
        """Sorted names of the world models the UAV touches after the last step."""
        if self._far_from_world():
            return []
        points = pybullet.getContactPoints(bodyA=self._uav, physicsClientId=self._client)
        return sorted({self.world_bodies.get(point[2], f'body_{point[2]}') for point in points})

    def _clear_contact_bound(self) -> None:
        """Forget the clearance known (after a move of the UAV or a new body)."""
        self._contact_anchor = self._position_enu
        self._contact_budget = -1.0

    def _far_from_world(self) -> bool:
        """True when the UAV's bounding sphere is beyond :data:`CONTACT_GAP` of every static world body."""
        if not self._contacts_bounded:
            return False
        x, y, z = self._position_enu
        ax, ay, az = self._contact_anchor
        dx, dy, dz = x - ax, y - ay, z - az
        if dx * dx + dy * dy + dz * dz < self._contact_budget:
            return True
        clearance = self._clearance()
        if clearance <= CONTACT_GAP:
            self._contact_budget = -1.0
            return False
        # Until the UAV has moved by (clearance - CONTACT_GAP), no body can come within CONTACT_GAP of it.
        self._contact_anchor = self._position_enu
        self._contact_budget = (clearance - CONTACT_GAP) ** 2
        return True

    def _clearance(self) -> float:
        """Distance [m] from the UAV's bounding sphere to the nearest static world body (its bounding box; a
        horizontal plane's height); negative when they overlap, infinite in empty space."""
        x, y, z = self._position_enu
        nearest = math.inf
        for plane in self._planes:
            nearest = min(nearest, z - plane[1])
        for low, high in self._boxes:
            gx = max(low[0] - x, 0.0, x - high[0])
            gy = max(low[1] - y, 0.0, y - high[1])
            gz = max(low[2] - z, 0.0, z - high[2])
            nearest = min(nearest, math.sqrt(gx * gx + gy * gy + gz * gz))
        return nearest - self._radius

    def close(self) -> None:
        """Close the GUI, disconnect from PyBullet (idempotent)."""
        viewer = getattr(self, 'viewer', None)
        if viewer is not None:
            self.viewer = None
            viewer.close()
        if getattr(self, '_client', -1) >= 0:
            try:
                pybullet.disconnect(physicsClientId=self._client)
            except pybullet.error:
                pass
            self._client = -1

    def __enter__(self) -> 'QuadSimulator':
        return self

    def __exit__(self, *exc: Any) -> None:
        self.close()
