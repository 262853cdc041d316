"""flexair modes: the linearisation against independent computations.

- open loop (MuJoCo's one-step Jacobian) of a clamped link against Euler-Bernoulli / Saint-Venant
  beam theory;
- the closed-loop method (ERA on a kicked free response) against the Jacobian's eigenvalues,
  on the clamped link and on the flying robot's structure;
- the command on the paper's morphed loop-link.
"""

import json
import math

import mujoco
import numpy as np
import pytest

from flexair.cli import main as cli
from flexair.sim.cantilever import build_cantilever
from flexair.sim.flexchain import FlexChainSpec
from flexair.sim.modes import stable_era, transition_eigen
from flexair.sim.physics import PhysicsOptions

STRIP = FlexChainSpec(length_m=0.35, ei_horizontal_n_m2=0.05, ei_vertical_n_m2=0.4, gj_n_m2=0.07,
                      mass_per_length_kg_m=0.5, n_segments=8, width_m=0.012, height_m=0.02,
                      damping_ratio=0.02)
TIP_MASS, TIP_INERTIA = 0.222, (4e-4, 3e-4, 3e-4)
STEP_S = 5e-4


def clamped_link():
    return build_cantilever(STRIP, TIP_MASS, TIP_INERTIA, PhysicsOptions(timestep_s=STEP_S))


def continuous(z: np.ndarray, dt: float) -> np.ndarray:
    return np.log(z.astype(complex)) / dt


def first_mode_of(rig, s: np.ndarray, vectors: np.ndarray, direction: str) -> complex:
    """The lowest oscillatory pole whose eigenvector lives mostly on ``direction``'s hinges."""
    dofs = rig.joint_dof_indices(direction)
    candidates = []
    for si, v in zip(s, vectors.T, strict=True):
        if si.imag <= 1e-6:
            continue
        position = np.abs(v[: rig.model.nv]) ** 2
        if position[dofs].sum() > 0.5 * position.sum():
            candidates.append(si)
    return min(candidates, key=lambda si: si.imag)


@pytest.mark.parametrize("direction", ["horizontal", "vertical", "torsion"])
def test_open_loop_modes_of_a_clamped_link_match_beam_theory(direction):
    rig = clamped_link()
    data = mujoco.MjData(rig.model)
    mujoco.mj_forward(rig.model, data)
    z, vectors = transition_eigen(rig.model, data)
    s = first_mode_of(rig, continuous(z, STEP_S), vectors, direction)
    theory = STRIP.with_(tip_mass_kg=TIP_MASS, tip_inertia_kg_m2=TIP_INERTIA)
    assert abs(s) / (2 * math.pi) == pytest.approx(theory.reference_frequency_hz(direction),
                                                  rel=0.02)
    # the structural damping is set to 2 % at this mode; the discrete integrator adds ~pi f h
    assert -s.real / abs(s) == pytest.approx(0.02 + math.pi * abs(s) / (2 * math.pi) * STEP_S,
                                             abs=0.004)


def free_decay(model, data, sample_every: int, samples: int, kick: np.ndarray) -> np.ndarray:
    """DOF-space displacement from the start, sampled, after a velocity kick."""
    start = data.qpos.copy()
    data.qvel[:] += kick
    out = np.zeros((samples, model.nv))
    for k in range(samples):
        mujoco.mj_step(model, data, sample_every)
        mujoco.mj_differentiatePos(model, out[k], 1.0, start, data.qpos)
    return out.T


def test_era_recovers_the_jacobian_modes_of_a_clamped_link_from_its_free_decay():
    rig = clamped_link()
    m = rig.model
    data = mujoco.MjData(m)
    mujoco.mj_forward(m, data)
    z, _ = transition_eigen(m, data)
    exact = continuous(z, STEP_S)
    sample_every = 10  # 200 Hz, the controller's rate
    kick = 1e-3 * np.random.default_rng(1).standard_normal(m.nv)
    response = free_decay(m, data, sample_every, 1200, kick)
    era_z, _ = stable_era(response, order=40, block_rows=20, outputs=24)
    fitted = continuous(era_z, STEP_S * sample_every)
    low = [si for si in exact if 0 < si.imag and abs(si) < 2 * math.pi * 15]
    assert len(low) >= 3  # first in-plane, vertical and twist modes
    for si in low:
        nearest = fitted[np.argmin(np.abs(fitted - si))]
        assert abs(nearest.imag - si.imag) / si.imag < 0.01
        assert abs(-nearest.real / abs(nearest) + si.real / abs(si)) < 0.005


@pytest.fixture(scope="module")
def morphed_loop_link(tmp_path_factory):
    plot = tmp_path_factory.mktemp("modes") / "modes.png"
    code, out = None, None
    import contextlib
    import io

    buffer = io.StringIO()
    with contextlib.redirect_stdout(buffer):
        code = cli(["modes", "loop-link", "--joint", "q1=1.5", "--joint", "q3=1.5", "--json",
                    "--plot", str(plot)])
    out = json.loads(buffer.getvalue())
    return code, out, plot


def test_modes_command_on_the_morphed_loop_link(morphed_loop_link):
    code, out, plot = morphed_loop_link
    assert code == 0
    assert plot.stat().st_size > 10_000
    assert out["shape"]["joint_targets"] == {"q1": 1.5, "q2": 1.3, "q3": 1.5}
    assert isinstance(out["shape"]["shape_reached"], bool)
    least = out["least_damped_structural_closed_loop"]
    assert least is not None and 0.3 < least["frequency_hz"] < 40.0
    assert least["kind"] == "structural"
    kinds = {m["kind"] for m in out["open_loop"]}
    assert "structural" in kinds
    links = {m["motion"].rsplit(" of ", 1)[-1] for m in out["open_loop"]
             if m["kind"] == "structural"}
    assert links <= {"flex1", "flex2"}
    assert out["record_used_s"] >= 1.0 and out["nonlinearity"] < 0.15


def test_modes_command_rejects_an_unknown_joint(capsys):
    assert cli(["modes", "loop-link", "--joint", "q9=1.0"]) == 2
    assert "q9" in capsys.readouterr().err
