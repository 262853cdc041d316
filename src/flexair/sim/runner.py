"""The one simulation loop: physics at its rate, the controller at the control rate.

Per control cycle: read the sensors, estimate the state, let the controller allocate from what the
sensors give (never the true state), send the command, step the physics, log every signal. A
failure (divergence, tilt beyond the limit, a link hitting the ground) ends the run with a reason;
the log is saved on every exit path.
"""

from __future__ import annotations

import time
from collections.abc import Callable
from dataclasses import asdict, dataclass, field, replace
from pathlib import Path

import numpy as np

from flexair.analysis.allocation import allocation_summary
from flexair.analysis.summary import jsonable
from flexair.control import (
    Controller,
    ControllerSettings,
    Estimator,
    EstimatorSettings,
    Setpoint,
)
from flexair.description import Description
from flexair.errors import FlexairError, SimulationError
from flexair.model import MeasuredThrusterPose
from flexair.sim.log import FlightLog
from flexair.sim.plant import Command as PlantCommand
from flexair.sim.plant import Plant, PlantOptions
from flexair.sim.scenario import Scenario, setpoint_height
from flexair.sim.scenario_file import check_scenario

AIRBORNE_M = 0.15  # CoG this far above its resting height: the robot has taken off
STATUS_CODES = {"optimal": 0, "saturated": 1, "solver-failure": 2, "invalid-input": 3}


@dataclass(frozen=True)
class RunSettings:
    controller: ControllerSettings
    seed: int = 0
    thrust5_pose_source: str = "mocap"  # "mocap" (the paper's evaluation) | "model"
    plant: PlantOptions = field(default_factory=PlantOptions)
    estimator: EstimatorSettings = field(default_factory=EstimatorSettings)
    log_qpos: bool = False  # log MuJoCo's full state each cycle (exact replays; large logs)
    checkpoint_s: float | None = None  # save the log every this many simulated seconds


@dataclass
class RunResult:
    status: str  # "ok" | "failed"
    reason: str  # "" when ok; "tilt", "ground_hit", "diverged", "controller: ...", ...
    duration_s: float  # simulated
    wall_time_s: float
    realtime_factor: float
    max_tilt_rad: float
    position_rms_m: float
    log: FlightLog
    out_dir: Path | None = None
    cpu_time_s: float = float("nan")  # the loop's thread CPU time (wall minus preemption)
    allocation: dict = field(default_factory=dict)  # analysis.allocation.allocation_summary

    def summary(self) -> dict:
        return {
            "status": self.status,
            "reason": self.reason,
            "duration": self.duration_s,
            "wall_time": self.wall_time_s,
            "realtime_factor": self.realtime_factor,
            "max_tilt": self.max_tilt_rad,
            "position_rms": self.position_rms_m,
            "allocation": self.allocation,
            "out_dir": str(self.out_dir) if self.out_dir else None,
        }


@dataclass
class CycleContext:
    """What a hook sees each control cycle; it may replace ``controller`` (e.g. re-plan after a
    detected fault) or set ``stop_reason`` to end the run as failed."""

    t: float
    plant: Plant
    controller: Controller
    log: FlightLog
    setpoint: Setpoint
    joint_target: np.ndarray
    truth: object | None = None
    stop_reason: str | None = None


@dataclass
class RunHooks:
    """Extension points of the one run loop, so scenarios with faults, objects or contact
    measurements reuse it instead of copying it."""

    wrap_plant: Callable[[Plant], Plant] | None = None  # e.g. inject actuator or sensor faults
    before_cycle: Callable[[CycleContext], None] | None = None  # before sensors are read
    after_cycle: Callable[[CycleContext], None] | None = None  # after the physics step
    # (t, CoG position at t = 0) -> the setpoint, replacing the scenario's takeoff/landing ramp
    setpoint: Callable[[float, np.ndarray], Setpoint] | None = None


def base_tilt_rad(rotation: np.ndarray) -> float:
    """Angle between the base's z axis and the world's (the failure checks' tilt)."""
    return float(np.arccos(max(-1.0, min(1.0, float(rotation[2, 2])))))  # (np.clip: 5x slower)


