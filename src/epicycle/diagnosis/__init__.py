"""Diagnosis of a gear set from a vibration record: healthy or damaged, where, and why.

>>> import epicycle
>>> from epicycle.diagnosis import diagnose
>>> gs = epicycle.load_preset("li2017")            # at the speed the record was taken
>>> result = diagnose(x, fs, gs)                    # doctest: +SKIP
>>> result.verdict, result.stage, result.member     # doctest: +SKIP
('damaged', '2', 'p2r')
>>> result.plot("kurtogram")                        # doctest: +SKIP
<Figure size 900x420 with 2 Axes>

Diagnosing
----------
diagnose                      -- the verdict on one record (Li et al. 2017, automated)
required_duration_s           -- shortest record that resolves the set's fault signatures
shortest_duration_s           -- shortest record diagnose accepts (close frequencies grouped)
DiagnosisError                -- a record that cannot be diagnosed as asked, and why

Results
-------
Diagnosis                     -- verdict, damaged stage and gear, confidence, evidence
Finding                       -- one step of the reasoning and its score

Candidates
----------
candidates                    -- every gear a diagnosis can name, with its fault signature
Candidate                     -- one such gear: fault frequency, meshes, impulse interval
healthy_envelope_lines_hz     -- envelope lines a healthy set makes by itself
shaft_order_lines_hz          -- harmonics of every rotating member's speed

Features and rules
------------------
extract_features              -- what the diagnosis reads from a record, per candidate
Features                      -- kurtogram band, envelope, combs, sidebands, impulse pairs
HarmonicComb                  -- the fault harmonics of one candidate in the envelope
decide                        -- the verdict from the features (the rules)
"""

from epicycle.diagnosis.candidates import (
    Candidate,
    candidates,
    healthy_envelope_lines_hz,
    shaft_order_lines_hz,
)
from epicycle.diagnosis.decision import decide
from epicycle.diagnosis.features import Features, HarmonicComb, extract_features
from epicycle.diagnosis.result import Diagnosis, Finding
from epicycle.diagnosis.run import (
    DiagnosisError,
    diagnose,
    required_duration_s,
    shortest_duration_s,
)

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
    "shortest_duration_s",
]
