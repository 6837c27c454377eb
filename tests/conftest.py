import os
from pathlib import Path

# offscreen rendering: EGL works headless here (GUIDE section 4); set before mujoco is imported
os.environ.setdefault("MUJOCO_GL", "egl")

import numpy as np
import pytest
from threadpoolctl import threadpool_limits

threadpool_limits(1, user_api="blas")  # as the CLI and run_case do: small dense matrices, one BLAS thread

ROOT = Path(__file__).resolve().parents[1]
MODELS = ROOT / "models"
REFERENCE = ROOT / "benchmarks" / "reference" / "benchmarks.yaml"


@pytest.fixture(scope="session")
def reference():
    from mjdrive.io.yaml import read_yaml

    return read_yaml(REFERENCE.read_text())


def model_path(name: str) -> Path:
    return MODELS / f"{name}.yaml"


def load_yaml(name: str) -> dict:
    from mjdrive.io.yaml import read_yaml

    return read_yaml(model_path(name).read_text())


def rel(a, b):
    a, b = np.asarray(a, float), np.asarray(b, float)
    return np.abs(a - b) / np.abs(b)
