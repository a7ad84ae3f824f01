"""What a diagnosis returns: the verdict and the findings behind it.

:class:`Diagnosis` is the result of :func:`~epicycle.diagnosis.diagnose` (the rules that
reach it are in :mod:`epicycle.diagnosis.decision`); each :class:`Finding` is one step of
the reasoning. Both turn into the JSON that ``epicycle diagnose --json`` prints, and a
diagnosis draws the report's figures (:meth:`Diagnosis.plot`).
"""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path
from typing import TYPE_CHECKING, Any

from epicycle.diagnosis.features import Features, HarmonicComb
from epicycle.signal.impulses import ImpulsePairs
from epicycle.units import displayed

if TYPE_CHECKING:
    from matplotlib.figure import Figure

__all__ = ["Diagnosis", "Finding"]


@dataclass(frozen=True)
class Finding:
    """One step of the reasoning: what was measured, what was expected, and what it says.

    ``supports`` is true when the finding backs the verdict, false when it speaks against
    it, and ``None`` when it says nothing either way (e.g. sidebands lost in noise).
    ``evidence`` is, for a deciding step, the kind of evidence and the raw statistic its
    ``score`` was calibrated from (see :mod:`epicycle.diagnosis.decision`), else ``None``.
    """

    step: str
    statement: str
    supports: bool | None
    score: float
    evidence: tuple[str, float] | None = None

    def to_dict(self) -> dict[str, Any]:
        out: dict[str, Any] = {
            "step": self.step,
            "statement": self.statement,
            "supports": self.supports,
            "score": round(self.score, 4),
        }
        if self.evidence is not None:
            out["evidence"] = {"kind": self.evidence[0], "statistic": round(self.evidence[1], 4)}
        return out


@dataclass(frozen=True)
class Diagnosis:
    """The verdict on one record, with the evidence behind it.

    Attributes
    ----------
    verdict
        ``"healthy"`` or ``"damaged"``.
    stage
        The damaged stage (``"1"``, ``"2"``…), or ``None`` when healthy or when the damaged
        gear (a ring shared by stages) belongs to several.
    member
        The damaged gear (``"s1"``, ``"r"``, a planet group such as ``"p2r"``) or ``None``.
    confidence
        0…1, the product of the steps' scores (see :mod:`epicycle.diagnosis.decision`).
    findings
        The evidence, step by step.
    pairs, pairs_note
        The impulse pairs of the diagnosed planet group (when healthy: of the first planet
        group, for the figures), or ``None`` and why.
    features
        The features of the record.
    baseline
        The features of the baseline record, if one was given.
    gearset_name, speed_rpm
        What the record was interpreted with: the gear set, and the input member's speed
        (r/min) its fault frequencies were computed at.
    speed_source
        Where that speed came from: given (``speed_rpm=``, ``--speed``, a file's
        attribute), the description's operating speed, the mean over a tacho, or tracked
        in the record.
    """

    verdict: str
    stage: str | None
    member: str | None
    confidence: float
    findings: tuple[Finding, ...]
    features: Features = field(repr=False)
    pairs: ImpulsePairs | None = field(default=None, repr=False)
    pairs_note: str = ""
    baseline: Features | None = field(default=None, repr=False)
    gearset_name: str = ""
    speed_rpm: float = 0.0
    speed_source: str = ""

    def __repr__(self) -> str:
        named = (("stage", self.stage), ("gear", self.member))
        where = ", ".join(f"{key} {value}" for key, value in named if value)
        return (
            f"Diagnosis({self.gearset_name!r} at {self.speed_rpm:g} r/min: {self.verdict}"
            f"{', ' + where if where else ''}, confidence {self.confidence:.2f}, "
            f"{len(self.findings)} findings)"
        )

    @property
    def summary(self) -> str:
        """One line: "healthy", or the damaged gear and stage as far as they are known."""
        if self.verdict == "healthy":
            return "healthy"
        gear = self.member or "gear not identified"
        return f"damaged: {gear}" + (f" (stage {self.stage})" if self.stage else "")

    @property
    def envelope_peaks_hz(self) -> list[float]:
        """Measured frequencies of the significant envelope peaks at fault harmonics (of the
        named gear, if damaged)."""
        combs = self.features.combs
        chosen = [combs[self.member]] if self.member else list(combs.values())
        peaks = {
            round(float(f), 4)
            for comb in chosen
            for f, counted in zip(comb.found_hz, comb.counted, strict=True)
            if counted
        }
        return sorted(peaks)

    def plot(
        self,
        kind: str = "signal",
        *,
        path: str | Path | None = None,
        overwrite: bool = False,
        **options: Any,
    ) -> Figure:
        """One of the report's figures (:func:`epicycle.plot.plot_diagnosis`): ``"signal"``,
        ``"kurtogram"``, ``"envelope_spectrum"``, ``"zoom_spectrum"`` or ``"impulse_pairs"``.

        Returns the matplotlib figure; writes it to ``path`` when given (an existing file
        only with ``overwrite``).
        """
        from epicycle.io.files import check_output_path
        from epicycle.plot import plot_diagnosis

        if path is not None:
            check_output_path(path, overwrite=overwrite)
        return plot_diagnosis(self, kind, path=path, **options)

    def to_dict(self) -> dict[str, Any]:
        """A JSON-ready summary (the object ``epicycle diagnose --json`` prints); the
        quantities derived from SI shown to :data:`~epicycle.units.DISPLAY_DIGITS`
        significant digits (700 r/min, not 699.9999999999999)."""
        k = self.features.kurtogram
        # the impulse pairs are a planet's signature: reported when a planet stage is damaged
        planet = self.verdict == "damaged" and (
            self.member is None or self.features.candidates[self.member].kind == "planet"
        )
        pairs = self.pairs if planet else None
        return {
            "verdict": self.verdict,
            "stage": self.stage,
            "member": self.member,
            "confidence": round(self.confidence, 4),
            "impulse_period_s": None if pairs is None else pairs.period_s,
            "impulse_interval_s": None if pairs is None else pairs.interval_s,
            "impulse_period_std_s": None if pairs is None else pairs.period_std_s,
            "impulse_interval_std_s": None if pairs is None else pairs.interval_std_s,
            "kurtogram": {
                "level": round(float(k.level), 3),
                "fc_hz": displayed(k.fc_hz),
                "bw_hz": displayed(k.bw_hz),
                "kmax": float(k.kmax),
            },
            "envelope_band_hz": [displayed(b) for b in self.features.band_hz],
            "envelope_peaks_hz": self.envelope_peaks_hz,
            "candidates": {m: _comb_summary(c) for m, c in self.features.combs.items()},
            "findings": [f.to_dict() for f in self.findings],
            "record": {
                "fs_hz": displayed(self.features.fs_hz),
                "duration_s": displayed(self.features.duration_s),
                "baseline": self.baseline is not None,
            },
            "gearset": self.gearset_name,
            "speed_rpm": displayed(self.speed_rpm),
            "speed_source": self.speed_source,
        }


def _comb_summary(comb: HarmonicComb) -> dict[str, Any]:
    return {
        "fault_hz": displayed(comb.fault_hz),
        "harmonics_counted": comb.n_counted,
        "harmonics_usable": comb.n_usable,
        "envelope_fraction": round(comb.fraction, 4),
    }
