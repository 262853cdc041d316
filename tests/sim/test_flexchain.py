"""The hinge chain against beam theory: first modes, static deflection, and the integrator."""

import math

import mujoco
import numpy as np
import pytest

from flexair.sim.beam_theory import (
    cantilever_bending_frequency_hz,
    cantilever_tip_deflection_m,
    cantilever_tip_twist_rad,
    cantilever_torsion_frequency_hz,
)
from flexair.sim.cantilever import (
    build_cantilever,
    free_vibration,
    static_tip_deflection_m,
    tip_response,
)
from flexair.sim.flexchain import FlexChainSpec
from flexair.sim.physics import PhysicsOptions, numerical_damping_ratio
from flexair.sim.signals import peak_decay_damping_ratio, zero_crossing_frequency_hz

# A PLA composite leaf spring (stiff vertical bending and torsion, soft horizontal bending).
STRIP = FlexChainSpec(length_m=0.4, ei_horizontal_n_m2=0.03, ei_vertical_n_m2=3.0, gj_n_m2=0.5,
                      mass_per_length_kg_m=0.5, n_segments=8, width_m=0.012, height_m=0.02,
                      damping_ratio=0.0)
TIP_MASS = 0.222
TIP_INERTIA = (4e-4, 3e-4, 3e-4)


@pytest.mark.parametrize("tip_mass", [0.0, TIP_MASS], ids=["no-tip", "tip-0.222kg"])
@pytest.mark.parametrize("direction", ["horizontal", "vertical", "torsion"])
def test_first_mode_frequency_matches_beam_theory(direction, tip_mass):
    inertia = TIP_INERTIA if tip_mass else (0.0, 0.0, 0.0)
    ref = STRIP.with_(tip_mass_kg=tip_mass, tip_inertia_kg_m2=inertia)
    f_theory = ref.reference_frequency_hz(direction)
    # >= 200 steps per period so the check is of the chain, not of the step's phase error
    step = min(1e-3, 0.005 / f_theory)
    rig = build_cantilever(STRIP, tip_mass, inertia, PhysicsOptions(timestep_s=step))
    t, x = free_vibration(rig, direction, 0.01, min(6.0 / f_theory, 20.0))
    f_chain = zero_crossing_frequency_hz(t, x)
    assert f_chain == pytest.approx(f_theory, rel=0.03)  # brief: within 10 %; it is < 1 %


def test_beam_theory_limits():
    """The tip-body roots tend to the lumped-spring answers when the tip dominates."""
    ei, mu, length = 2.0, 0.01, 0.5
    heavy = 10.0
    f = cantilever_bending_frequency_hz(ei, mu, length, heavy)
    lumped = math.sqrt(3 * ei / length**3 / (heavy + 33 / 140 * mu * length)) / (2 * math.pi)
    assert f == pytest.approx(lumped, rel=1e-3)
    f_t = cantilever_torsion_frequency_hz(0.5, 1e-6, length, 1e-2)
    assert f_t == pytest.approx(math.sqrt(0.5 / length / (1e-2 + 1e-6 * length / 3))
                                / (2 * math.pi), rel=1e-3)
    assert cantilever_bending_frequency_hz(ei, mu, length) == pytest.approx(
        1.875104**2 / (2 * math.pi) * math.sqrt(ei / (mu * length**4)), rel=1e-5)


@pytest.mark.parametrize("direction,force", [("vertical", 1.0), ("horizontal", 0.02)])
def test_static_tip_deflection_matches_pl3_over_3ei(direction, force):
    delta = static_tip_deflection_m(STRIP, direction, force)
    ei = STRIP.stiffness_n_m2(direction)
    reference = cantilever_tip_deflection_m(force, ei, STRIP.length_m)
    # the lumped chain is P L^3/3EI (1 - 1/(4 n^2)): 0.4 % low at n = 8 (plus the massive
    # chain's own small geometric effects)
    assert delta == pytest.approx(reference * (1 - 1 / (4 * STRIP.n_segments**2)), rel=5e-3)
    assert delta == pytest.approx(reference, rel=1e-2)


