"""Frames of a flight from MuJoCo's offscreen renderer (the simulator's own model and look).

The plant's model is rebuilt from the description (``flexair.sim.builder``) and posed per frame:
the logged ``qpos`` when the log has it (the simulator's exact state, bent links included), else a
replay from logged signals: base pose (``position_true``, ``rotation_true``), rigid joints
(``joints_measured``), gimbals (``gimbal_cmd``), the loop's flexible links on a constant-curvature
arc that closes the loop (the plant's own first guess) and tendon bends as commanded. Thrust
vectors are arrows along each rotor axis, scaled by the commanded thrust (lambda).

Rendering runs in a child process (``flexair.viz._mujoco_child``) with ``MUJOCO_GL`` = ``egl``,
then ``osmesa``: MuJoCo binds its GL backend at import, and a missing or broken driver must not
take this process down. ``RendererUnavailable`` says why neither worked.
"""

from __future__ import annotations

import io
import os
import subprocess
import sys
import tempfile
from pathlib import Path

import numpy as np

from flexair.description import Description
from flexair.errors import FlexairError
from flexair.log import FlightLog
from flexair.viz.scene import THRUST_SCALE_M_PER_N, Frame, SceneBuilder, commanded_bends

BACKENDS = ("egl", "osmesa")
CHILD_TIMEOUT_S = 120.0


class RendererUnavailable(FlexairError):
    """MuJoCo's offscreen rendering does not work here (no usable EGL/OSMesa)."""


def _quat_wxyz(rotation: np.ndarray) -> np.ndarray:
    from flexair.io.mcap_log import rotation_to_quaternion

    x, y, z, w = rotation_to_quaternion(rotation)
    return np.array([w, x, y, z])


def replay_qpos(built, log: FlightLog, scene: SceneBuilder, k: int) -> np.ndarray:
    """The plant's qpos at log row ``k``: logged, else rebuilt from the logged signals."""
    from flexair.sim.built_model import loop_turning_rad

    model = built.model
    logged = scene.arrays.get("qpos")
    if logged is not None and logged.ndim == 2 and logged.shape[1] == model.nq:
        return np.asarray(logged[k], dtype=float)
    qpos = model.qpos0.copy()
    position, rotation = scene.base_pose(k)
    qpos[built.base_qpos:built.base_qpos + 3] = position
    qpos[built.base_qpos + 3:built.base_qpos + 7] = _quat_wxyz(rotation)
    angles = scene.joint_angles(k)
    qpos[built.rigid_qpos] = [angles[name] for name in built.rigid_joints]
    thrusters = list(log.meta.get("thrusters") or [])
    gimbal = scene.arrays.get("gimbal_cmd")
    if gimbal is not None and len(built.vectoring):
        qpos[built.gimbal_qpos] = [gimbal[k, thrusters.index(n)] if n in thrusters else 0.0
                                   for n in built.vectoring]
    loop_chains = [c for name, c in built.chains.items() if name in built.loop_links]
    if loop_chains:
        turning = loop_turning_rad(scene.description, angles)
        length = sum(c.chain.spec.length_m for c in loop_chains)
        for c in loop_chains:
            per_hinge = turning * c.chain.spec.segment_length_m / length
            qpos[c.qpos["horizontal"]] = c.horizontal_sign * per_hinge
    bends = commanded_bends(scene.description, log, float(scene.arrays["t"][k]))
    for name in built.tendon_links:
        c = built.chains[name]
        hinges = c.qpos["horizontal"]
        qpos[hinges] = c.horizontal_sign * bends.get(name, 0.0) / len(hinges)
    return qpos


def _job(description: Description, log: FlightLog, scene: SceneBuilder, frames: list[Frame],
         width: int, height: int, model_path: Path) -> dict:
    import mujoco

    from flexair.sim.builder import SimSettings, build_model
    from flexair.sim.physics import PhysicsOptions

    built = build_model(description, (), PhysicsOptions(), SimSettings.from_description(
        description), None)
    mujoco.mj_saveModel(built.model, str(model_path), None)
    qpos = np.array([replay_qpos(built, log, scene, f.index) for f in frames])
    logged = list(scene.thrusters)
    thrust = np.array([[f.thrust_n[logged.index(n)] if n in logged else 0.0
                        for n in built.thrusters] for f in frames])
    extent = max(float(np.max(np.linalg.norm(np.concatenate([s.points for s in f.links])
                                             - f.center, axis=1))) for f in frames)
    return {
        "model_path": str(model_path),
        "qpos": qpos,
        "lookat": np.array([f.center for f in frames]),
        "thrust": thrust,
        "site_ids": np.asarray(built.thruster_site, dtype=int),
        "tracked_indices": [int(i) for i in built.tracked],
        "thrust_scale": THRUST_SCALE_M_PER_N,
        "distance": 2.2 * extent + 0.5,
        "azimuth": 135.0,
        "elevation": -28.0,
        "width": width,
        "height": height,
    }


def render_mujoco(description: Description, log: FlightLog, scene: SceneBuilder,
                  frames: list[Frame], width: int, height: int) -> tuple[np.ndarray, str]:
    """RGB images (frames x height x width x 3) and the GL backend that made them."""
    with tempfile.TemporaryDirectory(prefix="flexair-render-") as tmp:
        folder = Path(tmp)
        job = _job(description, log, scene, frames, width, height, folder / "model.mjb")
        return run_render_job(job, folder)


def run_render_job(job: dict, folder: Path) -> tuple[np.ndarray, str]:
    """Render ``job`` (see ``flexair.viz._mujoco_child``) in a child process, trying the GL
    backends in turn; ``folder`` holds the job's file. The frames come back through a pipe."""
    np.savez(folder / "job.npz", **job)
    requested = os.environ.get("MUJOCO_GL", "").strip().lower()
    backends = (requested,) if requested in BACKENDS else BACKENDS
    reasons = []
    for backend in backends:
        env = {**os.environ, "MUJOCO_GL": backend}
        if backend == "osmesa":
            env.setdefault("PYOPENGL_PLATFORM", "osmesa")
        try:
            done = subprocess.run(
                [sys.executable, "-m", "flexair.viz._mujoco_child", str(folder / "job.npz"),
                 "-"], env=env, capture_output=True, timeout=CHILD_TIMEOUT_S, check=False)
        except subprocess.TimeoutExpired:
            reasons.append(f"{backend}: timed out after {CHILD_TIMEOUT_S:g} s")
            continue
        if done.returncode == 0 and done.stdout:
            try:
                return np.load(io.BytesIO(done.stdout), allow_pickle=False), backend
            except ValueError as error:  # not an .npy stream: say so, try the next backend
                reasons.append(f"{backend}: unreadable frames ({error})")
                continue
        lines = done.stderr.decode(errors="replace").strip().splitlines()
        reasons.append(f"{backend}: {lines[-1] if lines else f'exit {done.returncode}'}")
    raise RendererUnavailable("MuJoCo offscreen rendering unavailable (" + "; ".join(reasons)
                              + ")")


__all__ = ["RendererUnavailable", "render_mujoco", "replay_qpos", "run_render_job"]
