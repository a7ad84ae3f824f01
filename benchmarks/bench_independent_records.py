"""Benchmark: the diagnosis on records its simulator did not make (issue #12, items 5 and 6).

Records are drawn from the phenomenological gearbox model of ``tests/synth/gearbox_model.py``
(mesh harmonics with planet-pass windows, ringing impulse pairs of a damaged planet tooth,
speed wander, interference, noise; parameters drawn over wide ranges, seeded) for li2017
and ``examples/simple_planetary.toml``, and diagnosed by ``epicycle.diagnose`` as a user
would: the gear set at the record's mean speed, no tacho, no baseline. Printed: the outcome
rates per class, the correct rate against the SNR defined both ways (relative to the whole
noise-free signal, and to the impulse train alone), and the false alarms on healthy draws.

    python benchmarks/bench_independent_records.py                # 40 draws per class, ~4 min
    python benchmarks/bench_independent_records.py --per-class 60 --seed 7
    python benchmarks/bench_independent_records.py --separation cepstral
    python benchmarks/bench_independent_records.py --classes wander --per-class 40
    python benchmarks/bench_independent_records.py --per-class 16 --classes wide planet_pass \
        --evidence missed

``--classes`` diagnoses only those classes' draws (the others are still drawn, so that the
draws are the ones of a full run); ``--evidence missed`` (or ``all``) prints, for each such
damaged draw, what each step of the diagnosis saw: the kurtosis gate, the bands tried, the
damaged planet's comb (each harmonic's peak over its floor; ``x`` on a healthy line, ``c``
cancelled by the pair) and the pairs.

``--separation`` passes every record through one of ``epicycle.signal.separation``'s
functions before the diagnosis: ``cepstral`` (cepstral pre-whitening) or
``linear_prediction`` (the residual of a 10 ms linear predictor). It was how the separation
was chosen; the diagnosis now removes the mesh itself (by linear prediction without a
tacho), so the option now measures a second separation on top of it.
"""

from __future__ import annotations

import argparse
import itertools
import os
import sys
import time
from collections import Counter
from pathlib import Path

os.environ.setdefault("OMP_NUM_THREADS", "1")
os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")

import numpy as np

import epicycle
from epicycle.signal.separation import cepstral_prewhitening, linear_prediction_residual

from machine import describe

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "tests"))

from synth.gearbox_model import CLASSES, draw_parameters, trial  # noqa: E402

DAMAGED = ("correct", "stage_only", "unlocated", "wrong_gear", "missed", "no_verdict")
# SNR bins (dB), upper edges open: the impulse train's SNR spans far lower than the whole's
IMPULSE_BINS = (-np.inf, -20.0, -12.0, -6.0, 0.0, 10.0, np.inf)
TOTAL_BINS = (-np.inf, -5.0, 0.0, 5.0, 10.0, np.inf)
HEALTHY_CLASSES = ("benign", "wander", "planet_pass", "interference", "wide")
SEPARATIONS = {
    "none": None,
    "cepstral": lambda x, fs: cepstral_prewhitening(x, fs),
    "linear_prediction": lambda x, fs: linear_prediction_residual(x, fs),
}


def gear_sets():
    """(gear set, the planet groups its faults are drawn on) for the two sets measured."""
    li = epicycle.load_preset("li2017")
    simple = epicycle.load(ROOT / "examples" / "simple_planetary.toml")
    return [(li, ("p1", "p2s", "p2r")), (simple, ("p",))]


