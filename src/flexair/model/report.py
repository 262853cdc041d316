"""A plain-data summary of a robot's model (what ``flexair model --json`` prints)."""

from __future__ import annotations

from collections.abc import Mapping

import numpy as np

from flexair.description import Description, load_robot
from flexair.errors import FlexairError
from flexair.model.robot import ModelState, RobotModel
from flexair.model.wrench_space import hover_wrench, wrench_margins


def model_summary(
    robot: str | Description, joint_angles: Mapping[str, float] | None = None
) -> dict:
    description = robot if isinstance(robot, Description) else load_robot(robot)
    model = RobotModel(description)
    angles = description.initial_joint_angles()
    for name, value in (joint_angles or {}).items():
        if name not in model.rigid_joint_names and name not in model.commanded_virtual:
            known = ", ".join(model.rigid_joint_names + model.commanded_virtual)
            raise FlexairError(f"unknown joint {name!r} (settable joints: {known})")
        angles[name] = value
    state = ModelState(model).update(angles)
    layout = model.layout
    thrusters = []
    for i, name in enumerate(layout.names):
        entry = {
            "name": name,
            "p": state.positions_m[i].tolist(),
            "sigma": float(layout.sigma_m[i]),
        }
        if layout.vectoring[i]:
            entry["uz"] = state.axes_z[i].tolist()
            entry["uy"] = state.axes_y[i].tolist()
            cols = layout.columns[i]
            entry["bounds"] = {
                "z": [float(layout.lower_n[cols[0]]), float(layout.upper_n[cols[0]])],
                "y": [float(layout.lower_n[cols[1]]), float(layout.upper_n[cols[1]])],
            }
        else:
            entry["u"] = state.axes_z[i].tolist()
            col = layout.columns[i][0]
            entry["bounds"] = [float(layout.lower_n[col]), float(layout.upper_n[col])]
        thrusters.append(entry)
    hover = hover_wrench(model.total_mass_kg)
    margins = wrench_margins(
        state.Q, layout.lower_n, layout.upper_n, model.controllable_rows, hover
    )
    summary = {
        "robot": description.name,
        "summary": description.summary,
        "mass": model.total_mass_kg,
        "cog": state.cog_base_m.tolist(),
        "inertia": state.inertia_kg_m2.tolist(),
        "joints": {n: float(state.q[i]) for i, n in enumerate(model.rigid_joint_names)},
        "thrusters": thrusters,
        "Q": state.Q.tolist(),
        "Q_columns": layout.column_labels(),
        "controllable_rows": list(model.controllable_rows),
        "virtual_joints": state.virtual_joint_angles(),
        "closure_error": {
            "position": state.closure.position_error_m,
            "angle": state.closure.angle_error_rad,
        },
        "wrench_margins": margins.to_dict(),
        "tracked_thrusters": list(description.tracked_thrusters),
        "wrench_margins_without": {},  # tracked thruster -> the margins without it
    }
    for name in description.tracked_thrusters:
        keep = np.ones(layout.n_columns, dtype=bool)
        keep[list(layout.columns_of(name))] = False
        without = wrench_margins(
            state.Q[:, keep],
            layout.lower_n[keep],
            layout.upper_n[keep],
            model.controllable_rows,
            hover,
        )
        summary["wrench_margins_without"][name] = without.to_dict()
    return summary
