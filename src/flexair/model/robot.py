"""The controller's robot model: joint angles in, CoG, inertia, p_i, u_i, sigma_i and Q out.

``RobotModel`` (immutable, built once from a Description) and ``ModelState`` (a small mutable
workspace updated in place at the allocation-matrix rate) follow Pinocchio's Model/Data split.
Everything is expressed in the CoG frame: origin at the CoG, axes of the base link (paper IV).
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass

import numpy as np

from flexair.description import Description, load_robot
from flexair.errors import FlexairError, LoopClosureError
from flexair.model.closure import ClosureResult, LoopStructure, compile_loop, solve_closure
from flexair.model.kinematics import KinematicModel, Poses, compile_kinematics, forward_kinematics
from flexair.model.small_vectors import einsum
from flexair.model.thrust import ThrustLayout, allocation_matrix, thrust_layout

_IDENTITY3 = np.eye(3)
_IDENTITY3.setflags(write=False)


@dataclass(frozen=True)
class ThrusterMount:
    body: int
    position_m: np.ndarray  # in the body frame
    axis: np.ndarray  # thrust axis at zero gimbal angle, body frame
    axis_y: np.ndarray  # horizontal virtual axis (gimbal_axis x axis), zeros for fixed


@dataclass(frozen=True)
class MeasuredThrusterPose:
    """A thruster's pose measured outside the model (motion capture), in the base-link frame."""

    position_m: np.ndarray
    axis: np.ndarray


class RobotModel:
    """Immutable: the body tree, the loop, the thrusters' mounts and the allocation layout."""

    def __init__(self, description: Description, planar_fast_path: bool = True) -> None:
        """``planar_fast_path=False`` takes the general 3-D path even for a planar robot
        (forward kinematics body by body, 6-D closure residual): the benchmark's baseline."""
        self.description = description
        self.kinematics: KinematicModel = compile_kinematics(description, planar_fast_path)
        self.loop: LoopStructure | None = compile_loop(description, self.kinematics)
        self.layout: ThrustLayout = thrust_layout(description)
        mounts = []
        for name in self.layout.names:
            thruster = description.thruster(name)
            axis = np.array(thruster.axis)
            axis_y = (
                np.cross(thruster.gimbal_axis, axis)
                if thruster.gimbal_axis is not None
                else np.zeros(3)
            )
            mounts.append(
                ThrusterMount(
                    self.kinematics.link_base_body[thruster.link],
                    np.array(thruster.position_m),
                    axis,
                    axis_y,
                )
            )
        # per-thruster mount data as arrays, so every update transforms all thrusters at once
        self.mount_body = np.array([m.body for m in mounts])
        self.mount_position_m = np.array([m.position_m for m in mounts])
        self.mount_axis = np.array([m.axis for m in mounts])
        self.mount_axis_y = np.array([m.axis_y for m in mounts])
        bodies = self.kinematics.bodies
        self.body_mass_kg = np.array([b.mass_kg for b in bodies])
        self.body_com_m = np.array([b.com_m for b in bodies])
        self.body_inertia_kg_m2 = np.array([b.inertia_kg_m2 for b in bodies])
        self.total_mass_kg = float(self.body_mass_kg.sum())
        self.controllable_rows = self._controllable_rows()
        closure_joints = set(self.loop.joints.tolist()) if self.loop else set()
        self.commanded_virtual = tuple(
            name
            for index, name in enumerate(self.kinematics.joint_names)
            if index >= self.kinematics.n_rigid and index not in closure_joints
        )

    @classmethod
    def load(cls, robot: str) -> RobotModel:
        return cls(load_robot(robot))

    @property
    def joint_names(self) -> tuple[str, ...]:
        return self.kinematics.joint_names

    @property
    def rigid_joint_names(self) -> tuple[str, ...]:
        return self.kinematics.joint_names[: self.kinematics.n_rigid]

    def _controllable_rows(self) -> tuple[int, ...]:
        """All six rows, or (fz, tx, ty, tz) when fixed rotors cannot command the whole wrench:
        their axes all parallel (no lateral force), or tilted but too few for six independent
        rows (a Hydrus with 20 deg tilted rotors: the tilt gives yaw authority, and the lateral
        forces that come with it are left to the attitude and position loops)."""
        if any(self.layout.vectoring):
            return (0, 1, 2, 3, 4, 5)
        state = ModelState(self)
        state.update(self.description.initial_joint_angles())
        full = np.linalg.matrix_rank(state.Q, tol=1e-6) == 6
        return (0, 1, 2, 3, 4, 5) if full else (2, 3, 4, 5)

    def bend_shares(self, link: str, total_rad: float) -> dict[str, float]:
        """Share a tendon command (the sum of a flexible link's virtual joints) by compliance."""
        names = [
            n
            for n, owner in zip(
                self.kinematics.virtual_names, self.kinematics.virtual_link, strict=True
            )
            if owner == link
        ]
        if not names:
            raise FlexairError(f"{link!r} is not a flexible link with commanded joints")
        indices = [self.kinematics.joint_index(n) - self.kinematics.n_rigid for n in names]
        compliance = 1.0 / self.kinematics.virtual_stiffness[indices]
        return {
            n: float(total_rad * c / compliance.sum())
            for n, c in zip(names, compliance, strict=True)
        }


