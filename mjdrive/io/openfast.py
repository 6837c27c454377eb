"""OpenFAST time-series outputs (text ``.out``, binary ``.outb``) as SI arrays for drive-train load cases.

Parsing and the binary writer are weio's (``weio.fast_output_file``, the code of NREL's
openfast_toolbox): the text header ends at the ``Time`` line (any number of header lines), binary
FileID 1-4 are read and FileID 2 and 4 written. Fixed or checked here:

- weio decodes text as ASCII and silently drops the Latin-1 ``·`` of ``(kN·m)``: the header is
  tested here (UTF-8 if it decodes, else Latin-1) and that encoding passed on;
- the binary header is checked before weio reads it (FileID 1-4, positive counts that fit in the
  file), so garbage cannot make it allocate gigabytes or fail deep inside ``struct``;
- weio's ``writeBinary`` silently does nothing for FileID 1 and 3, assumes a uniform time step and
  silently cuts names to 10 characters in FileID 2: all checked here. Its scale and offset are
  OpenFAST's (NWTC_IO ``WrBinFAST``: scale = 65535/(max - min), offset = -32768 - min*scale,
  float32), but it truncates to int16 where OpenFAST rounds (``NINT``): a value read back is off by
  up to one step (max - min)/65535 of its channel, not half a step;
- weio's default (unbuffered) binary reader fails on FileID 3 (no compression): its buffered one is used;
- a failure inside the library becomes an :class:`OpenFASTFormatError` naming the file.

Units become SI by the table :data:`UNITS_TO_SI`; a unit not in it is kept as it is and its
channel listed in ``AeroelasticRecord.unconverted`` (never converted silently).
"""

from __future__ import annotations

import dataclasses
import difflib
import math
import os
import re
import struct
import tempfile
from dataclasses import dataclass
from pathlib import Path
from types import MappingProxyType
from typing import Mapping

import numpy as np
from scipy import signal


def _weio():
    """weio's OpenFAST output module, imported when a file is read or written: it imports pandas (0.35 s of the
    2.7 s that ``import mjdrive`` takes, paid by every command and run that reads no OpenFAST file)."""
    from weio import fast_output_file

    return fast_output_file


class OpenFASTError(ValueError):
    """Bad OpenFAST input or request; the message names the file and the field."""


class OpenFASTFormatError(OpenFASTError):
    """The file is not a readable OpenFAST output file."""


class ChannelNotFoundError(OpenFASTError):
    """A channel or drive-train quantity is not in the file."""


class UnitConversionError(OpenFASTError):
    """A channel's unit does not convert to the SI unit that was asked for."""


class TimeWindowError(OpenFASTError):
    """A time window lies outside the file's time span."""


_DEG = math.pi / 180.0
#: file unit (after :func:`normalise_unit`) -> (SI unit, factor): SI value = factor * file value
UNITS_TO_SI: Mapping[str, tuple[str, float]] = MappingProxyType({
    "s": ("s", 1.0), "ms": ("s", 1e-3), "m": ("m", 1.0), "mm": ("m", 1e-3), "km": ("m", 1e3),
    "m/s": ("m/s", 1.0), "m/s^2": ("m/s^2", 1.0), "rad": ("rad", 1.0), "rad/s": ("rad/s", 1.0),
    "rad/s^2": ("rad/s^2", 1.0), "deg": ("rad", _DEG), "deg/s": ("rad/s", _DEG), "deg/s^2": ("rad/s^2", _DEG),
    "rpm": ("rad/s", 2.0 * math.pi / 60.0), "N": ("N", 1.0), "kN": ("N", 1e3), "MN": ("N", 1e6),
    "N-m": ("N-m", 1.0), "kN-m": ("N-m", 1e3), "MN-m": ("N-m", 1e6), "W": ("W", 1.0), "kW": ("W", 1e3),
    "MW": ("W", 1e6), "Pa": ("Pa", 1.0), "kPa": ("Pa", 1e3), "MPa": ("Pa", 1e6), "kg": ("kg", 1.0),
    "kg-m^2": ("kg-m^2", 1.0), "-": ("-", 1.0),
})
_SI_UNITS = frozenset(si for si, _ in UNITS_TO_SI.values())
_GLUED = {"kNm": "kN-m", "Nm": "N-m", "MNm": "MN-m", "kgm^2": "kg-m^2", "RPM": "rpm"}

