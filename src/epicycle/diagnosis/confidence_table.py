"""Calibration of the diagnosis' confidence: not fitted yet (an empty table keeps every
step's raw statistic as its score)."""

CONFIDENCE_TABLE: dict = {}