def test_static_tip_twist_is_exact():
    rig = build_cantilever(STRIP.with_(damping_ratio=0.7))
    m = rig.model
    d = mujoco.MjData(m)
    torque = 0.01
    for _ in range(3000):
        d.xfrc_applied[rig.tip_body_id, 3:] = d.xmat[rig.tip_body_id].reshape(3, 3)[:, 0] * torque
        mujoco.mj_step(m, d)
    twist = tip_response(rig, d, "torsion")
    assert twist == pytest.approx(cantilever_tip_twist_rad(torque, STRIP.gj_n_m2,
                                                           STRIP.length_m), rel=2e-3)


def test_discrete_numerical_damping_is_backward_euler():
    """An undamped chain's first vertical mode decays at zeta = ln(1+(wh)^2)/(2wh) ~ pi f h."""
    rig = build_cantilever(STRIP, TIP_MASS, TIP_INERTIA, PhysicsOptions(timestep_s=1e-3))
    t, x = free_vibration(rig, "vertical", 0.01, 2.0)
    f = zero_crossing_frequency_hz(t, x)
    zeta = peak_decay_damping_ratio(x, rest=0.0)
    assert zeta == pytest.approx(numerical_damping_ratio(f, 1e-3), rel=0.05)
    assert zeta == pytest.approx(math.pi * f * 1e-3, rel=0.05)


def test_structural_damping_ratio_of_the_first_mode():
    """damping_ratio is the first mode's zeta (numerical damping kept small by a small step)."""
    spec = STRIP.with_(damping_ratio=0.02)
    rig = build_cantilever(spec, TIP_MASS, TIP_INERTIA, PhysicsOptions(timestep_s=1e-4))
    t, x = free_vibration(rig, "vertical", 0.01, 1.5)
    f = zero_crossing_frequency_hz(t, x)
    zeta = peak_decay_damping_ratio(x, rest=0.0)
    assert zeta == pytest.approx(0.02 + numerical_damping_ratio(f, 1e-4), rel=0.1)


def test_explicit_integrators_diverge_where_discrete_is_stable():
    """Why the plant uses ``discrete``: a bare PLA chain at 1 ms."""
    results = {}
    for integrator in ("implicitfast", "discrete"):
        rig = build_cantilever(STRIP, physics=PhysicsOptions(integrator=integrator))
        m = rig.model
        d = mujoco.MjData(m)
        for direction in ("vertical", "torsion"):
            d.qpos[rig.joint_qpos_indices(direction)] = 0.002
        stable = True
        for _ in range(500):
            mujoco.mj_step(m, d)
            if not np.all(np.isfinite(d.qpos)) or np.abs(d.qpos).max() > 0.05:
                stable = False
                break
        results[integrator] = stable
    assert results == {"implicitfast": False, "discrete": True}


def test_chain_stiffness_and_mass():
    rig = build_cantilever(STRIP)
    m = rig.model
    seg = STRIP.length_m / STRIP.n_segments
    for direction, stiffness in (("horizontal", STRIP.ei_horizontal_n_m2),
                                 ("vertical", STRIP.ei_vertical_n_m2),
                                 ("torsion", STRIP.gj_n_m2)):
        ids = [m.joint(n).id for n in rig.chain.joints[direction]]
        assert len(ids) == STRIP.n_segments
        np.testing.assert_allclose(m.jnt_stiffness[ids], stiffness / seg)
    assert m.body_mass.sum() == pytest.approx(STRIP.mass_per_length_kg_m * STRIP.length_m)


def test_reversed_chain_has_the_same_hinges():
    from flexair.sim.flexchain import add_flex_chain

    spec = mujoco.MjSpec()
    forward = add_flex_chain(spec.worldbody, "f", STRIP)
    backward = add_flex_chain(spec.worldbody, "b", STRIP, pos=(0.0, 1.0, 0.0), reversed_=True)
    m = spec.compile()
    d = mujoco.MjData(m)
    mujoco.mj_forward(m, d)
    # node i sits at (i + 1/2) l from the link's root in both: the reversed root is the tip
    for i in range(STRIP.n_segments):
        xf = d.xanchor[m.joint(forward.joints["horizontal"][i]).id][0]
        xb = d.xanchor[m.joint(backward.joints["horizontal"][i]).id][0]
        assert xf == pytest.approx((i + 0.5) * STRIP.segment_length_m)
        assert xb == pytest.approx(STRIP.length_m - (i + 0.5) * STRIP.segment_length_m)
    assert backward.horizontal_sign == -1.0
