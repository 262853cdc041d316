"""The one strict table reader of every flexair file format (robot, scenario, design, sweep).

Unknown keys, missing keys and wrong types are errors; each is one ``DescriptionError`` line
``file: field: problem``. The values' bounds come from ``flexair.checked`` (one place for every
format and CLI flag); a reader only says which field it reads and whether it is optional.
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Callable, Set
from pathlib import Path
from typing import Any, TypeVar

from flexair import checked
from flexair.errors import DescriptionError

T = TypeVar("T")


def field_default(cls: type, name: str) -> Any:
    """The default a dataclass declares for ``name``: defaults live on the dataclasses."""
    for item in dataclasses.fields(cls):
        if item.name == name and item.default is not dataclasses.MISSING:
            return item.default
    raise KeyError(f"{cls.__name__}.{name} has no default")


class TableReader:
    """Reads tables strictly; ``source`` is the file (its name prefixes every error)."""

    def __init__(self, source: str) -> None:
        self.source = source

    @property
    def label(self) -> str:
        return Path(self.source).name

    def fail(self, path: str, problem: str) -> DescriptionError:
        return DescriptionError(f"{self.label}: {path}: {problem}" if path else
                                f"{self.label}: {problem}")

    @staticmethod
    def where(path: str, key: str) -> str:
        return f"{path}.{key}" if path else key

    def check(self, where: str, check: Callable[..., T], *args: Any, **kwargs: Any) -> T:
        """``check(*args, **kwargs)`` from ``flexair.checked``, its problem named at ``where``."""
        try:
            return check(*args, **kwargs)
        except checked.Invalid as error:
            raise self.fail(where, str(error)) from None

    def build(self, make: Callable[..., T], where: str, **values: Any) -> T:
        """``make(**values)``; a ``"field: problem"`` ValueError of a dataclass's own checks is
        reported against the file at ``where.field``."""
        try:
            return make(**values)
        except ValueError as error:
            field, sep, problem = str(error).partition(": ")
            if not sep:
                raise self.fail(where, str(error)) from None
            raise self.fail(self.where(where, field), problem) from None

    # -- primitive readers -------------------------------------------------------------------
    def table(self, data: Any, path: str, allowed: Set[str]) -> dict:
        if not isinstance(data, dict):
            raise self.fail(path, f"expected a table, got {type(data).__name__}")
        unknown = sorted(set(data) - allowed)
        if unknown:
            raise self.fail(self.where(path, unknown[0]),
                            f"unknown key (expected one of {', '.join(sorted(allowed))})")
        return data

    def number(self, data: dict, key: str, path: str, default: float | None = None, *,
               positive: bool = False, non_negative: bool = False) -> float:
        where = self.where(path, key)
        if key not in data:
            if default is None:
                raise self.fail(where, "missing")
            return float(default)
        return self.check(where, checked.number, data[key], key, positive=positive,
                            non_negative=non_negative)

    def integer(self, data: dict, key: str, path: str, default: int | None = None,
                low: int = 1, high: int = checked.MAX_SEGMENTS) -> int:
        where = self.where(path, key)
        if key not in data:
            if default is None:
                raise self.fail(where, "missing")
            return default
        return self.check(where, checked.integer, data[key], low, high)

    def boolean(self, data: dict, key: str, path: str, default: bool | None = None) -> bool:
        where = self.where(path, key)
        if key not in data:
            if default is None:
                raise self.fail(where, "missing")
            return default
        return self.check(where, checked.boolean, data[key])

    def string(self, data: dict, key: str, path: str, default: str | None = None,
               choices: tuple[str, ...] | None = None) -> str:
        where = self.where(path, key)
        if key not in data:
            if default is None:
                raise self.fail(where, "missing")
            return default
        value = data[key]
        if not isinstance(value, str) or not value:
            raise self.fail(where, f"expected a non-empty string, got {checked._short(value)}")
        if choices and value not in choices:
            raise self.fail(where, f"must be one of {', '.join(choices)}, got "
                            f"{checked._short(value)}")
        return value

    def name(self, data: dict, key: str, path: str, default: str | None = None, *,
             mjcf: bool = True) -> str:
        """A name: safe characters (it may become a path) and, for the robot's and world's
        parts (``mjcf``), none of the simulator's own names."""
        value = self.string(data, key, path, default)
        return self.check(self.where(path, key), checked.name, value, mjcf=mjcf)

    def vector(self, data: dict, key: str, path: str, default=None, *, unit: bool = False,
               positive: bool = False, non_negative: bool = False,
               length: int | None = 3) -> tuple[float, ...]:
        """A list of ``length`` numbers (``None``: any number of them)."""
        where = self.where(path, key)
        if key not in data:
            if default is None:
                raise self.fail(where, "missing")
            return tuple(float(v) for v in default)
        value = data[key]
        if (not isinstance(value, list) or (length is not None and len(value) != length)
                or any(isinstance(v, bool) or not isinstance(v, int | float) for v in value)):
            count = "" if length is None else f"{length} "
            raise self.fail(where, f"expected a list of {count}numbers, got "
                            f"{checked._short(value)}")
        vec = tuple(self.check(f"{where}[{i}]", checked.number, v, key, positive=positive,
                                 non_negative=non_negative) for i, v in enumerate(value))
        if unit:
            norm = math.hypot(*vec)
            if norm < 1e-9:
                raise self.fail(where, "must not be the zero vector")
            vec = tuple(v / norm for v in vec)
        return vec

    def items(self, data: dict, key: str, read: Callable[[dict, str], Any],
              required: bool = True) -> tuple:
        if key not in data:
            if required:
                raise self.fail(key, "missing")
            return ()
        value = data[key]
        if not isinstance(value, list) or not all(isinstance(v, dict) for v in value):
            raise self.fail(key, "expected an array of tables ([[...]])")
        return tuple(read(item, f"{key}[{index}]") for index, item in enumerate(value))

    def unique(self, names: list[str], what: str) -> None:
        seen: set[str] = set()
        for name in names:
            if name in seen:
                raise self.fail(what, f"the name {name!r} is used twice")
            seen.add(name)
