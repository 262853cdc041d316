"""A small flight loop for manipulation: ``runner.run``'s loop with a setpoint profile and hooks.

Why not ``runner.run``: the manipulation scenarios need a setpoint that is not the takeoff ramp
(an upward acceleration with feed-forward, a low hover then a lift), a controller model that may
differ from the plant (a grasped object's mass "incorporated into the robot model beforehand",
while the plant carries the real object as a free body), and a per-cycle look at the plant's
contacts and objects. The loop below reuses Plant, Controller and Estimator exactly as
``runner.run`` does (sensors -> estimate -> controller -> plant command), logs the same core
columns, and adds what the hooks return.
"""

from __future__ import annotations

import time
from collections.abc import Callable
from dataclasses import dataclass, field, replace

import numpy as np

from flexair.control import Controller, ControllerSettings, Estimator, Setpoint
from flexair.description import Description
from flexair.description.schema import PointMass
from flexair.errors import FlexairError
from flexair.model import MeasuredThrusterPose
from flexair.sim.log import FlightLog
from flexair.sim.plant import Command as PlantCommand
from flexair.sim.plant import Plant, PlantOptions
from flexair.sim.runner import STATUS_CODES
from flexair.sim.world import WorldObject

#: setpoint profile: t -> (position offset, velocity, acceleration) of the CoG, world frame,
#: the offset taken from the CoG's position at t = 0
Profile = Callable[[float], tuple[np.ndarray, np.ndarray, np.ndarray]]
#: per-cycle hook: (t, plant) -> extra log columns; may return {"abort": reason} to stop
Hook = Callable[[float, Plant], dict]


@dataclass(frozen=True)
class FlightPlan:
    duration_s: float
    profile: Profile
    joint_moves: tuple[tuple[float, dict], ...] = ()  # (t, {joint: target rad})
    start_on_ground: bool = False
    start_height_m: float = 1.0
    objects: tuple[WorldObject, ...] = ()
    initial_joints: dict = field(default_factory=dict)
    model_switch_s: float | None = None  # from then on the controller uses ``model_after``


@dataclass
class FlightResult:
    status: str  # "ok" | "failed"
    reason: str
    duration_s: float
    wall_time_s: float
    log: FlightLog


def smooth_step(t: float, t0: float, duration: float, distance: float
                ) -> tuple[float, float, float]:
    """Position, velocity and acceleration of a smoothstep move of ``distance`` from t0."""
    x = min(max((t - t0) / duration, 0.0), 1.0)
    inside = 0.0 < (t - t0) < duration
    pos = distance * x * x * (3.0 - 2.0 * x)
    vel = distance * 6.0 * x * (1.0 - x) / duration if inside else 0.0
    acc = distance * 6.0 * (1.0 - 2.0 * x) / duration**2 if inside else 0.0
    return pos, vel, acc