def run(
    description: Description,
    scenario: Scenario,
    settings: RunSettings,
    out_dir: str | Path | None = None,
    progress: Callable[[float], None] | None = None,
    hooks: RunHooks | None = None,
    controller_description: Description | None = None,
) -> RunResult:
    """Fly ``scenario``; ``progress`` is called with simulated seconds as the run goes.

    ``controller_description`` (default: ``description``) is what the controller's model is
    built from, for the cases where the paper's controller knows something the plant carries
    differently (a grasped object's mass entered into the model beforehand).
    """
    hooks = hooks or RunHooks()
    check_scenario(scenario, description)
    if settings.thrust5_pose_source not in ("mocap", "model"):
        raise FlexairError("thrust5_pose_source must be 'mocap' or 'model'")
    plant_options = settings.plant
    if scenario.objects:
        plant_options = replace(plant_options, objects=tuple(scenario.objects))
    plant = Plant(description, seed=settings.seed, options=plant_options)
    if hooks.wrap_plant is not None:
        plant = hooks.wrap_plant(plant)
    controller = Controller(controller_description or description, settings.controller)
    estimator = Estimator(settings.estimator)
    model = controller.model
    built = plant.built
    # name-based maps between the controller's layout order and the plant's actuator order
    thrust_order = np.array([model.layout.names.index(n) for n in built.thrusters])
    gimbal_order = np.array([model.layout.names.index(n) for n in built.vectoring], dtype=int)
    rigid_names = list(built.rigid_joints)
    flexible_thruster = description.flexible_thruster

    joints = {**description.initial_joint_angles(), **scenario.initial_joints}
    if scenario.start_on_ground:
        plant.reset(joints, on_ground=True)
    else:
        plant.reset(joints, on_ground=False, position_m=(0.0, 0.0, scenario.start_height_m))
    control_period = 1.0 / settings.controller.rate_hz
    steps_per_cycle = max(1, int(round(control_period / plant.dt)))
    if abs(steps_per_cycle * plant.dt - control_period) > 1e-9 * control_period + 1e-12:
        # else the loop would fly at another rate than the one it logs
        raise SimulationError(f"controller rate {settings.controller.rate_hz:g} Hz is not the "
                              f"physics rate {1.0 / plant.dt:g} Hz divided by a whole number")
    truth0 = plant.true_state()
    ground_cog_z = float(truth0.com_position_m[2])
    setpoint = Setpoint(position_m=truth0.com_position_m.copy())
    joint_target = np.array([joints[n] for n in rigid_names])
    bend_target = np.zeros(len(built.tendon_links))
    commanded_virtual: dict[str, float] = {n: 0.0 for n in model.commanded_virtual}
    pending_joint_moves = sorted(scenario.joint_moves, key=lambda m: m.t_s)
    pending_bends = sorted(scenario.bend_moves, key=lambda m: m.t_s)

    log = FlightLog(meta={
        "robot": description.name,
        "description_text": description.text,
        "scenario": scenario.to_dict(),
        "settings": {"controller": asdict(settings.controller), "seed": settings.seed,
                     "thrust5_pose_source": settings.thrust5_pose_source},
        "thrusters": list(model.layout.names),
        "lambda_columns": model.layout.column_labels(),
        "rigid_joints": rigid_names,
        "tendon_links": list(built.tendon_links),
        "control_rate_hz": settings.controller.rate_hz,
    })
    status, reason = "ok", ""
    n_cycles = int(round(scenario.duration_s / control_period))
    context = CycleContext(0.0, plant, controller, log, setpoint, joint_target)
    wall_start, cpu_start = time.perf_counter(), time.thread_time()
    t = 0.0
    airborne = not scenario.start_on_ground
    last_checkpoint = 0.0
    try:
        for k in range(n_cycles):
            t = plant.time_s  # the plant's clock: exact on its step grid
            while pending_joint_moves and pending_joint_moves[0].t_s <= t + 1e-9:
                move = pending_joint_moves.pop(0)
                for name, value in move.targets.items():
                    if name not in rigid_names:
                        raise FlexairError(f"scenario {scenario.name}: unknown joint {name!r}")
                    joint_target[rigid_names.index(name)] = value
            while pending_bends and pending_bends[0].t_s <= t + 1e-9:
                bend = pending_bends.pop(0)
                bend_target[list(built.tendon_links).index(bend.link)] = bend.total_rad
                commanded_virtual.update(model.bend_shares(bend.link, bend.total_rad))

            context.t = t
            if hooks.before_cycle is not None:
                hooks.before_cycle(context)
                controller = context.controller
            reading = plant.sensors(t)
            estimate = estimator.update(t, reading.gyro_rad_s, reading.accel_m_s2,
                                        reading.mocap_time_s, reading.base_position_m,
                                        reading.base_rotation)
            if hooks.setpoint is not None:
                setpoint = context.setpoint = hooks.setpoint(t, truth0.com_position_m)
            else:
                setpoint.position_m = np.array([truth0.com_position_m[0],
                                                truth0.com_position_m[1],
                                                setpoint_height(scenario, t, ground_cog_z)])
            measured_angles = dict(zip(rigid_names, reading.joint_angles_rad, strict=True))
            measured_angles.update(commanded_virtual)
            measured = None
            if (settings.thrust5_pose_source == "mocap" and flexible_thruster
                    and np.isfinite(reading.u5_base).all()):
                measured = {flexible_thruster: MeasuredThrusterPose(
                    reading.thrust5_position_base_m, reading.u5_base)}
            if not estimator.initialised:
                command = None
                plant.apply(PlantCommand(np.zeros(len(built.thrusters))))
            else:
                command = controller.step(t, estimate, measured_angles, setpoint, measured)
                plant.apply(PlantCommand(
                    thrust_n=command.thrust_n[thrust_order],
                    gimbal_rad=command.gimbal_rad[gimbal_order] if len(gimbal_order) else None,
                    joint_target_rad=joint_target,
                    bend_rad=bend_target if len(bend_target) else None,
                ))
            truth = plant.true_state()
            _log_cycle(log, t, setpoint, estimate, truth, command, controller, reading,
                       joint_target, bend_target)
            if settings.log_qpos:
                log.append(qpos=truth.qpos)
            plant.step(steps_per_cycle)
            if hooks.after_cycle is not None:
                context.truth = truth
                hooks.after_cycle(context)
                if context.stop_reason:
                    status, reason = "failed", context.stop_reason
                    break
            failure = plant.failure()
            airborne = airborne or truth.com_position_m[2] > ground_cog_z + AIRBORNE_M
            # resting on the ground before takeoff is not a crash; touching it after is
            if failure is not None and not (failure == "ground_hit" and not airborne):
                status, reason = "failed", failure
                break
            if progress is not None and k % 20 == 0:
                progress(t)
            if (out_dir is not None and settings.checkpoint_s
                    and t - last_checkpoint >= settings.checkpoint_s):
                log.meta["result"] = {"status": "running", "reason": "", "duration": t}
                log.checkpoint(out_dir)
                last_checkpoint = t
        t = min(scenario.duration_s, (k + 1) * control_period) if n_cycles else 0.0
    except KeyboardInterrupt:
        status, reason = "failed", "interrupted"
        raise
    except FlexairError as error:
        status, reason = "failed", f"error: {error}"
    except Exception as error:  # a bug: record it in the saved log, then let it surface
        status, reason = "failed", f"exception: {error!r}"
        raise
    finally:
        wall = time.perf_counter() - wall_start
        result = _finish(log, scenario, status, reason, t, wall)
        result.cpu_time_s = time.thread_time() - cpu_start
        if len(log.array("t")):
            try:
                result.allocation = jsonable(allocation_summary(
                    log.arrays(), controller.model.layout, settings.controller.rate_hz,
                    scenario.settle_time_s))
            except (ValueError, KeyError, IndexError) as error:  # e.g. a hook changed the layout
                result.allocation = {"error": str(error)}
        log.meta["result"] = {k: v for k, v in result.summary().items() if k != "out_dir"}
        if out_dir is not None:
            log.save(out_dir)
            result.out_dir = Path(out_dir)
    return result


