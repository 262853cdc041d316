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

The module stays whole (~410 lines): the residual, its Jacobian and Hessian, and the two Newton
solvers share ``LoopStructure``'s precomputed index arrays and run together in the 20 Hz model
update, and a split would put one solve's hot path in two files.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass, field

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
    # planar loops: each joint's axis z (+-1), which no q changes; None otherwise
    joint_axis_z: np.ndarray | None = None
    # derived from the fields above once (none depends on q), never passed in
    stiffness_matrix: np.ndarray = field(init=False, repr=False)  # diag(stiffness)
    tip_moves_all: bool = field(init=False, repr=False)  # every joint moves the tip
    target_yaw: float = field(init=False, repr=False)  # of target_rotation (planar loops)
    winding_turn: float = field(init=False, repr=False)  # 2 pi winding
    planar_turn: np.ndarray | None = field(init=False, repr=False)  # axis_z * tip_side
    planar_later: np.ndarray | None = field(init=False, repr=False)  # max(i, j)
    planar_sign_product: np.ndarray | None = field(init=False, repr=False)  # axis_z outer

    def __post_init__(self) -> None:
        derived = {
            "stiffness_matrix": np.diag(self.stiffness),
            "tip_moves_all": bool(np.all(self.tip_side > 0)),
            "target_yaw": np.arctan2(self.target_rotation[1, 0], self.target_rotation[0, 0]),
            "winding_turn": 2.0 * np.pi * self.winding,
            "planar_turn": None, "planar_later": None, "planar_sign_product": None,
        }
        if self.planar and self.joint_axis_z is not None:
            n = len(self.joints)
            derived["planar_turn"] = self.joint_axis_z * self.tip_side
            derived["planar_later"] = np.maximum.outer(np.arange(n), np.arange(n))
            derived["planar_sign_product"] = np.outer(self.joint_axis_z, self.joint_axis_z)
        for name, value in derived.items():
            object.__setattr__(self, name, value)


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
    # a planar tree's joint axes are +-z whatever q is: what Poses will hold
    axis_z = model.planar.joint_sign[model.planar.joint_body][joints] if planar else None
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
        joint_axis_z=axis_z,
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
        return _planar_residual(loop, poses, tip, target)
    target_rotation = poses.rotation[loop.target_body] @ loop.target_rotation
    angle = _rotation_vector(poses.rotation[loop.tip_body] @ target_rotation.T)
    return np.concatenate([tip - target, angle])


def _planar_residual(loop: LoopStructure, poses: Poses, tip: np.ndarray, target: np.ndarray
                     ) -> np.ndarray:
    dheading = (
        poses.heading[loop.tip_body]
        - poses.heading[loop.target_body]
        - loop.target_yaw
        - loop.winding_turn
    )
    return np.array([tip[0] - target[0], tip[1] - target[1], dheading])


def closure_jacobian(loop: LoopStructure, poses: Poses) -> np.ndarray:
    """d(residual)/d(loop joints)."""
    tip, target = _ends(loop, poses)
    if loop.planar and loop.tip_moves_all:
        return _planar_jacobian(loop, *_planar_levers(loop, poses, tip))
    origins = poses.joint_origin_world.take(loop.joints, axis=0)
    point = np.where(loop.tip_side[:, None] > 0, tip, target)
    if loop.planar:
        lever = point - origins
        return _planar_jacobian(loop, lever[:, 0], lever[:, 1])
    axes = poses.joint_axis_world[loop.joints]
    linear = _cross(axes, point - origins) * loop.tip_side[:, None]
    angular = axes * loop.tip_side[:, None]
    return np.vstack([linear.T, angular.T])


def _planar_levers(loop: LoopStructure, poses: Poses, tip: np.ndarray
                   ) -> tuple[np.ndarray, np.ndarray]:
    """x and y of p - o_j, from each loop joint's origin to the tip."""
    origins = poses.joint_origin_world.take(loop.joints, axis=0)
    return tip[0] - origins[:, 0], tip[1] - origins[:, 1]


def _planar_jacobian(loop: LoopStructure, lever_x: np.ndarray, lever_y: np.ndarray
                     ) -> np.ndarray:
    """Axes are +-z: a x r = (-a_z r_y, a_z r_x), and the heading turns by a_z."""
    turn = loop.planar_turn
    jacobian = np.empty((3, len(turn)))  # rows filled in place (np.vstack: 3x the cost)
    jacobian[0] = -turn * lever_y
    jacobian[1] = turn * lever_x
    jacobian[2] = turn
    return jacobian


def _planar_constraint_hessian(loop: LoopStructure, lever_x: np.ndarray, lever_y: np.ndarray,
                               mu: np.ndarray) -> np.ndarray:
    """sum_k mu_k d2c_k/dv_i dv_j for a planar chain whose joints all move the tip."""
    later = loop.planar_later  # max(i, j): joints are sorted base -> tip, (p - o_later)
    return -(mu[0] * lever_x.take(later) + mu[1] * lever_y.take(later)) \
        * loop.planar_sign_product


