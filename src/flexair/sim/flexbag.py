"""A deformable bag: a closed thin shell of MuJoCo flex elements (MuJoCo 4 ``flexcomp``).

The paper grasps "a plastic bag containing a randomly placed plastic bottle". A plastic bag is a
film that neither stretches nor resists bending much: here it is a ``flexcomp type="box"
dim="2"`` surface (a closed box of triangles whose vertices are point masses) with
``<edge equality="true">``, i.e. inextensible edges held by equality constraints (MuJoCo's
documented choice for stiff cloth at large steps; the ``discrete`` integrator rejects flex
edge springs and damping) and no bending stiffness, so it drapes, crumples and conforms to
whatever it lies on or is squeezed by. Its contacts are the world objects' class (it touches
the robot, the ground and the objects inside it, not itself).

The flex is built in a child MjSpec from MJCF (MuJoCo's flexcomp generator) and attached to the
plant's spec at the bag's centre; ``FlexBag.spec_hook`` does that for ``PlantOptions``. Its
vertices are the flex's (``bag_vertices``); contacts with it carry the flex, not a geom
(``Plant.contact_forces`` names them by the flex's name).

Cost: ~80 vertices (3 DOF each) and their edge constraints make a step ~20x the robot's alone;
use a sparse Jacobian for such models (``BAG_PHYSICS``).
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

import mujoco
import numpy as np

from flexair.sim.physics import PhysicsOptions
from flexair.sim.world import WORLD_CONTACT

#: attached names get this prefix: the flex of a bag ``name`` is ``PREFIX + name``
PREFIX = "soft_"
#: the solver settings for models with a bag (the robot's PGS, with a sparse Jacobian)
BAG_PHYSICS = PhysicsOptions(jacobian="sparse")


@dataclass(frozen=True)
class FlexBag:
    """A closed box-shaped bag: full edge lengths ``size_m`` (x, y, z), centred at
    ``centre_m`` (world), ``count`` vertices along each edge, total ``mass_kg``."""

    name: str
    size_m: tuple[float, float, float]
    centre_m: tuple[float, float, float]
    mass_kg: float = 0.05
    count: tuple[int, int, int] = (8, 4, 3)
    radius_m: float = 0.004  # the film's collision half-thickness
    friction: float = 0.6
    rgba: tuple[float, float, float, float] = (0.9, 0.9, 0.95, 0.6)

    def __post_init__(self) -> None:
        if min(self.count) < 2:
            raise ValueError("a bag needs at least 2 vertices along each edge")
        if min(self.size_m) <= 0 or not self.mass_kg > 0:
            raise ValueError("a bag needs a positive size and mass")

    def mjcf(self) -> str:
        spacing = [s / (c - 1) for s, c in zip(self.size_m, self.count, strict=True)]
        contact = " ".join(f'{k}="{v}"' for k, v in WORLD_CONTACT.items())
        return f"""<mujoco><worldbody>
  <flexcomp name="{self.name}" type="box" dim="2" count="{' '.join(map(str, self.count))}"
            spacing="{' '.join(f'{s:.6g}' for s in spacing)}" radius="{self.radius_m}"
            mass="{self.mass_kg}" rgba="{' '.join(map(str, self.rgba))}">
    <edge equality="true"/>
    <contact condim="3" selfcollide="none" friction="{self.friction}" {contact}/>
  </flexcomp>
</worldbody></mujoco>"""

    def add_to(self, spec: mujoco.MjSpec) -> None:
        child = mujoco.MjSpec.from_string(self.mjcf())
        frame = spec.worldbody.add_frame(pos=list(self.centre_m))
        spec.attach(child, frame=frame, prefix=PREFIX)

    def spec_hook(self, then: Callable[[mujoco.MjSpec], None] | None = None
                  ) -> Callable[[mujoco.MjSpec], None]:
        """A ``PlantOptions.spec_hook`` adding the bag (and running ``then`` after it)."""

        def hook(spec: mujoco.MjSpec) -> None:
            self.add_to(spec)
            if then is not None:
                then(spec)

        return hook


def bag_vertices(model: mujoco.MjModel, data: mujoco.MjData, name: str) -> np.ndarray:
    """World positions of the vertices of bag ``name``, (n, 3)."""
    flex = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_FLEX, PREFIX + name)
    if flex < 0:
        raise KeyError(f"no flex bag {name!r}")
    start = int(model.flex_vertadr[flex])
    return data.flexvert_xpos[start:start + int(model.flex_vertnum[flex])].copy()
