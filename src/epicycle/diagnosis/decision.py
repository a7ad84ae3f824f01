"""From features to a verdict: healthy or damaged, which stage, which gear, and why.

The steps are the paper's (Li et al. 2017, Section 5), each scored and kept as evidence:

1. **Is there damage?** A damaged tooth makes the signal impulsive: the kurtogram's
   maximum must stand ``KURTOSIS_SIGNIFICANCE`` standard deviations above what Gaussian
   noise gives in a band of that width (a healthy set's deterministic mesh vibration and
   noise stay below about 5; a missing tooth gives 18 or more at -10 dB SNR). Its fault
   characteristic frequency then shows in the envelope as a comb of harmonics carrying a
   real share of the envelope's line power (with a planet's carrier sidebands), in the
   band of the kurtogram's best few where the combs' evidence is strongest, each harmonic
   held to a threshold corrected for the bands tried
   (:func:`~epicycle.diagnosis.features.comb_significance`). A candidate is
   *detected* when at least 60 % of its usable harmonics (those not on a line the healthy
   set makes itself, nor, absent, cancelled by a planet's two strikes per period: see
   :attr:`~epicycle.diagnosis.features.HarmonicComb.cancelled`) are significant peaks
   and the comb holds at least ``DETECTION_FRACTION`` of the power of the envelope's
   spectral lines around it. With a baseline record of the healthy machine, the comb must
   in addition hold clearly more power than in the baseline (``BASELINE_GAIN``).
2. **Which stage?** The stage of the strongest detected comb. The sidebands
   k·f_mesh ± m·f_fault around that stage's mesh harmonics back it when they stand
   ``SIDEBAND_PRESENT_DB`` above the floor and ``SIDEBAND_MARGIN_DB`` above those around
   the other stages' harmonics; sidebands clearly stronger on another stage count
   against it; sidebands lost in noise say nothing.
3. **Which gear?** Gears whose fault frequencies the envelope cannot tell apart (the
   p2s and p2r planets of li2017 share 8.667 Hz) are told apart by the interval between
   the two impulses of a pair: the candidate whose damaged-tooth interval (eqs. 12–17)
   matches the measured one. The impulses mark where the damaged tooth would come into
   contact, so the interval compared is the one between the contact starts
   (``impulse_interval_s``: the paper's pitch-point interval corrected by the two meshes'
   contact lead, up to 0.28 mesh periods); it matches simulated signals to 0.03 mesh
   periods, and 0.15 mesh periods is the model tolerance. An interval more than
   ``INTERVAL_MATCH_SIGMAS`` from every candidate leaves the gear open (the stage is still
   named) rather than naming the nearest. A planet that is the only gear with its fault
   frequency is named from the frequency alone (score ``FREQUENCY_ONLY_SCORE``, with or
   without pairs); a matching interval raises the score, a mismatching one is reported
   but does not remove the name (see :func:`_member`). Intervals shorter than one strike
   (the contact duration plus the tolerance) are never measured.

**The confidence.** Each deciding step measures a raw statistic (the comb's damage score;
one minus the rival stage's share, times 0.6 when the sidebands point elsewhere; the
interval's likelihood share, or ``FREQUENCY_ONLY_SCORE`` for a planet named by its
frequency; for a healthy verdict one minus the strongest candidate's damage score) and
says what kind of evidence it is (``Finding.evidence``). Its score is the probability,
measured on drawn records of the independent gearbox model, that what the step asserts
holds given that evidence: the record is damaged (or healthy), given that, the stage is not
a wrong one, given that, the gear is not (:func:`calibrated`, the table of
:mod:`epicycle.diagnosis.confidence_table`, fitted by ``benchmarks/fit_confidence.py``).
The confidence is the product of the deciding steps' scores, so by the chain rule the
probability that nothing the diagnosis names is wrong, and never above any one of them. It
is relative to the draws' mix of damaged and healthy records and of conditions (see
docs/diagnosis.md). The findings say which step decided a healthy verdict: the
impulsiveness gate (no band impulsive, and no comb counting as damage either) or the
combs. The gate is a first screen, and the combs decide: a comb that counts as damage on a
record the gate calls quiet gives a damaged verdict whose damage step's raw score is
``NOT_IMPULSIVE_DAMAGE_SCORE`` at most, calibrated as its own kind of evidence (``comb, not
impulsive``), the impulsiveness finding saying that it contradicts the verdict (never
"healthy" at a confidence of nothing).
"""

from __future__ import annotations

import math

import numpy as np