#: drive-train quantity -> (channel names, preferred first; SI unit). The aliases are ElastoDyn's (its output-name
#: table maps LSShftTq, LSShftMxa, LSSGagMxa ... to RotTorq, GenSpeed to HSShftV, LSSGagFya to LSShftFya); AeroDyn's
#: RtAeroMxh was renamed RtFldMxh. OpenFAST's signs are kept; GenTq is at the high-speed shaft; "a" channels turn
#: with the shaft; LSSTip* is at the hub, LSSGag* at the strain gauge.
DRIVE_TRAIN_CHANNELS: Mapping[str, tuple[tuple[str, ...], str]] = MappingProxyType({
    "rotor_torque": (("RotTorq", "LSShftTq", "LSShftMxa", "LSShftMxs", "LSSGagMxa", "LSSGagMxs"), "N-m"),
    "aero_torque": (("RtFldMxh", "RtAeroMxh"), "N-m"),
    "rotor_speed": (("RotSpeed", "LSSTipVxa", "LSSTipVxs", "LSSTipV"), "rad/s"),
    "generator_torque": (("GenTq",), "N-m"),
    "generator_speed": (("GenSpeed", "HSShftV"), "rad/s"),
    "shaft_force_ya": (("LSShftFya", "LSSGagFya"), "N"),
    "shaft_force_za": (("LSShftFza", "LSSGagFza"), "N"),
    "shaft_moment_ya": (("LSSGagMya",), "N-m"),
    "shaft_moment_za": (("LSSGagMza",), "N-m"),
    "tip_moment_ya": (("LSSTipMya",), "N-m"),
    "tip_moment_za": (("LSSTipMza",), "N-m"),
    "rotor_thrust": (("RotThrust", "LSShftFxa", "LSShftFxs", "LSSGagFxa", "LSSGagFxs"), "N"),
})
_DRIVE_TRAIN_PREFIXES = ("Rot", "Gen", "LSS", "HSS", "RtAero", "RtFld")


def normalise_unit(unit: str) -> str:
    """An OpenFAST unit spelling as a key of UNITS_TO_SI: brackets dropped, ``·``/``*``/``.`` -> ``-``, sec -> s."""
    u = unit.strip().strip("()[]").strip()
    u = re.sub(r"\s*[\u00b7\u22c5*.]\s*", "-", u)
    u = re.sub(r"(?<![A-Za-z])sec(?![A-Za-z])", "s", u)
    return _GLUED.get(u, u)


def _readonly(values) -> np.ndarray:
    a = np.array(values, dtype=float)
    a.setflags(write=False)
    return a


@dataclass(frozen=True, eq=False)
class AeroelasticRecord:
    """One OpenFAST output file as SI time series.

    time: (n,) float64 [s], strictly increasing, n >= 2. channels: name -> (n,) float64 array in
    ``units_si[name]`` (read-only; 'Time' is not among them). units_file: name -> the unit as written
    in the file, without brackets. units_si: name -> the SI unit of the array, or the file's unit for
    a channel listed in ``unconverted`` (its unit is not in UNITS_TO_SI; values kept as in the file).
    source: path of the file ('' if built in memory); description: the file's header text;
    file_id: binary FileID 1-4, or 0 for a text file.
    """

    time: np.ndarray
    channels: Mapping[str, np.ndarray]
    units_file: Mapping[str, str]
    units_si: Mapping[str, str]
    unconverted: tuple[str, ...]
    source: str
    description: str
    file_id: int

    def __post_init__(self):
        t = self.time
        if t.ndim != 1 or t.size < 2 or not np.all(np.isfinite(t)) or np.any(np.diff(t) <= 0):
            raise OpenFASTFormatError(f"{self.where}: field 'Time': needs at least 2 finite, strictly increasing values")
        for name, v in self.channels.items():
            if v.shape != t.shape:
                raise OpenFASTFormatError(f"{self.where}: channel {name!r}: shape {v.shape}, time has {t.shape}")
            if name not in self.units_si or name not in self.units_file:
                raise OpenFASTFormatError(f"{self.where}: channel {name!r}: no unit")

    @property
    def where(self) -> str:
        return self.source or "<in memory>"

    @property
    def names(self) -> tuple[str, ...]:
        return tuple(self.channels)

    @property
    def span(self) -> tuple[float, float]:
        """(first, last) time [s]."""
        return float(self.time[0]), float(self.time[-1])

    @property
    def dt(self) -> float:
        """Median time step [s]."""
        return float(np.median(np.diff(self.time)))


