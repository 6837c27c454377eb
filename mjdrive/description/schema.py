"""The building blocks of the description's schema: the strict base model, field types, shared rules.

SI units throughout (m, kg, s, N, rad); a field in other units says so in its name
(``helix_angle_deg``, ``normal_module_mm``).
"""

from __future__ import annotations

import typing
from typing import Annotated, Literal

import numpy as np
from pydantic import AfterValidator, BaseModel, ConfigDict, Field, field_validator

Level = Literal["torsional", "planar", "rigid"]
Dof = Literal["x", "y", "z", "tilt_x", "tilt_y", "spin"]
Role = Literal["rotor", "generator", "shaft", "gear", "carrier", "ring", "housing"]
Vec3 = tuple[float, float, float]
MAX_SIZE_M = 1000.0  # lengths and positions of a drive train (a nacelle is ~20 m): beyond it, a slip
Length = Annotated[float, Field(gt=0, le=MAX_SIZE_M, description="m")]  # a radius, a length
Coordinate = Annotated[float, Field(ge=-MAX_SIZE_M, le=MAX_SIZE_M)]
Position = tuple[Coordinate, Coordinate, Coordinate]  # m


def _nonzero(v):
    if np.linalg.norm(v) == 0:
        raise ValueError("axis must be a non-zero vector")
    return v


Axis = Annotated[Vec3, AfterValidator(_nonzero)]  # a direction (spin axis): any non-zero vector
PosFloat = Annotated[float, Field(gt=0)]
FORMAT_VERSION = 1  # the newest version of the model and case file formats this mjdrive reads


def _readable_version(v: int) -> int:
    if v > FORMAT_VERSION:
        raise ValueError(f"{v} is newer than this mjdrive reads (up to {FORMAT_VERSION}): update mjdrive")
    return v


# ``format_version`` of a model or case file: optional (default 1), a newer one than supported is an error
FormatVersion = Annotated[int, Field(ge=1, description="version of the file format (default 1)"),
                          AfterValidator(_readable_version)]
NonNeg = Annotated[float, Field(ge=0)]
# a moving part's mass (kg) and principal inertia (kg m^2): positive and not below a microgram (a
# micro-gear's 1e-12 kg m^2), the range MuJoCo's mass matrix factorises in beside a rotor (1e-300 kg
# once passed validation and failed in the compiler)
def _at_least(limit: float, unit: str):
    def check(v: float) -> float:
        if v < limit:
            raise ValueError(f"{v:g} {unit} is below {limit:g} {unit} (no drive-train part is that light)")
        return v

    return AfterValidator(check)


Mass = Annotated[float, Field(gt=0, description="kg, at least 1e-9"), _at_least(1e-9, "kg")]
InertiaValue = Annotated[float, Field(gt=0, description="kg m^2, at least 1e-12"), _at_least(1e-12, "kg m^2")]


class ModelError(ValueError):
    """A model file that cannot be used; the message lists 'field.path: what is wrong' lines."""


def _holds_bool(value) -> bool:
    if isinstance(value, bool):
        return True
    return isinstance(value, (list, tuple)) and any(_holds_bool(v) for v in value)


MAX_MAGNITUDE = 1e30  # beyond any SI value of a drive train (stiffnesses ~1e15, inertias ~1e8)
MAX_TEETH = 1000  # more than any gear has (wind-turbine rings ~100-150): a typing error, and gigabytes of mesh


def _largest(value) -> float:
    if isinstance(value, (int, float)) and not isinstance(value, bool):
        return abs(float(value)) if value == value else 0.0  # NaN: the finite-number rule reports it
    if isinstance(value, (list, tuple)):
        return max((_largest(v) for v in value), default=0.0)
    return 0.0


def _takes_bool(annotation) -> bool:
    if annotation is bool:
        return True
    return any(_takes_bool(a) for a in typing.get_args(annotation) if not isinstance(a, (int, float, str)))


class Strict(BaseModel):
    """Unknown fields are errors; objects are immutable once validated; numbers are finite (no inf, no
    NaN), at most 1e30 in magnitude and never true/false (YAML's ``polar: true`` is not 1.0)."""

    model_config = ConfigDict(extra="forbid", frozen=True, strict=False, allow_inf_nan=False)

    @field_validator("*", mode="before")
    @classmethod
    def _numbers_are_not_booleans(cls, value, info):
        if _holds_bool(value) and not _takes_bool(cls.model_fields[info.field_name].annotation):
            raise ValueError("true/false given where a number or name is needed")
        if MAX_MAGNITUDE < _largest(value) < float("inf"):
            raise ValueError(f"{_largest(value):.3g} is beyond any physical value (at most {MAX_MAGNITUDE:g} in SI units)")
        return value


def smaller(obj, inner: str, outer: str):
    """A hollow section: the bore is smaller than the outside."""
    if getattr(obj, inner) >= getattr(obj, outer):
        raise ValueError(f"{inner} must be smaller than {outer}")
    return obj


def exactly_one(obj, a: str, b: str, what_a: str | None = None, what_b: str | None = None):
    """Alternative fields: exactly one of ``a`` and ``b`` is given."""
    if (getattr(obj, a) is None) == (getattr(obj, b) is None):
        raise ValueError(f"give exactly one of {what_a or a} or {what_b or b}")
    return obj
