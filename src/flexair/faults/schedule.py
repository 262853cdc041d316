"""Faults as data: what breaks, when, and how long the controller takes to notice.

A schedule never contains code: the plant wrapper (``plant.py``) reads it to corrupt commands
and sensor readings, and the flight loop (``flight.py``) reads it to re-plan the allocation
once a thruster fault has been *detected* (``detection_delay_s`` after it happened), because a
real robot learns of a dead motor only from its ESC telemetry or its attitude error, not at once.
"""

from __future__ import annotations

from dataclasses import dataclass

from flexair.errors import FlexairError

THRUSTER_MODES = ("zero", "stuck", "cap")
MOCAP_MODES = ("dropout", "frozen", "outlier")


@dataclass(frozen=True)
class ThrusterFault:
    """From ``t_s`` on, thruster ``thruster`` delivers 0 N (``zero``), exactly ``value_n``
    (``stuck``), or at most ``value_n`` (``cap``), whatever it is commanded."""

    thruster: str
    t_s: float
    mode: str = "zero"
    value_n: float = 0.0

    def __post_init__(self) -> None:
        if self.mode not in THRUSTER_MODES:
            raise FlexairError(f"thruster fault mode must be one of {THRUSTER_MODES}")
        if not self.value_n >= 0.0:
            raise FlexairError("thruster fault value_n must be >= 0")

    @property
    def label(self) -> str:
        if self.mode == "zero":
            return f"{self.thruster} lost"
        return f"{self.thruster} {self.mode} at {self.value_n:g} N"


@dataclass(frozen=True)
class MocapFault:
    """Motion capture misbehaves during [t_s, t_s + duration_s): no samples (``dropout``), the
    last pose re-sent with fresh time stamps (``frozen``), or poses jumped by ``offset_m``
    (``outlier``, every sample in the window)."""

    t_s: float
    duration_s: float
    mode: str = "dropout"
    offset_m: tuple[float, float, float] = (0.6, 0.0, 0.0)

    def __post_init__(self) -> None:
        if self.mode not in MOCAP_MODES:
            raise FlexairError(f"mocap fault mode must be one of {MOCAP_MODES}")
        if not self.duration_s > 0.0:
            raise FlexairError("mocap fault duration_s must be positive")

    def active(self, t_s: float) -> bool:
        return self.t_s <= t_s < self.t_s + self.duration_s

    @property
    def label(self) -> str:
        return f"mocap {self.mode} {self.duration_s * 1e3:.0f} ms"


@dataclass(frozen=True)
class JointFault:
    """From ``t_s`` on, the servo of rigid joint ``joint`` holds the angle it had then."""

    joint: str
    t_s: float

    @property
    def label(self) -> str:
        return f"{self.joint} servo stuck"


@dataclass(frozen=True)
class PayloadFault:
    """At ``t_s``, ``mass_kg`` lands on rigid link ``link`` (at its CoM) without the controller's
    model knowing: a sudden payload change beyond what the model knows."""

    link: str
    t_s: float
    mass_kg: float

    def __post_init__(self) -> None:
        if not self.mass_kg > 0.0:
            raise FlexairError("a payload fault needs a positive mass_kg")

    @property
    def label(self) -> str:
        return f"{self.mass_kg * 1e3:.0f} g unknown payload on {self.link}"


Fault = ThrusterFault | MocapFault | JointFault | PayloadFault


@dataclass(frozen=True)
class FaultSchedule:
    """The faults of one flight; thruster faults reach the controller after the delay."""

    faults: tuple[Fault, ...] = ()
    detection_delay_s: float = 0.1

    def __post_init__(self) -> None:
        if not self.detection_delay_s >= 0.0:
            raise FlexairError("detection_delay_s must be >= 0")

    @property
    def thruster_faults(self) -> tuple[ThrusterFault, ...]:
        return tuple(f for f in self.faults if isinstance(f, ThrusterFault))

    @property
    def mocap_faults(self) -> tuple[MocapFault, ...]:
        return tuple(f for f in self.faults if isinstance(f, MocapFault))

    @property
    def joint_faults(self) -> tuple[JointFault, ...]:
        return tuple(f for f in self.faults if isinstance(f, JointFault))

    @property
    def payload_faults(self) -> tuple[PayloadFault, ...]:
        return tuple(f for f in self.faults if isinstance(f, PayloadFault))

    @property
    def first_time_s(self) -> float:
        """When the first fault strikes (inf for an empty schedule)."""
        return min((f.t_s for f in self.faults), default=float("inf"))

    @property
    def label(self) -> str:
        return ", ".join(f.label for f in self.faults) or "no fault"
