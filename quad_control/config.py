r"""One way to declare, validate and load a configuration, from ROS parameters and YAML files alike.

A configuration is a dataclass deriving from :class:`Config`. Each field is one parameter, declared once with
its default, bounds, unit and meaning by :func:`param`::

    @dataclass(frozen=True)
    class FilterConfig(Config):
        rate: float = param(1000.0, gt=0, unit='Hz', doc='Internal rate of the filter.')
        poles: list[float] = param([100.0, 100.0], length=2, gt=0, unit='rad/s', doc='Pole bandwidths.')

Construction coerces and checks every field against its annotation (``bool``, ``int``, ``float``, ``str`` or a
``list`` of one of them; every float finite; an integral float is an int, an int a float) and its bounds, then
runs :meth:`Config.check` for the rules that tie fields together. Any violation raises :class:`ConfigError`
naming the parameter, its value and the bound. A field declared without :func:`param` (``x: float = 1.0``) is
still type-checked; :func:`param` adds the bounds and the documentation.

The loaders, :meth:`Config.from_mapping` (a dict, e.g. a parsed YAML file), :meth:`Config.load_yaml` (a file)
and ``quad_control.ros.params.load_config`` (the ROS parameter server, same code), refuse unknown names with the
closest valid one, and read what a class declares besides its fields:

- ``ALIASES = {'eta': ('etaObst', 'etaWall')}``: a name that, when given, sets those fields (the report's
  ``eta``); setting one of them to another value as well is refused as a contradiction;
- ``SECTIONS = {'hierarchical': 'why'}``: a sub-namespace ``hierarchical/`` holding overrides of this class's
  parameters for a variant; its names and values are checked whenever the namespace is read, and it is applied
  over the top level when the loader is asked to (``section='hierarchical'``);
- ``EXTRA = (r'x\d+',)``: other names (regular expressions, matched whole) that legitimately share the
  namespace and that this class does not read; a loader's ``extra=`` adds more, per call (names, patterns, or
  a Config class whose parameters share the namespace);
- ``PREFIX = 'wind/'``: how the errors of a directly built config name its parameters (loaders name them as
  they were read: ``~kp``, ``/wind/fx``, ``hierarchical/kp`` in a file);
- ``ERROR``: the :class:`ConfigError` subclass raised for this class.
"""
from __future__ import annotations

import copy
import dataclasses
import difflib
import functools
import math
import numbers
import re
import typing
from collections.abc import Iterable, Mapping
from dataclasses import dataclass
from typing import Any, ClassVar, TypeVar

import yaml

C = TypeVar('C', bound='Config')
_SPEC_KEY = 'quad_control.param'


class ConfigError(ValueError):
    """A parameter is unknown, or its type or value is wrong; the message names it, its value and the bound.

    ``ConfigError(message)`` is the whole message; ``ConfigError(detail, field)`` reads ``parameter <field>
    <detail>`` (``shown`` replaces the field's name in the text, ``where`` starts it).

    Attributes
    ----------
    field : the field concerned (None for an error about several names or the whole input).
    parameter : the name shown to the user (prefix + field + item suffix, e.g. ``~spawn[1]``).
    detail : the message after the parameter's name.
    where : the source (a file path) the message starts with, or ''.
    """

    def __init__(self, detail: str, field: str | None = None, *, shown: str | None = None, suffix: str = '',
                 where: str = ''):
        self.field, self.detail, self.suffix, self.where = field, detail, suffix, where
        self.parameter = None if field is None else (field if shown is None else shown) + suffix
        text = detail if self.parameter is None else f'parameter {self.parameter} {detail}'
        super().__init__(f'{where}: {text}' if where else text)

    def renamed(self, shown: str | None, where: str = '') -> ConfigError:
        """The same error with the parameter shown as ``shown`` (+ its item suffix) and the source ``where``."""
        return type(self)(self.detail, self.field, shown=shown, suffix=self.suffix, where=where or self.where)


