"""Scenarios as data: a timeline of setpoints, joint and tendon commands, and world objects.

A scenario never contains code paths: takeoff, hover, in-air morphing, a tendon bend and landing
are all the same few fields. Times are seconds from the start of the run.
"""

from __future__ import annotations

from dataclasses import asdict, dataclass, field, replace

from flexair.errors import FlexairError
from flexair.sim.world import WorldObject


@dataclass(frozen=True)
class JointMove:
    """At ``t_s``, command the rigid joints to ``targets`` (rad); the servos move at max speed."""

    t_s: float
    targets: dict


@dataclass(frozen=True)
class BendMove:
    """At ``t_s``, command a tendon-driven flexible link's total bend (rad), e.g. q4 + q5."""

    t_s: float
    link: str
    total_rad: float


@dataclass(frozen=True)
class Scenario:
    name: str
    summary: str
    duration_s: float
    start_on_ground: bool = True
    start_height_m: float = 1.0  # base height when starting in the air
    hover_height_m: float = 1.0  # CoG setpoint after takeoff
    takeoff_start_s: float = 0.5
    takeoff_duration_s: float = 2.5  # setpoint ramp from the ground to hover_height_m
    land_at_s: float | None = None  # start descending (same ramp, downwards)
    joint_moves: tuple[JointMove, ...] = ()
    bend_moves: tuple[BendMove, ...] = ()
    initial_joints: dict = field(default_factory=dict)  # overrides the hover shape at t=0
    settle_time_s: float = 4.0  # max_tilt and position_rms are taken after this
    analysis_window_s: tuple[float, float] | None = None
    objects: tuple[WorldObject, ...] = ()

    def __post_init__(self) -> None:
        if not self.duration_s > 0:
            raise FlexairError(f"scenario {self.name}: duration_s must be positive")
        if self.analysis_window_s is not None:
            t0, t1 = self.analysis_window_s
            if not 0 <= t0 < t1:
                raise FlexairError(f"scenario {self.name}: analysis_window_s must be 0 <= t0 < t1")

    def with_duration(self, duration_s: float) -> Scenario:
        """The same scenario cut or extended to ``duration_s`` (the analysis window follows)."""
        window = self.analysis_window_s
        if window is not None:
            window = (min(window[0], duration_s * 0.5), duration_s)
        return replace(self, duration_s=duration_s, analysis_window_s=window)

    def to_dict(self) -> dict:
        return asdict(self)


def setpoint_height(scenario: Scenario, t_s: float, ground_cog_z_m: float) -> float:
    """The CoG height setpoint: a smooth ramp up for takeoff and down for landing."""
    if not scenario.start_on_ground:
        height = scenario.hover_height_m
    else:
        fraction = _smooth_ramp((t_s - scenario.takeoff_start_s) / scenario.takeoff_duration_s)
        height = ground_cog_z_m + fraction * (scenario.hover_height_m - ground_cog_z_m)
    if scenario.land_at_s is not None and t_s > scenario.land_at_s:
        fraction = _smooth_ramp((t_s - scenario.land_at_s) / scenario.takeoff_duration_s)
        height -= fraction * (scenario.hover_height_m - ground_cog_z_m + 0.05)
    return height


def _smooth_ramp(x: float) -> float:
    x = min(max(x, 0.0), 1.0)
    return x * x * (3.0 - 2.0 * x)


EVERY_ROBOT = None  # a built-in scenario every robot has
# The built-in scenarios, each with the robot it is for: every robot's, plus the paper's
# morphing for the two prototypes. ``builtin_scenarios`` and the CLI's help read this table.
BUILTIN_SCENARIOS: tuple[tuple[str | None, Scenario], ...] = (
    (EVERY_ROBOT, Scenario("hover", "take off from the ground and hold a point", 12.0)),
    (EVERY_ROBOT, Scenario("takeoff", "take off and climb to 1 m", 8.0, settle_time_s=5.0)),
    (EVERY_ROBOT, Scenario("land", "take off, hover, land", 14.0, land_at_s=8.0,
                           settle_time_s=4.0)),
    ("loop-link", Scenario(
        "morph", "in-air morphing: q1 = q3 -> 1.5 rad (paper Sec. VI-B)", 40.0,
        start_on_ground=False, joint_moves=(JointMove(2.0, {"q1": 1.5, "q3": 1.5}),),
        settle_time_s=2.0, analysis_window_s=(10.0, 40.0))),
    ("serial-link", Scenario(
        "bend", "in-air morphing: tendon bend q4 + q5 -> 1.0 rad (paper Sec. VI-B)", 30.0,
        start_on_ground=False, bend_moves=(BendMove(2.0, "flex", 1.0),),
        settle_time_s=2.0, analysis_window_s=(8.0, 30.0))),
)


def builtin_scenarios(robot_name: str) -> dict[str, Scenario]:
    """The built-in scenarios ``robot_name`` has (``BUILTIN_SCENARIOS``), by name."""
    return {scenario.name: scenario for robot, scenario in BUILTIN_SCENARIOS
            if robot in (EVERY_ROBOT, robot_name)}


def builtin_scenario_summary() -> str:
    """Every built-in scenario's name, each robot-specific one with its robot in brackets:
    ``hover, takeoff, land, morph (loop-link), bend (serial-link)``."""
    return ", ".join(scenario.name if robot is EVERY_ROBOT else f"{scenario.name} ({robot})"
                     for robot, scenario in BUILTIN_SCENARIOS)