def record_from_arrays(*, time, channels: Mapping[str, object], units: Mapping[str, str], time_unit: str = "s",
                       source: str = "", description: str = "", file_id: int = 0) -> AeroelasticRecord:
    """A record from (n,) arrays in the units named by ``units`` (file units), converted to SI by UNITS_TO_SI."""
    where = source or "<in memory>"
    t_conv = UNITS_TO_SI.get(normalise_unit(time_unit))
    if t_conv is None or t_conv[0] != "s":
        raise OpenFASTFormatError(f"{where}: field 'Time': unit {time_unit!r} is not a time unit")
    values, si_units, file_units, unconverted = {}, {}, {}, []
    for name, raw in channels.items():
        if name not in units:
            raise OpenFASTFormatError(f"{where}: channel {name!r}: no unit given")
        file_units[name] = units[name]
        conv = UNITS_TO_SI.get(normalise_unit(units[name]))
        if conv is None:
            unconverted.append(name)
            si_units[name], factor = units[name], 1.0
        else:
            si_units[name], factor = conv
        values[name] = _readonly(np.asarray(raw, dtype=float) * factor)
    return AeroelasticRecord(
        time=_readonly(np.asarray(time, dtype=float) * t_conv[1]), channels=MappingProxyType(values),
        units_file=MappingProxyType(file_units), units_si=MappingProxyType(si_units),
        unconverted=tuple(unconverted), source=source, description=description, file_id=file_id)


def read_openfast(path: str | os.PathLike) -> AeroelasticRecord:
    """Read an OpenFAST output file, text (``.out``) or binary (``.outb``, FileID 1-4), into SI."""
    p = Path(path)
    if not p.is_file():
        raise OpenFASTFormatError(f"{p}: no such file")
    binary = _looks_binary(p)
    weio = _weio()  # before the try: a broken install is not a bad file
    try:
        if binary:
            file_id = _check_binary_header(p)
            # weio's unbuffered path breaks on FileID 3 (scales of shape (n, 1)); its buffered one works
            data, info = weio.load_binary_output(str(p), use_buffer=file_id == 3)
        else:
            file_id = 0
            data, info = weio.load_ascii_output(str(p), encoding=_text_encoding(p))
    except OpenFASTError:
        raise
    except Exception as exc:  # weio raises bare Exception, struct.error, ValueError, ...
        kind = "binary" if binary else "text"
        raise OpenFASTFormatError(
            f"{p}: not a readable OpenFAST {kind} output file ({type(exc).__name__}: {exc})") from None
    return _to_record(p, data, info, file_id)


def _looks_binary(p: Path) -> bool:
    """.outb, or no .out and a first int16 of 1-4."""
    if p.suffix.lower() in (".out", ".outb"):
        return p.suffix.lower() == ".outb"
    with p.open("rb") as f:
        head = f.read(2)
    return len(head) == 2 and struct.unpack("<h", head)[0] in (1, 2, 3, 4)


def _check_binary_header(p: Path) -> int:
    """FileID of a binary file whose header counts fit in the file (OpenFAST NWTC_IO WrBinFAST layout)."""
    size = p.stat().st_size
    with p.open("rb") as f:
        head = f.read(12)
    if len(head) < 2:
        raise OpenFASTFormatError(f"{p}: {size} bytes, too short for an OpenFAST binary header")
    file_id = struct.unpack_from("<h", head)[0]
    if file_id not in (1, 2, 3, 4):
        raise OpenFASTFormatError(f"{p}: field 'FileID' is {file_id}, not 1-4: not an OpenFAST binary output file")
    start = 12 if file_id == 4 else 10
    if len(head) < start:
        raise OpenFASTFormatError(f"{p}: {size} bytes, too short for an OpenFAST binary header")
    len_name = struct.unpack_from("<h", head, 2)[0] if file_id == 4 else 10
    n_chan, n_t = struct.unpack_from("<ii", head, start - 8)
    if len_name < 1 or n_chan < 1 or n_t < 1:
        raise OpenFASTFormatError(
            f"{p}: header fields ChanLen = {len_name}, NumOutChans = {n_chan}, NT = {n_t} must be positive")
    need = (start + 16 + (0 if file_id == 3 else 8 * n_chan) + 4
            + 2 * (n_chan + 1) * len_name + (4 * n_t if file_id == 1 else 0)
            + (8 if file_id == 3 else 2) * n_chan * n_t)
    if need > size:
        raise OpenFASTFormatError(
            f"{p}: header says {n_chan} channels x {n_t} time steps (at least {need} bytes), the file has {size} bytes")
    return file_id


