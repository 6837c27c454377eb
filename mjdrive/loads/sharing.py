"""Planet load sharing over a run: the load-sharing factor K_gamma of each sample and its time distribution.

K_gamma = N max_i F_i / sum_i F_i over the N sun-planet mesh forces of a stage (ISO 6336-1; IEC 61400-4: the
most loaded branch over the mean), on the flank the stage's torque loads in that sample (the sign of the sum).
The formulas are `mjdrive.analysis.sharing`'s (a run's summary.json takes the same); here their errors are the
loads' (`LoadsError`).
"""

from __future__ import annotations

import numpy as np

from ..analysis import sharing as _sharing
from .fatigue import LoadsError

QUANTILES = _sharing.QUANTILES


def load_sharing_factor(forces) -> np.ndarray:
    """K_gamma (n,) of mesh forces (n, N) (N >= 2 planets); NaN where the forces sum to zero."""
    try:
        return _sharing.load_sharing_factor(forces)
    except _sharing.SharingError as e:
        raise LoadsError(str(e)) from None


def sharing_distribution(values, weights) -> dict[str, float]:
    """Time-weighted summary of K_gamma samples (`mjdrive.analysis.sharing.sharing_distribution`): ``mean``,
    ``max``, ``p50``, ``p95``, ``p99`` and ``share_above_1.1``."""
    try:
        return _sharing.sharing_distribution(values, weights)
    except _sharing.SharingError as e:
        raise LoadsError(str(e)) from None
