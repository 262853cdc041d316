"""The parts of a robot file (links, leaf springs, joints, thrusters, point masses, the loop),
read with the shared strict primitives; ``flexair.description.loader`` reads the whole file.
"""

from __future__ import annotations

import math
from typing import Any

from flexair import checked
from flexair.description.schema import (
    FlexibleLink,
    Joint,
    LeafSpring,
    Loop,
    PointMass,
    RigidLink,
    Thruster,
)
from flexair.tables import TableReader, field_default

# the keys each part's table may have (a key not listed is a mistake, named in the error)
RIGID_LINK_KEYS = frozenset({"name", "kind", "length_m", "mass_kg", "com_m", "inertia_kg_m2",
                             "width_m", "height_m", "note"})
FLEXIBLE_LINK_KEYS = frozenset({"name", "kind", "length_m", "mass_kg", "spring", "model_segments",
                                "sim_segments", "joint_names", "width_m", "height_m", "note"})
JOINT_KEYS = frozenset({"name", "kind", "parent", "child", "origin_m", "rpy_rad", "axis",
                        "lower_rad", "upper_rad", "max_speed_rad_s", "max_torque_n_m",
                        "initial_rad", "note"})
THRUSTER_KEYS = frozenset({"name", "link", "position_m", "kind", "axis", "gimbal_axis",
                           "gimbal_limit_rad", "gimbal_speed_rad_s", "sigma_m", "thrust_min_n",
                           "thrust_max_n", "time_constant_s", "note"})


