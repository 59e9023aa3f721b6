"""The scenario: a nested, dict-like view of every parameter of a run.

Reading and writing go through the library's key paths
(``section.key`` and ``drive.slip.to``), so a key set from Python is checked
exactly as the same key in a scenario file or a ``--set`` on the command
line. One rule for every bad value: it raises :class:`ScenarioError` at
assignment, with the command line's message, and the scenario keeps its
old value. An unknown key or a wrong type, and a value out of range (a
negative mass, a density above the maximum) alike: an assignment may not
make a valid scenario invalid, nor give a key just set a bad value. Keys
that depend on each other are set in one call, ``scenario.set({...})``.
"""

from __future__ import annotations

import os
from collections.abc import Iterator, Mapping, MutableMapping
from typing import Any, Optional, Union

from . import _slushsim
from ._slushsim import ScenarioError

REFERENCE_NAME = "(built-in reference)"


def _is_path(source: Union[str, "os.PathLike[str]"]) -> bool:
    """A PathLike is a path; a str is TOML text if it has a newline or a ``=``."""
    if isinstance(source, os.PathLike):
        return True
    return "\n" not in source and "=" not in source


class Section(MutableMapping):
    """A live view of one table of a scenario (``scenario["friction"]``).

    Reading and assigning keys reads and writes the scenario itself:
    ``scenario["friction"]["mu_v0"] = 0.35`` is ``scenario["friction.mu_v0"] = 0.35``.
    """

    def __init__(self, scenario: "Scenario", path: str) -> None:
        self._scenario = scenario
        self._path = path

    def _table(self) -> dict:
        v = self._scenario._inner.get(self._path)
        return v if isinstance(v, dict) else {}

    def __getitem__(self, key: str) -> Any:
        return self._scenario[f"{self._path}.{key}"]

    def __setitem__(self, key: str, value: Any) -> None:
        self._scenario[f"{self._path}.{key}"] = value

    def __delitem__(self, key: str) -> None:
        del self._scenario[f"{self._path}.{key}"]

    def __iter__(self) -> Iterator[str]:
        return iter(self._table())

    def __contains__(self, key: object) -> bool:
        """Whether ``key`` is set in this table (a tolerance left unset reads
        as its value in force, but is not in the table)."""
        return key in self._table()

    def __len__(self) -> int:
        return len(self._table())

    def to_dict(self) -> dict:
        """A plain (nested) dict copy of this table."""
        return self._table()

    def __repr__(self) -> str:
        return f"Section({self._path!r}, {self._table()!r})"


