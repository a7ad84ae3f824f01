"""Diagnosis of a gear set from a vibration record: healthy or damaged, where, and why.

>>> import epicycle
>>> from epicycle.diagnosis import diagnose
>>> gs = epicycle.load_preset("li2017")            # at the speed the record was taken
>>> result = diagnose(x, fs, gs)                    # doctest: +SKIP
>>> result.verdict, result.stage, result.member     # doctest: +SKIP
('damaged', '2', 'p2r')
"""

from epicycle.diagnosis.candidates import (
    Candidate,
    candidates,
    healthy_envelope_lines_hz,
    shaft_order_lines_hz,
)
from epicycle.diagnosis.decision import Diagnosis, Finding, decide
from epicycle.diagnosis.features import Features, HarmonicComb, extract_features
from epicycle.diagnosis.run import DiagnosisError, diagnose, required_duration_s

__all__ = [
    "Candidate",
    "Diagnosis",
    "DiagnosisError",
    "Features",
    "Finding",
    "HarmonicComb",
    "candidates",
    "decide",
    "diagnose",
    "extract_features",
    "healthy_envelope_lines_hz",
    "required_duration_s",
    "shaft_order_lines_hz",
]
