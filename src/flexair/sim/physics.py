"""Global MuJoCo options of every flexair model: integrator, timestep, solver, contact defaults.

Why ``discrete`` at 1 ms (measured by ``python -m flexair.bench.integrator_study``): PLA leaf
springs put hinge-chain modes from a fraction of a hertz (soft horizontal bending) to kilohertz
(stiff vertical bending / torsion of short segments). Explicit Euler, ``implicitfast`` and ``RK4``
treat joint springs explicitly and diverge at 1 ms once omega_max h > 2. ``discrete`` is the one
MuJoCo 4 integrator implicit in position (effective metric M + hD + h^2 K, K including joint
springs and actuator kp), so it is stable at any step. Its price is backward-Euler numerical
damping of a mode of frequency f: zeta_num ~ pi f h (0.9 % at 3 Hz, 1 ms; 0.45 % at 0.5 ms), and a
small frequency drop ~ (omega h)^2 / 3. The paper's modes of interest are 2-4 Hz, so 1 ms keeps
their added damping below the 2 % structural damping of the chains. Joint springs and damping stay
implicit, so the step is limited only by contact/solver accuracy and by the 200 Hz controller.

Solver ``pgs`` with a ``dense`` Jacobian: the loop weld couples every DOF of the loop, so Newton's
Hessian factor is dense (76 DOF for the loop-link); PGS only works on the few constraint rows.
Measured on the loop-link on its legs: Newton sparse 116 us/step, Newton dense 78, PGS dense 50.
Under PGS, MuJoCo integrates actuator gains (servo kp/kv, the tendon servo) explicitly; they are
well below the explicit limit at 1 ms (the plant tests run them).
"""

from __future__ import annotations

import math
import warnings
from dataclasses import dataclass

import mujoco


def _route_mujoco_warning(message: str) -> None:
    """MuJoCo's own handler appends to MUJOCO_LOG.TXT in the working directory, outside any
    output folder flexair was given; route its warnings to Python's instead (the plant still
    reports a divergence as a failure)."""
    warnings.warn(f"MuJoCo: {message}", RuntimeWarning, stacklevel=2)


mujoco.set_mju_user_warning(_route_mujoco_warning)

_INTEGRATORS = {
    "euler": mujoco.mjtIntegrator.mjINT_EULER,
    "rk4": mujoco.mjtIntegrator.mjINT_RK4,
    "implicit": mujoco.mjtIntegrator.mjINT_IMPLICIT,
    "implicitfast": mujoco.mjtIntegrator.mjINT_IMPLICITFAST,
    "discrete": mujoco.mjtIntegrator.mjINT_DISCRETE,
}
_JACOBIANS = {
    "dense": mujoco.mjtJacobian.mjJAC_DENSE,
    "sparse": mujoco.mjtJacobian.mjJAC_SPARSE,
    "auto": mujoco.mjtJacobian.mjJAC_AUTO,
}
_SOLVERS = {
    "newton": mujoco.mjtSolver.mjSOL_NEWTON,
    "cg": mujoco.mjtSolver.mjSOL_CG,
    "pgs": mujoco.mjtSolver.mjSOL_PGS,
}


@dataclass(frozen=True)
class PhysicsOptions:
    """Integrator and solver settings (see the module docstring for why these defaults)."""

    timestep_s: float = 1e-3
    integrator: str = "discrete"
    solver: str = "pgs"
    jacobian: str = "dense"
    iterations: int = 50
    tolerance: float = 1e-8
    elliptic_cone: bool = True
    impratio: float = 1.0
    gravity_m_s2: tuple[float, float, float] = (0.0, 0.0, -9.81)

    def __post_init__(self) -> None:
        if self.integrator not in _INTEGRATORS:
            raise ValueError(f"integrator must be one of {sorted(_INTEGRATORS)}")
        if self.solver not in _SOLVERS:
            raise ValueError(f"solver must be one of {sorted(_SOLVERS)}")
        if self.jacobian not in _JACOBIANS:
            raise ValueError(f"jacobian must be one of {sorted(_JACOBIANS)}")
        if not self.timestep_s > 0.0:
            raise ValueError("timestep_s must be positive")


def numerical_damping_ratio(frequency_hz: float, timestep_s: float) -> float:
    """Damping ratio the ``discrete`` step adds to an undamped spring mode of frequency f.

    For M a = -K (q + h v+) the step matrix has determinant 1 / (1 + (omega h)^2) and phase
    atan(omega h): the amplitude shrinks by 1 / sqrt(1 + (omega h)^2) per step, so
    zeta = ln(1 + (omega h)^2) / (2 omega h) ~ pi f h for omega h << 1.
    """
    wh = 2.0 * math.pi * frequency_hz * timestep_s
    return math.log1p(wh * wh) / (2.0 * wh)


def numerical_frequency_ratio(frequency_hz: float, timestep_s: float) -> float:
    """Simulated / true frequency of an undamped spring mode under ``discrete``: atan(wh) / wh."""
    wh = 2.0 * math.pi * frequency_hz * timestep_s
    return math.atan(wh) / wh


def apply_physics_options(spec: mujoco.MjSpec, options: PhysicsOptions) -> None:
    """Write ``options`` into an MjSpec's ``<option>`` (and make its angles radians).

    A fresh MjSpec's compiler reads angles in degrees (joint ranges included) although it writes
    ``angle="radian"`` to XML; flexair passes radians everywhere.
    """
    spec.compiler.degree = False
    opt = spec.option
    opt.timestep = options.timestep_s
    opt.integrator = _INTEGRATORS[options.integrator]
    opt.solver = _SOLVERS[options.solver]
    opt.jacobian = _JACOBIANS[options.jacobian]
    opt.iterations = options.iterations
    opt.tolerance = options.tolerance
    cone = mujoco.mjtCone
    opt.cone = cone.mjCONE_ELLIPTIC if options.elliptic_cone else cone.mjCONE_PYRAMIDAL
    opt.impratio = options.impratio
    opt.gravity = list(options.gravity_m_s2)
    # MuJoCo would silently reset the state on a NaN: keep it, so the plant reports divergence
    opt.disableflags |= mujoco.mjtDisableBit.mjDSBL_AUTORESET
