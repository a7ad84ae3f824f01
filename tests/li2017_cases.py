"""The simulated li2017 cases the diagnosis tests read: the paper's four cases at two
operating points (700 r/min, 200 N·m as in the paper, and 1050 r/min, 120 N·m)."""

# 4 s: the shortest record that tells li2017's 8 Hz and 8.667 Hz fault frequencies apart
# (3 s) rounded up to whole seconds, as the demo does.
RECORD_S = 4.0
CASES = {"healthy": None, "p1": "missing_tooth:p1_1", "p2s": "missing_tooth:p2s_1",
         "p2r": "missing_tooth:p2r_1"}  # fmt: skip
OPERATING_POINTS = {"paper": (700.0, 200.0), "faster": (1050.0, 120.0)}
