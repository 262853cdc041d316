"""Child process of the MuJoCo renderer: loads a compiled model, renders the given qpos frames.

Run as ``python -m flexair.viz._mujoco_child JOB.npz OUT.npy`` with ``MUJOCO_GL`` set (``egl`` or
``osmesa``). It is a separate process because MuJoCo picks its OpenGL backend once, when it is
first imported, and because a broken GL driver may crash a process rather than raise. It imports
only numpy and mujoco. Exit status 0 with OUT written, else non-zero with the reason on stderr.
"""

from __future__ import annotations

import sys

import numpy as np

ARROW_RGBA = np.array([0.9, 0.1, 0.1, 0.9], dtype=np.float32)
TRACKED_RGBA = np.array([0.1, 0.7, 0.2, 0.9], dtype=np.float32)


def _add_arrow(scene, start: np.ndarray, end: np.ndarray, rgba: np.ndarray, width: float) -> None:
    import mujoco

    if scene.ngeom >= scene.maxgeom or np.linalg.norm(end - start) < 1e-6:
        return
    geom = scene.geoms[scene.ngeom]
    mujoco.mjv_initGeom(geom, mujoco.mjtGeom.mjGEOM_ARROW, np.zeros(3), np.zeros(3),
                        np.eye(3).reshape(9), rgba)
    mujoco.mjv_connector(geom, mujoco.mjtGeom.mjGEOM_ARROW, width, start, end)
    scene.ngeom += 1


def render(job: dict) -> np.ndarray:
    import mujoco

    model = mujoco.MjModel.from_binary_path(str(job["model_path"]))
    width, height = int(job["width"]), int(job["height"])
    model.vis.global_.offwidth = max(model.vis.global_.offwidth, width)
    model.vis.global_.offheight = max(model.vis.global_.offheight, height)
    model.vis.headlight.ambient[:] = (0.45, 0.45, 0.45)  # the plant's model has no lights
    model.vis.headlight.diffuse[:] = (0.65, 0.65, 0.65)
    model.vis.headlight.specular[:] = (0.1, 0.1, 0.1)
    data = mujoco.MjData(model)
    renderer = mujoco.Renderer(model, height=height, width=width)
    camera = mujoco.MjvCamera()
    camera.type = mujoco.mjtCamera.mjCAMERA_FREE
    camera.distance = float(job["distance"])
    camera.azimuth = float(job["azimuth"])
    camera.elevation = float(job["elevation"])
    sites = np.asarray(job["site_ids"], dtype=int)
    tracked = set(job["tracked_indices"])
    scale = float(job["thrust_scale"])
    images = np.zeros((len(job["qpos"]), height, width, 3), dtype=np.uint8)
    try:
        for i, qpos in enumerate(job["qpos"]):
            data.qpos[:] = qpos
            mujoco.mj_kinematics(model, data)
            camera.lookat[:] = job["lookat"][i]
            renderer.update_scene(data, camera)
            for n, site in enumerate(sites):
                start = data.site_xpos[site].copy()
                axis = data.site_xmat[site].reshape(3, 3)[:, 2]
                rgba = TRACKED_RGBA if n in tracked else ARROW_RGBA
                _add_arrow(renderer.scene, start, start + axis * job["thrust"][i, n] * scale,
                           rgba, 0.015)
            images[i] = renderer.render()
    finally:
        renderer.close()
    return images


def main(argv: list[str]) -> int:
    if len(argv) != 2:
        print("usage: python -m flexair.viz._mujoco_child JOB.npz OUT.npy", file=sys.stderr)
        return 2
    try:
        with np.load(argv[0], allow_pickle=False) as data:
            job = {key: data[key] for key in data.files}
        images = render(job)
    except Exception as error:  # report any GL or model failure to the parent in one line
        print(f"{type(error).__name__}: {error}".splitlines()[0], file=sys.stderr)
        return 3
    np.save(argv[1], images)
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
