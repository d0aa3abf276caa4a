"""The vehicle model: one source of truth for the physical parameters of the UAV.

Masses, inertias and rotor positions are parsed from the URDF (``worlds/hummingbird/hummingbird.urdf``); the
rotor and motor constants from ``config/hummingbird.yaml``. The simulator uses the model as it is; the
controllers use :meth:`VehicleModel.scaled` (the mission's model is 10% under the truth, docs/ROS_API.md, Controllers).
"""
import dataclasses
import os
import xml.etree.ElementTree as ET
from dataclasses import dataclass

import numpy as np
import yaml

from quad_control import PACKAGE_DIR
from quad_control.frames import flu_to_frd
from quad_control.types import FloatArray, Matrix3, Points, Vector3

LinkInertia = tuple[float, Vector3, Matrix3]
"""A link's ``(mass [kg], centre of mass (3,) [m], inertia (3, 3) about it [kg m^2])``."""

DEFAULT_CONFIG = os.path.join(PACKAGE_DIR, 'config', 'hummingbird.yaml')
GRAVITY = 9.81
"""Gravitational acceleration [m/s^2] used by the simulator and the controllers alike."""


class VehicleModelError(ValueError):
    """The URDF or the vehicle YAML is missing a field or holds a bad value."""


@dataclass(frozen=True)
class VehicleModel:
    """Physical parameters of a "+" quadrotor.

    Attributes
    ----------
    mass : total mass, rotors included [kg].
    inertia : (3, 3) inertia about the centre of mass in body FRD, rotors included [kg m^2].
    body_mass : mass of the base link alone [kg].
    body_inertia : (3, 3) inertia of the base link alone, body FRD [kg m^2].
    rotor_positions : (4, 3) rotor hub positions relative to the centre of mass, body FRD [m].
    rotor_directions : (4,) +1 for a rotor spinning counter-clockwise seen from above, -1 clockwise.
    rotor_links : names of the rotor links in the URDF, in the order of the rows above.
    motor_constant : k_f, thrust = k_f w^2 [N s^2/rad^2].
    moment_constant : drag torque = moment_constant * thrust [m].
    max_rotor_speed : upper rotor-speed limit [rad/s] (the lower one is 0).
    time_constant_up, time_constant_down : first-order motor lag [s].
    urdf_path : the URDF the model was read from.
    rotor_radii : (4,) radius of each rotor disc (the largest cylinder of its link's geometry in the URDF) [m].
    rotor_half_thickness : (4,) half the length of that cylinder [m] (the disc is centred on the hub).
    feet : (n, 3) centres of the base link's collision spheres (the landing feet) relative to the centre of
        mass, body FRD [m]; ``foot_radii`` (n,) their radii [m]. :mod:`quad_control.ground` reads them with
        the rotor discs: the tilt up to which the vehicle stands on its feet, not on a rotor.
    lateral_friction : the base link's ``<contact><lateral_friction>`` in the URDF (PyBullet multiplies it by
        the floor's coefficient, 0.5 for every world here: 1.6 gives 0.8, rubber skids on a hard floor).
    restitution : the base link's ``<contact><restitution>`` (0: the skids do not bounce).
    """

    mass: float
    inertia: Matrix3
    body_mass: float
    body_inertia: Matrix3
    rotor_positions: Points
    rotor_directions: FloatArray
    rotor_links: tuple[str, ...]
    motor_constant: float
    moment_constant: float
    max_rotor_speed: float
    time_constant_up: float
    time_constant_down: float
    urdf_path: str = ''
    rotor_radii: tuple[float, ...] = ()
    rotor_half_thickness: tuple[float, ...] = ()
    feet: Points = dataclasses.field(default_factory=lambda: np.zeros((0, 3)))
    foot_radii: tuple[float, ...] = ()
    lateral_friction: float = 0.5
    restitution: float = 0.0

    @property
    def arm_length(self) -> float:
        """Mean distance of the rotor hubs from the centre of mass in the rotor plane [m]."""
        return float(np.mean(np.linalg.norm(self.rotor_positions[:, :2], axis=1)))

    @property
    def radius(self) -> float:
        """Farthest horizontal extent of the rotor tips from the centre of mass [m] (hub distance + disc radius):
        the planner keeps at least this, plus its margin, between the planned centre and any obstacle."""
        if len(self.rotor_radii) != len(self.rotor_positions):
            raise VehicleModelError(f'{self.urdf_path}: no rotor disc radius for each rotor link')
        hubs = np.linalg.norm(self.rotor_positions[:, :2], axis=1)
        return float(np.max(hubs + np.asarray(self.rotor_radii, dtype=float)))

    @property
    def max_rotor_thrust(self) -> float:
        """Thrust of one rotor at its speed limit [N]."""
        return self.motor_constant * self.max_rotor_speed ** 2

    def scaled(self, mass_scale: float = 1.0, inertia_scale: float = 1.0) -> 'VehicleModel':
        """A copy with mass and inertia scaled (e.g. 0.9: the controller's model 10% under the truth)."""
        return dataclasses.replace(self, mass=self.mass * mass_scale, inertia=self.inertia * inertia_scale)