def _text_encoding(p: Path) -> str:
    """UTF-8 if the first 40 lines decode as UTF-8, else Latin-1 (FAST's ``(kN·m)``)."""
    with p.open("rb") as f:
        head = b"".join(f.readline(1 << 16) for _ in range(40))
    try:
        head.decode("utf-8")
        return "utf-8"
    except UnicodeDecodeError:
        return "latin-1"


def _to_record(p: Path, data, info: dict, file_id: int) -> AeroelasticRecord:
    names = [str(n).strip() for n in info["attribute_names"]]
    units = [str(u).strip() for u in (info.get("attribute_units") or [])]
    data = np.asarray(data, dtype=float)
    n_cols = data.shape[1] if data.ndim == 2 else -1
    if n_cols != len(names) or len(units) != len(names):
        raise OpenFASTFormatError(
            f"{p}: {len(names)} channel names, {len(units)} units and {n_cols} data columns do not match")
    if names[0].lower() != "time":
        raise OpenFASTFormatError(f"{p}: first channel is {names[0]!r}, not 'Time'")
    seen: dict[str, int] = {}
    unique = []
    for n in names[1:]:  # a repeated output channel gets '#2', '#3', ...
        seen[n] = seen.get(n, 0) + 1
        unique.append(n if seen[n] == 1 else f"{n}#{seen[n]}")
    desc = info.get("description", "")
    if not isinstance(desc, str):
        desc = "\n".join(line.strip() for line in desc if line.strip())
    return record_from_arrays(
        time=data[:, 0], time_unit=units[0], channels={n: data[:, i + 1] for i, n in enumerate(unique)},
        units=dict(zip(unique, units[1:])), source=str(p), description=desc.strip(), file_id=file_id)


def quantisation_step(values) -> float:
    """The int16 step of a channel written to FileID 2/4: (max - min)/65535 in the values' unit (weio takes a
    range of 1 for a constant channel). Float32 scale and offset add about |offset| x 2^-24 steps, negligible
    unless |min| is thousands of times the range."""
    v = np.asarray(values, dtype=float)
    return float(((v.max() - v.min()) or 1.0) / 65535.0)


def write_openfast_binary(path: str | os.PathLike, *, time, channels: Mapping[str, object],
                          units: Mapping[str, str], description: str = "", file_id: int = 4) -> Path:
    """Write an OpenFAST binary output file (FileID 2 or 4: int16 with a scale and offset per channel).

    time: (n,) [s] with a uniform step (the format stores only the first time and the step).
    channels: name -> (n,) finite values, written as given in the unit ``units[name]`` (no conversion).
    A value read back is within one step (max - min)/65535 of its channel (see the module notes).
    The file is written beside its target and renamed, so a failure leaves no partial file.
    """
    p = Path(path)
    if file_id not in (2, 4):
        raise OpenFASTError(f"{p}: file_id = {file_id}: the writer supports FileID 2 and 4")
    t = np.asarray(time, dtype=float)
    steps = np.diff(t) if t.ndim == 1 and t.size >= 2 and np.all(np.isfinite(t)) else np.array([-1.0])
    if steps.min() <= 0 or np.ptp(steps) > 1e-6 * steps.mean():
        raise OpenFASTError(f"{p}: field 'time': FileID {file_id} needs at least 2 times with a uniform, "
                            f"increasing step (steps {steps.min():g} to {steps.max():g} s)")
    if not channels or "Time" in channels:
        raise OpenFASTError(f"{p}: field 'channels': needs at least one channel, and 'Time' is reserved")
    columns = [t]
    for name, raw in channels.items():
        v = np.asarray(raw, dtype=float)
        if v.shape != t.shape or not np.all(np.isfinite(v)):
            raise OpenFASTError(f"{p}: channel {name!r}: needs {t.size} finite values, has shape {v.shape}")
        if name not in units:
            raise OpenFASTError(f"{p}: field 'units': no unit for channel {name!r}")
        columns.append(v)
    labels = ["Time", *channels]
    unit_labels = ["(s)", *(f"({units[n]})" for n in channels)]
    for text in [*labels, *unit_labels, description]:
        if not text.isprintable() or any(ord(c) > 255 for c in text):
            raise OpenFASTError(f"{p}: {text!r}: only printable Latin-1 characters fit the format")
    too_long = [s for s in labels + unit_labels if len(s) > 10]
    if file_id == 2 and too_long:
        raise OpenFASTError(f"{p}: {too_long} longer than the 10 characters of FileID 2; use file_id=4")
    if not p.parent.is_dir():
        raise OpenFASTError(f"{p}: folder {p.parent} does not exist")
    weio = _weio()  # before the temporary file and the try: a broken install is not a failed write
    fd, tmp = tempfile.mkstemp(dir=p.parent, prefix=f".{p.name}.", suffix=".tmp")
    os.close(fd)
    try:
        weio.writeBinary(tmp, np.column_stack(columns), labels, unit_labels, fileID=file_id, descStr=description)
        os.chmod(tmp, 0o644)
        os.replace(tmp, p)
    except Exception as exc:
        Path(tmp).unlink(missing_ok=True)
        raise OpenFASTError(f"{p}: writing failed ({type(exc).__name__}: {exc})") from None
    return p


