"""Typed configuration from the ROS parameter server, read by the same code as YAML files (quad_control.config).

``load_config(PlannerConfig, '~')`` reads every parameter under the node's private namespace in one call and
builds the dataclass with :meth:`quad_control.config.Config.from_mapping`: unknown names are refused with the
closest valid one (``unknown parameter ~kpp; did you mean ~kp?``), values are coerced and checked, errors name
the parameter as the user set it.
"""
from __future__ import annotations

from collections.abc import Iterable, Mapping
from typing import Any, TypeVar

import rospy

from quad_control.config import Config, ConfigError

C = TypeVar('C', bound=Config)

ParameterError = ConfigError
"""The error every loader raises (the same class as :class:`quad_control.config.ConfigError`)."""


def read_namespace(namespace: str = '~') -> dict[str, Any]:
    """Every parameter under ``namespace`` (``'~'``, ``'/wind/'``) as a nested dict; ``{}`` when none is set."""
    key = namespace.rstrip('/') or '/'
    if key not in ('~', '/') and not rospy.has_param(key):
        return {}
    values = rospy.get_param(key, {})
    if not isinstance(values, dict):
        raise ConfigError(f'{key} holds the value {values!r}, expected a namespace of parameters')
    return values


def display_prefix(namespace: str) -> str:
    """How the parameters of ``namespace`` are named in messages: ``'~'`` -> ``'~'``, ``'/wind'`` -> ``'/wind/'``."""
    return namespace if namespace.endswith(('/', '~')) else namespace + '/'


def load_config(cls: type[C], namespace: str = '~', aliases: Mapping[str, str] | None = None, *,
                extra: Iterable[str | type[Config]] = (), section: str | None = None) -> C:
    """Build the Config dataclass ``cls`` from the parameters under ``namespace``; absent ones keep defaults.

    Parameters
    ----------
    cls : a :class:`quad_control.config.Config` dataclass.
    namespace : ``'~'`` (the node's private parameters), ``'~hierarchical/'``, ``'/wind/'``, ...
    aliases : ``{field: other name}``: the other name, when set, sets the field (added to the class's ALIASES).
    extra : more names allowed in the namespace and not read (names, regular expressions, Config classes).
    section : a section of ``cls.SECTIONS`` read over the top level (e.g. ``'hierarchical'``).

    Raises
    ------
    ParameterError (= ConfigError) naming the bad or unknown parameter.
    """
    return cls.from_mapping(read_namespace(namespace), prefix=display_prefix(namespace), aliases=aliases,
                            extra=extra, section=section)


def explicitly_set(namespace: str = '~') -> set[str]:
    """Names of the parameters set under ``namespace`` (to tell a user's value from a default)."""
    resolved = rospy.resolve_name(namespace)
    prefix = resolved.rstrip('/') + '/'
    return {n[len(prefix):] for n in rospy.get_param_names() if n.startswith(prefix)}
