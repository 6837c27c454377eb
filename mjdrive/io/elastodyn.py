"""ElastoDyn blade input files (``*_Blade.dat``, OpenFAST/FAST): the distributed blade properties (BlFract,
PitchAxis, StrcTwst, BMassDen, FlpStff, EdgStff), the mass and stiffness adjustment factors and the mode-shape
polynomial coefficients (x^2 ... x^6 of the normalised span); and AeroDyn 15 blade files (``*_AeroDyn_blade.dat``: the
span, aerodynamic twist and chord of each node). Read into SI arrays (twist in rad), no physics."""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import numpy as np


class ElastoDynError(ValueError):
    """A blade file that is missing or not in ElastoDyn's layout (the message names the file)."""


@dataclass(frozen=True)
class BladeProperties:
    """One blade as ElastoDyn reads it: stations (n,) along the flexible span, the factors and mode shapes."""

    fraction: np.ndarray  # BlFract (n,), 0 at the root, 1 at the tip
    twist_rad: np.ndarray  # StrcTwst (n,)
    mass_per_length: np.ndarray  # BMassDen (n,) [kg/m], before AdjBlMs
    flap_stiffness: np.ndarray  # FlpStff (n,) [N m^2], before AdjFlSt
    edge_stiffness: np.ndarray  # EdgStff (n,) [N m^2], before AdjEdSt
    adj_mass: float  # AdjBlMs
    adj_flap: float  # AdjFlSt
    adj_edge: float  # AdjEdSt
    edge_damping_ratio: float  # BldEdDmp(1) / 100
    shapes: dict  # 'BldFl1Sh', 'BldFl2Sh', 'BldEdgSh' -> (5,) coefficients of x^2 ... x^6
    flap_damping_ratio: float = 0.0  # BldFlDmp(1) / 100


def _value(lines: list[str], name: str) -> float:
    for s in lines:
        parts = s.split()
        if len(parts) >= 2 and parts[1] == name:
            return float(parts[0])
    raise KeyError(name)


def _lines(path: Path, what: str) -> list[str]:
    """The lines of the input file ``path`` (Latin-1, as the OpenFAST files are written); ElastoDynError naming it
    and ``what`` it should be when it cannot be read."""
    try:
        return path.read_text(encoding="latin-1").splitlines()
    except (FileNotFoundError, IsADirectoryError, PermissionError) as exc:
        raise ElastoDynError(f"{path}: cannot read the {what} ({exc.strerror})") from None


def _table(lines: list[str], count: str, heading: str, columns: int = 6) -> np.ndarray:
    """The first ``columns`` columns of the ``count`` rows (the value named ``count``) three lines below the first line
    holding ``heading``."""
    n = int(_value(lines, count))
    head = next(i for i, s in enumerate(lines) if heading in s)
    return np.array([[float(x) for x in lines[head + 3 + k].split()[:columns]] for k in range(n)])


def read_blade(path: str | Path) -> BladeProperties:
    """The ElastoDyn blade file at ``path``; ElastoDynError naming it if it is not one."""
    path = Path(path)
    lines = _lines(path, "ElastoDyn blade file")
    try:
        table = _table(lines, "NBlInpSt", "DISTRIBUTED BLADE PROPERTIES")
        shapes = {}
        for key in ("BldFl1Sh", "BldFl2Sh", "BldEdgSh"):
            shapes[key] = np.array([_value(lines, f"{key}({p})") for p in range(2, 7)])
        props = BladeProperties(table[:, 0], np.radians(table[:, 2]), table[:, 3], table[:, 4], table[:, 5],
                                _value(lines, "AdjBlMs"), _value(lines, "AdjFlSt"), _value(lines, "AdjEdSt"),
                                _value(lines, "BldEdDmp(1)") / 100.0, shapes, _value(lines, "BldFlDmp(1)") / 100.0)
    except (KeyError, StopIteration, ValueError, IndexError):
        raise ElastoDynError(f"{path}: not an ElastoDyn blade file (NBlInpSt, the DISTRIBUTED BLADE PROPERTIES table, "
                             "AdjBlMs/AdjFlSt/AdjEdSt, BldFlDmp(1), BldEdDmp(1) and the mode-shape coefficients)") from None
    if np.any(np.diff(props.fraction) <= 0) or props.fraction[0] != 0.0 or props.fraction[-1] != 1.0:
        raise ElastoDynError(f"{path}: BlFract must rise from 0 to 1")
    return props


