"""What the article printed, the claims registry, and the audit helpers.

The printed numbers (:mod:`.printed`) are re-exported here and are cheap to
import; :mod:`.claims` (the scorecard) and :mod:`.audit` (the paper's
constructions rebuilt) are imported on demand.
"""

from .printed import (
    F_PRINTED,
    FIG4_LABELS,
    P_PRINTED,
    PID_GAINS,
    TABLE1_EXPONENT_OCR,
    TABLE1_MANTISSAS,
    TABLE3,
    TABLE4,
    TEXT_PID_Q1,
    exponent_readings,
)

__all__ = [
    "TABLE1_MANTISSAS",
    "TABLE1_EXPONENT_OCR",
    "TABLE4",
    "P_PRINTED",
    "F_PRINTED",
    "PID_GAINS",
    "TABLE3",
    "TEXT_PID_Q1",
    "FIG4_LABELS",
    "exponent_readings",
]
