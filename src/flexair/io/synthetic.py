"""A synthetic flight: every column the simulator logs, with a known oscillation, no physics.

For trying the tools that read flights (``flexair analyze``, ``animate``, an MCAP layout in
Foxglove) and for their tests, without waiting for a simulation: each tracked thruster's lambda
and psi_roll oscillate at ``frequency_hz``, so the expected FFT peak is known; the robot holds
its hover shape.
"""

from __future__ import annotations

import numpy as np

from flexair.description import Description
from flexair.log import FlightLog
from flexair.model import ModelState, RobotModel


def synthetic_flight(description: Description, duration_s: float = 8.0, rate_hz: float = 200.0,
                     frequency_hz: float = 3.0, lambda_amplitude_n: float = 0.5,
                     psi_roll_amplitude_rad: float = 0.02) -> FlightLog:
    """A FlightLog with the runner's columns and meta (plus one extra column, ``custom_signal``).

    For the j-th tracked thruster (from 0), its command lambda = 6 N + (j + 1) a sin(2 pi f t)
    and its roll psi_roll = (j + 1) b sin(2 pi f t + 0.3) (so two tracked thrusters are told
    apart); the base drifts along x at 2 cm/s and yaws at 0.1 rad/s; five rows of
    ``tracked_axis_mocap`` are NaN (a motion-capture dropout).
    """
    model = RobotModel(description)
    state = ModelState(model).update(description.initial_joint_angles())
    names = list(model.layout.names)
    tracked = list(description.tracked_thrusters)
    columns = [names.index(name) for name in tracked]
    scale = np.arange(1.0, len(tracked) + 1.0)
    rigid = list(model.rigid_joint_names)
    hover_angles = [description.initial_joint_angles()[n] for n in rigid]
    positions = np.array([state.thruster_pose_base(name).position_m
                          for name in tracked]).reshape(-1, 3)
    log = FlightLog(meta={
        "robot": description.name,
        "description_text": description.text,
        "scenario": {"name": "synthetic", "duration_s": duration_s, "settle_time_s": 1.0,
                     "analysis_window_s": [1.0, duration_s], "bend_moves": []},
        "thrusters": names,
        "tracked_thrusters": tracked,
        "lambda_columns": model.layout.column_labels(),
        "rigid_joints": rigid,
        "control_rate_hz": rate_hz,
    })
    for k in range(int(round(duration_s * rate_hz))):
        t = k / rate_hz
        wave = float(np.sin(2 * np.pi * frequency_hz * t))
        thrust = np.full(len(names), 9.0)
        thrust[columns] = 6.0 + scale * lambda_amplitude_n * wave
        yaw = 0.1 * t
        rotation = np.array([[np.cos(yaw), -np.sin(yaw), 0.0], [np.sin(yaw), np.cos(yaw), 0.0],
                             [0.0, 0.0, 1.0]])
        axis = np.full(3, np.nan) if 100 <= k < 105 else np.array([0.0, 0.01 * wave, 1.0])
        roll = scale * psi_roll_amplitude_rad * np.sin(2 * np.pi * frequency_hz * t + 0.3)
        log.append(
            t=t, setpoint=[0.0, 0.0, 1.0], position_est=[0.01, 0.0, 1.0],
            position_true=[0.02 * t, 0.0, 1.0], cog_true=[0.3, 0.4, 1.0],
            tilt_true=0.01 * abs(wave), rotation_true=rotation.reshape(9),
            thrust_cmd=thrust, gimbal_cmd=np.zeros(len(names)),
            lambda_full=np.linspace(1.0, 2.0, model.layout.n_columns) + wave,
            wrench_cmd=[0.0, 0.0, 45.3, 0.01 * wave, 0.0, 0.0], alloc_status=0,
            nullspace_norm=0.1, q_updated=float(k % 10 == 0),
            joints_measured=hover_angles, joints_target=hover_angles,
            tracked_roll_true=roll, tracked_roll_mocap=scale * psi_roll_amplitude_rad * wave,
            tracked_axis_mocap=np.tile(axis, (len(tracked), 1)),
            tracked_position_true_base=positions,
            tracked_axis_true_base=np.tile([0.0, 0.0, 1.0], (len(tracked), 1)),
            thrust_true=thrust,
            loop_error_m=1e-6, custom_signal=[wave, -wave],
        )
    return log


__all__ = ["synthetic_flight"]
