"""Flight logs as MCAP, so Foxglove and PlotJuggler can plot a flight and real flights come back.

``write_mcap(log, path)`` writes a ``FlightLog`` (``FlightLog.load(run_dir)``) as an MCAP file
with JSON messages (``message_encoding = "json"``, ``schema encoding = "jsonschema"``), one message
per channel per control cycle. ``read_mcap(path)`` turns such a file back into a ``FlightLog``
(bit-exact columns for a file flexair wrote), and reads an MCAP recorded elsewhere (a real flight)
as long as it uses the channel names and fields below; missing channels are simply missing
columns, and channels at other rates are interpolated onto the ``/flexair/thrust5`` clock.

Times: ``log_time``/``publish_time`` are nanoseconds since the start of the run (flexair) or any
epoch (other sources: the reader counts from the first message). Every message also carries
``timestamp`` ``{sec, nsec}`` (Foxglove's convention) and all but ``/flexair/pose`` carry ``t``
(seconds since the run's start, a float, exact). Non-finite numbers are written as ``null``.

Channels (``{a, b}`` = an object keyed by name, in the log's order; ``xyz`` = ``{x, y, z}``):

- ``/flexair/thrust5`` (``flexair.Thrust5``): the paper's two signals and thrust5's pose.
  ``lambda5`` (N, the flexible thruster's thrust command), ``psi_roll`` (rad, thrust5's roll;
  true roll in simulation), ``psi_roll_mocap`` (rad), ``u5_mocap``, ``u5_true_base`` (unit thrust
  axis, base frame, xyz), ``p5_true_base`` (m, base frame, xyz). ``flexair analyze`` needs only
  ``lambda5`` and ``psi_roll`` (and ``t`` or the log time).
- ``/flexair/commands`` (``flexair.Commands``): ``thrust_n`` {thruster: N} and ``gimbal_rad``
  {thruster: rad} (0 for fixed thrusters).
- ``/flexair/allocation`` (``flexair.Allocation``): ``lambda`` {column: N} (the allocator's
  lambda_full, columns like ``rotor1.z``), ``wrench`` {fx fy fz (N), tx ty tz (N m)} commanded,
  ``status`` (0 optimal, 1 saturated, 2 solver failure, 3 invalid input, -1 not flying),
  ``nullspace_norm``, ``divergence`` (the controller's flags: 1 null space growing, 2 a thrust
  pinned at a bound, 4 thrust5 oscillating above the control band), ``q_updated`` (1 when Q
  was rebuilt this cycle).
- ``/flexair/joints`` (``flexair.Joints``): ``measured_rad`` and ``target_rad`` {joint: rad} for
  the rigid joints; ``bend_true_rad`` and ``bend_target_rad`` {link: rad}, the tendon links'
  total bend (empty objects for a robot without tendon links).
- ``/flexair/pose`` (``foxglove.PoseInFrame``): the base link's true pose in ``world``
  (``pose.position`` xyz m, ``pose.orientation`` quaternion xyzw): Foxglove's 3D panel shows it.
- ``/flexair/state`` (``flexair.State``): ``setpoint``, ``position_est``, ``position_true``,
  ``cog_true`` (m, world, xyz), ``tilt_true`` (rad), ``rotation_true`` (base rotation, 9 numbers
  row-major, world from base), ``loop_error_m``, ``thrust_true`` {thruster: N, after the motors'
  lag}.
- ``/flexair/extra`` (``flexair.Extra``): every other log column, {column: number or list}, so no
  column is lost when the simulator logs more.

Attachments: ``robot.toml`` (the robot description text, ``application/toml``) and ``run.json``
(the run's whole ``meta``: scenario, settings, result; ``application/json``) without the
wall-clock facts (``wall_time``, ``realtime_factor``; the run folder's ``run.json`` keeps them),
so the MCAP of a run is the same file, byte for byte, for the same inputs and seed. Metadata record
``flexair``: ``robot``, ``flexible_thruster``, ``control_rate_hz``, ``format_version`` and, as
JSON text, ``thrusters``, ``lambda_columns``, ``rigid_joints`` and ``scenario``.
"""

from __future__ import annotations

import json
import math
from collections.abc import Iterable, Sequence
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from flexair.errors import FlexairError
from flexair.rotations import quaternion_to_rotation, rotation_to_quaternion
from flexair.sim.log import FlightLog