from epicycle.diagnosis.candidates import Candidate, resolving_duration_s, told_apart
from epicycle.diagnosis.confidence_table import CONFIDENCE_TABLE
from epicycle.diagnosis.features import (
    BASELINE_GAIN,
    DETECTION_FRACTION,
    DETECTION_HARMONIC_SHARE,
    INTERVAL_TOLERANCE_MESH_PERIODS,
    PEAK_SIGNIFICANCE,
    SPORADIC_MULTIPLE,
    Features,
    HarmonicComb,
    comb_detected,
    comb_significance,
    shortest_pair_interval_s,
)
from epicycle.diagnosis.result import Diagnosis, Finding
from epicycle.signal.impulses import ImpulsePairs
from epicycle.signal.kurtogram import Kurtogram

__all__ = ["DETECTION_FRACTION", "calibrated", "decide"]

KURTOSIS_SIGNIFICANCE = 10.0
HIDDEN_COMB_CONFIDENCE = 0.5
# The damage step's raw score for a comb that counts as damage on a record under the gate:
# the two steps disagree; the calibration scores this kind of evidence apart
# (docs/diagnosis.md).
NOT_IMPULSIVE_DAMAGE_SCORE = 0.5
# A healthy verdict of the combs on a record this impulsive (kurtogram maximum in σ of
# Gaussian noise's) is its own kind of evidence: something struck that no comb explains. On
# the calibration's fit draws (seed 12) 18 % of such verdicts were misses against 7 % below
# (20 % and 7 % on the check seed); a decade of the gate's 10.
STRONGLY_IMPULSIVE_SIGMAS = 100.0
# Sideband energy over the local floor that counts as present: noise alone gives about
# +5 dB (each line is the largest of a few bins measured against a median).
SIDEBAND_PRESENT_DB = 8.0
SIDEBAND_MARGIN_DB = 3.0
SIDEBAND_CONTRADICTION = 0.6
INTERVAL_MATCH_SIGMAS = 3.0
# What a planet's fault frequency alone says about which gear it is, when no other gear
# shares it (the comb names the frequency, the impulse pairs only confirm).
FREQUENCY_ONLY_SCORE = 0.7
# What the sidebands say about which of the gears sharing a shaft rate (in different
# stages) is damaged, when one stage's sidebands stand clearly above the others'.
SIDEBAND_MEMBER_SCORE = 0.8
# Harmonics of a bearing's own defect frequency (BPFI's, which no gear makes) that must
# stand for the shaft-rate comb of a gear on its shaft to be shared evidence between them
# (a line no gear makes; the gear is then told only by its mesh sidebands).
SHARED_SHAFT_BEARING_HARMONICS = 1


def calibrated(step: str, kind: str, statistic: float, table=CONFIDENCE_TABLE) -> float:
    """The probability that what a deciding step asserts holds, from its raw statistic.

    ``table`` maps (step, kind of evidence) to blocks (lower and upper edge of the
    statistic, probability, right, drawn) fitted on drawn records
    (:mod:`epicycle.diagnosis.confidence_table`). The draws say nothing beyond what they
    drew: a kind of evidence they never produced keeps its raw statistic as its score, and
    a statistic below every one drawn keeps it when it is lower than the first block's.

    >>> table = {("x", "y"): ((0.2, 0.5, 0.1, 0, 8), (0.5, math.inf, 0.9, 8, 8))}
    >>> calibrated("x", "y", 0.3, table), calibrated("x", "y", 0.7, table)
    (0.1, 0.9)
    >>> calibrated("x", "y", 0.05, table), calibrated("x", "a kind never drawn", 0.7, table)
    (0.05, 0.7)
    """
    blocks = table.get((step, kind))
    if not blocks:
        return statistic
    if statistic < blocks[0][0]:
        return min(statistic, blocks[0][2])
    return next(block[2] for block in blocks if statistic < block[1] or block is blocks[-1])


def _scored(step: str, kind: str, statistic: float) -> dict:
    """A deciding finding's score and evidence (the keyword arguments of ``Finding``)."""
    return {"score": calibrated(step, kind, statistic), "evidence": (kind, statistic)}


def _confidence_of(findings) -> float:
    """The product of the deciding findings' scores (those with ``evidence``)."""
    return math.prod(f.score for f in findings if f.evidence is not None)


def _damage_score(comb: HarmonicComb) -> float:
    return comb.score


def _scores_words(bands) -> str:
    return "; ".join(f"{b[0]:.0f}–{b[1]:.0f} Hz: {score:.2f}" for b, score in bands)


