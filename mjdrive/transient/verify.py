"""Shadow windows: the a-posteriori check of a finished run against MuJoCo's own converged stepping.

After the time loop, at chosen output samples (``ShadowVerifier.samples``: the start of the run, the onset of every
large load change detected from the case's loads, the end of the run, and evenly spaced ones as far as the CPU budget
allows), MuJoCo's RK4
below the stiffest mode's step limit (as the response probe's reference: a quarter of the run's step or
omega h = 2 at the stiffest mode, whichever is smaller, a divisor of the output interval) restarts from the run's
own state there (positions and velocities of the sample; the run's rigid ties; the turning coefficients refreshed
at every step, at the step's midpoint pose, ``probes.midpoint_refresh``) under the
same loads, for ``window_length`` (10 periods of the band edge, at least 20 ms and 60 output samples: what the
low-pass's ends leave judged). The run's mesh and bearing force channels over the window are compared with the
shadow's by the element-scaled in-band error (``probes.element_error``), each element scaled by its largest in-band
force swing (peak to peak, ``probes.swing``) over the whole run, known once every window is stepped (``run_swings``):
the run's output samples are point samples, and where they alias (an out-of-band ring folded into the band: the
flexible pinion at 1500 rpm, 1 kHz output, mesh 15.7 N on the samples against 3.32 N in band) their swing is not the
in-band one; the windows take the larger of two lower bounds of it, the shadow's in-band range over the windows and
the samples' swing less twice what the windows see them fold in (run.json ``verification.element_swings_N``).

Both sides are low-passed at a rate that resolves the model, then compared: the shadow's channels at every RK4 step
(above twice the stiffest mode's frequency), the run's at every one of its own steps, the run's scheme and equations
stepped again from the run's state at the window's first sample (``replay``; at the run's samples it is the run, and
what it is not, ``Window.replay_error``, is added to the window's error). At the output's rate the modes above the band
fold into it: the 600 s fatigue case (250 Hz output, 100 Hz band) rings a 710 Hz mode of ring2_bolts at the start
(300 N against an in-band swing of 59 N over the first 0.5 s), which at 250 Hz lands at 40 Hz, and the Gauss rule at
8e-4 s (omega h = 3.6 there) gets its phase wrong: the start window read 0.32 there on the samples, 2.6e-3 at the
steps (docs/transient.md). A long window whose two sides run at one rate (a converged run's own windows: RK4 at
half its step kept at every other step) is not held at every step beyond 16 MB of channels: both sides stream into
``probes.Decimated``, which keeps them at 160x the band edge or more after one causal anti-alias filter (its in-band
delay taken off), so that its memory stays bounded whatever its length; other windows keep every step, as before
(``probes.held_decimated``: sides at different rates are not decimated). Beside that, each window compares the run's
output samples with its shadow's at the same instants, both low-passed at the band edge on the output grid
(``Window.output_error``): what comparing the output files with MuJoCo's reads, the folded modes included; stated
apart, not enforced, and warned about where it exceeds the in-band error by ``FOLD_WARN_RATIO``
(``Verification.folding``).

A shadow window measures the error the run makes *inside* the window (both start from the run's state), not the
drift a lightly damped mode accumulates over the run: that is bounded a priori by the step choice
(``stepping.accumulated_phase``) and added to every window (``Verification.accumulated``), so the stated error covers
it; ``Verification.record`` also reports the largest window error per second.

That bound is the bulk's: it does not cover a run with gear excitation (excited meshes, dead bands:
``loop.ex``), where contact losses and regains and the parametric forcing of the mesh stiffness amplify small
errors (the excited NREL 5 MW grid fault on ``linear-local`` at 1.28e-5 s: windows of 50 ms at most 8.9e-3, the run
against RK4 over its whole length 1.86e-2, growing from 0.005 after the fault to 0.019 after the high-speed mesh's
bounces; MuJoCo's RK4 at 1.25e-5 s against itself at 1.6e-6 s: 4.4e-4 before the bounces, 3.5e-3 after;
``benchmarks/excitation_cost.py``, ``benchmarks/excitation_drift.py``). There every
window lasts the in-band modes' memory (``memory_s``: ``stepping.accumulated_phase``'s, capped by the run's length):
the drift after the start and after each load change is inside a window, not beside it (``long_window``).

A run that is MuJoCo's converged stepping itself (``stepping.WholeProcess``: RK4 at the windows' step, verified by
construction) has no reference of its own: its windows (``ShadowVerifier(..., self_check=True)``, placed as above)
step MuJoCo's RK4 at half the run's step (``check_step``) from the run's state and compare it with the run replayed at
its own step; the difference d bounds the run's step error e(h) = |x_h - x| by the triangle inequality,
e(h) <= d + e(h/2), and e(h/2) <= e(h) / 2^p at an order p >= 1: e(h) <= d 2^p / (2^p - 1) <= 2 d
(``SELF_CHECK_FACTOR``). Not RK4's 16/15 (p = 4): through the dead bands' kinks RK4 converges slower (the excited
NREL grid fault: 8.2e-3 at 1.389e-5 s and 9.2e-4 at 6.579e-6 s against RK4 at a quarter step, p ~ 2.9).
"""

from __future__ import annotations

import time
from dataclasses import dataclass, field, replace

import mujoco
import numpy as np

from .block import BlockRecorder
from .loop import BLOCK_STEPS, block_accelerations, block_buffer
from ..mjcf.nonlinear_bearings import bearing_laws
from .core import MujocoStepper
from .probes import (Decimated, element_scaled, force_elements, held_decimated, inband_pair, lowpass,
                     midpoint_refresh, model_state, set_method, swing)
from .schemes import RunContext, RunError, reference