FORMAT_VERSION = "1"
THRUST5 = "/flexair/thrust5"
COMMANDS = "/flexair/commands"
ALLOCATION = "/flexair/allocation"
JOINTS = "/flexair/joints"
POSE = "/flexair/pose"
STATE = "/flexair/state"
EXTRA = "/flexair/extra"
TOPICS = (THRUST5, COMMANDS, ALLOCATION, JOINTS, POSE, STATE, EXTRA)
WRENCH = ("fx", "fy", "fz", "tx", "ty", "tz")
XYZ = ("x", "y", "z")


@dataclass(frozen=True)
class Field:
    """One log column as one message field.

    ``kind``: ``scalar``; ``xyz`` / ``wrench`` (objects with fixed keys); ``named`` (an object
    keyed by the names in ``meta[names]``); ``list`` (a flat array).
    """

    column: str
    key: str
    kind: str
    names: str = ""


CHANNELS: dict[str, tuple[str, tuple[Field, ...]]] = {
    THRUST5: ("flexair.Thrust5", (
        Field("psi_roll_true", "psi_roll", "scalar"),
        Field("psi_roll_mocap", "psi_roll_mocap", "scalar"),
        Field("u5_mocap", "u5_mocap", "xyz"),
        Field("u5_true_base", "u5_true_base", "xyz"),
        Field("p5_true_base", "p5_true_base", "xyz"),
    )),
    COMMANDS: ("flexair.Commands", (
        Field("thrust_cmd", "thrust_n", "named", "thrusters"),
        Field("gimbal_cmd", "gimbal_rad", "named", "thrusters"),
    )),
    ALLOCATION: ("flexair.Allocation", (
        Field("lambda_full", "lambda", "named", "lambda_columns"),
        Field("wrench_cmd", "wrench", "wrench"),
        Field("alloc_status", "status", "scalar"),
        Field("nullspace_norm", "nullspace_norm", "scalar"),
        Field("divergence", "divergence", "scalar"),
        Field("q_updated", "q_updated", "scalar"),
    )),
    JOINTS: ("flexair.Joints", (
        Field("joints_measured", "measured_rad", "named", "rigid_joints"),
        Field("joints_target", "target_rad", "named", "rigid_joints"),
        Field("bend_true", "bend_true_rad", "named", "tendon_links"),
        Field("bend_target", "bend_target_rad", "named", "tendon_links"),
    )),
    STATE: ("flexair.State", (
        Field("setpoint", "setpoint", "xyz"),
        Field("position_est", "position_est", "xyz"),
        Field("position_true", "position_true", "xyz"),
        Field("cog_true", "cog_true", "xyz"),
        Field("tilt_true", "tilt_true", "scalar"),
        Field("rotation_true", "rotation_true", "list"),
        Field("loop_error_m", "loop_error_m", "scalar"),
        Field("thrust_true", "thrust_true", "named", "thrusters"),
    )),
}
KNOWN_COLUMNS = {"t"} | {f.column for _, fields in CHANNELS.values() for f in fields}


# -- JSON schemas ------------------------------------------------------------------------------
_NUMBER = {"type": ["number", "null"]}
_TIME = {"type": "object", "properties": {"sec": {"type": "integer"},
                                          "nsec": {"type": "integer"}}}


def _object(keys: Sequence[str]) -> dict:
    return {"type": "object", "properties": {k: _NUMBER for k in keys}}


def _field_schema(field: Field) -> dict:
    if field.kind == "scalar":
        return _NUMBER
    if field.kind == "xyz":
        return _object(XYZ)
    if field.kind == "wrench":
        return _object(WRENCH)
    if field.kind == "list":
        return {"type": "array", "items": _NUMBER}
    return {"type": "object", "additionalProperties": _NUMBER}


def _schema(title: str, fields: Iterable[Field], extra: dict | None = None) -> bytes:
    properties = {"timestamp": _TIME, "t": {"type": "number"}}
    properties.update({f.key: _field_schema(f) for f in fields})
    properties.update(extra or {})
    return json.dumps({"title": title, "type": "object", "properties": properties}).encode()


POSE_SCHEMA = json.dumps({
    "title": "foxglove.PoseInFrame",
    "description": "A timestamped pose for an object or reference frame in 3D space",
    "type": "object",
    "properties": {
        "timestamp": _TIME,
        "frame_id": {"type": "string"},
        "pose": {"type": "object", "properties": {
            "position": {"type": "object", "properties": {k: {"type": "number"} for k in XYZ}},
            "orientation": {"type": "object",
                            "properties": {k: {"type": "number"} for k in "xyzw"}},
        }},
    },
}).encode()