@dataclass(frozen=True)
class Spec:
    """What :func:`param` declares about a field besides its default (see there)."""

    unit: str = ''
    doc: str = ''
    ge: float | None = None
    gt: float | None = None
    le: float | None = None
    lt: float | None = None
    choices: tuple[Any, ...] | None = None
    length: int | None = None

    def bounds(self) -> str:
        """The bounds in words, e.g. ``> 0 and < 1.5708``."""
        parts = [f'{op} {bound:g}' for op, bound in (('>=', self.ge), ('>', self.gt), ('<=', self.le),
                                                     ('<', self.lt)) if bound is not None]
        return ' and '.join(parts)

    def violates(self, value: Any) -> bool:
        """Whether ``value`` (coerced) is not among the choices or, a number, outside the bounds."""
        if self.choices is not None and value not in self.choices:
            return True
        if type(value) not in (int, float):  # coerced: bool and str have no bounds
            return False
        return ((self.ge is not None and not value >= self.ge) or (self.gt is not None and not value > self.gt)
                or (self.le is not None and not value <= self.le) or (self.lt is not None and not value < self.lt))


_PLAIN = Spec()


def param(default: Any, *, unit: str = '', doc: str = '', ge: float | None = None, gt: float | None = None,
          le: float | None = None, lt: float | None = None, choices: Iterable[Any] | None = None,
          length: int | None = None) -> Any:
    """Declare a parameter: a dataclass field with its default and what :class:`Config` checks.

    Parameters
    ----------
    default : the value when the parameter is not given (a list default is copied for each instance).
    unit : unit of the value (or of each item of a list), e.g. ``'m/s^2'``; shown in errors and tables.
    doc : one sentence on its meaning (the report's equation, what 0 means, ...).
    ge, gt, le, lt : bounds ``>=``, ``>``, ``<=``, ``<`` on the value (on each item of a list of numbers).
    choices : the allowed values (compared after coercion to the field's type).
    length : the number of items of a list (e.g. 3 for a position [x, y, z]).
    """
    spec = Spec(unit=unit, doc=doc, ge=ge, gt=gt, le=le, lt=lt, length=length,
                choices=None if choices is None else tuple(choices))
    metadata = {_SPEC_KEY: spec}
    if isinstance(default, (list, dict)):
        return dataclasses.field(default_factory=functools.partial(copy.deepcopy, default), metadata=metadata)
    return dataclasses.field(default=default, metadata=metadata)


class _Bad(Exception):
    """A value fails its field's rule (internal: carries the detail; the caller adds the name)."""

    def __init__(self, detail: str, suffix: str = ''):
        super().__init__(detail)
        self.detail, self.suffix = detail, suffix


_KINDS = {bool: 'true or false', int: 'an integer', float: 'a number', str: 'a string'}
_PLURALS = {bool: 'booleans', int: 'integers', float: 'numbers', str: 'strings'}


def _accepts(kind: Any, value: Any) -> bool:
    """Whether ``value`` may stand for a ``kind`` (numpy numbers too; an integral float for an int)."""
    if kind is bool:
        return isinstance(value, bool)
    if kind is int:
        integral = isinstance(value, numbers.Integral) or (isinstance(value, numbers.Real)
                                                           and float(value).is_integer())
        return integral and not isinstance(value, bool)
    if kind is float:
        return isinstance(value, numbers.Real) and not isinstance(value, bool)
    if kind is str:
        return isinstance(value, str)
    raise TypeError(f'unsupported parameter type {kind!r} (bool, int, float, str or a list of one)')


def _scalar(kind: Any, value: Any, spec: Spec) -> Any:
    if type(value) is not kind:  # the exact type is the common case, and needs no ABC checks
        if not _accepts(kind, value):
            raise _Bad(f'must be {_KINDS[kind]}{_unit(spec)}, got {value!r}')
        value = kind(value)
    if kind is float and not math.isfinite(value):
        raise _Bad(f'must be finite{_unit(spec)}, got {value!r}')
    if spec.violates(value):
        if spec.choices is not None:
            raise _Bad(f'must be one of {", ".join(repr(c) for c in spec.choices)}{_unit(spec)}, got {value!r}')
        raise _Bad(f'must be {spec.bounds()}{_unit(spec)}, got {value!r}')
    return value


