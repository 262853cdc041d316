"""The values a sweep spec writes: finite numbers, [low, high] pairs, dotted paths written as
nested tables, and axis ranges (``{start, stop, step}``, ``{start, stop, num}``,
``{start, count}``).

A mixin of ``flexair.tables.TableReader`` primitives for ``flexair.sweep.spec``'s reader; every
mistake is one line naming the field.
"""

from __future__ import annotations

import math
from typing import Any

from flexair import checked
from flexair.tables import TableReader

RANGE_KEYS = {"start", "stop", "step", "num", "scale", "count"}


class ValueReader(TableReader):
    """Numbers, pairs, flattened tables and ranges, with the spec's one-line errors."""

    def finite(self, value: Any, where: str, positive: bool = False) -> float:
        if isinstance(value, bool) or not isinstance(value, int | float) or not math.isfinite(
                value):
            raise self.fail(where, f"expected a finite number, got {value!r}")
        if positive and value <= 0:
            raise self.fail(where, f"must be > 0, got {value!r}")
        return float(value)

    def pair(self, data: dict, key: str) -> tuple[float, float] | None:
        value = data.get(key)
        if value is None:
            return None
        if not isinstance(value, list) or len(value) != 2:
            raise self.fail(key, f"expected [low, high], got {value!r}")
        low, high = (self.finite(v, f"{key}[{i}]") for i, v in enumerate(value))
        if not 0 <= low < high:
            raise self.fail(key, f"expected 0 <= low < high, got {value!r}")
        return low, high

    def flatten(self, table: Any, where: str) -> dict[str, Any]:
        """``{"controller": {"q_rate_hz": [...]}}`` -> ``{"controller.q_rate_hz": [...]}``;
        a table with ``start`` is a range, not a level of the path."""
        if not isinstance(table, dict):
            raise self.fail(where, f"expected a table, got {table!r}")
        flat: dict[str, Any] = {}
        for key, value in table.items():
            if isinstance(value, dict) and not value:
                raise self.fail(f"{where}.{key}", "an empty table (expected a value, a list or "
                                "a range)")
            if isinstance(value, dict) and "start" not in value:
                for sub, item in self.flatten(value, f"{where}.{key}").items():
                    flat[f"{key}.{sub}"] = item
            else:
                flat[key] = value
        return flat

    def values(self, raw: Any, where: str) -> list[Any]:
        if isinstance(raw, list):
            if not raw:
                raise self.fail(where, "empty list of values")
            return raw
        if isinstance(raw, dict):
            return self.range(raw, where)
        raise self.fail(where, f"expected a list of values or a range table, got {raw!r}")

    def range(self, table: dict, where: str) -> list[Any]:
        unknown = sorted(set(table) - RANGE_KEYS)
        if unknown:
            raise self.fail(f"{where}.{unknown[0]}", "unknown range key (use start with stop "
                            "and step, stop and num, or count)")
        start = self.finite(table["start"], f"{where}.start")
        integral = all(isinstance(table.get(k, 1), int) for k in ("start", "stop", "step"))
        if "count" in table:
            if "stop" in table or "num" in table:
                raise self.fail(f"{where}.count", "give count or stop, not both")
            count = table["count"]
            if isinstance(count, bool) or not isinstance(count, int) or count < 1:
                raise self.fail(f"{where}.count", f"expected a positive integer, got {count!r}")
            self.check_count(count, where)
            step = self.finite(table.get("step", 1), f"{where}.step")
            values = [start + i * step for i in range(count)]
        elif "stop" not in table:
            raise self.fail(where, "a range needs stop (with step or num) or count")
        else:
            stop = self.finite(table["stop"], f"{where}.stop")
            if ("step" in table) == ("num" in table):
                raise self.fail(where, "a range with stop needs exactly one of step or num")
            if "num" in table:
                num = table["num"]
                if isinstance(num, bool) or not isinstance(num, int) or num < 1:
                    raise self.fail(f"{where}.num", f"expected a positive integer, got {num!r}")
                self.check_count(num, where)
                scale = table.get("scale", "linear")
                if scale not in ("linear", "log"):
                    raise self.fail(f"{where}.scale", f"expected linear or log, got {scale!r}")
                if scale == "log" and not (start > 0 and stop > 0):
                    raise self.fail(f"{where}.scale", "a log range needs start and stop > 0")
                if num == 1:
                    values = [start]
                elif scale == "log":
                    ratio = stop / start
                    values = [start * ratio ** (i / (num - 1)) for i in range(num)]
                else:
                    values = [start + (stop - start) * i / (num - 1) for i in range(num)]
                integral = False
            else:
                if "scale" in table:
                    raise self.fail(f"{where}.scale", "scale goes with num, not step")
                step = self.finite(table["step"], f"{where}.step")
                if step == 0 or (stop - start) * step < 0:
                    raise self.fail(f"{where}.step", f"step {step:g} never reaches stop "
                                    f"{stop:g} from start {start:g}")
                count = (stop - start) / step + 1e-9
                self.check_count(count, where)
                count = int(math.floor(count)) + 1
                values = [start + i * step for i in range(count)]
        if integral:
            return [int(round(v)) for v in values]
        return [round(v, 12) for v in values]

    def check_count(self, count: float, where: str) -> None:
        """A range's length, checked before its values are made (1e12 points must not be)."""
        budget = checked.budget()
        if count > budget.sweep_points:
            raise self.fail(where, f"{count:.0f} values: {budget.hint('sweep_points')}")