def _left_out_words(kurtogram: Kurtogram) -> str:
    """How the kurtogram's bands were measured, when their sporadic transients were left
    out (:func:`~epicycle.signal.kurtogram.fast_kurtogram`)."""
    period = kurtogram.recurrence_period_s
    if period is None:
        return ""
    return (
        f" (each band's sporadic transients left out: those over {SPORADIC_MULTIPLE:g}× the "
        f"level it reaches once every {1e3 * period:.0f} ms, the longest recurrence period)"
    )


def _band_words(features: Features) -> str:
    """What the band finding says: the kurtogram's maximum, the bands the combs were
    evaluated in, the thresholds their harmonics were held to, and the envelope's band."""
    k = features.kurtogram
    low, high = features.band_hz
    count = len(features.bands_tried)
    correction = (
        f"{PEAK_SIGNIFICANCE:g}× for one band, raised so that trying {count} keeps the "
        "false-alarm rate of one"
        if count > 1
        else "one band tried"
    )
    words = (
        f"the kurtogram{_left_out_words(k)} is highest (kurtosis {k.kmax:.2f}) at level "
        f"{k.level:.1f}, "
        f"{k.fc_hz:.0f} Hz ± {k.bw_hz / 2:.0f} Hz; the fault combs were evaluated in its "
        f"{count} best distinct bands (strongest comb's damage score: "
        f"{_scores_words(features.bands_tried)}), each harmonic against "
        f"{comb_significance(count):.2f}× its local floor ({correction})"
    )
    if features.narrow_bands_tried:
        raised = sorted({f"{c.significance:.2f}×" for m, c in features.combs.items()
                         if features.candidates[m].kind == "bearing"
                         and m not in features.few_harmonics_significance})  # fmt: skip
        words += (
            f"; the bearings' combs also in {len(features.narrow_bands_tried)} narrower bands "
            "of deeper levels, as wide as each bearing's comb at least (strongest bearing "
            f"comb's damage score: {_scores_words(features.narrow_bands_tried)}), their "
            f"harmonics against {' or '.join(raised) or 'a threshold'} (raised for all the "
            "bands each bearing was tried in)"
        )
    if features.few_harmonics_significance:
        held = ", ".join(f"{m} {c:.2f}×" for m, c in features.few_harmonics_significance.items())
        words += (
            f"; combs of which fewer harmonics can count (the others on healthy-set lines or "
            f"cancelled by a planet's pair) held higher, so that noise makes them no likelier "
            f"than a whole comb: {held}"
        )
    return words + f": the envelope is taken in {low:.0f}–{high:.0f} Hz"


def _same_frequency(a: Candidate, b: Candidate, features: Features) -> bool:
    """Fault frequencies the record's envelope cannot tell apart: one frequency, or two
    closer than the record resolves (:func:`~epicycle.diagnosis.candidates.told_apart`;
    the record length check lets only those of one stage be so close)."""
    n_samples = round(features.duration_s * features.fs_hz)
    return not told_apart(a.fault_hz, b.fault_hz, n_samples, features.fs_hz)


def _unresolved(group: list[Candidate]) -> float:
    """The record length (s) that would tell the group's fault frequencies apart; 0 when
    they are one frequency."""
    lengths = [resolving_duration_s(a.fault_hz, b.fault_hz) for a in group for b in group]
    return max((t for t in lengths if math.isfinite(t)), default=0.0)


def _unresolved_words(features: Features, group: list[Candidate], need_s: float) -> str:
    """The group's members with their fault frequencies, as not told apart by the record."""
    members = " or ".join(f"{c.member} ({c.fault_hz:.3f} Hz)" for c in group)
    return (
        f"{members}, not told apart by a {features.duration_s:.3g} s record; {need_s:.3g} s would"
    )


def _interval_tolerance_s(candidate: Candidate) -> float:
    return INTERVAL_TOLERANCE_MESH_PERIODS / candidate.mesh_hz[0]


def _interval_likelihoods(pairs: ImpulsePairs, group: list[Candidate]) -> dict[str, float]:
    out = {}
    for c in group:
        sigma = math.hypot(pairs.interval_std_s, _interval_tolerance_s(c))
        out[c.member] = math.exp(-0.5 * ((pairs.interval_s - c.impulse_interval_s) / sigma) ** 2)
    return out


def _hidden_combs(features: Features) -> list[HarmonicComb]:
    """Combs whose harmonics are present but all on lines the healthy set makes itself."""
    return [
        c
        for c in features.combs.values()
        if c.n_usable == 0
        and np.count_nonzero(c.present) >= DETECTION_HARMONIC_SHARE * c.present.size
    ]


def _comb_words(comb: HarmonicComb) -> str:
    return (
        f"{comb.member} at {comb.fault_hz:.3f} Hz, has {comb.n_counted} of {comb.n_usable} "
        f"usable harmonics and {100 * comb.fraction:.1f} % of the envelope's line power"
    )


