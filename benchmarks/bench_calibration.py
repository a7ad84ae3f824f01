"""Benchmark: the diagnosis' false-alarm rate and the calibration of its confidence (issue #12,
item 5).

Healthy records of varied conditions are drawn from ``tests/synth/gearbox_model.py``'s
``VARIED`` class (speeds 0.6–2 × the set's own, unequal load sharing up to ±30 %, 0–3
structural resonances rung by random forcing with damping ratios 0.01–0.15, SNR −10…+20 dB,
speed wander up to 3 %, and each of tones, mains hum with harmonics, random impacts and
shaft runout with chance ½), alternating li2017 and ``examples/simple_planetary.toml``, and
diagnosed as a user would (gear set at the mean speed, no tacho, no baseline). Printed: the
false alarms, with the exact (Clopper–Pearson) 95 % upper bound of the rate.

Then the damaged and healthy draws of ``bench_independent_records.py`` (same seed rules)
are pooled with these, and the confidence the diagnosis states is set against how often it
is right (a reliability table): a damaged verdict is right when everything it names (stage,
gear) is the damaged one's; a healthy verdict when the record is healthy (which depends on
the share of damaged records in the mix, stated with the table). The confidence's
calibration table is fitted on these draws by ``fit_confidence.py``.

    python benchmarks/bench_calibration.py                    # 300 healthy + 40 per class
    python benchmarks/bench_calibration.py --healthy 100 --per-class 10 --seed 5
"""

from __future__ import annotations

import argparse
import itertools
import os
import pickle
import sys
import time
from pathlib import Path

os.environ.setdefault("OMP_NUM_THREADS", "1")
os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")

import numpy as np
from bench_independent_records import (
    IMPULSE_BINS,
    TOTAL_BINS,
    gear_sets,
    healthy_table,
    outcome_table,
    run,
    snr_table,
    wrong_gear_list,
)
from scipy.stats import beta

from machine import describe

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "tests"))

from synth.gearbox_model import VARIED, trial  # noqa: E402

CONFIDENCE_BINS = (0.0, 0.2, 0.4, 0.6, 0.8, 0.95, 1.0 + 1e-9)
RIGHT_WHEN_DAMAGED = ("correct", "stage_only", "unlocated")


def healthy_draws(count: int, seed: int, facts=None):
    """``count`` healthy draws of varied conditions, alternating the two gear sets."""
    rng = np.random.default_rng(seed)
    sets = gear_sets()
    return [trial(rng, sets[i % 2][0], VARIED, fault_group=None, facts=facts)
            for i in range(count)]  # fmt: skip


def upper_bound(alarms: int, n: int, level: float = 0.95) -> float:
    """Exact one-sided upper confidence bound of a rate from ``alarms`` in ``n``."""
    return 1.0 if alarms >= n else float(beta.ppf(level, alarms + 1, n - alarms))


def is_right(t) -> bool:
    """Whether what the diagnosis said of a draw holds (see the module docstring)."""
    if t.fault_group is None:
        return t.outcome == "healthy"
    return t.outcome in RIGHT_WHEN_DAMAGED


def reliability_rows(stated: list[float], right: list[bool]) -> str:
    """The reliability table of confidences ``stated`` against whether each was ``right``:
    per bin of the stated value, n, the mean stated and the share right; and the expected
    calibration error (the n-weighted mean of |mean stated − share right|)."""
    lines = [f"{'stated':>11s} {'n':>5s} {'mean stated':>12s} {'observed':>9s}"]
    gap = 0.0
    for low, high in itertools.pairwise(CONFIDENCE_BINS):
        inside = [i for i, c in enumerate(stated) if low <= c < high]
        if not inside:
            continue
        mean = float(np.mean([stated[i] for i in inside]))
        observed = float(np.mean([right[i] for i in inside]))
        gap += len(inside) * abs(mean - observed)
        label = f"{low:.2f}–{min(high, 1.0):.2f}"
        lines.append(f"{label:>11s} {len(inside):5d} {mean:12.2f} {observed:9.2f}")
    if stated:
        lines.append(f"expected calibration error {gap / len(stated):.3f} over {len(stated)}")
    return "\n".join(lines)


def reliability_table(trials, verdict: str) -> str:
    chosen = [t for t in trials if (t.outcome in ("missed", "healthy")) == (verdict == "healthy")]
    return reliability_rows([t.named[2] for t in chosen], [is_right(t) for t in chosen])


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--healthy", type=int, default=300)
    parser.add_argument("--per-class", type=int, default=40)
    parser.add_argument("--seed", type=int, default=12)
    parser.add_argument("--save", type=Path, help="pickle every draw's Trial here")
    args = parser.parse_args()
    print(describe())
    start = time.perf_counter()
    healthy = healthy_draws(args.healthy, args.seed + 1000)
    alarms = [t for t in healthy if t.outcome == "false_alarm"]
    print(f"{len(healthy)} healthy draws of varied conditions (seed {args.seed + 1000}) in "
          f"{time.perf_counter() - start:.0f} s: {len(alarms)} false alarms "
          f"({100 * len(alarms) / len(healthy):.2f} %; 95 % upper bound "
          f"{100 * upper_bound(len(alarms), len(healthy)):.2f} %)")  # fmt: skip
    for t in alarms:
        p = t.params
        print(f"  false alarm: {t.gearset_name}, named stage {t.named[0]} gear {t.named[1]} "
              f"(confidence {t.named[2]:.2f}); {p.speed_rpm:.0f} r/min, fs {p.fs_hz:g} Hz, "
              f"SNR {t.snr_total_db:.1f} dB, resonances {len(p.resonances)}, tones "
              f"{len(p.tones)}, hum {p.hum is not None}, impacts {p.impacts is not None}, "
              f"runout {p.runout_level_db is not None}, wander "
              f"{100 * p.wander_fraction:.1f} %")  # fmt: skip
    start = time.perf_counter()
    pooled = run(args.per_class, args.seed) + healthy
    damaged = sum(t.fault_group is not None for t in pooled)
    print(f"\n{len(pooled)} draws pooled ({damaged} damaged) in "
          f"{time.perf_counter() - start:.0f} s more")  # fmt: skip
    if args.save:
        args.save.write_bytes(pickle.dumps(pooled))
    independent = pooled[: len(pooled) - len(healthy)]
    print("The draws of bench_independent_records.py at this seed and size:")
    print(outcome_table(independent))
    print("\nCorrect against the impulse train's SNR, dB (n):")
    print(snr_table(independent, "snr_impulse_db", IMPULSE_BINS))
    print("\nCorrect against the whole noise-free signal's SNR, dB (n):")
    print(snr_table(independent, "snr_total_db", TOTAL_BINS))
    print("\nHealthy draws:")
    print(healthy_table(independent))
    print("\nWrong gears:")
    print(wrong_gear_list(independent))
    print("\nReliability of damaged verdicts (right: every gear and stage named is the damaged "
          "one's):")  # fmt: skip
    print(reliability_table(pooled, "damaged"))
    print(f"\nReliability of healthy verdicts (right: the record is healthy; "
          f"{100 * damaged / len(pooled):.0f} % of the draws are damaged):")  # fmt: skip
    print(reliability_table(pooled, "healthy"))


if __name__ == "__main__":
    main()