class Scenario(MutableMapping):
    """Every parameter of a run: model, drive signals, solver and output.

    Reads and writes like a nested dict of sections (``run``, ``solver``,
    ``column``, ``viscosity``, ``layer_damping``, ``sub_block``,
    ``friction``, ``drive``, ``initial``, ``measurement``)::

        sc = slushsim.reference_scenario()
        sc["friction"]["mu_v0"] = 0.35          # or sc["friction.mu_v0"] = 0.35
        sc["drive"]["slip"] = {"kind": "ramp", "from": 0.0, "to": 0.2}
        sc["column"]                            # a live Section view
        sc.to_dict()                            # a plain nested dict copy

    Assigning a dict to a whole section (``sc["run"] = {"duration": 1.0}``)
    sets those keys and leaves the others as they are. ``del sc["drive.slip"]``
    (or assigning ``None``) removes an optional key, as leaving it out of a
    file does (then ``drive.tire_speed`` may drive the run).
    SI units throughout (README.md, "Writing a scenario").
    """

    def __init__(self, data: Optional[Mapping] = None, *, name: str = REFERENCE_NAME) -> None:
        self._inner = _slushsim._Scenario.reference()
        #: The name used in messages (the file, or "(built-in reference)").
        self.name = name
        #: Directory against which a relative ``[measurement] file`` is read.
        self.base_dir: Optional[str] = None
        if data is not None:
            self.update(data)

    @classmethod
    def _wrap(cls, inner: Any, name: str, base_dir: Optional[str]) -> "Scenario":
        s = cls.__new__(cls)
        s._inner = inner
        s.name = name
        s.base_dir = base_dir
        return s

    @classmethod
    def from_toml(cls, source: Union[str, "os.PathLike[str]"]) -> "Scenario":
        """Reads a scenario file (a path) or TOML text (a str with a newline or ``=``).

        Raises :class:`ScenarioError` for malformed TOML, an unknown key or a
        wrong type, with the message ``slushsim run`` prints (file, line, key).
        A relative ``[measurement] file`` is read relative to the file.
        """
        if _is_path(source):
            path = os.fspath(source)
            with open(path, encoding="utf-8") as f:
                text = f.read()
            inner = _slushsim._Scenario.from_toml(text, path)
            return cls._wrap(inner, path, os.path.dirname(path))
        inner = _slushsim._Scenario.from_toml(source, "(text)")
        return cls._wrap(inner, "(text)", None)

    def to_toml(self) -> str:
        """The scenario as TOML text, every key explicit (reads back equal)."""
        return self._inner.to_toml()

    def to_dict(self) -> dict:
        """A plain nested dict copy of the whole scenario."""
        return self._inner.to_dict()

    def copy(self) -> "Scenario":
        """An independent copy."""
        return Scenario._wrap(self._inner, self.name, self.base_dir)

    def validate(self) -> None:
        """Checks every range, as ``slushsim run`` does before it runs.

        Raises :class:`ScenarioError` naming the key, the value and what is allowed.
        """
        self._inner.validate(self.name)

    def set(self, values: Mapping[str, Any]) -> None:
        """Sets several keys by path at once (``{"friction.mu_v0": 0.35, ...}``),
        checked together: the way to set keys that depend on each other
        (``column.height_profile`` and ``column.height_table``). ``None``
        unsets an optional key."""
        inner = self._inner
        pairs = []
        for k, v in values.items():
            if v is None:
                if inner.is_set(k):
                    inner = inner.without(k)
            else:
                pairs.append((k, v.to_dict() if isinstance(v, Section) else v))
        if pairs:
            inner = inner.with_values(pairs)
        inner.check_assignment(self._inner, list(values), self.name)
        self._inner = inner

    def is_set(self, key: str) -> bool:
        """Whether ``key`` is set (``solver.rtol`` left unset reads as the
        tolerance in force for the contact mode, but is not set)."""
        return self._inner.is_set(key)

    def __getitem__(self, key: str) -> Any:
        v = self._inner.get(key)
        if v is None:
            raise KeyError(key)
        if isinstance(v, dict):
            return Section(self, key)
        return v

    def __setitem__(self, key: str, value: Any) -> None:
        if value is None:
            # None unsets an optional key (as leaving it out of a file does).
            if self._inner.is_set(key):
                del self[key]
            return
        if "." not in key:
            if not isinstance(value, Mapping):
                raise ScenarioError(
                    f"key {key}: a whole section takes a dict of its keys, got {type(value).__name__}"
                )
            self.set({f"{key}.{k}": v for k, v in value.items()})
            return
        self.set({key: value})

    def __delitem__(self, key: str) -> None:
        inner = self._inner.without(key)
        inner.check_assignment(self._inner, [key], self.name)
        self._inner = inner

    def __iter__(self) -> Iterator[str]:
        return iter(self.to_dict())

    def __len__(self) -> int:
        return len(self.to_dict())

    def __eq__(self, other: object) -> bool:
        if isinstance(other, Scenario):
            return self._inner == other._inner
        if isinstance(other, Mapping):
            return self.to_dict() == dict(other)
        return NotImplemented

    __hash__ = None  # type: ignore[assignment]

    def __repr__(self) -> str:
        return f"<slushsim.Scenario {self.name}>"


def reference_scenario() -> Scenario:
    """The reference scenario of docs/model.md §11 (the paper's drum test)."""
    return Scenario()


def reference_toml() -> str:
    """The reference scenario as the commented file ``slushsim scenario`` prints."""
    return _slushsim.REFERENCE_TOML


__all__ = ["Scenario", "Section", "ScenarioError", "reference_scenario", "reference_toml"]
