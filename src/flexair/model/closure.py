"""Loop closure: the virtual joint angles of a loop's flexible section from the rigid joints.

Both ends of the flexible section must meet in position and orientation. Among the shapes that
close, the model takes the one with the least bending energy 1/2 sum k_j v_j^2 (the leaf springs
are passive): the KKT system

    K v = J(v)^T mu,    c(v) = 0

is solved by Newton's method. For a planar loop (every joint about z, the paper's robots) the
residual is (dx, dy, dheading) with the heading unwrapped, and the Hessian of the constraints is
exact and cheap (d2p/dv_i dv_j = -(p - o_later)), so it converges quadratically; otherwise the
6-D residual is used with a Gauss-Newton Hessian (K only). The solver is warm-started from the
previous shape (which moves continuously in flight), falls back to a continuation from the last
good shape, and is deterministic. A cold start bends the section by the turn the loop's
``winding`` asks for, which picks the O shape rather than a figure eight.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from flexair.description import Description, rpy_matrix
from flexair.errors import LoopClosureError
from flexair.model.kinematics import KinematicModel, Poses, ancestors, forward_kinematics
from flexair.model.small_vectors import norm

POSITION_TOLERANCE_M = 1e-7  # 0.1 um: far inside the 0.1 mm the model promises
ANGLE_TOLERANCE_RAD = 1e-7
STATIONARITY_TOLERANCE = 1e-6  # N m: |K v - J^T mu|, the energy's residual gradient
MAX_ITERATIONS = 30
CONTINUATION_STEPS = (4, 16)


@dataclass(frozen=True)
class LoopStructure:
    tip_body: int
    tip_offset_m: np.ndarray
    target_body: int
    target_offset_m: np.ndarray
    target_rotation: np.ndarray
    joints: np.ndarray  # the virtual joints that close it, from the base side to the tip
    tip_side: np.ndarray  # +1 if the joint moves the tip, -1 if it moves the target
    stiffness: np.ndarray  # N m/rad of those joints
    planar: bool
    winding: int


@dataclass
class ClosureResult:
    position_error_m: float
    angle_error_rad: float
    iterations: int
    converged: bool


def compile_loop(description: Description, model: KinematicModel) -> LoopStructure | None:
    loop = description.loop
    if loop is None:
        return None
    tip_body, tip_offset = model.link_tip[loop.link]
    target_body = model.link_base_body[loop.target]
    tip_chain = ancestors(model, tip_body)
    target_chain = ancestors(model, target_body)
    common = set(tip_chain) & set(target_chain)
    found: list[tuple[int, int]] = []
    for side, chain in ((1, tip_chain), (-1, target_chain)):
        for body_index in chain:
            joint = model.bodies[body_index].joint
            if body_index not in common and joint >= model.n_rigid:
                found.append((joint, side))
    if not found:
        raise LoopClosureError(f"loop {loop.link} -> {loop.target} has no flexible joints to close")
    found.sort()
    joints = np.array([j for j, _ in found])
    sides = np.array([s for _, s in found], dtype=float)
    target_rotation = rpy_matrix(loop.rpy_rad)
    planar = model.planar is not None and np.allclose(target_rotation[2], [0, 0, 1])
    return LoopStructure(
        tip_body=tip_body,
        tip_offset_m=tip_offset,
        target_body=target_body,
        target_offset_m=np.array(loop.origin_m),
        target_rotation=target_rotation,
        joints=joints,
        tip_side=sides,
        stiffness=model.virtual_stiffness[joints - model.n_rigid],
        planar=planar,
        winding=loop.winding,
    )


def _rotation_vector(rotation: np.ndarray) -> np.ndarray:
    """Axis-angle vector of a rotation matrix (the loop's errors are small)."""
    cos_angle = np.clip((np.trace(rotation) - 1.0) / 2.0, -1.0, 1.0)
    angle = np.arccos(cos_angle)
    vee = np.array(
        [
            rotation[2, 1] - rotation[1, 2],
            rotation[0, 2] - rotation[2, 0],
            rotation[1, 0] - rotation[0, 1],
        ]
    )
    if angle < 1e-6:
        return vee / 2.0
    if np.pi - angle < 1e-6:
        axis = np.sqrt(np.maximum((np.diag(rotation) + 1.0) / 2.0, 0.0))
        return axis * angle
    return vee * (angle / (2.0 * np.sin(angle)))


def _cross(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Row-wise cross product (np.cross is slow on tiny arrays)."""
    return np.column_stack(
        [
            a[:, 1] * b[:, 2] - a[:, 2] * b[:, 1],
            a[:, 2] * b[:, 0] - a[:, 0] * b[:, 2],
            a[:, 0] * b[:, 1] - a[:, 1] * b[:, 0],
        ]
    )


def _ends(loop: LoopStructure, poses: Poses) -> tuple[np.ndarray, np.ndarray]:
    tip = poses.origin[loop.tip_body] + poses.rotation[loop.tip_body] @ loop.tip_offset_m
    target = (
        poses.origin[loop.target_body] + poses.rotation[loop.target_body] @ loop.target_offset_m
    )
    return tip, target


def closure_residual(loop: LoopStructure, poses: Poses) -> np.ndarray:
    """Planar: (dx, dy, dheading); otherwise (dp, rotation vector), base frame."""
    tip, target = _ends(loop, poses)
    if loop.planar:
        target_yaw = np.arctan2(loop.target_rotation[1, 0], loop.target_rotation[0, 0])
        dheading = (
            poses.heading[loop.tip_body]
            - poses.heading[loop.target_body]
            - target_yaw
            - 2.0 * np.pi * loop.winding
        )
        return np.array([tip[0] - target[0], tip[1] - target[1], dheading])
    target_rotation = poses.rotation[loop.target_body] @ loop.target_rotation
    angle = _rotation_vector(poses.rotation[loop.tip_body] @ target_rotation.T)
    return np.concatenate([tip - target, angle])


def closure_jacobian(loop: LoopStructure, poses: Poses) -> np.ndarray:
    """d(residual)/d(loop joints)."""
    tip, target = _ends(loop, poses)
    axes = poses.joint_axis_world[loop.joints]
    origins = poses.joint_origin_world[loop.joints]
    point = np.where(loop.tip_side[:, None] > 0, tip, target)
    if loop.planar:  # axes are +-z: a x r = (-a_z r_y, a_z r_x)
        lever = point - origins
        turn = axes[:, 2] * loop.tip_side
        jacobian = np.empty((3, len(turn)))  # rows filled in place (np.vstack: 3x the cost)
        jacobian[0] = -turn * lever[:, 1]
        jacobian[1] = turn * lever[:, 0]
        jacobian[2] = turn
        return jacobian
    linear = _cross(axes, point - origins) * loop.tip_side[:, None]
    angular = axes * loop.tip_side[:, None]
    if loop.planar:
        return np.vstack([linear[:, 0], linear[:, 1], angular[:, 2]])
    return np.vstack([linear.T, angular.T])


def _planar_constraint_hessian(loop: LoopStructure, poses: Poses, mu: np.ndarray) -> np.ndarray:
    """sum_k mu_k d2c_k/dv_i dv_j for a planar chain whose joints all move the tip."""
    tip, _ = _ends(loop, poses)
    lever = tip[:2] - poses.joint_origin_world[loop.joints][:, :2]  # p - o_j
    signs = poses.joint_axis_world[loop.joints][:, 2]
    n = len(loop.joints)
    later = np.maximum.outer(np.arange(n), np.arange(n))  # joints are sorted base -> tip
    product = np.outer(signs, signs)
    return -(mu[0] * lever[later, 0] + mu[1] * lever[later, 1]) * product


def cold_start(model: KinematicModel, loop: LoopStructure, q: np.ndarray, poses: Poses) -> None:
    """First guess: share the turn the loop's winding needs by compliance (planar loops)."""
    q[loop.joints] = 0.0
    if not loop.planar:
        return
    forward_kinematics(model, q, poses)
    needed = -closure_residual(loop, poses)[2]
    compliance = 1.0 / loop.stiffness
    q[loop.joints] = loop.tip_side * needed * compliance / compliance.sum()


def _solve(matrix: np.ndarray, rhs: np.ndarray) -> np.ndarray:
    """A direct solve, least squares when the loop is singular (e.g. stretched straight)."""
    try:
        return np.linalg.solve(matrix, rhs)
    except np.linalg.LinAlgError:
        return np.linalg.lstsq(matrix, rhs, rcond=1e-12)[0]


def _errors(loop: LoopStructure, residual: np.ndarray) -> tuple[float, float]:
    split = 2 if loop.planar else 3
    return float(norm(residual[:split])), float(norm(residual[split:]))


def _projected_sqp(
    model: KinematicModel, loop: LoopStructure, q: np.ndarray, poses: Poses
) -> ClosureResult:
    """The general path: v+ = K^-1 J^T (J K^-1 J^T)^+ (J v - c), backtracking on |c|.

    Its fixed points satisfy the KKT conditions; it ignores the constraints' curvature, so it
    converges only linearly, which is why planar loops take the exact Newton path instead.
    """
    inverse_stiffness = 1.0 / loop.stiffness
    forward_kinematics(model, q, poses)
    residual = closure_residual(loop, poses)
    max_iterations = 10 * MAX_ITERATIONS
    for iteration in range(1, max_iterations + 1):
        jacobian = closure_jacobian(loop, poses)
        v = q[loop.joints].copy()
        weighted = jacobian * inverse_stiffness
        multiplier = np.linalg.lstsq(weighted @ jacobian.T, jacobian @ v - residual,
                                     rcond=1e-10)[0]
        step = inverse_stiffness * (jacobian.T @ multiplier) - v
        merit = float(norm(residual))
        for _ in range(10):
            q[loop.joints] = v + step
            forward_kinematics(model, q, poses)
            new_residual = closure_residual(loop, poses)
            if norm(new_residual) <= max(merit, 1e-12) * 1.0001:
                break
            step = step / 2
        residual = new_residual
        position_error, angle_error = _errors(loop, residual)
        if (position_error < POSITION_TOLERANCE_M and angle_error < ANGLE_TOLERANCE_RAD
                and float(np.max(np.abs(step))) < 1e-7):
            return ClosureResult(position_error, angle_error, iteration, True)
    position_error, angle_error = _errors(loop, residual)
    return ClosureResult(position_error, angle_error, max_iterations, False)


def _newton(
    model: KinematicModel, loop: LoopStructure, q: np.ndarray, poses: Poses
) -> ClosureResult:
    if not (loop.planar and bool(np.all(loop.tip_side > 0))):
        return _projected_sqp(model, loop, q, poses)
    K = np.diag(loop.stiffness)
    n = len(loop.joints)
    forward_kinematics(model, q, poses)
    residual = closure_residual(loop, poses)
    jacobian = closure_jacobian(loop, poses)
    v = q[loop.joints]
    mu = _solve(jacobian @ jacobian.T, jacobian @ (K @ v))  # least-squares multipliers
    m = len(residual)
    for iteration in range(1, MAX_ITERATIONS + 1):
        stationarity = K @ v - jacobian.T @ mu
        position_error = float(norm(residual[:2] if loop.planar else residual[:3]))
        angle_error = float(norm(residual[2:] if loop.planar else residual[3:]))
        if (
            position_error < POSITION_TOLERANCE_M
            and angle_error < ANGLE_TOLERANCE_RAD
            and float(np.max(np.abs(stationarity))) < STATIONARITY_TOLERANCE
        ):
            return ClosureResult(position_error, angle_error, iteration - 1, True)
        hessian = K - _planar_constraint_hessian(loop, poses, mu)
        kkt = np.zeros((n + m, n + m))
        kkt[:n, :n] = hessian
        kkt[:n, n:] = -jacobian.T
        kkt[n:, :n] = jacobian
        rhs = -np.concatenate([stationarity, residual])
        solution = _solve(kkt, rhs)
        step, dmu = solution[:n], solution[n:]
        merit = norm(np.concatenate([stationarity, residual]))
        scale = 1.0
        for _ in range(10):  # backtrack on the KKT residual norm
            q[loop.joints] = v + scale * step
            forward_kinematics(model, q, poses)
            new_residual = closure_residual(loop, poses)
            new_jacobian = closure_jacobian(loop, poses)
            new_mu = mu + scale * dmu
            new_merit = norm(
                np.concatenate([K @ q[loop.joints] - new_jacobian.T @ new_mu, new_residual])
            )
            if new_merit < merit * (1 - 1e-4 * scale) or merit < 1e-10:
                break
            scale /= 2
        v, mu, residual, jacobian = q[loop.joints].copy(), new_mu, new_residual, new_jacobian
    position_error = float(norm(residual[:2] if loop.planar else residual[:3]))
    angle_error = float(norm(residual[2:] if loop.planar else residual[3:]))
    return ClosureResult(position_error, angle_error, MAX_ITERATIONS, False)


def solve_closure(
    model: KinematicModel,
    loop: LoopStructure,
    q: np.ndarray,
    poses: Poses,
    *,
    previous: np.ndarray | None = None,
    guess: np.ndarray | None = None,
) -> ClosureResult:
    """Solve the loop's virtual joints in ``q`` in place; ``poses`` is left consistent with q.

    ``previous`` is the last closed joint vector (warm start and continuation from it); without
    it the solver cold-starts. ``guess`` (optional) starts Newton from a predicted shape
    instead of the previous one; the continuation fallback still walks from ``previous``.
    Returns a result with ``converged=False`` when the rigid joints put the ends out of reach;
    the caller decides whether that is an error.
    """
    if previous is None:
        cold_start(model, loop, q, poses)
        return _newton(model, loop, q, poses)
    q[loop.joints] = previous[loop.joints] if guess is None else guess
    result = _newton(model, loop, q, poses)
    if result.converged:
        return result
    target = q.copy()
    for steps in CONTINUATION_STEPS:  # walk the rigid joints from the last good shape
        q[:] = previous
        for k in range(1, steps + 1):
            fraction = k / steps
            free = np.ones(len(q), dtype=bool)
            free[loop.joints] = False
            q[free] = previous[free] + fraction * (target[free] - previous[free])
            result = _newton(model, loop, q, poses)
            if not result.converged:
                break
        if result.converged:
            return result
    q[:] = target
    cold_start(model, loop, q, poses)
    return _newton(model, loop, q, poses)