def _unit(spec: Spec) -> str:
    return f' [{spec.unit}]' if spec.unit else ''


def _coerce(kind: Any, value: Any, spec: Spec = _PLAIN) -> Any:
    """``value`` as type ``kind`` (see the module docstring) within ``spec``; raises ``_Bad`` otherwise."""
    if kind in _KINDS:
        return _scalar(kind, value, spec)
    if typing.get_origin(kind) is list:
        (item,) = typing.get_args(kind)
        count = '' if spec.length is None else f'{spec.length} '
        if not isinstance(value, (list, tuple)) or (spec.length is not None and len(value) != spec.length):
            raise _Bad(f'must be a list of {count}{_PLURALS.get(item, item)}{_unit(spec)}, got {value!r}')
        items = []
        for index, entry in enumerate(value):
            try:
                items.append(_scalar(item, entry, spec))
            except _Bad as bad:
                raise _Bad(bad.detail, suffix=f'[{index}]') from None
        return items
    return _scalar(kind, value, spec)


_FIELDS: dict[type, tuple[tuple[str, Any, Spec], ...]] = {}


def fields_of(cls: type) -> tuple[tuple[str, Any, Spec], ...]:
    """``(name, type, Spec)`` of every field of the Config dataclass ``cls``, in declaration order."""
    if cls not in _FIELDS:  # annotations are resolved once per class
        hints = typing.get_type_hints(cls)
        _FIELDS[cls] = tuple((f.name, hints[f.name], f.metadata.get(_SPEC_KEY, _PLAIN))
                             for f in dataclasses.fields(cls))
    return _FIELDS[cls]


def _suggest(name: str, candidates: Iterable[str]) -> str | None:
    """The candidate closest to ``name`` ignoring case (``kR`` -> ``kr``), or None when none is close."""
    lowered = {c.lower(): c for c in candidates}
    match = difflib.get_close_matches(name.lower(), list(lowered), n=1, cutoff=0.6)
    return lowered[match[0]] if match else None