@dataclass(frozen=True)
class AeroBlade:
    """One blade as AeroDyn 15 reads it: its nodes (n,) along the span from the blade root."""

    span: np.ndarray  # BlSpn (n,) [m], rising from 0
    twist_rad: np.ndarray  # BlTwist (n,) [rad]
    chord: np.ndarray  # BlChord (n,) [m]
    airfoil_id: np.ndarray | None = None  # BlAFID (n,) int, 1-based index into AeroDyn's AFNames


def read_aerodyn_blade(path: str | Path) -> AeroBlade:
    """The AeroDyn 15 blade file at ``path`` (NumBlNds rows of BlSpn ... BlChord, BlAFID after the two header lines);
    ElastoDynError naming it if it is not one."""
    path = Path(path)
    lines = _lines(path, "AeroDyn blade file")
    try:
        table = _table(lines, "NumBlNds", "NumBlNds", columns=7)
    except (KeyError, StopIteration, ValueError, IndexError):
        raise ElastoDynError(f"{path}: not an AeroDyn blade file (NumBlNds and its table of BlSpn, BlCrvAC, BlSwpAC, "
                             "BlCrvAng, BlTwist, BlChord, BlAFID)") from None
    if table.ndim != 2 or table.shape[1] < 6:
        raise ElastoDynError(f"{path}: the NumBlNds table needs BlSpn, BlCrvAC, BlSwpAC, BlCrvAng, BlTwist, BlChord")
    ids = table[:, 6].astype(int) if table.shape[1] > 6 else None  # BlAFID, when the table has it
    blade = AeroBlade(table[:, 0], np.radians(table[:, 4]), table[:, 5], ids)
    if np.any(np.diff(blade.span) <= 0) or blade.span[0] != 0.0 or np.any(blade.chord <= 0):
        raise ElastoDynError(f"{path}: BlSpn must rise from 0 and every BlChord be > 0")
    if ids is not None and np.any(ids < 1):
        raise ElastoDynError(f"{path}: every BlAFID must be >= 1")
    return blade


@dataclass(frozen=True)
class Polar:
    """One airfoil's static polar as AeroDyn 15 reads it (its first table): angle of attack (n,) [rad], rising over
    -pi ... pi, and the lift and drag coefficients (n,)."""

    alpha: np.ndarray
    cl: np.ndarray
    cd: np.ndarray


def read_polar(path: str | Path) -> Polar:
    """The first coefficient table (NumAlf rows of alpha [deg], Cl, Cd, ...) of the AeroDyn 15 airfoil file at
    ``path``; ElastoDynError naming it if it is not one."""
    path = Path(path)
    lines = _lines(path, "AeroDyn airfoil file")
    try:
        k = next(i for i, s in enumerate(lines) if len(s.split()) >= 2 and s.split()[1] == "NumAlf")
        n = int(float(lines[k].split()[0]))
        rows, i = [], k + 1
        while len(rows) < n:
            parts = lines[i].split()
            i += 1
            if parts and not parts[0].startswith("!"):
                rows.append([float(x) for x in parts[:3]])
        table = np.array(rows)
    except (StopIteration, ValueError, IndexError):
        raise ElastoDynError(f"{path}: not an AeroDyn airfoil file (NumAlf and its table of alpha, Cl, Cd)") from None
    if np.any(np.diff(table[:, 0]) <= 0) or (n > 1 and (table[0, 0] > -170.0 or table[-1, 0] < 170.0)):
        raise ElastoDynError(f"{path}: the angles of attack must rise over -180 ... 180 deg")
    return Polar(np.radians(table[:, 0]), table[:, 1], table[:, 2])


__all__ = ["AeroBlade", "BladeProperties", "ElastoDynError", "Polar", "read_aerodyn_blade", "read_blade", "read_polar"]