def _missing(record: AeroelasticRecord, name: str) -> str:
    names = record.names
    close = difflib.get_close_matches(name, names, n=5, cutoff=0.6)
    close += [n for n in names if n.lower() == name.lower() and n not in close]
    shown = ", ".join(names[:40]) + (f", ... ({len(names) - 40} more)" if len(names) > 40 else "")
    return (f"{record.where}: no channel {name!r}; close matches: {close or 'none'}; "
            f"the file has {len(names)} channels: {shown}")


def channel(record: AeroelasticRecord, name: str, unit_si: str) -> np.ndarray:
    """The (n,) array of channel ``name`` in the SI unit ``unit_si`` (e.g. 'N-m', 'rad/s'; 'Time' gives time).

    Raises UnitConversionError if the file's unit does not convert to ``unit_si`` or is not in
    UNITS_TO_SI, and ChannelNotFoundError (listing close matches) if the channel is not in the file.
    """
    asked = normalise_unit(unit_si)
    if asked not in _SI_UNITS:
        raise UnitConversionError(f"unit_si = {unit_si!r} is not one of the SI units {sorted(_SI_UNITS)}")
    if name == "Time":
        array, file_unit, si_unit = record.time, "s", "s"
    elif name in record.channels:
        array, file_unit, si_unit = record.channels[name], record.units_file[name], record.units_si[name]
    else:
        raise ChannelNotFoundError(_missing(record, name))
    if name in record.unconverted:
        raise UnitConversionError(f"{record.where}: channel {name!r} is in {file_unit!r}, a unit not in the "
                                  f"conversion table, so it cannot be given in {unit_si!r}")
    if si_unit != asked:
        raise UnitConversionError(f"{record.where}: channel {name!r} is in {file_unit!r} (SI {si_unit!r}), "
                                  f"which does not convert to {unit_si!r}")
    return array


def find_channel(record: AeroelasticRecord, quantity: str) -> str:
    """The first channel of DRIVE_TRAIN_CHANNELS[quantity] that the file has."""
    if quantity not in DRIVE_TRAIN_CHANNELS:
        raise OpenFASTError(f"quantity = {quantity!r} is not one of {sorted(DRIVE_TRAIN_CHANNELS)}")
    aliases = DRIVE_TRAIN_CHANNELS[quantity][0]
    for name in aliases:
        if name in record.channels:
            return name
    related = [n for n in record.names if n.startswith(_DRIVE_TRAIN_PREFIXES)]
    raise ChannelNotFoundError(f"{record.where}: quantity {quantity!r}: none of {list(aliases)} is in the file; "
                               f"its drive-train channels are {related} ({len(record.names)} channels in all)")


def drive_train_signal(record: AeroelasticRecord, quantity: str) -> tuple[str, np.ndarray]:
    """(channel name, (n,) SI array) of a drive-train quantity, e.g. 'rotor_torque' -> ('RotTorq', N·m)."""
    name = find_channel(record, quantity)
    return name, channel(record, name, DRIVE_TRAIN_CHANNELS[quantity][1])


def _check_window(record: AeroelasticRecord, t_start, t_end) -> tuple[float, float]:
    lo, hi = record.span
    tol = 1e-6 * record.dt
    t0 = lo if t_start is None else float(t_start)
    t1 = hi if t_end is None else float(t_end)
    for field, value in (("t_start", t0), ("t_end", t1)):
        if not (lo - tol <= value <= hi + tol):
            raise TimeWindowError(f"{record.where}: {field} = {value:g} s is outside the file's time span "
                                  f"[{lo:g}, {hi:g}] s")
    if t1 <= t0:
        raise TimeWindowError(f"{record.where}: t_end = {t1:g} s must be after t_start = {t0:g} s")
    return max(t0, lo), min(t1, hi)