CPU_SHARE = 0.2  # the verification's CPU target as a share of the run's (its loop)
MAX_EVENTS = 3  # load changes verified (the largest)
MAX_INTERVAL_WINDOWS = 20  # evenly spaced windows at most, when the budget allows
EVENT_THRESHOLD = 0.1  # a load change: its rate above this fraction of the run's largest
MAX_CHANGE_WINDOWS = 10  # a load change's window spans the change, at most this many window lengths of it
# the largest load change's window lasts the in-band modes' memory after it (``mandatory_windows``), at most this long
# (simulated s: the CPU budget; on NREL 5 MW at 100 Hz RK4 steps about 11 CPU-s per simulated second)
MEMORY_WINDOW_MAX_S = 1.0
# a run that is MuJoCo's converged stepping: its windows' difference to RK4 at half its step, times 2^p / (2^p - 1) at
# p = 1, bounds its step error for any order of convergence p >= 1 (module docstring)
SELF_CHECK_FACTOR = 2.0
# the output samples' figure (``Window.output_error``) warned about above this multiple of the stated error
FOLD_WARN_RATIO = 1.5
SHADOW_CHUNK_STEPS = 4000  # RK4 steps of a window whose states are held at once (their channels streamed on)


@dataclass(frozen=True)
class Window:
    start_s: float
    length_s: float
    why: str  # "start", "load change", "end", "interval" ("start + load change": one window, as long as the change)
    error: float
    worst_channel: str
    cpu_s: float
    start_error: float = 0.0  # at the first sample (same state): the run's force channels against MuJoCo's, unfiltered
    # the run's side stepped again from its sample (``replay``) against the run's own samples, unfiltered: in ``error``
    replay_error: float = 0.0
    # a run that is MuJoCo's converged stepping (``ShadowVerifier.self_check``): the in-band difference to RK4 at half
    # its step, of which ``error`` is ``SELF_CHECK_FACTOR`` times (plus ``replay_error``); None: a reference window
    difference: float | None = None
    # the run's output samples against the shadow's at the same instants, both low-passed at the band edge on the
    # output grid: what comparing the output files with MuJoCo's would read, out-of-band modes folded in (reported)
    output_error: float = float("nan")
    # the window's deviations per force channel before the run's swings scale them (``ShadowVerifier.verify``)
    sides: "Sides | None" = field(default=None, repr=False, compare=False)

    def record(self) -> dict:
        out = {"start_s": self.start_s, "length_s": self.length_s, "why": self.why, "error": self.error,
               "worst_channel": self.worst_channel, "cpu_s": self.cpu_s, "start_error": self.start_error,
               "replay_error": self.replay_error,
               "output_samples_error": self.output_error if np.isfinite(self.output_error) else None}
        if self.difference is not None:
            out["difference_to_half_step"] = self.difference
        return out


@dataclass
class Verification:
    enabled: bool
    bound: float
    enforced: bool = True  # False on a model without any damper: reported only
    reference: str = ""
    windows: list[Window] = field(default_factory=list)
    cpu_s: float = 0.0
    run_cpu_s: float = 0.0
    note: str = ""
    why_not_enforced: str = ""
    # the a-priori drift the windows cannot see (they restart from the run's state): the in-band modes' phase error over
    # their memory (``stepping.accumulated_phase``, the step choice's ``phase_error_over_memory``), added to every window
    accumulated: float = 0.0
    # the run is MuJoCo's converged stepping itself (``stepping.WholeProcess``): no reference beyond it; its windows
    # measure its own step error against RK4 at half its step (``ShadowVerifier.self_check``); why the choice took it
    by_construction: str = ""
    choice: str = ""  # why the step choice took this scheme over MuJoCo's converged stepping (the whole process)
    # {element: {"in_band", "output_samples", "windows", "aliased"}} the swings that scale the windows (``run_swings``)
    swings: dict = field(default_factory=dict)

    @property
    def error(self) -> float | None:
        """The stated error: the largest window's plus the accumulated drift (None: no window)."""
        e = max((w.error for w in self.windows), default=None)
        return None if e is None else e + self.accumulated

    @property
    def output_error(self) -> float | None:
        """The largest window's ``output_error`` plus the accumulated drift (None: no window judged one)."""
        e = [w.output_error for w in self.windows if np.isfinite(w.output_error)]
        return max(e) + self.accumulated if e else None

    def folding(self) -> str:
        """A warning when the output samples read more than the stated error (``Window.output_error``), else ""."""
        e, o = self.error, self.output_error
        if e is None or o is None or not o > FOLD_WARN_RATIO * e:
            return ""
        w = max((w for w in self.windows if np.isfinite(w.output_error)), key=lambda w: w.output_error)
        return (f"the output samples fold modes above the band into it: compared sample by sample with MuJoCo's "
                f"converged stepping (both low-passed at the band edge) they read {o:.3g} of an element's swing "
                f"(window at {w.start_s:.4g} s), more than the in-band error stated, {e:.3g}, which is judged at rates "
                f"that resolve the modes; raise output_rate_hz to compare the output files in band")

    @property
    def failed(self) -> Window | None:
        if not self.enforced:
            return None
        bad = [w for w in self.windows if not w.error + self.accumulated <= self.bound]
        return max(bad, key=lambda w: w.error) if bad else None

    @property
    def share(self) -> float:
        return self.cpu_s / self.run_cpu_s if self.run_cpu_s > 0 else float("inf")

    def record(self) -> dict:
        out = {"enabled": self.enabled, "bound": self.bound, "enforced": self.enforced, "note": self.note}
        if self.choice:
            out["choice"] = self.choice
        if not self.enforced:
            out["not_enforced_because"] = self.why_not_enforced
        if self.by_construction:
            out.update(by_construction=self.by_construction, self_check_factor=SELF_CHECK_FACTOR)
        if not self.enabled:
            return out
        e = self.error
        rate = max((w.error / w.length_s for w in self.windows), default=None)
        out.update(reference=self.reference, max_error=e, max_window_error=None if e is None else e - self.accumulated,
                   accumulated_phase_error=self.accumulated, error_per_s=rate, cpu_s=self.cpu_s,
                   run_cpu_s=self.run_cpu_s, cpu_share=self.share, cpu_share_target=CPU_SHARE,
                   output_samples_error=self.output_error, windows=[w.record() for w in self.windows],
                   element_swings_N=self.swings)
        return out

    def summary(self) -> str:
        if not self.enabled or not self.windows:
            return f"verification: none ({self.note})" if self.note else "verification: none"
        bound = f"bound {self.bound:g}" if self.enforced else f"bound {self.bound:g} not enforced: {self.why_not_enforced}"
        drift = f" + {self.accumulated:.3g} accumulated phase" if self.accumulated else ""
        if self.by_construction:
            return (f"verification: MuJoCo's converged stepping, its own step error measured by {len(self.windows)} "
                    f"window(s) against {self.reference}: {SELF_CHECK_FACTOR:g} x the largest element-scaled in-band "
                    f"difference = {self.error - self.accumulated:.3g}{drift} ({bound}); {self.cpu_s:.3g} CPU-s = "
                    f"{100 * self.share:.3g} % of the run's {self.run_cpu_s:.3g} CPU-s (target {100 * CPU_SHARE:g} %); "
                    f"{self.by_construction}")
        return (f"verification: {len(self.windows)} shadow window(s) against {self.reference}, largest element-scaled "
                f"in-band error {self.error - self.accumulated:.3g}{drift} ({bound}); {self.cpu_s:.3g} CPU-s = {100 * self.share:.3g} % of "
                f"the run's {self.run_cpu_s:.3g} CPU-s (target {100 * CPU_SHARE:g} %)"
                + (f"; chosen over MuJoCo's converged stepping: {self.choice}" if self.choice else ""))


