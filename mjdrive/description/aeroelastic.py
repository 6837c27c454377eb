"""OpenFAST outputs as load-case signals: a channel as a function of run time, and the hub loads as force
and moment components in model axes.

The files are read by `mjdrive.io.openfast` (SI units, a unit that does not convert is an error). A signal
is the channel's samples in a time window, linearly interpolated at whatever times the run asks for (its
step grid): a file step that differs from the run's step is not an error, and no filter is applied (the
run's step is far below the file's, so this is upsampling) unless ``lowpass_hz`` asks for one (zero phase,
on the whole file: e.g. for FAST's 3-digit text RotSpeed, whose 0.1 rpm steps a prescribed speed would
turn into acceleration spikes). Run time 0 is the window's start
(``shift_to_zero``) or the file's time 0; asking for a time outside the window is an error.

The hub loads (`hub_load_functions`) follow ElastoDyn's shaft frames: ``xs`` along the low-speed shaft,
positive downwind, ``zs`` perpendicular to it and upward, ``ys`` lateral (right-handed: to the left
looking downwind); the ``a`` channels turn with the shaft, ys = cos(az) ya - sin(az) za and
zs = sin(az) ya + cos(az) za with the azimuth ``Azimuth`` (checked on the DLC 1.1 file, which has both).
The loads are those of the rotor on the shaft (the thrust ``LSShftFxa`` is positive downwind, the shear
carries the rotor weight: ``LSShftFzs`` about -m_rotor g cos(tilt)). The torque about xs is left out:
it is the rotor input (`mjdrive.description.case.Rotor`).

Every error is an `mjdrive.io.openfast.OpenFASTError` (a ValueError) whose message starts with the case
field it concerns.
"""

from __future__ import annotations

import functools
import os
from pathlib import Path

import numpy as np
from scipy import signal

from ..io.openfast import (DRIVE_TRAIN_CHANNELS, AeroelasticRecord, ChannelNotFoundError, OpenFASTError,
                           TimeWindowError, channel, read_openfast, window)

#: fixed-frame (first) or rotating (second) channel pairs (y, z), by where OpenFAST gives them
FORCE_CHANNELS = ((("LSShftFys", "LSShftFzs"), ("LSShftFya", "LSShftFza"), ("LSSGagFys", "LSSGagFzs"),
                   ("LSSGagFya", "LSSGagFza")))
MOMENT_CHANNELS = {"tip": (("LSSTipMys", "LSSTipMzs"), ("LSSTipMya", "LSSTipMza")),
                   "gauge": (("LSSGagMys", "LSSGagMzs"), ("LSSGagMya", "LSSGagMza"))}
AZIMUTH_CHANNELS = ("Azimuth", "LSSTipPxa")
SHAFT_AXES = ("xs", "ys", "zs")


@functools.lru_cache(maxsize=16)
def _read(path: str, mtime_ns: int, size: int) -> AeroelasticRecord:
    return read_openfast(path)


def read_cached(path: str | os.PathLike) -> AeroelasticRecord:
    """`read_openfast`, cached by path, modification time and size (the cases of a study share files)."""
    p = Path(path)
    if not p.is_file():
        raise OpenFASTError(f"{p}: no such file")
    st = p.stat()
    return _read(str(p.resolve()), st.st_mtime_ns, st.st_size)


def _prefixed(exc: OpenFASTError, field: str) -> OpenFASTError:
    return type(exc)(f"{field}: {exc}")


def _read_field(file: str | os.PathLike, field: str) -> AeroelasticRecord:
    """``read_cached`` with its errors (a missing file, a bad format) naming the field: ``<field>.file: ...``."""
    try:
        return read_cached(file)
    except OpenFASTError as exc:
        raise _prefixed(exc, f"{field}.file") from None


def resolve_channel(record: AeroelasticRecord, name: str, field: str) -> str:
    """The file's channel ``name``, or the first channel of the drive-train quantity ``name`` (e.g.
    ``aero_torque`` -> RtFldMxh or RtAeroMxh); ChannelNotFoundError listing the file's channels otherwise."""
    if name in record.channels:
        return name
    if name in DRIVE_TRAIN_CHANNELS:
        for alias in DRIVE_TRAIN_CHANNELS[name][0]:
            if alias in record.channels:
                return alias
    raise ChannelNotFoundError(
        f"{field}: {name!r} is neither a channel of {record.where} nor a drive-train quantity it has "
        f"(quantities: {', '.join(sorted(DRIVE_TRAIN_CHANNELS))}); the file's {len(record.names)} channels: "
        f"{', '.join(record.names)}")