class PartsReader(TableReader):
    """One reader method per part: a table in, its validated dataclass out."""

    # -- sections ----------------------------------------------------------------------------
    def link(self, data: dict, path: str):
        kind = self.string(data, "kind", path, choices=("rigid", "flexible"))
        if kind == "rigid":
            return self.rigid_link(data, path)
        return self.flexible_link(data, path)

    def rigid_link(self, data: dict, path: str) -> RigidLink:
        self.table(data, path, RIGID_LINK_KEYS)
        length = self.number(data, "length_m", path, positive=True)
        mass = self.number(data, "mass_kg", path, positive=True)
        width = self.number(data, "width_m", path, field_default(RigidLink, "width_m"),
                            positive=True)
        height = self.number(data, "height_m", path, field_default(RigidLink, "height_m"),
                             positive=True)
        box = (
            mass * (width**2 + height**2) / 12,
            mass * (length**2 + height**2) / 12,
            mass * (length**2 + width**2) / 12,
        )
        return RigidLink(
            name=self.name(data, "name", path),
            length_m=length,
            mass_kg=mass,
            com_m=self.vector(data, "com_m", path, (length / 2, 0.0, 0.0)),
            inertia_kg_m2=self.vector(data, "inertia_kg_m2", path, box, non_negative=True),
            width_m=width,
            height_m=height,
        )

    def flexible_link(self, data: dict, path: str) -> FlexibleLink:
        self.table(data, path, FLEXIBLE_LINK_KEYS)
        name = self.name(data, "name", path)
        segments = self.integer(data, "model_segments", path, 2)
        names = data.get("joint_names", [f"{name}_v{i + 1}" for i in range(segments)])
        if (
            not isinstance(names, list)
            or len(names) != segments
            or not all(isinstance(n, str) and checked.NAME_PATTERN.fullmatch(n) for n in names)
        ):
            raise self.fail(
                f"{path}.joint_names",
                f"expected {segments} names (one per model segment), got {names!r}",
            )
        return FlexibleLink(
            name=name,
            length_m=self.number(data, "length_m", path, positive=True),
            mass_kg=self.number(data, "mass_kg", path, positive=True),
            spring=self.spring(data.get("spring"), f"{path}.spring"),
            model_segments=segments,
            sim_segments=self.integer(data, "sim_segments", path, 8),
            joint_names=tuple(names),
            width_m=self.number(data, "width_m", path, field_default(FlexibleLink, "width_m"),
                                positive=True),
            height_m=self.number(data, "height_m", path, field_default(FlexibleLink, "height_m"),
                                 positive=True),
        )

    def spring(self, data: Any, path: str) -> LeafSpring:
        if data is None:
            raise self.fail(path, "missing (a design name or the three stiffness values)")
        self.table(
            data,
            path,
            {
                "design",
                "ei_horizontal_n_m2",
                "ei_vertical_n_m2",
                "gj_n_m2",
                "damping_ratio",
                "note",
            },
        )
        damping = self.number(data, "damping_ratio", path,
                              field_default(LeafSpring, "damping_ratio"), non_negative=True)
        if "design" in data:
            design = self.string(data, "design", path)
            stiffness = _design_stiffness(design, self, f"{path}.design")
            return LeafSpring(
                design,
                stiffness.ei_horizontal_n_m2,
                stiffness.ei_vertical_n_m2,
                stiffness.gj_n_m2,
                damping,
            )
        return LeafSpring(
            design=None,
            ei_horizontal_n_m2=self.number(data, "ei_horizontal_n_m2", path, positive=True),
            ei_vertical_n_m2=self.number(data, "ei_vertical_n_m2", path, positive=True),
            gj_n_m2=self.number(data, "gj_n_m2", path, positive=True),
            damping_ratio=damping,
        )

    def joint(self, data: dict, path: str) -> Joint:
        self.table(data, path, JOINT_KEYS)
        kind = self.string(data, "kind", path, "revolute", choices=("revolute", "fixed"))
        revolute = kind == "revolute"
        lower = self.number(data, "lower_rad", path, -math.pi if not revolute else None)
        upper = self.number(data, "upper_rad", path, math.pi if not revolute else None)
        if lower > upper:
            raise self.fail(f"{path}.lower_rad", f"lower bound {lower} is above upper {upper}")
        initial = self.number(data, "initial_rad", path, field_default(Joint, "initial_rad"))
        if revolute and not lower <= initial <= upper:
            raise self.fail(f"{path}.initial_rad", f"{initial} is outside [{lower}, {upper}]")
        return Joint(
            name=self.name(data, "name", path),
            kind=kind,
            parent=self.string(data, "parent", path),
            child=self.string(data, "child", path),
            origin_m=self.vector(data, "origin_m", path, (math.nan, 0.0, 0.0)),
            rpy_rad=self.vector(data, "rpy_rad", path, (0.0, 0.0, 0.0)),
            axis=self.vector(data, "axis", path, (0.0, 0.0, 1.0), unit=True),
            lower_rad=lower,
            upper_rad=upper,
            max_speed_rad_s=self.number(data, "max_speed_rad_s", path,
                                        field_default(Joint, "max_speed_rad_s"), positive=True),
            max_torque_n_m=self.number(data, "max_torque_n_m", path,
                                       field_default(Joint, "max_torque_n_m"), positive=True),
            initial_rad=initial,
        )

    def thruster(self, data: dict, path: str) -> Thruster:
        self.table(data, path, THRUSTER_KEYS)
        kind = self.string(data, "kind", path, choices=("vectoring", "fixed"))
        axis = self.vector(data, "axis", path, (0.0, 0.0, 1.0), unit=True)
        gimbal = None
        if kind == "vectoring":
            gimbal = self.vector(data, "gimbal_axis", path, unit=True)
            if abs(sum(a * g for a, g in zip(axis, gimbal, strict=True))) > 1e-6:
                raise self.fail(f"{path}.gimbal_axis", "must be perpendicular to the thrust axis")
        elif "gimbal_axis" in data:
            raise self.fail(f"{path}.gimbal_axis", "only a vectoring thruster has a gimbal")
        low = self.number(data, "thrust_min_n", path, non_negative=True)
        high = self.number(data, "thrust_max_n", path, positive=True)
        return self.build(
            Thruster,
            path,
            name=self.name(data, "name", path),
            link=self.string(data, "link", path),
            position_m=self.vector(data, "position_m", path),
            kind=kind,
            axis=axis,
            gimbal_axis=gimbal,
            gimbal_limit_rad=self.number(
                data, "gimbal_limit_rad", path, math.pi / 2, positive=True
            ),
            gimbal_speed_rad_s=self.number(data, "gimbal_speed_rad_s", path, 12.5, positive=True),
            sigma_m=self.number(data, "sigma_m", path),
            thrust_min_n=low,
            thrust_max_n=high,
            time_constant_s=self.number(data, "time_constant_s", path,
                                        field_default(Thruster, "time_constant_s"),
                                        positive=True),
        )

    def point_mass(self, data: dict, path: str) -> PointMass:
        self.table(data, path, {"name", "link", "position_m", "mass_kg", "note"})
        return PointMass(
            name=self.name(data, "name", path, mjcf=False),  # merged into its link's body
            link=self.string(data, "link", path),
            position_m=self.vector(data, "position_m", path),
            mass_kg=self.number(data, "mass_kg", path, positive=True),
        )

    def loop(self, data: Any) -> Loop:
        self.table(data, "loop", {"link", "target", "origin_m", "rpy_rad", "winding", "note"})
        return Loop(
            link=self.string(data, "link", "loop"),
            target=self.string(data, "target", "loop"),
            origin_m=self.vector(data, "origin_m", "loop", (0.0, 0.0, 0.0)),
            rpy_rad=self.vector(data, "rpy_rad", "loop", (0.0, 0.0, 0.0)),
            winding=self.integer(data, "winding", "loop", 1, low=-3, high=3),
        )


def _design_stiffness(name: str, reader: TableReader, path: str):
    try:
        from flexair.design.stiffness_table import builtin_stiffness
    except ImportError:  # pragma: no cover - the design module ships with flexair
        raise reader.fail(path, "leaf-spring designs are not available") from None
    try:
        return builtin_stiffness(name)
    except (KeyError, FileNotFoundError, ValueError) as error:
        raise reader.fail(path, f"unknown leaf-spring design {name!r} ({error})") from None

