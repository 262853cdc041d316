"""Load and validate a robot description file (TOML).

Every problem is reported as one ``DescriptionError`` line naming the file, the field and what
is wrong, e.g. ``robot.toml: thrusters[2].link: no link named 'link9'``.
"""

from __future__ import annotations

import math
from dataclasses import fields
from pathlib import Path
from typing import Any

from flexair import checked
from flexair.description.schema import (
    ControlSettings,
    Description,
    FlexibleLink,
    Joint,
    LeafSpring,
    Loop,
    PidGains,
    PointMass,
    RigidLink,
    SensorSettings,
    Thruster,
)
from flexair.description.sim_settings import check_sim_table
from flexair.tables import TableReader, field_default

ROBOTS_DIR = Path(__file__).parent / "robots"
OBJECTIVES = ("thrust", "thrust-difference", "regulated-difference")
MAX_SEGMENTS = checked.MAX_SEGMENTS
MAX_MAGNITUDE = checked.MAX_MAGNITUDE


def builtin_robot_names() -> list[str]:
    return sorted(p.stem for p in ROBOTS_DIR.glob("*.toml"))


def resolve_robot_path(robot: str | Path, relative_to: Path | None = None) -> Path:
    """A built-in name (``loop-link``) or a path to a TOML file."""
    return checked.resolve(robot, ROBOTS_DIR, "robot", relative_to)


def load_robot(robot: str | Path) -> Description:
    """Load a built-in robot by name or a robot file by path, validated."""
    path = resolve_robot_path(robot)
    return parse_robot(checked.read_text(path), source=str(path))


def parse_robot(text: str, source: str = "<string>") -> Description:
    data = checked.parse_toml(text, Path(source).name)
    return RobotReader(source).description(data, text)


