"""Order tracks of a waterfall (``Waterfall.orders``, computed order tracking) against signals whose order
amplitudes are known exactly: a constant-amplitude order of a fast run-up (the line sweeps several STFT bins
within one window, as the NREL run-up's high-speed mesh order does) and a resonance-like burst.

Reference: the synthetic signal itself, y = A(t) cos(2 pi z x (pinion turns)) + an unrelated order, with the
amplitude A(t) given in closed form; a track must return A averaged over each Hann window (to the window's
own smoothing), with no dependence on where the line falls between the bins."""

import numpy as np
import pytest
from test_excitation import Z, pair_data

from mjdrive.description.loader import parse_model
from mjdrive.mjcf import build
from mjdrive.report.waterfall import compute

FS, T_END, WINDOW = 5000.0, 10.0, 0.4


def sweep(amplitude):
    """Pinion speed 10 -> 20 Hz over 10 s (mesh order z = 30: 300 -> 600 Hz, 30 Hz/s, 12 Hz = 4.8 bins per
    0.4 s window); the channel: the mesh order with ``amplitude(t)`` plus order 2.5 z at 0.5 (not tracked)."""
    t = np.arange(0.0, T_END, 1.0 / FS)
    f_spin = 10.0 + t
    turns = 10.0 * t + 0.5 * t**2
    y = amplitude(t) * np.cos(2 * np.pi * Z * turns) + 0.5 * np.cos(2 * np.pi * 2.5 * Z * turns + 0.3)
    ch = {"mesh/m/force_N": 7.0 + y, "body/pinion/speed_rad_s": 2 * np.pi * f_spin}
    return t, ch


def test_order_track_of_a_constant_order_is_its_amplitude():
    """A 1.0 N order sweeping 4.8 bins per window: the track is 1.0 within 0.5 % at every window, where the
    STFT bin nearest the line (the former benchmark's track) swings by more than 10 %."""
    t, ch = sweep(lambda t: np.ones_like(t))
    wf = compute(t, ch, "mesh/m/force_N", "pinion", build(parse_model(pair_data({"stiffness": 2e6}))),
                 harmonics=1, window_s=WINDOW)
    track = wf.orders["m x1"]
    assert track == pytest.approx(np.ones_like(track), rel=5e-3)
    j = np.clip(np.searchsorted(wf.frequencies_hz, wf.lines["m x1"]), 0, len(wf.frequencies_hz) - 1)
    nearest_bin = wf.amplitude[j, np.arange(len(j))]
    assert np.ptp(nearest_bin) > 0.1  # why the order track is not the nearest bin
    assert wf.times_s == pytest.approx((wf.speeds_rpm / 60 - 10.0), abs=1e-3)  # segment centres, speed order


def test_order_track_peaks_where_the_amplitude_peaks():
    """A Gaussian burst of the order at t = 5 s (sigma 0.5 s) on 0.2 N: the track follows A(t) averaged over
    each window (the Hann-weighted mean of the Gaussian), and its maximum is the window at 5 s."""
    def A(t):
        return 0.2 + np.exp(-0.5 * ((t - 5.0) / 0.5) ** 2)

    t, ch = sweep(A)
    wf = compute(t, ch, "mesh/m/force_N", "pinion", build(parse_model(pair_data({"stiffness": 2e6}))),
                 harmonics=1, window_s=WINDOW)
    n = int(WINDOW * FS)
    w = np.hanning(n + 1)[:-1]
    expect = [np.sum(w * A(c - WINDOW / 2 + np.arange(n) / FS)) / w.sum() for c in wf.times_s]
    assert wf.orders["m x1"] == pytest.approx(np.array(expect), rel=5e-3, abs=1e-3)
    assert wf.times_s[np.argmax(wf.orders["m x1"])] == pytest.approx(5.0, abs=0.5 * WINDOW / 2 + 1e-9)