def _healthy(
    features: Features,
    findings: list[Finding],
    *,
    gate_decided: bool,
    base: dict[str, HarmonicComb],
    **context,
) -> Diagnosis:
    """A healthy verdict, said by the step that reached it.

    With ``gate_decided`` the impulsiveness gate decided (no band impulsive enough) and
    no comb counts as damage either, which the finding says. Else the record was impulsive
    and no comb was detected: the finding says why the strongest one was not.
    """
    strongest = max(features.combs.values(), key=_damage_score)
    score = _damage_score(strongest)
    if gate_decided:
        kind = "gate"
    elif features.kurtosis_significance < STRONGLY_IMPULSIVE_SIGMAS:
        kind = "combs"
    else:
        kind = "combs, strongly impulsive"
    scored = _scored("healthy", kind, 1.0 - score)
    needs = (
        f"damage needs at least {DETECTION_HARMONIC_SHARE:.0%} of the usable harmonics and "
        f"{100 * DETECTION_FRACTION:.0f} % of the line power"
        + (f", and {BASELINE_GAIN:g}× the baseline's comb power" if base else "")
    )
    if gate_decided:
        statement = (
            "the impulsiveness gate decided (no band is impulsive enough for damage); the "
            f"envelope's strongest comb, {_comb_words(strongest)} ({needs}): it does not "
            f"count as damage either, which agrees; its damage score {score:.2f} leaves the "
            f"verdict at confidence {scored['score']:.2f}"
        )
    else:
        statement = (
            "the record is impulsive, but no fault characteristic frequency shows as damage "
            f"in the envelope: the strongest comb, {_comb_words(strongest)} ({needs})"
        )
    findings.append(Finding("damage", statement, supports=True, **scored))
    confidence = _confidence_of(findings)
    hidden = _hidden_combs(features) if not gate_decided else []
    if hidden:
        confidence = min(confidence, HIDDEN_COMB_CONFIDENCE)
        findings.append(
            Finding(
                "healthy lines",
                "the record is impulsive and the envelope shows harmonics of "
                + ", ".join(f"{c.fault_hz:.3f} Hz ({c.member})" for c in hidden)
                + ", which the healthy set makes by itself (planet pass, mesh beats): damage "
                "there cannot be told from them without a baseline record (--baseline)",
                supports=False,
                score=HIDDEN_COMB_CONFIDENCE,
            )
        )
    pairs, note = next(iter(features.pair_searches.values()), (None, "no planets"))
    return Diagnosis(
        verdict="healthy",
        stage=None,
        member=None,
        confidence=confidence,
        findings=tuple(findings),
        features=features,
        pairs=pairs,
        pairs_note=note,
        **context,
    )


