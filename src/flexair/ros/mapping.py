"""Topic mappings: which topic and field of a ROS bag carry a tracked thruster's signals.

A mapping is a small TOML file (the built-in ones are in ``flexair/ros/mappings/``)::

    name = "my-robot"                 # shown in the analysis
    robot = "loop-link"               # optional: a flexair robot the flight belongs to
    tracked = "thrust5"               # the tracked thruster (default: thrust.name, else thrust5)

    [thrust]                          # the tracked thruster's command: lambda (N)
    topic = "/quad/four_axes/command"
    field = "base_thrust"             # dotted path to a number or an array in the message
    index = 4                         # the array element that is the thruster (0-based), or
    # name = "thrust5"                # ... the element whose entry in `names_field` is this
    # names_field = "name"            # (default "name", for sensor_msgs/JointState)

    [tracked_pose]                    # its motion-capture pose, world frame: psi_roll
    topic = "/quad/thrust5/mocap/pose"  # geometry_msgs PoseStamped, PoseWithCovarianceStamped,
                                        # TransformStamped or nav_msgs/Odometry (from the bag)

    [pose]                            # optional: the base link's pose (same message kinds)
    topic = "/quad/mocap/pose"

    [joints]                          # optional: sensor_msgs/JointState of the rigid joints
    topic = "/quad/joint_states"

psi_roll is the thruster's roll angle from its world orientation R, atan2(R[2,1], R[2,2]),
exactly as flexair's simulator measures it (``Plant.tracked_roll_rad``). ``[thrust5_pose]`` is
read as the older name of ``[tracked_pose]``. Times are the messages' header stamps
when they have one (``stamp = "header"``, the default) or the bag's receive times
(``stamp = "log"``); every signal is interpolated onto the thrust topic's clock, which starts at 0.
"""

from __future__ import annotations

import tomllib
from dataclasses import dataclass
from importlib import resources
from pathlib import Path

from flexair.errors import FlexairError
from flexair.tables import TableReader

BUILTIN_DIR = "mappings"


@dataclass(frozen=True)
class ThrustSource:
    topic: str
    field: str
    index: int | None = None
    name: str | None = None
    names_field: str = "name"


@dataclass(frozen=True)
class Mapping:
    name: str
    thrust: ThrustSource
    tracked_pose: str
    tracked: str = "thrust5"
    pose: str | None = None
    joints: str | None = None
    robot: str | None = None
    stamp: str = "header"  # "header" | "log"
    source: str = "<string>"

    @property
    def topics(self) -> tuple[str, ...]:
        return tuple(t for t in (self.thrust.topic, self.tracked_pose, self.pose, self.joints)
                     if t)


def builtin_mapping_names() -> list[str]:
    folder = resources.files("flexair.ros") / BUILTIN_DIR
    return sorted(p.name.removesuffix(".toml") for p in folder.iterdir()
                  if p.name.endswith(".toml"))


def load_mapping(mapping: str | Path) -> Mapping:
    """A built-in mapping by name (``jsk-aerial-robot``, ``flexair``) or a TOML file."""
    path = Path(mapping)
    if not path.suffix and str(mapping) in builtin_mapping_names():
        text = (resources.files("flexair.ros") / BUILTIN_DIR / f"{mapping}.toml").read_text()
        return parse_mapping(text, f"{mapping}.toml")
    if not path.is_file():
        raise FlexairError(f"{mapping}: no such mapping file (built-in: "
                           f"{', '.join(builtin_mapping_names())})")
    return parse_mapping(path.read_text(), str(path))


def parse_mapping(text: str, source: str = "<string>") -> Mapping:
    try:
        data = tomllib.loads(text)
    except tomllib.TOMLDecodeError as error:
        raise FlexairError(f"{Path(source).name}: not valid TOML: {error}") from None
    r = TableReader(source)
    r.table(data, "", {"name", "robot", "stamp", "tracked", "thrust", "tracked_pose",
                       "thrust5_pose", "pose", "joints"})
    if "tracked_pose" in data and "thrust5_pose" in data:
        raise r.fail("thrust5_pose", "give tracked_pose only (thrust5_pose is its older name)")
    pose_key = "thrust5_pose" if "thrust5_pose" in data else "tracked_pose"
    thrust_table = r.table(data.get("thrust"), "thrust",
                           {"topic", "field", "index", "name", "names_field"})
    index = (r.integer(thrust_table, "index", "thrust", low=0, high=10_000)
             if "index" in thrust_table else None)
    element = r.string(thrust_table, "name", "thrust") if "name" in thrust_table else None
    if (index is None) == (element is None):
        raise r.fail("thrust", "give exactly one of index (array element) or name "
                     "(element named in names_field)")
    thrust = ThrustSource(
        topic=_topic(r, thrust_table, "thrust"),
        field=r.string(thrust_table, "field", "thrust"),
        index=index, name=element,
        names_field=r.string(thrust_table, "names_field", "thrust", default="name"))

    def optional_topic(key: str, required: bool = False) -> str | None:
        if key not in data:
            if required:
                raise r.fail(key, "missing")
            return None
        return _topic(r, r.table(data[key], key, {"topic"}), key)

    return Mapping(
        name=r.string(data, "name", ""),
        thrust=thrust,
        tracked_pose=optional_topic(pose_key, required=True),
        tracked=r.string(data, "tracked", "", default=element or "thrust5"),
        pose=optional_topic("pose"),
        joints=optional_topic("joints"),
        robot=r.string(data, "robot", "") if "robot" in data else None,
        stamp=r.string(data, "stamp", "", default="header", choices=("header", "log")),
        source=source,
    )


def _topic(r: TableReader, table: dict, path: str) -> str:
    topic = r.string(table, "topic", path)
    if not topic.startswith("/"):
        raise r.fail(f"{path}.topic", f"a ROS topic starts with '/', got {topic!r}")
    return topic


__all__ = ["Mapping", "ThrustSource", "builtin_mapping_names", "load_mapping", "parse_mapping"]