def _log_cycle(log: FlightLog, t, setpoint, estimate, truth, command, controller, reading,
               joint_target, bend_target) -> None:
    n_thrusters = controller.model.layout.n_thrusters
    n_columns = controller.model.layout.n_columns
    if command is None:
        thrust = np.zeros(n_thrusters)
        gimbal = np.zeros(n_thrusters)
        lam = np.zeros(n_columns)
        wrench = np.zeros(6)
        status, null, q_updated, divergence = -1, 0.0, 0, 0
    else:
        thrust, gimbal, lam, wrench = (command.thrust_n, command.gimbal_rad, command.lambda_full,
                                       command.wrench)
        status = STATUS_CODES.get(command.status, 9)
        null, q_updated, divergence = command.nullspace_norm, command.q_updated, command.divergence
    u5 = reading.u5_base
    log.append(
        t=t,
        setpoint=setpoint.position_m,
        position_est=estimate.position_m,
        position_true=truth.base_position_m,
        cog_true=truth.com_position_m,
        tilt_true=base_tilt_rad(truth.base_rotation),
        rotation_true=truth.base_rotation.reshape(9),
        thrust_cmd=thrust,
        gimbal_cmd=gimbal,
        lambda_full=lam,
        wrench_cmd=wrench,
        alloc_status=status,
        nullspace_norm=null,
        divergence=divergence,
        q_updated=q_updated,
        joints_measured=reading.joint_angles_rad,
        joints_target=joint_target,
        bend_true=truth.bend_rad,  # tendon links' total bend (the shape check reads these)
        bend_target=bend_target,
        psi_roll_true=truth.psi_roll_rad,
        psi_roll_mocap=float(np.arctan2(reading.thrust5_rotation[2, 1],
                                        reading.thrust5_rotation[2, 2])),
        u5_mocap=u5,
        p5_true_base=truth.thrust5_position_base_m,
        u5_true_base=truth.u5_base,
        thrust_true=truth.thrust_n,
        loop_error_m=truth.loop_error_m,
    )


def _finish(log: FlightLog, scenario: Scenario, status: str, reason: str, duration: float,
            wall: float) -> RunResult:
    t = log.array("t")
    max_tilt, position_rms = float("nan"), float("nan")
    if len(t):
        after = t >= min(scenario.settle_time_s, t[-1])
        tilt = log.array("tilt_true")[after]
        error = log.array("cog_true")[after] - log.array("setpoint")[after]
        if len(tilt):
            max_tilt = float(np.max(tilt))
            position_rms = float(np.sqrt(np.mean(np.sum(error**2, axis=1))))
    return RunResult(status, reason, float(duration), wall,
                     float(duration / wall) if wall > 0 else float("nan"), max_tilt,
                     position_rms, log)