def _floats(text: str | None, n: int, what: str) -> FloatArray:
    """(n,) finite numbers of a whitespace-separated attribute; ``what`` names it in the error."""
    if text is None:  # a missing attribute
        raise VehicleModelError(f'{what}: expected {n} numbers, got {text!r}')
    try:
        values = [float(v) for v in text.split()]
    except ValueError:
        raise VehicleModelError(f'{what}: expected {n} numbers, got {text!r}') from None
    if len(values) != n or not np.all(np.isfinite(values)):
        raise VehicleModelError(f'{what}: expected {n} finite numbers, got {text!r}')
    return np.array(values)


def _inertial(link: ET.Element, path: str) -> LinkInertia:
    inertial = link.find('inertial')
    if inertial is None:
        return 0.0, np.zeros(3), np.zeros((3, 3))
    name = link.get('name')
    mass_el, inertia_el = inertial.find('mass'), inertial.find('inertia')
    if mass_el is None or inertia_el is None:
        raise VehicleModelError(f'{path}: link {name}: <inertial> needs <mass> and <inertia>')
    mass = float(_floats(mass_el.get('value'), 1, f'{path}: link {name} mass')[0])
    origin = inertial.find('origin')
    com = _floats(origin.get('xyz', '0 0 0'), 3, f'{path}: link {name} inertial origin') \
        if origin is not None else np.zeros(3)
    keys = ('ixx', 'ixy', 'ixz', 'iyy', 'iyz', 'izz')
    try:
        ixx, ixy, ixz, iyy, iyz, izz = (float(inertia_el.get(k, '')) for k in keys)
    except (TypeError, ValueError):
        raise VehicleModelError(f'{path}: link {name}: <inertia> needs {", ".join(keys)}') from None
    inertia = np.array([[ixx, ixy, ixz], [ixy, iyy, iyz], [ixz, iyz, izz]])
    return mass, com, inertia


def _parse_urdf(path: str) -> dict[str, LinkInertia]:
    """Links' (mass, com, inertia) in the base frame (FLU), assuming fixed joints without rotation."""
    try:
        root = ET.parse(path).getroot()
    except (OSError, ET.ParseError) as err:
        raise VehicleModelError(f'cannot read URDF {path}: {err}') from None
    offsets: dict[str | None, tuple[str | None, Vector3]] = {}
    for joint in root.findall('joint'):
        origin = joint.find('origin')
        xyz = _floats(origin.get('xyz', '0 0 0'), 3, f'{path}: joint {joint.get("name")} origin') \
            if origin is not None else np.zeros(3)
        child, parent = joint.find('child'), joint.find('parent')
        if child is None or parent is None:
            raise VehicleModelError(f'{path}: joint {joint.get("name")} needs <parent> and <child>')
        offsets[child.get('link')] = (parent.get('link'), xyz)

    def base_offset(name: str | None) -> Vector3:
        total = np.zeros(3)
        while name in offsets:
            name, xyz = offsets[name]
            total = total + xyz
        return total

    links: dict[str, LinkInertia] = {}
    for link in root.findall('link'):
        mass, com, inertia = _inertial(link, path)
        name = link.get('name', '')
        links[name] = (mass, base_offset(name) + com, inertia)
    return links


def _rotor_disc(path: str, name: str) -> tuple[float, float]:
    """(radius, half-thickness) [m] of the rotor disc of link ``name``: the largest <cylinder> of its
    visual/collision geometry."""
    root = ET.parse(path).getroot()
    link = next((el for el in root.findall('link') if el.get('name') == name), None)
    discs = [(float(_floats(c.get('radius'), 1, f'{path}: link {name} cylinder radius')[0]),
              float(_floats(c.get('length', '0'), 1, f'{path}: link {name} cylinder length')[0]) / 2.0)
             for c in (link.iter('cylinder') if link is not None else ())]
    if not discs or max(discs)[0] <= 0:
        raise VehicleModelError(f'{path}: rotor link {name} has no <cylinder> with a positive radius (its disc)')
    return max(discs)


