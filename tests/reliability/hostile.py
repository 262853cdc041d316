"""Hostile robot files made by mutating the built-in loop-link TOML (a helper, not a test).

A mutation is applied to the parsed file (so it can target one field precisely) and written back
as TOML text; a few mutations act on the raw text instead (truncation, a deleted line). Each
mutation says which field an error message must name, or None when the file may still be valid
(extreme but legal values), in which case only "no traceback" is required.
"""

from __future__ import annotations

import copy
import json
import math
import tomllib
from dataclasses import dataclass
from pathlib import Path

from flexair.description.loader import ROBOTS_DIR

LOOP_TEXT = (ROBOTS_DIR / "loop-link.toml").read_text(encoding="utf-8")
LOOP_DATA = tomllib.loads(LOOP_TEXT)
SECTIONS = ("links", "joints", "thrusters", "masses")
TABLES = ("loop", "control", "sensors")


@dataclass(frozen=True)
class Mutant:
    text: str
    field: str | None  # a substring the one-line error must contain; None: may be accepted
    label: str


def _value(value: object) -> str:
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, int):
        return str(value)
    if isinstance(value, float):
        if math.isnan(value):
            return "nan"
        if math.isinf(value):
            return "inf" if value > 0 else "-inf"
        return repr(value)
    if isinstance(value, str):
        return json.dumps(value)
    if isinstance(value, list):
        return "[" + ", ".join(_value(v) for v in value) + "]"
    if isinstance(value, dict):
        return "{ " + ", ".join(f"{json.dumps(k)} = {_value(v)}" for k, v in value.items()) + " }"
    raise TypeError(value)


def dumps(data: dict) -> str:
    """TOML text of ``data``: scalars, [tables], [[arrays of tables]]; nested tables inline."""
    lines = []
    for key, value in data.items():
        if not isinstance(value, dict) and not (
            isinstance(value, list) and value and all(isinstance(v, dict) for v in value)
        ):
            lines.append(f"{json.dumps(key)} = {_value(value)}")
    for key, value in data.items():
        if isinstance(value, dict):
            lines.append(f"[{json.dumps(key)}]")
            lines += [f"{json.dumps(k)} = {_value(v)}" for k, v in value.items()]
        elif isinstance(value, list) and value and all(isinstance(v, dict) for v in value):
            for item in value:
                lines.append(f"[[{json.dumps(key)}]]")
                lines += [f"{json.dumps(k)} = {_value(v)}" for k, v in item.items()]
    return "\n".join(lines) + "\n"


def fresh() -> dict:
    return copy.deepcopy(LOOP_DATA)


def write(tmp: Path, mutant: Mutant) -> Path:
    path = tmp / "robot.toml"
    path.write_text(mutant.text, encoding="utf-8")
    return path


# -- the field catalogue: which keys an item must have and which values it may take ----------
REQUIRED = {
    "links": {"rigid": ("name", "kind", "length_m", "mass_kg"),
              "flexible": ("name", "kind", "length_m", "mass_kg", "spring")},
    "joints": {"revolute": ("name", "parent", "child", "lower_rad", "upper_rad"),
               "fixed": ("name", "parent", "child")},
    "thrusters": {"vectoring": ("name", "link", "kind", "position_m", "sigma_m",
                                "thrust_min_n", "thrust_max_n", "gimbal_axis"),
                  "fixed": ("name", "link", "kind", "position_m", "sigma_m",
                            "thrust_min_n", "thrust_max_n")},
    "masses": {"": ("name", "link", "position_m", "mass_kg")},
}
POSITIVE = {"length_m", "mass_kg", "width_m", "height_m", "thrust_max_n", "time_constant_s",
            "gimbal_limit_rad", "max_speed_rad_s", "max_torque_n_m", "rate_hz", "q_rate_hz",
            "weight_z", "weight_y", "mocap_rate_hz", "imu_rate_hz"}
NON_NEGATIVE = {"thrust_min_n", "mocap_latency_s", "mocap_position_noise_m",
                "mocap_angle_noise_rad", "gyro_noise_rad_s", "accel_noise_m_s2"}
COUNTS = {"model_segments": (1, 64), "sim_segments": (1, 64), "winding": (-3, 3),
          "encoder_counts_per_rev": (1, 1 << 24)}
STRINGS = {"name", "kind", "link", "parent", "child", "target", "objective", "base_link",
           "summary"}


def kind_of(section: str, item: dict) -> str:
    if section == "masses":
        return ""
    return item.get("kind", "revolute" if section == "joints" else "")


def item_paths(data: dict) -> list[tuple[str, dict]]:
    """Every table a key can be mutated in, with the path an error message would use."""
    paths: list[tuple[str, dict]] = [("", data)]
    for section in SECTIONS:
        for index, item in enumerate(data.get(section, [])):
            paths.append((f"{section}[{index}]", item))
    for table in TABLES:
        if isinstance(data.get(table), dict):
            paths.append((table, data[table]))
    for key in ("xy", "z", "roll_pitch", "yaw"):
        paths.append((f"control.{key}", data["control"][key]))
    return paths


def join(path: str, key: str) -> str:
    return f"{path}.{key}" if path else key