def decide(
    features: Features,
    gearset,
    *,
    baseline: Features | None = None,
    speed_rpm: float = 0.0,
    preliminaries: list[Finding] | None = None,
) -> Diagnosis:
    """The diagnosis of a record from its features (see the module docstring).

    ``preliminaries`` are findings about how the record was prepared (order tracking),
    listed first.
    """
    context = {"baseline": baseline, "gearset_name": gearset.name, "speed_rpm": speed_rpm}
    findings: list[Finding] = list(preliminaries or [])
    findings.append(
        Finding("separation", features.separation, supports=None, score=1.0)
    )  # fmt: skip
    findings.append(Finding("band", _band_words(features), supports=True, score=1.0))
    base = features.baseline_combs if baseline is not None else {}
    z = features.kurtosis_significance
    impulsive = z >= KURTOSIS_SIGNIFICANCE
    detected = [
        features.candidates[m]
        for m, comb in features.combs.items()
        if comb_detected(comb, base.get(m))
    ]
    if not impulsive:
        gate = (
            f"no band is impulsive: the kurtogram's most significant band stands {z:.1f} "
            "standard deviations above Gaussian noise's kurtosis there (damage needs "
            f"{KURTOSIS_SIGNIFICANCE:g})"
        )
        if not detected:
            findings.append(Finding("impulsiveness", gate + "; this gate decides the verdict",
                                    supports=True, score=1.0))  # fmt: skip
            return _healthy(features, findings, gate_decided=True, base=base, **context)
        # the combs decide (the gate is a first screen): a comb that counts as damage on a
        # record the gate calls quiet is damage with the two steps disagreeing; its raw
        # score is held at as likely as not, and the calibration scores that kind apart
        findings.append(Finding("impulsiveness", gate + ", yet a fault comb counts as "
                                "damage: it contradicts the verdict, whose damage step is "
                                "scored as a comb on a quiet record (raw score "
                                f"{NOT_IMPULSIVE_DAMAGE_SCORE:g} at most, calibrated apart)",
                                supports=False, score=NOT_IMPULSIVE_DAMAGE_SCORE))  # fmt: skip
    if not detected:
        return _healthy(features, findings, gate_decided=False, base=base, **context)

    resolution = 1.0 / features.duration_s
    best = max(detected, key=lambda c: _damage_score(features.combs[c.member]))
    best, open_with = _shaft_bearing_over_gear(features, best, base, resolution, findings)
    comb = features.combs[best.member]
    detect_score = _damage_score(comb)
    gain = ""
    if baseline is not None:
        before = base[best.member].power
        gain = (
            f", {10 * math.log10(comb.power / before):.1f} dB above the baseline"
            if before > 0
            else ", absent from the baseline"
        )
    group = [c for c in features.candidates.values() if _same_frequency(c, best, features)]
    unresolved_s = _unresolved(group)
    damage_evidence = (
        _scored("damage", "comb", detect_score)
        if impulsive
        else _scored("damage", "comb, not impulsive", min(detect_score, NOT_IMPULSIVE_DAMAGE_SCORE))
    )
    findings.append(
        Finding(
            "damage",
            f"the envelope shows {comb.n_counted} of {comb.n_usable} usable harmonics of "
            f"{comb.fault_hz:.3f} Hz, the fault frequency of "
            + (
                _unresolved_words(features, group, unresolved_s)
                if unresolved_s
                else " and ".join(c.member for c in group)
            )
            + f", holding {100 * comb.fraction:.1f} % "
            f"of the envelope's line power{gain}"
            + ("" if impulsive else " (on a record the impulsiveness gate calls quiet)"),
            supports=True,
            **damage_evidence,
        )
    )
    others = [c for c in detected if c not in group and not set(c.stages) & set(best.stages)]
    stage_score = 1.0
    if others:
        rival = max(_damage_score(features.combs[c.member]) for c in others)
        stage_score = max(0.0, 1.0 - rival / detect_score)
    stages = sorted({s for c in [*group, *([open_with] if open_with else [])] for s in c.stages})
    stage = stages[0] if len(stages) == 1 else None
    sideband_findings: list[Finding] = []
    sideband_factor = _sideband_evidence(features, group, baseline, sideband_findings)
    sideband_kind = {True: "sidebands back it", None: "no sidebands", False: "sidebands against"}
    findings.append(
        Finding(
            "stage",
            f"{comb.fault_hz:.3f} Hz is the fault frequency of "
            f"{', '.join(c.member for c in group)} (stage {', '.join(stages)})"
            + (
                f"; a weaker comb of another stage ({', '.join(c.member for c in others)}) "
                "lowers the confidence"
                if others
                else ""
            ),
            supports=not others,
            **_scored(
                "stage",
                sideband_kind[sideband_findings[0].supports],
                stage_score * sideband_factor,
            ),
        )
    )
    findings.extend(sideband_findings)
    if open_with is not None:
        member = None
    elif unresolved_s:
        member = None
        findings.append(
            Finding(
                "member",
                f"{_unresolved_words(features, group, unresolved_s)}: the part is left open "
                "between them",
                supports=False,
                **_scored("member", "open", 1.0 / len(group)),
            )
        )
    else:
        member = _member(features, group, findings)
    if member is not None:
        chosen = features.candidates[member]
        stage = chosen.stages[0] if len(chosen.stages) == 1 else None
    pairs, note = _group_pairs(features, group)
    return Diagnosis(
        verdict="damaged",
        stage=stage,
        member=member,
        confidence=_confidence_of(findings),
        findings=tuple(findings),
        features=features,
        pairs=pairs,
        pairs_note=note,
        **context,
    )


def _modulating_bearings(features: Features, gear: Candidate, resolution_hz: float):
    """The bearing defects whose modulation rate is ``gear``'s fault frequency: the inner
    race of a bearing on the gear's shaft turns with it through the load zone, so its
    strikes put lines at the shaft's harmonics, the gear's whole comb, as well as at
    BPFI ± k·f_shaft."""
    return [
        c
        for c in features.candidates.values()
        if c.kind == "bearing"
        and any(abs(rate - gear.fault_hz) < resolution_hz for rate in c.modulation_hz)
    ]