# -- encoding ----------------------------------------------------------------------------------
def _num(value: float) -> float | None:
    value = float(value)
    return value if math.isfinite(value) else None


def _names(meta: dict, key: str, n: int, column: str) -> list[str]:
    names = list(meta.get(key) or [])
    return names if len(names) == n else [f"{column}[{i}]" for i in range(n)]


def _encode(field: Field, value: np.ndarray, meta: dict) -> object:
    if field.kind == "scalar":
        return _num(value)
    flat = np.asarray(value, dtype=float).reshape(-1)
    if field.kind == "xyz":
        return dict(zip(XYZ, map(_num, flat), strict=True))
    if field.kind == "wrench":
        return dict(zip(WRENCH, map(_num, flat), strict=True))
    if field.kind == "list":
        return [_num(v) for v in flat]
    names = _names(meta, field.names, len(flat), field.column)
    return dict(zip(names, map(_num, flat), strict=True))


def _flexible_index(meta: dict) -> int | None:
    name = meta.get("flexible_thruster") or _flexible_from_text(meta.get("description_text"))
    thrusters = list(meta.get("thrusters") or [])
    return thrusters.index(name) if name in thrusters else None


def _flexible_from_text(text: str | None) -> str | None:
    """The description's ``flexible_thruster`` (a TOML look-up: parsing the whole robot would
    compute its springs' sections, which takes seconds)."""
    if not text:
        return None
    import tomllib

    try:
        value = tomllib.loads(text).get("flexible_thruster")
    except tomllib.TOMLDecodeError:
        return None
    return value if isinstance(value, str) else None


def write_mcap(log: FlightLog, path: str | Path) -> Path:
    """Write ``log`` as MCAP at ``path`` (channels, attachments and metadata: module docstring)."""
    from mcap.writer import CompressionType, Writer

    from flexair import __version__

    arrays = log.arrays()
    if "t" not in arrays or not len(arrays["t"]):
        raise FlexairError("the log has no samples (no 't' column)")
    meta = dict(log.meta)
    flexible = _flexible_index(meta)
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    with path.open("wb") as stream:
        writer = Writer(stream, compression=CompressionType.ZSTD)
        writer.start(profile="", library=f"flexair {__version__}")
        channels: dict[str, tuple[int, tuple[Field, ...]]] = {}
        for topic, (title, fields) in CHANNELS.items():
            present = tuple(f for f in fields if f.column in arrays)
            extra = {"lambda5": _NUMBER} if topic == THRUST5 else None
            if not present and not (topic == THRUST5 and flexible is not None):
                continue
            schema = writer.register_schema(title, "jsonschema", _schema(title, present, extra))
            channels[topic] = (writer.register_channel(topic, "json", schema), present)
        pose = None
        if "position_true" in arrays and "rotation_true" in arrays:
            schema = writer.register_schema("foxglove.PoseInFrame", "jsonschema", POSE_SCHEMA)
            pose = writer.register_channel(POSE, "json", schema)
        extras = sorted(set(arrays) - KNOWN_COLUMNS)
        extra_channel = None
        if extras:
            schema = writer.register_schema("flexair.Extra", "jsonschema", json.dumps(
                {"title": "flexair.Extra", "type": "object"}).encode())
            extra_channel = writer.register_channel(EXTRA, "json", schema)
        _write_messages(writer, arrays, meta, channels, pose, extra_channel, extras, flexible)
        _write_context(writer, meta)
        writer.finish()
    return path


