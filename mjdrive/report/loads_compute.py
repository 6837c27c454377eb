"""The figures of the loads report over one run or a weighted batch of runs (all from `mjdrive.loads`).

Pooling a batch: run j of duration T_j and weight w_j stands for the share w_j / sum(w) of the pooled
time T = sum(T_j), i.e. its cycles, revolutions and damage count f_j = (w_j / sum w) T / T_j times
(f_j = 1 without weights: the runs as they are). One run: f = 1. Statistics are time-weighted the
same way (`combine_statistics`).
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from ..loads import (
    LIFE_EXPONENTS,
    ChannelStats,
    Cycles,
    LoadDistribution,
    LoadFactors,
    RangeMeanMatrix,
    channel_statistics,
    combine_statistics,
    damage_equivalent_load,
    equivalent_dynamic_load,
    equivalent_load,
    load_distribution,
    load_sharing_factor,
    rainflow_cycles,
    range_mean_matrix,
    rating_life,
    sample_durations,
    sample_revolutions,
    sharing_distribution,
    wohler_exponent,
)
from ..loads.reference_life import ReferenceLife, reference_life_spectrum
from .loads_inputs import RunData
from .loads_items import BearingItem, MissingChannel, TorqueItem, del_families


def run_factors(runs: list[RunData]) -> np.ndarray:
    """f_j (n_runs,) of the module docstring."""
    durations = np.array([r.duration for r in runs])
    weights = [r.ref.weight for r in runs]
    if any(w is None for w in weights):
        return np.ones(len(runs))
    w = np.array(weights, float)
    if w.sum() <= 0.0:
        raise ValueError("weight: the batch rows' weights sum to zero")
    return w / w.sum() * durations.sum() / durations


# ---- statistics -------------------------------------------------------------------------------
@dataclass(frozen=True)
class ChannelSummary:
    """Pooled statistics of one channel and where its largest |value| is (run name, time s)."""

    name: str
    stats: ChannelStats
    abs_max_run: str
    abs_max_time: float


def statistics(runs: list[RunData], names: list[str], derived: list[dict[str, np.ndarray]]) -> list[ChannelSummary]:
    """Summaries of ``names`` (each in every run), ``derived`` (per run: extra channels by name)."""
    weights = None if runs[0].ref.weight is None else [r.ref.weight for r in runs]
    out = []
    for name in names:
        per, best = [], (-1.0, "", 0.0)
        for run, extra in zip(runs, derived):
            x = extra[name] if name in extra else run.channels[name]
            per.append(channel_statistics(run.time, x, name=name))
            i = int(np.argmax(np.abs(x)))
            if abs(x[i]) > best[0]:
                best = (abs(x[i]), run.ref.name, float(run.time[i]))
        out.append(ChannelSummary(name, combine_statistics(per, weights=weights), best[1], best[2]))
    return out


# ---- rainflow and DEL -------------------------------------------------------------------------
@dataclass(frozen=True)
class ChannelFatigue:
    """Pooled rainflow cycles of one channel and its DEL per Wöhler family {family: (m, DEL)}."""

    name: str
    cycles: Cycles
    dels: dict[str, tuple[float, float]]


def fatigue(runs: list[RunData], factors: np.ndarray, names: list[str], derived: list[dict[str, np.ndarray]], *,
            life_types: dict[str, str], wohler: dict[str, float], reference_cycles: float | None,
            reference_frequency_hz: float) -> tuple[list[ChannelFatigue], float]:
    """(rainflow and DELs of every load channel in ``names``, the reference count N_ref used)."""
    total = float(sum(r.duration for r in runs))
    n_ref = reference_cycles if reference_cycles is not None else reference_frequency_hz * total
    out = []
    for name in names:
        families = del_families(name, life_types)
        if not families:
            continue
        parts = [rainflow_cycles(extra[name] if name in extra else run.channels[name], name=name).scaled(f)
                 for run, extra, f in zip(runs, derived, factors)]
        cycles = Cycles.concatenate(parts)
        dels = {}
        for fam in families:
            m = wohler_exponent(fam, table=wohler)
            dels[fam] = (m, damage_equivalent_load(cycles, exponent=m, reference_cycles=n_ref))
        out.append(ChannelFatigue(name, cycles, dels))
    return out, float(n_ref)


def matrix(cycles: Cycles, bins: int):
    """Range x mean matrix of ``cycles`` (`mjdrive.loads.range_mean_matrix`) on ``bins`` x ``bins``; all
    zero on unit edges when there is no cycle (the library needs one to place its edges)."""
    if cycles.ranges.size == 0:
        edges = np.linspace(0.0, 1.0, bins + 1)
        return RangeMeanMatrix(edges, edges, np.zeros((bins, bins)))
    return range_mean_matrix(cycles, range_bins=bins, mean_bins=bins)


# ---- load duration and equivalent torque ------------------------------------------------------
@dataclass(frozen=True)
class TorqueResult:
    """LDD / LRD (pooled, N m bins) and equivalent torques {(p, flank): T_eq N m} of one torque item;
    ``revolutions`` and ``duration`` (s) pooled; ``mean`` torque (time-weighted, N m)."""

    item: TorqueItem
    distribution: LoadDistribution
    equivalent: dict[tuple[float, str], float]
    revolutions: float
    duration: float
    mean: float


def torque_result(item: TorqueItem, runs: list[RunData], factors: np.ndarray, *, exponents, bins: int) -> TorqueResult:
    """The LDD / LRD and T_eq of ``item`` over the runs (MissingChannel if a run lacks a channel)."""
    signals = [item.signals(r) for r in runs]
    top = max(float(np.abs(tq).max()) for tq, _ in signals)
    edges = np.linspace(0.0, top if top > 0.0 else 1.0, bins + 1)
    parts = [load_distribution(r.time, tq, w, bins=edges) for r, (tq, w) in zip(runs, signals)]

    def pooled(attr):
        return sum(f * getattr(p, attr) for f, p in zip(factors, parts))

    dist = LoadDistribution(edges, pooled("time_drive"), pooled("time_coast"), pooled("revolutions_drive"),
                            pooled("revolutions_coast"), float(sum(r.duration for r in runs)))
    tq_all = np.concatenate([tq for tq, _ in signals])
    revs = np.concatenate([f * sample_revolutions(r.time, w) for f, r, (_, w) in zip(factors, runs, signals)])
    masks = {"drive": tq_all >= 0.0, "coast": tq_all < 0.0}
    eq = {(p, flank): equivalent_load(np.abs(tq_all), np.where(mask, revs, 0.0), exponent=p)
          for p in exponents for flank, mask in masks.items()}
    dt_all = np.concatenate([f * sample_durations(r.time) for f, r in zip(factors, runs)])
    return TorqueResult(item, dist, eq, float(revs.sum()), dist.duration, float(np.sum(dt_all * tq_all) / dt_all.sum()))


# ---- bearing life -----------------------------------------------------------------------------
@dataclass(frozen=True)
class BearingResult:
    """ISO 281 L10 of one bearing over the runs: equivalent load P (N), L10 (revolutions, hours at the
    pooled mean speed), pooled Miner ``damage``, ``run_damage`` {run: damage of that run as recorded},
    ``revolutions``, ``mean_speed`` (rad/s), ``exponent`` p, ``notes``."""

    item: BearingItem
    equivalent_load: float
    l10_revolutions: float
    l10_hours: float
    damage: float
    run_damage: dict[str, float]
    revolutions: float
    mean_speed: float
    exponent: float
    max_load: float
    notes: tuple[str, ...] = field(default=())
    reference: ReferenceLife | None = None  # L10r from the element loads (a bearing with a rolling block)


def bearing_result(item: BearingItem, runs: list[RunData], factors: np.ndarray) -> BearingResult:
    """L10 of ``item`` from its load spectrum over the runs (MissingChannel if a run lacks a channel)."""
    life = item.life
    p = LIFE_EXPONENTS[life.type]
    lf = None if life.e is None else LoadFactors(life.e, life.X, life.Y, life.Y_below_e)
    loads, revs, notes, run_damage = [], [], [], {}
    for run, f in zip(runs, factors):
        fr, w, fa, n = item.signals(run)
        notes += [x for x in n if x not in notes]
        P = equivalent_dynamic_load(fr, fa, factors=lf if fa is not None else None)
        rv = sample_revolutions(run.time, w)
        run_damage[run.ref.name] = rating_life(P, rv, dynamic_load_rating=life.dynamic_load_rating_N, exponent=p,
                                               duration=run.duration).damage
        loads.append(P)
        revs.append(f * rv)
    P_all, n_all = np.concatenate(loads), np.concatenate(revs)
    total = float(sum(r.duration for r in runs))
    res = rating_life(P_all, n_all, dynamic_load_rating=life.dynamic_load_rating_N, exponent=p, duration=total)
    if res.revolutions == 0.0:
        notes.append(f"{item.name}: the rings do not turn relative to each other: no rated life")
    return BearingResult(item, res.equivalent_load, res.l10_revolutions, res.l10_hours, res.damage, run_damage,
                         res.revolutions, res.mean_speed, p, float(P_all.max()), tuple(notes),
                         _reference(item, runs, revs))


def _reference(item: BearingItem, runs: list[RunData], revs: list[np.ndarray]) -> ReferenceLife | None:
    """L10r of a bearing with a rolling block over the pooled spectrum (``revs``: each run's revolutions times its
    factor), from its element loads under each recorded load vector."""
    if item.rolling is None:
        return None
    F = np.concatenate([item.element_load_vectors(r) for r in runs])  # the rolling elements' share
    return reference_life_spectrum(item.rolling.geometry(), F, np.concatenate(revs),
                                   dynamic_load_rating=item.life.dynamic_load_rating_N,
                                   rotating=item.life.rotating_ring)


def load_sharing(runs: list[RunData], factors: np.ndarray) -> dict[str, dict[str, float]]:
    """K_gamma's time distribution per planetary stage (`mjdrive.loads.sharing`) of the first run's model, pooled
    over the runs (each sample's duration times its run's factor); a stage whose sun-planet force channels a run
    lacks, or with one planet, is left out."""
    out = {}
    for s in runs[0].model.planetary_stages:
        names = [f"mesh/{s.name}_sun_planet{j + 1}/force_N" for j in range(s.planets.count)]
        if s.planets.count < 2 or not all(n in r.channels for r in runs for n in names):
            continue
        k = [load_sharing_factor(np.column_stack([r.channels[n] for n in names])) for r in runs]
        out[s.name] = sharing_distribution(k, [sample_durations(r.time) * f for r, f in zip(runs, factors)])
    return out


def derived_channels(run: RunData, bearings: list[BearingItem], torques: list[TorqueItem]) -> dict[str, np.ndarray]:
    """Per run: ``bearing/<b>/Fr_N`` (support radial load, before the split by ``count``) and
    ``mesh/<m>/torque_Nm`` (the torque on gear A) where their channels exist."""
    out = {}
    for b in bearings:
        fx, fy = run.channels.get(b.channel("Fx_N")), run.channels.get(b.channel("Fy_N"))
        if fx is not None or fy is not None:
            zero = np.zeros_like(run.time)
            out[b.channel("Fr_N")] = np.hypot(zero if fx is None else fx, zero if fy is None else fy)
    for t in torques:
        if t.kind == "mesh" and t.channel in run.channels:
            out[f"mesh/{t.name}/torque_Nm"] = run.channels[t.channel] * t.scale
    return out


__all__ = ["BearingResult", "ChannelFatigue", "ChannelSummary", "MissingChannel", "TorqueResult", "bearing_result",
           "derived_channels", "fatigue", "matrix", "run_factors", "statistics", "torque_result"]
