"""The sweep's labels of drivetrain faults: each as the diagnosis candidate it should name."""

from __future__ import annotations

from epicycle.gearset.faults import parse_fault
from epicycle.workflows.sweep import fault_labels

from builders import build, rig_with_motor_bearing


def test_a_sweep_labels_bearing_defects_and_fixed_axis_gears_as_their_candidates():
    rig = build(rig_with_motor_bearing())
    assert fault_labels(parse_fault("bearing_outer:pb_2:width=1mm", rig), rig) == (
        "pb.outer", "1"
    )  # fmt: skip
    assert fault_labels(parse_fault("bearing_inner:mb:width=1mm", rig), rig) == ("mb.inner", "0")
    assert fault_labels(parse_fault("missing_tooth:w1", rig), rig) == ("w1", "0")