def run(per_class: int, seed: int, preprocess=None, classes=CLASSES, facts=None):
    """Per class: ``per_class`` damaged draws, alternating the two gear sets (li2017's
    groups in turn), and ``per_class`` healthy draws of the classes that change a
    healthy record. Only ``classes`` are diagnosed; the others' parameters are drawn all
    the same, so that every draw is the one of a run of all classes (``facts``: what
    else to keep of each diagnosis, see ``trial``)."""
    rng = np.random.default_rng(seed)
    sets = gear_sets()
    trials = []
    for record_class in CLASSES:
        jobs = [(*sets[i % 2], i) for i in range(per_class)]
        draws = [(gs, groups[(i // 2) % len(groups)]) for gs, groups, i in jobs]
        if record_class in HEALTHY_CLASSES:
            draws += [(gs, None) for gs, _, _ in jobs]
        for gs, group in draws:
            if record_class not in classes:
                draw_parameters(rng, gs, record_class, fault_group=group)
                continue
            trials.append(trial(rng, gs, record_class, fault_group=group,
                                preprocess=preprocess, facts=facts))  # fmt: skip
    return trials


def evidence(diagnosis) -> dict:
    """What each step saw of a record, one line per planet group: the kurtosis gate, the
    bands tried with the strongest comb's score in each, the group's comb and the pairs
    found for it (``trial``'s ``facts``)."""
    features = diagnosis.features
    bands = " ".join(f"{b[0]:.0f}-{b[1]:.0f}:{s:.2f}" for b, s in features.bands_tried)
    head = f"gate {features.kurtosis_significance:.0f} sigma; bands {bands}"
    lines = {}
    for member in features.pair_searches:
        comb = features.combs[member]
        cancelled = comb.cancelled if comb.cancelled is not None else comb.ambiguous & False
        marks = "".join("x" if amb else "c" if can else "."
                        for amb, can in zip(comb.ambiguous, cancelled, strict=True))  # fmt: skip
        pairs, note = features.pairs_for(member)
        lines[member] = (
            f"{head}; comb {member} {comb.n_counted}/{comb.n_usable} share {comb.fraction:.2f} "
            f"ratios " + ",".join(f"{r:.1f}" for r in comb.ratio) + f" [{marks}] sidebands "
            f"{comb.sidebands_hz.size}; pairs "
            + (f"{1e3 * pairs.interval_s:.1f} ms" if pairs is not None else f"none ({note[:40]})")
            + f"; named {diagnosis.stage} {diagnosis.member} ({diagnosis.confidence:.2f})"
        )
    return {"evidence": lines}


def evidence_list(trials, which: str) -> str:
    lines = []
    for t in trials:
        if t.fault_group is None or (which == "missed" and t.outcome == "correct"):
            continue
        f, p = t.params.fault, t.params
        truth = (f"f_r {f.resonance_hz:.0f} Hz zeta {f.damping_ratio:.3f} scatter "
                 f"{100 * f.scatter_fraction:.2f} %, wander {100 * p.wander_fraction:.1f} %, "
                 f"window kappa {p.window_concentration:.1f} floor {p.window_floor:.2f}, "
                 f"fs {p.fs_hz:g}")  # fmt: skip
        head = f"{t.record_class:14s} {t.gearset_name[:8]:8s} {t.fault_group:4s} {t.outcome:10s}"
        seen = t.facts.get("refused") or t.facts["evidence"].get(t.fault_group, "")
        lines.append(f"{head} SNR imp {t.snr_impulse_db:6.1f} dB: {truth}; {seen}")
    return "\n".join(lines) or "none"


def _percent(part: int, whole: int) -> str:
    return f"{100.0 * part / whole:5.1f}" if whole else "    —"


def outcome_table(trials) -> str:
    lines = [f"{'class':15s} {'n':>4s} " + " ".join(f"{k:>10s}" for k in DAMAGED)
             + f" {'detected':>9s}"]  # fmt: skip
    rows = [*CLASSES, "all"]
    for record_class in rows:
        chosen = [t for t in trials if t.fault_group and record_class in (t.record_class, "all")]
        count = Counter(t.outcome for t in chosen)
        detected = len(chosen) - count["missed"] - count["no_verdict"]
        cells = " ".join(f"{_percent(count[k], len(chosen)):>10s}" for k in DAMAGED)
        share = _percent(detected, len(chosen))
        lines.append(f"{record_class:15s} {len(chosen):4d} {cells} {share:>9s}")
    return "\n".join(lines)


def snr_table(trials, attribute: str, edges) -> str:
    labels = []
    for low, high in itertools.pairwise(edges):
        if np.isinf(low):
            labels.append(f"< {high:g}")
        elif np.isinf(high):
            labels.append(f">= {low:g}")
        else:
            labels.append(f"{low:g}…{high:g}")
    lines = [f"{'class':15s} " + " ".join(f"{label:>13s}" for label in labels)]
    for record_class in [*CLASSES, "all"]:
        cells = []
        for low, high in itertools.pairwise(edges):
            chosen = [
                t for t in trials
                if t.fault_group and record_class in (t.record_class, "all")
                and low <= getattr(t, attribute) < high
            ]  # fmt: skip
            good = sum(t.outcome == "correct" for t in chosen)
            cells.append(f"{_percent(good, len(chosen)):>5s} % ({len(chosen):3d})" if chosen
                         else f"{'—':>13s}")  # fmt: skip
        lines.append(f"{record_class:15s} " + " ".join(f"{c:>13s}" for c in cells))
    return "\n".join(lines)


def healthy_table(trials) -> str:
    lines = [f"{'class':15s} {'n':>4s} {'false alarms':>13s} {'no verdict':>11s}"]
    healthy = [t for t in trials if t.fault_group is None]
    for record_class in [*HEALTHY_CLASSES, "all"]:
        chosen = [t for t in healthy if record_class in (t.record_class, "all")]
        alarms = sum(t.outcome == "false_alarm" for t in chosen)
        refused = sum(t.outcome == "no_verdict" for t in chosen)
        share = _percent(alarms, len(chosen))
        lines.append(f"{record_class:15s} {len(chosen):4d} {alarms:6d} ({share} %) {refused:11d}")
    return "\n".join(lines)


def by_gearset_table(trials) -> str:
    heads = ("damaged n", "correct %", "wrong", "healthy n", "false al.")
    lines = [f"{'gear set':18s} " + " ".join(f"{h:>9s}" for h in heads)]
    for name in sorted({t.gearset_name for t in trials}):
        damaged = [t for t in trials if t.gearset_name == name and t.fault_group]
        healthy = [t for t in trials if t.gearset_name == name and not t.fault_group]
        good = sum(t.outcome == "correct" for t in damaged)
        wrong = sum(t.outcome == "wrong_gear" for t in damaged)
        alarms = sum(t.outcome == "false_alarm" for t in healthy)
        lines.append(f"{name:18s} {len(damaged):9d} {_percent(good, len(damaged)):>9s} {wrong:9d} "
                     f"{len(healthy):9d} {alarms:9d}")  # fmt: skip
    return "\n".join(lines)


def wrong_gear_list(trials) -> str:
    """Every draw that named a wrong gear, with what makes it: to be reproduced and fixed."""
    lines = []
    for index, t in enumerate(trials):
        if t.outcome != "wrong_gear":
            continue
        p, f = t.params, t.params.fault
        lines.append(
            f"draw {index}: {t.gearset_name} {t.record_class}, {f.group} damaged, named stage "
            f"{t.named[0]} gear {t.named[1]} (confidence {t.named[2]:.2f}); "
            f"{p.speed_rpm:.0f} r/min, fs {p.fs_hz:g} Hz, SNR {t.snr_total_db:.1f} dB whole / "
            f"{t.snr_impulse_db:.1f} dB "
            f"impulses, f_r {f.resonance_hz:.0f} Hz, zeta {f.damping_ratio:.3f}, impulses "
            f"{f.impulse_to_mesh_db:.1f} dB re mesh, scatter {100 * f.scatter_fraction:.2f} %, "
            f"slip {100 * f.slip_fraction:.2f} %, wander {100 * p.wander_fraction:.2f} %, window "
            f"kappa {p.window_concentration:.1f} floor {p.window_floor:.2f}, tones {len(p.tones)}, "
            f"hum {p.hum is not None}, impacts {p.impacts is not None}, runout "
            f"{p.runout_level_db is not None}"
        )
    return "\n".join(lines) or "none"


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--per-class", type=int, default=40)
    parser.add_argument("--seed", type=int, default=12)
    parser.add_argument("--separation", choices=sorted(SEPARATIONS), default="none")
    parser.add_argument(
        "--classes",
        nargs="+",
        choices=CLASSES,
        default=list(CLASSES),
        help="diagnose only these classes (the others drawn all the same: a full run's draws)",
    )
    parser.add_argument("--evidence", choices=("none", "missed", "all"), default="none")
    args = parser.parse_args()
    classes = tuple(args.classes)
    preprocess = SEPARATIONS[args.separation]
    print(describe())
    start = time.perf_counter()
    facts = None if args.evidence == "none" else evidence
    trials = run(args.per_class, args.seed, preprocess, classes, facts)
    elapsed = time.perf_counter() - start
    what = "the diagnosis" + ("" if preprocess is None else f" after {args.separation} separation")
    print(f"{len(trials)} draws (seed {args.seed}, {args.per_class} damaged per class), "
          f"{what}, in {elapsed:.0f} s\n")  # fmt: skip
    print("Outcomes of the damaged draws (% of the class):")
    print(outcome_table(trials))
    print("\nCorrect (stage and planet group) against the impulse train's SNR, dB (n):")
    print(snr_table(trials, "snr_impulse_db", IMPULSE_BINS))
    print("\nCorrect against the whole noise-free signal's SNR, dB (n):")
    print(snr_table(trials, "snr_total_db", TOTAL_BINS))
    print("\nHealthy draws:")
    print(healthy_table(trials))
    print("\nBy gear set:")
    print(by_gearset_table(trials))
    print("\nWrong gears:")
    print(wrong_gear_list(trials))
    if facts is not None:
        print(f"\nEvidence of the damaged draws ({args.evidence}):")
        print(evidence_list(trials, args.evidence))


if __name__ == "__main__":
    main()
