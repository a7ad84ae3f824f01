"""Fit the calibration of the diagnosis' confidence on drawn records, and check it on others
(issue #12, item 5).

Each deciding step of the diagnosis (``epicycle.diagnosis.decision``) states a raw statistic
and the kind of evidence it comes from (``Finding.evidence``); its score is the probability,
measured on drawn records, that what the step asserts holds given that statistic:

- ``healthy`` (a healthy verdict; kinds ``gate``, ``combs``, ``combs, strongly
  impulsive``): the record is healthy, given one minus the strongest comb's damage score;
- ``damage`` (a damaged verdict): the record is damaged, given the comb's damage score;
- ``stage``: the stage is not a wrong one, given that the record is damaged (kinds: what
  the sidebands said);
- ``member``: the gear is not a wrong one, given a damaged record and a right stage (kinds:
  named by its frequency, confirmed by the interval, told apart by the interval, left open).

So the confidence, their product, is the probability that nothing the diagnosis names is
wrong (the chain rule). Per step and kind, the draws are binned by the statistic, bins
that do not rise in their share right or in their probability are pooled
(pool-adjacent-violators, ties pooled too), and each block's probability is
(right + 1) / (drawn + 2), the posterior mean under a uniform prior (so that a block of 50
right in 50 says 0.98, not 1).

The draws are those of ``bench_calibration.py`` (the 8 classes of
``bench_independent_records.py``, its 5 healthy classes, and ``VARIED`` healthy records), at
the fit seed, then at the check seed; the table is written to
``src/epicycle/diagnosis/confidence_table.py``, and the reliability of the confidence is
printed before (the raw statistics as scores) and after, for both seeds.

    python benchmarks/fit_confidence.py                        # fit seed 12, check seed 13
    python benchmarks/fit_confidence.py --per-class 10 --healthy 40 --no-write   # a quick run
    python benchmarks/fit_confidence.py --draws /tmp/draws     # keep (and reuse) the draws
"""

from __future__ import annotations

import argparse
import json
import math
import os
import subprocess
import sys
import time
from pathlib import Path

os.environ.setdefault("OMP_NUM_THREADS", "1")
os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")

from bench_calibration import healthy_draws, reliability_rows
from bench_independent_records import run

from epicycle.diagnosis.decision import calibrated

from machine import describe

ROOT = Path(__file__).resolve().parents[1]
TABLE = ROOT / "src" / "epicycle" / "diagnosis" / "confidence_table.py"
# Bins of a step's raw statistic (0…1); the last bin reaches beyond 1.
EDGES = (0.0, 0.05, 0.1, 0.2, 0.3, 0.4, 0.5, 0.6, 0.7, 0.8, 0.9, 0.95, 0.98, 1.0)


def evidence_facts(diagnosis) -> dict:
    """What a draw keeps of its diagnosis: the verdict, what it names, each deciding step's
    evidence, the caps on the confidence, and the stages of every candidate."""
    deciding = [f for f in diagnosis.findings if f.evidence is not None]
    return {
        "verdict": diagnosis.verdict,
        "stage": diagnosis.stage,
        "member": diagnosis.member,
        "confidence": diagnosis.confidence,
        "evidence": [
            ["healthy" if diagnosis.verdict == "healthy" else f.step, *f.evidence] for f in deciding
        ],
        "caps": [f.score for f in diagnosis.findings if f.step == "healthy lines"],
        "stages": {m: list(c.stages) for m, c in diagnosis.features.candidates.items()},
        # for looking into what else could tell a miss from a healthy record
        "kurtosis_sigmas": diagnosis.features.kurtosis_significance,
        "combs": {
            m: [c.score, c.n_counted, c.n_usable, int(c.present.sum()), c.fraction]
            for m, c in diagnosis.features.combs.items()
        },
        "bands_tried": [score for _, score in diagnosis.features.bands_tried],
    }


