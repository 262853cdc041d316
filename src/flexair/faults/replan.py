"""Telling the controller about a thruster fault: a new allocation problem, same flight state.

Once a fault is detected the allocator must stop asking the broken thruster for thrust it cannot
give, or the wrench it plans is never delivered. The bounds live in the robot description, so
the re-plan is a new ``Description`` (``dataclasses.replace`` of that thruster's bounds) and a
new ``Controller`` built from it, which takes over the old one's pose controller (integrators)
and mass properties so the switch does not kick the robot.
"""

from __future__ import annotations

from dataclasses import replace

from flexair.control import Controller
from flexair.description import Description
from flexair.faults.schedule import ThrusterFault
from flexair.model.wrench_space import WrenchMargins, hover_wrench, wrench_margins


def faulted_description(description: Description, fault: ThrusterFault) -> Description:
    """The description with ``fault.thruster``'s bounds set to what it can still do.

    ``zero``: [0, 0]; ``stuck``: [v, v]; ``cap``: [min(lo, v), v]. For a vectoring thruster the
    allocator bounds the (z, y) box, so a stuck total is only approximated (the box corner allows
    up to sqrt(2) v; ``thrust_commands`` clips the total back to v).
    """
    thrusters = []
    for thruster in description.thrusters:
        if thruster.name == fault.thruster:
            if fault.mode == "zero":
                low = high = 0.0
            elif fault.mode == "stuck":
                low = high = fault.value_n
            else:
                high = fault.value_n
                low = min(thruster.thrust_min_n, high)
            thruster = replace(thruster, thrust_min_n=low, thrust_max_n=high)
        thrusters.append(thruster)
    return replace(description, thrusters=tuple(thrusters))


def replanned_controller(controller: Controller, fault: ThrusterFault) -> Controller:
    """A controller for the faulted description that carries on the old one's flight state."""
    description = faulted_description(controller.description, fault)
    new = Controller(description, controller.settings)
    new.pose = controller.pose  # keep the PID integrators: no bump at the switch
    new.mass = controller.mass
    return new


def margins_of(controller: Controller) -> WrenchMargins | None:
    """Wrench-space margins of the controller's current Q and bounds (None before a Q)."""
    state = controller.state
    Q = getattr(state, "Q", None)
    if Q is None or controller.allocator.operator is None:
        return None
    layout = controller.model.layout
    return wrench_margins(Q, layout.lower_n, layout.upper_n, controller.model.controllable_rows,
                          hover_wrench(controller.model.total_mass_kg))