def _shaft_bearing_over_gear(
    features: Features,
    best: Candidate,
    base: dict[str, HarmonicComb],
    resolution_hz: float,
    findings: list[Finding],
) -> tuple[Candidate, Candidate | None]:
    """The candidate the verdict names in place of ``best``, and the bearing the part is
    left open with (None when it is not).

    A fixed-axis gear's comb lies on its shaft's harmonics, which an inner-race defect of a
    bearing on that shaft makes too (its modulation): they are shared evidence, and only
    the bearing's own lines (BPFI and its sidebands) single one out. So when such a
    bearing's comb is detected, it explains the gear's comb and is named; when
    ``SHARED_SHAFT_BEARING_HARMONICS`` of its harmonics stand but it does not count as
    damage by itself, the gear is named only if its mesh sidebands single it out
    (:func:`_gear_sidebands_over_bearing_db`), else the part is left open between the two
    (the stage is named)."""
    if best.kind != "gear":
        return best, None
    rivals = [
        c
        for c in _modulating_bearings(features, best, resolution_hz)
        if features.combs[c.member].n_counted >= SHARED_SHAFT_BEARING_HARMONICS
    ]
    if not rivals:
        return best, None
    bearing = max(rivals, key=lambda c: _damage_score(features.combs[c.member]))
    shared = (
        f"{best.member}'s comb at {best.fault_hz:.3f} Hz lies on the harmonics of its shaft's "
        f"rate, which {bearing.member}, whose defect that rate modulates, makes too; "
        f"{_comb_words(features.combs[bearing.member])}"
    )
    if comb_detected(features.combs[bearing.member], base.get(bearing.member)):
        findings.append(
            Finding("part", shared + f": it explains both, {bearing.member}", True, 1.0)
        )
        return bearing, None
    own = _gear_sidebands_over_bearing_db(features, best, bearing)
    if own is not None:
        findings.append(
            Finding(
                "part",
                shared + f"; {best.member}'s own stage's mesh sidebands stand {own:.1f} dB "
                f"over the floor, {SIDEBAND_MARGIN_DB:g} dB above the other stages' and those "
                f"of {bearing.member}'s frequency: a damaged tooth modulates its mesh, "
                f"{best.member}",
                supports=True,
                score=1.0,
            )
        )
        return best, None
    findings.append(
        Finding(
            "part",
            shared + f": the part is left open between {best.member} and {bearing.member}",
            supports=False,
            **_scored("member", "open", 0.5),
        )
    )
    return best, bearing


def _gear_sidebands_over_bearing_db(
    features: Features, gear: Candidate, bearing: Candidate
) -> float | None:
    """The level (dB over the floor) of the sidebands ``gear``'s fault frequency makes
    around its stage's mesh harmonics when they single the gear out of ``bearing`` (the
    evidence a damaged tooth makes and an inner race does not): ``SIDEBAND_PRESENT_DB``
    over the floor and ``SIDEBAND_MARGIN_DB`` above both every other stage's sidebands of
    that frequency and the sidebands of the bearing's frequency on the gear's stage; else
    None."""
    stage = gear.stages[0]
    level = {sid: e.total_energy_over_floor_db
             for (sid, m), e in features.sidebands.items() if m == gear.member}  # fmt: skip
    rivals = [v for sid, v in level.items() if sid != stage]
    if (stage, bearing.member) in features.sidebands:
        rivals.append(features.sidebands[stage, bearing.member].total_energy_over_floor_db)
    own = level.get(stage)
    if (
        own is None
        or own < SIDEBAND_PRESENT_DB
        or own < max(rivals, default=-math.inf) + (SIDEBAND_MARGIN_DB)
    ):
        return None
    return own