class ModelState:
    """Mutable workspace: update() from joint angles, then read cog, inertia, p, u and Q."""

    def __init__(self, model: RobotModel) -> None:
        self.model = model
        kin = model.kinematics
        self.q = np.zeros(kin.n_joints)
        self.poses = Poses(kin)
        n = model.layout.n_thrusters
        self.cog_base_m = np.zeros(3)  # CoG in the base-link frame
        self.inertia_kg_m2 = np.zeros((3, 3))  # about the CoG, CoG-frame axes
        self.positions_m = np.zeros((n, 3))  # p_i, CoG frame
        self.axes_z = np.zeros((n, 3))  # u_i (u_iz for vectoring)
        self.axes_y = np.zeros((n, 3))  # u_iy for vectoring, zeros for fixed
        self.Q = np.zeros((6, model.layout.n_columns))
        self.closure = ClosureResult(0.0, 0.0, 0, True)
        self._closed_once = False
        self._q_before: np.ndarray | None = None  # the closed shape before the last one

    # -- update --------------------------------------------------------------------------------
    def update(
        self,
        joint_angles: Mapping[str, float],
        measured: Mapping[str, MeasuredThrusterPose] | None = None,
    ) -> ModelState:
        """Recompute everything from joint angles (rigid joints, commanded virtual joints).

        Virtual joints of a loop come from the closure (warm-started); a missing rigid joint is an
        error. ``measured`` overrides thrusters' p_i and u_i with measured poses (base frame).
        Raises LoopClosureError (and keeps the previous state) when the loop cannot close.
        """
        model = self.model
        kin = model.kinematics
        q = self.q.copy()
        for name in model.rigid_joint_names:
            if name not in joint_angles:
                raise FlexairError(f"joint angle {name!r} is missing")
        for name, value in joint_angles.items():
            try:
                index = kin.joint_index(name)
            except ValueError:
                raise FlexairError(
                    f"unknown joint {name!r} (joints: "
                    f"{', '.join(model.rigid_joint_names + model.commanded_virtual)})"
                ) from None
            if not math.isfinite(value):
                raise FlexairError(f"joint angle {name!r} is not finite: {value}")
            q[index] = float(value)
        if model.loop is not None:
            previous = self.q if self._closed_once else None
            result = solve_closure(kin, model.loop, q, self.poses, previous=previous,
                                   guess=self._predict(q) if previous is not None else None)
            if not result.converged:
                forward_kinematics(kin, self.q, self.poses)  # keep the previous, valid state
                angles = ", ".join(f"{n}={joint_angles[n]:.3f}" for n in model.rigid_joint_names)
                raise LoopClosureError(
                    f"the loop cannot close at {angles}: ends stay "
                    f"{result.position_error_m * 1000:.1f} mm and {result.angle_error_rad:.3f} rad"
                    " apart (out of reach of the flexible section)"
                )
            self.closure = result
            self._closed_once = True
        else:
            forward_kinematics(kin, q, self.poses)
        if model.loop is not None:
            self._q_before = self.q
        self.q = q
        self._mass_properties()
        self._thrusters(measured or {})
        allocation_matrix(model.layout, self.positions_m, self.axes_z, self.axes_y, out=self.Q)
        return self

    def continue_from(self, other: ModelState) -> ModelState:
        """Warm-start the loop closure from ``other``'s last closed shape (a model of the same
        joints rebuilt in flight, e.g. with a grasped payload's mass added). A cold closure
        converges only near the hover shape (on the loop-link, not past q1 = q3 ~ 1.86 rad),
        a warm-started one follows the shape wherever the flexible section reaches."""
        if other.model.kinematics.n_joints != self.model.kinematics.n_joints:
            raise FlexairError("continue_from needs a model with the same joints")
        self.q = other.q.copy()
        self._closed_once = other._closed_once
        self._q_before = None if other._q_before is None else other._q_before.copy()
        return self

    def _predict(self, q: np.ndarray) -> np.ndarray | None:
        """Secant predictor of the loop's joints: extrapolate the last two closed shapes along
        the rigid joints' motion (the shape moves smoothly in flight), so Newton usually needs
        one step. None when there is no history or no motion to extrapolate."""
        if self._q_before is None:
            return None
        loop = self.model.loop
        free = np.ones(len(q), dtype=bool)
        free[loop.joints] = False
        step_before = self.q[free] - self._q_before[free]
        norm = float(step_before @ step_before)
        if norm < 1e-18:
            return None
        alpha = float((q[free] - self.q[free]) @ step_before) / norm
        if not 0.0 <= alpha <= 2.0:  # not a continuation of the last motion
            return None
        return self.q[loop.joints] + alpha * (self.q[loop.joints] - self._q_before[loop.joints])

    def _mass_properties(self) -> None:
        model = self.model
        rotation, origin = self.poses.rotation, self.poses.origin
        coms = origin + einsum("bij,bj->bi", rotation, model.body_com_m)
        self.cog_base_m = model.body_mass_kg @ coms / model.total_mass_kg
        d = coms - self.cog_base_m
        rotated = einsum("bij,bjk,blk->il", rotation, model.body_inertia_kg_m2, rotation)
        parallel_axis = (model.body_mass_kg @ (d * d).sum(axis=1)) * _IDENTITY3
        parallel_axis -= einsum("b,bi,bj->ij", model.body_mass_kg, d, d)
        self.inertia_kg_m2 = rotated + parallel_axis

    def _thrusters(self, measured: Mapping[str, MeasuredThrusterPose]) -> None:
        model = self.model
        rotation = self.poses.rotation.take(model.mount_body, axis=0)
        self.positions_m[:] = (
            self.poses.origin.take(model.mount_body, axis=0)
            + einsum("tij,tj->ti", rotation, model.mount_position_m)
            - self.cog_base_m
        )
        self.axes_z[:] = einsum("tij,tj->ti", rotation, model.mount_axis)
        self.axes_y[:] = einsum("tij,tj->ti", rotation, model.mount_axis_y)
        for name, pose in measured.items():
            i = model.layout.names.index(name)
            axis = np.asarray(pose.axis, dtype=float)
            self.positions_m[i] = np.asarray(pose.position_m, dtype=float) - self.cog_base_m
            self.axes_z[i] = axis / np.linalg.norm(axis)

    # -- reading -------------------------------------------------------------------------------
    def joint_angles(self) -> dict[str, float]:
        return {n: float(v) for n, v in zip(self.model.joint_names, self.q, strict=True)}

    def virtual_joint_angles(self) -> dict[str, float]:
        kin = self.model.kinematics
        return {n: float(self.q[kin.n_rigid + i]) for i, n in enumerate(kin.virtual_names)}

    def body_position_base(self, link: str, offset_m=(0.0, 0.0, 0.0)) -> np.ndarray:
        body = self.model.kinematics.link_base_body[link]
        return self.poses.origin[body] + self.poses.rotation[body] @ np.asarray(offset_m)

    def thruster_pose_base(self, name: str) -> MeasuredThrusterPose:
        """A thruster's model pose in the base frame (what motion capture would measure)."""
        i = self.model.layout.names.index(name)
        return MeasuredThrusterPose(self.positions_m[i] + self.cog_base_m, self.axes_z[i].copy())