class Config:
    """Base of every configuration dataclass: validation on construction, loading from mappings and files.

    Subclasses are ``@dataclass`` (frozen or not) with fields declared by :func:`param`; the class attributes
    below are described in the module docstring. Override :meth:`check` for rules between fields and
    :meth:`complete` for values implied by what the user set.
    """

    ALIASES: ClassVar[Mapping[str, tuple[str, ...]]] = {}
    SECTIONS: ClassVar[Mapping[str, str]] = {}
    EXTRA: ClassVar[tuple[str, ...]] = ()
    PREFIX: ClassVar[str] = ''
    ERROR: ClassVar[type[ConfigError]] = ConfigError

    def __post_init__(self) -> None:
        self.validate()

    def validate(self: C) -> C:
        """Coerce and check every field, then :meth:`check`; returns ``self`` (call again after a mutation)."""
        for name, kind, spec in fields_of(type(self)):
            try:
                object.__setattr__(self, name, _coerce(kind, getattr(self, name), spec))
            except _Bad as bad:
                raise self.ERROR(bad.detail, name, shown=self.PREFIX + name, suffix=bad.suffix) from None
        self.check()
        return self

    def check(self) -> None:
        """Rules between fields (none here); raise with :meth:`fail`."""

    def fail(self, name: str, detail: str) -> typing.NoReturn:
        """Raise this class's error about field ``name``: ``parameter <name> <detail>``."""
        raise self.ERROR(detail, name, shown=self.PREFIX + name)

    @classmethod
    def complete(cls, given: dict[str, Any]) -> dict[str, Any]:
        """The field values to build from, given those the user set (by field name, aliases resolved)."""
        return given

    @classmethod
    def names(cls) -> frozenset[str]:
        """Every name a namespace of this class may hold at its top level: fields, aliases, sections."""
        return frozenset(name for name, _, _ in fields_of(cls)) | set(cls.ALIASES) | set(cls.SECTIONS)

    @classmethod
    def from_mapping(cls: type[C], values: Any, *, prefix: str | None = None, where: str = '',
                     aliases: Mapping[str, str] | None = None, extra: Iterable[str | type[Config]] = (),
                     section: str | None = None) -> C:
        """Build from a mapping of parameter names to values (a parsed YAML file, a ROS namespace).

        Parameters
        ----------
        values : mapping; absent names keep their defaults.
        prefix : how names are shown in errors (``'~'``, ``'/wind/'``; default :attr:`PREFIX`).
        where : the source the errors start with (a file path), or ''.
        aliases : more aliases, as ``{field: alias name}`` (e.g. ``{'etaObst': 'eta', 'etaWall': 'eta'}``).
        extra : more names allowed in ``values`` and not read: names, regular expressions, Config classes.
        section : a name of :attr:`SECTIONS` whose values override the top level's.

        Raises
        ------
        ConfigError (:attr:`ERROR`) naming the unknown, mistyped or out-of-bounds parameter.
        """
        prefix = cls.PREFIX if prefix is None else prefix
        table = dict(cls.ALIASES)
        for field_name, alias in (aliases or {}).items():
            if field_name not in table.get(alias, ()):
                table[alias] = (*table.get(alias, ()), field_name)
        if section is not None and section not in cls.SECTIONS:
            raise ValueError(f'{cls.__name__} has no section {section!r} (it has: {", ".join(cls.SECTIONS)})')
        patterns: list[re.Pattern[str]] = []
        for entry in (*cls.EXTRA, *extra):
            names = [re.escape(n) for n in entry.names()] if isinstance(entry, type) else [entry]
            patterns.extend(re.compile(n) for n in names)
        values = _mapping(cls, values, prefix.rstrip('/') or prefix, where)
        _refuse_unknown(cls, values, table, patterns, prefix, where)
        given, shown = _resolve(cls, values, table, prefix, where)
        for name, body in values.items():
            if name in cls.SECTIONS:
                body = {} if body is None else body  # an empty YAML section: nothing overridden
                inner, inner_shown = _resolve(cls, _mapping(cls, body, prefix + name, where), table,
                                              f'{prefix}{name}/', where)
                _check_items(cls, inner, inner_shown, where)
                if name == section:
                    given.update(inner)
                    shown.update(inner_shown)
        try:
            return cls(**cls.complete(given))
        except ConfigError as err:
            if err.field is None:
                raise
            raise err.renamed(shown.get(err.field, prefix + err.field), where) from None

    @classmethod
    def load_yaml(cls: type[C], path: str, *, namespace: str = '', section: str | None = None,
                  extra: Iterable[str | type[Config]] = ()) -> C:
        """Build from a YAML file of parameters, as ``rosparam load`` would put them on the server.

        ``namespace`` (e.g. ``'wind'``) names the file's top-level key holding the parameters (the file must
        hold nothing else); ``section`` and ``extra`` as in :meth:`from_mapping`. Errors start with the path.
        """
        try:
            with open(path) as stream:
                data = yaml.safe_load(stream)
        except (OSError, yaml.YAMLError) as err:
            raise cls.ERROR(f'cannot read the parameters: {err}', where=str(path)) from None
        data = {} if data is None else data
        prefix = ''
        for part in [p for p in namespace.split('/') if p]:
            data = _mapping(cls, data, prefix.rstrip('/') or 'the file', str(path))
            stray = sorted(str(k) for k in data if k != part)
            if stray:
                raise cls.ERROR(f'unknown parameter {prefix}{stray[0]}: this file holds only {prefix}{part}/',
                                where=str(path))
            prefix = f'{prefix}{part}/'
            data = data.get(part, {})
        return cls.from_mapping(data, prefix=prefix, where=str(path), section=section, extra=extra)

    @classmethod
    def parameter_table(cls) -> str:
        """The parameters as a Markdown table (name, type, default, unit, bounds, meaning), then aliases, sections."""
        rows = ['| name | type | default | unit | bounds | meaning |', '|---|---|---|---|---|---|']
        defaults = cls()
        for name, kind, spec in fields_of(cls):
            allowed = spec.bounds() if spec.choices is None else ', '.join(repr(c) for c in spec.choices)
            kind_name = getattr(kind, '__name__', str(kind)) if typing.get_origin(kind) is None else str(kind)
            cells = (name, kind_name, repr(getattr(defaults, name)), spec.unit, allowed, spec.doc)
            rows.append('| ' + ' | '.join(c.replace('|', '\\|') for c in cells) + ' |')
        rows += [f'\n``{alias}`` sets {", ".join(targets)}.' for alias, targets in cls.ALIASES.items()]
        rows += [f'\n``{name}/``: {why}.' for name, why in cls.SECTIONS.items()]
        return '\n'.join(rows)