def _sideband_evidence(
    features: Features, group: list[Candidate], baseline: Features | None, findings: list[Finding]
) -> float:
    """Whether the group's fault frequency modulates the meshes of the stage(s) it works in."""
    member = group[0].member  # the group shares one fault frequency, so one set of sidebands
    own_stages = {sid for c in group for sid in c.stages}
    level = {
        sid: e.total_energy_over_floor_db
        for (sid, m), e in features.sidebands.items()
        if m == member
    }
    if not level or not own_stages & set(level):
        findings.append(
            Finding(
                "sidebands",
                "no sidebands to measure for this fault frequency (they would fall below 0 Hz)",
                supports=None,
                score=1.0,
            )
        )
        return 1.0
    own = max(v for sid, v in level.items() if sid in own_stages)
    others = [v for sid, v in level.items() if sid not in own_stages]
    other = max(others) if others else -math.inf
    words = ", ".join(f"stage {sid} {v:.1f} dB" for sid, v in sorted(level.items()))
    change = ""
    if baseline is not None:
        # over-the-floor levels, so that records at slightly different speeds compare
        before = [
            baseline.sidebands[sid, member].total_energy_over_floor_db
            for sid in own_stages
            if (sid, member) in baseline.sidebands
        ]
        if before:
            change = f"; {own - max(before):+.1f} dB against the baseline"
    text = f"sidebands ±m·{group[0].fault_hz:.3f} Hz of the mesh harmonics over the floor: {words}"
    if own >= SIDEBAND_PRESENT_DB and own >= other + SIDEBAND_MARGIN_DB:
        findings.append(Finding("sidebands", text + change, supports=True, score=1.0))
        return 1.0
    if other >= SIDEBAND_PRESENT_DB and other >= own + SIDEBAND_MARGIN_DB:
        findings.append(
            Finding(
                "sidebands",
                text + change + " — stronger on another stage",
                supports=False,
                score=SIDEBAND_CONTRADICTION,
            )
        )
        return SIDEBAND_CONTRADICTION
    # (one stage's present alone, or clearly above the others', has been said above)
    why = (
        f"present, but no stage's stand clearly above the others' ({SIDEBAND_MARGIN_DB:g} dB)"
        if max(own, other) >= SIDEBAND_PRESENT_DB
        else "no clear sidebands"
    )
    findings.append(
        Finding(
            "sidebands",
            text + change + f" (present means ≥ {SIDEBAND_PRESENT_DB:g} dB): "
            f"{why}, no evidence either way",
            supports=None,
            score=1.0,
        )
    )
    return 1.0


def _group_pairs(features: Features, group: list[Candidate]) -> tuple[ImpulsePairs | None, str]:
    """The impulse pairs searched for around the group's planet period (one period: the
    group shares a fault frequency)."""
    planets = [c for c in group if c.kind == "planet"]
    return features.pairs_for(planets[0].member) if planets else (None, "")


def _unmeasurable(planets: list[Candidate]) -> str:
    """Why impulse pairs cannot measure these planets' intervals ('' when they can)."""
    shortest = shortest_pair_interval_s(planets)
    short = [
        c for c in planets if c.impulse_interval_s is not None and c.impulse_interval_s <= shortest
    ]
    if not short:
        return ""
    return (
        ", ".join(f"{c.member}'s interval ({1e3 * c.impulse_interval_s:.2f} ms)" for c in short)
        + f" is within one strike ({1e3 * shortest:.2f} ms: the contact duration and the "
        "tolerance), where impulse pairs cannot tell two strikes from one"
    )


def _member_by_sidebands(
    features: Features, group: list[Candidate], findings: list[Finding]
) -> str | None:
    """The gear of a group of fixed-axis gears in different stages (two gears of one shaft
    share its rate) whose stage's mesh the fault frequency modulates clearly more: its
    sidebands ``SIDEBAND_PRESENT_DB`` over the floor and ``SIDEBAND_MARGIN_DB`` above
    every other stage of the group. None when no stage stands out so (or two gears share a
    stage)."""
    stage_of = {c.stages[0]: c.member for c in group if c.kind == "gear" and len(c.stages) == 1}
    if len(stage_of) != len(group) or len(stage_of) < 2:
        return None
    member = group[0].member  # one fault frequency, one set of sidebands
    level = {sid: features.sidebands[sid, member].total_energy_over_floor_db
             for sid in stage_of if (sid, member) in features.sidebands}  # fmt: skip
    if len(level) < len(stage_of):
        return None
    best = max(level, key=level.__getitem__)
    rest = max(v for sid, v in level.items() if sid != best)
    if level[best] < SIDEBAND_PRESENT_DB or level[best] < rest + SIDEBAND_MARGIN_DB:
        return None
    findings.append(
        Finding(
            "member",
            f"{', '.join(c.member for c in group)} share the fault frequency; its sidebands "
            f"stand {level[best]:.1f} dB over the floor around stage {best}'s mesh harmonics "
            f"and {rest:.1f} dB at most around the other's: {stage_of[best]}, the gear of "
            f"stage {best}",
            supports=True,
            **_scored("member", "sidebands", SIDEBAND_MEMBER_SCORE),
        )
    )
    return stage_of[best]


