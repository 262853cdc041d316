"""The controller's divergence flags: a growing null-space component, a pinned thrust, thrust5
oscillating above the control band; raised on those, silent on a calm flight's signals."""

import numpy as np
import pytest

from flexair.control.divergence import (
    NULLSPACE_GROWING,
    OSCILLATION,
    PINNED,
    DivergenceMonitor,
    flag_names,
)
from flexair.description import load_robot
from flexair.model import RobotModel

RATE = 200.0


@pytest.fixture(scope="module")
def serial():
    description = load_robot("serial-link")
    model = RobotModel(description)
    return description, model


def _run(serial, lambdas, nulls):
    description, model = serial
    monitor = DivergenceMonitor(description, model.layout, model.total_mass_kg, RATE)
    return np.array([monitor.update(lam, null) for lam, null in zip(lambdas, nulls, strict=True)])


def _hover(model, n):
    lam = np.clip(np.full(model.layout.n_columns, 8.0), model.layout.lower_n,
                  model.layout.upper_n)
    return [lam.copy() for _ in range(n)]


def test_a_calm_hover_raises_nothing(serial):
    _, model = serial
    rng = np.random.default_rng(0)
    lambdas = [lam + rng.normal(0, 0.02, lam.shape) for lam in _hover(model, 2000)]
    flags = _run(serial, lambdas, np.full(2000, 0.05) + rng.normal(0, 0.01, 2000))
    assert not flags.any()


def test_a_null_space_component_growing_tenfold_is_flagged(serial):
    _, model = serial
    t = np.arange(2000) / RATE
    flags = _run(serial, _hover(model, 2000), 0.05 * np.exp(t / 1.5))
    assert flags[-1] & NULLSPACE_GROWING
    assert not flags[:200].any()
    assert flag_names(int(flags[-1])) == ("nullspace-growing",)


def test_a_thrust_on_its_bound_for_half_a_second_is_pinned(serial):
    _, model = serial
    lambdas = _hover(model, 400)
    for lam in lambdas[100:]:
        lam[0] = model.layout.upper_n[0]
    flags = _run(serial, lambdas, np.zeros(400))
    pinned = np.flatnonzero(flags & PINNED)
    assert pinned.size and 0.45 <= (pinned[0] - 100) / RATE <= 0.6


def test_thrust5_oscillating_at_3_hz_is_flagged_a_slow_swing_is_not(serial):
    description, model = serial
    column = model.layout.columns[model.layout.names.index(description.flexible_thruster)][0]
    t = np.arange(1200) / RATE
    for frequency, expected in ((3.0, True), (0.1, False)):
        lambdas = _hover(model, 1200)
        for lam, time in zip(lambdas, t, strict=True):
            lam[column] += 1.0 * np.sin(2 * np.pi * frequency * time)
        flags = _run(serial, lambdas, np.zeros(1200))
        assert bool(flags[-1] & OSCILLATION) is expected