def window(record: AeroelasticRecord, *, t_start: float | None = None, t_end: float | None = None) -> AeroelasticRecord:
    """The samples with t_start <= t <= t_end [s] (None: the file's first/last time), as a new record."""
    t0, t1 = _check_window(record, t_start, t_end)
    tol = 1e-6 * record.dt
    keep = (record.time >= t0 - tol) & (record.time <= t1 + tol)
    if keep.sum() < 2:
        raise TimeWindowError(f"{record.where}: window [{t0:g}, {t1:g}] s holds fewer than 2 samples")
    return dataclasses.replace(record, time=_readonly(record.time[keep]),
                               channels=MappingProxyType({n: _readonly(v[keep]) for n, v in record.channels.items()}))


@dataclass(frozen=True, eq=False)
class ResampledSignals:
    """Channels on a uniform time grid, ready for a case signal (e.g. a table of time_s, value).

    time: (m,) [s], step ``dt``; file time = time + t_offset (t_offset = 0 unless shifted to start at 0).
    values: name -> (m,) SI array (read-only); units_si: name -> its SI unit.
    cutoff_hz: the anti-alias low-pass cut-off (amplitude 1/2 there, zero phase), nan if not filtered.
    """

    time: np.ndarray
    values: Mapping[str, np.ndarray]
    units_si: Mapping[str, str]
    dt: float
    t_offset: float
    cutoff_hz: float
    source: str


def resample(record: AeroelasticRecord, *, dt: float, names=None, t_start: float | None = None,
             t_end: float | None = None, anti_alias: bool = True, cutoff_ratio: float = 0.8,
             shift_to_zero: bool = False) -> ResampledSignals:
    """Channels (default all) linearly interpolated onto t_start, t_start + dt, ... <= t_end [s].

    When downsampling (dt above the file's step) with ``anti_alias``, each channel is first low-pass
    filtered on the file's grid: 8th-order Butterworth at cutoff_ratio x the new Nyquist frequency
    0.5/dt, run forward and backward (scipy.signal.sosfiltfilt: zero phase, amplitude 1/2 at the
    cut-off). That needs a uniform file step (within 1 %).
    """
    if not (math.isfinite(dt) and dt > 0):
        raise OpenFASTError(f"dt = {dt}: must be a positive number of seconds")
    if not 0 < cutoff_ratio <= 1:
        raise OpenFASTError(f"cutoff_ratio = {cutoff_ratio}: must be in (0, 1]")
    t0, t1 = _check_window(record, t_start, t_end)
    names = record.names if names is None else tuple(names)
    for n in names:
        if n not in record.channels:
            raise ChannelNotFoundError(_missing(record, n))
    grid = t0 + dt * np.arange(int(math.floor((t1 - t0) / dt + 1e-9)) + 1)
    if grid.size < 2:
        raise TimeWindowError(f"{record.where}: window [{t0:g}, {t1:g}] s holds fewer than 2 steps of dt = {dt:g} s")
    filtered = anti_alias and dt > record.dt * (1 + 1e-9)
    cutoff = cutoff_ratio * 0.5 / dt if filtered else math.nan
    if filtered:
        steps = np.diff(record.time)
        if np.ptp(steps) > 0.01 * record.dt:
            raise OpenFASTError(f"{record.where}: anti_alias needs a uniform time step; the file's steps range "
                                f"{steps.min():g} to {steps.max():g} s (pass anti_alias=False)")
        sos = signal.butter(8, cutoff, fs=1.0 / record.dt, output="sos")
    values = {}
    for n in names:
        v = record.channels[n]
        if filtered:
            if v.size <= 3 * (2 * len(sos) + 1):
                raise OpenFASTError(f"{record.where}: {v.size} samples are too few to low-pass filter")
            v = signal.sosfiltfilt(sos, v)
        values[n] = _readonly(np.interp(grid, record.time, v))
    offset = t0 if shift_to_zero else 0.0
    return ResampledSignals(time=_readonly(grid - offset), values=MappingProxyType(values),
                            units_si=MappingProxyType({n: record.units_si[n] for n in names}), dt=float(dt),
                            t_offset=offset, cutoff_hz=cutoff, source=record.source)