def window_length(bandwidth_hz: float, output_rate_hz: float, duration: float) -> float:
    """A shadow window's length: 10 periods of the band edge, at least 20 ms and 60 output samples, at most the run."""
    return min(max(10.0 / bandwidth_hz, 0.02, 60.0 / output_rate_hz), duration)


def load_changes(loads, duration: float, length: float, n: int = 20001) -> list[tuple[float, float]]:
    """(onset, end) in s of the large load changes of ``loads(t)`` (k,) -> (k, nv): where the rate of change (summed
    over DOFs, on ``n`` instants) rises above ``EVENT_THRESHOLD`` of its largest until its last crossing back, crossings
    less than ``length`` apart one change, the ``MAX_EVENTS`` with the largest peaks; none for loads that do not
    change. In time order (``load_changes_by_size``: the largest first)."""
    return sorted(load_changes_by_size(loads, duration, length, n))


def load_changes_by_size(loads, duration: float, length: float, n: int = 20001) -> list[tuple[float, float]]:
    """``load_changes``, the largest peak rate first."""
    t = np.linspace(0.0, duration, n)
    rate = np.abs(np.diff(loads(t), axis=0)).sum(axis=1)
    top = float(rate.max()) if len(rate) else 0.0
    if not top > 1e-12:
        return []
    above = np.flatnonzero(rate > EVENT_THRESHOLD * top)
    # one event per cluster of fast changes (an oscillating fault crosses the threshold every half period)
    gap = max(1, int(np.ceil(length / (t[1] - t[0]))))
    peaks, first = [], 0
    for i in range(1, len(above) + 1):
        if i == len(above) or above[i] - above[i - 1] > gap:
            run = above[first:i]
            peaks.append((float(rate[run].max()), float(t[run[0]]), float(t[run[-1] + 1])))
            first = i
    chosen: list[tuple[float, float]] = []
    for _, t0, t1 in sorted(peaks, reverse=True):
        if all(abs(t0 - c) >= length for c, _ in chosen):
            chosen.append((t0, t1))
        if len(chosen) == MAX_EVENTS:
            break
    return chosen


def load_events(loads, duration: float, length: float, n: int = 20001) -> list[float]:
    """The onsets (s) of the large load changes of ``loads`` (``load_changes``)."""
    return [t0 for t0, _ in load_changes(loads, duration, length, n)]


def onset_lead(bandwidth_hz: float, output_rate_hz: float) -> float:
    """How long before a load change's onset its window starts at least (``mandatory_windows``): the low-pass's end
    that a window leaves unjudged (its first 2 / band, ``probes.element_error``) and a sample. With a tenth of a window
    alone the seed grid fault at a 300 Hz band (windows of 33.5 ms) began judging 3.3 ms after the fault's onset, where
    the trapezoidal followed map at 5e-4 s differs most from RK4 (2.4e-3 of pinion_bearings' swing, at 0.5 s), and
    stated 4.5e-4."""
    return 2.0 / bandwidth_hz + 1.0 / output_rate_hz


