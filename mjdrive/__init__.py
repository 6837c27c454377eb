"""mjdrive: wind-turbine drive-train dynamics on MuJoCo.

Data flows one way: description (``DriveTrain``, from a YAML model file) -> ``build`` (MjSpec ->
compiled MuJoCo model plus a name map) -> analyses (``linearise``, ``normal_modes``) -> outputs.
"""

from .build import BuildError, CompiledDriveTrain, build
from .linear import LinearModel, linearise, operating_point
from .loader import ModelError, load_model, parse_model
from .model import DriveTrain
from .modes import FAMILIES, ModalResult, Mode, mac, normal_modes

__version__ = "0.1.0"

__all__ = [
    "BuildError",
    "CompiledDriveTrain",
    "DriveTrain",
    "FAMILIES",
    "LinearModel",
    "ModalResult",
    "Mode",
    "ModelError",
    "build",
    "linearise",
    "load_model",
    "mac",
    "normal_modes",
    "operating_point",
    "parse_model",
]