def _span(record: AeroelasticRecord, span, field: str) -> tuple[float, float]:
    """The window [t0, t1] (s, file time) checked against the file's span (default: the whole file)."""
    if span is None:
        return record.span
    try:
        window(record, t_start=span[0], t_end=span[1])  # inside the file's span, at least two samples
    except OpenFASTError as exc:
        raise _prefixed(exc, field) from None
    return max(float(span[0]), record.span[0]), min(float(span[1]), record.span[1])


class _Interpolant:
    """t (run time, s) -> values (SI) linearly interpolated at file time t + offset, which must stay in the
    window [lo, hi]. ``time``, ``values``: the file's samples (n,)."""

    def __init__(self, time: np.ndarray, values: np.ndarray, offset: float, lo: float, hi: float, field: str):
        self.time, self.values, self.offset, self.field = time, values, offset, field
        tol = 1e-6 * float(np.min(np.diff(time))) + 1e-9
        self.lo, self.hi = lo - tol, hi + tol

    def __call__(self, t) -> np.ndarray:
        t = np.asarray(t, dtype=float)
        tf = t + self.offset
        if tf.size and (tf.min() < self.lo or tf.max() > self.hi):
            raise TimeWindowError(
                f"{self.field}: the run asks for file times {tf.min():g} to {tf.max():g} s (run time + {self.offset:g} s), "
                f"the window holds {self.lo:g} to {self.hi:g} s: shorten the case's duration, widen the window or set "
                "shift_to_zero")
        return np.interp(tf, self.time, self.values)


def lowpass(record: AeroelasticRecord, values: np.ndarray, cutoff_hz: float, field: str) -> np.ndarray:
    """Zero-phase low-pass of a channel on the file's grid: 4th-order Butterworth run forward and backward
    (scipy.signal.sosfiltfilt: amplitude 1/2 at ``cutoff_hz``, no delay); needs a uniform file step (1 %)."""
    steps = np.diff(record.time)
    nyquist = 0.5 / record.dt
    if np.ptp(steps) > 0.01 * record.dt:
        raise OpenFASTError(f"{field}: a low-pass needs a uniform time step; {record.where} has steps "
                            f"{steps.min():g} to {steps.max():g} s")
    if not 0 < cutoff_hz < nyquist:
        raise OpenFASTError(f"{field}: {cutoff_hz:g} Hz must be positive and below the file's Nyquist frequency "
                            f"{nyquist:g} Hz")
    sos = signal.butter(4, cutoff_hz, fs=1.0 / record.dt, output="sos")
    if values.size <= 3 * (2 * len(sos) + 1):
        raise OpenFASTError(f"{field}: {values.size} samples are too few to low-pass filter")
    return signal.sosfiltfilt(sos, values)


def _offset(lo: float, shift_to_zero: bool) -> float:
    return lo if shift_to_zero else 0.0


def channel_function(*, file: str | os.PathLike, channel_name: str, unit: str, scale: float = 1.0,
                     span: tuple[float, float] | None = None, shift_to_zero: bool = True,
                     lowpass_hz: float | None = None, field: str = "openfast"):
    """A vectorised function t [s] -> scale x the channel in the SI unit ``unit`` ('N-m', 'rad/s', 'N'),
    low-passed at ``lowpass_hz`` on the whole file (no edge effect at the window's start) if given."""
    rec = _read_field(file, field)
    lo, hi = _span(rec, span, f"{field}.window")
    name = resolve_channel(rec, channel_name, f"{field}.channel")
    values = _si(rec, name, unit, f"{field}.channel")
    if lowpass_hz is not None:
        values = lowpass(rec, values, lowpass_hz, f"{field}.lowpass_hz")
    return _Interpolant(rec.time, scale * values, _offset(lo, shift_to_zero), lo, hi, f"{field}.window")


def _si(record: AeroelasticRecord, name: str, unit: str, field: str) -> np.ndarray:
    try:
        return channel(record, name, unit)
    except OpenFASTError as exc:
        raise _prefixed(exc, field) from None


def _pair(record: AeroelasticRecord, candidates, field: str, what: str) -> tuple[tuple[str, str], bool]:
    """The first (y, z) channel pair of ``candidates`` the file has, and whether it turns with the shaft."""
    for y, z in candidates:
        if y in record.channels and z in record.channels:
            return (y, z), y.endswith("a")
    related = [n for n in record.names if n.startswith(("LSS", "Rot", "Azimuth"))]
    raise ChannelNotFoundError(f"{field}: the file {record.where} has none of the {what} channel pairs "
                               f"{[list(c) for c in candidates]}; its shaft channels: {related}")