def mandatory_windows(loads, reached_s: float, output_rate_hz: float, length_s: float,
                      k_last: int | None = None, memory_s: float = 0.0,
                      lead_s: float = 0.0) -> list[tuple[int, str, int]]:
    """The windows every verified run takes, (first sample, why, samples): the start (a load change: the loads
    applied to the starting state; the regression's flexible pinion at 1500 rpm missed its start transient by 69x a
    bearing's band while no window looked there), the large load changes of ``loads`` (``load_changes``: from before
    each onset to a window after its end, at most ``MAX_CHANGE_WINDOWS`` windows long), the end
    (``k_last``: the run's last sample, default ``reached_s`` at ``output_rate_hz``); ``length_s`` each, except the
    load changes. A window restarts from the run's state, so it sees the error made inside it only: a change longer
    than a window (a 5 Hz fault of 2 periods, 0.4 s, on NREL at 100 Hz: its 0.1 s window read 6.5e-4, the end's 1.05e-3,
    while the run drifted to 2.4e-3 against RK4 by the fault's end, ``benchmarks.contract_audit long``) must lie inside
    one. A load change within a window length of another is the same change (it is verified even when the start
    window lies just before it: a change at 0.02 s after a start window of 0.02 s was once skipped; a change whose window
    lies inside one already taken is not taken again); a sample already
    taken is not taken twice (the longer window kept: a change that outlasts a short run moves its window back to
    the start's). A change's window starts ``lead_s`` (``onset_lead``) before its onset where that is more than a tenth of
    a window. The largest change's window lasts ``memory_s`` (the frozen linear map's: ``linear_bulk`` without ``speed_terms``, ``change_memory``) after
    the change's end (the in-band modes' memory,
    ``stepping.accumulated_phase``'s ``phase_memory_s``), at most ``MEMORY_WINDOW_MAX_S``, ending by the run's end: a
    drift of the equations that outlasts a short window (the 1.5 kHz NREL grid fault of ``benchmarks.contract_audit
    b1500_long``: its load change's window of 0.147 s read 2.8e-4 while the run drifted to 1.3e-3 against RK4 by
    0.45 s) lies inside it. ``ShadowVerifier.verify`` steps them and the step choice predicts their cost from them
    (``stepping.whole_process``)."""
    fs = output_rate_hz
    k_last = int(round(reached_s * fs)) if k_last is None else k_last
    n = int(round(length_s * fs))
    out = [(0, "start", n)]
    changes = load_changes_by_size(loads, reached_s, length_s)
    before = max(0.1 * length_s, lead_s)
    for te, tend in sorted(changes):
        nk = min(int(round((min(tend - te, MAX_CHANGE_WINDOWS * length_s) + before + length_s) * fs)), k_last)
        nk = max(n, nk)
        k = min(int(round(max(0.0, te - before) * fs)), max(k_last - nk, 0))
        if (te, tend) == changes[0] and memory_s > 0:  # the largest: over the modes' memory after it
            k_mem = int(round((min(tend, te + MAX_CHANGE_WINDOWS * length_s) + min(memory_s, MEMORY_WINDOW_MAX_S)) * fs))
            nk = max(nk, min(k_mem, k_last) - k)
        out.append((k, "load change", nk))
    out.append((max(k_last - n, 0), "end", n))
    taken: list[tuple[int, str, int]] = []
    for k, why, nk in out:
        # a change whose window lies inside one taken (not merely near one: a second change near the run's end, its
        # window moved back to end there, lost it to an earlier change's that ended before it began)
        if why == "load change" and any(j <= k and k + nk <= j + nj for j, _, nj in taken):
            continue
        same = [i for i, (j, _, _) in enumerate(taken) if j == k]
        if same:  # one window from that sample, as long as the longer (a change that outlasts a short run)
            j, w, nj = taken[same[0]]
            taken[same[0]] = (j, w if nj >= nk else f"{w} + {why}", max(nj, nk))
            continue
        taken.append((k, why, nk))
    return taken


def change_memory(scheme, long: bool, memory_s: float) -> float:
    """The memory the largest load change's window lasts after it (``mandatory_windows``) for a run of ``scheme``
    (``long``: a run with gear excitation, ``long_window``; ``memory_s``: its probe's ``phase_memory_s``). Linearised
    equations (a scheme with ``linear_bulk``) whose velocity terms are the start speed's (the frozen map: no
    ``speed_terms``) drift from MuJoCo's after a speed change by a residual no smaller step refines: ``memory_s``. The
    followed maps take that change (``angle_follow.SpinSpeedTerms``: the velocity terms at the speed reached and the
    spins' accelerations through dM/dq): ``benchmarks.contract_audit b1500_long`` drifted to 1.3e-3 at any step before
    the acceleration entries, at most 3.1e-5 (Gauss) and 5.4e-5 (trapezoidal) per 0.1 s after the fault with them, and the audit of all 14 variants passes without the
    memory window (docs/transient.md): 0, as for a scheme stepping MuJoCo's own equations (the core, MuJoCo's
    integrators, the converged stepping), whose step error's drift over the memory the accumulated-phase bound covers a
    priori (the short windows; on a gear run every window lasts the memory anyway, ``ShadowVerifier.n_long``:
    ``memory_s`` kept for it)."""
    linearised = getattr(scheme, "linear_bulk", False) and not getattr(scheme, "speed_terms", False)
    return memory_s if long or linearised else 0.0


def check_step(h_run: float) -> float:
    """The step of the windows of a run that is MuJoCo's converged stepping (``ShadowVerifier.self_check``): half its
    own (a divisor of the output interval, as the run's)."""
    return h_run / 2


def reference_step(h_run: float, output_interval: float, stiffest_hz: float) -> float:
    """RK4's step: a quarter of the run's or omega h = 2 at the stiffest mode, the smaller, a divisor of the interval."""
    h = min(h_run / 4, 2.0 / (2 * np.pi * stiffest_hz)) if stiffest_hz > 0 else h_run / 4
    return output_interval / int(np.ceil(output_interval / h - 1e-9))


def kept_every(self_check: bool, sub: int) -> int:
    """A shadow's RK4 steps per kept channel sample: every other for a run's own check (RK4 at half its step: the
    run's grid, ``ShadowVerifier._shadow``), else every one."""
    return 2 if self_check and sub % 2 == 0 else 1


