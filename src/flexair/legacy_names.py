"""Older spellings flexair still reads, in one table.

Before tracked thrusters (flexair < 0.6) a robot had one flexible thruster, named in files and
logs as the paper names its own: thrust5, its command lambda5, its roll psi_roll, its axis u5
and position p5. Today's names are generic (any number of tracked thrusters, ``tracked_*``;
``lambda`` and ``psi_roll`` per tracked thruster). Files, logs and command lines written with the
older names keep working: each reader asks ``current(where, name)`` for today's spelling, and
nothing else in flexair knows the old ones. ``where`` says in which kind of file or input the
name is written:

- ``log column``: a flight log's column (``flexair.log.legacy`` renames them on read).
- ``sweep metric``: a sweep file's ``metrics`` (``lambda5.peak_amplitude`` is today's
  ``lambda.peak_amplitude``: the part before the first dot is looked up).
- ``sweep parameter``: a sweep file's ``[axes]``/``[fixed]`` path.
- ``bag mapping``: a ROS bag mapping's top-level table.
- ``option``: a command-line option (accepted, not listed in the help).
"""

from __future__ import annotations

ALIASES: dict[str, dict[str, str]] = {
    "log column": {"psi_roll_true": "tracked_roll_true", "psi_roll_mocap": "tracked_roll_mocap",
                   "u5_mocap": "tracked_axis_mocap", "u5_true_base": "tracked_axis_true_base",
                   "p5_true_base": "tracked_position_true_base",
                   "lambda5": "tracked_thrust_cmd"},
    "sweep metric": {"lambda5": "lambda", "lambda5_mean": "lambda_mean"},
    "sweep parameter": {"run.thrust5_pose_source": "run.tracked_pose_source"},
    "bag mapping": {"thrust5_pose": "tracked_pose"},
    "option": {"--thrust5-pose": "--tracked-pose"},
}


def current(where: str, name: str) -> str:
    """Today's spelling of ``name`` written in ``where`` (``name`` itself when it is not an
    older one). A dotted name not in the table is looked up by its part before the first dot."""
    table = ALIASES[where]
    if name in table:
        return table[name]
    head, dot, rest = name.partition(".")
    if dot and head in table:
        return f"{table[head]}.{rest}"
    return name


def older(where: str, name: str) -> list[str]:
    """The older spellings of today's ``name`` in ``where`` (those ``current`` maps to it)."""
    return [old for old, new in ALIASES[where].items() if new == name]


__all__ = ["ALIASES", "current", "older"]