def _fixed_frame(record: AeroelasticRecord, pair: tuple[str, str], rotating: bool, unit: str, field: str):
    """(y_s, z_s) components (n,) in the fixed shaft frame."""
    ya, za = (_si(record, n, unit, field) for n in pair)
    if not rotating:
        return ya, za
    az_name = next((n for n in AZIMUTH_CHANNELS if n in record.channels), None)
    if az_name is None:
        raise ChannelNotFoundError(f"{field}: {list(pair)} turn with the shaft and need the azimuth, but "
                                   f"{record.where} has none of {list(AZIMUTH_CHANNELS)}")
    az = _si(record, az_name, "rad", field)
    c, s = np.cos(az), np.sin(az)
    return c * ya - s * za, s * ya + c * za


def axes_map(axes, field: str = "axes") -> np.ndarray:
    """(3, 3) matrix A with model vector = A @ OpenFAST shaft-frame vector (xs, ys, zs), from the names of
    the shaft axes along model x, y, z (a leading '-' flips one); it must be a rotation (det +1)."""
    A = np.zeros((3, 3))
    for i, a in enumerate(axes):
        sign, name = (-1.0, a[1:]) if a.startswith("-") else (1.0, a.lstrip("+"))
        if name not in SHAFT_AXES:
            raise OpenFASTError(f"{field}[{i}]: {a!r} is not one of xs, ys, zs (with an optional '-')")
        A[i, SHAFT_AXES.index(name)] = sign
    if abs(np.linalg.det(A) - 1.0) > 1e-12:
        raise OpenFASTError(f"{field}: {list(axes)} is not a rotation of the right-handed shaft frame (each axis once, "
                            f"an even number of flips)")
    return A


def hub_load_functions(*, file: str | os.PathLike, span=None, shift_to_zero: bool = True,
                       axes=("ys", "zs", "xs"), scale: float = 1.0, forces: bool = True, thrust: bool = True,
                       moments: bool = True, moments_at: str = "auto", field: str = "hub_loads"):
    """Six functions t [s] -> (n,) or None (not applied): force x, y, z [N] and moment x, y, z [N m] in model
    axes (``axes_map``), and the channels used (name -> what). The moment about the shaft axis (the torque)
    is always None."""
    A = axes_map(axes, f"{field}.axes")
    rec = _read_field(file, field)
    lo, hi = _span(rec, span, f"{field}.window")
    n = rec.time.size
    used: dict[str, str] = {}
    turning = False
    F, M = np.zeros((3, n)), np.zeros((3, n))
    if forces:
        pair, rot = _pair(rec, FORCE_CHANNELS, f"{field}.forces", "shaft shear")
        F[1], F[2] = _fixed_frame(rec, pair, rot, "N", f"{field}.forces")
        used.update({pair[0]: "shear ys", pair[1]: "shear zs"})
        turning |= rot
    if forces and thrust:
        name = resolve_channel(rec, "rotor_thrust", f"{field}.thrust")
        F[0] = _si(rec, name, "N", f"{field}.thrust")
        used[name] = "thrust xs"
    if moments:
        places = ("tip", "gauge") if moments_at == "auto" else (moments_at,)
        if any(p not in MOMENT_CHANNELS for p in places):
            raise OpenFASTError(f"{field}.moments_at: {moments_at!r} is not auto, tip or gauge")
        pair, rot = _pair(rec, [c for p in places for c in MOMENT_CHANNELS[p]], f"{field}.moments", "bending moment")
        M[1], M[2] = _fixed_frame(rec, pair, rot, "N-m", f"{field}.moments")
        used.update({pair[0]: "bending ys", pair[1]: "bending zs"})
        turning |= rot
    if turning:
        used[next(a for a in AZIMUTH_CHANNELS if a in rec.channels)] = "azimuth"
    offset = _offset(lo, shift_to_zero)
    out = []
    for arr in (scale * (A @ F), scale * (A @ M)):  # M has no xs component: the torque is not a hub load here
        for i in range(3):
            out.append(_Interpolant(rec.time, arr[i], offset, lo, hi, f"{field}.window") if np.any(arr[i]) else None)
    return tuple(out), used


__all__ = ["AZIMUTH_CHANNELS", "FORCE_CHANNELS", "MOMENT_CHANNELS", "axes_map", "channel_function",
           "hub_load_functions", "read_cached", "resolve_channel"]
