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


def write_imported_tube(folder: Path, body, M, K) -> Path:
    """A model file of the verification tube as an imported Craig-Bampton body: matrices ``M``, ``K`` written
    as Matrix Market files beside it, the two 6-DOF interfaces of ``body`` (a ModalBody)."""
    import scipy.io

    scipy.io.mmwrite(str(folder / "M.mtx"), M)
    scipy.io.mmwrite(str(folder / "K.mtx"), K)
    (folder / "m.yaml").write_text(f"""
name: imported
flexible_bodies:
  - name: tube
    matrices: {{mass: M.mtx, stiffness: K.mtx}}
    interfaces:
      - {{name: A, position: [0, 0, 0], rows: [0, 1, 2, 3, 4, 5]}}
      - {{name: B, position: [0, 0, 0.6], rows: [6, 7, 8, 9, 10, 11]}}
    modes: {{count: {body.reduced_M.shape[0] - 12}}}
""")
    return folder / "m.yaml"
