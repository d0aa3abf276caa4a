"""Typed configuration from the ROS parameter server: one dataclass field per parameter (report's names)."""
import dataclasses
import math

import rospy


class ParameterError(ValueError):
    """A parameter has the wrong type or an invalid value (the message names it)."""


def _coerce(name, value, default):
    if isinstance(default, bool):
        if isinstance(value, bool):
            return value
        raise ParameterError(f'parameter {name} must be true or false, got {value!r}')
    if isinstance(default, (int, float)) and not isinstance(default, bool):
        if isinstance(value, bool) or not isinstance(value, (int, float)):
            raise ParameterError(f'parameter {name} must be a number, got {value!r}')
        if not math.isfinite(value):
            raise ParameterError(f'parameter {name} must be finite, got {value!r}')
        return type(default)(value) if isinstance(default, float) or float(value).is_integer() else value
    if isinstance(default, str) and not isinstance(value, str):
        raise ParameterError(f'parameter {name} must be a string, got {value!r}')
    return value


def load_config(cls, namespace='~', aliases=None):
    """Build dataclass ``cls`` from parameters ``namespace + field name``; absent ones keep their defaults.

    ``aliases`` maps a field to another parameter name that wins when set (e.g. the report's ``eta``, which
    sets both ``etaObst`` and ``etaWall``). Raises :class:`ParameterError` naming the bad parameter.
    """
    values = {}
    for f in dataclasses.fields(cls):
        default = f.default if f.default is not dataclasses.MISSING else f.default_factory()
        name = namespace + f.name
        value = rospy.get_param(name, default)
        for field_name, alias in (aliases or {}).items():
            if field_name == f.name and rospy.has_param(namespace + alias):
                value = rospy.get_param(namespace + alias)
                name = namespace + alias
        values[f.name] = _coerce(name, value, default)
    return cls(**values)


def explicitly_set(namespace='~'):
    """Names of the parameters set under ``namespace`` (to tell a user's value from a default)."""
    resolved = rospy.resolve_name(namespace)
    prefix = resolved.rstrip('/') + '/'
    return {n[len(prefix):] for n in rospy.get_param_names() if n.startswith(prefix)}