class RobotReader(TableReader):
    """The robot file's sections, read with the shared strict primitives."""

    # -- sections ----------------------------------------------------------------------------
    def link(self, data: dict, path: str):
        kind = self.string(data, "kind", path, choices=("rigid", "flexible"))
        if kind == "rigid":
            return self.rigid_link(data, path)
        return self.flexible_link(data, path)

    def rigid_link(self, data: dict, path: str) -> RigidLink:
        self.table(
            data,
            path,
            {
                "name",
                "kind",
                "length_m",
                "mass_kg",
                "com_m",
                "inertia_kg_m2",
                "width_m",
                "height_m",
                "note",
            },
        )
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
        self.table(
            data,
            path,
            {
                "name",
                "kind",
                "length_m",
                "mass_kg",
                "spring",
                "model_segments",
                "sim_segments",
                "joint_names",
                "width_m",
                "height_m",
                "note",
            },
        )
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
        self.table(
            data,
            path,
            {
                "name",
                "kind",
                "parent",
                "child",
                "origin_m",
                "rpy_rad",
                "axis",
                "lower_rad",
                "upper_rad",
                "max_speed_rad_s",
                "max_torque_n_m",
                "initial_rad",
                "note",
            },
        )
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
        self.table(
            data,
            path,
            {
                "name",
                "link",
                "position_m",
                "kind",
                "axis",
                "gimbal_axis",
                "gimbal_limit_rad",
                "gimbal_speed_rad_s",
                "sigma_m",
                "thrust_min_n",
                "thrust_max_n",
                "time_constant_s",
                "note",
            },
        )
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

    def gains(self, data: dict, key: str, default: PidGains) -> PidGains:
        path = f"control.{key}"
        if key not in data:
            return default
        table = self.table(data[key], path, {f.name for f in fields(PidGains)})
        return PidGains(**{f.name: self.number(table, f.name, path, getattr(default, f.name),
                                               non_negative=True) for f in fields(PidGains)})

    def control(self, data: Any) -> ControlSettings:
        """``[control]``: field names and defaults from ``ControlSettings``."""
        names = [f.name for f in fields(ControlSettings)]  # in order: the first error is stable
        data = self.table(data or {}, "control", {*names, "note"})
        default = ControlSettings()
        values: dict[str, Any] = {}
        for name in names:
            value = getattr(default, name)
            if isinstance(value, PidGains):
                values[name] = self.gains(data, name, value)
            elif name == "objective":
                values[name] = self.string(data, name, "control", value, choices=OBJECTIVES)
            else:
                values[name] = self.number(data, name, "control", value, positive=True)
        if values["q_rate_hz"] > values["rate_hz"]:
            raise self.fail("control.q_rate_hz", f"{values['q_rate_hz']} Hz is above the "
                            f"control rate {values['rate_hz']}")
        return ControlSettings(**values)

    def sensors(self, data: Any) -> SensorSettings:
        """``[sensors]``: field names and defaults from ``SensorSettings`` (rates > 0)."""
        names = [f.name for f in fields(SensorSettings)]
        data = self.table(data or {}, "sensors", {*names, "note"})
        default = SensorSettings()
        values: dict[str, Any] = {}
        for name in names:
            value = getattr(default, name)
            if isinstance(value, int):
                values[name] = self.integer(data, name, "sensors", value, low=1,
                                            high=checked.MAX_ENCODER_COUNTS)
            else:
                values[name] = self.number(data, name, "sensors", value,
                                           positive=name.endswith("_hz"), non_negative=True)
        return SensorSettings(**values)

    # -- the whole file ----------------------------------------------------------------------
    def description(self, data: dict, text: str) -> Description:
        self.table(
            data,
            "",
            {
                "name",
                "summary",
                "base_link",
                "flexible_thruster",
                "links",
                "joints",
                "thrusters",
                "masses",
                "loop",
                "control",
                "sensors",
                "sim",
            },
        )
        links = self.items(data, "links", self.link)
        joints = self.items(data, "joints", self.joint, required=False)
        thrusters = self.items(data, "thrusters", self.thruster)
        masses = self.items(data, "masses", self.point_mass, required=False)
        loop = self.loop(data["loop"]) if "loop" in data else None
        sim = data.get("sim", {})
        if not isinstance(sim, dict):
            raise self.fail("sim", "expected a table")
        check_sim_table(sim, links,
                        lambda field, problem: self.fail(f"sim.{field}", problem))

        link_names = [link.name for link in links]
        self.unique(link_names, "links")
        by_name = {link.name: link for link in links}
        base = self.string(data, "base_link", "", links[0].name if links else None)
        if base not in by_name:
            raise self.fail("base_link", f"no link named {base!r}")
        if not isinstance(by_name[base], RigidLink):
            raise self.fail("base_link", "the base link must be rigid")

        joints = tuple(self.placed_joint(j, i, by_name) for i, j in enumerate(joints))
        self.unique(
            [j.name for j in joints]
            + [n for link in links if isinstance(link, FlexibleLink) for n in link.joint_names],
            "joints",
        )
        self.check_tree(base, link_names, joints)

        self.unique([t.name for t in thrusters], "thrusters")
        for index, thruster in enumerate(thrusters):
            self.rigid_owner(thruster.link, by_name, f"thrusters[{index}].link")
        if not thrusters:
            raise self.fail("thrusters", "a robot needs at least one thruster")
        for index, mass in enumerate(masses):
            self.rigid_owner(mass.link, by_name, f"masses[{index}].link")
        if loop is not None:
            for key in ("link", "target"):
                name = getattr(loop, key)
                if name not in by_name:
                    raise self.fail(f"loop.{key}", f"no link named {name!r}")
            if loop.link == loop.target:
                raise self.fail("loop.target", "a loop must join two different links")
        flexible_thruster = data.get("flexible_thruster")
        if flexible_thruster is not None:
            flexible_thruster = self.string(data, "flexible_thruster", "")
            if flexible_thruster not in {t.name for t in thrusters}:
                raise self.fail("flexible_thruster", f"no thruster named {flexible_thruster!r}")

        return Description(
            name=self.name(data, "name", "", mjcf=False),
            summary=self.string(data, "summary", "", ""),
            source=self.source,
            text=text,
            base_link=base,
            links=links,
            joints=joints,
            thrusters=thrusters,
            masses=masses,
            loop=loop,
            flexible_thruster=flexible_thruster,
            control=self.control(data.get("control")),
            sensors=self.sensors(data.get("sensors")),
            sim=sim,
        )

    def rigid_owner(self, name: str, by_name: dict, path: str) -> None:
        if name not in by_name:
            raise self.fail(path, f"no link named {name!r}")
        if not isinstance(by_name[name], RigidLink):
            raise self.fail(path, f"{name!r} is flexible: mount it on a rigid link or unit")

    def placed_joint(self, joint: Joint, index: int, by_name: dict) -> Joint:
        path = f"joints[{index}]"
        for key in ("parent", "child"):
            if getattr(joint, key) not in by_name:
                raise self.fail(f"{path}.{key}", f"no link named {getattr(joint, key)!r}")
        if not math.isnan(joint.origin_m[0]):
            return joint
        parent = by_name[joint.parent]
        origin = (0.0 if isinstance(parent, FlexibleLink) else parent.length_m, 0.0, 0.0)
        return Joint(**{**joint.__dict__, "origin_m": origin})

    def check_tree(self, base: str, link_names: list[str], joints: tuple[Joint, ...]) -> None:
        """The joints must make a tree rooted at the base: one parent per link, all reached."""
        parent_of: dict[str, str] = {}
        for index, joint in enumerate(joints):
            if joint.child in parent_of:
                raise self.fail(
                    f"joints[{index}].child",
                    f"{joint.child!r} already has a parent (close loops with [loop])",
                )
            if joint.child == base:
                raise self.fail(f"joints[{index}].child", "the base link cannot be a child")
            parent_of[joint.child] = joint.parent
        for name in link_names:
            seen = {name}
            node = name
            while node != base:
                if node not in parent_of:
                    raise self.fail("joints", f"link {name!r} is not connected to the base")
                node = parent_of[node]
                if node in seen:
                    raise self.fail("joints", f"the joints make a cycle through {node!r}")
                seen.add(node)


def _design_stiffness(name: str, reader: TableReader, path: str):
    try:
        from flexair.design.stiffness_table import builtin_stiffness
    except ImportError:  # pragma: no cover - the design module ships with flexair
        raise reader.fail(path, "leaf-spring designs are not available") from None
    try:
        return builtin_stiffness(name)
    except (KeyError, FileNotFoundError, ValueError) as error:
        raise reader.fail(path, f"unknown leaf-spring design {name!r} ({error})") from None

