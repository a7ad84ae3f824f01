"""The default fixed-step scheme against converged references, to compare two versions of
the integrator (docs/dynamics.md, "Agreement with solve_ivp"; docs/drivetrain.md, the
rig's step lines).

(a) healthy li2017, 10 ms after 5 ms settling, against Radau (rtol 1e-9), Fox–Goodwin and
    central differences at their default steps: the rotations of the ring, carrier and s2
    and of the held s1, p1_1.x, the mesh force s1-p1_1 and the filtered rotational
    accelerations of the ring, carrier and s2;
(b) li2017 with a missing tooth on p1_1, 0.1 s after 20 ms, and (c) the healthy rig drivetrain
    of tests/builders.py, 0.2 s after 50 ms, against central differences at an eighth of
    their step in double precision, on the default channels.

RMS of the difference over the RMS of the reference about its mean.

    PYTHONPATH=src python benchmarks/bench_step_accuracy.py [--skip-radau]
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "tests"))

import epicycle
from epicycle.dynamics.assembly import GearSetModel
from epicycle.dynamics.integrate import choose_step, simulate
from epicycle.gearset.faults import parse_fault

from builders import build, rig_drivetrain


def rms_rel(reference: np.ndarray, other: np.ndarray) -> float:
    centred = reference - reference.mean()
    return float(np.sqrt(np.mean((reference - other) ** 2)) / np.sqrt(np.mean(centred**2)))


def against_converged(label, gearset, model, window, settle, channels) -> None:
    fine = choose_step(model, 5120.0, method="explicit").step_s / 8
    reference = simulate(gearset, window, model=model, settle_s=settle, method="explicit",
                         step_s=fine, precision="double")  # fmt: skip
    ours = simulate(gearset, window, model=model, settle_s=settle)
    cells = ", ".join(f"{c} {rms_rel(reference.channel(c), ours.channel(c)):.3%}" for c in channels)
    print(f"({label}) default step {ours.solver['step_s'] * 1e6:.2f} us: {cells}", flush=True)


def main() -> None:
    parser = argparse.ArgumentParser()
    parser.add_argument("--skip-radau", action="store_true")
    args = parser.parse_args()
    li2017 = epicycle.load_preset("li2017")
    if not args.skip_radau:
        model = GearSetModel(li2017)
        radau = simulate(li2017, 0.01, model=model, settle_s=0.005, method="Radau", rtol=1e-9)
        channels = ("disp:r.theta", "disp:c.theta", "disp:s2.theta", "disp:s1.theta",
                    "disp:p1_1.x", "mesh_force:s1-p1_1", "rot_acc:r", "rot_acc:c",
                    "rot_acc:s2")  # fmt: skip
        for method in ("fox-goodwin", "explicit"):
            ours = simulate(li2017, 0.01, model=model, settle_s=0.005, method=method)
            cells = ", ".join(f"{c} {rms_rel(radau.channel(c), ours.channel(c)):.3%}"
                              for c in channels)  # fmt: skip
            print(f"(a) healthy li2017, {method}, against Radau: {cells}", flush=True)
    model = GearSetModel(li2017, [parse_fault("missing_tooth:p1_1", li2017)])
    against_converged("b", li2017, model, 0.1, 0.02, ("rot_acc:r", "rot_acc:c"))
    rig = build(rig_drivetrain())
    against_converged("c", rig, GearSetModel(rig), 0.2, 0.05, ("rot_acc:r", "housing_acc"))


if __name__ == "__main__":
    main()
