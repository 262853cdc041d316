"""The low-rate model update (kinematics, loop closure, CoG, inertia, Q) off the control cycle.

One ``ModelUpdater`` computes a ``ModelUpdate`` from joint angles: ``ModelState.update``, then the
allocator's ``prepare`` (the minimum-norm operator of the new Q). Three schedules, one code path
(``compute``):

* ``inline`` (the simulation's default): ``submit`` computes at once and the very same cycle takes
  the result, exactly as a synchronous update, so a run stays bit-identical for a seed;
* ``slack`` (a real-time loop, one thread, deterministic): ``submit`` only keeps the angles; the
  loop calls ``work`` once the cycle's command has gone out (``Controller.after_command``), in
  the slack before the next cycle, and the controller installs the result there too, so no
  control cycle carries any of the model update: the next one flies with the new Q;
* ``thread`` (a real-time loop that cannot give the controller its slack): ``submit`` hands the
  angles to a worker thread and returns; the finished update waits in a second buffer until the
  control thread ``take``s it at the start of a later cycle, which then pays
  ``Allocator.install``. The worker owns the ``ModelState``; the control thread only ever sees
  finished, immutable updates.

Hand-over times (submit -> take) of both real-time schedules are kept in ``handovers``. The thread
schedule is not deterministic (when an update lands depends on the machine), which is why the
simulation runs inline; and its worker competes with the control thread for the GIL (in
``flexair bench controller`` the cycles that submit cost 2-3x the others in CPU), which the slack
schedule avoids. The worker never dies: an exception in an update is kept in ``error`` and that
update counts as failed (the old model stays, the commands say ``model_ok=False``), where inline
it would reach the caller.
"""

from __future__ import annotations

import threading
import time
from collections.abc import Callable, Mapping
from dataclasses import dataclass

import numpy as np

from flexair.allocation.allocator import PreparedQ
from flexair.control.pose import MassProperties
from flexair.errors import FlexairError, LoopClosureError
from flexair.model import MeasuredThrusterPose, ModelState

SCHEDULES = ("inline", "slack", "thread")


@dataclass(frozen=True)
class ModelUpdate:
    """One finished model update; ``ok`` False keeps the previous model (the loop did not close,
    or Q came out non-finite)."""

    sample_time_s: float  # controller time of the joint angles it was computed from
    ok: bool
    prepared: PreparedQ | None
    mass: MassProperties | None
    compute_s: float  # wall time of the computation


@dataclass(frozen=True)
class Handover:
    """When an update computed on the worker reached the control cycle."""

    sample_time_s: float
    compute_s: float
    handover_s: float  # wall time from submit to take


class ModelUpdater:
    """Computes model updates inline or on a worker thread; see the module docstring."""

    def __init__(self, state: ModelState, prepare: Callable[[np.ndarray], PreparedQ],
                 schedule: str = "inline") -> None:
        if schedule not in SCHEDULES:
            raise FlexairError(f"unknown model update schedule {schedule!r} "
                               f"(choose {', '.join(SCHEDULES)})")
        self.state = state
        self.schedule = schedule
        self.handovers: list[Handover] = []
        self._prepare = prepare
        self._ready: ModelUpdate | None = None
        self._done = threading.Event()  # set by the worker when an update is ready
        self._busy = False
        self._submitted_at = 0.0
        self._job: tuple | None = None
        self._wake = threading.Condition()
        self._worker: threading.Thread | None = None
        self._closed = False
        self.error: Exception | None = None  # the last exception the worker caught

    @property
    def busy(self) -> bool:
        """An update is being computed or waits to be taken: no new one is accepted."""
        return self._busy

    def compute(self, t_s: float, joint_angles: Mapping[str, float],
                measured: Mapping[str, MeasuredThrusterPose] | None) -> ModelUpdate:
        """The update itself (both schedules run this)."""
        start = time.perf_counter()
        state = self.state
        try:
            state.update(joint_angles, measured)
        except (LoopClosureError, np.linalg.LinAlgError):
            return ModelUpdate(t_s, False, None, None, time.perf_counter() - start)
        if not np.isfinite(state.Q).all():
            return ModelUpdate(t_s, False, None, None, time.perf_counter() - start)
        prepared = self._prepare(state.Q)
        mass = MassProperties(state.model.total_mass_kg, state.cog_base_m.copy(),
                              state.inertia_kg_m2.copy())
        return ModelUpdate(t_s, True, prepared, mass, time.perf_counter() - start)

    def submit(self, t_s: float, joint_angles: Mapping[str, float],
               measured: Mapping[str, MeasuredThrusterPose] | None = None) -> bool:
        """Start an update from these angles; False (nothing done) while one is in flight."""
        if self._busy:
            return False
        if self.schedule == "inline":
            self._ready = self.compute(t_s, joint_angles, measured)
            self._busy = True
            return True
        self._busy = True
        self._done.clear()
        # copies: the caller may reuse its dicts and arrays for the next cycle
        angles = dict(joint_angles)
        poses = ({name: MeasuredThrusterPose(np.array(p.position_m, dtype=float),
                                             np.array(p.axis, dtype=float))
                  for name, p in measured.items()} if measured else None)
        if self.schedule == "slack":
            self._submitted_at = time.perf_counter()
            self._job = (t_s, angles, poses)
            return True
        with self._wake:
            if self._worker is None:
                self._worker = threading.Thread(target=self._run, name="flexair-model",
                                                daemon=True)
                self._worker.start()
            self._submitted_at = time.perf_counter()
            self._job = (t_s, angles, poses)
            self._wake.notify()
        return True

    def work(self) -> bool:
        """The slack schedule: compute the update submitted, if any (True if one was)."""
        job = self._job
        if self.schedule != "slack" or job is None:
            return False
        self._job = None
        self._ready = self.compute(*job)
        return True

    def take(self) -> ModelUpdate | None:
        """The finished update not yet taken, if any (then a new one may be submitted)."""
        ready = self._ready
        if ready is None:
            return None
        self._ready = None
        self._busy = False
        if self.schedule != "inline":
            self.handovers.append(Handover(ready.sample_time_s, ready.compute_s,
                                           time.perf_counter() - self._submitted_at))
        return ready

    def wait(self, timeout_s: float | None = None) -> bool:
        """Block until the update in flight is ready (tests, start-up; the slack schedule
        computes it now); True if one is ready."""
        if self.work():
            return True
        if self._busy and self._ready is None:
            self._done.wait(timeout_s)
        return self._ready is not None

    def close(self) -> None:
        """Stop the worker thread (if one was started)."""
        with self._wake:
            self._closed = True
            self._wake.notify()
        if self._worker is not None:
            self._worker.join(timeout=1.0)

    def _run(self) -> None:
        while True:
            with self._wake:
                while self._job is None and not self._closed:
                    self._wake.wait()
                if self._closed:
                    return
                job, self._job = self._job, None
            try:
                update = self.compute(*job)
            except Exception as error:  # never kill the worker: report a failed update
                update = ModelUpdate(job[0], False, None, None, 0.0)
                self.error = error
            self._ready = update  # one reference assignment: atomic for the control thread
            self._done.set()