class ShadowVerifier:
    """The shadow windows of a finished run (``loop``: its ``TimeLoop`` with the samples 0..``k_done``)."""

    def __init__(self, loop, k_done: int, *, stiffest_hz: float, bound: float, memory_s: float = 0.0,
                 self_check: bool = False):
        """``memory_s``: the in-band modes' memory (``stepping.accumulated_phase``'s ``phase_memory_s``), the length
        of every window of a run with gear excitation (module docstring; at least ``window_length``, at most the
        run), and of the largest load change's after it (``mandatory_windows``). ``self_check``: the run is MuJoCo's converged stepping (RK4, ``StepChoice.reference_run``): its windows
        step RK4 at half its step (``check_step``) and state ``SELF_CHECK_FACTOR`` times the difference."""
        self.loop, self.k_done, self.bound, self.self_check = loop, k_done, bound, self_check
        m = loop.m
        # an undamped mode's error grows with time at any step: reported, not enforced (``stepping.Prover.damped``).
        # Excited meshes and dead bands (``loop.ex``) are enforced like the rest: their shadow steps MuJoCo with the
        # run's dead bands put back (``window``: the 0.66 these windows once read was the bands missing there)
        self.why_not_enforced = ("" if np.any(m.tendon_damping) or np.any(m.dof_damping) else "no damper in the model")
        self.enforced = not self.why_not_enforced
        case = loop.case
        self.fs = case.output_rate_hz
        self.band = loop.p.step.bandwidth_hz
        self.h = check_step(loop.h) if self_check else reference_step(loop.h, 1.0 / self.fs, stiffest_hz)
        self.sub = int(round((1.0 / self.fs) / self.h))
        names = loop.rec.names
        groups = force_elements(names)
        self.cols = sorted(c for cs in groups.values() for c in cs)
        self.names = [names[c] for c in self.cols]
        # the force channels alone, evaluated on both sides of every window (the run's other channels are not judged)
        self.recorder = BlockRecorder(loop.cdt, loop.rec.subset(self.cols), loop.ex)
        reached, self.memory_s = loop.times[k_done], memory_s
        self.length = window_length(self.band, self.fs, reached)
        self.n = int(round(self.length * self.fs))
        # a run with gear excitation: windows over the memory (module docstring); otherwise ``self.n``
        self.n_long = self.n
        if long_window(loop.ex):
            self.n_long = int(min(max(self.n, round(memory_s * self.fs)), k_done))
        # the run's force channels low-passed at the band edge on its output samples: where those alias (an
        # out-of-band ring folded into the band) their swing is not the in-band one, so the windows' swings take it
        # only as far as the windows show it honest (``run_swings``); the largest force of the run (an element swinging
        # below ZERO_SWING of it is a numerical zero)
        run_forces = np.asarray(loop.Y[:k_done + 1][:, self.cols])
        self.level = float(np.nanmax(np.abs(run_forces), initial=0.0)) if run_forces.size else 0.0
        self.out_lp = lowpass(run_forces, self.fs, self.band)
        self.swings: dict[str, float] = {}  # the elements' in-band swings, once ``verify`` has stepped every window

    def samples(self) -> list[tuple[int, str, int]]:
        """The mandatory windows, (first sample, why, samples) (``mandatory_windows``: the start, the load changes over
        their length, the end); a run with gear excitation's long windows (``n_long``) end by the run's end as the
        short ones do. ``verify`` adds evenly spaced ones while the budget lasts."""
        lp = self.loop
        out = mandatory_windows(lp.loads, lp.times[self.k_done], self.fs, self.length, self.k_done,
                                memory_s=self.memory_s, lead_s=onset_lead(self.band, self.fs))
        if self.n_long > self.n:
            out = [(min(k, max(self.k_done - max(nk, self.n_long), 0)), why, max(nk, self.n_long))
                   for k, why, nk in out]
        return out

    def verify(self, run_cpu_s: float, accumulated: float = 0.0) -> Verification:
        """The windows (``samples``, then evenly spaced ones within the budget); ``accumulated``: the a-priori drift
        added to each (``Verification.accumulated``)."""
        ref = f"rk4 at {self.h:.4g} s" + (" (half the run's step)" if self.self_check else "")
        v = Verification(True, self.bound, self.enforced, ref, run_cpu_s=run_cpu_s,
                         why_not_enforced=self.why_not_enforced, accumulated=accumulated,
                         note=f"windows of {self.length:.4g} s (a load change's over it"
                              + (f", the largest's and the modes' memory after it, "
                                 f"{min(self.memory_s, MEMORY_WINDOW_MAX_S):.3g} s, by the run's end" if self.memory_s else "")
                              + f"): the load changes, the end, then evenly spaced ones within {100 * CPU_SHARE:g} % of "
                                "the run's CPU")
        if self.n_long > self.n:
            v.note = (f"windows of {self.n_long / self.fs:.4g} s (the in-band modes' memory, capped by the run: a run "
                      f"with gear excitation, whose drift the accumulated-phase bound does not cover) from the start, "
                      f"the load changes and the end, where not inside another")
        if self.self_check:
            v.note = (f"the run is MuJoCo's converged stepping: its step error, {SELF_CHECK_FACTOR:g} x its in-band "
                      f"difference to RK4 at half its step over each window; " + v.note)
        if self.n < 2 or not self.names:
            v.note = "nothing to verify (no force channel, or a run shorter than two samples)"
            return v
        taken: list[tuple[int, int]] = []
        for k, why, n in self.samples():
            # already inside a window (a long load change's; the long windows of a run with gear excitation: over its
            # memory, often the run)
            if any(j <= k and k + min(n, self.k_done - k) <= j + nj for j, nj in taken):
                continue
            v.windows.append(self.window(k, why, n))
            taken.append((k, n))
        # an interval window at the windows' largest cost per second (not the 600 s case's memory window's 14.9 CPU-s)
        per = self.length * max(w.cpu_s / max(w.length_s, 1e-12) for w in v.windows)
        spare = CPU_SHARE * run_cpu_s - sum(w.cpu_s for w in v.windows)
        n_more = int(min(MAX_INTERVAL_WINDOWS, max(0.0, spare) // per)) if per > 0 else 0
        span = max(self.k_done - self.n, 0)
        for i in range(n_more):
            k = int(round((i + 0.5) * span / n_more))
            if any(abs(k - j) < self.n for j, _ in taken) or any(j <= k < j + nj for j, nj in taken):
                continue
            v.windows.append(self.window(k, "interval"))
            taken.append((k, self.n))
        v.windows.sort(key=lambda w: w.start_s)
        v.cpu_s = sum(w.cpu_s for w in v.windows)
        S, v.swings = run_swings(output_swings(self.out_lp, self.loop.times[:self.k_done + 1], self.band),
                                 [w.sides for w in v.windows], self.names)
        self.swings = {e: d["in_band"] for e, d in v.swings.items()}
        v.windows = [scaled_window(w, self.names, S, self.level, self.self_check) for w in v.windows]
        return v

    def window(self, k0: int, why: str, n: int | None = None) -> Window:
        """The shadow from sample ``k0`` over ``n`` samples (default ``self.n``), compared with the run's, both sides
        at a rate that resolves the model's modes before the band's low-pass (``_compare``: no aliasing)."""
        cpu0 = time.process_time()
        lp = self.loop
        n = min(self.n if n is None else n, self.k_done - k0)
        # both sides decimated, or neither (``probes.held_decimated``): a long window's memory stays bounded
        run_rate = 1.0 / lp.h if lp.sub > 1 else self.fs
        keep = kept_every(self.self_check, self.sub)
        decimate = held_decimated(n * max(self.sub, lp.sub) + 1, len(self.cols),
                                  (1.0 / (keep * self.h), run_rate), self.band)
        t_ref, Y_ref, Y_pts = self._shadow(k0, n, decimate)
        t_run, Y_run, replayed = self._run_side(k0, n, decimate)
        Y = np.asarray(lp.Y[k0:k0 + n + 1])[:, self.cols]
        t_out = lp.times[k0:k0 + n + 1]
        sides = window_sides(t_run, Y_run, t_ref, Y_ref, self.band, t_out, self.out_lp[k0:k0 + n + 1])
        if np.all(np.isfinite(Y_pts)) and np.all(np.isfinite(Y)):  # the output files' view (``Window.output_error``)
            _, a, b = inband_pair(t_out, Y, t_out, Y_pts, self.band)
            sides = replace(sides, out=np.abs(a - b).max(axis=0))
        # the replay is the run's own scheme from the run's state: at the run's samples it must be the run; what it
        # is not (round-off, a refresh's timing) is added to the window's error, unfiltered (``replay_gap``)
        gap = replay_gap(Y, replayed) if replayed is not Y else np.zeros(len(self.cols))
        sides = replace(sides, start=np.abs(Y[0] - Y_ref[0]), gap=gap)
        # its error once the swings are known (``verify``: ``scaled_window``)
        return Window(float(lp.times[k0]), float(lp.times[k0 + n] - lp.times[k0]), why, float("nan"), "",
                      time.process_time() - cpu0, sides=sides)

    def _shadow(self, k0: int, n: int, decimate: bool = False) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """(t, force channels, the channels at the run's n + 1 output instants) of MuJoCo's RK4 from the run's state at
        sample ``k0`` over ``n`` samples, every RK4 step's channels (its rate is above twice the stiffest mode's
        frequency: ``reference_step``) streamed into ``Decimated``."""
        lp = self.loop
        cdt, m = lp.cdt, lp.m
        d = mujoco.MjData(m)
        scheme = reference()
        refresh = None
        ex = lp.ex
        brec = self.recorder
        # the channels at every RK4 step, or of a run's own check at every other (the run's step grid: its rate is the
        # run's, above twice the stiffest mode's frequency as there; half the channel evaluations)
        keep = kept_every(self.self_check, self.sub)
        dec = Decimated(1.0 / (keep * self.h), self.band, float(lp.times[k0]), decimate=decimate)
        with model_state(m), bearing_laws(cdt):  # the rolling bearings' laws, as in the run
            set_method(m, self.h, scheme, ties_like=(lp.h, lp.p.step.scheme))  # the run's model: its ties
            d.qpos[:], d.qvel[:] = lp.Q[k0], lp.V[k0]
            # the turning coefficients refreshed at every step, at the step's midpoint pose (second order in the turning):
            # the reference must not lag. An interval of REFRESH_ANGLE_RAD of carrier angle (the loop's rule, which the
            # loop caps at ``refresh_every`` steps) is hundreds of steps where a carrier turns slowly (88 at the end of
            # the free-rotor grid loss, where the rotor stops), and the coefficients held over it shift the planets'
            # shares of the load by the angle they lag: 0.0163 of ring2_bolts' swing there, at any step (issue 26's
            # acceptance case)
            every = 1
            if lp.rotating:
                refresh = midpoint_refresh(cdt, self.h)
                refresh(d)
            if ex is not None:  # the dead bands, which the run's end took out of the model (``restore``)
                ex.install()
            before = ex.hook(0.5 * self.h, self.h) if ex is not None and len(ex) else None
            stepper = MujocoStepper(m, d, self.h, refresh=refresh, before_step=before)
            t0 = lp.times[k0]
            sub = self.sub
            chunk = max(1, SHADOW_CHUNK_STEPS // sub)  # output intervals whose states are held at once
            q, vv = np.empty((chunk * sub + 1, m.nv)), np.empty((chunk * sub + 1, m.nv))
            q[0], vv[0] = d.qpos, d.qvel
            at_out = np.full((n + 1, len(self.cols)), np.nan)
            try:
                for i0 in range(0, n, chunk):
                    nb = min(chunk, n - i0)
                    U = lp.loads(t0 + (i0 * sub + np.arange(nb * sub) + 0.5) * self.h)
                    stepper.run(q[:nb * sub + 1], vv[:nb * sub + 1], U, refresh_every=every, torque=lp.torque)
                    if not np.isfinite(vv[:nb * sub + 1]).all():
                        return np.array([t0]), np.full((1, len(self.cols)), np.nan), at_out
                    Qc, Vc = q[:nb * sub + 1:keep], vv[:nb * sub + 1:keep]
                    Yc = brec.values(Qc, Vc, np.zeros_like(Vc))
                    dec.push(Yc if i0 == 0 else Yc[1:])  # a chunk's first state is the last one's end
                    at_out[i0:i0 + nb + 1] = Yc[::sub // keep]  # the output instants: every sub-th RK4 step
                    q[0], vv[0] = q[nb * sub], vv[nb * sub]
            finally:
                if ex is not None:
                    ex.restore()
        return (*dec.result(), at_out)

    def _run_side(self, k0: int, n: int, decimate: bool = False) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """(t, force channels, the same at the run's samples) of the run over the window: its own scheme stepped again
        from its state at ``k0``, every step's channels into ``Decimated`` (``replay``), where its step is shorter than
        the output interval; else the run's samples themselves (their rate is the step's)."""
        lp = self.loop
        Y = np.asarray(lp.Y[k0:k0 + n + 1])[:, self.cols]
        if lp.sub <= 1:
            if not decimate:
                return lp.times[k0:k0 + n + 1], Y, Y
            dec = Decimated(self.fs, self.band, float(lp.times[k0]))  # through the reference's filter
            dec.push(Y)
            return (*dec.result(), Y)
        return replay(lp, k0, n, self.cols, self.band, decimate, self.recorder)


@dataclass(frozen=True)
class Sides:
    """A shadow window's deviations per force channel (columns ``ShadowVerifier.cols``), kept until every window is
    stepped and the run's in-band swings that scale them are known (``run_swings``, ``scaled_window``)."""
    dev: np.ndarray  # in band: max |run - shadow| (both low-passed at their resolving rates, ``probes.inband_pair``)
    hi: np.ndarray  # the shadow's in-band extremes over the window
    lo: np.ndarray
    alias: np.ndarray  # max over the run's samples of |its output samples low-passed - the shadow in band there|
    start: np.ndarray | None = None  # at the first sample (same state): |run - shadow|, unfiltered
    gap: np.ndarray | None = None  # max over the samples of |run - its replay|, unfiltered
    out: np.ndarray | None = None  # in band on the output grid: max |run's samples - shadow's at those instants|


def window_sides(t_run, Y_run, t_ref, Y_ref, band: float, t_out, Y_out) -> Sides:
    """The in-band deviations of a window's two sides (``Sides``): ``Y_run`` at ``t_run`` against the shadow ``Y_ref``
    at ``t_ref``, both uniform at rates that resolve the model; ``Y_out`` the run's output samples at ``t_out``
    low-passed at the band edge over the whole run (``ShadowVerifier.out_lp``), against the shadow in band there."""
    nc = Y_ref.shape[1]
    if not np.all(np.isfinite(Y_ref)):  # the shadow blew up: an infinite error, nothing known of the swings
        inf, nan = np.full(nc, np.inf), np.full(nc, np.nan)
        return Sides(inf, nan, nan, np.zeros(nc))
    blown = not np.all(np.isfinite(Y_run))  # the run's side blew up: an infinite error
    t, a, b = inband_pair(t_run, np.nan_to_num(Y_run, nan=0.0, posinf=0.0, neginf=0.0), t_ref, Y_ref, band)
    inside = (t_out >= t[0] - 1e-12) & (t_out <= t[-1] + 1e-12)
    if inside.sum() and len(t) > 1:
        at = np.column_stack([np.interp(t_out[inside], t, b[:, c]) for c in range(nc)])
        alias = np.abs(Y_out[inside] - at).max(axis=0)
    else:
        alias = np.zeros(nc)
    dev = np.full(nc, np.inf) if blown else np.abs(a - b).max(axis=0)
    return Sides(dev, b.max(axis=0), b.min(axis=0), alias)


def output_swings(Y_out: np.ndarray, t: np.ndarray, band: float) -> np.ndarray:
    """(channels,) the swing of the run's output samples low-passed at the band edge (``ShadowVerifier.out_lp``) over
    the run less its first and last 2 / band (the low-pass's ends, left out as ``probes.element_error`` leaves them,
    and as the windows' ``Sides.alias`` is measured)."""
    inner = (t >= t[0] + 2.0 / band) & (t <= t[-1] - 2.0 / band)
    return swing(Y_out[inner] if inner.sum() >= 2 else Y_out)


def run_swings(out_swings: np.ndarray, sides, names) -> tuple[np.ndarray, dict]:
    """(per force channel, {element: its record}) the in-band swings over the whole run that scale every window.

    The run's output samples are point samples: where they alias (the flexible pinion at 1500 rpm, 1 kHz output: its
    2.92 kHz start ring folds into the band, the mesh swinging 15.7 N on the samples against 3.32 N in band) their
    swing ``out_swings`` (peak to peak of the samples low-passed at the band edge) is not the in-band one, and scaled
    by it the windows stated less error than the run had (0.00539 where 0.0191 was true). Two lower bounds of the
    true in-band swing, the larger taken: the shadow's in-band range over the windows (``sides``: MuJoCo at a rate
    that resolves the modes, low-passed; the windows are part of the run), and the output samples' swing
    (``output_swings``) less twice the most they differ from the shadow in band at the run's samples inside the
    windows (``Sides.alias``: the folded content and the run's own error; the swing of the true in-band signal at the
    samples is at least that, where the samples outside the windows fold in no more than the windows saw: the rings
    that fold are excited at the start and the load changes, where the windows are). Where the samples do not alias,
    the second is the output swing to within the run's error (the NREL runs: docs/transient.md). An element's swing:
    the largest of its channels'."""
    nc = len(out_swings)
    known = [s for s in sides if s is not None and np.all(np.isfinite(s.hi))]
    if known:
        hi, lo = np.max([s.hi for s in known], axis=0), np.min([s.lo for s in known], axis=0)
        alias = np.max([s.alias for s in known], axis=0)
        union = hi - lo
    else:
        union, alias = np.zeros(nc), np.zeros(nc)
    S = np.maximum(union, np.asarray(out_swings) - 2.0 * alias)
    rec = {}
    for e, cs in force_elements(names).items():
        j = cs[int(np.argmax(S[cs]))]
        rec[e] = {"in_band": float(S[j]), "output_samples": float(np.max(np.asarray(out_swings)[cs])),
                  "windows": float(np.max(union[cs])), "aliased": float(np.max(alias[cs]))}
    return S, rec


def replay_gap(Y: np.ndarray, replayed: np.ndarray) -> np.ndarray:
    """(channels,) max over the run's samples of |run - its replay| (``ShadowVerifier.window``). A sample the replay
    did not reach or reached as not a number (a replay that blew up, a sample it never wrote) is an infinite gap: the
    window fails, named, and is never read as a replay that matched."""
    d = np.abs(np.asarray(Y, dtype=float) - np.asarray(replayed, dtype=float))
    return np.where(np.isnan(d), np.inf, d).max(axis=0, initial=0.0)


def scaled_window(w: Window, names, S: np.ndarray, level: float, self_check: bool) -> Window:
    """The window ``w`` (``ShadowVerifier.window``) with its errors scaled by the run's in-band swings ``S`` (per
    channel, ``run_swings``; an element's: its channels' largest), as ``probes.element_error`` scales."""
    s = w.sides
    sw = {e: float(np.max(S[cs])) for e, cs in force_elements(names).items()}
    if not np.all(np.isfinite(s.hi)):
        err, worst = float("inf"), "(the shadow blew up)"
    else:
        err, worst = element_scaled(s.dev, names, sw, level)
    start, gap = (element_scaled(x, names, sw, level)[0] for x in (s.start, s.gap))
    start, gap = (x if np.isfinite(x) else float("inf") for x in (start, gap))
    if not np.isfinite(gap) and np.isfinite(err):
        worst = "(the run's replay was not a number at a sample)"
    diff = float(err) if self_check else None  # the run's own step error: the bound on it (module docstring)
    err = SELF_CHECK_FACTOR * err if self_check else err
    out = (element_scaled(s.out, names, sw, level)[0] * (SELF_CHECK_FACTOR if self_check else 1.0)
           if s.out is not None and np.all(np.isfinite(s.hi)) else float("nan"))
    return replace(w, error=float(err + gap), worst_channel=worst, start_error=float(start), replay_error=float(gap),
                   difference=diff, output_error=float(out))


def replay(lp, k0: int, n: int, cols, band: float, decimate: bool = False,
           recorder=None) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(t, Y, Y at the run's samples) the run of the time loop ``lp`` stepped again by its own scheme and equations
    (``Stepper.equations``) from its sample ``k0`` over ``n`` output intervals, every step's channels ``cols`` (the
    loop's own maps, pose and accelerations; with ``decimate``, at the rate ``Decimated`` leaves for the band edge
    ``band``), and unfiltered at the run's n + 1 samples. What a shadow window compares with its reference, so that
    the modes above the band which the output's sampling would fold into it are removed by the low-pass first (module
    docstring); at the run's samples it is the run (``ShadowVerifier.window`` adds what it is not to the error).
    ``recorder``: a ``BlockRecorder`` of the channels ``cols`` alone (default: the loop's, then those columns)."""
    m, cdt, h = lp.m, lp.cdt, lp.h
    t0 = float(lp.times[k0])
    d = mujoco.MjData(m)
    steps = n * lp.sub
    dec = Decimated(1.0 / h, band, t0, decimate=decimate)
    at_samples = np.full((n + 1, len(cols)), np.nan)
    ex = lp.ex
    with model_state(m), bearing_laws(cdt):
        set_method(m, h, lp.scheme)
        if ex is not None:
            ex.install()
        try:
            d.qpos[:], d.qvel[:] = lp.Q[k0], lp.V[k0]
            if lp.rotating:
                cdt.refresh(d)
            d.qfrc_applied[:] = lp.loads(np.array([t0]))[0]
            if lp.torque is not None:
                d.qfrc_applied[:] += lp.torque(0, d.qvel)
            integ, m.opt.integrator = m.opt.integrator, mujoco.mjtIntegrator.mjINT_EULER
            mujoco.mj_forward(m, d)
            m.opt.integrator = integ
            before = ex.hook(lp.load_shift, h) if ex is not None and len(ex) else None
            stepper = lp.scheme.stepper(RunContext(
                cdt, d, h, refresh=cdt.refresh if lp.rotating else None, before_step=before,
                spinning=bool(np.any(lp.p.qvel0)), torque=lp.torque, equations=lp.stepper.equations, gears=ex))
            acc, con = stepper.start(d, t0)
            carry = (d.qpos.copy(), d.qvel.copy(), None, acc, con)
            every = lp.refresh_interval(d.qvel)
            blown = False
            for i0 in range(0, steps, BLOCK_STEPS):
                nb = min(BLOCK_STEPS, steps - i0)
                buf = block_buffer(carry, nb, m, stepper.exact_accelerations)
                buf["n"] = 0
                blown = stepper.block(buf, t0 + i0 * h, nb, 1, lp.loads, refresh_every=every, stop=None)
                if blown:
                    break
                A = block_accelerations(buf, nb, h)
                Q, V = buf["Q"][:nb + 1], buf["V"][:nb + 1]
                C = buf["C"][:nb + 1] if buf["C"] is not None else None
                Yb = (recorder.values(Q, V, A, None, C, pose=stepper.pose(Q)) if recorder is not None else
                      lp.brec.values(Q, V, A, None, C, pose=stepper.pose(Q))[:, cols])
                dec.push(Yb if i0 == 0 else Yb[1:])  # a block's first state is the last one's end
                on = np.arange(-i0 % lp.sub, nb + 1, lp.sub)  # the run's samples in this block
                at_samples[(i0 + on) // lp.sub] = Yb[on]
                carry = (Q[nb].copy(), V[nb].copy(), buf["Vpre"][nb].copy(), A[nb].copy(),
                         None if C is None else C[nb].copy())
        finally:
            if ex is not None:
                ex.restore()
    t, Y = dec.result()
    if blown:  # the steps that were not taken: not a number, as before
        Y = np.vstack([Y.reshape(-1, len(cols)), np.full((1, len(cols)), np.nan)])
        t = np.append(t, t[-1] + h if len(t) else t0)
    return t, Y, at_samples


def long_window(ex) -> bool:
    """Whether a run's windows last its modes' memory: a run with gear excitation (``ex``: its ``MeshExcitation``;
    module docstring)."""
    return ex is not None and (len(ex) > 0 or bool(ex.clearances))


class VerificationError(RunError):
    """A shadow window's error is beyond the bound: the run's files were written with status 'unverified'
    (``verification``: the ``Verification``, ``window``: the worst failing ``Window``)."""

    def __init__(self, message: str, verification: Verification, window: Window):
        super().__init__(message)
        self.verification, self.window = verification, window


def check(v: Verification) -> None:
    """``VerificationError`` naming the worst window above the bound (the run then claims nothing it did not verify)."""
    w = v.failed
    if w is not None:
        raise VerificationError(
            f"verification failed: the shadow window [{w.start_s:.6g}, {w.start_s + w.length_s:.6g}] s ({w.why}) has "
            f"an element-scaled in-band error {w.error:.3g}"
            + (f" + {v.accumulated:.3g} accumulated phase" if v.accumulated else "") +
            f" > the bound {v.bound:g} against {v.reference} (worst: "
            f"{w.worst_channel}); the run's files were written with status 'unverified': take a smaller time step or "
            "another integrator", v, w)