def _write_messages(writer, arrays: dict, meta: dict, channels: dict, pose: int | None,
                    extra_channel: int | None, extras: list[str], flexible: int | None) -> None:
    times = arrays["t"]
    for k, t in enumerate(times):
        ns = int(round(float(t) * 1e9))
        stamp = {"sec": ns // 1_000_000_000, "nsec": ns % 1_000_000_000}

        def emit(channel: int, message: dict, ns: int = ns, k: int = k) -> None:
            writer.add_message(channel, log_time=ns, publish_time=ns, sequence=k,
                               data=json.dumps(message, separators=(",", ":")).encode())

        for topic, (channel, fields) in channels.items():
            message: dict = {"timestamp": stamp, "t": float(t)}
            if topic == THRUST5 and flexible is not None and "thrust_cmd" in arrays:
                message["lambda5"] = _num(arrays["thrust_cmd"][k, flexible])
            for field in fields:
                message[field.key] = _encode(field, arrays[field.column][k], meta)
            emit(channel, message)
        if pose is not None:
            position = arrays["position_true"][k]
            x, y, z, w = rotation_to_quaternion(arrays["rotation_true"][k])
            emit(pose, {"timestamp": stamp, "frame_id": "world", "pose": {
                "position": dict(zip(XYZ, map(float, position), strict=True)),
                "orientation": {"x": x, "y": y, "z": z, "w": w}}})
        if extra_channel is not None:
            message = {"timestamp": stamp, "t": float(t)}
            for name in extras:
                value = np.asarray(arrays[name][k], dtype=float)
                message[name] = (_num(value) if value.ndim == 0
                                 else [_num(v) for v in value.reshape(-1)])
            emit(extra_channel, message)


def _write_context(writer, meta: dict) -> None:
    from flexair.sim.log import _jsonable, without_wall_clock

    text = meta.get("description_text")
    if text:
        writer.add_attachment(0, 0, "robot.toml", "application/toml", text.encode())
    writer.add_attachment(0, 0, "run.json", "application/json",
                          json.dumps(without_wall_clock(meta), indent=2,
                                     default=_jsonable).encode())
    record = {
        "format_version": FORMAT_VERSION,
        "robot": str(meta.get("robot", "")),
        "flexible_thruster": str(meta.get("flexible_thruster")
                                 or _flexible_from_text(text) or ""),
        "control_rate_hz": str(meta.get("control_rate_hz", "")),
    }
    for key in ("thrusters", "lambda_columns", "rigid_joints", "scenario"):
        if key in meta:
            record[key] = json.dumps(meta[key], default=_jsonable)
    writer.add_metadata("flexair", record)


# -- reading -----------------------------------------------------------------------------------
@dataclass
class _Series:
    ns: list[int]
    t: list[float | None]
    messages: list[dict]


def _decode(field: Field, value: object) -> tuple[np.ndarray, list[str] | None]:
    def num(v: object) -> float:
        return float("nan") if v is None else float(v)  # type: ignore[arg-type]

    if field.kind == "scalar":
        return np.array(num(value)), None
    if field.kind in ("xyz", "wrench"):
        keys = XYZ if field.kind == "xyz" else WRENCH
        return np.array([num(value.get(k)) for k in keys]), None  # type: ignore[union-attr]
    if field.kind == "list":
        return np.array([num(v) for v in value]), None  # type: ignore[union-attr]
    names = list(value)  # type: ignore[arg-type]
    return np.array([num(value[n]) for n in names]), names  # type: ignore[index]


def read_mcap(path: str | Path) -> FlightLog:
    """A FlightLog from an MCAP with the channels of the module docstring (any source)."""
    from mcap.reader import make_reader

    path = Path(path)
    if not path.is_file():
        raise FlexairError(f"{path}: no such MCAP file")
    series: dict[str, _Series] = {}
    attachments: dict[str, bytes] = {}
    metadata: dict[str, str] = {}
    try:
        with path.open("rb") as stream:
            reader = make_reader(stream)
            for _, channel, message in reader.iter_messages(topics=list(TOPICS)):
                if channel.message_encoding != "json":
                    raise FlexairError(f"{path}: channel {channel.topic} is "
                                       f"{channel.message_encoding!r}, only 'json' is read")
                body = json.loads(message.data)
                s = series.setdefault(channel.topic, _Series([], [], []))
                s.ns.append(int(message.log_time))
                s.t.append(body.get("t"))
                s.messages.append(body)
            stream.seek(0)
            reader = make_reader(stream)
            attachments = {a.name: a.data for a in reader.iter_attachments()}
            for record in reader.iter_metadata():
                if record.name == "flexair":
                    metadata = dict(record.metadata)
    except FlexairError:
        raise
    except Exception as error:  # the mcap library raises its own, unrelated exception types
        raise FlexairError(f"{path}: not a readable MCAP file: {error}") from None
    if not series:
        raise FlexairError(f"{path}: none of the channels {', '.join(TOPICS)} is present")
    where = ["attachments"]  # what is being decoded, for the one-line error
    try:
        meta = _meta(attachments, metadata)
        columns, names = _columns(series, meta, where)
    except (ValueError, TypeError, AttributeError, KeyError, IndexError) as error:
        problem = " ".join(str(error).split())[:160]
        raise FlexairError(f"{path}: {where[0]}: payload not as documented "
                           f"({type(error).__name__}: {problem})") from None
    for key, value in names.items():
        meta.setdefault(key, value)
    meta.setdefault("source", str(path))
    return FlightLog({name: list(values) for name, values in columns.items()}, meta)


def _meta(attachments: dict[str, bytes], metadata: dict[str, str]) -> dict:
    meta: dict = {}
    if "run.json" in attachments:
        meta = json.loads(attachments["run.json"])
        if not isinstance(meta, dict):
            raise ValueError("the run.json attachment is not a JSON object")
    else:
        for key, value in metadata.items():
            if key in ("thrusters", "lambda_columns", "rigid_joints", "scenario"):
                meta[key] = json.loads(value)
            elif key == "control_rate_hz" and value:
                meta[key] = float(value)
            elif value and key != "format_version":
                meta[key] = value
    if "robot.toml" in attachments:
        meta["description_text"] = attachments["robot.toml"].decode()
    if metadata.get("flexible_thruster"):
        meta.setdefault("flexible_thruster", metadata["flexible_thruster"])
    return meta


def _clock(s: _Series, origin_ns: int) -> np.ndarray:
    if all(t is not None for t in s.t):
        return np.array(s.t, dtype=float)
    return (np.array(s.ns, dtype=np.int64) - origin_ns) / 1e9


def _columns(series: dict[str, _Series], meta: dict, where: list[str] | None = None
             ) -> tuple[dict[str, np.ndarray], dict]:
    where = where if where is not None else [""]
    origin = min(s.ns[0] for s in series.values() if s.ns)
    base_topic = THRUST5 if THRUST5 in series else next(iter(series))
    t = _clock(series[base_topic], origin)
    columns: dict[str, np.ndarray] = {"t": t}
    names: dict[str, list[str]] = {}
    for topic, s in series.items():
        where[0] = topic
        rows: dict[str, list[np.ndarray]] = {}
        if topic == POSE:
            for body in s.messages:
                pose = body.get("pose", {})
                p, o = pose.get("position", {}), pose.get("orientation", {})
                rows.setdefault("pose_position", []).append(
                    np.array([float(p.get(k, 0.0)) for k in XYZ]))
                rows.setdefault("pose_rotation", []).append(quaternion_to_rotation(
                    *(float(o.get(k, 1.0 if k == "w" else 0.0)) for k in "xyzw")).reshape(9))
        elif topic == EXTRA:
            for body in s.messages:
                for key, value in body.items():
                    if key in ("timestamp", "t"):
                        continue
                    where[0] = f"{topic}.{key}"
                    rows.setdefault(key, []).append(np.array(
                        np.nan if value is None else value, dtype=float))
        else:
            fields = {f.key: f for f in CHANNELS[topic][1]}
            if topic == THRUST5:
                fields["lambda5"] = Field("lambda5", "lambda5", "scalar")
            for body in s.messages:
                for key, field in fields.items():
                    if key in body:
                        where[0] = f"{topic}.{key}"
                        value, keys = _decode(field, body[key])
                        rows.setdefault(field.column, []).append(value)
                        if keys is not None and field.names:
                            names.setdefault(field.names, keys)
        clock = _clock(s, origin)
        for column, values in rows.items():
            where[0] = f"{topic} column {column}"
            columns.setdefault(column, _on_clock(np.stack(values), clock, t))
    if "position_true" not in columns and "pose_position" in columns:
        columns["position_true"] = columns["pose_position"]
    if "rotation_true" not in columns and "pose_rotation" in columns:
        columns["rotation_true"] = columns["pose_rotation"]
    columns.pop("pose_position", None)
    columns.pop("pose_rotation", None)
    if "thrust_cmd" in columns and _flexible_index({**meta, **names}) is not None:
        columns.pop("lambda5", None)  # the same numbers as thrust_cmd's flexible column
    return columns, names


def _on_clock(values: np.ndarray, clock: np.ndarray, t: np.ndarray) -> np.ndarray:
    """``values`` sampled at ``clock``, moved onto ``t`` (exactly when the clocks agree)."""
    if len(clock) == len(t) and np.array_equal(clock, t):
        return values
    if len(clock) < 2:
        return np.repeat(values[:1], len(t), axis=0)
    flat = values.reshape(len(values), -1)
    out = np.column_stack([np.interp(t, clock, flat[:, i]) for i in range(flat.shape[1])])
    return out.reshape((len(t),) + values.shape[1:])


__all__ = [
    "CHANNELS",
    "TOPICS",
    "quaternion_to_rotation",
    "read_mcap",
    "rotation_to_quaternion",
    "write_mcap",
]
