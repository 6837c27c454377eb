"""Planet load sharing: the load-sharing factor K_gamma of a planetary stage and its time distribution (one place
for the static result, `static.load_sharing`, a run's ``summary.json`` and ``mjdrive loads``, `mjdrive.loads.sharing`).

K_gamma = N max_i F_i / sum_i F_i over the N sun-planet mesh forces of a stage (ISO 6336-1; IEC 61400-4: the
most loaded branch over the mean), on the flank the stage's torque loads in that sample (the sign of the sum).
"""

from __future__ import annotations

import numpy as np

from ..mjcf import CompiledDriveTrain

QUANTILES = (0.5, 0.95, 0.99)


class SharingError(ValueError):
    """Forces or weights that give no load-sharing factor; the message starts with the argument's name."""


def load_sharing_factor(forces) -> np.ndarray:
    """K_gamma (n,) of mesh forces (n, N) (N >= 2 planets); NaN where the forces sum to zero."""
    F = np.asarray(forces, dtype=float)
    if F.ndim != 2 or F.shape[1] < 2:
        raise SharingError(f"forces: need (samples, planets >= 2), got shape {F.shape}")
    total = F.sum(axis=1)
    sense = np.sign(total)
    with np.errstate(invalid="ignore", divide="ignore"):
        k = F.shape[1] * np.max(sense[:, None] * F, axis=1) / np.abs(total)
    return np.where(total != 0, k, np.nan)


def sharing_distribution(values, weights) -> dict[str, float]:
    """Time-weighted summary of K_gamma samples: ``mean``, ``max``, ``p50``, ``p95``, ``p99`` (the smallest
    value with at least that share of the weight at or below it) and ``share_above_1.1`` (of the weight).
    ``values`` and ``weights`` (s each sample stands for, times the run's weight) are flat or lists of arrays."""
    k = np.concatenate([np.ravel(v) for v in values]) if isinstance(values, list) else np.ravel(values)
    w = np.concatenate([np.ravel(v) for v in weights]) if isinstance(weights, list) else np.ravel(weights)
    if k.shape != w.shape:
        raise SharingError(f"weights: {w.shape} do not match the values {k.shape}")
    keep = np.isfinite(k) & (w > 0)
    k, w = k[keep], w[keep]
    if k.size == 0:
        raise SharingError("values: no sample with a load (every sum of the mesh forces is zero)")
    order = np.argsort(k)
    k, w = k[order], w[order]
    cum = np.cumsum(w) / w.sum()
    out = {"mean": float(np.sum(k * w) / w.sum()), "max": float(k[-1])}
    for q in QUANTILES:
        out[f"p{100 * q:g}"] = float(k[min(int(np.searchsorted(cum, q - 1e-12)), k.size - 1)])
    out["share_above_1.1"] = float(w[k > 1.1].sum() / w.sum())
    return out


def sun_planet_meshes(cdt: CompiledDriveTrain) -> dict[str, list[str]]:
    """Planetary stage -> its sun-planet mesh elements in planet order (stages with at least two planets)."""
    out = {}
    for name, st in cdt.stages.items():
        if st.kind != "planetary" or len(st.planets) < 2:
            continue
        sun = st.members.get("sun")
        meshes = [next((m for m, e in cdt.elements.items() if e.kind == "mesh" and set(e.components) == {sun, p}), None)
                  for p in st.planets]
        if all(m is not None for m in meshes):
            out[name] = meshes
    return out


def run_sharing(cdt: CompiledDriveTrain, names: list[str], times: np.ndarray, Y: np.ndarray) -> dict[str, dict]:
    """K_gamma's time distribution per planetary stage over a run (``sharing_distribution``) from its recorded
    sun-planet mesh forces (``mesh/<mesh>/force_N`` of ``names``, the columns of ``Y`` (n, channels) at ``times``),
    each sample weighted by the time it stands for; a stage whose channels are missing or never loaded is left out."""
    col = {n: i for i, n in enumerate(names)}
    t = np.asarray(times, float)
    if len(t) < 2:
        return {}
    w = np.zeros_like(t)
    w[:-1] += 0.5 * np.diff(t)
    w[1:] += 0.5 * np.diff(t)
    out = {}
    for stage, meshes in sun_planet_meshes(cdt).items():
        cols = [col.get(f"mesh/{m}/force_N") for m in meshes]
        if any(c is None for c in cols):
            continue
        try:
            out[stage] = sharing_distribution(load_sharing_factor(np.asarray(Y[:, cols])), w)
        except SharingError:
            continue
    return out