def vertical_profile(moves: tuple[tuple[float, float, float], ...]) -> Profile:
    """A CoG height profile: a sum of smoothstep moves (t0 s, duration s, distance m)."""

    def profile(t: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        z = np.zeros(3)
        for t0, duration, distance in moves:
            z += smooth_step(t, t0, duration, distance)
        return np.array([0.0, 0.0, z[0]]), np.array([0.0, 0.0, z[1]]), np.array([0.0, 0.0, z[2]])

    return profile


def without_thruster(description: Description, name: str) -> Description:
    """The robot with thruster ``name`` removed; its unit's mass stays (it is part of a link)."""
    thrusters = tuple(t for t in description.thrusters if t.name != name)
    if len(thrusters) == len(description.thrusters):
        raise FlexairError(f"{description.name} has no thruster {name!r}")
    flexible = None if description.flexible_thruster == name else description.flexible_thruster
    return replace(description, thrusters=thrusters, flexible_thruster=flexible,
                   name=f"{description.name}-without-{name}",
                   summary=f"{description.summary} [without {name}]")


def with_payload(description: Description, link: str, position_m: tuple[float, float, float],
                 mass_kg: float, name: str = "payload") -> Description:
    """The robot with a point mass added: a grasped object's mass known beforehand."""
    mass = PointMass(name, link, tuple(float(v) for v in position_m), float(mass_kg))
    return replace(description, masses=description.masses + (mass,),
                   summary=f"{description.summary} [+{mass_kg:g} kg {name}]")


def fly(plant_description: Description, plan: FlightPlan, settings: ControllerSettings,
        *, model_description: Description | None = None, seed: int = 0,
        hook: Hook | None = None, plant_options: PlantOptions | None = None,
        model_after: Description | None = None) -> FlightResult:
    """Fly ``plan``: the plant is ``plant_description``, the controller's model the other.

    With ``plan.model_switch_s`` and ``model_after`` the controller is rebuilt on that model at
    that time (e.g. a grasped object's known mass added once the grasp is closed); the pose
    controller, with its integrators, carries over. Both models must have the same thrusters.

    Failure: ``plant.failure()`` (divergence, base tilt > 1 rad, a non-leg geom on the ground
    after takeoff) or the hook's ``abort``. Thrust5's pose comes from motion capture as in
    ``runner.run``'s default.
    """
    options = plant_options or PlantOptions()
    if plan.objects:
        options = replace(options, objects=tuple(plan.objects))
    plant = Plant(plant_description, seed=seed, options=options)
    controller = Controller(model_description or plant_description, settings)
    estimator = Estimator()
    model = controller.model
    built = plant.built
    thrust_order = np.array([model.layout.names.index(n) for n in built.thrusters])
    gimbal_order = np.array([model.layout.names.index(n) for n in built.vectoring], dtype=int)
    rigid_names = list(built.rigid_joints)
    flexible_thruster = plant_description.flexible_thruster
    joints = {**plant_description.initial_joint_angles(), **plan.initial_joints}
    if plan.start_on_ground:
        plant.reset(joints, on_ground=True)
    else:
        plant.reset(joints, on_ground=False, position_m=(0.0, 0.0, plan.start_height_m))
    period = 1.0 / settings.rate_hz
    steps = max(1, int(round(period / plant.dt)))
    truth0 = plant.true_state()
    origin = truth0.com_position_m.copy()
    ground_z = float(origin[2])
    joint_target = np.array([joints[n] for n in rigid_names])
    pending = sorted(plan.joint_moves, key=lambda m: m[0])
    log = FlightLog(meta={"robot": plant_description.name,
                          "model_robot": (model_description or plant_description).name,
                          "thrusters": list(model.layout.names), "rigid_joints": rigid_names})
    status, reason = "ok", ""
    airborne = not plan.start_on_ground
    wall = time.perf_counter()
    n_cycles = int(round(plan.duration_s / period))
    t = 0.0
    switch_at = plan.model_switch_s if model_after is not None else None
    for _ in range(n_cycles):
        t = plant.time_s
        if switch_at is not None and t >= switch_at - 1e-9:
            switched = Controller(model_after, settings)
            if switched.model.layout.names != model.layout.names:
                raise FlexairError("model_after must have the same thrusters")
            switched.pose = controller.pose
            controller, model, switch_at = switched, switched.model, None
            log.meta["model_switched_at_s"] = t
        while pending and pending[0][0] <= t + 1e-9:
            for name, value in pending.pop(0)[1].items():
                joint_target[rigid_names.index(name)] = value
        reading = plant.sensors(t)
        estimate = estimator.update(t, reading.gyro_rad_s, reading.accel_m_s2,
                                    reading.mocap_time_s, reading.base_position_m,
                                    reading.base_rotation)
        offset, velocity, acceleration = plan.profile(t)
        setpoint = Setpoint(position_m=origin + offset, velocity_m_s=velocity,
                            acceleration_m_s2=acceleration)
        measured_angles = dict(zip(rigid_names, reading.joint_angles_rad, strict=True))
        measured = None
        if flexible_thruster and np.all(np.isfinite(reading.u5_base)):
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
                joint_target_rad=joint_target))
        truth = plant.true_state()
        extra = hook(t, plant) if hook is not None else {}
        abort = extra.pop("abort", None)
        upper = np.array(model.layout.upper_n)
        thrust = command.thrust_n if command is not None else np.zeros(model.layout.n_thrusters)
        log.append(
            t=t, setpoint=setpoint.position_m, cog_true=truth.com_position_m,
            position_true=truth.base_position_m,
            tilt_true=float(np.arccos(np.clip(truth.base_rotation[2, 2], -1.0, 1.0))),
            thrust_cmd=thrust,
            lambda_full=command.lambda_full if command is not None else np.zeros(len(upper)),
            wrench_cmd=command.wrench if command is not None else np.zeros(6),
            alloc_status=STATUS_CODES.get(command.status, 9) if command is not None else -1,
            joints_measured=reading.joint_angles_rad, joints_target=joint_target,
            thrust_true=truth.thrust_n, **extra)
        plant.step(steps)
        failure = plant.failure()
        airborne = airborne or truth.com_position_m[2] > ground_z + 0.02
        if failure is not None and not (failure == "ground_hit" and not airborne):
            status, reason = "failed", failure
            break
        if abort:
            status, reason = "failed", str(abort)
            break
    return FlightResult(status, reason, plant.time_s, time.perf_counter() - wall, log)
