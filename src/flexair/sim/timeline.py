"""A scenario's commands over time: the rigid joints' targets, the tendon bends, the setpoint.

``Timeline.advance(t)`` applies every joint and bend move due by ``t`` (moves are applied in time
order, each once); ``setpoint(t)`` is the CoG setpoint of that cycle: the scenario's takeoff and
landing ramp above the CoG's position at t = 0, or a hook's own function of (t, that position).
"""

from __future__ import annotations

from collections.abc import Callable

import numpy as np

from flexair.control import Setpoint
from flexair.errors import FlexairError
from flexair.model import RobotModel
from flexair.sim.scenario import Scenario, setpoint_height

_DUE_SLACK_S = 1e-9  # a move at t is due at the cycle whose clock reads t (float rounding)


class Timeline:
    """The scenario's targets as they stand at the current cycle (see the module docstring)."""

    def __init__(self, scenario: Scenario, model: RobotModel, rigid_names: list[str],
                 tendon_links: list[str], joints: dict[str, float], start_cog_m: np.ndarray,
                 ground_cog_z_m: float,
                 setpoint_hook: Callable[[float, np.ndarray], Setpoint] | None = None) -> None:
        self.scenario = scenario
        self._model = model
        self._rigid_names = rigid_names
        self._tendon_links = tendon_links
        self._start_cog = start_cog_m
        self._start_x, self._start_y = (float(v) for v in start_cog_m[:2])
        self._ground_cog_z = ground_cog_z_m
        self._setpoint_hook = setpoint_hook
        self.joint_target = np.array([joints[n] for n in rigid_names])
        self.bend_target = np.zeros(len(tendon_links))
        # the controller's virtual joints that follow a commanded bend (the serial-link's q4, q5)
        self.commanded_virtual: dict[str, float] = {n: 0.0 for n in model.commanded_virtual}
        self.current_setpoint = Setpoint(position_m=start_cog_m.copy())
        self._joint_moves = sorted(scenario.joint_moves, key=lambda m: m.t_s)
        self._bends = sorted(scenario.bend_moves, key=lambda m: m.t_s)

    def advance(self, t: float) -> None:
        """Apply the joint and bend moves due by ``t``."""
        while self._joint_moves and self._joint_moves[0].t_s <= t + _DUE_SLACK_S:
            move = self._joint_moves.pop(0)
            for name, value in move.targets.items():
                if name not in self._rigid_names:
                    raise FlexairError(f"scenario {self.scenario.name}: unknown joint {name!r}")
                self.joint_target[self._rigid_names.index(name)] = value
        while self._bends and self._bends[0].t_s <= t + _DUE_SLACK_S:
            bend = self._bends.pop(0)
            self.bend_target[self._tendon_links.index(bend.link)] = bend.total_rad
            self.commanded_virtual.update(self._model.bend_shares(bend.link, bend.total_rad))

    def setpoint(self, t: float) -> Setpoint:
        """The setpoint of the cycle at ``t`` (a hook's replaces the object; else it is updated
        in place, so whoever holds it sees the current one)."""
        if self._setpoint_hook is not None:
            self.current_setpoint = self._setpoint_hook(t, self._start_cog)
        else:
            self.current_setpoint.position_m = np.array([
                self._start_x, self._start_y,
                setpoint_height(self.scenario, t, self._ground_cog_z)])
        return self.current_setpoint