def _feet(path: str) -> list[tuple[Vector3, float]]:
    """(centre (3,) in the base frame FLU [m], radius [m]) of each <sphere> among the base link's (the first
    link's) <collision> shapes: the landing feet."""
    link = ET.parse(path).getroot().find('link')
    feet = []
    for collision in link.findall('collision') if link is not None else ():
        sphere = collision.find('geometry/sphere')
        if sphere is None:
            continue
        origin = collision.find('origin')
        xyz = _floats(origin.get('xyz', '0 0 0'), 3, f'{path}: foot collision origin') \
            if origin is not None else np.zeros(3)
        radius = float(_floats(sphere.get('radius'), 1, f'{path}: foot sphere radius')[0])
        if radius <= 0:
            raise VehicleModelError(f'{path}: a foot <sphere> needs a positive radius, got {radius}')
        feet.append((xyz, radius))
    return feet


def _contact(path: str) -> tuple[float, float]:
    """(lateral_friction, restitution) of the base link's ``<contact>`` (the first link), as PyBullet reads them.

    Both must be written: the ground phases depend on them (the friction holds the landed vehicle against the
    wind), and PyBullet's silent defaults are a slippery 0.5 x 0.5."""
    root = ET.parse(path).getroot()
    link = root.find('link')
    contact = link.find('contact') if link is not None else None
    values = []
    for name in ('lateral_friction', 'restitution'):
        element = contact.find(name) if contact is not None else None
        if element is None:
            raise VehicleModelError(f'{path}: the base link needs <contact><{name} value="..."/></contact>')
        value = float(_floats(element.get('value'), 1, f'{path}: <contact> {name}')[0])
        if value < 0:
            raise VehicleModelError(f'{path}: <contact> {name} must be >= 0, got {value}')
        values.append(value)
    return values[0], values[1]


def load_vehicle(config_path: str = DEFAULT_CONFIG) -> VehicleModel:
    """Read the vehicle YAML and the URDF it names into a :class:`VehicleModel` (body FRD)."""
    try:
        with open(config_path) as stream:
            cfg = yaml.safe_load(stream)
    except (OSError, yaml.YAMLError) as err:
        raise VehicleModelError(f'cannot read vehicle config {config_path}: {err}') from None
    required = ('urdf', 'motor_constant', 'moment_constant', 'max_rot_velocity', 'time_constant_up',
                'time_constant_down', 'rotors')
    missing = [k for k in required if not isinstance(cfg, dict) or k not in cfg]
    if missing:
        raise VehicleModelError(f'{config_path}: missing field(s) {", ".join(missing)}')
    urdf = cfg['urdf'] if os.path.isabs(cfg['urdf']) else os.path.join(PACKAGE_DIR, cfg['urdf'])
    links = _parse_urdf(urdf)

    masses = np.array([m for m, _, _ in links.values()])
    coms = np.array([c for _, c, _ in links.values()])
    mass = float(masses.sum())
    com = masses @ coms / mass
    inertia = np.zeros((3, 3))
    for m, c, i in links.values():
        d = c - com
        inertia += i + m * (d @ d * np.eye(3) - np.outer(d, d))  # parallel-axis theorem

    positions: list[Vector3] = []
    directions: list[float] = []
    names: list[str] = []
    for rotor in cfg['rotors']:
        name = rotor.get('link')
        if name not in links:
            raise VehicleModelError(f'{config_path}: rotor link {name!r} is not in {urdf}')
        if rotor.get('direction') not in ('cw', 'ccw'):
            raise VehicleModelError(f'{config_path}: rotor {name}: direction must be cw or ccw')
        positions.append(links[name][1] - com)
        directions.append(1.0 if rotor['direction'] == 'ccw' else -1.0)
        names.append(name)
    base = next(iter(links.values()))
    friction, restitution = _contact(urdf)
    discs = [_rotor_disc(urdf, name) for name in names]
    feet = _feet(urdf)
    foot_centres = flu_to_frd(np.array([c for c, _ in feet]) - com) if feet else np.zeros((0, 3))
    flip = np.diag([1.0, -1.0, -1.0])  # FLU -> FRD
    return VehicleModel(
        mass=mass,
        inertia=flip @ inertia @ flip,
        body_mass=base[0],
        body_inertia=flip @ base[2] @ flip,
        rotor_positions=flu_to_frd(np.array(positions)),
        rotor_directions=np.array(directions),
        rotor_links=tuple(names),
        motor_constant=float(cfg['motor_constant']),
        moment_constant=float(cfg['moment_constant']),
        max_rotor_speed=float(cfg['max_rot_velocity']),
        time_constant_up=float(cfg['time_constant_up']),
        time_constant_down=float(cfg['time_constant_down']),
        urdf_path=urdf,
        rotor_radii=tuple(radius for radius, _ in discs),
        rotor_half_thickness=tuple(half for _, half in discs),
        feet=foot_centres,
        foot_radii=tuple(radius for _, radius in feet),
        lateral_friction=friction,
        restitution=restitution,
    )
