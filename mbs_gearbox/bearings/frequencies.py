"""Kinematic bearing frequencies (outer ring fixed, pure rolling).

Closed forms (e.g. Harris & Kotzalas, *Rolling Bearing Analysis*, 5th ed., 2007, sec. 8.2;
Randall & Antoni, MSSP 25 (2011) 485-520, eqs. 1-4).

Example
-------
>>> f = pass_frequencies(9, 0.3126, 1.537, 0.0, 1.0)   # SKF 6205 (inches cancel)
>>> round(f["BPFO"], 4)
3.5848
"""

from __future__ import annotations

import numpy as np


def pass_frequencies(Z: int, D: float, d_m: float, alpha: float, f_shaft: float) -> dict[str, float]:
    """Ball-pass, ball-spin and cage frequencies [Hz] for shaft (inner-ring) speed f_shaft [Hz].

    Returns
    -------
    dict
        ``BPFO``, ``BPFI``, ``BSF`` (ball spin about its own axis, once per revolution),
        ``FTF`` (cage).  Many data sets quote the ball defect frequency ``2 * BSF``.
    """
    if Z < 1 or not 0 < D < d_m:
        raise ValueError("need Z >= 1 and 0 < D < d_m")
    g = float(D / d_m * np.cos(alpha))
    return {
        "BPFO": 0.5 * Z * f_shaft * (1 - g),
        "BPFI": 0.5 * Z * f_shaft * (1 + g),
        "BSF": 0.5 * d_m / D * f_shaft * (1 - g**2),
        "FTF": 0.5 * f_shaft * (1 - g),
    }
