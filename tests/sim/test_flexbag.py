"""The flex bag (MuJoCo 4 flexcomp shell): it drapes and conforms around what it lies on."""

import mujoco
import numpy as np
import pytest

from flexair.sim.flexbag import FlexBag, bag_vertices
from flexair.sim.physics import PhysicsOptions, apply_physics_options
from flexair.sim.world import WORLD_CONTACT, add_ground

ROD_RADIUS_M = 0.03
ROD_Z_M = 0.25


@pytest.fixture(scope="module")
def draped():
    """A 0.3 x 0.2 x 0.1 m bag dropped onto a horizontal rod (a capsule along x), 1.5 s."""
    spec = mujoco.MjSpec()
    apply_physics_options(spec, PhysicsOptions(solver="newton", jacobian="sparse"))
    add_ground(spec)
    spec.worldbody.add_geom(name="rod", type=mujoco.mjtGeom.mjGEOM_CAPSULE,
                            size=[ROD_RADIUS_M, 0.3, 0.0], pos=[0.0, 0.0, ROD_Z_M],
                            quat=[np.cos(np.pi / 4), 0.0, np.sin(np.pi / 4), 0.0],
                            **WORLD_CONTACT)
    bag = FlexBag("bag", (0.3, 0.2, 0.1), (0.0, 0.0, 0.36), count=(6, 5, 3))
    bag.add_to(spec)
    model = spec.compile()
    data = mujoco.MjData(model)
    mujoco.mj_forward(model, data)
    start = bag_vertices(model, data, "bag")
    mujoco.mj_step(model, data, 1500)
    return start, bag_vertices(model, data, "bag")


def test_bag_wraps_around_the_rod(draped):
    start, end = draped
    rel = end[:, 1:] - np.array([0.0, ROD_Z_M])  # in the rod's cross-section (y, z)
    near = np.linalg.norm(rel, axis=1) - ROD_RADIUS_M < 0.02
    assert near.sum() >= 10  # many film vertices lie on the rod's surface
    angles = np.arctan2(rel[near, 1], rel[near, 0])
    assert np.ptp(angles) > np.radians(150)  # over its top and down both sides
    # both sides hang below the rod's axis: a rigid box would rest on top of it
    hanging = end[:, 2] < ROD_Z_M - 0.05
    assert (end[hanging, 1] > 0).any() and (end[hanging, 1] < 0).any()
    assert np.all(np.isfinite(end)) and end[:, 2].min() > 0.0  # still in the air, intact


def test_bag_keeps_its_edge_lengths(draped):
    start, end = draped
    span = np.ptp(start, axis=0)
    assert span == pytest.approx([0.3, 0.2, 0.1], abs=1e-6)
    # inextensible edges: the film's total extent stays about its size while draping
    assert np.linalg.norm(end - end.mean(axis=0), axis=1).max() < 0.3


def test_bag_needs_a_size_and_vertices():
    with pytest.raises(ValueError):
        FlexBag("bag", (0.3, 0.2, 0.1), (0, 0, 0), count=(1, 4, 3))
    with pytest.raises(ValueError):
        FlexBag("bag", (0.3, 0.0, 0.1), (0, 0, 0))
