"""The numbers the paper prints, as read from its OCR copy.

Only published values live here, each with where it is in the paper; what we
compute is in the other modules. Entries the OCR cannot decide carry a note.
"""

from __future__ import annotations

import numpy as np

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

#: Table 1, z max and z min. The powers of ten are unreadable in the OCR.
TABLE1_MANTISSAS = np.array(
    [
        [7.703, -7.632],
        [4.001, -4.075],
        [9.583, -9.583],
        [5.702, -5.702],
        [1.551, -1.529],
        [2.830, -2.896],
        [1.516, -1.499],
        [3.581, -3.581],
        [2.122, -2.122],
        [1.256, -1.244],
        [2.214, -2.174],
    ]
)

#: Table 1: the exponent fragments as the OCR prints them, (max, min) per premise.
TABLE1_EXPONENT_OCR = (
    ("10%", "107"),
    ("10°", "10°"),
    ("10%", "10°"),
    ("107", "10%"),
    ("10%", "107"),
    ("10°", "10°"),
    ("10*", "10*"),
    ("10°", "10°"),
    ("10°", "10°"),
    ("107", "10?"),
    ("107", "10?"),
)

#: Table 3: which weight of (z5, z10, z11) each membership h1…h8 multiplies,
#: as the printed index: h1 = w50 w101 w111 -> (0, 1, 1).
TABLE3 = (
    (0, 1, 1),
    (0, 1, 0),
    (0, 0, 1),
    (0, 0, 0),
    (1, 1, 1),
    (1, 1, 0),
    (1, 0, 1),
    (1, 0, 0),
)

#: Table 4, RMSE of the T-S controller and of the PID.
TABLE4 = {
    "ts": {"q1": 2.1187e-4, "q2": 5.1764e-4, "dq1": 0.0024, "dq2": 0.0059},
    "pid": {"q1": 0.0011, "q2": 0.0016, "dq1": 0.0033, "dq2": 0.0073},
}

#: Section 5, text: the PID's q1 RMSE as the prose gives it (rad).
TEXT_PID_Q1 = 0.011

#: Fig. 4: the bar labels of the velocity RMSEs (rad/s), keyed by the Table 4
#: entry each bar shows.
FIG4_LABELS = {"ts.dq1": 0.024, "pid.dq1": 0.033, "pid.dq2": 0.073}

#: Section 5: the Lyapunov matrix P printed with the gains.
P_PRINTED = np.array(
    [
        [0.1431, -0.4268, -0.0792, 0.2529],
        [-0.4268, 12.7405, -0.0076, 0.0326],
        [-0.0792, -0.0076, 1.2841, -0.8828],
        [0.2529, 0.0326, -0.8828, 2.5986],
    ]
)

#: Section 5: PDC gains F1…F8. F2's layout is garbled in the OCR; F5's last
#: entry is printed "11,8838", read here as 1.8838.
F_PRINTED = np.array(
    [
        [[4.9815, 0.9411, -3.7471, 4.7616], [-0.7174, -0.0875, -1.3019, 2.2046]],
        [[7.8971, 1.3266, -4.5656, 8.9100], [3.2399, 0.5287, -1.8030, 3.6014]],
        [[-4.3897, -0.9419, 1.3570, -2.5178], [-2.8525, -0.6008, 0.2781, -1.3397]],
        [[-3.5858, -0.8657, 2.7714, -2.7286], [0.4559, 0.0093, 0.6242, -1.4225]],
        [[4.1661, 0.9388, -2.8376, 2.9003], [-0.7973, -0.1081, -0.8542, 1.8838]],
        [[4.6632, 0.3114, -1.1159, 1.9763], [2.2984, 0.2398, -0.2487, 1.2877]],
        [[-4.9918, -0.5429, 1.5541, -3.5333], [-3.1944, -0.4595, 0.6593, -1.8056]],
        [[-3.5458, -0.9137, 3.0713, -2.8374], [0.8113, -0.0150, 0.6888, -0.8331]],
    ]
)

#: Eq. (24) gains as printed (per joint, diagonal).
PID_GAINS = {"KP": -81.5, "KI": -6.34, "KD": -124.5}


def exponent_readings(bounds: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Find the power of ten that brings each printed Table 1 mantissa closest to ours.

    Parameters
    ----------
    bounds : ndarray, shape (11, 2)
        Our [min, max] of z1…z11 (the package's order; Table 1 prints max first).

    Returns
    -------
    exponent : ndarray of int, shape (11, 2)
        k minimising |log10(|ours| / (|mantissa| 10^k))|, in [min, max] order;
        0 where our bound is zero.
    factor : ndarray, shape (11, 2)
        ours / (mantissa 10^k): 1 means the digits agree; a negative factor
        means the signs differ; 0 means our bound is zero.
    """
    ours = np.asarray(bounds, float)
    printed = TABLE1_MANTISSAS[:, ::-1]
    scale = np.abs(ours).max(1, keepdims=True)
    zero = np.abs(ours) <= 1e-12 * scale
    safe = np.where(zero, 1.0, np.abs(ours))
    k = np.where(zero, 0, np.round(np.log10(safe / np.abs(printed)))).astype(int)
    factor = np.where(zero, 0.0, ours / (printed * 10.0**k))
    return k, factor
