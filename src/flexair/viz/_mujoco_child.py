"""Child process of the MuJoCo renderer: loads a compiled model, renders the given qpos frames.

Run as ``python -m flexair.viz._mujoco_child JOB.npz OUT.npy`` with ``MUJOCO_GL`` set (``egl`` or
``osmesa``); OUT ``-`` writes the frames (.npy) to stdout, anything else the libraries print there
going to stderr (a clip's frames are ~100 MB: a pipe spares the disk). It is a separate process
because MuJoCo picks its OpenGL backend once, when it is first imported, and because a broken GL
driver may crash a process rather than raise. It imports only numpy and mujoco. Exit status 0
with OUT written, else non-zero with the reason on stderr. ``samples`` (optional) sets the
multisample anti-aliasing; ``azimuth`` is one angle or one per frame.
"""

from __future__ import annotations

import io
import os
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
    if "samples" in job:  # multisample anti-aliasing (MuJoCo's default 4)
        model.vis.quality.offsamples = int(job["samples"])
    model.vis.headlight.ambient[:] = (0.45, 0.45, 0.45)  # the plant's model has no lights
    model.vis.headlight.diffuse[:] = (0.65, 0.65, 0.65)
    model.vis.headlight.specular[:] = (0.1, 0.1, 0.1)
    data = mujoco.MjData(model)
    renderer = mujoco.Renderer(model, height=height, width=width)
    camera = mujoco.MjvCamera()
    camera.type = mujoco.mjtCamera.mjCAMERA_FREE
    camera.distance = float(job["distance"])
    camera.elevation = float(job["elevation"])
    sites = np.asarray(job["site_ids"], dtype=int)
    tracked = set(job["tracked_indices"])
    scale = float(job["thrust_scale"])
    frames = len(job["qpos"])
    azimuth = np.broadcast_to(np.asarray(job["azimuth"], dtype=float), (frames,))  # or per frame
    images = np.zeros((frames, height, width, 3), dtype=np.uint8)
    try:
        for i, qpos in enumerate(job["qpos"]):
            data.qpos[:] = qpos
            mujoco.mj_kinematics(model, data)
            camera.lookat[:] = job["lookat"][i]
            camera.azimuth = float(azimuth[i])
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
        print("usage: python -m flexair.viz._mujoco_child JOB.npz OUT.npy|-", file=sys.stderr)
        return 2
    out = argv[1]
    if out == "-":  # keep stdout for the frames alone: whatever else is printed goes to stderr
        sys.stdout.flush()
        frames_fd = os.dup(1)
        os.dup2(2, 1)
    try:
        with np.load(argv[0], allow_pickle=False) as data:
            job = {key: data[key] for key in data.files}
        images = render(job)
    except Exception as error:  # report any GL or model failure to the parent in one line
        print(f"{type(error).__name__}: {error}".splitlines()[0], file=sys.stderr)
        return 3
    if out == "-":
        buffer = io.BytesIO()  # np.save needs a seekable file; a pipe is not
        np.save(buffer, images)
        with os.fdopen(frames_fd, "wb") as stream:
            stream.write(buffer.getbuffer())
    else:
        np.save(out, images)
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
