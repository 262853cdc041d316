"""Fly a scenario with a fault schedule: the runner's loop, composed around ``FaultyPlant``.

``flexair.sim.runner.run`` builds its own plant, so it cannot take a wrapped one; this loop
repeats its per-cycle steps (sensors -> estimator -> controller -> plant) with the same pieces
and adds the two things a fault needs: the wrapper between controller and plant, and the
re-plan of the allocation ``detection_delay_s`` after each thruster fault. It keeps only the
few traces that decide survival, so a shortened flight stays cheap.
"""

from __future__ import annotations

import time
from dataclasses import dataclass, field

import numpy as np

from flexair.control import Controller, ControllerSettings, Estimator, Setpoint
from flexair.description import Description
from flexair.errors import FlexairError
from flexair.faults.plant import FaultyPlant
from flexair.faults.replan import margins_of, replanned_controller
from flexair.faults.schedule import FaultSchedule
from flexair.model import MeasuredThrusterPose
from flexair.model.wrench_space import WrenchMargins
from flexair.sim.plant import Command as PlantCommand
from flexair.sim.plant import Plant
from flexair.sim.runner import RunSettings
from flexair.sim.scenario import Scenario, setpoint_height

# After the fault the CoG may stray this far from its setpoint before the flight counts as lost
# (a robot 0.5 m off its hover point indoors has hit something or is about to).
POSITION_LIMIT_M = 0.5


@dataclass
class FaultFlight:
    """What happened: survived or not, why, and the figures that decide it."""

    label: str
    robot: str
    survived: bool
    reason: str  # "" | plant failure ("tilt", "ground_hit", "diverged") | "position" | "error: ..."
    fault_time_s: float
    duration_s: float
    max_tilt_after_rad: float
    max_position_error_after_m: float
    margins_before: WrenchMargins | None
    margins_after: WrenchMargins | None
    replans: list[float] = field(default_factory=list)  # times the allocation was re-planned
    joints_end_rad: dict[str, float] = field(default_factory=dict)  # measured, last cycle
    wall_time_s: float = 0.0

    @property
    def deciding_figure(self) -> str:
        """The one number behind the verdict, as text."""
        if self.reason and self.reason != "position":
            return f"{self.reason} at t={self.duration_s:.2f} s"
        return (f"max |e| {self.max_position_error_after_m:.3f} m "
                f"(limit {POSITION_LIMIT_M} m), max tilt {self.max_tilt_after_rad:.3f} rad")


def _tilt(rotation: np.ndarray) -> float:
    return float(np.arccos(np.clip(rotation[2, 2], -1.0, 1.0)))


def fly(description: Description, scenario: Scenario, schedule: FaultSchedule,
        settings: RunSettings | None = None, label: str | None = None) -> FaultFlight:
    """Fly ``scenario`` with ``schedule`` applied; never raises for a flight that goes wrong."""
    settings = settings or RunSettings(ControllerSettings.from_description(description))
    plant = FaultyPlant(Plant(description, seed=settings.seed, options=settings.plant), schedule)
    controller = Controller(description, settings.controller)
    estimator = Estimator(settings.estimator)
    built = plant.built
    names = controller.model.layout.names
    thrust_order = np.array([names.index(n) for n in built.thrusters])
    gimbal_order = np.array([names.index(n) for n in built.vectoring], dtype=int)
    rigid_names = list(built.rigid_joints)
    joints = {**description.initial_joint_angles(), **scenario.initial_joints}
    if scenario.start_on_ground:
        plant.reset(joints, on_ground=True)
    else:
        plant.reset(joints, on_ground=False, position_m=(0.0, 0.0, scenario.start_height_m))
    period = 1.0 / settings.controller.rate_hz
    steps = max(1, int(round(period / plant.dt)))
    truth0 = plant.true_state()
    ground_z = float(truth0.com_position_m[2])
    joint_target = np.array([joints[n] for n in rigid_names])
    moves = sorted(scenario.joint_moves, key=lambda m: m.t_s)
    pending = sorted(schedule.thruster_faults, key=lambda f: f.t_s)
    fault_time = schedule.first_time_s
    margins_before: WrenchMargins | None = None
    replans: list[float] = []
    max_tilt, max_error, reason, t = 0.0, 0.0, "", 0.0
    joints_end: dict[str, float] = {}
    wall = time.perf_counter()
    try:
        for _ in range(int(round(scenario.duration_s / period))):
            t = plant.time_s
            while moves and moves[0].t_s <= t + 1e-9:
                for name, value in moves.pop(0).targets.items():
                    joint_target[rigid_names.index(name)] = value
            if margins_before is None and t + 1e-9 >= fault_time:
                margins_before = margins_of(controller)
            while pending and pending[0].t_s + schedule.detection_delay_s <= t + 1e-9:
                controller = replanned_controller(controller, pending.pop(0))
                replans.append(t)
            reading = plant.sensors(t)
            estimate = estimator.update(t, reading.gyro_rad_s, reading.accel_m_s2,
                                        reading.mocap_time_s, reading.base_position_m,
                                        reading.base_rotation)
            setpoint = Setpoint(position_m=np.array([
                truth0.com_position_m[0], truth0.com_position_m[1],
                setpoint_height(scenario, t, ground_z)]))
            angles = dict(zip(rigid_names, reading.joint_angles_rad, strict=True))
            joints_end = {name: float(value) for name, value in angles.items()}
            measured = None
            if description.flexible_thruster and np.all(np.isfinite(reading.u5_base)):
                measured = {description.flexible_thruster: MeasuredThrusterPose(
                    reading.thrust5_position_base_m, reading.u5_base)}
            if not estimator.initialised:
                plant.apply(PlantCommand(np.zeros(len(built.thrusters))))
            else:
                command = controller.step(t, estimate, angles, setpoint, measured)
                plant.apply(PlantCommand(
                    thrust_n=command.thrust_n[thrust_order],
                    gimbal_rad=command.gimbal_rad[gimbal_order] if len(gimbal_order) else None,
                    joint_target_rad=joint_target))
            truth = plant.true_state()
            plant.step(steps)
            if t >= fault_time:
                max_tilt = max(max_tilt, _tilt(truth.base_rotation))
                error = truth.com_position_m - setpoint.position_m
                max_error = max(max_error, float(np.sqrt(error.dot(error))))
            failure = plant.failure()
            if failure is not None:
                reason = failure
                break
            if t >= fault_time and max_error > POSITION_LIMIT_M:
                reason = "position"
                break
    except FlexairError as error:
        reason = f"error: {error}"
    return FaultFlight(
        label=label or schedule.label, robot=description.name, survived=not reason,
        reason=reason, fault_time_s=fault_time, duration_s=t,
        max_tilt_after_rad=max_tilt, max_position_error_after_m=max_error,
        margins_before=margins_before, margins_after=margins_of(controller), replans=replans,
        joints_end_rad=joints_end, wall_time_s=time.perf_counter() - wall)
