"""Simulated li2017 records for the diagnosis tests (see li2017_cases.py)."""

from __future__ import annotations

import pytest

from epicycle.dynamics.integrate import simulate
from epicycle.faults import parse_fault

from li2017_cases import CASES, OPERATING_POINTS, RECORD_S


@pytest.fixture(scope="session")
def records(li2017):
    """Simulated responses by (operating point, case), noise-free."""
    out = {}
    for point, (speed, load) in OPERATING_POINTS.items():
        gs = li2017.with_operating(input_speed_rpm=speed, load_torque_nm=load)
        for case, spec in CASES.items():
            faults = [parse_fault(spec, gs)] if spec else []
            out[point, case] = simulate(gs, RECORD_S, faults=faults)
    return out


@pytest.fixture(scope="session")
def gearsets(li2017):
    return {
        point: li2017.with_operating(input_speed_rpm=speed, load_torque_nm=load)
        for point, (speed, load) in OPERATING_POINTS.items()
    }
