"""A flexible leaf-spring link as a chain of rigid segments joined by spring hinges (MjSpec).

MuJoCo 4 removed the ``cable`` plugin and ``<composite>``; a 1D ``flexcomp`` exists but a rigid
thruster body is awkward to hang on its free tip. A hinge chain is plain joints, so any body can be
attached to its tip, a weld can close a loop through it, and its stiffness is exact by construction.

Discretisation (link frame: x along the link, y horizontal, z up). The link of length L is cut into
n elements of length l = L / n and each element's bending/torsion compliance is lumped into one
hinge node at the element's middle, x_i = (i + 1/2) l, i = 0 .. n-1, with

    k_horizontal = EI_horizontal / l   (hinge about z: the soft, in-plane morphing bending)
    k_vertical   = EI_vertical / l     (hinge about y: the stiff, out-of-plane bending)
    k_torsion    = GJ / l              (hinge about x: twist)

Under a tip load this gives the tip deflection P L^3 / (3 EI) (1 - 1 / (4 n^2)) (0.4 % low at
n = 8) and the exact tip twist T L / GJ. The rigid pieces between nodes carry the distributed mass:
a jointless root piece [0, l/2] welded to the parent, n - 1 full pieces of length l and a tip half
piece [L - l/2, L]; each has mass mu * length, its centre of mass at its middle and the inertia of a
uniform box of the section envelope (the polar part from ``polar_inertia_per_length_kg_m``).

Damping is structural and stiffness proportional, per bending/torsion direction:
c_j = (2 zeta / omega_1) k_j, where omega_1 is that direction's first cantilever frequency of this
chain carrying the given tip body (Euler-Bernoulli / Saint-Venant). The first mode of each direction
then has damping ratio ``damping_ratio`` (default 0.02, i.e. a PLA loss factor eta = 2 zeta ~ 0.04)
and higher modes more (zeta_k = zeta omega_k / omega_1), as in a real printed strip. In a robot the
chain is not a clean cantilever, so its modes' ratios differ by f_mode / f_reference. The integrator
adds numerical damping on top (see ``flexair.sim.physics``).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field, replace
from typing import Any

import mujoco
import numpy as np

from flexair.sim.beam_theory import (
    cantilever_bending_frequency_hz,
    cantilever_torsion_frequency_hz,
)

#: Hinge directions of a node, in the order the joints are added to each segment body.
DIRECTIONS: tuple[str, ...] = ("horizontal", "vertical", "torsion")
_AXIS_LINK = {
    "horizontal": (0.0, 0.0, 1.0),
    "vertical": (0.0, 1.0, 0.0),
    "torsion": (1.0, 0.0, 0.0),
}
_SUFFIX = {"horizontal": "h", "vertical": "v", "torsion": "t"}


@dataclass(frozen=True)
class FlexChainSpec:
    """Mechanical data of one flexible link, in SI units, in the link frame (x along the link).

    The four section fields carry the names of the design module's ``SectionStiffness``.
    ``width_m`` (along y) and ``height_m`` (along z) are the section's envelope: they size the
    contact geoms and, unless ``polar_inertia_per_length_kg_m`` is given, the polar mass moment
    rho*Ip = mu (w^2 + h^2) / 12. ``tip_*`` describe the body the link carries at its tip and are
    used only to place the damping (see the module docstring).
    """

    length_m: float
    ei_horizontal_n_m2: float
    ei_vertical_n_m2: float
    gj_n_m2: float
    mass_per_length_kg_m: float
    n_segments: int = 8
    width_m: float = 0.02
    height_m: float = 0.03
    polar_inertia_per_length_kg_m: float | None = None
    damping_ratio: float = 0.02
    tip_mass_kg: float = 0.0
    tip_inertia_kg_m2: tuple[float, float, float] = (0.0, 0.0, 0.0)
    directions: tuple[str, ...] = DIRECTIONS

    def __post_init__(self) -> None:
        if self.n_segments < 1:
            raise ValueError("n_segments must be >= 1")
        for key in ("length_m", "mass_per_length_kg_m", "width_m", "height_m"):
            if not getattr(self, key) > 0.0:
                raise ValueError(f"{key} must be positive, got {getattr(self, key)}")
        for direction in self.directions:
            if direction not in DIRECTIONS:
                raise ValueError(f"unknown hinge direction {direction!r}")
            if not self.stiffness_n_m2(direction) > 0.0:
                raise ValueError(f"{direction} stiffness must be positive")
        if self.damping_ratio < 0.0:
            raise ValueError("damping_ratio must be >= 0")

    @classmethod
    def from_section(cls, section: Any, length_m: float, **overrides: Any) -> FlexChainSpec:
        """Build from anything with the ``SectionStiffness`` fields (duck-typed on purpose)."""
        return cls(
            length_m=length_m,
            ei_horizontal_n_m2=float(section.ei_horizontal_n_m2),
            ei_vertical_n_m2=float(section.ei_vertical_n_m2),
            gj_n_m2=float(section.gj_n_m2),
            mass_per_length_kg_m=float(section.mass_per_length_kg_m),
            **overrides,
        )

    def with_(self, **changes: Any) -> FlexChainSpec:
        return replace(self, **changes)

    @property
    def segment_length_m(self) -> float:
        return self.length_m / self.n_segments

    @property
    def polar_inertia_per_length(self) -> float:
        """rho*Ip in kg m (mass moment of inertia about the link axis per unit length)."""
        if self.polar_inertia_per_length_kg_m is not None:
            return self.polar_inertia_per_length_kg_m
        return self.mass_per_length_kg_m * (self.width_m**2 + self.height_m**2) / 12.0

    def stiffness_n_m2(self, direction: str) -> float:
        return {
            "horizontal": self.ei_horizontal_n_m2,
            "vertical": self.ei_vertical_n_m2,
            "torsion": self.gj_n_m2,
        }[direction]

    def hinge_stiffness_n_m_rad(self, direction: str) -> float:
        """k = EI / l (GJ / l for torsion) of one hinge node."""
        return self.stiffness_n_m2(direction) / self.segment_length_m

    def reference_frequency_hz(self, direction: str) -> float:
        """First cantilever frequency of this direction with the tip body (damping reference)."""
        ixx, iyy, izz = self.tip_inertia_kg_m2
        if direction == "torsion":
            return cantilever_torsion_frequency_hz(
                self.gj_n_m2, self.polar_inertia_per_length, self.length_m, ixx
            )
        tip_rot = izz if direction == "horizontal" else iyy
        return cantilever_bending_frequency_hz(
            self.stiffness_n_m2(direction),
            self.mass_per_length_kg_m,
            self.length_m,
            self.tip_mass_kg,
            tip_rot,
        )

    def hinge_damping_n_m_s_rad(self, direction: str) -> float:
        """c = (2 zeta / omega_1) k: stiffness-proportional damping, zeta at the first mode."""
        if self.damping_ratio == 0.0:
            return 0.0
        omega = 2.0 * math.pi * self.reference_frequency_hz(direction)
        return 2.0 * self.damping_ratio / omega * self.hinge_stiffness_n_m_rad(direction)


@dataclass
class FlexChain:
    """What ``add_flex_chain`` built: names to find things in the compiled model, and the tip body.

    ``tip_body`` is the MjSpec body of the last segment; ``tip_pos_m`` is the chain's end (x = L
    along the chain) in that body's frame: attach the tip load (a thruster unit, the next chain)
    there. ``joints[direction][i]`` is node i counted from the link's own root. ``root_spec``
    is the jointless root piece (add a joint to it to make the link's root revolute).
    """

    name: str
    spec: FlexChainSpec
    root_body: str
    segment_bodies: list[str]
    joints: dict[str, list[str]]
    tip_body: Any = field(repr=False)
    tip_pos_m: np.ndarray = field(repr=False)
    tip_site: str = ""
    root_spec: Any = field(default=None, repr=False)
    reversed_: bool = False

    @property
    def horizontal_sign(self) -> float:
        """+1, or -1 for a reversed chain: the link's in-plane bend at node i is sign * q_i."""
        return -1.0 if self.reversed_ else 1.0

    @property
    def all_joints(self) -> list[str]:
        return [name for direction in DIRECTIONS for name in self.joints.get(direction, [])]


def _box_inertia(mass: float, lx: float, ly: float, lz: float, polar: float) -> list[float]:
    return [
        polar,
        mass * (lx**2 + lz**2) / 12.0,
        mass * (lx**2 + ly**2) / 12.0,
    ]


def _add_piece(
    body: Any, spec: FlexChainSpec, length: float, geom_kwargs: dict[str, Any], name: str
) -> None:
    mass = spec.mass_per_length_kg_m * length
    body.explicitinertial = True
    body.mass = mass
    body.ipos = [length / 2.0, 0.0, 0.0]
    body.inertia = _box_inertia(
        mass, length, spec.width_m, spec.height_m, spec.polar_inertia_per_length * length
    )
    body.add_geom(
        name=f"{name}_geom",
        type=mujoco.mjtGeom.mjGEOM_BOX,
        size=[length / 2.0, spec.width_m / 2.0, spec.height_m / 2.0],
        pos=[length / 2.0, 0.0, 0.0],
        density=0.0,
        **geom_kwargs,
    )


def add_flex_chain(
    parent: Any,
    name: str,
    spec: FlexChainSpec,
    pos: tuple[float, float, float] | np.ndarray = (0.0, 0.0, 0.0),
    quat: tuple[float, float, float, float] | np.ndarray = (1.0, 0.0, 0.0, 0.0),
    *,
    geom_kwargs: dict[str, Any] | None = None,
    reversed_: bool = False,
) -> FlexChain:
    """Add the hinge chain of ``spec`` under the MjSpec body ``parent``.

    ``pos``/``quat`` place the chain's root frame (x along the chain) in ``parent``'s frame; the
    root is clamped to the parent. ``geom_kwargs`` go to every segment geom (contype,
    conaffinity, friction, rgba ...). Joint names are ``{name}_{i}_{h|v|t}`` with i the node
    index counted from the link's own root, bodies ``{name}_root`` and ``{name}_{i}``, the tip
    site ``{name}_tip``.

    ``reversed_`` builds the same link from its tip to its root (the builder does this to re-root
    a closed loop, halving the tree's depth). The chain is symmetric, so the physics is the same;
    the root frame is then the link's tip frame turned by pi about z (x pointing back along the
    link), bodies are named ``{name}_r{k}``, node names keep the link's own numbering, and a
    horizontal hinge angle is the negative of the link's bend at that node (``horizontal_sign``).
    """
    geom_kwargs = dict(geom_kwargs or {})
    seg = spec.segment_length_m
    n = spec.n_segments
    root = parent.add_body(name=f"{name}_root", pos=[float(v) for v in pos],
                           quat=[float(v) for v in quat])
    _add_piece(root, spec, seg / 2.0, geom_kwargs, f"{name}_root")
    joints: dict[str, list[str]] = {d: [] for d in spec.directions}
    bodies: list[str] = []
    body = root
    for k in range(n):
        node = n - 1 - k if reversed_ else k
        body_name = f"{name}_r{k}" if reversed_ else f"{name}_{k}"
        body = body.add_body(name=body_name, pos=[seg / 2.0 if k == 0 else seg, 0.0, 0.0])
        for direction in spec.directions:
            joint_name = f"{name}_{node}_{_SUFFIX[direction]}"
            body.add_joint(
                name=joint_name,
                type=mujoco.mjtJoint.mjJNT_HINGE,
                axis=list(_AXIS_LINK[direction]),
                stiffness=[spec.hinge_stiffness_n_m_rad(direction), 0.0, 0.0],
                damping=[spec.hinge_damping_n_m_s_rad(direction), 0.0, 0.0],
            )
            joints[direction].append(joint_name)
        length = seg if k < n - 1 else seg / 2.0
        _add_piece(body, spec, length, geom_kwargs, body_name)
        bodies.append(body_name)
    if reversed_:
        joints = {d: names[::-1] for d, names in joints.items()}
    tip_pos = np.array([seg / 2.0, 0.0, 0.0])
    body.add_site(name=f"{name}_tip", pos=tip_pos.tolist(), size=[0.005, 0.005, 0.005])
    return FlexChain(
        name=name,
        spec=spec,
        root_body=f"{name}_root",
        segment_bodies=bodies,
        joints=joints,
        tip_body=body,
        tip_pos_m=tip_pos,
        tip_site=f"{name}_tip",
        root_spec=root,
        reversed_=reversed_,
    )


def add_tip_body(
    chain: FlexChain,
    name: str,
    mass_kg: float,
    inertia_kg_m2: tuple[float, float, float],
    com_offset_m: tuple[float, float, float] = (0.0, 0.0, 0.0),
    geom_size_m: float = 0.02,
    geom_kwargs: dict[str, Any] | None = None,
) -> Any:
    """Rigidly attach a lumped body (mass, diagonal inertia at its CoM) at the chain's tip."""
    body = chain.tip_body.add_body(name=name, pos=chain.tip_pos_m.tolist())
    body.explicitinertial = True
    body.mass = mass_kg
    body.ipos = list(com_offset_m)
    body.inertia = list(inertia_kg_m2)
    body.add_geom(
        name=f"{name}_geom",
        type=mujoco.mjtGeom.mjGEOM_SPHERE,
        size=[geom_size_m, 0.0, 0.0],
        pos=list(com_offset_m),
        density=0.0,
        **dict(geom_kwargs or {}),
    )
    return body