def _mapping(cls: type[Config], values: Any, shown: str, where: str) -> Mapping[Any, Any]:
    if not isinstance(values, Mapping):
        raise cls.ERROR(f'{shown} must be a namespace (a mapping of parameter names to values), got {values!r}',
                        where=where)
    return values


def _refuse_unknown(cls: type[Config], values: Mapping[Any, Any], table: Mapping[str, tuple[str, ...]],
                    patterns: list[re.Pattern[str]], prefix: str, where: str) -> None:
    """Raise one error listing every name of ``values`` (and of its sections) that the class does not know."""
    known = {name for name, _, _ in fields_of(cls)} | set(table)
    unknown: list[tuple[str, str, set[str]]] = []
    for name in values:
        key = str(name)
        if key in known or any(p.fullmatch(key) for p in patterns):
            continue
        if key in cls.SECTIONS:
            inner = values[name]
            if isinstance(inner, Mapping):
                unknown.extend((f'{prefix}{key}/', str(n), known) for n in inner if str(n) not in known)
            continue
        unknown.append((prefix, key, known | set(cls.SECTIONS)))
    if not unknown:
        return
    described = []
    for shown_prefix, key, candidates in unknown:
        close = _suggest(key, candidates)
        described.append((f'{shown_prefix}{key}', None if close is None else f'{shown_prefix}{close}'))
    if len(described) == 1:
        (name, close), = described
        hint = f'; did you mean {close}?' if close else f' (not a parameter of {cls.__name__})'
        raise cls.ERROR(f'unknown parameter {name}{hint}', where=where)
    listed = ', '.join(f'{n} (did you mean {c}?)' if c else n for n, c in described)
    raise cls.ERROR(f'unknown parameters: {listed}', where=where)


def _resolve(cls: type[Config], values: Mapping[Any, Any], table: Mapping[str, tuple[str, ...]], prefix: str,
             where: str) -> tuple[dict[str, Any], dict[str, str]]:
    """Field values from a namespace's names (aliases applied) and how to name each field in an error."""
    fields = {name for name, _, _ in fields_of(cls)}
    given = {name: value for name, value in values.items() if name in fields}
    shown = {name: prefix + name for name in given}
    for alias, targets in table.items():
        if alias not in values:
            continue
        for target in targets:
            if target in given and alias != target and given[target] != values[alias]:
                raise cls.ERROR(f'{prefix}{alias} sets {" and ".join(prefix + t for t in targets)}, but '
                                f'{prefix}{target} is also given with another value '
                                f'({given[target]!r} != {values[alias]!r}): give one of them', where=where)
        for target in targets:
            given[target] = values[alias]
            shown[target] = prefix + alias
    return given, shown


def _check_items(cls: type[Config], given: Mapping[str, Any], shown: Mapping[str, str], where: str) -> None:
    """Coerce and bound-check each given value alone (a section's overrides, whether applied or not)."""
    for name, kind, spec in fields_of(cls):
        if name in given:
            try:
                _coerce(kind, given[name], spec)
            except _Bad as bad:
                raise cls.ERROR(bad.detail, name, shown=shown[name], suffix=bad.suffix, where=where) from None