def collect(per_class: int, healthy: int, seed: int) -> list[dict]:
    """The draws of ``bench_calibration.py`` at ``seed``, each as a dict of plain values."""
    trials = run(per_class, seed, facts=evidence_facts)
    trials += healthy_draws(healthy, seed + 1000, facts=evidence_facts)
    return [
        {"class": t.record_class, "gearset": t.gearset_name, "fault_group": t.fault_group,
         "outcome": t.outcome, "snr_impulse_db": t.snr_impulse_db, **t.facts}
        for t in trials
    ]  # fmt: skip


def step_rights(draw: dict) -> dict[str, bool | None]:
    """For each step of the draw's diagnosis, whether what it asserts holds (``None``: the
    step's condition does not hold, so the draw does not count for it)."""
    group = draw["fault_group"]
    if draw["verdict"] == "healthy":
        return {"healthy": group is None}
    damaged = group is not None
    stage_right = damaged and draw["stage"] in (None, *draw["stages"][group])
    return {
        "damage": damaged,
        "stage": stage_right if damaged else None,
        "member": (draw["member"] in (None, group)) if stage_right else None,
    }


def blocks(statistics: list[float], rights: list[bool]) -> tuple[tuple, ...]:
    """Blocks (lower edge, upper edge, probability, right, drawn) rising in probability
    (see the module docstring); the first block starts at the lowest bin drawn."""
    uppers = [*EDGES[1:-1], math.inf]
    bins = []  # [lower, upper, right, drawn], an empty bin given to the bin before it
    for low, high in zip(EDGES[:-1], uppers, strict=True):
        inside = [r for s, r in zip(statistics, rights, strict=True) if low <= s < high]
        if inside:
            bins.append([low, high, sum(inside), len(inside)])
        elif bins:
            bins[-1][1] = high
    if not bins:
        return ()

    def probability(b) -> float:
        return (b[2] + 1) / (b[3] + 2)

    def not_rising(a, b) -> bool:  # in the share right or in the probability
        return a[2] / a[3] >= b[2] / b[3] or probability(a) >= probability(b)

    merged = True
    while merged:
        merged = False
        for i in range(len(bins) - 1):
            if not_rising(bins[i], bins[i + 1]):
                a, b = bins[i], bins[i + 1]
                bins[i : i + 2] = [[a[0], b[1], a[2] + b[2], a[3] + b[3]]]
                merged = True
                break
    return tuple((b[0], b[1], round(probability(b), 4), b[2], b[3]) for b in bins)


def fit(draws: list[dict]) -> dict:
    """The table: blocks for every (step, kind) the draws produced."""
    samples: dict[tuple[str, str], tuple[list, list]] = {}
    for draw in draws:
        rights = step_rights(draw)
        for step, kind, statistic in draw["evidence"]:
            if rights.get(step) is None:
                continue
            stats, right = samples.setdefault((step, kind), ([], []))
            stats.append(statistic)
            right.append(rights[step])
    return {key: blocks(*value) for key, value in sorted(samples.items())}


def stated(draw: dict, table: dict) -> float:
    """The confidence the diagnosis states for the draw with ``table`` (as ``decide``)."""
    confidence = math.prod(calibrated(step, kind, s, table) for step, kind, s in draw["evidence"])
    return min([confidence, *draw["caps"]])


def is_right(draw: dict) -> bool:
    """A damaged verdict: nothing it names is wrong; a healthy one: the record is healthy."""
    return all(r for r in step_rights(draw).values() if r is not None)


def reliability(draws: list[dict], table: dict, title: str) -> str:
    lines = [title]
    for verdict in ("damaged", "healthy"):
        chosen = [d for d in draws if d["verdict"] == verdict]
        damaged = sum(d["fault_group"] is not None for d in draws)
        lines.append(
            f"{verdict} verdicts ({100 * damaged / len(draws):.0f} % of the draws damaged):"
        )
        lines.append(
            reliability_rows([stated(d, table) for d in chosen], [is_right(d) for d in chosen])
        )
    return "\n".join(lines)