def _planar_closure(model: KinematicModel, loop: LoopStructure, q: np.ndarray, poses: Poses
                    ) -> tuple[np.ndarray, np.ndarray, tuple[np.ndarray, np.ndarray]]:
    """Forward kinematics, then the residual, Jacobian and levers from one look at the ends."""
    forward_kinematics(model, q, poses)
    tip, target = _ends(loop, poses)
    levers = _planar_levers(loop, poses, tip)
    return _planar_residual(loop, poses, tip, target), _planar_jacobian(loop, *levers), levers


def cold_start(model: KinematicModel, loop: LoopStructure, q: np.ndarray, poses: Poses) -> None:
    """First guess: share the turn the loop's winding needs by compliance (planar loops)."""
    q[loop.joints] = 0.0
    if not loop.planar:
        return
    forward_kinematics(model, q, poses)
    needed = -closure_residual(loop, poses)[2]
    compliance = 1.0 / loop.stiffness
    q[loop.joints] = loop.tip_side * needed * compliance / compliance.sum()


def _lapack_solve() -> Callable[[np.ndarray, np.ndarray], np.ndarray] | None:
    """The LAPACK gesv kernel behind ``np.linalg.solve`` for one vector, without the wrapper's
    checks and error-state set-up (three quarters of its cost on these 3x3..10x10 systems):
    singular systems come back as NaN with the invalid flag, silenced here. None if this numpy
    does not expose it."""
    try:
        from numpy.linalg import _umath_linalg
        kernel = _umath_linalg.solve1
    except (ImportError, AttributeError):
        return None

    @np.errstate(invalid="ignore")
    def solve(matrix: np.ndarray, rhs: np.ndarray) -> np.ndarray:
        return kernel(matrix, rhs, signature="dd->d")

    # a private kernel: probed once, so a numpy that changed its call falls back here, not
    # in the middle of a flight
    probe = np.array([[2.0, 1.0], [1.0, 3.0]]), np.array([3.0, 5.0])
    try:
        if not np.array_equal(solve(*probe), np.linalg.solve(*probe)):
            return None
    except (TypeError, ValueError):
        return None
    return solve


_SOLVE_KERNEL = _lapack_solve()


def _solve(matrix: np.ndarray, rhs: np.ndarray) -> np.ndarray:
    """A direct solve, least squares when the loop is singular (e.g. stretched straight)."""
    if _SOLVE_KERNEL is not None:
        solution = _SOLVE_KERNEL(matrix, rhs)  # the same kernel np.linalg.solve calls
        if math.isfinite(solution.dot(solution)):
            return solution
    try:  # singular (or not finite): numpy's own checks decide, as they always did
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
    if not (loop.planar and loop.tip_moves_all):
        return _projected_sqp(model, loop, q, poses)
    K = loop.stiffness_matrix
    n = len(loop.joints)
    residual, jacobian, levers = _planar_closure(model, loop, q, poses)
    v = q.take(loop.joints)
    mu = _solve(jacobian @ jacobian.T, jacobian @ (K @ v))  # least-squares multipliers
    stationarity = K @ v - jacobian.T @ mu
    m = len(residual)
    for iteration in range(1, MAX_ITERATIONS + 1):
        position_error = float(norm(residual[:2] if loop.planar else residual[:3]))
        angle_error = float(norm(residual[2:] if loop.planar else residual[3:]))
        if (
            position_error < POSITION_TOLERANCE_M
            and angle_error < ANGLE_TOLERANCE_RAD
            and float(np.abs(stationarity).max()) < STATIONARITY_TOLERANCE
        ):
            return ClosureResult(position_error, angle_error, iteration - 1, True)
        hessian = K - _planar_constraint_hessian(loop, *levers, mu)
        kkt = np.zeros((n + m, n + m))
        kkt[:n, :n] = hessian
        kkt[:n, n:] = -jacobian.T
        kkt[n:, :n] = jacobian
        rhs = -np.concatenate([stationarity, residual])
        solution = _solve(kkt, rhs)
        step, dmu = solution[:n], solution[n:]
        merit = norm(rhs)  # |-x| is |x| to the bit
        scale = 1.0
        for _ in range(10):  # backtrack on the KKT residual norm
            q.put(loop.joints, v + scale * step)
            new_residual, new_jacobian, new_levers = _planar_closure(model, loop, q, poses)
            new_mu = mu + scale * dmu
            new_stationarity = K @ q.take(loop.joints) - new_jacobian.T @ new_mu
            new_merit = norm(np.concatenate([new_stationarity, new_residual]))
            if new_merit < merit * (1 - 1e-4 * scale) or merit < 1e-10:
                break
            scale /= 2
        v, mu, residual, jacobian = q.take(loop.joints), new_mu, new_residual, new_jacobian
        levers, stationarity = new_levers, new_stationarity  # (what the next check needs)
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
