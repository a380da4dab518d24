"""Shared helpers: build scenarios in memory and step a plant to steady state."""

from __future__ import annotations

from typing import Any

import numpy as np
import pytest

from tvda_mj.scenario import Scenario, validate


def rig_scenario(*, params: dict[str, dict[str, Any]] | None = None,
                 inputs: dict[str, list] | None = None, duration_s: float = 1.5,
                 timestep_s: float = 0.001) -> Scenario:
    """A bench scenario built in memory (no file)."""
    raw = {
        "scenario": {"name": "test", "model": "rig", "duration_s": duration_s,
                     "timestep_s": timestep_s, "log_rate_hz": 100.0},
        "params": params or {},
        "inputs": inputs or {},
    }
    return validate(raw, "<test>")


def settle(plant, duration_s: float) -> dict[str, float]:
    """Step the plant to duration_s and return its channels at that instant."""
    dt = plant.scenario.timestep_s
    n = round(duration_s / dt)
    for step in range(n):
        plant.data.time = step * dt
        plant.advance(plant.data.time)
        assert not plant.data.warning.number.any(), "MuJoCo warning while stepping"
    plant.data.time = n * dt
    plant.finish(plant.data.time)
    row = np.zeros(len(plant.channels))
    plant.read(row)
    return dict(zip(plant.channels, row.tolist()))


@pytest.fixture
def rel_error():
    def _rel(measured: float, expected: float) -> float:
        return abs(measured - expected) / abs(expected)
    return _rel