def write_table(table: dict, args, n_fit: int) -> None:
    rows = []
    for (step, kind), value in table.items():
        rows.append(f"    ({step!r}, {kind!r}): (")
        for lower, upper, probability, right, drawn in value:
            rows.append(
                f"        ({lower}, {'math.inf' if math.isinf(upper) else upper}, "
                f"{probability}, {right}, {drawn}),"
            )
        rows.append("    ),")
    text = f'''"""The calibration of the diagnosis' confidence, fitted on drawn records.

Generated by ``python benchmarks/fit_confidence.py --fit-seed {args.fit_seed} --per-class
{args.per_class} --healthy {args.healthy}``; do not edit by hand. {n_fit} records drawn from the
independent gearbox model (``tests/synth/gearbox_model.py``): {args.per_class} damaged records of
each of its 8 classes (seed {args.fit_seed}), {args.per_class} healthy records of each of its 5
classes that change a healthy record, and {args.healthy} healthy ``VARIED`` records (seed
{args.fit_seed + 1000}), li2017 and the simple planetary set alternating; see docs/diagnosis.md.

``CONFIDENCE_TABLE[step, kind]`` are blocks (lower and upper edge of the step's raw
statistic, probability that what the step asserts holds, right, drawn): a statistic in a
block gets its probability, (right + 1) / (drawn + 2); one below the first block (lower
than any drawn) keeps its raw value if that is lower; the last block reaches beyond 1.
"""

import math

CONFIDENCE_TABLE: dict[tuple[str, str], tuple[tuple[float, float, float, int, int], ...]] = {{
{chr(10).join(rows)}
}}
'''
    TABLE.write_text(text)
    ruff = Path(sys.executable).with_name("ruff")
    subprocess.run([str(ruff), "format", "-q", str(TABLE)], check=False)


def draws_at(seed: int, per_class: int, healthy: int, folder: Path | None) -> list[dict]:
    """The draws at ``seed`` (from ``folder`` when they were kept there)."""
    cache = None if folder is None else folder / f"draws-{seed}-{per_class}-{healthy}.json"
    if cache is not None and cache.exists():
        return json.loads(cache.read_text())
    start = time.perf_counter()
    draws = collect(per_class, healthy, seed)
    print(f"seed {seed}: {len(draws)} draws in {time.perf_counter() - start:.0f} s", flush=True)
    if cache is not None:
        cache.parent.mkdir(parents=True, exist_ok=True)
        cache.write_text(json.dumps(draws))
    return draws


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--per-class", type=int, default=40)
    parser.add_argument("--healthy", type=int, default=200)
    parser.add_argument("--fit-seed", type=int, default=12)
    parser.add_argument("--check-seed", type=int, default=13)
    parser.add_argument("--check-per-class", type=int, help="(default: --per-class)")
    parser.add_argument("--check-healthy", type=int, help="(default: --healthy)")
    parser.add_argument("--draws", type=Path, help="a folder to keep the draws in (and reuse)")
    parser.add_argument("--only", choices=("fit", "check"), help="only draw one seed's records")
    parser.add_argument("--no-write", action="store_true", help="do not write the table")
    args = parser.parse_args()
    print(describe())
    check = (args.check_seed, args.check_per_class or args.per_class,
             args.check_healthy or args.healthy, args.draws)  # fmt: skip
    if args.only:
        draws_at(*((args.fit_seed, args.per_class, args.healthy, args.draws)
                   if args.only == "fit" else check))  # fmt: skip
        return
    fitted = draws_at(args.fit_seed, args.per_class, args.healthy, args.draws)
    table = fit(fitted)
    if not args.no_write:
        write_table(table, args, len(fitted))
    checked = draws_at(*check)
    for (step, kind), value in table.items():
        print(
            f"{step} / {kind}: "
            + "; ".join(f"{lo:g}–{u:g}: {p:.3f} ({r}/{n})" for lo, u, p, r, n in value)
        )
    for seed, draws in ((args.fit_seed, fitted), (args.check_seed, checked)):
        print()
        print(reliability(draws, {}, f"seed {seed}, before (the raw statistics as scores):"))
        print(
            reliability(draws, table, f"seed {seed}, calibrated (fitted on seed {args.fit_seed}):")
        )


if __name__ == "__main__":
    main()