def _member(features: Features, group: list[Candidate], findings: list[Finding]) -> str | None:
    """Which gear of a group with one fault frequency: by the impulse-pair interval.

    The interval is only needed, and only trusted to *name* a gear, when several gears
    share the fault frequency. A planet alone with its fault frequency is named by that
    frequency: the comb already says that a gear turning at it is damaged, and no other
    gear does. Its impulse pairs can only confirm it: a matching interval raises the
    score from ``FREQUENCY_ONLY_SCORE`` (what the frequency alone gives, with pairs or
    without) towards 1; a mismatching one is evidence against the *measurement* — a
    strike's weaker half lost in the noise (a ring mesh of contact ratio near 2 strikes
    about ten times more weakly than the sun mesh), or a cluster of another origin taken
    for it — not against the planet, since no other gear has that frequency. Intervals a
    strike could make by itself (shorter than the contact duration,
    :func:`~epicycle.diagnosis.features.shortest_pair_interval_s`) are never measured.
    """
    planets = [c for c in group if c.kind == "planet"]
    pairs, note = _group_pairs(features, group)
    if len(group) == 1 and not planets:
        return group[0].member
    if not planets:
        by_stage = _member_by_sidebands(features, group, findings)
        if by_stage is not None:
            return by_stage
        findings.append(
            Finding(
                "member",
                f"{', '.join(c.member for c in group)} share the fault frequency and make no "
                "impulse pairs to tell them apart: the gear is left open",
                supports=False,
                **_scored("member", "open", 1.0 / len(group)),
            )
        )
        return None
    too_short = _unmeasurable(planets)
    if pairs is not None and too_short:
        pairs, note = None, too_short
    if pairs is not None and any(c.impulse_interval_s is None for c in planets):
        pairs, note = (
            None,
            (
                "the damaged tooth's interval needs the involute geometry (module and pressure "
                "angle), which the description does not give"
            ),
        )
    if pairs is None:
        if len(group) == 1:
            findings.append(
                Finding(
                    "member",
                    f"{group[0].member} is the only gear with this fault frequency and is named "
                    f"from it alone; no impulse pairs to confirm it: {note}",
                    supports=False,
                    **_scored("member", "frequency", FREQUENCY_ONLY_SCORE),
                )
            )
            return group[0].member
        findings.append(
            Finding(
                "member",
                f"{', '.join(c.member for c in group)} share the fault frequency and no "
                f"impulse pairs were found to tell them apart ({note}): the gear is left open",
                supports=False,
                **_scored("member", "open", 1.0 / len(group)),
            )
        )
        return None
    likelihood = _interval_likelihoods(pairs, planets)
    member = max(likelihood, key=likelihood.__getitem__)
    total = sum(likelihood.values())
    chosen = features.candidates[member]
    period_ok = abs(pairs.period_s - chosen.period_s) <= 3 * pairs.period_std_s + 0.01 * (
        chosen.period_s
    )
    fit = likelihood[member]
    agreement = min(1.0, fit / math.exp(-0.5 * 2.0**2)) * (1.0 if period_ok else 0.5)
    matched = fit > math.exp(-0.5 * INTERVAL_MATCH_SIGMAS**2) and period_ok
    expected = ", ".join(
        f"{c.member} {1e3 * c.impulse_interval_s:.1f} ms ({' → '.join(c.meshes)}; "
        f"{1e3 * c.interval_s:.1f} ms between the pitch points)"
        for c in planets
    )
    measured = (
        f"impulse pairs repeat every {1e3 * pairs.period_s:.2f} ± "
        f"{1e3 * pairs.period_std_s:.2f} ms (planet period of {member}: "
        f"{1e3 * chosen.period_s:.2f} ms) with {1e3 * pairs.interval_s:.2f} ± "
        f"{1e3 * pairs.interval_std_s:.2f} ms between the two impulses; expected "
        f"{expected}; tolerance ±{1e3 * _interval_tolerance_s(chosen):.1f} ms "
        f"({INTERVAL_TOLERANCE_MESH_PERIODS:g} mesh period)"
    )
    if len(group) == 1:
        if matched:
            score = FREQUENCY_ONLY_SCORE + (1.0 - FREQUENCY_ONLY_SCORE) * agreement
            verdict = f" — it confirms {member}, the only gear with this fault frequency"
        else:
            score = FREQUENCY_ONLY_SCORE
            verdict = (
                f" — no match within {INTERVAL_MATCH_SIGMAS:g} σ; {member} is the only gear "
                "with this fault frequency and is named from it alone (the mismatch speaks "
                "against the interval measurement, not against the gear)"
            )
        kind = "frequency and interval" if matched else "frequency"
        findings.append(
            Finding(
                "member", measured + verdict, supports=matched, **_scored("member", kind, score)
            )
        )
        return member
    score = (fit / total if total > 0 else 0.0) * agreement
    if not matched:
        findings.append(
            Finding(
                "member",
                measured + f" — the interval matches none of them within "
                f"{INTERVAL_MATCH_SIGMAS:g} σ: the gear is left open",
                supports=False,
                **_scored("member", "open", 1.0 / len(group)),
            )
        )
        return None
    findings.append(
        Finding("member", measured, supports=True, **_scored("member", "interval", min(1.0, score)))
    )
    return member
